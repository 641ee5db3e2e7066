//! Unit quaternions, thesis §5.1: Shepperd's algorithm, the sign conventions, the
//! propagation rule (5.3).

mod common;

use common::*;
use cooperative::quaternion::*;
use nalgebra::{Matrix3, Quaternion, Unit, UnitQuaternion, Vector3, Vector4};
use proptest::prelude::*;

/// `q` and `p` represent the same rotation: equal up to sign.
fn same_up_to_sign(q: &UnitQuaternion<f64>, p: &UnitQuaternion<f64>) -> f64 {
    let (a, b) = (q.coords, p.coords);
    rel(&a, &b).min(rel(&a, &(-b)))
}

/// `Rot(r, π) = 2 r rᵀ − I`, built so that it is exactly symmetric in floating point.
fn half_turn(r: &Vector3<f64>) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            let delta = if i == j { 1.0 } else { 0.0 };
            m[(i, j)] = 2.0 * (r[i] * r[j]) - delta;
        }
    }
    m
}

/// Each branch is taken where its component dominates, and agrees with nalgebra's
/// conversion up to sign; the chosen component comes out positive.
#[test]
fn shepperd_takes_all_four_branches() {
    let cases = [
        (Vector3::new(0.3, -0.2, 0.1), ShepperdBranch::Scalar),
        (Vector3::new(2.9, 0.3, -0.2), ShepperdBranch::X),
        (Vector3::new(-0.1, -2.9, 0.4), ShepperdBranch::Y),
        (Vector3::new(0.2, 0.5, -3.0), ShepperdBranch::Z),
    ];
    for (scaled_axis, branch) in cases {
        let q_ref = UnitQuaternion::from_scaled_axis(scaled_axis);
        let r = *q_ref.to_rotation_matrix().matrix();
        assert_eq!(shepperd_branch(&r), branch, "{scaled_axis}");
        let q = shepperd(&r);
        assert!(same_up_to_sign(&q, &q_ref) < TOL, "{q} vs {q_ref}");
        let nalgebra_q = UnitQuaternion::from_matrix(&r);
        assert!(
            same_up_to_sign(&q, &nalgebra_q) < TOL,
            "{q} vs {nalgebra_q}"
        );
        let chosen = match branch {
            ShepperdBranch::Scalar => q.w,
            ShepperdBranch::X => q.i,
            ShepperdBranch::Y => q.j,
            ShepperdBranch::Z => q.k,
        };
        let max = q.coords.amax();
        assert!(chosen > 0.0 && chosen == max, "{branch:?}: {q}");
    }
}

/// At exactly π (`R` symmetric) `η = 0` and the axis is the one whose largest-magnitude
/// component is positive, whichever sign of the axis built `R`.
#[test]
fn shepperd_at_exactly_pi() {
    for r in [
        Vector3::new(0.6, -0.8, 0.0),
        Vector3::new(-0.6, 0.8, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
        Vector3::new(-2.0, 1.0, 2.0) / 3.0,
    ] {
        let m = half_turn(&r);
        assert_eq!(m, m.transpose());
        let q = shepperd(&m);
        assert_eq!(q.w, 0.0);
        let k = r.iamax();
        let expected = r * r[k].signum();
        assert!(rel(&q.imag(), &expected) < TOL, "{r}: {q}");
        assert!(q.imag()[q.imag().iamax()] > 0.0);
    }
}

proptest! {
    /// Shepperd agrees with nalgebra up to sign and round-trips through the matrix.
    #[test]
    fn shepperd_matches_nalgebra(q_ref in rotation()) {
        let r = *q_ref.to_rotation_matrix().matrix();
        let q = shepperd(&r);
        prop_assert!(same_up_to_sign(&q, &q_ref) < TOL);
        prop_assert!(same_up_to_sign(&q, &UnitQuaternion::from_matrix(&r)) < TOL);
        prop_assert!(rel(q.to_rotation_matrix().matrix(), &r) < TOL);
    }

    /// `canonical` picks `η ≥ 0` and keeps the rotation; `half_rotation` squared is it.
    #[test]
    fn canonical_and_half_rotation(q in rotation(), flip in any::<bool>()) {
        let input = if flip { UnitQuaternion::new_unchecked(-q.into_inner()) } else { q };
        let c = canonical(&input);
        prop_assert!(c.w >= 0.0);
        prop_assert!(same_up_to_sign(&c, &q) < TOL);
        prop_assert_eq!(c, canonical(&q));
        let h = half_rotation(&input);
        prop_assert!(rel(&(h * h).coords, &c.coords) < TOL);
        prop_assert!((h.angle() - 0.5 * c.angle()).abs() < TOL);
    }

    /// (5.3): `η̇ = −½ εᵀω`, `ε̇ = ½ (ηI − S(ε)) ω` is `½ {0, ω} ⊗ q`, is tangent to the
    /// unit sphere, and is the derivative of `propagate`.
    #[test]
    fn propagation_rule(q in rotation(), w in vec3(3.0)) {
        let rate = quaternion_rate(&q, &w);
        let reference = Quaternion::from_parts(0.0, w) * q.into_inner() * 0.5;
        prop_assert!(rel(&rate.coords, &reference.coords) < TOL);
        prop_assert!(rate.coords.dot(&q.coords).abs() < TOL);
        let h = 1e-5;
        let fd: Vector4<f64> =
            (propagate(&q, &w, h).coords - propagate(&q, &w, -h).coords) / (2.0 * h);
        prop_assert!(rel(&fd, &rate.coords) < 1e-9, "{fd} vs {}", rate.coords);
    }

    /// `propagate` integrates `Ṙ = S(ω) R` exactly for constant `ω`.
    #[test]
    fn propagate_matches_rotation_kinematics(q in rotation(), w in vec3(3.0), dt in 0.0..0.5f64) {
        let expected = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(w),
            w.norm() * dt,
        ) * q;
        prop_assert!(same_up_to_sign(&propagate(&q, &w, dt), &expected) < TOL);
    }
}
