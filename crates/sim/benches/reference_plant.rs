//! Physics steps per second of the reference integrator: planar rigid-object cell (3 + 3 DOF)
//! and the spatial 13-DOF cell (6 + 7 DOF) with a rigid object, gravity held, in episodes from
//! rest (`common`).
//! `cargo bench -p sim --bench reference_plant`

mod common;

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Matrix3;
use scenario::Cell;
use scenario::spec::start_arms;
use sim::reference::ReferencePlant;
use sim::{ArmPlant, ObjectModel, PlantConfig};

fn configs() -> [(&'static str, PlantConfig); 2] {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cell = Cell::from_file(&root.join("scenarios/cell.toml"), &root.join("models")).unwrap();
    let start = &cell.start_config;
    let object = ObjectModel::Rigid {
        mass: 3.0,
        inertia: Matrix3::identity() * 3e-3,
        spherical_grasps: false,
    };
    let arms = |spatial: bool| {
        start_arms(&cell, start, spatial)
            .unwrap()
            .into_iter()
            .map(|arm| ArmPlant { urdf: None, ..arm })
            .collect::<Vec<_>>()
    };
    [
        (
            "planar rigid (3+3 DOF)",
            PlantConfig::new(arms(false), object.clone()),
        ),
        (
            "spatial rigid (6+7 DOF)",
            PlantConfig::new(arms(true), object),
        ),
    ]
}

fn benches(c: &mut Criterion) {
    for (name, mut config) in configs() {
        config.timing.dt = 0.001;
        let tau = [0, 1].map(|k| {
            sim::ArmKinematics::new(&config.arms[k], &config.gravity)
                .gravity(config.arms[k].q0.as_slice())
        });
        c.bench_function(&format!("reference step, {name}"), |b| {
            b.iter_custom(|iters| {
                let make = || ReferencePlant::new(&config).unwrap();
                common::advance_in_episodes(iters, make, &tau, 0.001)
            })
        });
    }
}

criterion_group!(name = reference; config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2)); targets = benches);
criterion_main!(reference);
