//! Absolute, relative and symmetric pose variables, eqs. (2.26)–(2.36), (2.49), (3.5),
//! including the behaviour of `R_a` as the relative rotation tends to π.

mod common;

use common::*;
use cooperative::Grasp;
use cooperative::absolute_pose::*;
use cooperative::kinetostatics::object_twist;
use cooperative::relative_pose::*;
use cooperative::symmetric_pose::symmetric_pose;
use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// `Rot(r, π) = 2 r rᵀ − I`, exactly symmetric in floating point.
fn half_turn(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| 2.0 * (r[i] * r[j]) - if i == j { 1.0 } else { 0.0 })
}

proptest! {
    /// `p_a` is the midpoint; `R_a` is the midpoint of the geodesic from `R_1` to `R_2`:
    /// `R_1ᵀ R_a = R_aᵀ R_2 = Rot(r²¹, ϑ_21/2)`, whose square is `R_r¹`, eq. (2.27).
    #[test]
    fn absolute_pose_is_the_geodesic_midpoint(x1 in pose(), x2 in pose()) {
        let xa = absolute_pose(&x1, &x2);
        let pa = (x1.translation.vector + x2.translation.vector) * 0.5;
        prop_assert!(rel(&xa.translation.vector, &pa) < TOL);
        let h1 = x1.rotation.inverse() * xa.rotation;
        let h2 = xa.rotation.inverse() * x2.rotation;
        prop_assert!(h1.angle_to(&h2) < 1e-12);
        prop_assert!((h1 * h1).angle_to(&(x1.rotation.inverse() * x2.rotation)) < 1e-12);
        let theta21 = x1.rotation.angle_to(&x2.rotation);
        prop_assert!((x1.rotation.angle_to(&xa.rotation) - 0.5 * theta21).abs() < 1e-12);
        // Away from π the midpoint does not depend on which arm is called 1.
        if theta21 < PI - 1e-6 {
            prop_assert!(absolute_orientation(&x2.rotation, &x1.rotation).angle_to(&xa.rotation) < 1e-12);
        }
    }

    /// The thesis' path (Shepperd on `R_1ᵀ R_2`, matrices) gives the same `R_a`.
    #[test]
    fn matrix_and_quaternion_paths_agree(q1 in rotation(), q2 in rotation()) {
        prop_assume!(q1.angle_to(&q2) < PI - 1e-6);
        let ra = absolute_rotation(q1.to_rotation_matrix().matrix(), q2.to_rotation_matrix().matrix());
        prop_assert!(rel(&ra, absolute_orientation(&q1, &q2).to_rotation_matrix().matrix()) < TOL);
    }

    /// (2.28)–(2.30), and the inverse map recovers both poses.
    #[test]
    fn relative_pose_and_round_trip(x1 in pose(), x2 in pose()) {
        let rp = relative_pose(&x1, &x2);
        let pr = x2.translation.vector - x1.translation.vector;
        prop_assert!(rel(&relative_position(&x1, &x2), &pr) < TOL);
        prop_assert!(rel(&rp.translation.vector, &(x1.rotation.inverse() * pr)) < TOL);
        prop_assert!(rp.rotation.angle_to(&(x1.rotation.inverse() * x2.rotation)) < TOL);
        let (y1, y2) = poses_from_cooperative(&absolute_pose(&x1, &x2), &rp);
        prop_assert!(rel(&y1.to_homogeneous(), &x1.to_homogeneous()) < TOL);
        prop_assert!(rel(&y2.to_homogeneous(), &x2.to_homogeneous()) < TOL);
    }

    /// (3.5) is the derivative of `p_r = R_1 p_r¹` and of `R_2 = R_1 R_r¹` (central
    /// difference).
    #[test]
    fn relative_twist_from_frame1_is_a_derivative(
        x1 in pose(), rel0 in pose(), w1 in vec3(2.0), pd_r1 in vec3(1.0), w_r1 in vec3(2.0),
    ) {
        let at = |t: f64| {
            let q1 = UnitQuaternion::from_scaled_axis(w1 * t) * x1.rotation;
            let p_r1 = rel0.translation.vector + pd_r1 * t;
            let r_r1 = UnitQuaternion::from_scaled_axis(w_r1 * t) * rel0.rotation;
            (q1, q1 * p_r1, q1 * r_r1)
        };
        let h = 1e-5;
        let (q1m, prm, q2m) = at(-h);
        let (q1p, prp, q2p) = at(h);
        let v_r = relative_twist_from_frame1(&x1.rotation, &w1, &rel0.translation.vector, &pd_r1, &w_r1);
        let fd_lin = (prp - prm) / (2.0 * h);
        let fd_ang = angular_velocity_fd(&q2m, &q2p, h) - angular_velocity_fd(&q1m, &q1p, h);
        prop_assert!(rel(&v_r, &six(&fd_lin, &fd_ang)) < 1e-8, "{v_r} vs {fd_lin} {fd_ang}");
    }

    /// (2.49): with sticks rigidly attached to the end-effectors, `v_ext` and `v_int` of
    /// (2.23) are the derivatives of `p_ext`, `p_int` and the angular velocities of
    /// `R_int = R_1 R_int¹`; the undeformed grasp has `p_ext = C`, `p_int = 0`.
    #[test]
    fn symmetric_pose_variables_integrate_the_object_twists(
        x1 in pose(), x2 in pose(), s1 in vec3(0.5), s2 in vec3(0.5), v1 in vec6(1.0), v2 in vec6(1.0),
    ) {
        let at = |t: f64| {
            let (y1, y2) = (moved(&x1, &v1, t), moved(&x2, &v2, t));
            (y1, y2, symmetric_pose(&y1, &y2, &Grasp::from_sticks(&y1, &y2, &s1, &s2)))
        };
        let h = 1e-5;
        let (y1m, _, sm) = at(-h);
        let (y1p, _, sp) = at(h);
        let g = Grasp::from_sticks(&x1, &x2, &s1, &s2);
        let v_o = object_twist(&g, &stack6(&v1, &v2));
        let fd_ext = (sp.p_ext - sm.p_ext) / (2.0 * h);
        let fd_int = (sp.p_int - sm.p_int) / (2.0 * h);
        prop_assert!(rel(&fd_ext, &v_o.fixed_rows::<3>(0).into_owned()) < 1e-8);
        prop_assert!(rel(&fd_int, &v_o.fixed_rows::<3>(6).into_owned()) < 1e-8);
        let w_int = angular_velocity_fd(&(y1m.rotation * sm.r_int1), &(y1p.rotation * sp.r_int1), h)
            - angular_velocity_fd(&y1m.rotation, &y1p.rotation, h);
        prop_assert!(rel(&w_int, &v_o.fixed_rows::<3>(9).into_owned()) < 1e-8);

        let c = (x1.translation.vector + x2.translation.vector) * 0.5 + s1;
        let g0 = Grasp::from_positions(&x1.translation.vector, &x2.translation.vector, &c);
        let s = symmetric_pose(&x1, &x2, &g0);
        prop_assert!(rel(&s.p_ext, &c) < TOL);
        prop_assert!(s.p_int.norm() < TOL);
        prop_assert!(s.r_ext.angle_to(&absolute_orientation(&x1.rotation, &x2.rotation)) < TOL);
    }

    /// `absolute_angular_velocity` is the derivative of `R_a`; eq. (2.33),
    /// `ω_a = ½ (ω_1 + ω_2)`, agrees with it when the relative motion is about the
    /// relative rotation axis.
    #[test]
    fn absolute_angular_velocity_is_the_derivative_of_ra(
        q1 in rotation(), q2 in rotation(), w1 in vec3(2.0), w2 in vec3(2.0), s in -2.0..2.0f64,
    ) {
        prop_assume!(q1.angle_to(&q2) < PI - 1e-3);
        let h = 1e-6;
        let ra = |w1: &Vector3<f64>, w2: &Vector3<f64>, t: f64| {
            absolute_orientation(
                &(UnitQuaternion::from_scaled_axis(w1 * t) * q1),
                &(UnitQuaternion::from_scaled_axis(w2 * t) * q2),
            )
        };
        let fd = angular_velocity_fd(&ra(&w1, &w2, -h), &ra(&w1, &w2, h), h);
        let exact = absolute_angular_velocity(&q1, &q2, &w1, &w2);
        prop_assert!(rel(&fd, &exact) < 1e-7, "{fd} vs {exact}");
        // Relative angular velocity along the relative axis (base frame R_1 r²¹).
        let axis = q1 * (q1.inverse() * q2).scaled_axis();
        let w2_parallel = w1 + axis * s;
        let exact = absolute_angular_velocity(&q1, &q2, &w1, &w2_parallel);
        prop_assert!(rel(&exact, &((w1 + w2_parallel) * 0.5)) < 1e-12);
    }
}

/// A concrete case where eq. (2.33) is not the derivative of `R_a`: relative rotation
/// π/2 about `z`, relative angular velocity about `x`. With `R_h = Rot(z, π/4)` and
/// `ω_r¹ = x̂`, `ω_h = (I + R_h)⁻¹ x̂ = ½ (x̂ − tan(π/8) ẑ × x̂) = ½ (x̂ − tan(π/8) ŷ)`,
/// so `ω_a = ω_h` differs from `½ x̂` by `½ tan(π/8)` along `−y`.
#[test]
fn thesis_absolute_angular_velocity_is_approximate() {
    let q1 = UnitQuaternion::identity();
    let q2 = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2);
    let w = absolute_angular_velocity(&q1, &q2, &Vector3::zeros(), &Vector3::x());
    let expected = Vector3::new(0.5, -0.5 * (PI / 8.0).tan(), 0.0);
    assert!(rel(&w, &expected) < TOL, "{w}");
}

/// Approaching `ϑ_21 = π` from below about a fixed axis `r`, `R_a = R_1 Rot(r, ϑ_21/2)`
/// to machine precision: no loss of accuracy, and the limit is `R_1 Rot(r, π/2)`.
#[test]
fn absolute_orientation_is_continuous_up_to_pi() {
    let q1 = UnitQuaternion::from_scaled_axis(Vector3::new(0.4, -1.1, 0.7));
    let r = Unit::new_normalize(Vector3::new(-0.3, 0.5, 0.8));
    for k in 1..=15 {
        let theta = PI - 10f64.powi(-k);
        let q2 = q1 * UnitQuaternion::from_axis_angle(&r, theta);
        let qa = absolute_orientation(&q1, &q2);
        let expected = q1 * UnitQuaternion::from_axis_angle(&r, 0.5 * theta);
        assert!(qa.angle_to(&expected) < 1e-12, "k = {k}");
        let ra = absolute_rotation(
            q1.to_rotation_matrix().matrix(),
            q2.to_rotation_matrix().matrix(),
        );
        let d = rel(&ra, expected.to_rotation_matrix().matrix());
        assert!(d < TOL, "k = {k}: {d}");
    }
}

/// At exactly `ϑ_21 = π` both midpoints `R_1 Rot(±r, π/2)` are valid; the function
/// returns the one whose axis has its largest-magnitude component positive, whatever
/// the sign of the input quaternion or of the axis used to build `R_2`. Approaching from
/// the two sides gives the two midpoints (the branch cut is inherent).
#[test]
fn absolute_orientation_at_exactly_pi() {
    // r has its largest component along −y: the canonical axis is −r.
    let r = Vector3::new(0.6, -0.8, 0.0);
    let canonical_axis = Unit::new_normalize(-r);
    let expected = UnitQuaternion::from_axis_angle(&canonical_axis, FRAC_PI_2);

    // Quaternion path, η exactly zero: R_1 = I, R_2 = {0, ±r}.
    let q1 = UnitQuaternion::identity();
    for sign in [1.0, -1.0] {
        let q2 = UnitQuaternion::new_unchecked(nalgebra::Quaternion::from_parts(0.0, r * sign));
        let qa = absolute_orientation(&q1, &q2);
        assert!(qa.angle_to(&expected) < TOL, "sign {sign}: {qa}");
        assert!((qa * qa).angle_to(&q2) < TOL);
    }

    // Matrix path, R_1ᵀ R_2 exactly symmetric: R_1 a signed permutation (exact products).
    let p = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    for axis in [r, -r] {
        let r2 = p * half_turn(&axis);
        assert_eq!(p.transpose() * r2, half_turn(&axis));
        let ra = absolute_rotation(&p, &r2);
        assert!(
            rel(&ra, &(p * expected.to_rotation_matrix().matrix())) < TOL,
            "{ra}"
        );
    }

    // One-sided limits: about r from below → Rot(r, π/2); past π about r is below π
    // about −r → Rot(−r, π/2).
    let ur = Unit::new_normalize(r);
    let eps = 1e-9;
    let below = absolute_orientation(&q1, &UnitQuaternion::from_axis_angle(&ur, PI - eps));
    let above = absolute_orientation(&q1, &UnitQuaternion::from_axis_angle(&ur, PI + eps));
    assert!(below.angle_to(&UnitQuaternion::from_axis_angle(&ur, FRAC_PI_2)) < 1e-8);
    assert!(above.angle_to(&UnitQuaternion::from_axis_angle(&(-ur), FRAC_PI_2)) < 1e-8);
    assert!(above.angle_to(&expected) < 1e-8);

    // With a generic R_1 the rounding of η picks one side; either way R_a is a proper
    // rotation and one of the two midpoints.
    let q1 = UnitQuaternion::from_scaled_axis(Vector3::new(0.3, 0.2, -0.9));
    let q2 = q1 * UnitQuaternion::from_axis_angle(&ur, PI);
    let qa = absolute_orientation(&q1, &q2);
    assert!((qa.into_inner().norm() - 1.0).abs() < TOL);
    let d_plus = qa.angle_to(&(q1 * UnitQuaternion::from_axis_angle(&ur, FRAC_PI_2)));
    let d_minus = qa.angle_to(&(q1 * UnitQuaternion::from_axis_angle(&(-ur), FRAC_PI_2)));
    assert!(d_plus.min(d_minus) < 1e-12, "{d_plus} {d_minus}");
}
