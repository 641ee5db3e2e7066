//! Bad parameters and states give clear errors, never a panic.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use control::damped_least_squares::DampingSchedule;
use control::kinetostatic_filtering::same_for_both;
use control::{
    ControlError, Controller, Damping, InternalForceLoop, KinetostaticFiltering,
    TaskSpaceFiltering, ThesisGains,
};
use nalgebra::{DVector, Matrix3, Vector3, Vector6};
use ports::{ArmMeasurement, Measurement};

fn kp() -> [Matrix3<f64>; 2] {
    same_for_both(ThesisGains::joint_kp())
}
fn kd() -> [Matrix3<f64>; 2] {
    same_for_both(ThesisGains::joint_kd())
}

#[test]
fn gains_that_are_not_positive_definite_are_rejected() {
    let mut neg = ThesisGains::joint_kp();
    neg[(1, 1)] = -1.0;
    let mut asym = ThesisGains::joint_kp();
    asym[(0, 1)] = 100.0;
    let mut nan = ThesisGains::joint_kp();
    nan[(2, 2)] = f64::NAN;
    for bad in [neg, asym, nan, Matrix3::zeros()] {
        let e = KinetostaticFiltering::new([ThesisGains::joint_kp(), bad], kd(), 1.0).unwrap_err();
        assert!(
            matches!(e, ControlError::GainNotPositiveDefinite { name: "K_p", .. }),
            "{e}"
        );
        let e = KinetostaticFiltering::new(kp(), [bad, ThesisGains::joint_kd()], 1.0).unwrap_err();
        assert!(
            matches!(e, ControlError::GainNotPositiveDefinite { name: "K_d", .. }),
            "{e}"
        );
        let e = TaskSpaceFiltering::new([bad, bad], Damping::Joint(kd()), 1.0).unwrap_err();
        assert!(
            matches!(e, ControlError::GainNotPositiveDefinite { .. }),
            "{e}"
        );
    }
}

#[test]
fn alpha_outside_the_unit_interval_is_rejected() {
    for alpha in [-0.1, 1.0001, f64::NAN, f64::INFINITY] {
        let e = KinetostaticFiltering::new(kp(), kd(), alpha).unwrap_err();
        assert!(matches!(e, ControlError::AlphaOutOfRange(_)), "{e}");
        let e = TaskSpaceFiltering::new(ThesisGains::task_kp(), Damping::Joint(kd()), alpha)
            .unwrap_err();
        assert!(matches!(e, ControlError::AlphaOutOfRange(_)), "{e}");
    }
    assert!(KinetostaticFiltering::new(kp(), kd(), 0.0).is_ok());
    assert!(KinetostaticFiltering::new(kp(), kd(), 1.0).is_ok());
}

#[test]
fn negative_force_gain_is_rejected() {
    let e = InternalForceLoop::new(Matrix3::identity() * -3.5, Vector3::zeros()).unwrap_err();
    assert!(matches!(e, ControlError::NegativeForceGain(_)), "{e}");
    let e = InternalForceLoop::new(
        Matrix3::from_diagonal(&Vector3::new(1.0, -0.1, 1.0)),
        Vector3::zeros(),
    )
    .unwrap_err();
    assert!(matches!(e, ControlError::NegativeForceGain(_)), "{e}");
    assert!(InternalForceLoop::new(Matrix3::zeros(), Vector3::zeros()).is_ok());
    assert!(DampingSchedule::new(0.0, 0.1).is_err());
    assert!(DampingSchedule::new(0.1, -1.0).is_err());
}

/// A configuration of arm 1 with the elbow stretched (planar Jacobian singular).
fn stretched(cell: &control::PlanarCell) -> [Vector3<f64>; 2] {
    let q0 = start(cell);
    let ik = &cell.arms[0].ik;
    let cross = |q3: f64| {
        let q = [q0[0][0], q3, q0[0][2]];
        let (s, e, w) = (
            ik.shoulder_position(),
            ik.elbow_position(&q),
            ik.wrist_position(&q),
        );
        let (a, b) = (e - s, w - e);
        a.x * b.y - a.y * b.x
    };
    // Bisection on the sign change of the elbow cross product (q3 from −π to π).
    let (mut lo, mut hi) = (-3.0, 3.0);
    let mut best = (f64::INFINITY, 0.0);
    let n = 600;
    for k in 0..n {
        let (a, b) = (
            -3.0 + 6.0 * k as f64 / n as f64,
            -3.0 + 6.0 * (k + 1) as f64 / n as f64,
        );
        if cross(a).signum() != cross(b).signum() {
            // Prefer a stretched (not folded) elbow: links pointing the same way.
            let q = [q0[0][0], 0.5 * (a + b), q0[0][2]];
            let (s, e, w) = (
                ik.shoulder_position(),
                ik.elbow_position(&q),
                ik.wrist_position(&q),
            );
            let d = (e - s).dot(&(w - e));
            if d > 0.0 && (a.abs()) < best.0 {
                best = (a.abs(), a);
                (lo, hi) = (a, b);
            }
        }
    }
    assert!(best.0.is_finite());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cross(lo).signum() == cross(mid).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut q = q0;
    q[0][1] = 0.5 * (lo + hi);
    q
}

#[test]
fn singular_jacobian_is_reported_where_the_law_needs_its_inverse() {
    let cell = cell();
    let q0 = start(&cell);
    let q = stretched(&cell);
    let zero = [Vector3::zeros(); 2];
    let mut reg = compress_regulator(&cell, joint_law(0.5, None), &q0, OBJECT_MASS);
    let e = reg.torque_at(&q, &zero, &zero).unwrap_err();
    println!("{e}");
    match &e {
        ControlError::SingularJacobian {
            arm,
            q: qe,
            sigma_min,
            ..
        } => {
            assert_eq!(*arm, 0);
            assert!(*sigma_min < 1e-6);
            assert_eq!(qe.as_slice(), q[0].as_slice());
        }
        other => panic!("unexpected {other}"),
    }
    assert!(e.to_string().contains("σ_min"));
    // The operational-space law needs no inverse and carries on.
    let mut reg = compress_regulator(&cell, task_law(0.5, None), &q0, OBJECT_MASS);
    let tau = reg.torque_at(&q, &zero, &zero).unwrap();
    assert!(tau.iter().all(|t| t.iter().all(|x| x.is_finite())));
    assert!(reg.telemetry().sigma_min[0] < 1e-6);
}

#[test]
fn malformed_measurements_are_rejected() {
    let cell = cell();
    let q0 = start(&cell);
    let mut reg = compress_regulator(&cell, joint_law(1.0, None), &q0, OBJECT_MASS);
    let arm = |q: &[f64]| ArmMeasurement {
        q: DVector::from_column_slice(q),
        qd: DVector::zeros(q.len()),
        wrench: Vector6::zeros(),
        wrench_saturated: false,
    };
    let mut cmd = reg.new_command();
    let m = Measurement {
        time: 0.0,
        arms: vec![arm(q0[0].as_slice()), arm(&[0.0; 4])],
    };
    assert!(matches!(
        reg.update(&m, &mut cmd),
        Err(ControlError::DimensionMismatch {
            arm: 1,
            expected: 3,
            got: 4
        })
    ));
    let m = Measurement {
        time: 0.0,
        arms: vec![arm(&[f64::NAN, 0.0, 0.0]), arm(q0[1].as_slice())],
    };
    assert!(matches!(
        reg.update(&m, &mut cmd),
        Err(ControlError::NonFinite { arm: 0 })
    ));
}
