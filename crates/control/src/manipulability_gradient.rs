//! The secondary objective of test 1: the manipulability of the absolute position,
//! `c(q) = √det(J_p,a J_p,aᵀ)`, `J_p,a = ½ [J_1,p  J_2,p]` (linear rows of the absolute
//! Jacobian), and its analytic gradient for `q̇₀ = k_c (∂c/∂q)ᵀ` (3.9).
//!
//! `∂c/∂q_k = c · Σ (A⁻¹ J_p,a) ∘ ∂J_p,a/∂q_k`, `A = J_p,a J_p,aᵀ`, with the derivative of the
//! linear column `j` of a geometric Jacobian (world frame, `a_j` the angular columns):
//! `∂l_j/∂q_k = a_k × l_j` for `k ≤ j`, `a_j × l_k` for `k > j` (prismatic joints have `a = 0`).

use nalgebra::{DVector, Matrix3, Matrix3xX, Matrix6xX, Vector3};

/// Scratch for [`absolute_position_manipulability`].
#[derive(Debug, Clone)]
pub struct ManipulabilityWorkspace {
    b: [Matrix3xX<f64>; 2],
}

impl ManipulabilityWorkspace {
    pub fn new(dofs: [usize; 2]) -> Self {
        Self {
            b: [Matrix3xX::zeros(dofs[0]), Matrix3xX::zeros(dofs[1])],
        }
    }
}

/// `c(q)` and, in `grad` (length `n_1 + n_2`), `∂c/∂q`. `j` are the world-aligned EE
/// Jacobians of the two arms.
pub fn absolute_position_manipulability(
    j: [&Matrix6xX<f64>; 2],
    ws: &mut ManipulabilityWorkspace,
    grad: &mut DVector<f64>,
) -> f64 {
    let mut a = Matrix3::zeros();
    for ji in j {
        // Row by row: `l * lᵀ` of a dynamic view would allocate the transpose.
        a += Matrix3::from_fn(|r, c| 0.25 * ji.row(r).dot(&ji.row(c)));
    }
    let det = a.determinant();
    grad.fill(0.0);
    if det <= 0.0 {
        return 0.0;
    }
    let c = det.sqrt();
    let a_inv = a.try_inverse().unwrap_or_else(Matrix3::zeros);
    let mut offset = 0;
    for (i, ji) in j.iter().enumerate() {
        let n = ji.ncols();
        // B = A⁻¹ J_p,a restricted to arm i's columns (the ½ of J_p,a included).
        a_inv.mul_to(&ji.fixed_rows::<3>(0), &mut ws.b[i]);
        ws.b[i] *= 0.5;
        for k in 0..n {
            let (lk, ak): (Vector3<f64>, Vector3<f64>) = (
                ji.fixed_view::<3, 1>(0, k).into(),
                ji.fixed_view::<3, 1>(3, k).into(),
            );
            let mut s = 0.0;
            for col in 0..n {
                let lj: Vector3<f64> = ji.fixed_view::<3, 1>(0, col).into();
                let aj: Vector3<f64> = ji.fixed_view::<3, 1>(3, col).into();
                let d = if k <= col {
                    ak.cross(&lj)
                } else {
                    aj.cross(&lk)
                };
                s += 0.5 * ws.b[i].column(col).dot(&d);
            }
            grad[offset + k] = c * s;
        }
        offset += n;
    }
    c
}
