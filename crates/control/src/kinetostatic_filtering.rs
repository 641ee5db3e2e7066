//! Joint-space regulation with kinetostatic filtering, ch. 4.
//!
//! `τ = Jᵀ (W†W + α V V†) J⁻ᵀ K_p q̃ − K_d q̇ + ĝ + Jᵀ W† ĝ_e [+ Jᵀ V (h_int,d + K_f (h_int,d − h_int))]`
//! with `q̃ = q_d − q`: (4.1) for α = 1, (4.5) for any α ∈ [0, 1], with imperfect object gravity
//! (4.17) through `ĝ_e`, imperfect arm gravity through `ĝ` (4.24), and the internal-force loop
//! (4.26). The gains are decentralised (block diagonal per arm), as in the thesis.
//!
//! For arms of `N > M` joints (a Panda, an xArm7 on the laws of dimension 6) `J⁻ᵀ` is the
//! dynamically consistent `J̄ᵀ` and the posture term `Nᵀ K_p q̃` is added
//! ([`crate::redundancy`], which says what (4.5) then means); for `N = M` the law is the
//! thesis' exactly, the same arithmetic as before redundancy was written.

use nalgebra::SMatrix;

use crate::error::ControlError;
use crate::gains::check_filtered_pd;
use crate::grasp::{Arms, BlockArms, BlockPair};
use crate::redundancy::Redundancy;
use crate::regulation::{
    Conditioning, InternalForceLoop, RegulationInputs, filtered_wrenches, map_to_joints, resize,
    solve_transpose_conditioned, square,
};

/// Kinetostatic filtering, eq. (4.5) (with the loop of (4.26) when `force_loop` is set), in a
/// wrench space of dimension `M` on `K` arms (two by default) of `N ≥ M` joints; for `K` arms
/// the filter `W†W + α V V†` and the loop of `K` arms ([`crate::grasp`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinetostaticFiltering<const M: usize, const N: usize = M, const K: usize = 2> {
    /// `K_p` per arm (symmetric positive definite).
    pub kp: BlockArms<N, N, K>,
    /// `K_d` per arm (symmetric positive definite).
    pub kd: BlockArms<N, N, K>,
    /// Filtering constant α ∈ [0, 1]: 1 is (4.1), 0 removes the internal part entirely.
    pub alpha: f64,
    /// The internal-force loop of (4.26), if any.
    pub force_loop: Option<InternalForceLoop<M, K>>,
    /// For `N > M`: whether the posture term `Nᵀ K_p q̃` is applied (without it the arms'
    /// self-motion has no stiffness; kept as a switch to show what it changes). No effect for
    /// `N = M`, where `Nᵀ = 0`.
    pub posture: bool,
}

/// What the proportional action gives at one configuration: the end-effector wrenches
/// `J⁻ᵀ K_p q̃` (or `J̄ᵀ K_p q̃`), the conditioning of the `J_i` checked, and for `N > M` the
/// posture torques `Nᵀ K_p q̃`.
struct Proportional<const M: usize, const N: usize, const K: usize> {
    wrench: Arms<M, K>,
    conditioning: [Conditioning; K],
    posture: Option<Arms<N, K>>,
}

impl<const M: usize> KinetostaticFiltering<M> {
    /// The law (4.5) on square arms; rejects non-positive-definite gains and α outside [0, 1].
    pub fn new(kp: BlockPair<M, M>, kd: BlockPair<M, M>, alpha: f64) -> Result<Self, ControlError> {
        Self::on_arms(kp, kd, alpha)
    }
}

impl<const M: usize, const N: usize, const K: usize> KinetostaticFiltering<M, N, K> {
    /// The law (4.5) on `K` arms of `N ≥ M` joints (the posture term on); rejects
    /// non-positive-definite gains and α outside [0, 1].
    pub fn on_arms(
        kp: BlockArms<N, N, K>,
        kd: BlockArms<N, N, K>,
        alpha: f64,
    ) -> Result<Self, ControlError> {
        check_filtered_pd(&kp, &kd, alpha)?;
        Ok(Self {
            kp,
            kd,
            alpha,
            force_loop: None,
            posture: true,
        })
    }

    /// Adds the internal-force loop, eq. (4.26).
    pub fn with_force_loop(mut self, force_loop: InternalForceLoop<M, K>) -> Self {
        self.force_loop = Some(force_loop);
        self
    }

    /// The same law without the posture term (arms of `N > M` joints).
    pub fn without_posture(mut self) -> Self {
        self.posture = false;
        self
    }

    /// `J⁻ᵀ K_p (q_d − q)` (`J̄ᵀ K_p (q_d − q)` for `N > M`, which needs the mass matrices of
    /// `s`): the end-effector wrenches of the proportional action at `s.q`. Fails (no panic) if
    /// a `J_i` is singular.
    pub fn proportional_wrench(
        &self,
        s: &RegulationInputs<M, N, K>,
        q_d: &Arms<N, K>,
    ) -> Result<Arms<M, K>, ControlError> {
        self.proportional(s, q_d).map(|p| p.wrench)
    }

    fn proportional(
        &self,
        s: &RegulationInputs<M, N, K>,
        q_d: &Arms<N, K>,
    ) -> Result<Proportional<M, N, K>, ControlError> {
        let mut out = Proportional {
            wrench: [nalgebra::SVector::zeros(); K],
            conditioning: [Conditioning {
                sigma_min: 0.0,
                manipulability: 0.0,
            }; K],
            posture: None,
        };
        if N == M {
            for i in 0..K {
                let kq = self.kp[i] * (q_d[i] - s.q[i]);
                (out.wrench[i], out.conditioning[i]) = solve_transpose_conditioned(
                    i,
                    &square(&s.jacobian[i]),
                    &resize(&s.q[i]),
                    &resize(&kq),
                )?;
            }
            return Ok(out);
        }
        let maps = Redundancy::of_arms(s)?;
        let mut posture = [nalgebra::SVector::zeros(); K];
        for (i, r) in maps.iter().enumerate() {
            let kq = self.kp[i] * (q_d[i] - s.q[i]);
            out.wrench[i] = r.wrench(&kq);
            out.conditioning[i] = r.conditioning;
            posture[i] = r.posture(&kq);
        }
        out.posture = self.posture.then_some(posture);
        Ok(out)
    }

    /// Joint torques at `s` for the joint references `q_d`. Fails (no panic) if a `J_i` is
    /// singular, since the law needs `J⁻ᵀ`.
    pub fn torque(
        &self,
        s: &RegulationInputs<M, N, K>,
        q_d: &Arms<N, K>,
    ) -> Result<Arms<N, K>, ControlError> {
        self.torque_conditioned(s, q_d).map(|(tau, _)| tau)
    }

    /// [`Self::torque`] and the [`Conditioning`] of the `J_i` the law checked on the way (for a
    /// telemetry).
    pub fn torque_conditioned(
        &self,
        s: &RegulationInputs<M, N, K>,
        q_d: &Arms<N, K>,
    ) -> Result<(Arms<N, K>, [Conditioning; K]), ControlError> {
        let p = self.proportional(s, q_d)?;
        let x = filtered_wrenches(s, self.alpha, &p.wrench, self.force_loop.as_ref());
        let mut extra: Arms<N, K> = std::array::from_fn(|i| s.gravity[i] - self.kd[i] * s.qd[i]);
        if let Some(posture) = p.posture {
            for (e, p) in extra.iter_mut().zip(&posture) {
                *e += p;
            }
        }
        Ok((map_to_joints(&s.jacobian, &x, &extra), p.conditioning))
    }
}

/// Diagonal gain blocks, the same for both arms.
pub fn same_for_both<const M: usize>(k: SMatrix<f64, M, M>) -> BlockPair<M, M> {
    [k, k]
}
