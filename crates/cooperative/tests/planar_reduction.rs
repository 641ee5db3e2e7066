//! Planar reductions (6.1)–(6.3) and the projection of spatial poses on the plane of
//! motion, checked against the spatial definitions.

mod common;

use common::*;
use cooperative::absolute_pose::absolute_pose;
use cooperative::orientation_error::quaternion_error;
use cooperative::planar::*;
use cooperative::relative_pose::relative_pose;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector2, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// The cell of design §4: planar `x` is `+y_W`, planar `y` is `+z_W`, normal `+x_W`.
fn cell_plane() -> PlanarFrame {
    PlanarFrame::new(Vector3::zeros(), Vector3::y(), Vector3::z()).unwrap()
}

/// A frame with an orthonormal pair built from two random vectors.
fn plane_from(a: Vector3<f64>, b: Vector3<f64>, o: Vector3<f64>) -> PlanarFrame {
    let x = (a + Vector3::new(1e-3, 0.0, 0.0)).normalize();
    let y = (b - x * x.dot(&b)).normalize();
    PlanarFrame::new(o, x, y).unwrap()
}

/// A pose in the plane: at planar `(x, y)`, rotated by `ϑ` about the normal from a
/// reference orientation whose measured axis lies along planar `x̂`.
fn in_plane(
    frame: &PlanarFrame,
    base: &UnitQuaternion<f64>,
    x: f64,
    y: f64,
    theta: f64,
) -> Isometry3<f64> {
    let n = Unit::new_normalize(frame.normal());
    Isometry3::from_parts(
        Translation3::from(frame.origin() + frame.x_axis() * x + frame.y_axis() * y),
        UnitQuaternion::from_axis_angle(&n, theta) * base,
    )
}

#[test]
fn planar_frame_rejects_skewed_or_degenerate_axes() {
    assert!(
        PlanarFrame::new(Vector3::zeros(), Vector3::x(), Vector3::new(0.1, 1.0, 0.0)).is_none()
    );
    assert!(PlanarFrame::new(Vector3::zeros(), Vector3::zeros(), Vector3::y()).is_none());
    let f = PlanarFrame::new(Vector3::zeros(), Vector3::x() * 2.0, Vector3::y() * 3.0).unwrap();
    assert_eq!(f.normal(), Vector3::z());
}

/// In the cell, an end-effector at `W(0.3, 1.2, 0.5)` whose `z` axis points along
/// `cos ϑ y_W + sin ϑ z_W` has planar pose `(1.2, 0.5, ϑ)`; measuring `−z` adds π.
#[test]
fn planar_pose_in_the_cell() {
    let plane = cell_plane();
    // Rot(x, −π/2) maps z to y_W: the reference orientation at ϑ = 0.
    let base = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2);
    for theta in [-3.0, -FRAC_PI_2, 0.0, 0.7, FRAC_PI_2, 3.0] {
        let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), theta) * base;
        let x = Isometry3::from_parts(Translation3::new(0.3, 1.2, 0.5), q);
        let p = planar_pose(&x, &plane, EeAxis::Z);
        assert!((p.x - 1.2).abs() < TOL && (p.y - 0.5).abs() < TOL);
        assert!((p.theta - theta).abs() < TOL, "{theta}: {}", p.theta);
        let m = planar_pose(&x, &plane, EeAxis::NegZ);
        assert!((unwrap_angle(m.theta, theta + PI) - (theta + PI)).abs() < TOL);
    }
}

#[test]
fn unwrap_angle_picks_the_nearest_representative() {
    assert!((unwrap_angle(-PI + 0.1, 3.0) - (PI + 0.1)).abs() < TOL);
    assert!((unwrap_angle(0.2, 4.0 * PI) - (4.0 * PI + 0.2)).abs() < 1e-12);
    let u = unwrap_angle(PI, 0.0);
    assert!((-PI..PI).contains(&u), "{u}");
}

/// The start of task 1, eq. (6.6): `ϑ_a0 = π/2`, `ϑ_r0 = π` give `ϑ_1 = 0`, `ϑ_2 = π`,
/// `p_{1,2} = p_a0 ∓ ½ p_r0`, and back.
#[test]
fn thesis_start_configuration_round_trip() {
    let c = PlanarCooperative {
        p_a: Vector2::new(1.3032, 0.0717),
        theta_a: FRAC_PI_2,
        p_r: Vector2::new(0.0984, 0.0),
        theta_r: PI,
    };
    let (p1, p2) = planar_poses_from_cooperative(&c);
    assert!(p1.theta.abs() < TOL && (p2.theta - PI).abs() < TOL);
    assert!((p1.x - (1.3032 - 0.0492)).abs() < TOL && (p2.x - (1.3032 + 0.0492)).abs() < TOL);
    let back = planar_cooperative(&p1, &p2);
    assert!(rel(&back.p_a, &c.p_a) < TOL && rel(&back.p_r, &c.p_r) < TOL);
    assert!((back.theta_a - c.theta_a).abs() < TOL && (back.theta_r - c.theta_r).abs() < TOL);
}

proptest! {
    /// For in-plane poses with `|ϑ_2 − ϑ_1| < π`, (6.1) is the planar image of the
    /// spatial (2.26)–(2.30); (6.2) is the quaternion of `R_a` about the normal, and (6.3)
    /// is the normal component of the spatial quaternion error.
    #[test]
    fn planar_variables_match_the_spatial_ones(
        a in vec3(1.0), b in vec3(1.0), o in vec3(1.0), base in rotation(),
        p1 in prop::array::uniform2(-1.0..1.0f64), p2 in prop::array::uniform2(-1.0..1.0f64),
        t1 in -PI..PI, dt in -3.0..3.0f64, t_d in -PI..PI,
    ) {
        let plane = plane_from(a, b, o);
        // Make the measured EE axis (x) lie along planar x̂ at ϑ = 0.
        let align = UnitQuaternion::rotation_between(&(base * Vector3::x()), plane.x_axis())
            .unwrap_or_else(UnitQuaternion::identity);
        let base = align * base;
        let t2 = t1 + dt;
        let x1 = in_plane(&plane, &base, p1[0], p1[1], t1);
        let x2 = in_plane(&plane, &base, p2[0], p2[1], t2);
        let pp1 = planar_pose(&x1, &plane, EeAxis::X);
        let pp2 = planar_pose(&x2, &plane, EeAxis::X);
        prop_assert!((pp1.theta - t1).abs() < 1e-9);
        let pp2 = PlanarPose { theta: unwrap_angle(pp2.theta, t2), ..pp2 };
        prop_assert!((pp2.theta - t2).abs() < 1e-9);
        let c = planar_cooperative(&pp1, &pp2);

        let xa = absolute_pose(&x1, &x2);
        let pa = planar_pose(&xa, &plane, EeAxis::X);
        prop_assert!(rel(&pa.position(), &c.p_a) < TOL);
        prop_assert!((unwrap_angle(pa.theta, c.theta_a) - c.theta_a).abs() < 1e-9);
        let pr = plane.project(&(x2.translation.vector - x1.translation.vector + plane.origin()));
        prop_assert!(rel(&pr, &c.p_r) < TOL);
        let n = plane.normal();
        let r_r1 = relative_pose(&x1, &x2).rotation;
        let scaled = x1.rotation * r_r1.scaled_axis();
        prop_assert!(rel(&scaled, &(n * c.theta_r)) < 1e-9);

        // (6.2)–(6.3): R_a, R_a,d rotate about n by ϑ_a, ϑ_a,d from `base`.
        let (eta, eps) = planar_quaternion(c.theta_a);
        let qa_rel = UnitQuaternion::from_axis_angle(&Unit::new_normalize(n), c.theta_a);
        prop_assert!((qa_rel.w - eta).abs() < TOL && rel(&qa_rel.imag(), &(n * eps)) < TOL);
        let qa = qa_rel * base;
        let qa_d = UnitQuaternion::from_axis_angle(&Unit::new_normalize(n), t_d) * base;
        prop_assert!(qa.angle_to(&xa.rotation) < 1e-9);
        let e = quaternion_error(&qa, &qa_d);
        prop_assert!(rel(&e, &(n * planar_orientation_error(c.theta_a, t_d))) < TOL);
    }
}
