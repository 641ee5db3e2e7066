//! Orientation and pose errors: the quaternion errors of the regulators, eqs. (5.12)–(5.15)
//! with ⚠ the textbook sign, and the CLIK errors (3.3)–(3.4).
//!
//! Every error here is a base-frame vector that points from the actual toward the
//! desired orientation: `K e` used as an angular velocity (or a moment) is restoring.

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3, Vector6};

/// Quaternion orientation error `ε̃ = η ε_d − η_d ε − S(ε_d) ε`, the vector part of
/// `Q_d ⊗ Q*` (the rotation `R_d Rᵀ`, base frame).
///
/// ⚠ Eq. (5.15) prints the opposite sign; this is the textbook form, which reduces to
/// eq. (6.3), `ε̃ = sin(ϑ̃/2)` with `ϑ̃ = ϑ_d − ϑ`, about the normal of a planar motion.
/// It is zero if and only if the frames coincide. It is odd in the sign of either
/// quaternion: the caller keeps `q` and `q_d` in the same hemisphere
/// (`η η_d + εᵀε_d ≥ 0`) for the error to point the short way.
pub fn quaternion_error(q: &UnitQuaternion<f64>, q_d: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (eta, eps) = (q.w, q.imag());
    let (eta_d, eps_d) = (q_d.w, q_d.imag());
    eps_d * eta - eps * eta_d - eps_d.cross(&eps)
}

/// [`quaternion_error`] along the shorter way: the sign of `Q_d ⊗ Q*` is chosen with
/// `η̃ = η η_d + εᵀε_d ≥ 0`, so the result does not depend on the signs of `q`, `q_d`.
///
/// Use it when the two quaternions come from independent sources (a trajectory
/// generator and forward kinematics) and may lie in opposite hemispheres; there the
/// plain error would point the long way round. It equals `r̃ sin(ϑ̃/2)` with
/// `R_d Rᵀ = Rot(r̃, ϑ̃)`, `ϑ̃ ∈ [0, π]`.
pub fn quaternion_error_shortest(
    q: &UnitQuaternion<f64>,
    q_d: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    let e = quaternion_error(q, q_d);
    if q.coords.dot(&q_d.coords) < 0.0 {
        -e
    } else {
        e
    }
}

/// Relative quaternion error `ε̃_r` of eq. (5.15) (⚠ textbook sign), with the relative
/// orientations given in frame 1 and the vector parts mapped to the base frame,
/// `ε_r = R_1 ε_r¹`, `ε_r,d = R_1 ε_r,d¹`, eq. (5.8). Equals `R_1 ε̃(R_r¹, R_r,d¹)`.
pub fn relative_quaternion_error(
    q1: &UnitQuaternion<f64>,
    q_r1: &UnitQuaternion<f64>,
    q_r1_d: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    q1 * quaternion_error(q_r1, q_r1_d)
}

/// Absolute error of the regulators, eq. (5.13): `e_a = [p_a,d − p_a; ε̃_a]`.
pub fn absolute_error(x_a: &Isometry3<f64>, x_a_d: &Isometry3<f64>) -> Vector6<f64> {
    six(
        &(x_a_d.translation.vector - x_a.translation.vector),
        &quaternion_error(&x_a.rotation, &x_a_d.rotation),
    )
}

/// Relative error of the regulators, eq. (5.14): `e_r = [R_1 p_r,d¹ − p_r; ε̃_r]`, with
/// `rel = {p_r¹, R_r¹}` and `rel_d = {p_r,d¹, R_r,d¹}` in frame 1 (see
/// [`crate::relative_pose::relative_pose`]) and `q1` the orientation `R_1`.
pub fn relative_error(
    q1: &UnitQuaternion<f64>,
    rel: &Isometry3<f64>,
    rel_d: &Isometry3<f64>,
) -> Vector6<f64> {
    six(
        &(q1 * (rel_d.translation.vector - rel.translation.vector)),
        &relative_quaternion_error(q1, &rel.rotation, &rel_d.rotation),
    )
}

/// CLIK orientation error `½ (n × n_d + s × s_d + a × a_d)` (n, s, a: the columns of `R`
/// and `R_d`), eqs. (3.3)–(3.4).
///
/// Equals `r̃ sin ϑ̃` where `R_d Rᵀ = Rot(r̃, ϑ̃)`: restoring for `ϑ̃ < π`, but it
/// vanishes at `ϑ̃ = π` as well.
pub fn axis_error(r: &Matrix3<f64>, r_d: &Matrix3<f64>) -> Vector3<f64> {
    let mut e = Vector3::zeros();
    for k in 0..3 {
        e += r.column(k).cross(&r_d.column(k));
    }
    e * 0.5
}

/// CLIK absolute error, eq. (3.3):
/// `e_a = [p_a,d − p_a; ½ (n_a × n_a,d + s_a × s_a,d + a_a × a_a,d)]`.
pub fn absolute_error_clik(x_a: &Isometry3<f64>, x_a_d: &Isometry3<f64>) -> Vector6<f64> {
    six(
        &(x_a_d.translation.vector - x_a.translation.vector),
        &axis_error(
            x_a.rotation.to_rotation_matrix().matrix(),
            x_a_d.rotation.to_rotation_matrix().matrix(),
        ),
    )
}

/// CLIK relative error, eq. (3.4):
/// `e_r = [R_1 p_r,d¹ − p_r; ½ R_1 (n_r¹ × n_r,d¹ + s_r¹ × s_r,d¹ + a_r¹ × a_r,d¹)]`,
/// with `rel`, `rel_d` in frame 1 as in [`relative_error`].
pub fn relative_error_clik(
    q1: &UnitQuaternion<f64>,
    rel: &Isometry3<f64>,
    rel_d: &Isometry3<f64>,
) -> Vector6<f64> {
    six(
        &(q1 * (rel_d.translation.vector - rel.translation.vector)),
        &(q1 * axis_error(
            rel.rotation.to_rotation_matrix().matrix(),
            rel_d.rotation.to_rotation_matrix().matrix(),
        )),
    )
}

fn six(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}
