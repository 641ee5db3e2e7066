//! Absolute pose of the task-oriented formulation, eqs. (2.26)–(2.27), (2.31)–(2.33).
//!
//! `p_a = ½ (p_1 + p_2)`, `R_a = R_1 Rot(r²¹, ϑ_21/2)` where `R_1ᵀ R_2 = Rot(r²¹, ϑ_21)`:
//! frame `T_1` turned by half of the relative rotation.
//!
//! # Behaviour as `ϑ_21 → π`
//! The relative rotation is first put in the hemisphere `η ≥ 0` (`ϑ_21 ∈ [0, π]`), then
//! halved with a formula whose denominator is at least √2, so `R_a` is always a proper
//! rotation and is continuous in `R_1`, `R_2` for `ϑ_21 < π`. At `ϑ_21 = π` the two
//! half rotations `Rot(±r, π/2)` are equally valid midpoints and the limits from the two
//! sides differ. The sign of the axis is then fixed deterministically: on the
//! quaternion path ([`absolute_pose`]) whenever the computed `η` of `R_1ᵀ R_2` is exactly
//! zero, on the matrix path ([`absolute_rotation`]) whenever `R_1ᵀ R_2` is exactly
//! symmetric; in both cases the axis is the one whose largest-magnitude component is
//! positive (first of `x, y, z` on a tie), Shepperd's own convention. Otherwise the sign
//! of the rounding in `η` decides, which is the continuous extension from that side.

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};

use crate::quaternion::{half_rotation, shepperd};

/// Absolute position `p_a = ½ (p_1 + p_2)`, eq. (2.26).
pub fn absolute_position(x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector3<f64> {
    (x1.translation.vector + x2.translation.vector) * 0.5
}

/// Absolute orientation `R_a = R_1 Rot(r²¹, ϑ_21/2)` as a unit quaternion, eq. (2.27).
/// See the module docs for the behaviour at `ϑ_21 = π`.
pub fn absolute_orientation(
    q1: &UnitQuaternion<f64>,
    q2: &UnitQuaternion<f64>,
) -> UnitQuaternion<f64> {
    q1 * half_rotation(&(q1.inverse() * q2))
}

/// Absolute pose `{p_a, R_a}` of two end-effector poses, eqs. (2.26)–(2.27).
pub fn absolute_pose(x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        absolute_position(x1, x2).into(),
        absolute_orientation(&x1.rotation, &x2.rotation),
    )
}

/// Absolute orientation from rotation matrices, as the thesis computes it: Shepperd's
/// algorithm on `R_1ᵀ R_2`, halved, eq. (2.27). See the module docs at `ϑ_21 = π`.
pub fn absolute_rotation(r1: &Matrix3<f64>, r2: &Matrix3<f64>) -> Matrix3<f64> {
    let half = half_rotation(&shepperd(&(r1.transpose() * r2)));
    r1 * half.to_rotation_matrix().matrix()
}

/// The angular velocity of the frame `R_a` of eq. (2.27), exactly.
///
/// Eq. (2.33) states `ω_a = ½ (ω_1 + ω_2)`. Differentiating `R_a = R_1 R_h` with
/// `R_h² = R_1ᵀ R_2` gives instead `ω_a = ω_1 + R_1 ω_h`, where `(I + R_h) ω_h = ω_r¹` and
/// `ω_r¹ = R_1ᵀ (ω_2 − ω_1)`. The two agree when `ω_r¹` is parallel to the relative
/// rotation axis (planar motions, constant relative orientation); in general the exact
/// value exceeds (2.33) by `−½ R_1 (g × ω_r¹)`, `g = tan(ϑ_21/4) r²¹`, first order in
/// `ϑ_21` and in the relative angular velocity. `v_a` of eq. (2.37) keeps the thesis'
/// definition; this function is for checking how far it is from the derivative of `R_a`.
pub fn absolute_angular_velocity(
    q1: &UnitQuaternion<f64>,
    q2: &UnitQuaternion<f64>,
    omega1: &Vector3<f64>,
    omega2: &Vector3<f64>,
) -> Vector3<f64> {
    let q_h = half_rotation(&(q1.inverse() * q2));
    let omega_r1 = q1.inverse_transform_vector(&(omega2 - omega1));
    // Cayley form: (I + R_h)⁻¹ = ½ (I − S(g)) with the Gibbs vector g = ε_h / η_h; the
    // half angle is at most π/2, so η_h ≥ cos(π/4).
    let g = q_h.imag() / q_h.w;
    let omega_h = (omega_r1 - g.cross(&omega_r1)) * 0.5;
    omega1 + q1 * omega_h
}
