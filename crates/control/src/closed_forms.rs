//! Closed-form steady states of the regulation laws, valid at any equilibrium `q_ss` (they are
//! consequences of it, not a way to find it): (4.4)/(4.8), (4.18), (4.24), (4.28) in joint space,
//! (5.24), (5.40), (5.44), (5.49) and (5.25)/(5.50) in the operational space.
//!
//! Derivation (the sign convention of the plant). At rest, arm `i` balances
//! `τ_i − g_i − J_iᵀ h_i = 0` (2.50) and the object `W h = g_e` (2.52): the arms hold its
//! weight, `g_e = [−m_e g; 0]`. With a law `τ = Jᵀ(P_α y + W† ĝ_e + V f) + ĝ`, `P_α = W†W + αVV†`
//! and `f` the force-loop term, `J` square:
//! `h = P_α y + W† ĝ_e + V f + J⁻ᵀ(ĝ − g)`. Applying `W` (with `W V = O`, `W W† = I`) and `V†`
//! (with `V† W† = O`, `V† V = I`):
//! * `W y = (g_e − ĝ_e) + W J⁻ᵀ (g − ĝ)` — the first lines of (4.18), (4.24), (5.40), (5.44);
//! * `h_int = h_int,d + (I + K_f)⁻¹ V† [α y − J⁻ᵀ (g − ĝ)]` — with `y = J⁻ᵀ K_p q̃` (joint space)
//!   or `y = Tᵀ K_p e_t` (operational space).
//!
//! ⚠ The second lines of (4.24) and (5.44) print `V† J⁻ᵀ (g − ĝ)`: with the first lines and
//! (2.50) the sign is the opposite, `−V† J⁻ᵀ (g − ĝ)` (the tests check the predictor against
//! this form and show that the printed one fails).

use nalgebra::{SMatrix, SVector};

use crate::error::ControlError;
use crate::grasp::{BlockPair, GraspMaps, Pair};
use crate::kinetostatic_filtering::KinetostaticFiltering;
use crate::regulation::{InternalForceLoop, solve_transpose};
use crate::task_space_filtering::TaskSpaceFiltering;

/// Errors of the controller's gravity model at `q_ss`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GravityErrors<const M: usize> {
    /// `g_e − ĝ_e` (object).
    pub object: SVector<f64, M>,
    /// `g_i − ĝ_i` (arms, joint torques).
    pub arms: Pair<M>,
}

impl<const M: usize> GravityErrors<M> {
    /// Perfect compensation.
    pub fn none() -> Self {
        Self {
            object: SVector::zeros(),
            arms: [SVector::zeros(); 2],
        }
    }
}

/// What the closed forms say at `q_ss`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedForm<const M: usize> {
    /// `W y − (g_e − ĝ_e) − W J⁻ᵀ (g − ĝ)`: zero at an equilibrium (first lines).
    pub external_residual: SVector<f64, M>,
    /// The steady-state internal wrench the second lines predict.
    pub internal_wrench: SVector<f64, M>,
}

fn closed_form<const M: usize>(
    grasp: &GraspMaps<M>,
    jacobian: &BlockPair<M, M>,
    q: &Pair<M>,
    y: &Pair<M>,
    alpha: f64,
    force_loop: Option<&InternalForceLoop<M>>,
    errors: &GravityErrors<M>,
) -> Result<ClosedForm<M>, ControlError> {
    let mut d = [SVector::<f64, M>::zeros(); 2];
    for i in 0..2 {
        d[i] = solve_transpose(i, &jacobian[i], &q[i], &errors.arms[i])?;
    }
    let external_residual = grasp.external(y) - errors.object - grasp.external(&d);
    let v = grasp.internal(y) * alpha - grasp.internal(&d);
    let internal_wrench = match force_loop {
        None => v,
        Some(fl) => {
            let a = SMatrix::<f64, M, M>::identity() + fl.kf;
            fl.h_int_d() + crate::linalg::solve(&a, &v).expect("I + K_f is positive definite")
        }
    };
    Ok(ClosedForm {
        external_residual,
        internal_wrench,
    })
}

/// Joint space: (4.4)/(4.8) (`α`, perfect gravity), (4.18) (`ĝ_e`), (4.24) ⚠ (`ĝ`), (4.28)
/// (force loop), with `y = J⁻ᵀ K_p q̃_ss`, `q̃ = q_d − q_ss`.
pub fn joint_space_steady_state<const M: usize>(
    law: &KinetostaticFiltering<M>,
    grasp: &GraspMaps<M>,
    jacobian: &BlockPair<M, M>,
    q: &Pair<M>,
    q_d: &Pair<M>,
    errors: &GravityErrors<M>,
) -> Result<ClosedForm<M>, ControlError> {
    let at = crate::regulation::RegulationInputs {
        q: *q,
        jacobian: *jacobian,
        ..crate::regulation::RegulationInputs::zeros()
    };
    let y = law.proportional_wrench(&at, q_d)?;
    closed_form(
        grasp,
        jacobian,
        q,
        &y,
        law.alpha,
        law.force_loop.as_ref(),
        errors,
    )
}

/// Operational space: (5.24) (`α`), (5.40) (`ĝ_e`), (5.44) ⚠ (`ĝ`), (5.49) (force loop), with
/// `y = Tᵀ K_p e_t,ss`.
pub fn task_space_steady_state<const M: usize>(
    law: &TaskSpaceFiltering<M>,
    grasp: &GraspMaps<M>,
    jacobian: &BlockPair<M, M>,
    q: &Pair<M>,
    e_t: &Pair<M>,
    errors: &GravityErrors<M>,
) -> Result<ClosedForm<M>, ControlError> {
    let y = law.proportional_wrench(e_t);
    closed_form(
        grasp,
        jacobian,
        q,
        &y,
        law.alpha,
        law.force_loop.as_ref(),
        errors,
    )
}

/// Kinematics at the virtual sticks, (5.25) and (5.50): `e_a,ss = 0` and
/// `h_int,ss = h_int,d + α (I + K_f,int)⁻¹ K_p,r e_r,ss`.
///
/// It also holds with sticks of opposite vectors `r_1 = −r_2` (`C` at the midpoint of the EE
/// frames of a rigid object), where `V† Tᵀ K_p e_t = K_p,r e_r` once `f_a = 0`; there the
/// absolute *position* error vanishes and the absolute orientation error balances the moment
/// of the relative force, `K_o,a ε̃_a = −S(p_r) f_r`.
pub fn virtual_stick_internal_wrench<const M: usize>(
    law: &TaskSpaceFiltering<M>,
    e_r: &SVector<f64, M>,
) -> SVector<f64, M> {
    let v = law.kp[1] * e_r * law.alpha;
    match &law.force_loop {
        None => v,
        Some(fl) => {
            let a = SMatrix::<f64, M, M>::identity() + fl.kf;
            fl.h_int_d() + crate::linalg::solve(&a, &v).expect("I + K_f is positive definite")
        }
    }
}
