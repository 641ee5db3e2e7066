//! Errors of the controllers and the predictor: bad parameters are rejected when a law is
//! built; a singular Jacobian is reported where a law needs `J⁻¹` (never a panic).

/// What went wrong, with the data a user needs to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A gain matrix that must be symmetric positive definite is not.
    #[error("gain `{name}` is not symmetric positive definite: {reason}")]
    GainNotPositiveDefinite { name: &'static str, reason: String },
    /// The filtering constant of (4.5)/(5.20) outside [0, 1].
    #[error("filtering constant α = {0} is outside [0, 1]")]
    AlphaOutOfRange(f64),
    /// A force-loop gain `K_f` with a negative eigenvalue (or not symmetric).
    #[error("internal-force gain K_f is not positive semi-definite: {0}")]
    NegativeForceGain(String),
    /// A scalar parameter that must be positive and finite.
    #[error("parameter `{name}` = {value} must be positive and finite")]
    BadParameter { name: &'static str, value: f64 },
    /// A law that needs `J_i⁻¹` met a (numerically) singular Jacobian.
    #[error(
        "Jacobian of arm {arm} is singular at q = {q:?} (σ_min = {sigma_min:.3e} < {tolerance:.1e}); \
         use a damped-least-squares law near singularities"
    )]
    SingularJacobian {
        arm: usize,
        q: Vec<f64>,
        sigma_min: f64,
        tolerance: f64,
    },
    /// A joint-space mass matrix that is not positive definite (a model with a massless
    /// chain end, or numbers gone bad).
    #[error("arm {arm}: the joint-space mass matrix is not positive definite at q = {q:?}")]
    MassNotPositiveDefinite { arm: usize, q: Vec<f64> },
    /// A measurement or command whose size does not fit the controller.
    #[error("arm {arm}: expected {expected} joints, got {got}")]
    DimensionMismatch {
        arm: usize,
        expected: usize,
        got: usize,
    },
    /// The two-arm laws of the thesis take a cell of two arms (N arms: "Any number").
    #[error("the cooperative laws are written for two arms; the cell has {arms}")]
    ArmCount { arms: usize },
    /// The whole-arm gains need each arm's three joints of the planar gains.
    #[error(
        "arm {arm} has no joints for the planar gains: a planar cell's brakes leave three free, \
         a `q0` cell names them in `gain_joints` (the thesis' joint2, joint3, joint5)"
    )]
    NoGainJoints { arm: usize },
    /// Non-finite numbers in a measurement.
    #[error("arm {arm}: non-finite measurement")]
    NonFinite { arm: usize },
    /// The cell could not be built (model files, frames, planar geometry, reachability).
    #[error(transparent)]
    Robot(#[from] robot::RobotError),
    /// A desired pose out of reach of the on-line inverse kinematics.
    #[error("references unreachable for arm {arm}: {reason}")]
    Unreachable { arm: usize, reason: String },
    /// Newton's method of the steady-state predictor did not converge.
    #[error(
        "steady-state predictor did not converge: residual {residual:.3e} after {iterations} iterations"
    )]
    NoConvergence { iterations: usize, residual: f64 },
    /// A law written outside the crates (the Python package's `controller=`) failed; `reason`
    /// is its own message.
    #[error("the external law failed: {reason}")]
    External { reason: String },
}

/// The two arms of a per-arm list, as the two-arm laws take them; [`ControlError::ArmCount`]
/// for another number.
pub fn two_arms<T>(arms: &[T]) -> Result<[&T; 2], ControlError> {
    match arms {
        [a1, a2] => Ok([a1, a2]),
        _ => Err(ControlError::ArmCount { arms: arms.len() }),
    }
}
