//! Cost of one 2 ms control tick (`Controller::update` of [`control::SpatialRegulator`])
//! against the number of arms K = 2, 3, 4 (issue 28), in one run: K 6-axis SMART-3 S (the
//! thesis cell's arm 1) turned by 360°/K about the vertical line through a centre ρ = 0.1 m
//! ahead of arm 1's end effector at the cell's start (`tests/common::k_arms`), each at arm 1's start joints, at rest near the start (q̇ = 0.01
//! rad/s, a constant measured wrench). The joint-space law (4.26) and the operational-space law
//! (5.46), both α = 0.5 with the internal-force loop (on all 6(K − 1) internal components), the
//! whole-arm gains of `per_tick` on every arm.
//! `cargo bench -p sim -p control --bench n_arms` (the plant steps are sim's `n_arms`).

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use control::grasp::{Arms, BlockArms};
use control::task_space_filtering::position_orientation_block;
use control::{
    Controller, Damping, InternalForceLoop, KinetostaticFiltering, SpatialCell, SpatialLaw,
    SpatialRegulator, TaskSpaceFiltering, ThesisGains,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Matrix6, SVector, Vector6};
use ports::{ArmMeasurement, Measurement};

/// `K` SMART-3 S at 360°/`K` about the vertical line through the centre, and their start
/// (`tests/common::k_arms`).
fn k_arms<const K: usize>() -> (SpatialCell<6, K>, Arms<6, K>) {
    common::k_arms::<K>()
}

fn measurement<const K: usize>(q: &Arms<6, K>) -> Measurement {
    Measurement {
        time: 0.0,
        arms: (q.iter())
            .map(|q| ArmMeasurement {
                q: DVector::from_column_slice(q.as_slice()),
                qd: DVector::from_element(6, 0.01),
                wrench: Vector6::new(5.0, -3.0, 1.0, 0.1, 0.2, -0.1),
                wrench_saturated: false,
            })
            .collect(),
    }
}

fn ticks<const K: usize>(c: &mut Criterion) {
    let (cell, q0) = k_arms::<K>();
    let fl = InternalForceLoop::<6, K>::on_arms(Matrix6::identity() * 3.5, [SVector::zeros(); K])
        .unwrap();
    let kp: BlockArms<6, 6, K> =
        [Matrix6::from_diagonal(&SVector::from([30e3, 30e3, 20e3, 4.5e3, 6e3, 0.7e3])); K];
    let kd: BlockArms<6, 6, K> =
        [Matrix6::from_diagonal(&SVector::from([2e3, 2e3, 400.0, 60.0, 80.0, 10.0])); K];
    // [absolute, relative of arm 2, …, relative of arm K]: the thesis' pair's blocks.
    let [absolute, relative] =
        ThesisGains::task_kp().map(|k| position_orientation_block::<6>(k[(0, 0)], k[(2, 2)]));
    let task: BlockArms<6, 6, K> =
        std::array::from_fn(|i| if i == 0 { absolute } else { relative });
    let m = measurement(&q0);
    for (name, law) in [
        (
            "joint_a05_loop",
            SpatialLaw::JointSpace(
                KinetostaticFiltering::<6, 6, K>::on_arms(kp, kd, 0.5)
                    .unwrap()
                    .with_force_loop(fl),
            ),
        ),
        (
            "operational_a05_loop",
            SpatialLaw::TaskSpace(
                TaskSpaceFiltering::<6, 6, K>::on_arms(task, Damping::Joint(kd), 0.5)
                    .unwrap()
                    .with_force_loop(fl),
            ),
        ),
    ] {
        let mut reg = SpatialRegulator::new(cell.clone(), law, &q0, 3.0).unwrap();
        let mut cmd = reg.new_command();
        c.bench_function(&format!("n_arms/tick_{name}_k{K}"), |b| {
            b.iter(|| reg.update(black_box(&m), &mut cmd).unwrap())
        });
    }
}

fn per_tick(c: &mut Criterion) {
    ticks::<2>(c);
    ticks::<3>(c);
    ticks::<4>(c);
}

criterion_group!(benches, per_tick);
criterion_main!(benches);
