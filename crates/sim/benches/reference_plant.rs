//! Physics steps per second of the reference integrator: planar rigid-object cell (3 + 3 DOF)
//! and the spatial 13-DOF cell (6 + 7 DOF) with a rigid object, gravity held. Timed in
//! episodes of 1000 steps from rest, each on a plant built afresh (untimed): held open-loop,
//! the arms drift off their rest and would reach a hard stop in a long run.
//! `cargo bench -p sim --bench reference_plant`

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Matrix3};
use robot::{Workspace, gravity};
use scenario::Cell;
use sim::reference::ReferencePlant;
use sim::{ArmPlant, ObjectModel, Plant, PlantConfig};

fn configs() -> [(&'static str, PlantConfig); 2] {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cell = Cell::from_file(&root.join("scenarios/cell.toml"), &root.join("models")).unwrap();
    let start = cell.start_pose(&cell.start).unwrap();
    let object = ObjectModel::Rigid {
        mass: 3.0,
        inertia: Matrix3::identity() * 3e-3,
        spherical_grasps: false,
    };
    let arm = |k: usize, planar: bool| {
        let a = &cell.arms[k];
        ArmPlant {
            name: a.name.clone(),
            model: if planar {
                a.planar_model.clone()
            } else {
                a.model.clone()
            },
            base: a.base,
            ee_frame: a.ee_frame,
            q0: DVector::from_column_slice(if planar {
                &start.q_planar[k]
            } else {
                &start.q_full[k]
            }),
            urdf: None,
        }
    };
    [
        (
            "planar rigid (3+3 DOF)",
            PlantConfig::new([arm(0, true), arm(1, true)], object.clone()),
        ),
        (
            "spatial rigid (6+7 DOF)",
            PlantConfig::new([arm(0, false), arm(1, false)], object),
        ),
    ]
}

fn benches(c: &mut Criterion) {
    for (name, mut config) in configs() {
        config.timing.dt = 0.001;
        let tau = [0, 1].map(|k| {
            gravity(
                &config.arms[k].model,
                &mut Workspace::new(&config.arms[k].model),
                config.arms[k].q0.as_slice(),
            )
            .clone()
        });
        c.bench_function(&format!("reference step, {name}"), |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                let mut left = iters;
                while left > 0 {
                    let n = left.min(1000);
                    left -= n;
                    let mut plant = ReferencePlant::new(&config).unwrap();
                    let t0 = std::time::Instant::now();
                    for _ in 0..n {
                        plant.advance_torques([&tau[0], &tau[1]], 0.001).unwrap();
                    }
                    total += t0.elapsed();
                }
                total
            })
        });
    }
}

criterion_group!(name = reference; config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2)); targets = benches);
criterion_main!(reference);
