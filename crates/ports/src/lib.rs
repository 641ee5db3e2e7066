//! The only place a plant and a controller meet (Drake-style ports): every control period the
//! plant produces a [`Measurement`] and the controller answers with a [`Command`], held by the
//! plant until the next period (zero-order hold).
//!
//! Conventions. Per-arm data is a list indexed by arm, in the order of the cell's arms (in the
//! thesis' cell arm 1 is the 6-axis robot, arm 2 the 7-axis one). Joint vectors hold the **free** joints of each arm in chain order (braked joints are not
//! part of the plant's state), rad or m. The wrench of an F/T sensor is `[f; μ]`, the wrench that
//! the end effector exerts **on the object**, expressed in the end-effector (sensor) frame with
//! the moment about its origin; compression of the object therefore shows as forces pointing
//! into it.

use nalgebra::{DVector, Vector6};

/// The control period of the thesis' set-up (two 1 kHz C3G controllers synchronised by one PC).
pub const CONTROL_PERIOD: f64 = 0.002;

/// What one arm's sensors read at a control instant.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmMeasurement {
    /// Joint positions (resolvers), free joints in chain order.
    pub q: DVector<f64>,
    /// Joint velocities.
    pub qd: DVector<f64>,
    /// F/T sensor wrench `[f; μ]` in the sensor frame (zero when the arm has no sensor).
    pub wrench: Vector6<f64>,
    /// True when any component hit the sensor's range during the last period.
    pub wrench_saturated: bool,
}

impl ArmMeasurement {
    pub fn zeros(dof: usize) -> Self {
        Self {
            q: DVector::zeros(dof),
            qd: DVector::zeros(dof),
            wrench: Vector6::zeros(),
            wrench_saturated: false,
        }
    }
}

/// Everything a controller may know at time `time` (s, simulated).
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub time: f64,
    pub arms: Vec<ArmMeasurement>,
}

/// What a controller asks of one arm for the next period.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmCommand {
    /// Joint torques (N·m; N for a slide), applied as they are (saturated at the limits).
    Torque(DVector<f64>),
    /// Joint position and velocity references for an inner position loop (the C3G "mode 6").
    Position { q: DVector<f64>, qd: DVector<f64> },
}

/// The controller's answer, held for one period.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    pub arms: Vec<ArmCommand>,
}

impl Command {
    /// True when every arm is commanded torques.
    pub fn is_torque(&self) -> bool {
        self.arms.iter().all(|a| matches!(a, ArmCommand::Torque(_)))
    }

    /// Zero torque on every arm, `dofs[k]` joints for arm `k`.
    pub fn zero_torque(dofs: &[usize]) -> Self {
        Self {
            arms: dofs
                .iter()
                .map(|&n| ArmCommand::Torque(DVector::zeros(n)))
                .collect(),
        }
    }
}
