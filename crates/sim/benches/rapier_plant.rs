//! Physics steps per second of the Rapier plant: the planar rigid-object cell (6 DOF) and the
//! spatial 13-DOF cell, with one substep and with the default four, with the URDF collision
//! geometry (self-collision of each arm) on.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{DVector, Matrix3, Vector3};
use scenario::cell::Cell;
use sim::rapier::RapierPlant;
use sim::{ArmPlant, FtSensor, ObjectModel, Plant, PlantConfig};

fn config(spatial: bool, substeps: usize, collisions: bool) -> PlantConfig {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cell =
        Cell::from_file(&root.join("scenarios/cell.toml"), &root.join("models")).expect("the cell");
    let start = cell.start_pose(&cell.start).expect("the start");
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        let (model, q0) = if spatial {
            (a.model.clone(), DVector::from_row_slice(&start.q_full[k]))
        } else {
            (
                a.planar_model.clone(),
                DVector::from_row_slice(&start.q_planar[k]),
            )
        };
        ArmPlant {
            name: a.name.clone(),
            model,
            base: a.base,
            ee_frame: a.ee_frame,
            q0,
            urdf: collisions.then(|| root.join("models").join(format!("{}.urdf", a.model.name))),
        }
    });
    let object = ObjectModel::Rigid {
        mass: 3.0,
        inertia: Matrix3::from_diagonal(&Vector3::new(2.7e-3, 6e-4, 2.7e-3)),
        spherical_grasps: false,
    };
    let mut c = PlantConfig::new(arms, object);
    c.ft_sensor = FtSensor::ideal();
    c.timing.substeps = substeps;
    c
}

fn bench(cr: &mut Criterion) {
    let mut group = cr.benchmark_group("rapier_plant");
    group.throughput(Throughput::Elements(1));
    let cases = [
        ("planar_rigid", false, true),
        ("planar_rigid_no_collision_geometry", false, false),
        ("spatial13_rigid", true, true),
    ];
    for (name, spatial, collisions) in cases {
        for substeps in [1, 4] {
            let c = config(spatial, substeps, collisions);
            let tau: Vec<DVector<f64>> = (0..2)
                .map(|k| DVector::zeros(c.arms[k].model.dof()))
                .collect();
            // Gravity compensation at the start, so the arms stay in a sane pose for the run.
            let g: Vec<DVector<f64>> = (0..2)
                .map(|k| {
                    let mut m = c.arms[k].model.clone();
                    m.gravity = c.arms[k].base.rotation.inverse() * c.gravity;
                    let mut ws = robot::Workspace::new(&m);
                    robot::gravity(&m, &mut ws, c.arms[k].q0.as_slice()).clone() + &tau[k]
                })
                .collect();
            let dt = c.timing.dt;
            // Episodes of 1000 steps from rest, each on a plant built afresh (untimed): held
            // open-loop, the arms drift off their rest and would reach a hard stop.
            group.bench_function(format!("{name}_substeps{substeps}"), |b| {
                b.iter_custom(|iters| {
                    let mut total = std::time::Duration::ZERO;
                    let mut left = iters;
                    while left > 0 {
                        let n = left.min(1000);
                        left -= n;
                        let mut plant = RapierPlant::new(&c).expect("the plant builds");
                        let t0 = std::time::Instant::now();
                        for _ in 0..n {
                            plant
                                .advance_torques([&g[0], &g[1]], dt)
                                .expect("no divergence");
                        }
                        total += t0.elapsed();
                    }
                    total
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
