//! Planar reductions, thesis §6.4, eqs. (6.1)–(6.3), and the projection of spatial poses
//! onto the plane of motion.
//!
//! A [`PlanarFrame`] fixes the plane: an origin and two orthonormal in-plane axes `x̂`,
//! `ŷ` (base frame); the normal is `n̂ = x̂ × ŷ` and planar angles are counter-clockwise
//! about `n̂`. The planar angle of an end-effector is the angle of one chosen axis of its
//! frame ([`EeAxis`]), projected on the plane, measured from `x̂`.

use nalgebra::Vector2;

/// The plane itself and planar poses belong to the kinematics (`robot::plane`), which the
/// planar inverse kinematics needs without the kinetostatics; they are the same types here.
pub use robot::plane::{EeAxis, PlanarFrame, PlanarPose, planar_pose, unwrap_angle};

/// Planar cooperative variables `{p_a, ϑ_a, p_r, ϑ_r}`, eq. (6.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarCooperative {
    /// `p_a = ½ (p_1 + p_2)`.
    pub p_a: Vector2<f64>,
    /// `ϑ_a = ½ (ϑ_1 + ϑ_2)`.
    pub theta_a: f64,
    /// `p_r = p_2 − p_1` (planar frame, not frame 1).
    pub p_r: Vector2<f64>,
    /// `ϑ_r = ϑ_2 − ϑ_1`.
    pub theta_r: f64,
}

/// Planar cooperative variables of two planar poses, eq. (6.1).
///
/// The angles are used as given: `ϑ_a` is defined modulo π by angles known modulo 2π,
/// so pass continuous (unwrapped) angles, e.g. joint-angle sums or [`unwrap_angle`]ed
/// measurements. With `|ϑ_2 − ϑ_1| < π` this matches the spatial `R_a` of eq. (2.27).
pub fn planar_cooperative(pose1: &PlanarPose, pose2: &PlanarPose) -> PlanarCooperative {
    let (p1, p2) = (pose1.position(), pose2.position());
    PlanarCooperative {
        p_a: (p1 + p2) * 0.5,
        theta_a: 0.5 * (pose1.theta + pose2.theta),
        p_r: p2 - p1,
        theta_r: pose2.theta - pose1.theta,
    }
}

/// The two planar poses of given cooperative variables, the inverse of eq. (6.1):
/// `p_{1,2} = p_a ∓ ½ p_r`, `ϑ_{1,2} = ϑ_a ∓ ½ ϑ_r`.
pub fn planar_poses_from_cooperative(c: &PlanarCooperative) -> (PlanarPose, PlanarPose) {
    let pose = |sign: f64| {
        let p = c.p_a + c.p_r * (0.5 * sign);
        PlanarPose {
            x: p[0],
            y: p[1],
            theta: c.theta_a + 0.5 * sign * c.theta_r,
        }
    };
    (pose(-1.0), pose(1.0))
}

/// Planar unit quaternion `(η, ε_n) = (cos(ϑ/2), sin(ϑ/2))`, the only non-zero
/// components of the quaternion of a rotation about the normal, eq. (6.2).
pub fn planar_quaternion(theta: f64) -> (f64, f64) {
    let (s, c) = (0.5 * theta).sin_cos();
    (c, s)
}

/// Planar orientation error `ε̃_n = sin(ϑ̃/2)`, `ϑ̃ = ϑ_d − ϑ`, eq. (6.3): the normal
/// component of [`crate::orientation_error::quaternion_error`] for rotations about the
/// normal.
pub fn planar_orientation_error(theta: f64, theta_d: f64) -> f64 {
    (0.5 * (theta_d - theta)).sin()
}
