//! The one interface: every control period a [`Measurement`] in, a [`Command`] out, and a
//! plain [`Telemetry`] struct with what the logs want of the last tick.

use ports::{ArmCommand, Command, Measurement};

use crate::error::ControlError;

/// Most joints of one arm (the 7-axis robot).
pub const MAX_JOINTS: usize = 7;

/// A controller of the two-arm cell. `update` is deterministic and allocation-free once the
/// command has the right shape (see [`Controller::new_command`]).
pub trait Controller {
    /// Free joints of each arm, in the order of the measurement.
    fn dofs(&self) -> &[usize];

    /// One control period: read `m`, write `cmd` (torques or position references).
    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError>;

    /// What the last `update` computed.
    fn telemetry(&self) -> &Telemetry;

    /// A command of the shape `update` writes (allocate once, reuse every tick).
    fn new_command(&self) -> Command {
        Command::zero_torque(self.dofs())
    }
}

/// What space a controller's task errors and wrenches live in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TelemetrySpace {
    /// The planar cell: task errors `[e_a; e_r]` of `[x, y, ϑ]` (6), wrenches
    /// `[f_x, f_y, μ_z]` in the planar frame (3).
    #[default]
    Planar,
    /// The spatial cell: task errors `[e_a; e_r]` of position and orientation (12), wrenches
    /// `[f; μ]` in W (6).
    Spatial,
}

impl TelemetrySpace {
    /// How many task-error entries are meaningful.
    pub fn task_error_len(self) -> usize {
        match self {
            TelemetrySpace::Planar => 6,
            TelemetrySpace::Spatial => 12,
        }
    }

    /// How many wrench components are meaningful.
    pub fn wrench_len(self) -> usize {
        match self {
            TelemetrySpace::Planar => 3,
            TelemetrySpace::Spatial => 6,
        }
    }
}

/// Per-tick quantities for the logs. Unused trailing entries stay zero; [`Telemetry::space`]
/// says how many are meaningful.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Telemetry {
    /// The space of the task errors and wrenches.
    pub space: TelemetrySpace,
    /// Simulated time of the measurement, s.
    pub time: f64,
    /// `e_t = [e_a; e_r]` (operational-space laws and CLIK; the joint-space laws report the
    /// task error of their references too).
    pub task_error: [f64; 12],
    /// Joint errors `q̃ = q_d − q` (joint-space laws) or servo errors `q_ref − q` (CLIK).
    pub joint_error: [[f64; MAX_JOINTS]; 2],
    pub dofs: [usize; 2],
    /// Measured internal wrench `h_int = V† h` (compression negative), world/planar frame.
    pub internal_wrench: [f64; 6],
    /// Measured external wrench `h_ext = W h` at `C`.
    pub external_wrench: [f64; 6],
    /// Exact smallest singular value of each `J_i`.
    pub sigma_min: [f64; 2],
    /// On-line estimates of the two smallest singular values `[σ̂_m, σ̂_{m−1}]` per arm (CLIK).
    pub sigma_estimate: [[f64; 2]; 2],
    /// Damping factor λ of (3.11) per arm (CLIK).
    pub damping: [f64; 2],
    /// Manipulability of the absolute position (CLIK), or of each arm's planar Jacobian
    /// product (regulation: `|det J_1| · |det J_2|`).
    pub manipulability: f64,
    /// F/T saturation flags of the measurement.
    pub wrench_saturated: [bool; 2],
}

/// Writes `values` into the command of `arm` as torques (reusing its buffer).
pub fn write_torque(cmd: &mut Command, arm: usize, values: &[f64]) {
    match &mut cmd.arms[arm] {
        ArmCommand::Torque(t) if t.len() == values.len() => {
            t.as_mut_slice().copy_from_slice(values)
        }
        other => *other = ArmCommand::Torque(nalgebra::DVector::from_column_slice(values)),
    }
}

/// Writes position and velocity references into the command of `arm` (reusing its buffers).
pub(crate) fn write_position(cmd: &mut Command, arm: usize, q: &[f64], qd: &[f64]) {
    match &mut cmd.arms[arm] {
        ArmCommand::Position { q: a, qd: b } if a.len() == q.len() && b.len() == qd.len() => {
            a.as_mut_slice().copy_from_slice(q);
            b.as_mut_slice().copy_from_slice(qd);
        }
        other => {
            *other = ArmCommand::Position {
                q: nalgebra::DVector::from_column_slice(q),
                qd: nalgebra::DVector::from_column_slice(qd),
            }
        }
    }
}

/// Checks the measurement of `arm` has `n` finite joints.
pub(crate) fn check_arm(m: &Measurement, arm: usize, n: usize) -> Result<(), ControlError> {
    let a = &m.arms[arm];
    if a.q.len() != n || a.qd.len() != n {
        return Err(ControlError::DimensionMismatch {
            arm,
            expected: n,
            got: a.q.len().min(a.qd.len()),
        });
    }
    if a.q
        .iter()
        .chain(a.qd.iter())
        .chain(a.wrench.iter())
        .any(|x| !x.is_finite())
    {
        return Err(ControlError::NonFinite { arm });
    }
    Ok(())
}
