//! The Rapier multibody plant (`rapier3d-f64` 0.36): one reduced-coordinate multibody per arm,
//! the object as impulse joints (rigid), an explicit spring–damper wrench (compliant), or a free
//! body held by Rapier's own contact solver between pad colliders (a contact grasp,
//! [`crate::contact`]).
//!
//! Per physics step of `dt` (design notes §3):
//! - every user force is reset, then each joint torque `τ` (saturated command plus, with
//!   friction on, `−τ_f(q̇)` of eq. (6.4) evaluated at the step's start velocity) is applied as
//!   `+τ·a` on the child body and `−τ·a` on the parent (a slide: `±f·a` at one point), which is
//!   exactly `τ` on that DOF and nothing on the others;
//! - a rigid object closes the loop through fixed impulse joints (N arms: N − 1 of them, end
//!   effector k's body to end effector 1's, all anchored at the object centre C); the step runs
//!   `timing.substeps` Rapier substeps (`num_solver_iterations`), so the closure drift is set by
//!   `h = dt / substeps`; the constraint wrench is read from the impulses of the last substep
//!   divided by `h`;
//! - a compliant object (or none) runs `timing.substeps` Rapier steps of `dt / substeps` with one
//!   solver substep each, re-evaluating the spring–damper wrench (N ≥ 3 arms: the spring network
//!   of [`cooperative::n_arms`]) and the friction before each
//!   (an explicit force held over several solver substeps pumps energy);
//! - a contact grasp runs the same Rapier steps (contacts found again at each, Coulomb friction
//!   per point, no contact recycling; `setup::integration`) and after each one reads the
//!   contact impulses of that step into the truth: the points, the pads' readings, their slip,
//!   and the grasp wrenches. Rapier's contact is soft (30 Hz, ζ = 10, its stiffness
//!   proportional to the constraint's projected mass), its friction a circular cone per point
//!   with one μ (no static/kinetic split), sticking a velocity constraint; measured on the
//!   closed forms (`tests/contact_rapier.rs`): sliding on a tilted pad within 6e-5 of
//!   `g (sin θ − μ cos θ)`, the squeeze threshold `2 μ f = m g` within 0.3 %, a held box still
//!   to 20 µm over 10 s. How the squeeze's weight is shared between two
//!   pads is the solver's (statically indeterminate, Gauss–Seidel order): one pad may carry
//!   most of it;
//! - a beam runs the same Rapier steps, and before each one the beam's own implicit step
//!   ([`beam::dynamics::BeamBody::step`]) with each arm joining the chain's end through its
//!   joint-space model (`M`, `b` from the `robot` crate, the step's torques): the step gives the
//!   arms' velocity change `Δq̇` consistent with the beam, and the beam's torque on each arm,
//!   `τ_beam = M Δq̇ / h − (τ − τ_f − b)`, goes to Rapier as joint torques. Rapier integrates the
//!   arms; the beam's stiffness is carried implicitly, so the thesis' metal object (end joints
//!   of ≈ 5e10 N/m) runs at Rapier's usual steps. Rapier then applies `M Δq̇/h + b` in all: its
//!   arms follow the `robot` model's `Δq̇` within each step, its own `M` and `b` entering only
//!   through their difference from the model's, so on the beam the two plants check the
//!   coupling, Rapier's integration and its joints' state, not two independent arm dynamics. Rapier's own joints cannot carry it: as a
//!   chain of motorised impulse joints (force-based motors of the beam joints' gains) its PGS
//!   solver does not converge on 31 stiff joints (compress-5mm-beam, α = 1: 28 N of the 373 N
//!   squeeze at 4 substeps, 236 N with 50 internal iterations); coupled explicitly (the grasp
//!   wrenches as forces) it diverges within 2 ms even at 0.1 ms steps.
//!
//! Rapier's default multibody damping is zeroed, its dry friction unused (friction is explicit,
//! eq. (6.4), like the reference plant); the reflected motor inertia goes in as `armature`.
//! Everything is single-threaded and deterministic: the same configuration and torques give
//! bit-identical runs.

mod build;
mod contact;
mod setup;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, UnitQuaternion, Vector3, Vector6};
use rapier3d_f64::prelude::*;
use robot::JointKind;

use self::build::ArmRig;
use crate::arm_kinematics::ArmKinematics as Kinematics;
use crate::config::{ObjectModel, PlantConfig};
use crate::convert::{na_pose, na_rot, na_vec, vec};
use crate::error::PlantError;
use crate::object::{HeldObject, closure_residual, stack, worst};
use crate::{Plant, PlantCore};
use beam::dynamics::End;
use cooperative::n_arms::DynSpringNetwork;

/// How the rigid object is attached.
enum Closure {
    /// Fixed joints anchored at C, from end effector 1's body to end effector k's
    /// (k = 2 … N, in that order).
    Direct(Vec<ImpulseJointHandle>),
    /// Spherical grasps: an object body at C (in the body set) ball-jointed to each
    /// end-effector body at the end-effector origins.
    Body { joints: Vec<ImpulseJointHandle> },
}

/// A rigid object's mass carried by end effector 1's body (rigid grasps).
struct Payload {
    mass: f64,
    /// Inertia about C in the axes of end-effector frame 1.
    inertia_in_ee: Matrix3<f64>,
    /// C in end-effector frame 1.
    centre_in_ee: Vector3<f64>,
    /// Velocity of C and angular velocity (W) before the last Rapier step.
    before: Option<CentreMotion>,
    /// The same at the state of the truth (the last refresh), the next call's start.
    at_truth: Option<CentreMotion>,
    /// Acceleration of C and angular acceleration (W) over the last Rapier step.
    acceleration: CentreMotion,
}

enum Object {
    None,
    Compliant(Box<dyn HeldObject>),
    /// The compliant object of N ≥ 3 arms, with scratch poses, twists and wrenches.
    Network(Box<Network>),
    /// The beam's segments, advanced by its own step before each Rapier step; `wrench` the
    /// grasps' wrenches applied over the last Rapier step.
    Beam {
        body: Box<beam::dynamics::BeamBody>,
        wrench: [Vector6<f64>; 2],
    },
    /// A contact grasp: the object's body, its collider and the pads' ([`contact`]).
    Contact(Box<contact::ContactRig>),
    Rigid {
        /// `X_1⁻¹ X_k` at rest, k = 2 … N.
        rest: Vec<Isometry3<f64>>,
        closure: Closure,
        payload: Option<Box<Payload>>,
    },
}

/// The spring network between N ≥ 3 end effectors and the scratch of its evaluation.
struct Network {
    springs: DynSpringNetwork,
    x: Vec<Isometry3<f64>>,
    v: Vec<Vector6<f64>>,
    h: Vec<Vector6<f64>>,
}

/// Wrench (W) that an impulse joint applies to its first body over the last substep `h`:
/// force along the frame-1 axes, moment about the frame-1 origin. Rapier's locked angular rows
/// use the basis `±(∂(q1⁻¹q2)/∂…)ᵀ` of `JointConstraintHelper` (≈ ½ R1 for coincident frames),
/// rebuilt here from the current frames so that the conversion is exact, not approximate.
fn joint_wrench_on_body1(
    joint: &ImpulseJoint,
    bodies: &RigidBodySet,
    h: f64,
    angular: bool,
) -> Vector6<f64> {
    let f1 = bodies[joint.body1()].position() * joint.data.local_frame1;
    let f2 = bodies[joint.body2()].position() * joint.data.local_frame2;
    let q1 = na_rot(f1.rotation);
    let q2 = na_rot(f2.rotation);
    let imp = joint.impulses;
    let force = q1 * Vector3::new(imp[0], imp[1], imp[2]) / h;
    let moment = if angular {
        let sgn = if q1.coords.dot(&q2.coords) < 0.0 {
            -1.0
        } else {
            1.0
        };
        ang_basis(&q1, &q2) * sgn * Vector3::new(imp[3], imp[4], imp[5]) / h
    } else {
        Vector3::zeros()
    };
    stack(&force, &moment)
}

/// `diff_conj1_2(q1, q2)ᵀ` of `rapier::utils::RotationOps`.
fn ang_basis(q1: &UnitQuaternion<f64>, q2: &UnitQuaternion<f64>) -> Matrix3<f64> {
    let (v1, v2) = (q1.imag(), q2.imag());
    let (w1, w2) = (q1.w, q2.w);
    let d = v1 * v2.transpose() + Matrix3::from_diagonal_element(w1 * w2)
        - (v1 * w2 + v2 * w1).cross_matrix()
        + v1.cross_matrix() * v2.cross_matrix();
    (d * 0.5).transpose()
}

/// The motion of the object centre C: `(linear, angular)` velocity or acceleration, W.
type CentreMotion = (Vector3<f64>, Vector3<f64>);

/// Velocity of the object centre C and angular velocity (W), C riding on end effector 1 at
/// `centre_in_ee` (its frame): `(ṗ_1 + ω × R_1 c, ω)` from end effector 1's twist `v` at `x1`.
fn centre_twist(
    v: &Vector6<f64>,
    x1: &Isometry3<f64>,
    centre_in_ee: &Vector3<f64>,
) -> CentreMotion {
    let omega = v.fixed_rows::<3>(3).into_owned();
    let lever = x1.rotation * centre_in_ee;
    (v.fixed_rows::<3>(0) + omega.cross(&lever), omega)
}

/// Moves a wrench's moment from point `from` to point `to`: `μ_to = μ_from + (from − to) × f`.
fn shift(w: &Vector6<f64>, from: &Vector3<f64>, to: &Vector3<f64>) -> Vector6<f64> {
    let f = w.fixed_rows::<3>(0).into_owned();
    let m = w.fixed_rows::<3>(3) + (from - to).cross(&f);
    stack(&f, &m)
}

/// The object's Newton–Euler wrench (2.52) about C, `h_ext = [m (a_C − g); Γ α + ω × Γ ω]`,
/// with the acceleration of the last Rapier step, and C (W): end effector 1 carries the mass.
fn object_wrench(
    pl: &Payload,
    x1: &Isometry3<f64>,
    omega: &Vector3<f64>,
    gravity: &Vector3<f64>,
) -> (Vector6<f64>, Vector3<f64>) {
    let r = x1.rotation.to_rotation_matrix();
    let inertia = r * pl.inertia_in_ee * r.transpose();
    let c = x1.transform_point(&pl.centre_in_ee.into()).coords;
    let (acc, alpha) = pl.acceleration;
    let f = pl.mass * (acc - gravity);
    let m = inertia * alpha + omega.cross(&(inertia * omega));
    (stack(&f, &m), c)
}

/// The grasp wrenches of N ≥ 3 arms (W, moments about each end-effector origin `x`) into `out`
/// from the closure joints of arms 2 … N (in order): each acts on end effector 1's body with
/// `w_k` (moment about its anchor at C) and on end effector k's with `−w_k`, so end effector k
/// exerts `+w_k` on the object; end effector 1 exerts the rest, the object's own wrench `object`
/// (about C, at C; `None`: massless) minus `Σ w_k`.
fn direct_wrenches<'a>(
    joints: impl Iterator<Item = &'a ImpulseJoint>,
    bodies: &RigidBodySet,
    h: f64,
    object: Option<(Vector6<f64>, Vector3<f64>)>,
    x: &[Isometry3<f64>],
    out: &mut [Vector6<f64>],
) {
    let p1 = x[0].translation.vector;
    out[0] = object.map_or(Vector6::zeros(), |(h_c, c)| shift(&h_c, &c, &p1));
    for (k, joint) in joints.enumerate() {
        let anchor = na_pose(&(bodies[joint.body1()].position() * joint.data.local_frame1));
        let a = anchor.translation.vector;
        let w = joint_wrench_on_body1(joint, bodies, h, true);
        out[0] -= shift(&w, &a, &p1);
        out[k + 1] = shift(&w, &a, &x[k + 1].translation.vector);
    }
}

/// The joint state the truth was last read at, and what was computed there that a Rapier
/// step's loads need again ([`RapierPlant::refresh_truth`] fills it): the next call's first
/// Rapier step starts from that state.
struct AtTruth {
    /// Whether the world is still at that state (no Rapier step since).
    current: bool,
    /// Whether `x` and `wrench` hold the compliant object's poses and wrenches there.
    object: bool,
    q: Vec<DVector<f64>>,
    qd: Vec<DVector<f64>>,
    x: Vec<Isometry3<f64>>,
    /// The object's wrench on each end effector (W, moment about its origin).
    wrench: Vec<Vector6<f64>>,
}

impl AtTruth {
    fn new(arms: &[crate::config::ArmPlant]) -> Self {
        Self {
            current: false,
            object: false,
            q: arms.iter().map(|a| DVector::zeros(a.model.dof())).collect(),
            qd: arms.iter().map(|a| DVector::zeros(a.model.dof())).collect(),
            x: vec![Isometry3::identity(); arms.len()],
            wrench: vec![Vector6::zeros(); arms.len()],
        }
    }

    /// Keeps the joint state `q`, `qd` (every arm) just read from the world.
    fn keep_state(&mut self, q: &[DVector<f64>], qd: &[DVector<f64>]) {
        for k in 0..q.len() {
            self.q[k].copy_from(&q[k]);
            self.qd[k].copy_from(&qd[k]);
        }
        self.current = true;
        self.object = false;
    }

    /// Keeps the end-effector poses `x` at that state and the object's wrenches there.
    fn keep_object(&mut self, x: &[Isometry3<f64>], wrench: &[Vector6<f64>]) {
        self.x.copy_from_slice(x);
        self.wrench.copy_from_slice(wrench);
        self.object = true;
    }
}

/// Adds a user force and torque to body `h` (W, torque about its centre of mass) as
/// `add_force` and `add_torque` would, without touching a body they leave alone (a fixed one:
/// Rapier's change tracking would count it as modified).
fn add_load(bodies: &mut RigidBodySet, h: RigidBodyHandle, f: &Vector3<f64>, m: &Vector3<f64>) {
    if !bodies[h].is_dynamic() {
        return;
    }
    add_dynamic_load(bodies, h, f, m);
}

/// [`add_load`] on a body known to be dynamic (an arm's link).
fn add_dynamic_load(
    bodies: &mut RigidBodySet,
    h: RigidBodyHandle,
    f: &Vector3<f64>,
    m: &Vector3<f64>,
) {
    let rb = &mut bodies[h];
    rb.add_force(vec(f), false);
    rb.add_torque(vec(m), false);
}

/// Joint positions and velocities of the arm `rig` from its multibody, into `q`, `qd`.
fn read_joints(
    rig: &ArmRig,
    multibody_joints: &MultibodyJointSet,
    q: &mut DVector<f64>,
    qd: &mut DVector<f64>,
) {
    let mb = &multibody_joints[rig.multibody];
    let v = mb.generalized_velocity();
    for (i, &id) in rig.link_ids.iter().enumerate() {
        let c = mb.link(id).expect("a link").joint().coords();
        q[i] = match rig.kinds[i] {
            JointKind::Revolute => c[3],
            JointKind::Prismatic => c[0],
        };
        qd[i] = v[rig.dofs[i]];
    }
}

/// The Rapier plant. Build it with [`RapierPlant::new`]; drive it through [`Plant`].
pub struct RapierPlant {
    core: PlantCore,
    params: IntegrationParameters,
    /// Rapier steps per physics step (compliant / no object: `substeps`; rigid: 1).
    rapier_steps: usize,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    gravity: Vector3<f64>,
    arms: Vec<ArmRig>,
    kin: Vec<Kinematics>,
    object: Object,
    /// Scratch: the joint torques of the current Rapier step (command − friction), per arm.
    tau: Vec<DVector<f64>>,
    /// The bodies [`RapierPlant::load`] sets forces on (every arm's links, in the order they
    /// were built): only these are reset before each Rapier step, so that Rapier's change
    /// tracking sees no other body touched.
    loaded: Vec<RigidBodyHandle>,
    /// The joint state the truth was last read at (the state the next call's first Rapier step
    /// starts from), with the compliant object's end-effector poses and wrenches there: the
    /// first [`RapierPlant::load`] of a call takes them instead of reading and computing the
    /// same numbers again.
    at_truth: AtTruth,
    /// Scratch: joint positions and velocities read in [`RapierPlant::load`].
    scratch_q: Vec<DVector<f64>>,
    scratch_qd: Vec<DVector<f64>>,
}

impl RapierPlant {
    /// Builds the Rapier world of `config`: the arms at their `q0`, at rest, and the object closing
    /// the chain at the initial relative pose of the end effectors.
    pub fn new(config: &PlantConfig) -> Result<Self, PlantError> {
        let t = config.timing;
        if !(t.dt > 0.0 && t.dt.is_finite()) || t.substeps == 0 {
            return Err(PlantError::InvalidTiming {
                dt: t.dt,
                substeps: t.substeps,
            });
        }
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        config.check_arm_count()?;
        let arms = setup::arms(config, &mut bodies, &mut colliders, &mut multibody_joints)?;
        let mut kin: Vec<Kinematics> = config
            .arms
            .iter()
            .map(|a| Kinematics::new(a, &config.gravity))
            .collect();
        let x: Vec<Isometry3<f64>> = kin
            .iter_mut()
            .zip(&config.arms)
            .map(|(k, a)| k.update(a.q0.as_slice()))
            .collect();
        let object = setup::object(
            config,
            &arms,
            &x,
            &mut bodies,
            &mut colliders,
            &mut multibody_joints,
            &mut impulse_joints,
        )?;
        let rigid = matches!(config.object, ObjectModel::Rigid { .. });
        let contact = matches!(config.object, ObjectModel::Contact(_));
        let (rapier_steps, params) = setup::integration(t, rigid, contact);
        let zeros = || {
            config
                .arms
                .iter()
                .map(|a| DVector::zeros(a.model.dof()))
                .collect::<Vec<_>>()
        };
        let mut plant = Self {
            core: PlantCore::new(config, x)?,
            params,
            rapier_steps,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints,
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            gravity: config.gravity,
            arms,
            kin,
            object,
            tau: zeros(),
            loaded: Vec::new(),
            at_truth: AtTruth::new(&config.arms),
            scratch_q: zeros(),
            scratch_qd: zeros(),
        };
        plant.loaded = (plant.arms.iter())
            .flat_map(|rig| rig.links.iter().copied())
            .collect();
        plant.first_step()?;
        Ok(plant)
    }

    /// A zero-length step registers the bodies, colliders and joints with the pipeline and the
    /// collision detection without moving anything (pitfall: settings made before the first
    /// step may be re-laid by it); then the per-DOF settings are checked again and the truth is
    /// read from the world.
    fn first_step(&mut self) -> Result<(), PlantError> {
        let params = IntegrationParameters {
            dt: 0.0,
            ..self.params
        };
        self.pipeline_step(&params);
        self.check_dof_settings()?;
        self.refresh_truth();
        Ok(())
    }

    fn pipeline_step(&mut self, params: &IntegrationParameters) {
        self.at_truth.current = false;
        let g = vec(&self.gravity);
        self.pipeline.step(
            g,
            params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// Re-asserts the per-DOF settings (zero damping, zero dry friction, armature) and checks
    /// the DOF layout did not move.
    fn check_dof_settings(&mut self) -> Result<(), PlantError> {
        for (k, rig) in self.arms.iter().enumerate() {
            let model = &self.core.config.arms[k].model;
            let mb = self
                .multibody_joints
                .get_multibody_mut(rig.multibody)
                .expect("the arm's multibody");
            if mb.ndofs() != model.dof() {
                return Err(PlantError::DofsChanged {
                    arm: self.core.config.arms[k].name.clone(),
                    dofs: mb.ndofs(),
                });
            }
            for (i, &id) in rig.link_ids.iter().enumerate() {
                if mb.link(id).map(|l| l.assembly_id()) != Some(rig.dofs[i]) {
                    return Err(PlantError::DofLayoutChanged {
                        arm: self.core.config.arms[k].name.clone(),
                    });
                }
            }
            mb.damping_mut().fill(0.0);
            mb.frictions_mut().fill(0.0);
            for (i, joint) in model.joints.iter().enumerate() {
                mb.armature_mut()[rig.dofs[i]] = joint.armature;
            }
        }
        Ok(())
    }

    /// Joint positions and velocities of arm `k` from the multibody, into `q`, `qd`.
    fn read_joints(&self, k: usize, q: &mut DVector<f64>, qd: &mut DVector<f64>) {
        read_joints(&self.arms[k], &self.multibody_joints, q, qd);
    }

    /// Sets the user forces of one Rapier step: joint torques (`commands`, minus friction) and
    /// the compliant object's wrench. Returns nothing; state is read from the world.
    fn load(&mut self, commands: &[DVector<f64>]) {
        // Every load below goes to one of these bodies (the fixed roots take none: a force on
        // a fixed body is nothing), added in the order the loads are computed.
        for &h in &self.loaded {
            let rb = &mut self.bodies[h];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        let mut q = std::mem::take(&mut self.scratch_q);
        let mut qd = std::mem::take(&mut self.scratch_qd);
        // A call's first step starts where the truth was read: the same joint state, and (a
        // compliant object) the same poses and wrenches.
        let at_truth = self.at_truth.current;
        for k in 0..self.arms.len() {
            let (qk, qdk) = (&mut q[k], &mut qd[k]);
            if at_truth {
                qk.copy_from(&self.at_truth.q[k]);
                qdk.copy_from(&self.at_truth.qd[k]);
            } else {
                self.read_joints(k, qk, qdk);
            }
            self.tau[k].copy_from(&commands[k]);
            if self.core.config.friction {
                for (i, joint) in self.core.config.arms[k].model.joints.iter().enumerate() {
                    self.tau[k][i] -= joint.friction.torque(qdk[i]);
                }
            }
        }
        if let Object::Beam { body, wrench } = &mut self.object {
            let h = self.params.dt;
            let parts = [0, 1].map(|k| {
                let kin = &mut self.kin[k];
                let x = kin.update(q[k].as_slice());
                let v = kin.twist(qd[k].as_slice());
                robot::all_terms(&kin.model, &mut kin.ws, q[k].as_slice(), qd[k].as_slice());
                let force = &self.tau[k] - &kin.ws.tau;
                (
                    x,
                    v,
                    kin.ws.mass_matrix.clone(),
                    force,
                    DMatrix::from_fn(6, kin.jac.ncols(), |r, c| kin.jac[(r, c)]),
                )
            });
            let mut delta = [0, 1].map(|k| DVector::zeros(q[k].len()));
            {
                let [d1, d2] = &mut delta;
                let mut ends = [(0, d1), (1, d2)].map(|(k, d)| {
                    let (x, v, mass, force, jacobian) = &parts[k];
                    End::Attached {
                        pose: *x,
                        twist: *v,
                        mass,
                        force,
                        jacobian,
                        delta: d,
                    }
                });
                *wrench = body.step(&mut ends, h);
            }
            for k in 0..2 {
                let (_, _, mass, force, _) = &parts[k];
                self.tau[k] += mass * &delta[k] / h - force;
            }
        }
        for (k, rig) in self.arms.iter().enumerate() {
            for i in 0..rig.links.len() {
                let child = &self.bodies[rig.links[i]];
                let parent_h = if i == 0 { rig.root } else { rig.links[i - 1] };
                let axis = na_rot(child.position().rotation) * rig.axes[i];
                let t = self.tau[k][i];
                let zero = Vector3::zeros();
                match rig.kinds[i] {
                    JointKind::Revolute => {
                        add_dynamic_load(&mut self.bodies, rig.links[i], &zero, &(axis * t));
                        if i > 0 {
                            add_dynamic_load(&mut self.bodies, parent_h, &zero, &(-axis * t));
                        }
                    }
                    JointKind::Prismatic => {
                        // Equal and opposite forces at one point (the child's centre of mass).
                        let c = na_vec(child.center_of_mass());
                        let cp = na_vec(self.bodies[parent_h].center_of_mass());
                        let f = axis * t;
                        add_dynamic_load(&mut self.bodies, rig.links[i], &f, &zero);
                        if i > 0 {
                            let m = (c - cp).cross(&-f);
                            add_dynamic_load(&mut self.bodies, parent_h, &-f, &m);
                        }
                    }
                }
            }
        }
        let at_truth = at_truth && self.at_truth.object;
        if let Object::Network(net) = &mut self.object {
            if at_truth {
                net.x.copy_from_slice(&self.at_truth.x);
                net.h.copy_from_slice(&self.at_truth.wrench);
            } else {
                for k in 0..self.arms.len() {
                    net.x[k] = self.kin[k].update(q[k].as_slice());
                    net.v[k] = self.kin[k].twist(qd[k].as_slice());
                }
                net.springs.wrenches(&net.x, &net.v, &mut net.h);
            }
            for (k, h) in net.h.iter().enumerate() {
                // As for two arms: −h_k on end effector k at its origin.
                let b = self.arms[k].ee_body;
                let c = na_vec(self.bodies[b].center_of_mass());
                let p = net.x[k].translation.vector;
                let f = -h.fixed_rows::<3>(0).into_owned();
                let m = -h.fixed_rows::<3>(3).into_owned() + (p - c).cross(&f);
                add_load(&mut self.bodies, b, &f, &m);
            }
        }
        if let Object::Compliant(spring) = &self.object {
            let (x, h) = if at_truth {
                let t = &self.at_truth;
                ([t.x[0], t.x[1]], [t.wrench[0], t.wrench[1]])
            } else {
                let x = [
                    self.kin[0].update(q[0].as_slice()),
                    self.kin[1].update(q[1].as_slice()),
                ];
                let v = [
                    self.kin[0].twist(qd[0].as_slice()),
                    self.kin[1].twist(qd[1].as_slice()),
                ];
                (x, spring.wrenches(&x[0], &x[1], &v[0], &v[1]))
            };
            for k in 0..2 {
                // The object pushes back on end effector k with −h_k at the end-effector origin.
                let b = self.arms[k].ee_body;
                let c = na_vec(self.bodies[b].center_of_mass());
                let p = x[k].translation.vector;
                let f = -h[k].fixed_rows::<3>(0).into_owned();
                let m = -h[k].fixed_rows::<3>(3).into_owned() + (p - c).cross(&f);
                add_load(&mut self.bodies, b, &f, &m);
            }
        }
        self.scratch_q = q;
        self.scratch_qd = qd;
    }

    /// Truth from the world: joints, end-effector poses, wrenches, closure residual.
    fn refresh_truth(&mut self) {
        for k in 0..self.arms.len() {
            let (mut q, mut qd) = (
                std::mem::take(&mut self.core.truth.q[k]),
                std::mem::take(&mut self.core.truth.qd[k]),
            );
            self.read_joints(k, &mut q, &mut qd);
            self.core.truth.q[k] = q;
            self.core.truth.qd[k] = qd;
        }
        (self.at_truth).keep_state(&self.core.truth.q, &self.core.truth.qd);
        // The Jacobians only where a twist is read: the compliant object's, the payload's.
        // (End effector 1's for both, any other arm's for the compliant object.)
        let twist = |k: usize, object: &Object| match object {
            Object::Rigid { payload: None, .. } => false,
            Object::Compliant(_) | Object::Network(_) => true,
            _ => k == 0,
        };
        for k in 0..self.arms.len() {
            let q = self.core.truth.q[k].as_slice();
            self.core.truth.ee[k] = if twist(k, &self.object) {
                self.kin[k].update(q)
            } else {
                self.kin[k].pose(q)
            };
        }
        let x = &self.core.truth.ee;
        // The object's acceleration over the last Rapier step, for end effector 1's share of
        // its inertial wrench (first order in the step; exact at rest), from the twist at the
        // new truth state (end effector 1's kinematics were just updated there); `v1`, end
        // effector 1's twist (W), serves the payload's wrench below too.
        let mut v1 = Vector6::zeros();
        if let Object::Rigid {
            payload: Some(pl), ..
        } = &mut self.object
        {
            v1 = self.kin[0].twist(self.core.truth.qd[0].as_slice());
            let now = centre_twist(&v1, &x[0], &pl.centre_in_ee);
            if let Some(before) = pl.before.take() {
                let dt = self.params.dt;
                pl.acceleration = ((now.0 - before.0) / dt, (now.1 - before.1) / dt);
            }
            pl.at_truth = Some(now);
        }
        let h = self.params.dt / self.params.num_solver_iterations as f64;
        match &mut self.object {
            Object::None => {
                self.core.truth.wrench.fill(Vector6::zeros());
                self.core.truth.closure_residual = (0.0, 0.0);
            }
            Object::Contact(rig) => {
                let truth = &mut self.core.truth;
                let contact = truth.contact.as_mut().expect("a contact grasp's truth");
                rig.truth(&self.bodies, &truth.ee, contact, &mut truth.wrench);
                truth.closure_residual = (0.0, 0.0);
            }
            Object::Beam { wrench, body } => {
                self.core.truth.wrench.copy_from_slice(wrench);
                self.core.truth.closure_residual = (0.0, 0.0);
                self.core.truth.object_segments.clone_from(&body.poses);
            }
            Object::Compliant(spring) => {
                let v = [
                    self.kin[0].twist(self.core.truth.qd[0].as_slice()),
                    self.kin[1].twist(self.core.truth.qd[1].as_slice()),
                ];
                let w = spring.wrenches(&x[0], &x[1], &v[0], &v[1]);
                let truth = &mut self.core.truth;
                truth.wrench.copy_from_slice(&w);
                truth.closure_residual = (0.0, 0.0);
                self.at_truth.keep_object(&truth.ee, &w);
            }
            Object::Network(net) => {
                for k in 0..self.arms.len() {
                    net.v[k] = self.kin[k].twist(self.core.truth.qd[k].as_slice());
                }
                net.springs.wrenches(x, &net.v, &mut self.core.truth.wrench);
                let truth = &mut self.core.truth;
                truth.closure_residual = (0.0, 0.0);
                self.at_truth.keep_object(&truth.ee, &truth.wrench);
            }
            Object::Rigid {
                rest,
                closure,
                payload,
            } => {
                let p = [x[0].translation.vector, x[1].translation.vector];
                self.core.truth.closure_residual = match closure {
                    // Ball joints at the grasps: only the grasp distance is invariant.
                    Closure::Body { .. } => (
                        ((p[1] - p[0]).norm() - rest[0].translation.vector.norm()).abs(),
                        0.0,
                    ),
                    // The largest over the closures.
                    Closure::Direct(_) => (rest.iter().enumerate().skip(1)).fold(
                        closure_residual(&rest[0], &x[0], &x[1]),
                        |(m, r), (j, rest)| {
                            let (em, er) = closure_residual(rest, &x[0], &x[j + 1]);
                            (worst(m, em), worst(r, er))
                        },
                    ),
                };
                if h > 0.0 {
                    let wrench = match closure {
                        Closure::Direct(joints) if joints.len() > 1 => {
                            let w = &mut self.core.truth.wrench;
                            let object = payload.as_deref().map(|pl| {
                                let omega = v1.fixed_rows::<3>(3).into_owned();
                                object_wrench(pl, &x[0], &omega, &self.gravity)
                            });
                            let joints = joints
                                .iter()
                                .map(|j| self.impulse_joints.get(*j).expect("a closure joint"));
                            direct_wrenches(joints, &self.bodies, h, object, x, w);
                            return;
                        }
                        Closure::Direct(joints) => {
                            let joint = self
                                .impulse_joints
                                .get(joints[0])
                                .expect("the closure joint");
                            let anchor = na_pose(
                                &(self.bodies[joint.body1()].position() * joint.data.local_frame1),
                            );
                            let a = anchor.translation.vector;
                            // The joint acts on EE 1 (with the object's mass) with w, moment about
                            // its anchor at C, and on EE 2 with −w: EE 2 exerts +w on the object.
                            let w = joint_wrench_on_body1(joint, &self.bodies, h, true);
                            // EE 1 exerts the rest of the object's Newton–Euler wrench (2.52):
                            // `h_ext = [m (a_C − g); Γ α + ω × Γ ω]` about C.
                            let h1 = match payload {
                                None => -w,
                                Some(pl) => {
                                    let omega = v1.fixed_rows::<3>(3).into_owned();
                                    let (h_c, c) = object_wrench(pl, &x[0], &omega, &self.gravity);
                                    shift(&h_c, &c, &a) - w
                                }
                            };
                            [shift(&h1, &a, &p[0]), shift(&w, &a, &p[1])]
                        }
                        Closure::Body { joints, .. } => [0, 1].map(|k| {
                            let joint = self.impulse_joints.get(joints[k]).expect("a grasp joint");
                            let anchor = na_pose(
                                &(self.bodies[joint.body1()].position() * joint.data.local_frame1),
                            );
                            let w = joint_wrench_on_body1(joint, &self.bodies, h, false);
                            shift(&-w, &anchor.translation.vector, &p[k])
                        }),
                    };
                    self.core.truth.wrench.copy_from_slice(&wrench);
                }
            }
        }
    }

    /// After a Rapier step with a contact grasp: the padded end effectors' motion, then the
    /// contact points, the pads' readings and their slip ([`contact::ContactRig::step`]).
    fn contact_step(&mut self) {
        let Object::Contact(rig) = &mut self.object else {
            return;
        };
        for k in 0..self.arms.len() {
            if !rig.padded[k] {
                continue;
            }
            let (mut q, mut qd) = (
                std::mem::take(&mut self.scratch_q[k]),
                std::mem::take(&mut self.scratch_qd[k]),
            );
            read_joints(&self.arms[k], &self.multibody_joints, &mut q, &mut qd);
            let x = self.kin[k].update(q.as_slice());
            rig.ee_motion[k] = (self.kin[k].twist(qd.as_slice()), x.translation.vector);
            (self.scratch_q[k], self.scratch_qd[k]) = (q, qd);
        }
        let truth = self
            .core
            .truth
            .contact
            .as_mut()
            .expect("a contact grasp's truth");
        let h = self.params.dt;
        rig.step(&self.bodies, &self.colliders, &self.narrow_phase, h, truth);
    }

    /// Velocity of the object centre and angular velocity of end effector 1 (W), when the
    /// object's mass rides on it.
    fn payload_twist(&mut self) -> Option<CentreMotion> {
        let Object::Rigid {
            payload: Some(pl), ..
        } = &self.object
        else {
            return None;
        };
        let c_in_ee = pl.centre_in_ee;
        let (mut q, mut qd) = (
            std::mem::take(&mut self.scratch_q[0]),
            std::mem::take(&mut self.scratch_qd[0]),
        );
        self.read_joints(0, &mut q, &mut qd);
        let x = self.kin[0].update(q.as_slice());
        let v = self.kin[0].twist(qd.as_slice());
        (self.scratch_q[0], self.scratch_qd[0]) = (q, qd);
        Some(centre_twist(&v, &x, &c_in_ee))
    }

    /// Number of collider pairs in contact (self-collisions inside an arm, and a contact grasp's
    /// pad–object pairs; the two arms never collide with each other).
    pub fn active_contacts(&self) -> usize {
        self.narrow_phase
            .contact_pairs()
            .filter(|p| p.has_any_active_contact())
            .count()
    }

    /// The collider pairs in (possibly speculative) contact: each side named `arm/link/part`,
    /// and their smallest separation, m (negative: penetration). Rapier keeps pairs closer than
    /// its prediction distance (2 cm here) as contacts; they push only if they would meet.
    pub fn contact_pairs(&self) -> Vec<(String, String, f64)> {
        let name = |h: ColliderHandle, subshape: u32| {
            let c = &self.colliders[h];
            let groups = c.collision_groups().memberships;
            if groups == contact::PAD_GROUP {
                return format!("pad {}", c.user_data);
            }
            if groups == contact::OBJECT_GROUP {
                return "object".to_string();
            }
            let arm = groups.bits().trailing_zeros() as usize;
            let part = self.arms[arm]
                .colliders
                .get(c.user_data as usize)
                .and_then(|parts| parts.get(subshape as usize))
                .map_or("?", String::as_str);
            format!("{}/{part}", self.core.config.arms[arm].name)
        };
        self.narrow_phase
            .contact_pairs()
            .flat_map(|p| {
                p.manifolds()
                    .iter()
                    .filter(|m| !m.points.is_empty())
                    .map(move |m| {
                        let gap = m
                            .points
                            .iter()
                            .map(|c| c.dist)
                            .fold(f64::INFINITY, f64::min);
                        (
                            name(p.collider1, m.subshape1),
                            name(p.collider2, m.subshape2),
                            gap,
                        )
                    })
            })
            .collect()
    }

    /// A contact grasp's object body as Rapier holds it: mass, centre of mass (in O) and
    /// inertia about it (O's axes), from its collider's shape and density.
    pub fn contact_mass_properties(&self) -> Option<crate::contact::MassProperties> {
        match &self.object {
            Object::Contact(rig) => Some(rig.body_mass(&self.bodies)),
            _ => None,
        }
    }

    /// A contact grasp's pad–object pairs in contact: `(pad, friction, restitution)`, the
    /// coefficients Rapier combined for the pair's manifolds.
    pub fn pad_coefficients(&self) -> Vec<(usize, f64, f64)> {
        let Object::Contact(rig) = &self.object else {
            return Vec::new();
        };
        (rig.pads.iter().enumerate())
            .filter_map(|(i, &pad)| Some((i, self.narrow_phase.contact_pair(pad, rig.collider)?)))
            .flat_map(|(i, pair)| {
                (pair.solver_manifolds().iter())
                    .map(move |m| (i, m.data.friction, m.data.restitution))
            })
            .collect()
    }

    /// Number of colliders built from the URDFs, per arm.
    pub fn collider_counts(&self) -> Vec<usize> {
        self.arms
            .iter()
            .map(|a| a.colliders.iter().map(Vec::len).sum())
            .collect()
    }

    /// The physics step and the Rapier settings in use: `(dt, Rapier steps per physics step,
    /// solver substeps per Rapier step)`.
    pub fn stepping(&self) -> (f64, usize, usize) {
        (
            self.core.config.timing.dt,
            self.rapier_steps,
            self.params.num_solver_iterations,
        )
    }

    /// The bare-Rapier peer of `run-scenario bench` (this plant's overhead over Rapier's own
    /// step), first half: sets the user forces exactly as the first Rapier step of
    /// [`Plant::integrate`] would (the torques `applied` less friction at the current joint
    /// velocities; a compliant object's spring–damper wrench at the current poses), once. Rapier
    /// keeps user forces until they are reset, so [`RapierPlant::bare_pipeline_steps`] then steps
    /// the world under these loads held constant. Not a way to drive the plant: the truth is not
    /// read back.
    #[doc(hidden)]
    pub fn bare_load(&mut self, applied: &[DVector<f64>]) {
        self.load(applied);
    }

    /// The bare-Rapier peer's loop: `steps` physics steps of nothing but Rapier's
    /// `PhysicsPipeline::step` on this plant's world, with this plant's integration parameters
    /// and as many Rapier steps per physics step as [`Plant::integrate`] runs
    /// ([`RapierPlant::stepping`]); no loads refreshed, no contact or truth read, no check.
    #[doc(hidden)]
    #[inline(never)]
    pub fn bare_pipeline_steps(&mut self, steps: u64) {
        let params = self.params;
        for _ in 0..steps * self.rapier_steps as u64 {
            self.pipeline_step(&params);
        }
    }

    /// The compliant object, when there is one.
    pub fn spring(&self) -> Option<&dyn HeldObject> {
        match &self.object {
            Object::Compliant(s) => Some(s.as_ref()),
            _ => None,
        }
    }
}

impl Plant for RapierPlant {
    fn core(&self) -> &PlantCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut PlantCore {
        &mut self.core
    }

    fn integrate(&mut self, applied: &[DVector<f64>], steps: u64) {
        let params = self.params;
        'outer: for step in 0..steps {
            for sub in 0..self.rapier_steps {
                if step + 1 == steps && sub + 1 == self.rapier_steps {
                    // The twist before the last Rapier step: at the call's start, the truth's.
                    let first = step == 0 && sub == 0;
                    let before = match &self.object {
                        Object::Rigid {
                            payload: Some(pl), ..
                        } if first => pl.at_truth,
                        _ => self.payload_twist(),
                    };
                    if let Object::Rigid {
                        payload: Some(pl), ..
                    } = &mut self.object
                    {
                        pl.before = before;
                    }
                }
                self.load(applied);
                self.pipeline_step(&params);
                self.contact_step();
            }
            self.core.steps += 1;
            for rig in &self.arms {
                let mb = &self.multibody_joints[rig.multibody];
                if !mb.generalized_velocity().iter().all(|v| v.is_finite()) {
                    break 'outer;
                }
            }
        }
        self.refresh_truth();
    }
}
