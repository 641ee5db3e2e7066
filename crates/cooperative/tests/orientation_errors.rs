//! Orientation and pose errors: the quaternion error with ⚠ the textbook sign
//! (digest §8), its planar reduction (6.3), the CLIK errors (3.3)–(3.4).

mod common;

use common::*;
use cooperative::orientation_error::*;
use cooperative::planar::planar_orientation_error;
use cooperative::quaternion::propagate;
use cooperative::relative_pose::{relative_pose, relative_position};
use nalgebra::{Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

fn unit(v: Vector3<f64>) -> Unit<Vector3<f64>> {
    Unit::new_normalize(v + Vector3::new(1e-3, 0.0, 0.0))
}

proptest! {
    /// `ε̃` is the vector part of `Q_d ⊗ Q*`, so `|ε̃| = sin(ϑ̃/2)` with `ϑ̃` the angle of
    /// `R_d Rᵀ`: zero iff the frames coincide. The sign of either quaternion does not
    /// change whether it is zero.
    #[test]
    fn quaternion_error_is_zero_iff_frames_coincide(q in rotation(), q_d in rotation()) {
        let e = quaternion_error(&q, &q_d);
        let reference = (q_d * q.inverse()).imag();
        prop_assert!(rel(&e, &reference) < TOL);
        let angle = q.angle_to(&q_d);
        prop_assert!((e.norm() - (0.5 * angle).sin()).abs() < TOL);
        prop_assert!(quaternion_error(&q, &q).norm() < TOL);
        let minus_q = UnitQuaternion::new_unchecked(-q.into_inner());
        prop_assert!(quaternion_error(&q, &minus_q).norm() < TOL);
    }

    /// The shortest-way error does not depend on the quaternion signs and equals
    /// `r̃ sin(ϑ̃/2)` with `ϑ̃ ∈ [0, π]` the angle of `R_d Rᵀ`.
    #[test]
    fn shortest_quaternion_error(q in rotation(), q_d in rotation(), f1 in any::<bool>(), f2 in any::<bool>()) {
        let flip = |q: &UnitQuaternion<f64>, f: bool| {
            if f { UnitQuaternion::new_unchecked(-q.into_inner()) } else { *q }
        };
        let e = quaternion_error_shortest(&flip(&q, f1), &flip(&q_d, f2));
        let scaled = (q_d * q.inverse()).scaled_axis();
        let angle = scaled.norm();
        let expected = scaled * ((0.5 * angle).sin() / angle);
        prop_assert!(rel(&e, &expected) < TOL, "{e} vs {expected}");
        if q.coords.dot(&q_d.coords) >= 0.0 {
            prop_assert_eq!(quaternion_error_shortest(&q, &q_d), quaternion_error(&q, &q_d));
        }
    }

    /// Planar case: rotations about a common normal `n` by `ϑ`, `ϑ_d` give
    /// `ε̃ = sin((ϑ_d − ϑ)/2) n`, eq. (6.3) — ⚠ the printed (5.15) gives the opposite.
    #[test]
    fn planar_quaternion_error_is_sine_of_half_difference(
        n in vec3(1.0), theta in -PI..PI, theta_d in -PI..PI,
    ) {
        let n = unit(n);
        let q = UnitQuaternion::from_axis_angle(&n, theta);
        let q_d = UnitQuaternion::from_axis_angle(&n, theta_d);
        let e = quaternion_error(&q, &q_d);
        let expected = n.into_inner() * (0.5 * (theta_d - theta)).sin();
        prop_assert!(rel(&e, &expected) < TOL, "{e} vs {expected}");
        prop_assert!(rel(&e, &(n.into_inner() * planar_orientation_error(theta, theta_d))) < TOL);
        // The printed (5.15), −η ε_d + η_d ε + S(ε_d) ε, is exactly the opposite.
        let printed = -q_d.imag() * q.w + q.imag() * q_d.w + q_d.imag().cross(&q.imag());
        prop_assert!(rel(&printed, &(-expected)) < TOL);
    }

    /// Restoring: with `ω = k ε̃`, `η̃ = η η_d + εᵀε_d` grows at `½ k |ε̃|²` (derived from
    /// `Q̃̇ = −½ Q̃ ⊗ {0, ω}`), so the angle to the desired frame shrinks.
    #[test]
    fn quaternion_error_is_restoring(q in rotation(), q_d in rotation()) {
        prop_assume!(q.angle_to(&q_d) > 1e-3);
        let k = 2.0;
        let w = quaternion_error(&q, &q_d) * k;
        let eta_tilde = |q: &UnitQuaternion<f64>| (q_d * q.inverse()).w;
        let h = 1e-6;
        let fd = (eta_tilde(&propagate(&q, &w, h)) - eta_tilde(&propagate(&q, &w, -h))) / (2.0 * h);
        let e = quaternion_error(&q, &q_d);
        prop_assert!((fd - 0.5 * k * e.norm_squared()).abs() < 1e-8);
        // Closed loop from the short-way hemisphere (η̃ > 0): monotone convergence.
        let q_d = if eta_tilde(&q) < 0.0 { UnitQuaternion::new_unchecked(-q_d.into_inner()) } else { q_d };
        let mut x = q;
        let mut last = x.angle_to(&q_d);
        for _ in 0..3000 {
            x = propagate(&x, &(quaternion_error(&x, &q_d) * 10.0), 1e-3);
            let now = x.angle_to(&q_d);
            prop_assert!(now <= last + 1e-15);
            last = now;
        }
        prop_assert!(last < 1e-4, "{last}");
    }

    /// CLIK error `½ Σ n × n_d = r̃ sin ϑ̃` with `R_d Rᵀ = Rot(r̃, ϑ̃)`, eqs. (3.3)–(3.4);
    /// in the planar case `sin(ϑ_d − ϑ) n`.
    #[test]
    fn clik_axis_error(q in rotation(), q_d in rotation(), n in vec3(1.0), a in -PI..PI, b in -PI..PI) {
        let e = axis_error(q.to_rotation_matrix().matrix(), q_d.to_rotation_matrix().matrix());
        // r̃ sin ϑ̃ = 2 η̃ ε̃ with {η̃, ε̃} = Q_d ⊗ Q* (accurate up to ϑ̃ = π).
        let q_tilde = q_d * q.inverse();
        let expected = q_tilde.imag() * (2.0 * q_tilde.w);
        prop_assert!(rel(&e, &expected) < TOL, "{e} vs {expected}");
        let n = unit(n);
        let ra = UnitQuaternion::from_axis_angle(&n, a).to_rotation_matrix();
        let rb = UnitQuaternion::from_axis_angle(&n, b).to_rotation_matrix();
        let planar = axis_error(ra.matrix(), rb.matrix());
        prop_assert!(rel(&planar, &(n.into_inner() * (b - a).sin())) < TOL);
    }

    /// (5.13)–(5.14) and (3.3)–(3.4) assembled from poses, relative references in frame 1;
    /// the relative quaternion error equals (5.15) written with base-frame vectors
    /// `ε_r = R_1 ε_r¹` (textbook sign).
    #[test]
    fn absolute_and_relative_errors(
        x_a in pose(), x_a_d in pose(), x1 in pose(), x2 in pose(), rel_d in pose(),
    ) {
        let e_a = absolute_error(&x_a, &x_a_d);
        let dp = x_a_d.translation.vector - x_a.translation.vector;
        prop_assert!(rel(&e_a, &six(&dp, &quaternion_error(&x_a.rotation, &x_a_d.rotation))) < TOL);

        let rel_pose = relative_pose(&x1, &x2);
        let q1 = x1.rotation;
        let e_r = relative_error(&q1, &rel_pose, &rel_d);
        let dp_r = q1 * rel_d.translation.vector - relative_position(&x1, &x2);
        let (eta, eps) = (rel_pose.rotation.w, q1 * rel_pose.rotation.imag());
        let (eta_d, eps_d) = (rel_d.rotation.w, q1 * rel_d.rotation.imag());
        let textbook = eps_d * eta - eps * eta_d - eps_d.cross(&eps);
        prop_assert!(rel(&e_r, &six(&dp_r, &textbook)) < TOL, "{e_r}");
        prop_assert!(relative_error(&q1, &rel_pose, &rel_pose).norm() < TOL);

        let e_r_clik = relative_error_clik(&q1, &rel_pose, &rel_d);
        let frame1 = axis_error(
            rel_pose.rotation.to_rotation_matrix().matrix(),
            rel_d.rotation.to_rotation_matrix().matrix(),
        );
        prop_assert!(rel(&e_r_clik, &six(&dp_r, &(q1 * frame1))) < TOL);
        let e_a_clik = absolute_error_clik(&x_a, &x_a_d);
        prop_assert!(rel(&e_a_clik.fixed_rows::<3>(0).into_owned(), &dp) < TOL);
        prop_assert!(absolute_error_clik(&x_a, &x_a).norm() < TOL);
    }
}

/// The CLIK error also vanishes at `ϑ̃ = π` (a documented limitation of (3.3)), the
/// quaternion error does not.
#[test]
fn clik_error_vanishes_at_half_turn_but_quaternion_error_does_not() {
    let q = UnitQuaternion::identity();
    let q_d = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI);
    let e = axis_error(
        q.to_rotation_matrix().matrix(),
        q_d.to_rotation_matrix().matrix(),
    );
    assert!(e.norm() < 1e-15);
    assert!((quaternion_error(&q, &q_d) - Vector3::z()).norm() < TOL);
}
