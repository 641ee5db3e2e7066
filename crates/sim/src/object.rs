//! The object between the two end effectors as both plants use it: the compliant object is a
//! [`HeldObject`] (the thesis' [`Spring`], from `cooperative`), the rigid one a closure whose
//! residual is measured here.

pub use cooperative::held_object::{HeldObject, Spring};
use nalgebra::{Isometry3, Vector3, Vector6};

/// Closure error of a rigid object: how far `X1⁻¹ X2` is from its rest value, `(m, rad)`.
pub fn closure_residual(
    rest: &Isometry3<f64>,
    x1: &Isometry3<f64>,
    x2: &Isometry3<f64>,
) -> (f64, f64) {
    let e = rest.inverse() * (x1.inverse() * x2);
    (e.translation.vector.norm(), e.rotation.angle())
}

pub(crate) fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}
