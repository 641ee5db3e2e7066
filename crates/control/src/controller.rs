//! The one interface: every control period a [`Measurement`] in, a [`Command`] out, and a
//! plain [`Telemetry`] struct with what the logs want of the last tick.

use ports::{ArmCommand, Command, Measurement};

use crate::error::ControlError;

/// Most joints of one arm (the 7-axis robot).
pub const MAX_JOINTS: usize = 7;

/// Most arms of a cell a [`Telemetry`] reports (the laws take any number; the logs' fixed-size
/// telemetry this many).
pub const MAX_ARMS: usize = 4;

/// A controller of the cell's arms. `update` is deterministic and allocation-free once the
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

// The lengths below are those of two arms; a telemetry of `K` arms has `6 K` task-error and
// `6 (K − 1)` internal-wrench entries ([`Telemetry::arms`]).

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

/// Per-tick quantities for the logs, per arm for up to [`MAX_ARMS`] arms. Unused trailing
/// entries stay zero; [`Telemetry::space`] and [`Telemetry::arms`] say how many are meaningful.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Telemetry {
    /// The space of the task errors and wrenches.
    pub space: TelemetrySpace,
    /// Simulated time of the measurement, s.
    pub time: f64,
    /// `e_t = [e_a; e_r]` (operational-space laws and CLIK; the joint-space laws report the
    /// task error of their references too); for `K` arms `[e_a; e_r,2; …; e_r,K]`.
    pub task_error: [f64; 6 * MAX_ARMS],
    /// Joint errors `q̃ = q_d − q` (joint-space laws) or servo errors `q_ref − q` (CLIK).
    pub joint_error: [[f64; MAX_JOINTS]; MAX_ARMS],
    /// Joints of each arm; zero past the last arm.
    pub dofs: [usize; MAX_ARMS],
    /// Measured internal wrench `h_int = V† h` (compression negative), world/planar frame; for
    /// `K` arms the 6(K − 1) components, arm 2's excess, then arm 3's, … ([`crate::grasp`]).
    pub internal_wrench: [f64; 6 * (MAX_ARMS - 1)],
    /// Measured external wrench `h_ext = W h` at `C`.
    pub external_wrench: [f64; 6],
    /// Exact smallest singular value of each `J_i`.
    pub sigma_min: [f64; MAX_ARMS],
    /// On-line estimates of the two smallest singular values `[σ̂_m, σ̂_{m−1}]` per arm (CLIK).
    pub sigma_estimate: [[f64; 2]; MAX_ARMS],
    /// Damping factor λ of (3.11) per arm (CLIK).
    pub damping: [f64; MAX_ARMS],
    /// Manipulability of the absolute position (CLIK), or of each arm's planar Jacobian
    /// product (regulation: `|det J_1| · |det J_2|`).
    pub manipulability: f64,
    /// F/T saturation flags of the measurement.
    pub wrench_saturated: [bool; MAX_ARMS],
}

impl Default for Telemetry {
    fn default() -> Self {
        Self {
            space: TelemetrySpace::default(),
            time: 0.0,
            task_error: [0.0; 6 * MAX_ARMS],
            joint_error: [[0.0; MAX_JOINTS]; MAX_ARMS],
            dofs: [0; MAX_ARMS],
            internal_wrench: [0.0; 6 * (MAX_ARMS - 1)],
            external_wrench: [0.0; 6],
            sigma_min: [0.0; MAX_ARMS],
            sigma_estimate: [[0.0; 2]; MAX_ARMS],
            damping: [0.0; MAX_ARMS],
            manipulability: 0.0,
            wrench_saturated: [false; MAX_ARMS],
        }
    }
}

impl Telemetry {
    /// [`Telemetry::dofs`] of arms of `dofs` joints (at most [`MAX_ARMS`] of them).
    pub fn dofs_of(dofs: &[usize]) -> [usize; MAX_ARMS] {
        std::array::from_fn(|k| dofs.get(k).copied().unwrap_or(0))
    }

    /// The arms it reports: those with joints.
    pub fn arms(&self) -> usize {
        self.dofs.iter().take_while(|&&n| n > 0).count()
    }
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
