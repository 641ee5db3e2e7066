//! The object between the end effectors as both plants use it: the compliant object of two arms
//! is a [`HeldObject`] (the thesis' [`Spring`], from `cooperative`), of more arms the spring
//! network of [`cooperative::n_arms`]; the rigid one is a closure whose residual is measured here.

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

/// The object centre C of a rigid object: the mean of the end-effector origins `x` (for two
/// arms the midpoint, `(p_1 + p_2) · ½`).
pub fn centre(x: &[Isometry3<f64>]) -> Vector3<f64> {
    let sum = (x[1..].iter()).fold(x[0].translation.vector, |s, x| s + x.translation.vector);
    sum * (1.0 / x.len() as f64)
}

/// The larger of two residuals, NaN when either is (a diverged state stays visible).
pub(crate) fn worst(a: f64, b: f64) -> f64 {
    if b > a || b.is_nan() { b } else { a }
}

pub(crate) fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}
