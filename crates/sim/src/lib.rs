//! The plant a controller drives: two arms closed through an object, sensed and actuated only
//! through [`ports`]. Two implementations of one [`Plant`] trait:
//! - [`reference::ReferencePlant`]: our own integrator of the closed-chain DAE
//!   (2.51)+(2.52)+(2.58) on the `robot` crate (KKT solve, projection onto the constraint);
//! - the Rapier multibody world (`rapier` module), the fast plant whose closed chain the
//!   reference checks.
//!
//! Frames and signs. Everything is in the world frame W of the cell unless a name says
//! otherwise; wrenches `[f; μ]` are those each end effector exerts **on the object**, moments
//! about the end-effector origin ([`ports`] states the sensor-frame form).

pub mod actuation;
pub mod arm_kinematics;
pub mod config;
pub mod divergence;
mod error;
pub mod ft_sensor;
pub mod object;
pub mod rapier;
pub mod reference;
pub mod sensing;

pub use arm_kinematics::ArmKinematics;
pub use config::{ArmPlant, ObjectModel, PlantConfig, Timing};
pub use divergence::{Divergence, DivergenceCause};
pub use error::PlantError;
pub use ft_sensor::FtSensor;

use nalgebra::{DVector, Isometry3, Vector6};
use ports::Measurement;

/// What the plant knows and the controller does not: the true state, for logs and tests.
#[derive(Debug, Clone)]
pub struct Truth {
    pub time: f64,
    pub q: [DVector<f64>; 2],
    pub qd: [DVector<f64>; 2],
    /// End-effector poses in W.
    pub ee: [Isometry3<f64>; 2],
    /// True wrenches each end effector exerts on the object, W, moment about its origin.
    pub wrench: [Vector6<f64>; 2],
    /// Torques actually applied in the last period (after saturation).
    pub torque: [DVector<f64>; 2],
    /// Number of joint-torque saturations since the start, per arm.
    pub torque_saturations: [u64; 2],
    /// Rigid object: closure error `(position m, angle rad)` of the relative end-effector pose.
    pub closure_residual: (f64, f64),
}

/// A plant: advanced by the caller with held joint torques, sensed at control instants.
pub trait Plant {
    /// Advances by `duration` (s, a whole number of physics steps) with joint torques held;
    /// torques beyond the joint's effort limit are saturated (and counted in [`Truth`]).
    fn advance(&mut self, torques: [&DVector<f64>; 2], duration: f64) -> Result<(), Divergence>;
    /// Reads the sensors at the current time into `out`.
    fn sense(&mut self, out: &mut Measurement);
    /// The true state.
    fn truth(&self) -> &Truth;
}
