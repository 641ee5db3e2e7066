//! Model-based trajectory tracking with kinetostatic filtering (the step chapter 7 names:
//! "strategie di controllo di traiettoria basate sul modello con filtraggio cinetostatico").
//!
//! ## Derivation (planar cell, square `J_i`)
//! The closed chain of §2.5: each arm `M_i q̈_i + C_i q̇_i + g_i + F_i(q̇_i) = τ_i − J_iᵀ h_i`
//! (2.50)–(2.51), `h_i` the wrench end effector `i` exerts on the object, and the object
//! `W h = M_o a_C + g_e` (2.52)–(2.57) (planar: `M_o = diag(m, m, I)`, no gyroscopic term,
//! `g_e = [0, m g, 0]` the weight held up, `C` at the midpoint). A motion `x_d(t)` of the
//! cooperative variables that the closure admits is an exact solution of this chain when every
//! arm gets the joint acceleration `q̈_d` and the object gets the external wrench it needs,
//! `h_o,d = M_o a_C,d + g_e`, through the grasp: `h = W† h_o,d + V h_int,d`. The law adds to this
//! feedforward a feedback acting on the errors, filtered along the internal directions as in
//! (4.5)/(5.20):
//!
//! `τ = Jᵀ [(W†W + α V V†) y + W† (M̂_o a_C,r + ĝ_e) (+ V (h_int,d + K_f (h_int,d − h_int)))]`
//! `  + M̂ q̈_ff + Ĉ q̇ + F̂(q̇_d) + ĝ + τ_D`
//!
//! - **joint space**: `q_d, q̇_d, q̈_d` from the on-line inverse kinematics of `x_d, ẋ_d, ẍ_d`
//!   ([`crate::planar::PlanarCell::joint_motion`]); `q̈_ff = q̈_d`; `y = J⁻ᵀ S K_p q̃`,
//!   `τ_D = S K_d (q̇_d − q̇)`;
//! - **operational space**: `q̈_ff = J⁻¹ (T⁻¹ ẍ_t,d − J̇ q̇)`, `q̇_d = J⁻¹ T⁻¹ ẋ_t,d`; with
//!   inertia shaping `y = Λ̂ T⁻¹ K_p e_t` (`Λ̂ = J⁻ᵀ M̂ J⁻¹`; the angle rows of `e_t` as
//!   `2 sin(ϑ̃/2)`, an angle), `τ_D = M̂ J⁻¹ T⁻¹ K_d ė_t`; with
//!   stiffness feedback `y = Tᵀ K_p e_t` (5.20) and the joint damping `τ_D = K_d (q̇_d − q̇)` of
//!   the experiments (5.38).
//!
//! `S = M̂(q)` (**inertia shaping**, computed torque: the gains are `s⁻²`, `s⁻¹`) or `S = I`
//! (**stiffness feedback**: the thesis' gains, N·m/rad). `a_C,r` is the object's reference
//! acceleration: `ẍ_a,d` with stiffness feedback; with inertia shaping the one the feedback
//! asks for (joint space: the mean of `J_i q̈_r,i + J̇_i q̇_i`, `q̈_r = q̈_d + K_d q̃̇ + K_p q̃`;
//! operational space: `ẍ_a,d + K_d,a ė_a + K_p,a e_a`), so that the object's inertia does not
//! slow the error dynamics down.
//!
//! With inertia shaping, an exact model and α = 1, the errors obey `ë + K_d ė + K_p e = 0` along
//! every direction the closure leaves free: substituting the law into the chain gives
//! `M (q̈ − q̈_r) = Jᵀ (W† h_o,r + V h_int,d − h)`; the motions the closure admits are
//! `J⁻¹ Wᵀ δa` and `W V = 0`, `W W† = I`, so `(W Λ Wᵀ + M_o) δa = 0`. With α < 1 the internal
//! part of the proportional action is cut to α of itself, and the object's stiffness takes the
//! rest (the errors the filter leaves to the object, finding (c)). The damping `τ_D` is not
//! filtered, as in (4.5) and (5.38).
//!
//! **Reduction to the thesis' regulators**: with stiffness feedback, a constant set point
//! (`ẋ_d = ẍ_d = 0`) and the model terms off (`feedforward = false`: no `M̂ q̈_ff`, `Ĉ q̇`,
//! `F̂`, `M̂_o a`), `τ_D = −K_d q̇` and the law is (4.5) in joint space and (5.20) with the joint
//! damping (5.38) in operational space, term for term; with the loop, (4.26)/(5.46).
//!
//! "`M̂ = 0` gives (4.5)" holds for stiffness feedback only: with inertia shaping `M̂` also
//! scales the feedback, which it would switch off.
//!
//! Friction is compensated at the desired velocity `q̇_d` (smooth; the measured `q̇` is a
//! difference quotient), with the model's eq. (6.4); while `q̇` is far from `q̇_d` (a transient
//! from an initial error) the plant's friction at `q̇`, in its steep stick zone, is not the one
//! compensated. Frames and signs are those of [`crate::planar`] (planar frame, wrenches the end
//! effectors exert on the object, compression negative). The task follower gives `ẍ_d` at the
//! middle of the 2 ms period the torques are held (`scenario::planar::PlanarTasked`).

use nalgebra::{Matrix3, Vector3};

use crate::error::ControlError;
use crate::gains::check_filtered_pd;
use crate::grasp::{BlockPair, Pair, ee_to_task, task_to_ee, task_to_ee_twist};
use crate::planar_regulator::{ArmAnswer, Needs, PlanarScheme, SchemeInputs};
use crate::regulation::{
    InternalForceLoop, filtered_wrenches, map_to_joints, solve_jacobian, solve_transpose,
};

/// Where the feedback is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackingSpace {
    /// Joint errors against the on-line inverse kinematics of the trajectory.
    Joint,
    /// Task errors of the absolute and relative variables, (6.1)–(6.3).
    Operational,
}

/// How the feedback becomes torques.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feedback {
    /// Computed torque: the feedback accelerations times `M̂` (joint) or `Λ̂` (task). Gains in
    /// s⁻² (`K_p`) and s⁻¹ (`K_d`): the error dynamics they set are the model's exactly.
    Inertia,
    /// The thesis' PD: `K_p` in N·m/rad (joint) or N/m, N·m/rad (task), `K_d` joint damping.
    Stiffness,
}

/// The tracking law of the module doc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryTracking {
    pub space: TrackingSpace,
    pub feedback: Feedback,
    /// `K_p`: per arm (joint space) or `[absolute, relative]` (operational space).
    pub kp: BlockPair<3, 3>,
    /// `K_d`: per arm in joint space and with stiffness feedback (joint damping), else
    /// `[absolute, relative]`.
    pub kd: BlockPair<3, 3>,
    /// Filtering constant α ∈ [0, 1] of the proportional action.
    pub alpha: f64,
    /// The model terms `M̂ q̈_ff + Ĉ q̇ + F̂(q̇_d)` and the object's `M̂_o a_C,r`.
    pub feedforward: bool,
    pub force_loop: Option<InternalForceLoop<3>>,
}

impl TrajectoryTracking {
    /// Rejects non-positive-definite gains and α outside [0, 1].
    pub fn new(
        space: TrackingSpace,
        feedback: Feedback,
        kp: BlockPair<3, 3>,
        kd: BlockPair<3, 3>,
        alpha: f64,
        feedforward: bool,
    ) -> Result<Self, ControlError> {
        check_filtered_pd(&kp, &kd, alpha)?;
        Ok(Self {
            space,
            feedback,
            kp,
            kd,
            alpha,
            feedforward,
            force_loop: None,
        })
    }

    pub fn with_force_loop(mut self, force_loop: InternalForceLoop<3>) -> Self {
        self.force_loop = Some(force_loop);
        self
    }

    /// Joint torques of both arms at `s`; in joint space `q_d` gets the joint references (the
    /// operational-space law, like (5.20), leaves it).
    pub fn torque(&self, s: &SchemeInputs, q_d: &mut Pair<3>) -> Result<Pair<3>, ControlError> {
        let st = s.state;
        let dynamics = s.dynamics;
        let m_hat = |i: usize| dynamics.mass[i];
        let shape = |i: usize, v: Vector3<f64>| match self.feedback {
            Feedback::Inertia => m_hat(i) * v,
            Feedback::Stiffness => v,
        };
        let ee_rate_d = s.motion.ee_rates();
        let ee_acc_d = s.motion.ee_accelerations();
        let zero = [Vector3::zeros(); 2];
        // Per arm: y (wrench to filter), τ_D (damping), q̇_d (friction), q̈_ff, and the
        // object's reference acceleration.
        let (y, damping, qd_d, qdd_ff, a_obj) = match self.space {
            TrackingSpace::Joint => {
                let d = s.desired;
                *q_d = d.q;
                let mut y = zero;
                let mut damping = zero;
                let mut ee_acc_r = zero;
                for i in 0..2 {
                    let q_err = d.q[i] - st.q[i];
                    let qd_err = d.qd[i] - st.qd[i];
                    let up = shape(i, self.kp[i] * q_err);
                    y[i] = solve_transpose(i, &st.jacobian[i], &st.q[i], &up)?;
                    damping[i] = shape(i, self.kd[i] * qd_err);
                    let qdd_r = d.qdd[i] + self.kd[i] * qd_err + self.kp[i] * q_err;
                    ee_acc_r[i] = st.jacobian[i] * qdd_r + dynamics.drift[i];
                }
                let a_obj = match self.feedback {
                    Feedback::Inertia => ee_to_task(&ee_acc_r)[0],
                    Feedback::Stiffness => ee_to_task(&ee_acc_d)[0],
                };
                (y, damping, d.qd, d.qdd, a_obj)
            }
            TrackingSpace::Operational => {
                let e_t = s.task_error;
                let v = [st.jacobian[0] * st.qd[0], st.jacobian[1] * st.qd[1]];
                let v_t = ee_to_task(&v);
                let rate_t = ee_to_task(&ee_rate_d);
                let e_rate = [rate_t[0] - v_t[0], rate_t[1] - v_t[1]];
                let mut qd_d = zero;
                let mut qdd_ff = zero;
                for i in 0..2 {
                    qd_d[i] = solve_jacobian(i, &st.jacobian[i], &st.q[i], &ee_rate_d[i])?;
                    let rhs = ee_acc_d[i] - dynamics.drift[i];
                    qdd_ff[i] = solve_jacobian(i, &st.jacobian[i], &st.q[i], &rhs)?;
                }
                let acc_d = ee_to_task(&ee_acc_d)[0];
                match self.feedback {
                    Feedback::Stiffness => {
                        let y = task_to_ee(&[self.kp[0] * e_t[0], self.kp[1] * e_t[1]]);
                        let damping = [0, 1].map(|i| self.kd[i] * (qd_d[i] - st.qd[i]));
                        (y, damping, qd_d, qdd_ff, acc_d)
                    }
                    Feedback::Inertia => {
                        // The angle error as an angle: 2 sin(ϑ̃/2) ≈ ϑ̃, so that K_p is s⁻² on
                        // every row.
                        let e_t = e_t.map(|e| Vector3::new(e.x, e.y, 2.0 * e.z));
                        let up = task_to_ee_twist(&[self.kp[0] * e_t[0], self.kp[1] * e_t[1]]);
                        let ud =
                            task_to_ee_twist(&[self.kd[0] * e_rate[0], self.kd[1] * e_rate[1]]);
                        let mut y = zero;
                        let mut damping = zero;
                        for i in 0..2 {
                            let j = &st.jacobian[i];
                            let qa = solve_jacobian(i, j, &st.q[i], &up[i])?;
                            y[i] = solve_transpose(i, j, &st.q[i], &(m_hat(i) * qa))?;
                            let qv = solve_jacobian(i, j, &st.q[i], &ud[i])?;
                            damping[i] = m_hat(i) * qv;
                        }
                        let a_obj = acc_d + self.kp[0] * e_t[0] + self.kd[0] * e_rate[0];
                        (y, damping, qd_d, qdd_ff, a_obj)
                    }
                }
            }
        };
        let mut state = *st;
        let mut extra = [st.gravity[0] + damping[0], st.gravity[1] + damping[1]];
        if self.feedforward {
            let (mass, inertia) = s.object_inertia;
            state.object_gravity += Vector3::new(mass * a_obj.x, mass * a_obj.y, inertia * a_obj.z);
            let friction = s.cell.friction(&qd_d);
            for i in 0..2 {
                extra[i] += m_hat(i) * qdd_ff[i] + dynamics.coriolis[i] + friction[i];
            }
        }
        let x = filtered_wrenches(&state, self.alpha, &y, self.force_loop.as_ref());
        Ok(map_to_joints(&st.jacobian, &x, &extra))
    }
}

impl PlanarScheme for TrajectoryTracking {
    fn answer(&self, s: &SchemeInputs, q_d: &mut Pair<3>) -> Result<[ArmAnswer; 2], ControlError> {
        Ok(self.torque(s, q_d)?.map(ArmAnswer::Torque))
    }

    fn uses_joint_references(&self) -> bool {
        self.space == TrackingSpace::Joint
    }

    fn needs(&self) -> Needs {
        Needs {
            dynamics: self.feedforward || self.feedback == Feedback::Inertia,
            joint_motion: self.space == TrackingSpace::Joint,
        }
    }

    fn clone_box(&self) -> Box<dyn PlanarScheme> {
        Box::new(*self)
    }
}

/// `diag(k)` for both arms (or both task blocks).
pub fn diagonal_pair(k: [f64; 3]) -> BlockPair<3, 3> {
    let m = Matrix3::from_diagonal(&Vector3::from(k));
    [m, m]
}
