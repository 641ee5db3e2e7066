//! What a plant is built from: the arms as placed in the cell, the object, the time step
//! and the sensor characteristics. The same configuration builds either plant.

use std::sync::Arc;

use nalgebra::{DVector, Isometry3, Matrix3, Matrix6, Vector3};
use robot::Model;

use beam::dynamics::BeamBody;

use crate::contact::ContactObject;
use crate::error::PlantError;
use crate::ft_sensor::FtSensor;
use crate::object::{HeldObject, Spring};

/// One arm as the plant sees it.
#[derive(Debug, Clone)]
pub struct ArmPlant {
    pub name: String,
    /// The free-joint model (braked joints already locked with [`robot::lock_joints`]).
    pub model: Model,
    /// Pose of the model's base in W.
    pub base: Isometry3<f64>,
    /// Index of the end-effector (sensor) frame in `model.frames`.
    pub ee_frame: usize,
    /// Initial joint positions (free joints), at rest.
    pub q0: DVector<f64>,
    /// The URDF the model came from: its `<collision>` geometry, per link (link names are
    /// frame names of `model`). `None`: no collision geometry.
    pub urdf: Option<std::path::PathBuf>,
}

/// The object held by the end effectors: every kind by two arms; the compliant and the rigid
/// (rigid grasps) one by two or more ([`PlantConfig::check_arm_count`]).
// Built once per run and read at set-up: the size of the compliant variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum ObjectModel {
    /// No object: pure motion coordination.
    None,
    /// A rigid object closing the chain at the initial relative poses (arm k to arm 1). `mass`
    /// and `inertia` (about the object centre C, the mean of the end-effector origins, W axes at
    /// the start) may be zero.
    Rigid {
        mass: f64,
        inertia: Matrix3<f64>,
        spherical_grasps: bool,
    },
    /// A 6-DOF linear spring–damper between the two end-effector frames, rest pose = the initial
    /// relative pose; `stiffness` and `damping` act on the deflection expressed in the absolute
    /// frame (axes of `R_a`), translation rows first: the [`crate::object::Spring`].
    Compliant {
        stiffness: Matrix6<f64>,
        damping: Matrix6<f64>,
    },
    /// A free rigid object held by friction between pads on the end effectors (or on the world):
    /// [`crate::contact`].
    Contact(Box<ContactObject>),
    /// Any other deformable object: built at rest in the initial end-effector poses.
    Deformable(ObjectFactory),
    /// An elastic beam between the end-effector frames ([`beam`]), its segments moving with
    /// the arms; `theta` the θ of its implicit step (1: backward Euler). `condensed`: the
    /// beam condensed onto its grasps instead ([`beam::condensed::CondensedBeam`], massless,
    /// its static stiffness and weight), a [`HeldObject`] like the compliant spring.
    Beam {
        design: beam::presets::BeamDesign,
        theta: f64,
        condensed: bool,
    },
}

/// A function building a deformable object at rest in the end-effector poses `x1`, `x2` (W).
pub type BuildObject =
    dyn Fn(&Isometry3<f64>, &Isometry3<f64>) -> Box<dyn HeldObject> + Send + Sync;

/// Builds a deformable object at rest in the initial end-effector poses.
#[derive(Clone)]
pub struct ObjectFactory(pub Arc<BuildObject>);

impl std::fmt::Debug for ObjectFactory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ObjectFactory")
    }
}

impl ObjectModel {
    /// What the object is, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            ObjectModel::None => "no object",
            ObjectModel::Rigid { .. } => "a rigid object",
            ObjectModel::Compliant { .. } => "a compliant object",
            ObjectModel::Deformable(_) => "a deformable object",
            ObjectModel::Beam { .. } => "a beam",
            ObjectModel::Contact(_) => "a contact grasp",
        }
    }

    /// The deformable object at rest in `x1`, `x2`; `None` for no object, a rigid one (a
    /// closure) or a beam (bodies of its own), which each plant makes itself.
    pub fn held_object(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
    ) -> Option<Box<dyn HeldObject>> {
        match self {
            ObjectModel::None
            | ObjectModel::Rigid { .. }
            | ObjectModel::Beam { .. }
            | ObjectModel::Contact(_) => None,
            ObjectModel::Compliant { stiffness, damping } => {
                Some(Box::new(Spring::new(*stiffness, *damping, x1, x2)))
            }
            ObjectModel::Deformable(factory) => Some((factory.0)(x1, x2)),
        }
    }

    /// The beam's segments at rest between `x1`, `x2` (W): sagged under `gravity`, not straight,
    /// and stepped with the model's θ; `None` unless the object is a beam (not condensed).
    pub fn beam_body(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        gravity: Vector3<f64>,
    ) -> Option<Result<BeamBody, PlantError>> {
        let ObjectModel::Beam {
            design,
            theta,
            condensed: false,
        } = self
        else {
            return None;
        };
        if !(0.5..=1.0).contains(theta) {
            return Some(Err(PlantError::BeamTheta(*theta)));
        }
        Some(design.build(x1, x2).map_err(PlantError::from).map(|b| {
            let mut body = BeamBody::new(b, x1, x2, gravity);
            body.settle(x1, x2);
            body.theta = *theta;
            body
        }))
    }

    /// The condensed beam at rest in `x1`, `x2` under `gravity`; `None` unless the object is a
    /// condensed beam.
    pub fn condensed_beam(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        gravity: Vector3<f64>,
    ) -> Option<Result<Box<dyn HeldObject>, PlantError>> {
        let ObjectModel::Beam {
            design,
            condensed: true,
            ..
        } = self
        else {
            return None;
        };
        Some(design.build(x1, x2).map_err(PlantError::from).map(|b| {
            Box::new(beam::condensed::CondensedBeam::new(&b, x1, x2, gravity))
                as Box<dyn HeldObject>
        }))
    }
}

/// Fixed physics step and control period (torques held over the period).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Physics step, s.
    pub dt: f64,
    /// Solver substeps per physics step (Rapier); the reference integrator ignores it.
    pub substeps: usize,
}

impl Default for Timing {
    fn default() -> Self {
        Self {
            dt: 0.001,
            substeps: 4,
        }
    }
}

/// Everything a plant needs.
#[derive(Debug, Clone)]
pub struct PlantConfig {
    pub arms: Vec<ArmPlant>,
    pub object: ObjectModel,
    /// Gravity acceleration in W, m/s².
    pub gravity: Vector3<f64>,
    pub timing: Timing,
    /// F/T sensor of each arm, at its end-effector frame.
    pub ft_sensor: FtSensor,
    /// Resolver quantum (rad or m) applied to measured joint positions; `None` = exact.
    pub resolver_quantum: Option<f64>,
    /// Joint friction of eq. (6.4) from the models (off for energy checks).
    pub friction: bool,
    /// Closed-loop bandwidth ω (rad/s) of the C3G axis loops that track position commands
    /// ([`crate::drives`]).
    pub servo_bandwidth: f64,
    /// How far beyond a joint limit (rad or m) counts as divergence.
    pub joint_limit_tolerance: f64,
    /// Rigid object: closure residual (m, rad) that counts as divergence.
    pub closure_tolerance: (f64, f64),
    /// When a run that stays finite counts as a runaway ([`crate::runaway`]).
    pub runaway: RunawayLimits,
}

impl PlantConfig {
    /// Refuses an object the cell's arm count cannot hold (no object: any number of free arms).
    /// A compliant object (the spring network of [`cooperative::n_arms`]) and a rigid one with
    /// rigid grasps (N − 1 closures to arm 1) take two arms or more; a beam, any other
    /// deformable object and spherical grasps join exactly two; a contact grasp any number (its
    /// pads are checked, [`ContactObject::check`]). Both plants check it first.
    pub fn check_arm_count(&self) -> Result<(), PlantError> {
        let arms = self.arms.len();
        match &self.object {
            ObjectModel::None => Ok(()),
            ObjectModel::Contact(object) => Ok(object.check(arms)?),
            ObjectModel::Compliant { .. }
            | ObjectModel::Rigid {
                spherical_grasps: false,
                ..
            } if arms < 2 => Err(PlantError::TooFewArms {
                object: self.object.kind(),
                arms,
            }),
            ObjectModel::Compliant { .. }
            | ObjectModel::Rigid {
                spherical_grasps: false,
                ..
            } => Ok(()),
            _ if arms == 2 => Ok(()),
            ObjectModel::Rigid { .. } => Err(PlantError::ArmCount {
                object: "a rigid object with spherical grasps",
                arms,
            }),
            object => Err(PlantError::ArmCount {
                object: object.kind(),
                arms,
            }),
        }
    }

    /// Defaults of the thesis set-up around the given arms and object.
    pub fn new(arms: Vec<ArmPlant>, object: ObjectModel) -> Self {
        Self {
            arms,
            object,
            gravity: Vector3::new(0.0, 0.0, -robot::model::STANDARD_GRAVITY),
            timing: Timing::default(),
            ft_sensor: FtSensor::ati_130_10(),
            resolver_quantum: None,
            friction: true,
            servo_bandwidth: 50.0,
            joint_limit_tolerance: 0.05,
            closure_tolerance: (1e-3, 1e-2),
            runaway: RunawayLimits::default(),
        }
    }
}

/// When a run counts as a runaway: the scenario's `[plant.runaway]`, every field optional.
/// Written (logs, summaries) with an infinite limit, which switches its check off, as `"inf"`:
/// JSON has no infinity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunawayLimits {
    /// A joint within this distance of a position limit, or beyond it, is at its hard stop
    /// (rad; m for a slide).
    #[serde(serialize_with = "limit")]
    pub hard_stop_margin: f64,
    /// Longest contact with a hard stop, s.
    #[serde(serialize_with = "limit")]
    pub hard_stop_time: f64,
    /// Largest force of the true internal wrench `|f_int|`, N (N arms: the largest arm's excess,
    /// [`crate::runaway::internal_force`]).
    #[serde(serialize_with = "limit")]
    pub internal_force: f64,
    /// Largest rise of the arms' kinetic energy above its minimum of the last
    /// [`Self::energy_window`] s, J. Kinetic, not mechanical: a commanded motion legitimately
    /// trades hundreds of joules of potential energy, never more than a few of kinetic.
    #[serde(serialize_with = "limit")]
    pub energy_growth: f64,
    #[serde(serialize_with = "limit")]
    pub energy_window: f64,
    /// Longest time one joint's torque stays saturated, s.
    #[serde(serialize_with = "limit")]
    pub saturation_time: f64,
}

/// A limit as JSON: its number, or `"inf"` / `"-inf"`.
fn limit<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    match *v {
        v if v.is_finite() => s.serialize_f64(v),
        v if v > 0.0 => s.serialize_str("inf"),
        v if v < 0.0 => s.serialize_str("-inf"),
        _ => s.serialize_str("nan"),
    }
}

impl Default for RunawayLimits {
    /// Defaults chosen beyond every thesis scenario on both plants (their largest values are in
    /// the guide's table, docs/guide/bad-input.md) and far below what a runaway reaches.
    fn default() -> Self {
        Self {
            hard_stop_margin: 0.01,
            hard_stop_time: 0.02,
            internal_force: 2000.0,
            energy_growth: 500.0,
            energy_window: 1.0,
            saturation_time: 10.0,
        }
    }
}
