//! Redundant arms in the laws of dimension 6: (4.5) and (5.20) for arms of `n ≥ 6` joints.
//!
//! (4.5) carries the joint stiffness to the end effector with `J⁻ᵀ`, which a 6×n Jacobian
//! (`n > 6`: a Panda, an xArm7) does not have. With the dynamically consistent generalised
//! inverse (Khatib 1987)
//!
//! `J̄ = M⁻¹ Jᵀ Λ`, `Λ = (J M⁻¹ Jᵀ)⁻¹`, and the null-space projector of torques `Nᵀ = I − Jᵀ J̄ᵀ`,
//!
//! the law reads `y = J̄ᵀ K_p q̃`, `τ = Jᵀ x(y) + Nᵀ K_p q̃ − K_d q̇ + ĝ [+ …]`, with `x(y)` the
//! filtered wrenches of (4.5) (and (4.17), (4.26)) exactly as for six joints. What (4.5) then
//! means: `J̄ᵀ K_p q̃` is the wrench the joint stiffness exerts at the end effector (the part of
//! `K_p q̃` the end effector feels), the filter acts on it as in the thesis, and the remainder
//! `Nᵀ K_p q̃` — the posture term — acts in the arm's self-motion only. Identities (tested in
//! `crates/control/tests/redundancy.rs`):
//! - `Jᵀ J̄ᵀ + Nᵀ = I`: with α = 1 and no loop the law is the decentralised PD of (4.1) for any
//!   `n`;
//! - for `n = 6`, `J̄ = J⁻¹` and `Nᵀ = 0`: (4.5) exactly;
//! - the posture term loads no object: from `M q̈ + c + g = τ − Jᵀ h` (`h` the wrench the end
//!   effector exerts on the object) the end effector's acceleration is `J M⁻¹ (τ − Jᵀ h − c −
//!   g) + J̇ q̇`, and `J M⁻¹ Nᵀ = 0`: a torque `Nᵀ τ₀` neither accelerates the end effector nor
//!   changes `h`, whatever holds the end effector (a rigid object, a spring, the other arm).
//!   Held still, the end effector takes `h = J̄ᵀ τ + …` from a torque `τ`, and `J̄ᵀ Nᵀ = 0`.
//!
//! The operational-space law (5.20) has no joint stiffness to split: its posture term is
//! `Nᵀ K_n (q_n − q)` ([`crate::task_space_filtering`]), at whose equilibria the internal wrench
//! is the law's without it. The laws, the regulator and the predictor of n joints:
//! [`crate::kinetostatic_filtering`], [`crate::spatial_regulator`],
//! [`crate::spatial_steady_state`]; checked on two Pandas in
//! `crates/scenario/tests/redundant_arms.rs`.
//!
//! Sizes are fixed: `M` wrench components (6), `N ≥ M` joints; `J` M×N, `M(q)` N×N. The
//! solves are Cholesky's of `M` and of `Λ⁻¹` (no allocation).

use nalgebra::{SMatrix, SVector};

use crate::error::ControlError;
use crate::regulation::{Conditioning, RegulationInputs, full_rank, singular};

/// The maps of one redundant (or square) arm at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Redundancy<const M: usize, const N: usize> {
    /// `J̄ᵀ = Λ J M⁻¹` (M×N): the end-effector wrench of a joint torque.
    pub jbar_t: SMatrix<f64, M, N>,
    /// `Nᵀ = I − Jᵀ J̄ᵀ` (N×N): the part of a torque in the arm's self-motion.
    pub null_t: SMatrix<f64, N, N>,
    /// `σ_min(J) = √λ_min(J Jᵀ)`, which the rank check read, and the manipulability.
    pub conditioning: Conditioning,
}

impl<const M: usize, const N: usize> Redundancy<M, N> {
    /// `J̄ᵀ` and `Nᵀ` at configuration `q` of arm `arm` (its index in the errors, as the square
    /// laws'): its Jacobian `j` (M×N, world-aligned, linear rows first) and joint-space mass
    /// matrix `m` (N×N, symmetric positive definite). Fails (no panic) where `J` loses rank —
    /// `σ_min(J)` below [`crate::regulation::SINGULAR_TOLERANCE`], the rule of the square laws — or `M` is not
    /// positive definite.
    pub fn at(
        arm: usize,
        q: &SVector<f64, N>,
        j: &SMatrix<f64, M, N>,
        m: &SMatrix<f64, N, N>,
    ) -> Result<Self, ControlError> {
        let conditioning = full_rank(arm, q, j)?;
        let singular = || singular(arm, q, conditioning.sigma_min);
        let mass = m
            .cholesky()
            .ok_or_else(|| ControlError::MassNotPositiveDefinite {
                arm,
                q: q.iter().copied().collect(),
            })?;
        // M⁻¹ Jᵀ (N×M), then Λ⁻¹ = J M⁻¹ Jᵀ (M×M, positive definite for J of rank M).
        let m_inv_jt = mass.solve(&j.transpose());
        let lambda_inv: SMatrix<f64, M, M> = j * m_inv_jt;
        let lambda = lambda_inv.cholesky().ok_or_else(singular)?;
        // J̄ᵀ = Λ J M⁻¹ = Λ (M⁻¹ Jᵀ)ᵀ, M symmetric.
        let jbar_t = lambda.solve(&m_inv_jt.transpose());
        let null_t = SMatrix::<f64, N, N>::identity() - j.transpose() * jbar_t;
        Ok(Self {
            jbar_t,
            null_t,
            conditioning,
        })
    }

    /// The maps of every arm of `s`, whose inputs must carry the mass matrices (arms of
    /// `N > M` joints, [`RegulationInputs::mass`]).
    pub fn of_arms<const K: usize>(
        s: &RegulationInputs<M, N, K>,
    ) -> Result<[Self; K], ControlError> {
        let mass = s.mass.as_ref().ok_or(ControlError::BadParameter {
            name: "mass matrices of a redundant arm's inputs",
            value: f64::NAN,
        })?;
        let mut out = [Self {
            jbar_t: SMatrix::zeros(),
            null_t: SMatrix::zeros(),
            conditioning: Conditioning {
                sigma_min: 0.0,
                manipulability: 0.0,
            },
        }; K];
        for (i, o) in out.iter_mut().enumerate() {
            *o = Self::at(i, &s.q[i], &s.jacobian[i], &mass[i])?;
        }
        Ok(out)
    }

    /// `J̄ᵀ τ`: the end-effector wrench of the joint torque `tau` (for (4.5): `tau = K_p q̃`).
    pub fn wrench(&self, tau: &SVector<f64, N>) -> SVector<f64, M> {
        self.jbar_t * tau
    }

    /// `Nᵀ τ`: the self-motion part of `tau` (for (4.5): the posture term of `K_p q̃`).
    pub fn posture(&self, tau: &SVector<f64, N>) -> SVector<f64, N> {
        self.null_t * tau
    }
}
