//! Joint-space regulation with kinetostatic filtering, ch. 4.
//!
//! `τ = Jᵀ (W†W + α V V†) J⁻ᵀ K_p q̃ − K_d q̇ + ĝ + Jᵀ W† ĝ_e [+ Jᵀ V (h_int,d + K_f (h_int,d − h_int))]`
//! with `q̃ = q_d − q`: (4.1) for α = 1, (4.5) for any α ∈ [0, 1], with imperfect object gravity
//! (4.17) through `ĝ_e`, imperfect arm gravity through `ĝ` (4.24), and the internal-force loop
//! (4.26). The gains are decentralised (block diagonal per arm), as in the thesis.

use nalgebra::SMatrix;

use crate::error::ControlError;
use crate::gains::check_filtered_pd;
use crate::grasp::{BlockPair, Pair};
use crate::regulation::{
    InternalForceLoop, RegulationInputs, filtered_wrenches, map_to_joints, solve_transpose_sigma,
};

/// Kinetostatic filtering, eq. (4.5) (with the loop of (4.26) when `force_loop` is set).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinetostaticFiltering<const M: usize> {
    /// `K_p` per arm (symmetric positive definite).
    pub kp: BlockPair<M, M>,
    /// `K_d` per arm (symmetric positive definite).
    pub kd: BlockPair<M, M>,
    /// Filtering constant α ∈ [0, 1]: 1 is (4.1), 0 removes the internal part entirely.
    pub alpha: f64,
    /// The internal-force loop of (4.26), if any.
    pub force_loop: Option<InternalForceLoop<M>>,
}

impl<const M: usize> KinetostaticFiltering<M> {
    /// The law (4.5); rejects non-positive-definite gains and α outside [0, 1].
    pub fn new(kp: BlockPair<M, M>, kd: BlockPair<M, M>, alpha: f64) -> Result<Self, ControlError> {
        check_filtered_pd(&kp, &kd, alpha)?;
        Ok(Self {
            kp,
            kd,
            alpha,
            force_loop: None,
        })
    }

    /// Adds the internal-force loop, eq. (4.26).
    pub fn with_force_loop(mut self, force_loop: InternalForceLoop<M>) -> Self {
        self.force_loop = Some(force_loop);
        self
    }

    /// `J⁻ᵀ K_p (q_d − q)`: the end-effector wrenches of the proportional action at `q`.
    /// Fails (no panic) if a `J_i` is singular.
    pub fn proportional_wrench(
        &self,
        jacobian: &BlockPair<M, M>,
        q: &Pair<M>,
        q_d: &Pair<M>,
    ) -> Result<Pair<M>, ControlError> {
        self.proportional_wrench_sigma(jacobian, q, q_d)
            .map(|(y, _)| y)
    }

    /// [`Self::proportional_wrench`] and the `σ_min(J_i)` its solves checked.
    fn proportional_wrench_sigma(
        &self,
        jacobian: &BlockPair<M, M>,
        q: &Pair<M>,
        q_d: &Pair<M>,
    ) -> Result<(Pair<M>, [f64; 2]), ControlError> {
        let mut y = [nalgebra::SVector::<f64, M>::zeros(); 2];
        let mut sigma = [0.0; 2];
        for i in 0..2 {
            let kq = self.kp[i] * (q_d[i] - q[i]);
            (y[i], sigma[i]) = solve_transpose_sigma(i, &jacobian[i], &q[i], &kq)?;
        }
        Ok((y, sigma))
    }

    /// Joint torques at `s` for the joint references `q_d`. Fails (no panic) if a `J_i` is
    /// singular, since the law needs `J⁻ᵀ`.
    pub fn torque(&self, s: &RegulationInputs<M>, q_d: &Pair<M>) -> Result<Pair<M>, ControlError> {
        self.torque_sigma(s, q_d).map(|(tau, _)| tau)
    }

    /// [`Self::torque`] and the `σ_min(J_i)` the law checked on the way (for a telemetry).
    pub fn torque_sigma(
        &self,
        s: &RegulationInputs<M>,
        q_d: &Pair<M>,
    ) -> Result<(Pair<M>, [f64; 2]), ControlError> {
        let (y, sigma) = self.proportional_wrench_sigma(&s.jacobian, &s.q, q_d)?;
        let x = filtered_wrenches(s, self.alpha, &y, self.force_loop.as_ref());
        let extra = [
            s.gravity[0] - self.kd[0] * s.qd[0],
            s.gravity[1] - self.kd[1] * s.qd[1],
        ];
        Ok((map_to_joints(&s.jacobian, &x, &extra), sigma))
    }
}

/// Diagonal gain blocks, the same for both arms.
pub fn same_for_both<const M: usize>(k: SMatrix<f64, M, M>) -> BlockPair<M, M> {
    [k, k]
}
