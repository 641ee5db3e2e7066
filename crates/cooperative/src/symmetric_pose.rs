//! Pose variables of the symmetric formulation, eq. (2.49).
//!
//! The twists `v_ext`, `v_int` of [`crate::kinetostatics::object_twist`] are the time
//! derivatives of these positions (with sticks rigidly attached to the end-effectors);
//! their orientations are those of the task-oriented formulation.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use crate::Grasp;
use crate::absolute_pose::absolute_orientation;

/// `{p_ext, R_ext, p_int, R_int¹}` of eq. (2.49).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SymmetricPose {
    /// `p_ext = ½ (p_s,1 + p_s,2)`: the midpoint of the stick tips (the object point `C`
    /// while the object is undeformed).
    pub p_ext: Vector3<f64>,
    /// `R_ext = R_a`, eq. (2.27).
    pub r_ext: UnitQuaternion<f64>,
    /// `p_int = p_s,2 − p_s,1`, base frame: zero while the object is undeformed.
    pub p_int: Vector3<f64>,
    /// `R_int¹ = R_r¹ = R_1ᵀ R_2`.
    pub r_int1: UnitQuaternion<f64>,
}

/// Pose variables of the symmetric quantities, eq. (2.49), with stick tips
/// `p_s,i = p_i − r_i`.
pub fn symmetric_pose(x1: &Isometry3<f64>, x2: &Isometry3<f64>, grasp: &Grasp) -> SymmetricPose {
    let ps1 = x1.translation.vector - grasp.r1;
    let ps2 = x2.translation.vector - grasp.r2;
    SymmetricPose {
        p_ext: (ps1 + ps2) * 0.5,
        r_ext: absolute_orientation(&x1.rotation, &x2.rotation),
        p_int: ps2 - ps1,
        r_int1: x1.rotation.inverse() * x2.rotation,
    }
}
