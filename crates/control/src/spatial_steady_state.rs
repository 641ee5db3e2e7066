//! The steady-state predictor of the spatial laws: the static equilibrium of both whole arms
//! and a compliant object under a [`SpatialRegulator`], solved by Newton's method on the `2N`
//! joints, independent of any time stepping. On redundant arms the law's posture term
//! ([`crate::redundancy`]) makes the equilibrium a point, not a family along the self-motion:
//! it is the one where the posture torque `Nᵀ τ_n` vanishes.
//!
//! Equations (signs of the plant, as the planar predictor's, [`crate::steady_state`]): for each
//! arm `τ_i(q, q̇ = 0, h) − g_i(q_i) − J_iᵀ h_i = 0` (2.50), `τ_i` the law with the measured
//! wrenches equal to the true ones, `g_i` and `J_i` the true cell's, and `h = [h_1, h_2]` the
//! wrenches the end effectors exert on the object at their poses:
//! * **compliant** ([`SpatialObject::Held`]): the object's own [`HeldObject::wrenches`] at rest
//!   — the very model both plants use; `2N` unknowns, the joints;
//! * **rigid** ([`SpatialObject::Rigid`]): `h = W† g_e + V h_int` (2.13) with `C` at the
//!   midpoint of the EE origins, `g_e = [−m_e g; 0]` (the arms hold the weight up), `h_int`
//!   six more unknowns, and six more equations: the closure keeps the pose of EE 2 in the frame
//!   of EE 1 at its rest value, `R_1ᵀ(p_2 − p_1) − p_r,0¹ = 0` and the rotation vector of
//!   `R_1ᵀR_2 (R_r,0¹)ᵀ` zero.
//!
//! The Jacobian of the residual is taken by central differences: it steers Newton, the answer
//! is as accurate as the residual (≈ 1e-10 N·m).

use cooperative::held_object::HeldObject;
use nalgebra::{DMatrix, DVector, Isometry3, SVector, Vector3, Vector6};

use crate::error::ControlError;
use crate::grasp::Pair;
use crate::spatial::{SpatialCell, SpatialGrasp, SpatialKinematics, Sticks};
use crate::spatial_regulator::SpatialRegulator;

/// Newton's iterations at most.
const ITERATIONS: usize = 60;
/// Converged when the largest torque residual is below this, N·m.
const TOLERANCE: f64 = 1e-9;

/// The closure's residual (m, rad) enters Newton's residual, and its line search, weighted by
/// this (N·m per m or rad: of the order of the arms' stiffness at the end effector, so that a
/// step that closes the chain is not refused for the torques it leaves); converged, it is below
/// `TOLERANCE / CLOSURE_WEIGHT` = 1e-12 m, rad.
const CLOSURE_WEIGHT: f64 = 1e3;

/// The predicted equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialSteadyState<const N: usize = 6> {
    /// Joint positions of the `N` revolute joints of each arm.
    pub q: Pair<N>,
    /// Wrenches the end effectors exert on the object (W, moments about each EE origin).
    pub wrench: Pair<6>,
    /// Internal wrench `h_int = V† h` with the regulator's grasp (W, compression negative).
    pub internal: Vector6<f64>,
    /// Largest torque residual at `q`, N·m (and, rigid object, the closure's, weighted).
    pub residual: f64,
    pub iterations: usize,
}

/// The object of a spatial equilibrium.
#[derive(Debug, Clone, Copy)]
pub enum SpatialObject<'a> {
    /// A deformable object: its wrenches from the end-effector poses.
    Held(&'a dyn HeldObject),
    /// A rigid object of mass `mass` (kg, its centre at the midpoint of the EE origins), grasped
    /// rigidly at the end-effector poses `rest` (W).
    Rigid {
        mass: f64,
        rest: [Isometry3<f64>; 2],
    },
}

impl SpatialObject<'_> {
    /// `2N` joints, and six internal wrench components for a rigid object.
    fn unknowns(&self, joints: usize) -> usize {
        match self {
            SpatialObject::Held(_) => 2 * joints,
            SpatialObject::Rigid { .. } => 2 * joints + 6,
        }
    }
}

/// The residual at `x` (`[q_1; q_2]`, then `h_int` for a rigid object): both arms' statics, and
/// for a rigid object the closure (m, rad); also the wrenches it used.
fn residual<const N: usize>(
    reg: &mut SpatialRegulator<N>,
    truth: &SpatialCell<N>,
    object: &SpatialObject,
    x: &DVector<f64>,
) -> Result<(DVector<f64>, Pair<6>), ControlError> {
    let q = split(x);
    let mut ws = truth.workspace();
    let mut kin = SpatialKinematics::<N>::zeros();
    truth.kinematics(&mut ws, &q, &mut kin);
    let zero = Vector6::zeros();
    let h = match object {
        SpatialObject::Held(held) => held.wrenches(&kin.pose[0], &kin.pose[1], &zero, &zero),
        SpatialObject::Rigid { mass, .. } => {
            let grasp = SpatialGrasp {
                sticks: Sticks::Midpoint,
                frames: [nalgebra::UnitQuaternion::identity(); 2],
            };
            let weight = -truth.gravity * *mass;
            let g_e = Vector6::new(weight.x, weight.y, weight.z, 0.0, 0.0, 0.0);
            let h_int = Vector6::from_iterator(x.rows(2 * N, 6).iter().copied());
            grasp.maps(&kin).compose(&g_e, &h_int)
        }
    };
    let tau = reg.torque_at(&q, &[SVector::zeros(); 2], &h)?;
    let mut r = DVector::zeros(object.unknowns(N));
    for i in 0..2 {
        let need = kin.gravity[i] + kin.jacobian[i].tr_mul(&h[i]);
        r.rows_mut(N * i, N).copy_from(&(tau[i] - need));
    }
    if let SpatialObject::Rigid { rest, .. } = object {
        let in_1 = |x: &[Isometry3<f64>; 2]| x[0].inverse() * x[1];
        let (now, then) = (in_1(&kin.pose), in_1(rest));
        let dp: Vector3<f64> = now.translation.vector - then.translation.vector;
        let dr = (now.rotation * then.rotation.inverse()).scaled_axis();
        r.rows_mut(2 * N, 3).copy_from(&(dp * CLOSURE_WEIGHT));
        r.rows_mut(2 * N + 3, 3).copy_from(&(dr * CLOSURE_WEIGHT));
    }
    Ok((r, h))
}

fn split<const N: usize>(x: &DVector<f64>) -> Pair<N> {
    [0, N].map(|k| SVector::<f64, N>::from_iterator(x.rows(k, N).iter().copied()))
}

/// The equilibrium of `reg` on the true cell `truth` holding `object`, from `guess` (the
/// start configuration keeps the branch). An error if Newton does not converge or the law
/// refuses a configuration on the way (a singular Jacobian).
pub fn predict_spatial<const N: usize>(
    reg: &mut SpatialRegulator<N>,
    truth: &SpatialCell<N>,
    object: &SpatialObject,
    guess: &Pair<N>,
) -> Result<SpatialSteadyState<N>, ControlError> {
    let n = object.unknowns(N);
    let mut x = DVector::zeros(n);
    x.rows_mut(0, N).copy_from(&guess[0]);
    x.rows_mut(N, N).copy_from(&guess[1]);
    let (mut r, mut h) = residual(reg, truth, object, &x)?;
    for iteration in 0..ITERATIONS {
        if r.amax() < TOLERANCE {
            let q = split(&x);
            let internal = reg
                .inputs_at(&q, &[SVector::zeros(); 2], &h)
                .grasp
                .internal(&h);
            return Ok(SpatialSteadyState {
                q,
                wrench: h,
                internal,
                residual: r.amax(),
                iterations: iteration,
            });
        }
        // Joints in rad, internal wrenches in N: steps of their scales.
        let mut jac = DMatrix::zeros(n, n);
        for k in 0..n {
            let step = if k < 2 * N { 1e-7 } else { 1e-4 };
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += step;
            xm[k] -= step;
            let (rp, _) = residual(reg, truth, object, &xp)?;
            let (rm, _) = residual(reg, truth, object, &xm)?;
            jac.set_column(k, &((rp - rm) / (2.0 * step)));
        }
        let dx = jac.lu().solve(&(-&r)).ok_or(ControlError::NoConvergence {
            iterations: iteration,
            residual: r.amax(),
        })?;
        // Backtracking: the full step unless it makes the residual worse.
        let mut scale = 1.0;
        loop {
            let trial = &x + &dx * scale;
            let (rt, ht) = residual(reg, truth, object, &trial)?;
            if rt.amax() < r.amax() || scale < 1e-3 {
                (x, r, h) = (trial, rt, ht);
                break;
            }
            scale *= 0.5;
        }
    }
    Err(ControlError::NoConvergence {
        iterations: ITERATIONS,
        residual: r.amax(),
    })
}
