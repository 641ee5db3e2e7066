//! The reference plant: our own integrator of the closed-chain DAE (2.51)+(2.52)+(2.58) on the
//! `robot` crate, the project's check that Rapier's closed chain is right.
//!
//! Per step: `M_i q̈_i + b_i = τ_i − τ_f,i − J_iᵀ h_i` for each arm (2.50). With a compliant
//! object `h` is the spring–damper wrench (an ODE); with a rigid one the closure `c(q) = 0`
//! (relative end-effector pose at its rest value) enters through Lagrange multipliers,
//! `[[M, Aᵀ], [A, 0]] [q̈; λ] = [τ − b − τ_f; −Ȧ q̇]`, `A = ∂c/∂q = G J` — equivalent to
//! `Vᵀ J q̇ = 0` of (2.58). Then `h = Gᵀ λ`: `λ` is the wrench end effector 2 exerts on the object
//! and `h` is purely internal. N ≥ 3 arms close the chain with N − 1 closures, arm k to arm 1
//! ([`closure`]), and hold a compliant object as the spring network of
//! [`cooperative::n_arms`]. A rigid object's mass rides on arm 1's last body (it moves rigidly
//! with every end effector); its inertial wrench is added back to `h_1`. A contact grasp's
//! object is a free body of its own, held by the pads' compliant contacts ([`contact`]).
//! Integration is semi-implicit Euler with, for the rigid object, projection of positions
//! (Newton) and velocities (mass-weighted) onto the constraint after every step.

mod arm;
mod closure;
mod contact;
mod dense;

use beam::dynamics::{BeamBody, End};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3, Vector6};
use robot::inertia::Inertia;
use robot::{Frame, Model};

use cooperative::n_arms::DynSpringNetwork;

use crate::config::{ObjectModel, PlantConfig};
use crate::error::PlantError;
use crate::object::{HeldObject, centre, stack};
use crate::{ArmKinematics, Plant, PlantCore, PlantState};

use arm::{Arm, JointVector};
use closure::Closure;
use contact::ContactGrasp;

pub use arm::MAX_DOF;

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
    /// The compliant object of N ≥ 3 arms, with its scratch poses and twists.
    Network(Box<Network>),
    /// The beam's segments, integrated with the arms in one implicit step.
    Beam(Box<BeamBody>),
    Rigid {
        closure: Box<Closure>,
        payload: Option<Payload>,
    },
    /// A free object held by friction, with the end effectors' poses and twists (scratch).
    Contact {
        grasp: Box<ContactGrasp>,
        x: Vec<Isometry3<f64>>,
        v: Vec<Vector6<f64>>,
    },
}

/// The spring network between N ≥ 3 end effectors, and the end effectors' poses and twists of
/// the current step (scratch: a step allocates nothing).
struct Network {
    springs: DynSpringNetwork,
    x: Vec<Isometry3<f64>>,
    v: Vec<Vector6<f64>>,
}

impl Network {
    /// The wrenches at the arms' current kinematics, into `h`.
    fn wrenches(&mut self, arms: &[Arm], h: &mut [Vector6<f64>]) {
        for ((x, v), arm) in self.x.iter_mut().zip(self.v.iter_mut()).zip(arms) {
            *x = arm.x;
            *v = arm.twist();
        }
        self.springs.wrenches(&self.x, &self.v, h);
    }
}

/// The reference integrator as a [`Plant`]. A step allocates nothing (the counting-allocator
/// test of the plants checks it), but with a beam or a contact grasp (parry3d's manifold
/// updates allocate).
pub struct ReferencePlant {
    core: PlantCore,
    arms: Vec<Arm>,
    object: Object,
}

/// The two arms a two-grasp object joins (checked by [`ReferencePlant::new`]).
fn pair(arms: &mut [Arm]) -> [&mut Arm; 2] {
    match arms {
        [a1, a2] => [a1, a2],
        _ => unreachable!("a held object joins exactly two arms (checked at construction)"),
    }
}

impl ReferencePlant {
    /// Arms of at most [`MAX_DOF`] free joints each, holding an object as
    /// [`PlantConfig::check_arm_count`] allows.
    pub fn new(config: &PlantConfig) -> Result<Self, PlantError> {
        config.check_arm_count()?;
        let mut arms = config
            .arms
            .iter()
            .map(|a| Arm::new(a, &config.gravity))
            .collect::<Result<Vec<_>, _>>()?;
        let x: Vec<Isometry3<f64>> = arms.iter().map(|a| a.x).collect();
        let object = match &config.object {
            ObjectModel::None => Object::None,
            ObjectModel::Contact(object) => Object::Contact {
                grasp: Box::new(ContactGrasp::new(object)),
                x: x.clone(),
                v: vec![Vector6::zeros(); x.len()],
            },
            ObjectModel::Compliant { stiffness, damping } if arms.len() > 2 => {
                Object::Network(Box::new(Network {
                    springs: DynSpringNetwork::new(*stiffness, *damping, &x)
                        .expect("two arms or more"),
                    v: vec![Vector6::zeros(); x.len()],
                    x: x.clone(),
                }))
            }
            ObjectModel::Compliant { .. } | ObjectModel::Deformable(_) => Object::Compliant(
                config
                    .object
                    .held_object(&x[0], &x[1])
                    .expect("a deformable object"),
            ),
            ObjectModel::Beam {
                condensed: true, ..
            } => Object::Compliant(
                config
                    .object
                    .condensed_beam(&x[0], &x[1], config.gravity)
                    .expect("a condensed beam")?,
            ),
            ObjectModel::Beam { .. } => Object::Beam(Box::new(
                config
                    .object
                    .beam_body(&x[0], &x[1], config.gravity)
                    .expect("a beam")?,
            )),
            ObjectModel::Rigid {
                spherical_grasps: true,
                ..
            } => {
                return Err(PlantError::SphericalGraspsUnsupported);
            }
            ObjectModel::Rigid { mass, inertia, .. } => {
                let payload = (*mass > 0.0).then(|| {
                    let ee = arms[0].ee;
                    let p = attach_payload(&mut arms[0].model, ee, &x, *mass, inertia);
                    arms[0].model_changed();
                    p
                });
                let closure = Box::new(Closure::new(&arms));
                Object::Rigid { closure, payload }
            }
        };
        let mut core = PlantCore::new(config, x.clone())?;
        if let Object::Beam(body) = &object {
            // The settled beam's weight on the grasps from the start, as the sensors read it.
            let zero = Vector6::zeros();
            core.truth.wrench = body.grasp_wrenches(&x[0], &x[1], &zero, &zero).to_vec();
            core.truth.object_segments.clone_from(&body.poses);
        }
        Ok(Self { core, arms, object })
    }

    /// One physics step of length `dt` with torques `tau` (already saturated).
    fn step(&mut self, tau: &[DVector<f64>], dt: f64) {
        let friction = self.core.config.friction;
        for (arm, t) in self.arms.iter_mut().zip(tau) {
            arm.terms(t, friction);
        }
        let (qdd, wrench) = match &mut self.object {
            Object::Beam(body) => {
                // The arms move with the beam in its implicit step.
                let h = beam_step(pair(&mut self.arms), body, dt);
                self.core.truth.wrench.copy_from_slice(&h);
                return;
            }
            Object::None => {
                // Free arms: no wrench, each arm on its own.
                for (arm, h) in self.arms.iter_mut().zip(&mut self.core.truth.wrench) {
                    *h = Vector6::zeros();
                    let qdd = free_acceleration(arm, h);
                    arm.integrate(&qdd, dt);
                }
                return;
            }
            Object::Compliant(spring) => {
                let [a1, a2] = pair(&mut self.arms);
                let h = spring.wrenches(&a1.x, &a2.x, &a1.twist(), &a2.twist());
                (
                    [free_acceleration(a1, &h[0]), free_acceleration(a2, &h[1])],
                    h,
                )
            }
            Object::Network(net) => {
                let h = &mut self.core.truth.wrench;
                net.wrenches(&self.arms, h);
                for (arm, h) in self.arms.iter_mut().zip(h.iter()) {
                    let qdd = free_acceleration(arm, h);
                    arm.integrate(&qdd, dt);
                }
                return;
            }
            Object::Contact { grasp, x, v } => {
                for ((x, v), arm) in x.iter_mut().zip(v.iter_mut()).zip(&self.arms) {
                    *x = arm.x;
                    *v = arm.twist();
                }
                let h = &mut self.core.truth.wrench;
                grasp.step(x, v, &self.core.config.gravity, dt, h);
                for (arm, h) in self.arms.iter_mut().zip(h.iter()) {
                    let qdd = free_acceleration(arm, h);
                    arm.integrate(&qdd, dt);
                }
                return;
            }
            Object::Rigid { closure, payload } => {
                let h = &mut self.core.truth.wrench;
                closure.accelerations(&self.arms);
                closure.wrenches(&self.arms[0].x, h);
                let qdd = closure.qdd();
                if let Some(p) = payload {
                    h[0] +=
                        payload_wrench(&mut self.arms[0], &qdd[0], p, &self.core.config.gravity);
                }
                for (arm, a) in self.arms.iter_mut().zip(qdd) {
                    arm.integrate(a, dt);
                }
                closure.project(&mut self.arms);
                return;
            }
        };
        for (arm, a) in self.arms.iter_mut().zip(&qdd) {
            arm.integrate(a, dt);
        }
        self.core.truth.wrench.copy_from_slice(&wrench);
    }

    fn refresh_truth(&mut self) {
        for (k, arm) in self.arms.iter_mut().enumerate() {
            // The pose is enough here; the next step computes the Jacobian with the rest.
            if !arm.placements_current() {
                arm.pose();
            }
            self.core.truth.q[k].copy_from_slice(arm.q());
            self.core.truth.qd[k].copy_from_slice(arm.qd());
        }
        for (ee, arm) in self.core.truth.ee.iter_mut().zip(&self.arms) {
            *ee = arm.x;
        }
        self.core.truth.closure_residual = match &self.object {
            Object::Rigid { closure, .. } => closure.residual_norms(&self.arms),
            _ => (0.0, 0.0),
        };
        if let Object::Beam(body) = &self.object {
            self.core.truth.object_segments.clone_from(&body.poses);
        }
        if let (Object::Contact { grasp, .. }, Some(truth)) =
            (&self.object, &mut self.core.truth.contact)
        {
            truth.clone_from(&grasp.truth);
        }
    }
}

/// `q̈ = M⁻¹ (τ − b − τ_f − Jᵀ h)` of one arm for a known wrench `h`.
fn free_acceleration(arm: &Arm, h: &Vector6<f64>) -> JointVector {
    let mut qdd = arm.rhs - arm.jac.tr_mul(h);
    arm.solve(&mut qdd);
    qdd
}

/// One implicit step of the arms and the beam together ([`BeamBody::step`]): each arm joins
/// the chain at its end with `M q̈ = τ − b − τ_f − Jᵀ h`; then `q̇ += Δq̇`,
/// `q += dt (q̇_old + θ Δq̇)`. Returns the grasps' wrenches at the step's start.
// The arms' blocks go to the beam's solver as dynamic matrices: a few small allocations per
// step, on the beam path only (the counting-allocator test covers the other objects).
fn beam_step(mut arms: [&mut Arm; 2], body: &mut BeamBody, dt: f64) -> [Vector6<f64>; 2] {
    let parts = arms.each_ref().map(|a| {
        let n = a.n;
        (
            a.ws.mass_matrix.clone(),
            DVector::from_column_slice(&a.rhs.as_slice()[..n]),
            DMatrix::from_fn(6, n, |r, c| a.jac[(r, c)]),
            a.twist(),
        )
    });
    let mut delta = arms.each_ref().map(|a| DVector::zeros(a.n));
    let poses = [arms[0].x, arms[1].x];
    let h = {
        let [d1, d2] = &mut delta;
        let mut ends = [(0, d1), (1, d2)].map(|(k, d)| {
            let (mass, force, jacobian, twist) = &parts[k];
            End::Attached {
                pose: poses[k],
                twist: *twist,
                mass,
                force,
                jacobian,
                delta: d,
            }
        });
        body.step(&mut ends, dt)
    };
    let theta = body.theta;
    for (arm, d) in arms.iter_mut().zip(&delta) {
        let n = arm.n;
        for i in 0..n {
            arm.q[i] += dt * (arm.qd[i] + theta * d[i]);
            arm.qd[i] += d[i];
        }
        arm.moved();
    }
    h
}

/// Merges the object's mass into the end-effector body of `model` (arm 1's, end-effector
/// frame `ee`) and adds a frame at its centre C, the mean of the end-effector origins `x`.
fn attach_payload(
    model: &mut Model,
    ee: usize,
    x: &[Isometry3<f64>],
    mass: f64,
    inertia_w: &Matrix3<f64>,
) -> Payload {
    let x1 = &x[0];
    let c = centre(x);
    let ee = &model.frames[ee];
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
    let j = &mut model.joints[body];
    j.body = j.body.combined(&local.transformed(&in_body));
    model.frames.push(Frame {
        name: "object".into(),
        body: Some(body),
        placement: in_body,
    });
    Payload {
        frame: model.frames.len() - 1,
        mass,
        inertia: inertia_ee,
    }
}

/// The wrench end effector 1 spends on the object itself (Newton–Euler of the object about C,
/// moved to the end-effector origin): `f = m (a_C − g)`, `μ = I α + ω × I ω + (C − p1) × f`.
/// C rides on the end-effector body: `a_C = p̈_1 + α × r + ω × (ω × r)`, `r = C − p1`, with
/// `[p̈_1; α] = J_1 q̈ + J̇_1 q̇` of this step.
fn payload_wrench(
    arm: &mut Arm,
    qdd: &JointVector,
    p: &Payload,
    gravity: &Vector3<f64>,
) -> Vector6<f64> {
    let ee_acc = arm.jac * qdd + arm.drift;
    let placement = arm.base * robot::update_frame_placement(&arm.model, &mut arm.ws, p.frame);
    let lever = placement.translation.vector - arm.x.translation.vector;
    let omega = arm.twist().fixed_rows::<3>(3).into_owned();
    let alpha = ee_acc.fixed_rows::<3>(3).into_owned();
    let acc_c = ee_acc.fixed_rows::<3>(0) + alpha.cross(&lever) + omega.cross(&omega.cross(&lever));
    let r = placement.rotation.to_rotation_matrix();
    let inertia = r.matrix() * p.inertia * r.matrix().transpose();
    let f = p.mass * (acc_c - gravity);
    let moment_c = inertia * alpha + omega.cross(&(inertia * omega));
    stack(&f, &(moment_c + lever.cross(&f)))
}

impl PlantState for ReferencePlant {
    fn state(&self) -> DVector<f64> {
        let beam = match &self.object {
            Object::Beam(body) => body.state(),
            _ => DVector::zeros(0),
        };
        let parts: Vec<&[f64]> = (self.arms.iter().map(Arm::q))
            .chain(self.arms.iter().map(Arm::qd))
            .chain([beam.as_slice()])
            .collect();
        DVector::from_iterator(
            parts.iter().map(|v| v.len()).sum(),
            parts.iter().flat_map(|v| v.iter().copied()),
        )
    }

    /// The object's wrench, which the sensors read next, is that of the new state (while
    /// stepping they read the wrench of the last physics step, 1 ms older). A rigid closure
    /// would have to be projected back onto its constraint: refused.
    fn set_state(&mut self, x: &DVector<f64>) -> Result<(), PlantError> {
        if matches!(self.object, Object::Rigid { .. }) {
            return Err(PlantError::RigidStateNotSettable);
        }
        if matches!(self.object, Object::Contact { .. }) {
            return Err(PlantError::ContactStateNotSettable);
        }
        let joints: usize = self.arms.iter().map(|a| a.n).sum();
        let beam = match &self.object {
            Object::Beam(body) => body.state_len(),
            _ => 0,
        };
        let expected = 2 * joints + beam;
        if x.len() != expected {
            return Err(PlantError::StateLength {
                got: x.len(),
                expected,
            });
        }
        self.core.runaway.reset();
        let mut at = 0;
        let arms = self.arms.len();
        for part in 0..2 * arms {
            let arm = &mut self.arms[part % arms];
            let n = arm.n;
            let v = if part < arms { &mut arm.q } else { &mut arm.qd };
            v.rows_mut(0, n).copy_from(&x.rows(at, n));
            at += n;
            arm.moved();
        }
        if let Object::Beam(body) = &mut self.object {
            body.set_state(&x.as_slice()[at..]);
        }
        self.refresh_truth();
        for arm in &mut self.arms {
            arm.jacobian();
        }
        let h = match &mut self.object {
            Object::Network(net) => {
                net.wrenches(&self.arms, &mut self.core.truth.wrench);
                return Ok(());
            }
            Object::Compliant(spring) => {
                let [a1, a2] = pair(&mut self.arms);
                spring.wrenches(&a1.x, &a2.x, &a1.twist(), &a2.twist())
            }
            Object::Beam(body) => {
                let [a1, a2] = pair(&mut self.arms);
                body.grasp_wrenches(&a1.x, &a2.x, &a1.twist(), &a2.twist())
            }
            _ => {
                self.core.truth.wrench.fill(Vector6::zeros());
                return Ok(());
            }
        };
        self.core.truth.wrench.copy_from_slice(&h);
        Ok(())
    }

    /// A beam's segments settled between the end effectors at `q` ([`BeamBody::settle`]).
    fn rest_state(&mut self, q: &[f64]) -> Result<DVector<f64>, PlantError> {
        let n: Vec<usize> = self.arms.iter().map(|a| a.n).collect();
        if q.len() != n.iter().sum::<usize>() {
            return Err(PlantError::StateLength {
                got: q.len(),
                expected: n.iter().sum(),
            });
        }
        let mut joints = DVector::zeros(2 * q.len());
        joints.rows_mut(0, q.len()).copy_from_slice(q);
        let Object::Beam(body) = &self.object else {
            return Ok(joints);
        };
        // The end effectors at q (a beam adds no payload to the models).
        let config = &self.core.config;
        let x: Vec<Isometry3<f64>> = (0..n.len())
            .map(|k| {
                let at: usize = n[..k].iter().sum();
                ArmKinematics::new(&config.arms[k], &config.gravity).pose(&q[at..at + n[k]])
            })
            .collect();
        let mut settled = body.as_ref().clone();
        settled.settle(&x[0], &x[1]);
        let beam = settled.state();
        Ok(DVector::from_iterator(
            joints.len() + beam.len(),
            joints.iter().copied().chain(beam.iter().copied()),
        ))
    }
}

impl Plant for ReferencePlant {
    fn core(&self) -> &PlantCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut PlantCore {
        &mut self.core
    }

    fn integrate(&mut self, applied: &[DVector<f64>], steps: u64) {
        let dt = self.core.config.timing.dt;
        for _ in 0..steps {
            self.step(applied, dt);
            self.core.steps += 1;
            let beam_finite = match &self.object {
                Object::Beam(body) => body.is_finite(),
                Object::Contact { grasp, .. } => grasp.is_finite(),
                _ => true,
            };
            if !self.arms.iter().all(Arm::is_finite) || !beam_finite {
                break;
            }
        }
        self.refresh_truth();
    }
}
