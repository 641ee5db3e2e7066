//! The reference plant: our own integrator of the closed-chain DAE (2.51)+(2.52)+(2.58) on the
//! `robot` crate, the project's check that Rapier's closed chain is right.
//!
//! Per step: `M_i q̈_i + b_i = τ_i − τ_f,i − J_iᵀ h_i` for each arm (2.50). With a compliant
//! object `h` is the spring–damper wrench (an ODE); with a rigid one the closure `c(q) = 0`
//! (relative end-effector pose at its rest value) enters through Lagrange multipliers,
//! `[[M, Aᵀ], [A, 0]] [q̈; λ] = [τ − b − τ_f; −Ȧ q̇]`, `A = ∂c/∂q = G J` — equivalent to
//! `Vᵀ J q̇ = 0` of (2.58). Then `h = Gᵀ λ`: `λ` is the wrench end effector 2 exerts on the object
//! and `h` is purely internal. A rigid object's mass rides on arm 1's last body (it moves rigidly
//! with both end effectors); its inertial wrench is added back to `h_1`. Integration is
//! semi-implicit Euler with, for the rigid object, projection of positions (Newton) and
//! velocities (mass-weighted) onto the constraint after every step.

mod closure;

use nalgebra::{Cholesky, DMatrix, DVector, Isometry3, Matrix3, Vector3, Vector6};
use robot::inertia::Inertia;
use robot::{Frame, Workspace, bias, crba, frame_acceleration};

use crate::arm_kinematics::ArmKinematics;
use crate::config::{ObjectModel, PlantConfig};
use crate::error::PlantError;
use crate::object::{HeldObject, closure_residual, stack};
use crate::{Plant, PlantCore, PlantState};

use closure::Closure;

/// One arm's kinematics and state; vectors are the free joints.
struct Arm {
    kin: ArmKinematics,
    q: DVector<f64>,
    qd: DVector<f64>,
    /// `M` and `τ − b − τ_f` of the last evaluation.
    mass: DMatrix<f64>,
    rhs: DVector<f64>,
}

impl Arm {
    fn new(config: &crate::config::ArmPlant, gravity: &Vector3<f64>) -> Self {
        let n = config.model.dof();
        Self {
            kin: ArmKinematics::new(config, gravity),
            q: config.q0.clone(),
            qd: DVector::zeros(n),
            mass: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
        }
    }

    /// Forward kinematics, W Jacobian of the end effector and its pose in W.
    fn kinematics(&mut self) -> Isometry3<f64> {
        self.kin.update(self.q.as_slice())
    }

    fn twist(&self) -> Vector6<f64> {
        self.kin.twist(self.qd.as_slice())
    }

    /// `M` and `τ − b − τ_f` at the current state, for applied torques `tau`.
    fn dynamics(&mut self, tau: &DVector<f64>, friction: bool) {
        let (model, ws) = (&self.kin.model, &mut self.kin.ws);
        self.mass.copy_from(crba(model, ws, self.q.as_slice()));
        let b = bias(model, ws, self.q.as_slice(), self.qd.as_slice());
        self.rhs.copy_from(tau);
        self.rhs -= b;
        if friction {
            for (i, joint) in model.joints.iter().enumerate() {
                self.rhs[i] -= joint.friction.torque(self.qd[i]);
            }
        }
    }

    /// Classical acceleration `[p̈; ω̇]` of a frame (W) at joint accelerations `qdd`.
    fn acceleration(&mut self, qdd: &[f64], frame: usize) -> Vector6<f64> {
        let (lin, ang) = frame_acceleration(
            &self.kin.model,
            &mut self.kin.ws,
            self.q.as_slice(),
            self.qd.as_slice(),
            qdd,
            frame,
        );
        let r = self.kin.base.rotation;
        stack(&(r * lin), &(r * ang))
    }
}

/// A rigid object's mass, carried by arm 1 (at frame `frame` of its model, the object centre).
struct Payload {
    frame: usize,
    mass: f64,
    /// Inertia about C in the axes of the centre frame.
    inertia: Matrix3<f64>,
}

enum Object {
    None,
    Compliant(Box<dyn HeldObject>),
    Rigid {
        closure: Closure,
        payload: Option<Payload>,
    },
}

/// The reference integrator as a [`Plant`].
pub struct ReferencePlant {
    core: PlantCore,
    arms: [Arm; 2],
    object: Object,
}

impl ReferencePlant {
    pub fn new(config: &PlantConfig) -> Result<Self, PlantError> {
        let mut arms = [
            Arm::new(&config.arms[0], &config.gravity),
            Arm::new(&config.arms[1], &config.gravity),
        ];
        let x = [arms[0].kinematics(), arms[1].kinematics()];
        let object = match &config.object {
            ObjectModel::None => Object::None,
            ObjectModel::Compliant { .. } | ObjectModel::Deformable(_) => Object::Compliant(
                config
                    .object
                    .held_object(&x[0], &x[1])
                    .expect("a deformable object"),
            ),
            ObjectModel::Rigid {
                spherical_grasps: true,
                ..
            } => {
                return Err(PlantError::SphericalGraspsUnsupported);
            }
            ObjectModel::Rigid { mass, inertia, .. } => {
                let payload = (*mass > 0.0)
                    .then(|| attach_payload(&mut arms[0], &x[0], &x[1], *mass, inertia));
                let closure = Closure::new(&x[0], &x[1], &arms[0].kin.jac, &arms[1].kin.jac);
                Object::Rigid { closure, payload }
            }
        };
        Ok(Self {
            core: PlantCore::new(config, x)?,
            arms,
            object,
        })
    }

    /// One physics step of length `dt` with torques `tau` (already saturated).
    fn step(&mut self, tau: [&DVector<f64>; 2], dt: f64) {
        let x = [self.arms[0].kinematics(), self.arms[1].kinematics()];
        let friction = self.core.config.friction;
        for (arm, t) in self.arms.iter_mut().zip(tau) {
            arm.dynamics(t, friction);
        }
        let (qdd, wrench) = match &mut self.object {
            Object::None => (
                self.free_accelerations(&[Vector6::zeros(); 2]),
                [Vector6::zeros(); 2],
            ),
            Object::Compliant(spring) => {
                let h = spring.wrenches(&x[0], &x[1], &self.arms[0].twist(), &self.arms[1].twist());
                (self.free_accelerations(&h), h)
            }
            Object::Rigid { closure, payload } => {
                let [a1, a2] = &mut self.arms;
                let (qdd, lambda) = closure.accelerations([a1, a2], &x);
                let mut h = closure.wrenches(&lambda, &x);
                if let Some(p) = payload {
                    h[0] += payload_wrench(a1, &qdd[0], p, &x[0], &self.core.config.gravity);
                }
                (qdd, h)
            }
        };
        for (arm, a) in self.arms.iter_mut().zip(&qdd) {
            arm.qd.axpy(dt, a, 1.0);
            let qd = arm.qd.clone();
            arm.q.axpy(dt, &qd, 1.0);
        }
        if let Object::Rigid { closure, .. } = &mut self.object {
            let [a1, a2] = &mut self.arms;
            closure.project([a1, a2]);
        }
        self.core.truth.wrench = wrench;
    }

    /// `q̈_i = M_i⁻¹ (τ − b − τ_f − J_iᵀ h_i)` for known wrenches.
    fn free_accelerations(&mut self, h: &[Vector6<f64>; 2]) -> [DVector<f64>; 2] {
        [0, 1].map(|k| {
            let arm = &mut self.arms[k];
            let rhs = &arm.rhs - arm.kin.jac.transpose() * h[k];
            match Cholesky::new(arm.mass.clone()) {
                Some(c) => c.solve(&rhs),
                None => DVector::from_element(rhs.len(), f64::NAN),
            }
        })
    }

    fn refresh_truth(&mut self) {
        let x = [self.arms[0].kinematics(), self.arms[1].kinematics()];
        for k in 0..2 {
            self.core.truth.q[k].copy_from(&self.arms[k].q);
            self.core.truth.qd[k].copy_from(&self.arms[k].qd);
        }
        self.core.truth.ee = x;
        self.core.truth.closure_residual = match &self.object {
            Object::Rigid { closure, .. } => closure_residual(&closure.rest, &x[0], &x[1]),
            _ => (0.0, 0.0),
        };
    }
}

/// Merges the object's mass into arm 1's end-effector body and adds a frame at its centre C.
fn attach_payload(
    arm: &mut Arm,
    x1: &Isometry3<f64>,
    x2: &Isometry3<f64>,
    mass: f64,
    inertia_w: &Matrix3<f64>,
) -> Payload {
    let c = 0.5 * (x1.translation.vector + x2.translation.vector);
    let ee = &arm.kin.model.frames[arm.kin.ee];
    let body = ee.body.expect("the end-effector frame moves");
    // Object frame: at C with the end-effector's axes; its pose in the body frame.
    let local_c = x1.inverse_transform_point(&c.into()).coords;
    let in_ee = Isometry3::translation(local_c.x, local_c.y, local_c.z);
    let in_body = ee.placement * in_ee;
    let r1 = x1.rotation.to_rotation_matrix();
    let inertia_ee = r1.matrix().transpose() * inertia_w * r1.matrix();
    let local = Inertia {
        mass,
        com: nalgebra::Vector3::zeros(),
        inertia: inertia_ee,
    };
    let j = &mut arm.kin.model.joints[body];
    j.body = j.body.combined(&local.transformed(&in_body));
    arm.kin.model.frames.push(Frame {
        name: "object".into(),
        body: Some(body),
        placement: in_body,
    });
    arm.kin.ws = Workspace::new(&arm.kin.model);
    Payload {
        frame: arm.kin.model.frames.len() - 1,
        mass,
        inertia: inertia_ee,
    }
}

/// The wrench end effector 1 spends on the object itself (Newton–Euler of the object about C,
/// moved to the end-effector origin): `f = m (a_C − g)`, `μ = I α + ω × I ω + (C − p1) × f`.
fn payload_wrench(
    arm: &mut Arm,
    qdd: &DVector<f64>,
    p: &Payload,
    x1: &Isometry3<f64>,
    gravity: &Vector3<f64>,
) -> Vector6<f64> {
    let acc = arm.acceleration(qdd.as_slice(), p.frame);
    let placement = arm.kin.base * arm.kin.ws.frame_placements[p.frame];
    let r = placement.rotation.to_rotation_matrix();
    let inertia = r.matrix() * p.inertia * r.matrix().transpose();
    let omega = arm.twist().fixed_rows::<3>(3).into_owned();
    let f = p.mass * (acc.fixed_rows::<3>(0) - gravity);
    let moment_c = inertia * acc.fixed_rows::<3>(3) + omega.cross(&(inertia * omega));
    let lever = placement.translation.vector - x1.translation.vector;
    stack(&f, &(moment_c + lever.cross(&f)))
}

impl PlantState for ReferencePlant {
    fn state(&self) -> DVector<f64> {
        let [a1, a2] = &self.arms;
        let parts = [&a1.q, &a2.q, &a1.qd, &a2.qd];
        DVector::from_iterator(
            parts.iter().map(|v| v.len()).sum(),
            parts.iter().flat_map(|v| v.iter().copied()),
        )
    }

    /// The compliant object's wrench, which the sensors read next, is that of the new state
    /// (while stepping they read the wrench of the last physics step, 1 ms older). A rigid
    /// closure would have to be projected back onto its constraint: refused.
    fn set_state(&mut self, x: &DVector<f64>) -> Result<(), PlantError> {
        if matches!(self.object, Object::Rigid { .. }) {
            return Err(PlantError::RigidStateNotSettable);
        }
        let n = [self.arms[0].q.len(), self.arms[1].q.len()];
        if x.len() != 2 * (n[0] + n[1]) {
            return Err(PlantError::StateLength {
                got: x.len(),
                expected: 2 * (n[0] + n[1]),
            });
        }
        self.core.runaway.reset();
        let [a1, a2] = &mut self.arms;
        let mut at = 0;
        for v in [&mut a1.q, &mut a2.q, &mut a1.qd, &mut a2.qd] {
            let len = v.len();
            v.copy_from(&x.rows(at, len));
            at += len;
        }
        self.refresh_truth();
        self.core.truth.wrench = match &self.object {
            Object::Compliant(spring) => {
                let x = &self.core.truth.ee;
                spring.wrenches(&x[0], &x[1], &self.arms[0].twist(), &self.arms[1].twist())
            }
            _ => [Vector6::zeros(); 2],
        };
        Ok(())
    }
}

impl Plant for ReferencePlant {
    fn core(&self) -> &PlantCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut PlantCore {
        &mut self.core
    }

    fn integrate(&mut self, applied: [&DVector<f64>; 2], steps: u64) {
        let dt = self.core.config.timing.dt;
        for _ in 0..steps {
            self.step(applied, dt);
            self.core.steps += 1;
            if !self
                .arms
                .iter()
                .all(|a| a.q.iter().chain(a.qd.iter()).all(|v| v.is_finite()))
            {
                break;
            }
        }
        self.refresh_truth();
    }
}
