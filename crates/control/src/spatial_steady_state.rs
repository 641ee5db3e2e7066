//! The steady-state predictor of the spatial laws: the static equilibrium of the `K` whole arms
//! (two by default) and their object under a [`SpatialRegulator`], solved by Newton's method on
//! the `KN` joints, independent of any time stepping. On redundant arms the law's posture term
//! ([`crate::redundancy`]) makes the equilibrium a point, not a family along the self-motion:
//! it is the one where the posture torque `Nᵀ τ_n` vanishes.
//!
//! Equations (signs of the plant, as the planar predictor's, [`crate::steady_state`]): for each
//! arm `τ_i(q, q̇ = 0, h) − g_i(q_i) − J_iᵀ h_i = 0` (2.50), `τ_i` the law with the measured
//! wrenches equal to the true ones, `g_i` and `J_i` the true cell's, and `h = [h_1, h_2]` the
//! wrenches the end effectors exert on the object at their poses:
//! * **compliant** ([`SpatialObject::Held`], two arms; [`SpatialObject::Network`], `K` arms):
//!   the object's own wrenches at rest — the very model both plants use; `KN` unknowns, the
//!   joints;
//! * **rigid** ([`SpatialObject::Rigid`]): `h = W† g_e + V h_int` (2.13) with `C` at the
//!   centroid of the EE origins (for two their midpoint), `g_e = [−m_e g; 0]` (the arms hold the
//!   weight up), `h_int` 6(K − 1) more unknowns (arms 2 … K's excesses), and 6(K − 1) more
//!   equations: the closure keeps the pose of each EE `k` in the frame of EE 1 at its rest
//!   value, `R_1ᵀ(p_k − p_1) − p_rk,0¹ = 0` and the rotation vector of `R_1ᵀR_k (R_rk,0¹)ᵀ`
//!   zero.
//!
//! The Jacobian of the residual is taken by central differences: it steers Newton, the answer
//! is as accurate as the residual (≈ 1e-10 N·m).

use cooperative::held_object::HeldObject;
use cooperative::n_arms::SpringNetwork;
use nalgebra::{DMatrix, DVector, Isometry3, SVector, Vector3, Vector6};

use crate::error::ControlError;
use crate::grasp::Arms;
use crate::spatial::{SpatialCell, SpatialGrasp, SpatialKinematics, Sticks};
use crate::spatial_regulator::SpatialRegulator;

/// Newton's iterations at most.
const ITERATIONS: usize = 60;
/// Converged when the largest torque residual is below this, N·m.
const TOLERANCE: f64 = 1e-9;

/// Where no Newton step lowers the residual any more, a residual below this is the rounding of
/// the torques, N·m: a stiff object (a contact grasp's pads, 16 MN/m each) turns the 1e-16 m
/// of the end-effector positions' rounding into ≈ 4e-9 N·m. The thesis' objects converge below
/// [`TOLERANCE`] before they stall.
const ROUNDING_FLOOR: f64 = 1e-7;

/// The closure's residual (m, rad) enters Newton's residual, and its line search, weighted by
/// this (N·m per m or rad: of the order of the arms' stiffness at the end effector, so that a
/// step that closes the chain is not refused for the torques it leaves); converged, it is below
/// `TOLERANCE / CLOSURE_WEIGHT` = 1e-12 m, rad.
const CLOSURE_WEIGHT: f64 = 1e3;

/// The predicted equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialSteadyState<const N: usize = 6, const K: usize = 2> {
    /// Joint positions of the `N` revolute joints of each arm.
    pub q: Arms<N, K>,
    /// Wrenches the end effectors exert on the object (W, moments about each EE origin).
    pub wrench: Arms<6, K>,
    /// Each arm's excess with the regulator's grasp ([`crate::grasp::GraspMaps::excess`], W):
    /// entries 2 … K are the internal wrench `V† h` (for two arms `excess[1]` is `h_int`,
    /// compression negative, [`Self::internal`]).
    pub excess: Arms<6, K>,
    /// Largest torque residual at `q`, N·m (and, rigid object, the closure's, weighted).
    pub residual: f64,
    pub iterations: usize,
}

impl<const N: usize> SpatialSteadyState<N> {
    /// The internal wrench of two arms, `h_int = V† h` (W, compression negative).
    pub fn internal(&self) -> Vector6<f64> {
        self.excess[1]
    }
}

/// The object of a spatial equilibrium of `K` arms.
#[derive(Debug, Clone, Copy)]
pub enum SpatialObject<'a, const K: usize = 2> {
    /// A deformable object between two end effectors: its wrenches from their poses (`K = 2`
    /// only; an error for other arm counts).
    Held(&'a dyn HeldObject),
    /// The compliant object of `K` arms, a network of the thesis' springs.
    Network(&'a SpringNetwork<K>),
    /// A rigid object of mass `mass` (kg, its centre at the centroid of the EE origins), grasped
    /// rigidly at the end-effector poses `rest` (W).
    Rigid {
        mass: f64,
        rest: [Isometry3<f64>; K],
    },
}

impl<const K: usize> SpatialObject<'_, K> {
    /// `KN` joints, and 6(K − 1) internal wrench components for a rigid object.
    fn unknowns(&self, joints: usize) -> usize {
        match self {
            SpatialObject::Held(_) | SpatialObject::Network(_) => K * joints,
            SpatialObject::Rigid { .. } => K * joints + 6 * (K - 1),
        }
    }
}

/// The residual at `x` (`[q_1; …; q_K]`, then `h_int` for a rigid object): every arm's statics,
/// and for a rigid object the closures (m, rad); also the wrenches it used.
fn residual<const N: usize, const K: usize>(
    reg: &mut SpatialRegulator<N, K>,
    truth: &SpatialCell<N, K>,
    object: &SpatialObject<K>,
    x: &DVector<f64>,
) -> Result<(DVector<f64>, Arms<6, K>), ControlError> {
    let q = split(x);
    let mut ws = truth.workspace();
    let mut kin = SpatialKinematics::<N, K>::zeros();
    truth.kinematics(&mut ws, &q, &mut kin);
    let zero = Vector6::zeros();
    let h: Arms<6, K> = match object {
        SpatialObject::Held(held) => {
            let [x1, x2] = kin.pose[..] else {
                return Err(ControlError::ArmCount { arms: K });
            };
            let h = held.wrenches(&x1, &x2, &zero, &zero);
            std::array::from_fn(|i| h[i])
        }
        SpatialObject::Network(network) => network.wrenches(&kin.pose, &[zero; K]),
        SpatialObject::Rigid { mass, .. } => {
            let grasp = SpatialGrasp {
                sticks: Sticks::Midpoint,
                frames: [nalgebra::UnitQuaternion::identity(); K],
            };
            let weight = -truth.gravity * *mass;
            let g_e = Vector6::new(weight.x, weight.y, weight.z, 0.0, 0.0, 0.0);
            let e: Arms<6, K> = std::array::from_fn(|k| match k {
                0 => Vector6::zeros(),
                _ => Vector6::from_iterator(x.rows(K * N + 6 * (k - 1), 6).iter().copied()),
            });
            grasp.maps(&kin).compose_excess(&g_e, &e)
        }
    };
    let tau = reg.torque_at(&q, &[SVector::zeros(); K], &h)?;
    let mut r = DVector::zeros(object.unknowns(N));
    for i in 0..K {
        let need = kin.gravity[i] + kin.jacobian[i].tr_mul(&h[i]);
        r.rows_mut(N * i, N).copy_from(&(tau[i] - need));
    }
    if let SpatialObject::Rigid { rest, .. } = object {
        for k in 1..K {
            let in_1 = |x: &[Isometry3<f64>; K]| x[0].inverse() * x[k];
            let (now, then) = (in_1(&kin.pose), in_1(rest));
            let dp: Vector3<f64> = now.translation.vector - then.translation.vector;
            let dr = (now.rotation * then.rotation.inverse()).scaled_axis();
            let row = K * N + 6 * (k - 1);
            r.rows_mut(row, 3).copy_from(&(dp * CLOSURE_WEIGHT));
            r.rows_mut(row + 3, 3).copy_from(&(dr * CLOSURE_WEIGHT));
        }
    }
    Ok((r, h))
}

fn split<const N: usize, const K: usize>(x: &DVector<f64>) -> Arms<N, K> {
    std::array::from_fn(|k| SVector::<f64, N>::from_iterator(x.rows(N * k, N).iter().copied()))
}

/// The equilibrium of `reg` on the true cell `truth` holding `object`, from `guess` (the
/// start configuration keeps the branch). An error if Newton does not converge or the law
/// refuses a configuration on the way (a singular Jacobian).
pub fn predict_spatial<const N: usize, const K: usize>(
    reg: &mut SpatialRegulator<N, K>,
    truth: &SpatialCell<N, K>,
    object: &SpatialObject<K>,
    guess: &Arms<N, K>,
) -> Result<SpatialSteadyState<N, K>, ControlError> {
    let n = object.unknowns(N);
    let mut x = DVector::zeros(n);
    for (k, g) in guess.iter().enumerate() {
        x.rows_mut(N * k, N).copy_from(g);
    }
    let (mut r, mut h) = residual(reg, truth, object, &x)?;
    let mut stalled = false;
    for iteration in 0..ITERATIONS {
        if r.amax() < TOLERANCE || stalled {
            let q = split(&x);
            let excess = reg
                .inputs_at(&q, &[SVector::zeros(); K], &h)
                .grasp
                .excess(&h);
            return Ok(SpatialSteadyState {
                q,
                wrench: h,
                excess,
                residual: r.amax(),
                iterations: iteration,
            });
        }
        // Joints in rad, internal wrenches in N: steps of their scales.
        let mut jac = DMatrix::zeros(n, n);
        for k in 0..n {
            let step = if k < K * N { 1e-7 } else { 1e-4 };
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
            if rt.amax() < r.amax() {
                (x, r, h) = (trial, rt, ht);
                break;
            }
            if scale < 1e-3 {
                // No step lowers the residual: below `ROUNDING_FLOOR` it is rounding, not
                // an equilibrium missed, and `x` is the answer.
                stalled = r.amax() < ROUNDING_FLOOR;
                if !stalled {
                    (x, r, h) = (trial, rt, ht);
                }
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
