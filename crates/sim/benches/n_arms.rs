//! Cost of one 1 ms physics step against the number of arms K = 2, 3, 4 (issue 28), in one
//! run: K 6-axis SMART-3 S (the thesis cell's arm 1, models/smart3s_6ax.toml) turned by
//! 360°/K about the vertical line through a centre ρ = 0.1 m ahead of arm 1's end effector at
//! its cell start (`tests/support::k_arms`), every arm at
//! arm 1's start joints, end effectors facing the centre. The reference plant and the Rapier
//! plant (1 and 4 substeps), each with the compliant object (the spring network: K(K−1)/2
//! springs) and the rigid one (K − 1 closures to arm 1, 3 kg); ideal F/T sensors, no collision
//! geometry, gravity torques of the start held, in episodes of 1000 steps from rest (`common`).
//! `cargo bench -p sim -p control --bench n_arms` (the control ticks are control's `n_arms`).

mod common;
#[path = "../tests/support/mod.rs"]
mod support;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Matrix3, Matrix6, Vector6};
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ArmKinematics, ObjectModel, PlantConfig};

/// The compliant object of the plant tests (`compliant(3e4, 3e3, 100.0, 5.0)`).
fn compliant() -> ObjectModel {
    let diag = |a: f64, b: f64| Matrix6::from_diagonal(&Vector6::new(a, a, a, b, b, b));
    ObjectModel::Compliant {
        stiffness: diag(3e4, 3e3),
        damping: diag(100.0, 5.0),
    }
}

/// The rigid object of the plant tests (`rigid(3.0)`).
fn rigid() -> ObjectModel {
    ObjectModel::Rigid {
        mass: 3.0,
        inertia: Matrix3::identity() * 3e-3,
        spherical_grasps: false,
    }
}

/// `arms` SMART-3 S at 360°/`arms` about the vertical line through the centre
/// (`tests/support::k_arms`), stepped at 1 ms.
fn k_arms(arms: usize, object: ObjectModel) -> PlantConfig {
    let (mut config, _) = support::k_arms(arms, object);
    config.timing.dt = 0.001;
    config
}

fn gravity_torques(c: &PlantConfig) -> Vec<DVector<f64>> {
    (c.arms.iter())
        .map(|arm| ArmKinematics::new(arm, &c.gravity).gravity(arm.q0.as_slice()))
        .collect()
}

fn benches(cr: &mut Criterion) {
    let mut group = cr.benchmark_group("n_arms");
    for (object_name, object) in [("compliant", compliant()), ("rigid", rigid())] {
        for arms in [2, 3, 4] {
            let c = k_arms(arms, object.clone());
            let tau = gravity_torques(&c);
            group.bench_function(format!("reference_{object_name}_k{arms}"), |b| {
                b.iter_custom(|iters| {
                    let make = || ReferencePlant::new(&c).unwrap();
                    common::advance_in_episodes(iters, make, &tau, 0.001)
                })
            });
            for substeps in [1, 4] {
                let mut c = c.clone();
                c.timing.substeps = substeps;
                group.bench_function(
                    format!("rapier_substeps{substeps}_{object_name}_k{arms}"),
                    |b| {
                        b.iter_custom(|iters| {
                            let make = || RapierPlant::new(&c).unwrap();
                            common::advance_in_episodes(iters, make, &tau, 0.001)
                        })
                    },
                );
            }
        }
    }
    group.finish();
}

criterion_group!(n_arms, benches);
criterion_main!(n_arms);
