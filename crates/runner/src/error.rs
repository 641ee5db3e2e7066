//! A failure of the runner, with the exit code the command line gives it and the exception the
//! Python package raises for it.

use scenario::run::RunError;

/// A failure, by what the user can do about it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input (arguments, model, scenario or sweep files): exit code 2.
    #[error("{0}")]
    BadInput(String),
    /// Output could not be written: exit code 1.
    #[error("{0}")]
    Io(String),
    /// A simulation diverged: exit code 3.
    #[error("{0}")]
    Diverged(String),
    /// An analysis could not be completed: exit code 1.
    #[error("{0}")]
    Failed(String),
}

impl Error {
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::BadInput(_) => 2,
            Error::Io(_) | Error::Failed(_) => 1,
            Error::Diverged(_) => 3,
        }
    }
}

impl From<robot::ModelError> for Error {
    fn from(e: robot::ModelError) -> Self {
        Error::BadInput(e.to_string())
    }
}

impl From<robot::RobotError> for Error {
    fn from(e: robot::RobotError) -> Self {
        Error::BadInput(e.to_string())
    }
}

/// A run that failed: bad input and refused states are bad input (2), a divergence 3, an
/// analysis that could not be completed 1.
impl From<RunError> for Error {
    fn from(e: RunError) -> Self {
        match e {
            RunError::Input(e) => Error::BadInput(e.to_string()),
            e @ RunError::Diverged { .. } => Error::Diverged(e.to_string()),
            e @ RunError::Control { .. } => Error::BadInput(e.to_string()),
            e @ RunError::Analysis { .. } => Error::Failed(e.to_string()),
        }
    }
}
