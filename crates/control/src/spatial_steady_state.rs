//! The steady-state predictor of the spatial laws: the static equilibrium of both whole arms
//! and a compliant object under a [`SpatialRegulator`], solved by Newton's method on the twelve
//! joints, independent of any time stepping.
//!
//! Equations (signs of the plant, as the planar predictor's, [`crate::steady_state`]): for each
//! arm `τ_i(q, q̇ = 0, h) − g_i(q_i) − J_iᵀ h_i = 0` (2.50), `τ_i` the law with the measured
//! wrenches equal to the true ones, `g_i` and `J_i` the true cell's, and `h = [h_1, h_2]` the
//! wrenches the end effectors exert on the object at their poses (the object's own
//! [`HeldObject::wrenches`] at rest: the very model both plants use). A compliant object only:
//! the rigid one adds the closure and `h_int` as unknowns.
//!
//! The Jacobian of the residual is taken by central differences: it steers Newton, the answer
//! is as accurate as the residual (≈ 1e-10 N·m).

use cooperative::held_object::HeldObject;
use nalgebra::{SMatrix, SVector, Vector6};

use crate::error::ControlError;
use crate::grasp::Pair;
use crate::spatial::{SpatialCell, SpatialKinematics};
use crate::spatial_regulator::SpatialRegulator;

/// Newton's iterations at most.
const ITERATIONS: usize = 60;
/// Converged when the largest torque residual is below this, N·m.
const TOLERANCE: f64 = 1e-9;

/// The predicted equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialSteadyState {
    /// Joint positions of the six revolute joints of each arm.
    pub q: Pair<6>,
    /// Wrenches the end effectors exert on the object (W, moments about each EE origin).
    pub wrench: Pair<6>,
    /// Internal wrench `h_int = V† h` with the regulator's grasp (W, compression negative).
    pub internal: Vector6<f64>,
    /// Largest torque residual at `q`, N·m.
    pub residual: f64,
    pub iterations: usize,
}

/// The residual of both arms' statics at `q`, and the wrenches and kinematics it used.
fn residual(
    reg: &mut SpatialRegulator,
    truth: &SpatialCell,
    object: &dyn HeldObject,
    q: &Pair<6>,
) -> Result<(SVector<f64, 12>, Pair<6>), ControlError> {
    let mut ws = truth.workspace();
    let mut kin = SpatialKinematics::zeros();
    truth.kinematics(&mut ws, q, &mut kin);
    let zero = Vector6::zeros();
    let h = object.wrenches(&kin.pose[0], &kin.pose[1], &zero, &zero);
    let tau = reg.torque_at(q, &[SVector::zeros(); 2], &h)?;
    let mut r = SVector::<f64, 12>::zeros();
    for i in 0..2 {
        let need = kin.gravity[i] + kin.jacobian[i].tr_mul(&h[i]);
        r.fixed_rows_mut::<6>(6 * i).copy_from(&(tau[i] - need));
    }
    Ok((r, h))
}

fn split(x: &SVector<f64, 12>) -> Pair<6> {
    [
        x.fixed_rows::<6>(0).into_owned(),
        x.fixed_rows::<6>(6).into_owned(),
    ]
}

/// The equilibrium of `reg` on the true cell `truth` holding `object`, from `guess` (the
/// start configuration keeps the branch). An error if Newton does not converge or the law
/// refuses a configuration on the way (a singular Jacobian).
pub fn predict_spatial(
    reg: &mut SpatialRegulator,
    truth: &SpatialCell,
    object: &dyn HeldObject,
    guess: &Pair<6>,
) -> Result<SpatialSteadyState, ControlError> {
    let stack = |q: &Pair<6>| {
        let mut x = SVector::<f64, 12>::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(&q[0]);
        x.fixed_rows_mut::<6>(6).copy_from(&q[1]);
        x
    };
    let mut x = stack(guess);
    let (mut r, mut h) = residual(reg, truth, object, &split(&x))?;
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
        let step = 1e-7;
        let mut jac = SMatrix::<f64, 12, 12>::zeros();
        for k in 0..12 {
            let (mut xp, mut xm) = (x, x);
            xp[k] += step;
            xm[k] -= step;
            let (rp, _) = residual(reg, truth, object, &split(&xp))?;
            let (rm, _) = residual(reg, truth, object, &split(&xm))?;
            jac.set_column(k, &((rp - rm) / (2.0 * step)));
        }
        let dx = jac.lu().solve(&(-r)).ok_or(ControlError::NoConvergence {
            iterations: iteration,
            residual: r.amax(),
        })?;
        // Backtracking: the full step unless it makes the residual worse.
        let mut scale = 1.0;
        loop {
            let trial = x + dx * scale;
            let (rt, ht) = residual(reg, truth, object, &split(&trial))?;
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
