//! Shared strategies and comparison helpers for the integration tests.
#![allow(dead_code)]

use cooperative::{Grasp, Vector12};
use nalgebra::{Isometry3, SMatrix, Translation3, UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;

/// Tolerance for algebraic identities, relative to the size of the quantities compared.
pub const TOL: f64 = 1e-12;

/// `‖a − b‖∞ / max(1, ‖a‖∞, ‖b‖∞)`: relative error, floored at an absolute scale of 1
/// so that identities whose right side is zero are still judged against O(1) factors.
pub fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / 1f64.max(a.amax()).max(b.amax())
}

/// Angle between two rotations (rad).
pub fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b)
}

pub fn vec3(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-scale..scale).prop_map(Vector3::from)
}

pub fn vec6(scale: f64) -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-scale..scale).prop_map(Vector6::from)
}

pub fn vec12(scale: f64) -> impl Strategy<Value = Vector12> {
    prop::array::uniform12(-scale..scale).prop_map(Vector12::from)
}

/// A rotation with angle up to about 5 rad about a random axis.
pub fn rotation() -> impl Strategy<Value = UnitQuaternion<f64>> {
    vec3(3.0).prop_map(UnitQuaternion::from_scaled_axis)
}

pub fn pose() -> impl Strategy<Value = Isometry3<f64>> {
    (vec3(2.0), rotation()).prop_map(|(p, q)| Isometry3::from_parts(Translation3::from(p), q))
}

/// Grasp vectors of up to about 1.7 m.
pub fn grasp() -> impl Strategy<Value = Grasp> {
    (vec3(1.0), vec3(1.0)).prop_map(|(r1, r2)| Grasp::new(r1, r2))
}

pub fn matrix<const R: usize, const C: usize>() -> impl Strategy<Value = SMatrix<f64, R, C>> {
    prop::collection::vec(-1.0f64..1.0, R * C).prop_map(SMatrix::from_iterator)
}

/// Twists and wrenches split per arm.
pub fn arm(x: &Vector12, i: usize) -> Vector6<f64> {
    x.fixed_rows::<6>(6 * i).into_owned()
}

pub fn stack6(a: &Vector6<f64>, b: &Vector6<f64>) -> Vector12 {
    let mut x = Vector12::zeros();
    x.fixed_rows_mut::<6>(0).copy_from(a);
    x.fixed_rows_mut::<6>(6).copy_from(b);
    x
}

pub fn six(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}

/// The pose `x` moved for time `t` with constant twist `[ṗ; ω]` (base frame).
pub fn moved(x: &Isometry3<f64>, v: &Vector6<f64>, t: f64) -> Isometry3<f64> {
    let pd = v.fixed_rows::<3>(0).into_owned();
    let w = v.fixed_rows::<3>(3).into_owned();
    Isometry3::from_parts(
        Translation3::from(x.translation.vector + pd * t),
        UnitQuaternion::from_scaled_axis(w * t) * x.rotation,
    )
}

/// Angular velocity (base frame) of a rotation trajectory by central difference:
/// `vee(Ṙ Rᵀ)` with `R(t ± h)`.
pub fn angular_velocity_fd(
    q_minus: &UnitQuaternion<f64>,
    q_plus: &UnitQuaternion<f64>,
    h: f64,
) -> Vector3<f64> {
    (q_plus * q_minus.inverse()).scaled_axis() / (2.0 * h)
}
