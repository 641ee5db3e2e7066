//! Cost of one 1 ms physics step against the number of arms K = 2, 3, 4 (issue 28), in one
//! run: K 6-axis SMART-3 S (the thesis cell's arm 1, models/smart3s_6ax.toml) turned by
//! 360°/K about the vertical line through a centre ρ = 0.1 m ahead of arm 1's end effector at
//! its cell start (the construction of `tests/support::three_arm`, for K arms), every arm at
//! arm 1's start joints, end effectors facing the centre. The reference plant and the Rapier
//! plant (1 and 4 substeps), each with the compliant object (the spring network: K(K−1)/2
//! springs) and the rigid one (K − 1 closures to arm 1, 3 kg); ideal F/T sensors, no collision
//! geometry, gravity torques of the start held, in episodes of 1000 steps from rest (`common`).
//! `cargo bench -p sim -p control --bench n_arms` (the control ticks are control's `n_arms`).

mod common;

use std::f64::consts::PI;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{
    DVector, Isometry3, Matrix3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6,
};
use scenario::Cell;
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ArmKinematics, ArmPlant, FtSensor, ObjectModel, PlantConfig};

/// Distance from arm 1's end effector to the centre, along its approach axis, m.
const RHO: f64 = 0.1;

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

/// `arms` SMART-3 S at 360°/`arms` about the vertical line through the centre.
fn k_arms(arms: usize, object: ObjectModel) -> PlantConfig {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cell = Cell::from_file(&root.join("scenarios/cell.toml"), &root.join("models")).unwrap();
    let a = &cell.arms[0];
    let q0 = DVector::from_row_slice(&cell.start_config.q_full[0]);
    let arm = |k: usize, base: Isometry3<f64>| ArmPlant {
        name: format!("arm{}", k + 1),
        model: a.model.clone(),
        base,
        ee_frame: a.ee_frame,
        q0: q0.clone(),
        urdf: None,
    };
    let g = Vector3::new(0.0, 0.0, -robot::model::STANDARD_GRAVITY);
    let x1 = ArmKinematics::new(&arm(0, a.base), &g).pose(q0.as_slice());
    let c = x1.translation.vector + RHO * (x1.rotation * Vector3::z());
    let turned = (0..arms).map(|k| {
        let turn =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 2.0 * PI * k as f64 / arms as f64);
        arm(
            k,
            Translation3::from(c) * turn * Translation3::from(-c) * a.base,
        )
    });
    let mut config = PlantConfig::new(turned.collect(), object);
    config.ft_sensor = FtSensor::ideal();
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
