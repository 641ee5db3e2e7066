//! Conversions between nalgebra (the project's types) and glam (the math types of Rapier 0.36
//! and parry3d 0.31), at the plant boundary only.

use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};

pub(crate) fn vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn na_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn rot(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

pub(crate) fn na_rot(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q.w, q.x, q.y, q.z))
}

pub(crate) fn pose(x: &Isometry3<f64>) -> Pose {
    Pose::from_parts(vec(&x.translation.vector), rot(&x.rotation))
}

pub(crate) fn na_pose(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(na_vec(p.translation)),
        na_rot(p.rotation),
    )
}

/// A rotation taking the `x` axis onto `axis` (Rapier's revolute and prismatic multibody joints
/// move about / along the `x` axis of their joint frames).
pub(crate) fn x_onto(axis: &Unit<Vector3<f64>>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}
