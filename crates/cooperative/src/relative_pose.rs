//! Relative pose of the task-oriented formulation, eqs. (2.28)–(2.30), (2.34)–(2.36),
//! and the mapping (3.5) of relative references given in frame 1.
//!
//! The relative pose is the pose of `T_2` seen from `T_1`: `p_r¹ = R_1ᵀ (p_2 − p_1)` and
//! `R_r¹ = R_1ᵀ R_2`; the base-frame relative position is `p_r = p_2 − p_1 = R_1 p_r¹`.

use nalgebra::{Isometry3, UnitQuaternion, Vector3, Vector6};

/// Relative position in the base frame, `p_r = p_2 − p_1`, eq. (2.28).
pub fn relative_position(x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector3<f64> {
    x2.translation.vector - x1.translation.vector
}

/// Relative pose in frame 1: translation `p_r¹ = R_1ᵀ p_r` (2.30), rotation
/// `R_r¹ = R_1ᵀ R_2` (2.29).
pub fn relative_pose(x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Isometry3<f64> {
    x1.inverse() * x2
}

/// End-effector poses from cooperative variables: the inverse of
/// eqs. (2.26)–(2.30). Given `{p_a, R_a}` and the relative pose `{p_r¹, R_r¹}` in frame 1,
/// `R_1 = R_a Rot(r²¹, ϑ_21/2)ᵀ`, `R_2 = R_1 R_r¹`, `p_{1,2} = p_a ∓ ½ R_1 p_r¹`.
pub fn poses_from_cooperative(
    absolute: &Isometry3<f64>,
    relative: &Isometry3<f64>,
) -> (Isometry3<f64>, Isometry3<f64>) {
    let half = crate::quaternion::half_rotation(&relative.rotation);
    let q1 = absolute.rotation * half.inverse();
    let q2 = q1 * relative.rotation;
    let p_r = q1 * relative.translation.vector;
    let p_a = absolute.translation.vector;
    (
        Isometry3::from_parts((p_a - p_r * 0.5).into(), q1),
        Isometry3::from_parts((p_a + p_r * 0.5).into(), q2),
    )
}

/// Relative twist in the base frame from relative motion given in frame 1, eq. (3.5):
/// `v_r = [R_1 ṗ_r¹ + ω_1 × R_1 p_r¹; R_1 ω_r¹]`.
///
/// Used to map desired relative velocities, assigned in `T_1`, to the base frame.
pub fn relative_twist_from_frame1(
    q1: &UnitQuaternion<f64>,
    omega1: &Vector3<f64>,
    p_r1: &Vector3<f64>,
    p_r1_dot: &Vector3<f64>,
    omega_r1: &Vector3<f64>,
) -> Vector6<f64> {
    let lin = q1 * p_r1_dot + omega1.cross(&(q1 * p_r1));
    let ang = q1 * omega_r1;
    Vector6::new(lin[0], lin[1], lin[2], ang[0], ang[1], ang[2])
}
