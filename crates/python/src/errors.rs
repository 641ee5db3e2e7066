//! The package's exceptions and the mapping of the crates' errors onto them. Every failure a
//! user can cause is one of these (or a `TypeError` from argument conversion), never a panic.

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use runner::Error as CliError;
use scenario::run::RunError;

create_exception!(
    coop_testbed,
    InputError,
    PyValueError,
    "Bad input: an unknown name, a bad key or value, a wrong shape. The message names the file \
     or argument, the field and the reason (the CLI's exit code 2)."
);
create_exception!(
    coop_testbed,
    DivergedError,
    PyRuntimeError,
    "The simulation diverged (the CLI's exit code 3). `.time` and `.cause` say when and why; \
     `.result` holds the run up to then."
);
create_exception!(
    coop_testbed,
    ControllerError,
    PyRuntimeError,
    "The control law refused a state or failed (a singular Jacobian, an exception raised by a \
     Python law: then `__cause__` is that exception, with its traceback)."
);
create_exception!(
    coop_testbed,
    AnalysisError,
    PyRuntimeError,
    "An analysis (an output folder, a sweep table) could not be completed."
);

/// `InputError(message)`.
pub fn input(message: impl Into<String>) -> PyErr {
    InputError::new_err(message.into())
}

pub fn from_cli(e: CliError) -> PyErr {
    match e {
        CliError::Input(_) | CliError::BadInput(_) | CliError::NoSpace { .. } => {
            InputError::new_err(e.to_string())
        }
        CliError::Run(e) => from_run(e),
        CliError::Diverged(_) => DivergedError::new_err(e.to_string()),
        CliError::File { .. }
        | CliError::Figure(_)
        | CliError::Log(_)
        | CliError::System(_)
        | CliError::Failed(_) => AnalysisError::new_err(e.to_string()),
    }
}

pub fn from_run(e: RunError) -> PyErr {
    match &e {
        RunError::Input(_) => InputError::new_err(e.to_string()),
        RunError::Diverged { .. } => DivergedError::new_err(e.to_string()),
        RunError::Control { .. } => ControllerError::new_err(e.to_string()),
        RunError::Analysis { .. } | RunError::Stopped { .. } => {
            AnalysisError::new_err(e.to_string())
        }
    }
}
