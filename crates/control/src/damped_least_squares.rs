//! Damped least-squares inverse kinematics, eqs. (3.10)–(3.11), with the null-space term of the
//! redundancy resolution (3.8).

use nalgebra::{DVector, Matrix6, Matrix6xX, Vector6};

use crate::error::ControlError;
use crate::gains::check_positive;

/// The parameters of (3.11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingSchedule {
    /// Width ε of the singular region.
    pub epsilon: f64,
    /// Largest damping λ_M.
    pub lambda_max: f64,
}

impl DampingSchedule {
    /// Thesis values ε = 0.1, λ_M = 0.1.
    pub const THESIS: Self = Self {
        epsilon: 0.1,
        lambda_max: 0.1,
    };

    pub fn new(epsilon: f64, lambda_max: f64) -> Result<Self, ControlError> {
        check_positive("epsilon", epsilon)?;
        check_positive("lambda_max", lambda_max)?;
        Ok(Self {
            epsilon,
            lambda_max,
        })
    }

    /// `λ² = 0` if `σ̂_m ≥ ε`, else `(1 − (σ̂_m/ε)²) λ_M²`, eq. (3.11).
    pub fn lambda2(&self, sigma_hat: f64) -> f64 {
        if sigma_hat >= self.epsilon {
            0.0
        } else {
            (1.0 - (sigma_hat / self.epsilon).powi(2)) * self.lambda_max.powi(2)
        }
    }
}

/// `q̇ = J* (v − J q̇₀) + q̇₀` with `J* = Jᵀ (J Jᵀ + λ² I₆)⁻¹` (3.10): the damped solution of
/// `J q̇ = v` plus the projection `(I − J* J) q̇₀` of a secondary velocity (3.8). With `λ = 0` this
/// is the pseudo-inverse `J† = Jᵀ (J Jᵀ)⁻¹` of a full-row-rank `J`. `jjt` is `J Jᵀ`. Returns
/// `None` if `J Jᵀ + λ² I` is singular (only possible with λ = 0).
pub fn damped_least_squares(
    j: &Matrix6xX<f64>,
    jjt: &Matrix6<f64>,
    lambda2: f64,
    v: &Vector6<f64>,
    qd0: &DVector<f64>,
    out: &mut DVector<f64>,
) -> Option<()> {
    let a = jjt + Matrix6::identity() * lambda2;
    let chol = a.cholesky()?;
    let rhs = v - j * qd0;
    let y = chol.solve(&rhs);
    j.tr_mul_to(&y, out);
    *out += qd0;
    Some(())
}
