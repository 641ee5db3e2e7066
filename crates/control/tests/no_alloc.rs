//! `Controller::update` does not allocate once the command has its shape: counted with a
//! wrapping global allocator (as in crates/robot/tests/no_alloc.rs).

#![allow(clippy::needless_range_loop)]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use control::Controller;
use control::clik::{Clik, ClikParams, SpatialArm};

use nalgebra::{DVector, Isometry3, Vector3, Vector6};
use ports::{ArmMeasurement, Measurement};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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

fn count(c: &mut dyn Controller, m: &mut Measurement) -> usize {
    let mut cmd = c.new_command();
    c.update(m, &mut cmd).unwrap();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for k in 0..20 {
        m.time = k as f64 * 0.002;
        c.update(m, &mut cmd).unwrap();
    }
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn controllers_do_not_allocate_per_tick() {
    let cell = cell();
    let q0 = start(&cell);
    let q = [q0[0] + Vector3::new(0.01, 0.0, -0.01), q0[1]];
    for law in [
        joint_law(
            0.5,
            Some(force_loop(control::ThesisGains::kf(), Vector3::zeros())),
        ),
        task_law(
            0.5,
            Some(force_loop(control::ThesisGains::kf(), Vector3::zeros())),
        ),
    ] {
        let mut reg = compress_regulator(&cell, law, &q0, OBJECT_MASS);
        let mut m = measurement([q[0].as_slice(), q[1].as_slice()]);
        assert_eq!(count(&mut reg, &mut m), 0, "planar regulator allocated");
    }
    // The tracking laws, with a moving reference: the inverse kinematics of its motion and the
    // arms' dynamics are evaluated every tick.
    use control::trajectory_tracking::{
        Feedback, TrackingSpace, TrajectoryTracking, diagonal_pair,
    };
    for space in [TrackingSpace::Joint, TrackingSpace::Operational] {
        for feedback in [Feedback::Inertia, Feedback::Stiffness] {
            let law = TrajectoryTracking::new(
                space,
                feedback,
                diagonal_pair([1600.0; 3]),
                diagonal_pair([80.0; 3]),
                0.5,
                true,
            )
            .unwrap()
            .with_force_loop(force_loop(control::ThesisGains::kf(), Vector3::zeros()));
            let mut reg =
                control::PlanarRegulator::new(cell.clone(), law, &q0, OBJECT_MASS).unwrap();
            reg.set_reference(control::steady_state::compress_5mm_reference(
                &compress_5mm_start(),
            ));
            let mut motion = control::planar::ReferenceMotion::AT_REST;
            motion.rate.p_a = nalgebra::Vector2::new(0.3, 0.2);
            motion.acceleration.p_a = nalgebra::Vector2::new(1.0, -2.0);
            reg.set_motion(motion);
            let mut m = measurement([q[0].as_slice(), q[1].as_slice()]);
            assert_eq!(
                count(&mut reg, &mut m),
                0,
                "{space:?} {feedback:?} tracking law allocated"
            );
        }
    }
    let load =
        |n: &str| robot::Model::from_urdf_file(&models_dir().join(format!("{n}.urdf"))).unwrap();
    let arms = [
        SpatialArm::new(load("smart3s_6ax"), Isometry3::identity()).unwrap(),
        SpatialArm::new(load("smart3s_7ax"), common::thesis_cell().arms[1].base).unwrap(),
    ];
    let q1 = [1.5, -0.8, 0.1, 0.2, -0.8, 0.3];
    let q2 = [0.4, 1.5, -0.8, 0.1, 0.2, -0.8, 0.3];
    let mut clik = Clik::new(
        arms,
        ClikParams::THESIS_TEST_1,
        [
            DVector::from_column_slice(&q1),
            DVector::from_column_slice(&q2),
        ],
    )
    .unwrap();
    let mut m = measurement([&q1, &q2]);
    assert_eq!(count(&mut clik, &mut m), 0, "CLIK allocated");
    assert_eq!(
        spatial_kinematics_and_law_allocations(),
        0,
        "spatial kinematics and law allocated"
    );
    // The laws of dimension 6 on two whole Pandas (seven joints: M(q), J̄ᵀ and the posture term
    // every tick), as controllers: measurement in, command out.
    let pandas = cell::Cell::from_file(
        &models_dir().join("../scenarios/panda-cell.toml"),
        &models_dir(),
    )
    .unwrap();
    let spatial = control::SpatialCell::<7>::from_cell(&pandas).unwrap();
    let q7 = spatial.from_full(&pandas.start_config.q_full);
    let k7 = |g: f64| [nalgebra::SMatrix::<f64, 7, 7>::identity() * g; 2];
    let loop6 = control::InternalForceLoop::new(
        nalgebra::Matrix6::identity() * 3.5,
        nalgebra::SVector::zeros(),
    )
    .unwrap();
    let task = [nalgebra::Matrix6::identity() * 5e3; 2];
    for law in [
        control::SpatialLaw::JointSpace(
            control::KinetostaticFiltering::<6, 7>::on_arms(k7(500.0), k7(10.0), 0.5)
                .unwrap()
                .with_force_loop(loop6),
        ),
        control::SpatialLaw::TaskSpace(
            control::TaskSpaceFiltering::<6, 7>::on_arms(
                task,
                control::Damping::Joint(k7(10.0)),
                0.5,
            )
            .unwrap()
            .with_force_loop(loop6)
            .with_posture(k7(50.0))
            .unwrap(),
        ),
    ] {
        let mut reg = control::SpatialRegulator::new(spatial.clone(), law, &q7, 1.0).unwrap();
        let q = [q7[0].map(|x| x + 0.01), q7[1]];
        let mut m = measurement([q[0].as_slice(), q[1].as_slice()]);
        assert_eq!(
            count(&mut reg, &mut m),
            0,
            "whole-Panda regulator allocated"
        );
    }
    // The laws of dimension 6 on three whole SMART-3 S (K = 3: 12 internal components).
    let three = cell::Cell::from_file(
        &models_dir().join("../scenarios/three-arm-cell.toml"),
        &models_dir(),
    )
    .unwrap();
    let spatial = control::SpatialCell::<6, 3>::from_cell(&three).unwrap();
    let q6 = spatial.from_full(&three.start_config.q_full);
    let k6 = |g: f64| [nalgebra::SMatrix::<f64, 6, 6>::identity() * g; 3];
    let loop3 = control::InternalForceLoop::on_arms(
        nalgebra::Matrix6::identity() * 1.5,
        [nalgebra::SVector::zeros(); 3],
    )
    .unwrap();
    for law in [
        control::SpatialLaw::JointSpace(
            control::KinetostaticFiltering::<6, 6, 3>::on_arms(k6(5e3), k6(100.0), 0.5)
                .unwrap()
                .with_force_loop(loop3),
        ),
        control::SpatialLaw::TaskSpace(
            control::TaskSpaceFiltering::<6, 6, 3>::on_arms(
                [nalgebra::Matrix6::identity() * 5e4; 3],
                control::Damping::Joint(k6(100.0)),
                0.5,
            )
            .unwrap()
            .with_force_loop(loop3),
        ),
    ] {
        let mut reg = control::SpatialRegulator::new(spatial.clone(), law, &q6, 0.0).unwrap();
        let q = [q6[0].map(|x| x + 0.01), q6[1], q6[2]];
        let mut m = measurement([q[0].as_slice(), q[1].as_slice()]);
        m.arms.push(m.arms[1].clone());
        m.arms[2].q = DVector::from_column_slice(q[2].as_slice());
        assert_eq!(count(&mut reg, &mut m), 0, "three-arm regulator allocated");
    }
}

/// The spatial cell's kinematics and the law of dimension 6 (one test with the controllers': the
/// allocation counter is global to the process).
fn spatial_kinematics_and_law_allocations() -> usize {
    use control::kinetostatic_filtering::same_for_both;
    use control::spatial::{SpatialCell, SpatialGrasp, SpatialKinematics, regulation_inputs};
    use control::{KinetostaticFiltering, Pair};
    use nalgebra::{Matrix6, SVector};
    let cell = SpatialCell::<6>::from_cell(&thesis_cell()).unwrap();
    let (mut ws, mut kin) = (cell.workspace(), SpatialKinematics::<6>::zeros());
    let q: Pair<6> = [
        SVector::<f64, 6>::new(1.5, -0.3, 0.4, 0.1, 0.8, 1.4),
        SVector::<f64, 6>::new(1.6, -0.2, 0.5, -0.1, 0.7, -1.5),
    ];
    let law = KinetostaticFiltering::new(
        same_for_both(Matrix6::identity() * 4000.0),
        same_for_both(Matrix6::identity() * 40.0),
        0.5,
    )
    .unwrap();
    cell.kinematics(&mut ws, &q, &mut kin);
    let grasp = SpatialGrasp::sticks_to_midpoint(&kin);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..20 {
        cell.kinematics(&mut ws, &q, &mut kin);
        let s = regulation_inputs(
            &kin,
            &q,
            &q,
            &grasp,
            3.0,
            &cell.gravity,
            &[SVector::zeros(); 2],
        );
        std::hint::black_box(law.torque(&s, &q).unwrap());
    }
    ALLOCATIONS.load(Ordering::SeqCst) - before
}
