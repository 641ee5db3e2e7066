//! Operational-space regulation in the cooperative task space, ch. 5.
//!
//! `τ = J_tᵀ Φᵀ (Σ + α Σ̄) Φ⁻ᵀ K_p e_t − D + ĝ + Jᵀ W† ĝ_e [+ J_tᵀ Φᵀ Σ̄ (h_o,d + K_f (h_o,d − h_o))]`
//! — (5.10) for α = 1, (5.20) for α ∈ [0, 1], (5.39) with `ĝ_e`, (5.46) with the loop — where
//! `D = J_tᵀ K_d v_t` (5.20) or the joint damping `K_d q̇` of the experiments (5.38).
//!
//! Evaluated without forming Φ: `J_t = T J`, `Φ = U T⁻¹`, so
//! `J_tᵀ Φᵀ (Σ + α Σ̄) Φ⁻ᵀ = Jᵀ Uᵀ (Σ + α Σ̄) U⁻ᵀ Tᵀ = Jᵀ (W†W + α V V†) Tᵀ`: the kinetostatic
//! filter of (4.5) applied to the end-effector wrenches `Tᵀ K_p e_t`. The force-loop term is the
//! one of (4.26) by (5.48).
//!
//! `e_t = [e_a; e_r]` (5.12)–(5.14): position errors and quaternion errors (⚠ textbook sign,
//! digest §8), computed by the caller — planar (6.1)–(6.3) in [`crate::planar`].
//!
//! For arms of `N > M` joints the law leaves their self-motion free; the posture term
//! `Nᵀ K_n (q_n − q)` of [`crate::redundancy`] (`Nᵀ = I − Jᵀ J̄ᵀ`) holds it without loading the
//! object: at an equilibrium `Jᵀ (x − h) + Nᵀ τ_n = 0` splits, by `J̄ᵀ Jᵀ = I` and `J̄ᵀ Nᵀ = 0`,
//! into `x = h` — the end-effector statics of the law without the term — and `Nᵀ τ_n = 0`, so
//! the term moves the joints along the self-motion and leaves every end-effector pose and
//! wrench, hence the internal wrench, where they are.

use nalgebra::SMatrix;

use crate::error::ControlError;
use crate::gains::{check_alpha, check_positive_definite};
use crate::grasp::{Arms, BlockArms, BlockPair, ee_to_task, task_to_ee};
use crate::redundancy::Redundancy;
use crate::regulation::{
    Conditioning, InternalForceLoop, RegulationInputs, filtered_wrenches, map_to_joints,
};

/// The damping term of the operational-space laws (`K` arms of `N` joints).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping<const M: usize, const N: usize = M, const K: usize = 2> {
    /// `J_tᵀ K_d v_t`, `K_d = blockdiag(K_d,a, K_d,r, …)`, eq. (5.20).
    Task(BlockArms<M, M, K>),
    /// `K_d q̇` per arm, eq. (5.38): the variant used in the experiments.
    Joint(BlockArms<N, N, K>),
}

/// Operational-space regulation with kinetostatic filtering, eq. (5.20) (5.46 with the loop),
/// in a wrench space of dimension `M` on `K` arms (two by default) of `N ≥ M` joints.
///
/// For `K` arms the task variables are the absolute pose and each arm's pose relative to arm
/// 1 (arms 2 … K: the thesis' relative variable of each pair (1, k)), `e_t = [e_a; e_r,2; …]`
/// with `Tᵀ` of [`task_to_ee`] — for two arms (5.11)–(5.15) exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskSpaceFiltering<const M: usize, const N: usize = M, const K: usize = 2> {
    /// `K_p = blockdiag(K_p,a, K_p,r, …)`, (5.11): `[absolute, relative of arm 2, …]`.
    pub kp: BlockArms<M, M, K>,
    pub damping: Damping<M, N, K>,
    /// Filtering constant α ∈ [0, 1].
    pub alpha: f64,
    /// The internal-force loop of (5.46), if any.
    pub force_loop: Option<InternalForceLoop<M, K>>,
    /// For `N > M`: the posture stiffness `K_n` per arm of the term `Nᵀ K_n (q_n − q)`, if
    /// any ([`Self::torque_with_posture`]).
    pub posture: Option<BlockArms<N, N, K>>,
}

impl<const M: usize> TaskSpaceFiltering<M> {
    /// The law (5.20) on square arms; rejects non-positive-definite gains and α outside [0, 1].
    pub fn new(kp: BlockPair<M, M>, damping: Damping<M>, alpha: f64) -> Result<Self, ControlError> {
        Self::on_arms(kp, damping, alpha)
    }
}

impl<const M: usize, const N: usize, const K: usize> TaskSpaceFiltering<M, N, K> {
    /// The law (5.20) on `K` arms of `N ≥ M` joints; rejects non-positive-definite gains and
    /// α outside [0, 1].
    pub fn on_arms(
        kp: BlockArms<M, M, K>,
        damping: Damping<M, N, K>,
        alpha: f64,
    ) -> Result<Self, ControlError> {
        for k in &kp {
            check_positive_definite("K_p (task)", k)?;
        }
        match &damping {
            Damping::Task(kd) => kd
                .iter()
                .try_for_each(|k| check_positive_definite("K_d", k))?,
            Damping::Joint(kd) => kd
                .iter()
                .try_for_each(|k| check_positive_definite("K_d", k))?,
        }
        check_alpha(alpha)?;
        Ok(Self {
            kp,
            damping,
            alpha,
            force_loop: None,
            posture: None,
        })
    }

    /// Adds the posture term `Nᵀ K_n (q_n − q)` for arms of `N > M` joints; `k_n` must be
    /// positive definite.
    pub fn with_posture(mut self, k_n: BlockArms<N, N, K>) -> Result<Self, ControlError> {
        for k in &k_n {
            check_positive_definite("K_n (posture)", k)?;
        }
        self.posture = Some(k_n);
        Ok(self)
    }

    /// Adds the internal-force loop, eq. (5.46).
    pub fn with_force_loop(mut self, force_loop: InternalForceLoop<M, K>) -> Self {
        self.force_loop = Some(force_loop);
        self
    }

    /// `Tᵀ K_p e_t`: the end-effector wrenches of the proportional action.
    pub fn proportional_wrench(&self, e_t: &Arms<M, K>) -> Arms<M, K> {
        task_to_ee(&std::array::from_fn(|i| self.kp[i] * e_t[i]))
    }

    /// Joint torques at `s` for the task error `e_t = [e_a, e_r]` (no `J⁻¹` needed), without
    /// a posture term.
    pub fn torque(
        &self,
        s: &RegulationInputs<M, N, K>,
        e_t: &Arms<M, K>,
    ) -> Result<Arms<N, K>, ControlError> {
        self.torque_posture(s, e_t, None).map(|(tau, _)| tau)
    }

    /// [`Self::torque`] with the posture term toward the posture `q_n` when the law has one
    /// and the arms more than `M` joints (then `s` must carry the mass matrices); with the
    /// [`Conditioning`] of the `J_i` the term's generalised inverses checked, when it ran (for
    /// a telemetry).
    pub fn torque_with_posture(
        &self,
        s: &RegulationInputs<M, N, K>,
        e_t: &Arms<M, K>,
        q_n: &Arms<N, K>,
    ) -> Result<(Arms<N, K>, Option<[Conditioning; K]>), ControlError> {
        self.torque_posture(s, e_t, Some(q_n))
    }

    fn torque_posture(
        &self,
        s: &RegulationInputs<M, N, K>,
        e_t: &Arms<M, K>,
        q_n: Option<&Arms<N, K>>,
    ) -> Result<(Arms<N, K>, Option<[Conditioning; K]>), ControlError> {
        let y = self.proportional_wrench(e_t);
        let mut x = filtered_wrenches(s, self.alpha, &y, self.force_loop.as_ref());
        let mut extra = s.gravity;
        match &self.damping {
            Damping::Joint(kd) => {
                for i in 0..K {
                    extra[i] -= kd[i] * s.qd[i];
                }
            }
            Damping::Task(kd) => {
                let v: Arms<M, K> = std::array::from_fn(|i| s.jacobian[i] * s.qd[i]);
                let v_t = ee_to_task(&v);
                let d = task_to_ee::<M, K>(&std::array::from_fn(|i| kd[i] * v_t[i]));
                for i in 0..K {
                    x[i] -= d[i];
                }
            }
        }
        let mut conditioning = None;
        if let (Some(k_n), Some(q_n), true) = (&self.posture, q_n, N > M) {
            let maps = Redundancy::of_arms(s)?;
            for (i, r) in maps.iter().enumerate() {
                extra[i] += r.posture(&(k_n[i] * (q_n[i] - s.q[i])));
            }
            conditioning = Some(maps.map(|r| r.conditioning));
        }
        Ok((map_to_joints(&s.jacobian, &x, &extra), conditioning))
    }
}

/// `blockdiag(k_p I, k_o I)` of size `M` = 2 (planar: position x, y; orientation) or 6.
pub fn position_orientation_block<const M: usize>(
    k_position: f64,
    k_orientation: f64,
) -> SMatrix<f64, M, M> {
    let lin = if M == 3 { 2 } else { M / 2 };
    SMatrix::from_fn(|r, c| match (r == c, r < lin) {
        (true, true) => k_position,
        (true, false) => k_orientation,
        _ => 0.0,
    })
}
