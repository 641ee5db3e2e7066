//! The plant a controller drives: the cell's arms (a list, in the cell's order) closed through
//! an object, sensed and actuated only
//! through [`ports`]. Two implementations of one [`Plant`] trait:
//! - [`reference::ReferencePlant`]: our own integrator of the closed-chain DAE
//!   (2.51)+(2.52)+(2.58) on the `robot` crate (KKT solve, projection onto the constraint);
//! - the Rapier multibody world (`rapier` module), the fast plant whose closed chain the
//!   reference checks.
//!
//! Every plant shares one [`PlantCore`] (configuration, sensors, drives, truth) and the stages
//! around its physics: [`Plant::advance`] takes the controller's [`Command`] through the
//! [`Drives`], saturates the torques, calls the plant's own [`Plant::integrate`] and checks the
//! result for divergence; [`Plant::sense`] reads the sensors. A new plant writes its
//! `integrate` and the constructor that fills the core.
//!
//! Frames and signs. Everything is in the world frame W of the cell unless a name says
//! otherwise; wrenches `[f; μ]` are those each end effector exerts **on the object**, moments
//! about the end-effector origin ([`ports`] states the sensor-frame form).

pub mod actuation;
pub mod arm_kinematics;
pub mod config;
pub mod contact;
mod convert;
pub mod divergence;
pub mod drives;
mod error;
pub mod ft_sensor;
pub mod object;
pub mod rapier;
pub mod reference;
pub mod runaway;
pub mod sensing;

pub use arm_kinematics::ArmKinematics;
pub use config::{ArmPlant, ObjectFactory, ObjectModel, PlantConfig, RunawayLimits, Timing};
pub use divergence::{Divergence, DivergenceCause};
pub use drives::{AXIS_LOOP_RATE_HZ, Drives, JointPid, servo_gains};
pub use error::PlantError;
pub use ft_sensor::FtSensor;

use nalgebra::{DVector, Isometry3, Vector6};
use ports::{Command, Measurement};

use crate::ft_sensor::FtReader;

/// What the plant knows and the controller does not: the true state, for logs and tests.
#[derive(Debug, Clone)]
pub struct Truth {
    pub time: f64,
    pub q: Vec<DVector<f64>>,
    pub qd: Vec<DVector<f64>>,
    /// End-effector poses in W.
    pub ee: Vec<Isometry3<f64>>,
    /// True wrenches each end effector exerts on the object, W, moment about its origin.
    pub wrench: Vec<Vector6<f64>>,
    /// Torques actually applied in the last period (after saturation).
    pub torque: Vec<DVector<f64>>,
    /// Number of joint-torque saturations since the start, per arm.
    pub torque_saturations: Vec<u64>,
    /// Rigid object: closure error `(position m, angle rad)` of the relative end-effector pose.
    pub closure_residual: (f64, f64),
    /// A beam object: its segments' centre-of-mass frames (W, beam axes); empty otherwise.
    pub object_segments: Vec<Isometry3<f64>>,
    /// A contact grasp: the object's state and its contacts; `None` otherwise.
    pub contact: Option<contact::ContactTruth>,
}

impl Truth {
    /// At rest at the configuration's `q0`, with the end effectors at `ee` (one per arm).
    pub fn at_rest(config: &PlantConfig, ee: Vec<Isometry3<f64>>) -> Self {
        let n = config.arms.len();
        let zeros = || config.arms.iter().map(|a| DVector::zeros(a.model.dof()));
        Self {
            time: 0.0,
            q: config.arms.iter().map(|a| a.q0.clone()).collect(),
            qd: zeros().collect(),
            ee,
            wrench: vec![Vector6::zeros(); n],
            torque: zeros().collect(),
            torque_saturations: vec![0; n],
            closure_residual: (0.0, 0.0),
            object_segments: Vec::new(),
            contact: match &config.object {
                ObjectModel::Contact(object) => Some(contact::ContactTruth::at_rest(object)),
                _ => None,
            },
        }
    }
}

/// What every plant holds apart from its physics: the configuration it was built from, the F/T
/// sensors, the drives, the true state and the physics steps taken.
#[derive(Debug, Clone)]
pub struct PlantCore {
    pub config: PlantConfig,
    pub readers: Vec<FtReader>,
    pub drives: Drives,
    /// The torques the controller asked for in the current period (the scratch a torque
    /// [`Command`] is copied into, so that an advance allocates nothing).
    requested: Vec<DVector<f64>>,
    pub truth: Truth,
    /// Physics steps taken since the start.
    pub steps: u64,
    pub runaway: runaway::RunawayMonitor,
}

impl PlantCore {
    /// At rest with the end effectors at `ee` (the poses of `q0`).
    pub fn new(config: &PlantConfig, ee: Vec<Isometry3<f64>>) -> Result<Self, PlantError> {
        let drives = Drives::new(&config.arms, config.servo_bandwidth).ok_or(
            PlantError::ServoBandwidth {
                bandwidth: config.servo_bandwidth,
            },
        )?;
        Ok(Self {
            readers: (0..config.arms.len())
                .map(|k| FtReader::new(config.ft_sensor, k as u64))
                .collect(),
            requested: config
                .arms
                .iter()
                .map(|a| DVector::zeros(a.model.dof()))
                .collect(),
            truth: Truth::at_rest(config, ee),
            config: config.clone(),
            drives,
            steps: 0,
            runaway: runaway::RunawayMonitor::new(config),
        })
    }
}

/// A plant: the cell's arms and an object, driven by [`Command`]s and read through [`Measurement`]s.
pub trait Plant {
    fn core(&self) -> &PlantCore;
    fn core_mut(&mut self) -> &mut PlantCore;

    /// The plant's physics: `steps` physics steps of `config.timing.dt` with the joint torques
    /// `applied` (already saturated) held. Afterwards `core.truth` holds the new joint state,
    /// end-effector poses, wrenches and closure residual, and `core.steps` counts every step
    /// taken (it may stop early once the state is not finite; the divergence check reports it).
    fn integrate(&mut self, applied: &[DVector<f64>], steps: u64);

    /// Advances by `duration` (s, a whole number of physics steps) with joint torques held, one
    /// vector per arm; torques beyond the joint's effort limit are saturated (and counted in
    /// [`Truth`]).
    fn advance_torques(
        &mut self,
        torques: &[DVector<f64>],
        duration: f64,
    ) -> Result<(), Divergence> {
        let core = self.core_mut();
        let dt = core.config.timing.dt;
        let steps = (duration / dt).round() as u64;
        debug_assert!(
            (steps as f64 * dt - duration).abs() <= 1e-9 * duration.max(dt),
            "duration {duration} s is not a whole number of {dt} s steps"
        );
        // The last period's buffers take the new torques: an advance allocates nothing.
        let mut applied = std::mem::take(&mut core.truth.torque);
        actuation::saturate(
            &core.config,
            torques,
            &mut core.truth.torque_saturations,
            &mut applied,
        );
        self.integrate(&applied, steps);
        let core = self.core_mut();
        core.truth.time = core.steps as f64 * dt;
        core.truth.torque = applied;
        divergence::check(&core.config, &core.truth)?;
        core.runaway.check(&core.config, &core.truth, torques)
    }

    /// Advances by `duration` holding `cmd`: torques as they are; position references through
    /// the axis loops of the [`Drives`], in 1 ms slices (`duration` a whole number of them).
    fn advance(&mut self, cmd: &Command, duration: f64) -> Result<(), Divergence> {
        let core = self.core_mut();
        let mut requested = std::mem::take(&mut core.requested);
        let result = if cmd.is_torque() {
            for (r, arm) in requested.iter_mut().zip(&cmd.arms) {
                if let ports::ArmCommand::Torque(t) = arm {
                    if r.len() == t.len() {
                        r.copy_from(t);
                    } else {
                        // A wrong length is refused by `saturate`, naming the arm.
                        r.clone_from(t);
                    }
                }
            }
            self.advance_torques(&requested, duration)
        } else {
            let slice = 1.0 / AXIS_LOOP_RATE_HZ;
            let slices = (duration / slice).round() as usize;
            (0..slices).try_for_each(|h| {
                let core = self.core_mut();
                let lag = duration - slice * h as f64;
                let quantum = core.config.resolver_quantum;
                core.drives
                    .slice(cmd, lag, &core.truth, quantum, &mut requested);
                self.advance_torques(&requested, slice)
            })
        };
        self.core_mut().requested = requested;
        result
    }

    /// Reads the sensors at the current time into `out`.
    fn sense(&mut self, out: &mut Measurement) {
        let core = self.core_mut();
        sensing::sense(
            &core.truth,
            &mut core.readers,
            core.config.resolver_quantum,
            out,
        );
    }

    /// The true state.
    fn truth(&self) -> &Truth {
        &self.core().truth
    }
}

/// A boxed plant is a plant (the registry `scenario::spec::PlantKind::build` answers them
/// boxed): its physics is the boxed one's, every other step the trait's own.
impl<P: Plant + ?Sized> Plant for Box<P> {
    fn core(&self) -> &PlantCore {
        (**self).core()
    }

    fn core_mut(&mut self) -> &mut PlantCore {
        (**self).core_mut()
    }

    fn integrate(&mut self, applied: &[DVector<f64>], steps: u64) {
        (**self).integrate(applied, steps)
    }
}

/// A plant whose state can be read and set: the joint positions and velocities
/// `[q_1; …; q_n; q̇_1; …; q̇_n]` (free joints, arms in order), then a beam object's segments
/// ([`beam::dynamics::BeamBody::state`]), for the linearisation of a closed loop.
pub trait PlantState {
    fn state(&self) -> DVector<f64>;
    /// Puts the plant at `x` (the layout of [`Self::state`]); refused where the state is
    /// constrained (a rigid closure) or `x` has the wrong length.
    fn set_state(&mut self, x: &DVector<f64>) -> Result<(), PlantError>;

    /// The state at rest with the joints at `q = [q_1; …; q_n]`: velocities zero and the object's
    /// own bodies, if it has any (a beam's segments), in static equilibrium between the end
    /// effectors there.
    fn rest_state(&mut self, q: &[f64]) -> Result<DVector<f64>, PlantError> {
        Ok(DVector::from_iterator(
            2 * q.len(),
            q.iter().copied().chain(std::iter::repeat_n(0.0, q.len())),
        ))
    }
}
