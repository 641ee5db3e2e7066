//! Physics steps per second of the Rapier plant: the planar rigid-object cell (6 DOF) and the
//! spatial 13-DOF cell, with one substep and with the default four, with the URDF collision
//! geometry (self-collision of each arm) on.

mod common;

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Matrix3, Vector3};
use scenario::cell::Cell;
use scenario::spec::start_arms;
use sim::rapier::RapierPlant;
use sim::{ArmPlant, FtSensor, ObjectModel, PlantConfig};

fn config(spatial: bool, substeps: usize, collisions: bool) -> PlantConfig {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cell =
        Cell::from_file(&root.join("scenarios/cell.toml"), &root.join("models")).expect("the cell");
    let start = &cell.start_config;
    let arms = start_arms(&cell, start, spatial)
        .unwrap()
        .into_iter()
        .map(|arm| ArmPlant {
            urdf: arm.urdf.filter(|_| collisions),
            ..arm
        })
        .collect();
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
            // Gravity compensation at the start, so the arms stay in a sane pose for the run.
            let g = [0, 1].map(|k| {
                sim::ArmKinematics::new(&c.arms[k], &c.gravity).gravity(c.arms[k].q0.as_slice())
            });
            let dt = c.timing.dt;
            group.bench_function(format!("{name}_substeps{substeps}"), |b| {
                b.iter_custom(|iters| {
                    let make = || RapierPlant::new(&c).expect("the plant builds");
                    common::advance_in_episodes(iters, make, &g, dt)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
