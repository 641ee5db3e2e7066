//! Forward kinematics straight from a DH table: the independent reference the URDF chain is
//! checked against, and the source of the URDF joint origins.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::model::JointKind;
use crate::spec::{DhRow, PoseSpec, RobotSpec};

/// `A_i(q) = Rz(θ + q) Tz(d) Tx(a) Rx(α)` (revolute) or `Rz(θ) Tz(d + q) Tx(a) Rx(α)` (prismatic).
pub fn dh_transform(row: &DhRow, kind: JointKind, q: f64) -> Isometry3<f64> {
    let (theta, d) = match kind {
        JointKind::Revolute => (row.theta + q, row.d),
        JointKind::Prismatic => (row.theta, row.d + q),
    };
    rot_z(theta)
        * Translation3::new(0.0, 0.0, d)
        * Translation3::new(row.a, 0.0, 0.0)
        * rot_x(row.alpha)
}

/// The constant part after the joint motion, `Tz(d) Tx(a) Rx(α)` (with `q = 0` for a slide).
pub fn dh_fixed_part(row: &DhRow) -> Isometry3<f64> {
    Translation3::new(row.a, 0.0, row.d) * rot_x(row.alpha)
}

/// Pose of a [`PoseSpec`] (URDF `xyz`/`rpy` convention: `R = Rz(yaw) Ry(pitch) Rx(roll)`).
pub fn pose_of(p: &PoseSpec) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(p.xyz)),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

/// DH frames of a robot at `q`: `[F_0, F_1, …, F_n, ee]` in `base_link`.
pub fn dh_frames(spec: &RobotSpec, q: &[f64]) -> Vec<Isometry3<f64>> {
    let mut t = pose_of(&spec.base_to_dh0);
    let mut out = vec![t];
    for (j, qi) in spec.joints.iter().zip(q) {
        t *= dh_transform(&j.dh, j.kind, *qi);
        out.push(t);
    }
    out.push(t * Translation3::new(0.0, 0.0, spec.ee_offset));
    out
}

fn rot_z(a: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a),
    )
}

fn rot_x(a: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a),
    )
}
