//! The steady-state predictor: the static equilibrium of arms + object under a regulation law,
//! solved by Newton's method, independent of any time stepping (planar cell).
//!
//! Unknowns and equations (signs of the plant, digest §1 and §5):
//! * each arm: `τ_i(q, q̇ = 0, h) − g_i(q_i) − J_iᵀ h_i = 0` (2.50), `τ_i` the law evaluated with
//!   the measured wrenches equal to the true ones, `g_i` the plant's gravity;
//! * the object, with `C` at the midpoint of the EE frames ([`PlanarGrasp::Midpoint`]):
//!   `W h = g_e = [−m_e g; 0]` (2.52) at rest (the arms
//!   hold the weight up). So `h = W† g_e + V h_int` (2.13), and only `h_int` is open:
//!   - **rigid**: `h_int` is an unknown and the closure constraint keeps the pose of EE 2 in the
//!     planar frame of EE 1 at its rest value (3 more equations);
//!   - **compliant**: a linear spring between the two EE frames, at rest in the rest
//!     configuration: the plants' object (`cooperative::held_object::Spring`) in the plane,
//!     its stiffness the object's own planar reduction (`HeldObject::planar_stiffness`):
//!     `δ = [p_r − Rot(ϑ_1 − ϑ_1,0) p_r,0; ϑ_r − ϑ_r,0]`, stiffness `K` given in the planar axes
//!     of the rest configuration and carried by arm 1, `K_W = R̄ K R̄ᵀ`,
//!     `R̄ = blockdiag(Rot(ϑ_1 − ϑ_1,0), 1)`; EE 2 exerts `[f_2; μ_2] = K_W δ` (moment about its
//!     origin), EE 1 the opposite force and `μ_1 = −μ_2 − (p_2 − p_1) × f_2`, so the spring
//!     adds no external wrench; the object's weight is shared as `W† g_e`, plus for an elastic
//!     object the constant internal part of its weight's reactions at rest (a beam's sag). Pulling the EEs
//!     apart gives tension, `h_int,x > 0`; a squeeze gives compression, negative.
//!
//! The Jacobian of the residual is taken by central differences: it only steers Newton, the
//! accuracy of the answer is that of the residual (≈ 1e-12 N·m).

use cooperative::planar::PlanarCooperative;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};

use crate::error::ControlError;
use crate::grasp::{GraspMaps, Pair};
use crate::planar::{
    PlanarCell, PlanarGrasp, PlanarKinematics, PlanarWorkspace, planar_task_error,
    relative_in_frame1,
};
use crate::planar_regulator::{ArmAnswer, PlanarRegulator, PlanarScheme};

/// The held object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanarObject {
    /// Rigid, rigidly grasped.
    Rigid { mass: f64 },
    /// Compliant: a linear spring between the EE frames (planar stiffness `[x, y, ϑ]` in the
    /// planar axes of the rest configuration, carried by arm 1; N/m and N·m/rad). The `sim`
    /// plant's compliant object is massless: use `mass: 0` to match it. `weight`: how an
    /// elastic object's own weight reaches the grasps at rest (planar `h_1`, `h_2`: a clamped
    /// beam's reactions), in place of the rigid share `W† g_e`; the difference is a constant
    /// internal wrench (a beam's sag moments), `None` for the share alone.
    Compliant {
        mass: f64,
        stiffness: Matrix3<f64>,
        weight: Option<Pair<3>>,
    },
}

impl PlanarObject {
    fn mass(&self) -> f64 {
        match *self {
            PlanarObject::Rigid { mass } | PlanarObject::Compliant { mass, .. } => mass,
        }
    }
}

/// The predicted equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// `q_ss`.
    pub q: Pair<3>,
    /// `h_i` at `q_ss` (planar, about the EE origins).
    pub wrench: Pair<3>,
    /// `h_int,ss = V† h` (compression negative).
    pub internal_wrench: Vector3<f64>,
    /// `h_ext,ss = W h` (equals `g_e`).
    pub external_wrench: Vector3<f64>,
    /// `q_d − q_ss` (joint-space laws; the IK of the reference).
    pub joint_error: Pair<3>,
    /// `e_t,ss = [e_a; e_r]`, planar (6.1)–(6.3).
    pub task_error: Pair<3>,
    /// Cooperative variables at `q_ss`.
    pub cooperative: PlanarCooperative,
    pub iterations: usize,
    /// Largest residual component at the answer (N·m, m, rad).
    pub residual: f64,
}

/// Newton settings.
const MAX_ITERATIONS: usize = 60;
const STEP_Q: f64 = 1e-6;
const STEP_H: f64 = 1.0;

struct Problem<'a> {
    plant: &'a PlanarCell,
    object: PlanarObject,
    grasp: PlanarGrasp,
    rest_rel: Vector3<f64>,
    rest: PlanarKinematics,
    g_e: Vector3<f64>,
    /// The object's weight reactions beyond `W† g_e` at rest (see [`PlanarObject::Compliant`]).
    sag: Pair<3>,
    ws: PlanarWorkspace,
    kin: PlanarKinematics,
}

fn rot(a: f64) -> Matrix2<f64> {
    let (s, c) = a.sin_cos();
    Matrix2::new(c, -s, s, c)
}

impl Problem<'_> {
    fn unknowns(&self) -> usize {
        match self.object {
            PlanarObject::Rigid { .. } => 9,
            PlanarObject::Compliant { .. } => 6,
        }
    }

    /// `[h_1, h_2]` of the compliant object's spring (see the module docs).
    fn spring(&self) -> Pair<3> {
        let PlanarObject::Compliant { stiffness, .. } = self.object else {
            unreachable!()
        };
        let c = self.kin.cooperative();
        let c0 = self.rest.cooperative();
        let d_th1 = self.kin.pose[0].theta - self.rest.pose[0].theta;
        let dp = c.p_r - rot(d_th1) * c0.p_r;
        let delta = Vector3::new(dp.x, dp.y, c.theta_r - c0.theta_r);
        let mut r = Matrix3::identity();
        r.fixed_view_mut::<2, 2>(0, 0).copy_from(&rot(d_th1));
        let h2 = r * stiffness * r.transpose() * delta;
        let d = c.p_r;
        let moment = d.x * h2.y - d.y * h2.x;
        [Vector3::new(-h2.x, -h2.y, -h2.z - moment), h2]
    }

    /// Residual at `x`; also returns `(q, h)`.
    fn residual<L: PlanarScheme + Clone>(
        &mut self,
        reg: &mut PlanarRegulator<L>,
        x: &DVector<f64>,
        out: &mut DVector<f64>,
    ) -> Result<(Pair<3>, Pair<3>, GraspMaps<3>), ControlError> {
        let q = [
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
        ];
        self.plant.kinematics(&mut self.ws, &q, &mut self.kin);
        let maps = self.grasp.maps(&self.kin);
        let h = match self.object {
            PlanarObject::Rigid { .. } => maps.compose(&self.g_e, &Vector3::new(x[6], x[7], x[8])),
            PlanarObject::Compliant { .. } => {
                let share = maps.share_external(&self.g_e);
                let spring = self.spring();
                let sag = self.sag;
                [share[0] + spring[0] + sag[0], share[1] + spring[1] + sag[1]]
            }
        };
        let zero = [Vector3::zeros(); 2];
        let answer = reg.answer_at(&q, &zero, &h)?;
        for i in 0..2 {
            // A torque-controlled arm is in equilibrium (2.50); a position-controlled one sits
            // on its reference (the axis loops integrate the error away).
            let r = match answer[i] {
                ArmAnswer::Torque(tau) => {
                    tau - self.kin.gravity[i] - self.kin.jacobian[i].tr_mul(&h[i])
                }
                ArmAnswer::Position(q_r) => q[i] - q_r,
            };
            out.rows_mut(3 * i, 3).copy_from(&r);
        }
        if let PlanarObject::Rigid { .. } = self.object {
            let c = relative_in_frame1(&self.kin) - self.rest_rel;
            out.rows_mut(6, 3).copy_from(&c);
        }
        Ok((q, h, maps))
    }
}

/// Static equilibrium of `plant` holding `object` (at rest in configuration `rest`) under the
/// law of `regulator` with its current reference. `guess` defaults to the joint references
/// (joint space) or `rest`.
pub fn predict_planar<L: PlanarScheme + Clone>(
    plant: &PlanarCell,
    object: &PlanarObject,
    rest: &Pair<3>,
    regulator: &mut PlanarRegulator<L>,
    guess: Option<&Pair<3>>,
) -> Result<SteadyState, ControlError> {
    let mut ws = plant.workspace();
    let mut rest_kin = plant.kinematics_buffer();
    plant.kinematics(&mut ws, rest, &mut rest_kin);
    let mut p = Problem {
        plant,
        object: *object,
        grasp: PlanarGrasp::Midpoint,
        rest_rel: relative_in_frame1(&rest_kin),
        rest: rest_kin,
        g_e: plant.object_gravity(object.mass()),
        sag: [Vector3::zeros(); 2],
        ws,
        kin: rest_kin,
    };
    if let PlanarObject::Compliant {
        weight: Some(w), ..
    } = object
    {
        // The weight's reactions beyond the rigid share, at rest: purely internal.
        let share = p.grasp.maps(&p.rest).share_external(&p.g_e);
        p.sag = [w[0] - share[0], w[1] - share[1]];
    }
    let references = regulator.law().uses_joint_references();
    let start = match guess {
        Some(g) => *g,
        None if references => regulator.solve_references()?,
        None => *rest,
    };
    let n = p.unknowns();
    let mut x = DVector::zeros(n);
    for i in 0..2 {
        x.rows_mut(3 * i, 3).copy_from(&start[i]);
    }
    let mut f = DVector::zeros(n);
    let (mut fp, mut fm) = (DVector::zeros(n), DVector::zeros(n));
    let mut jac = DMatrix::zeros(n, n);
    let mut best = (f64::INFINITY, x.clone());
    let mut stalled = 0;
    let mut iterations = 0;
    for it in 0..MAX_ITERATIONS {
        iterations = it + 1;
        p.residual(regulator, &x, &mut f)?;
        let norm = f.amax();
        if norm < best.0 {
            // Keep going while Newton still halves the residual; at the rounding floor, a few
            // more tries and keep the best point.
            stalled = if norm < 0.5 * best.0 { 0 } else { stalled + 1 };
            best = (norm, x.clone());
        } else {
            stalled += 1;
        }
        if stalled >= 3 && best.0 < 1e-8 {
            break;
        }
        for k in 0..n {
            let h = if k < 6 { STEP_Q } else { STEP_H };
            let mut xp = x.clone();
            xp[k] += h;
            p.residual(regulator, &xp, &mut fp)?;
            xp[k] -= 2.0 * h;
            p.residual(regulator, &xp, &mut fm)?;
            jac.set_column(k, &((&fp - &fm) / (2.0 * h)));
        }
        let Some(dx) = jac.clone().lu().solve(&f) else {
            return Err(ControlError::NoConvergence {
                iterations,
                residual: norm,
            });
        };
        x -= dx;
    }
    let x = best.1;
    let (q, h, maps) = p.residual(regulator, &x, &mut f)?;
    let residual = f.amax();
    if !residual.is_finite() || residual > 1e-6 {
        return Err(ControlError::NoConvergence {
            iterations,
            residual,
        });
    }
    let cooperative = p.kin.cooperative();
    let q_d = if references {
        regulator.solve_references()?
    } else {
        q
    };
    Ok(SteadyState {
        q,
        wrench: h,
        internal_wrench: maps.internal(&h),
        external_wrench: maps.external(&h),
        joint_error: [q_d[0] - q[0], q_d[1] - q[1]],
        task_error: planar_task_error(&cooperative, regulator.reference()),
        cooperative,
        iterations,
        residual,
    })
}

/// The compress-5mm reference (thesis §6.4, task 1): the relative position shortened by 5 mm
/// along planar `x`, all else as in `start`.
pub fn compress_5mm_reference(start: &PlanarCooperative) -> PlanarCooperative {
    PlanarCooperative {
        p_r: start.p_r - Vector2::new(0.005, 0.0),
        ..*start
    }
}
