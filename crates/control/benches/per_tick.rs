//! Cost of one 2 ms control tick: the planar joint-space (4.26) and operational-space (5.46)
//! regulators, the planar model-based trajectory-tracking laws
//! ([`control::trajectory_tracking`], joint/operational space × inertia shaping/stiffness
//! feedback, feedforward on, on a moving reference), and the spatial 13-DOF CLIK with DLS and
//! redundancy resolution, and the laws of dimension 6 on the whole arms
//! ([`control::spatial_regulator`]).

use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;
use std::path::PathBuf;

use control::clik::{Clik, ClikParams, SpatialArm};
use control::kinetostatic_filtering::same_for_both;
use control::planar::ReferenceMotion;
use control::steady_state::compress_5mm_reference;
use control::task_space_filtering::position_orientation_block;
use control::trajectory_tracking::diagonal_pair;
use control::{
    Controller, Damping, Feedback, InternalForceLoop, KinetostaticFiltering, PlanarCell, PlanarLaw,
    PlanarRegulator, SpatialCell, SpatialLaw, SpatialRegulator, TaskSpaceFiltering, ThesisGains,
    TrackingSpace, TrajectoryTracking,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Isometry3, Matrix6, SVector, Vector2, Vector3, Vector6};
use ports::{ArmMeasurement, Measurement};
use robot::planar::Elbow;

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn measurement(q: [&[f64]; 2]) -> Measurement {
    Measurement {
        time: 0.0,
        arms: q
            .map(|q| ArmMeasurement {
                q: DVector::from_column_slice(q),
                qd: DVector::from_element(q.len(), 0.01),
                wrench: Vector6::new(5.0, -3.0, 1.0, 0.1, 0.2, -0.1),
                wrench_saturated: false,
            })
            .into(),
    }
}

fn per_tick(c: &mut Criterion) {
    let layout =
        cell::Cell::from_file(&models().join("../scenarios/cell.toml"), &models()).unwrap();
    let start = layout.planar().unwrap().start;
    let cell = PlanarCell::from_cell(&layout).unwrap();
    let q0 = cell.inverse_kinematics(&start, Elbow::Up).unwrap();
    let fl = InternalForceLoop::new(ThesisGains::kf(), Vector3::zeros()).unwrap();
    let kd = same_for_both(ThesisGains::joint_kd());
    let joint = KinetostaticFiltering::new(same_for_both(ThesisGains::joint_kp()), kd, 0.5)
        .unwrap()
        .with_force_loop(fl);
    let task = TaskSpaceFiltering::new(ThesisGains::task_kp(), Damping::Joint(kd), 0.5)
        .unwrap()
        .with_force_loop(fl);
    let m = measurement([q0[0].as_slice(), q0[1].as_slice()]);
    // The planar regulators on the thesis' cell and on the cells of URDF arms (two Pandas; a
    // Panda beside a UR5), with the thesis' gains: the cost is the arms' kinematics and
    // dynamics, not the gains' values.
    for (label, file) in [
        ("", "cell.toml"),
        (", two Pandas", "panda-cell.toml"),
        (", Panda + UR5", "mixed-cell.toml"),
    ] {
        let layout =
            cell::Cell::from_file(&models().join("../scenarios").join(file), &models()).unwrap();
        let cell = PlanarCell::from_cell(&layout).unwrap();
        let q0 = cell
            .inverse_kinematics(&layout.planar().unwrap().start, Elbow::Up)
            .unwrap();
        let m = measurement([q0[0].as_slice(), q0[1].as_slice()]);
        for (name, law) in [
            (
                "planar joint-space (4.26), α = 0.5",
                PlanarLaw::JointSpace(joint),
            ),
            (
                "planar operational-space (5.46), α = 0.5",
                PlanarLaw::TaskSpace(task),
            ),
        ] {
            let mut reg = PlanarRegulator::new(cell.clone(), law, &q0, 3.0).unwrap();
            reg.set_reference(compress_5mm_reference(&layout.planar().unwrap().start));
            let mut cmd = reg.new_command();
            c.bench_function(&format!("{name}{label}"), |b| {
                b.iter(|| reg.update(black_box(&m), &mut cmd).unwrap())
            });
        }
    }

    // The tracking laws on a moving reference (p_a: 0.3, 0.2 m/s; 1.0, -2.0 m/s²), so that
    // the joint-motion inverse kinematics (joint space) and the dynamics are evaluated every
    // tick. Inertia shaping: K_p = 1600 I s⁻², K_d = 80 I s⁻¹; stiffness feedback: the thesis'
    // gains of the regulators above. Same force loop as the regulators.
    let mut motion = ReferenceMotion::AT_REST;
    motion.rate.p_a = Vector2::new(0.3, 0.2);
    motion.acceleration.p_a = Vector2::new(1.0, -2.0);
    let inertia = |space, alpha| {
        TrajectoryTracking::new(
            space,
            Feedback::Inertia,
            diagonal_pair([1600.0; 3]),
            diagonal_pair([80.0; 3]),
            alpha,
            true,
        )
        .unwrap()
        .with_force_loop(fl)
    };
    let stiffness = |space, kp| {
        TrajectoryTracking::new(space, Feedback::Stiffness, kp, kd, 0.5, true)
            .unwrap()
            .with_force_loop(fl)
    };
    for (name, law) in [
        (
            "tick/joint_tracking_inertia_a05",
            inertia(TrackingSpace::Joint, 0.5),
        ),
        (
            "tick/joint_tracking_inertia_a1",
            inertia(TrackingSpace::Joint, 1.0),
        ),
        (
            "tick/joint_tracking_stiffness_a05",
            stiffness(TrackingSpace::Joint, same_for_both(ThesisGains::joint_kp())),
        ),
        (
            "tick/operational_tracking_inertia_a05",
            inertia(TrackingSpace::Operational, 0.5),
        ),
        (
            "tick/operational_tracking_inertia_a1",
            inertia(TrackingSpace::Operational, 1.0),
        ),
        (
            "tick/operational_tracking_stiffness_a05",
            stiffness(TrackingSpace::Operational, ThesisGains::task_kp()),
        ),
    ] {
        let mut reg = PlanarRegulator::new(cell.clone(), law, &q0, 3.0).unwrap();
        reg.set_reference(compress_5mm_reference(&start));
        reg.set_motion(motion);
        let mut cmd = reg.new_command();
        c.bench_function(name, |b| {
            b.iter(|| reg.update(black_box(&m), &mut cmd).unwrap())
        });
    }

    let load = |n: &str| robot::Model::from_urdf_file(&models().join(format!("{n}.urdf"))).unwrap();
    let arms = [
        SpatialArm::new(load("smart3s_6ax"), Isometry3::identity()).unwrap(),
        SpatialArm::new(load("smart3s_7ax"), layout.arms[1].base).unwrap(),
    ];
    let q1 = [FRAC_PI_2, -0.8, 0.1, 0.2, -0.8, 0.3];
    let q2 = [0.4, FRAC_PI_2, -0.8, 0.1, 0.2, -0.8, 0.3];
    let mut clik = Clik::new(
        arms,
        ClikParams::THESIS_TEST_1,
        [
            DVector::from_column_slice(&q1),
            DVector::from_column_slice(&q2),
        ],
    )
    .unwrap();
    let m = measurement([&q1, &q2]);
    let mut cmd = clik.new_command();
    c.bench_function("spatial 13-DOF CLIK, DLS + redundancy (3.8)-(3.11)", |b| {
        b.iter(|| clik.update(black_box(&m), &mut cmd).unwrap())
    });

    // The laws of dimension 6 on the whole arms (12 DOF), α = 0.5 with the loop, at the start.
    let spatial = SpatialCell::<6>::from_cell(&layout).unwrap();
    let full = &layout.start_config;
    let q6 = spatial.from_full(&full.q_full);
    let fl6 = InternalForceLoop::new(Matrix6::identity() * 3.5, SVector::zeros()).unwrap();
    let kp6 = same_for_both(Matrix6::from_diagonal(&SVector::from([
        30e3, 30e3, 20e3, 4.5e3, 6e3, 0.7e3,
    ])));
    let kd6 = same_for_both(Matrix6::from_diagonal(&SVector::from([
        2e3, 2e3, 400.0, 60.0, 80.0, 10.0,
    ])));
    let task6 =
        ThesisGains::task_kp().map(|k| position_orientation_block::<6>(k[(0, 0)], k[(2, 2)]));
    let m6 = measurement([q6[0].as_slice(), q6[1].as_slice()]);
    for (name, law) in [
        (
            "tick/spatial_joint_a05_loop",
            SpatialLaw::JointSpace(
                KinetostaticFiltering::new(kp6, kd6, 0.5)
                    .unwrap()
                    .with_force_loop(fl6),
            ),
        ),
        (
            "tick/spatial_operational_a05_loop",
            SpatialLaw::TaskSpace(
                TaskSpaceFiltering::new(task6, Damping::Joint(kd6), 0.5)
                    .unwrap()
                    .with_force_loop(fl6),
            ),
        ),
    ] {
        let mut reg = SpatialRegulator::new(spatial.clone(), law, &q6, 3.0).unwrap();
        let mut cmd = reg.new_command();
        c.bench_function(name, |b| {
            b.iter(|| reg.update(black_box(&m6), &mut cmd).unwrap())
        });
    }

    // The same laws on two whole Pandas (14 DOF, redundant: J̄ᵀ, the posture term and M(q) each
    // tick), panda-cell's start, gains of the same orders scaled to the Panda.
    let pandas =
        cell::Cell::from_file(&models().join("../scenarios/panda-cell.toml"), &models()).unwrap();
    let spatial = SpatialCell::<7>::from_cell(&pandas).unwrap();
    let q7 = spatial.from_full(&pandas.start_config.q_full);
    let diag7 = |d: [f64; 7]| same_for_both(nalgebra::SMatrix::from_diagonal(&SVector::from(d)));
    let kp7 = diag7([1200.0, 1200.0, 900.0, 1700.0, 300.0, 500.0, 100.0]);
    let kd7 = diag7([80.0, 80.0, 40.0, 35.0, 5.0, 7.0, 2.0]);
    let m7 = measurement([q7[0].as_slice(), q7[1].as_slice()]);
    for (name, law) in [
        (
            "tick/whole_panda_joint_a05_loop",
            SpatialLaw::JointSpace(
                KinetostaticFiltering::<6, 7>::on_arms(kp7, kd7, 0.5)
                    .unwrap()
                    .with_force_loop(fl6),
            ),
        ),
        (
            "tick/whole_panda_operational_a05_loop",
            SpatialLaw::TaskSpace(
                TaskSpaceFiltering::<6, 7>::on_arms(task6, Damping::Joint(kd7), 0.5)
                    .unwrap()
                    .with_force_loop(fl6)
                    .with_posture(kp7)
                    .unwrap(),
            ),
        ),
    ] {
        let mut reg = SpatialRegulator::new(spatial.clone(), law, &q7, 1.0).unwrap();
        let mut cmd = reg.new_command();
        c.bench_function(name, |b| {
            b.iter(|| reg.update(black_box(&m7), &mut cmd).unwrap())
        });
    }
}

criterion_group!(benches, per_tick);
criterion_main!(benches);
