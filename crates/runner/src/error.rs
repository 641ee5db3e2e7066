//! A failure of the runner, by what the user can do about it: each variant has its exit code
//! ([`Error::exit_code`]) and the Python package its exception. The messages name the file, the
//! field or the option, and the reason.

use std::path::{Path, PathBuf};

use scenario::InputError;
use scenario::run::RunError;

/// What a file operation was doing when it failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileAction {
    Read,
    Create,
    Write,
}

impl std::fmt::Display for FileAction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FileAction::Read => "cannot read",
            FileAction::Create => "cannot create",
            FileAction::Write => "cannot write",
        })
    }
}

/// A failure of a command or a call.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A field of a model, cell, scenario or sweep file is wrong (exit code 2).
    #[error(transparent)]
    Input(#[from] InputError),
    /// Other bad input — an argument, an unknown name, a combination refused — told as the
    /// argument or file at fault and why (exit code 2).
    #[error("{0}")]
    BadInput(String),
    /// A run failed: bad input or a state the controller refused (exit code 2), a divergence
    /// (3), an analysis that could not be completed (1).
    #[error(transparent)]
    Run(#[from] RunError),
    /// Variants of a scenario diverged, each `name: cause` (exit code 3; the summary lists them).
    #[error("{}", .0.join("; "))]
    Diverged(Vec<String>),
    /// A file or folder could not be read, created or written (exit code 1).
    #[error("{}: {action}: {error}", path.display())]
    File {
        path: PathBuf,
        action: FileAction,
        error: std::io::Error,
    },
    /// A figure could not be drawn or written (exit code 1).
    #[error("{0}")]
    Figure(String),
    /// A log could not be written (exit code 1); what has been written stays readable.
    #[error("log: {0}")]
    Log(#[from] logbook::LogError),
    /// The logs of a run could take more than their folder's file system has free (exit code 2):
    /// nothing was written.
    #[error(
        "{}: the logs could take up to {} and the file system has {} free: free space, run fewer variants or a shorter --duration, pass --no-logs, or --skip-space-check (the bound is the size before compression)",
        dir.display(), crate::space::human(*needed), crate::space::human(*available)
    )]
    NoSpace {
        dir: PathBuf,
        needed: u64,
        available: u64,
    },
    /// The system refused something the runner needs (threads, its own path; exit code 1).
    #[error("{0}")]
    System(String),
    /// A program the runner calls failed (`sbatch`), or an analysis found nothing to report
    /// (exit code 1).
    #[error("{0}")]
    Failed(String),
}

impl Error {
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) | Error::BadInput(_) | Error::NoSpace { .. } => 2,
            // A cell the log cannot draw (no planar set-up) is bad input, not a write failure.
            Error::Log(logbook::LogError::Cell(_)) => 2,
            Error::Run(RunError::Input(_) | RunError::Control { .. }) => 2,
            Error::Run(RunError::Diverged { .. }) | Error::Diverged(_) => 3,
            Error::Run(RunError::Analysis { .. } | RunError::Stopped { .. })
            | Error::File { .. }
            | Error::Figure(_)
            | Error::Log(_)
            | Error::System(_)
            | Error::Failed(_) => 1,
        }
    }

    /// `path` could not be read, created or written.
    pub fn file(path: &Path, action: FileAction) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |error| Error::File {
            path: path.to_path_buf(),
            action,
            error,
        }
    }
}

impl From<robot::RobotError> for Error {
    fn from(e: robot::RobotError) -> Self {
        match e {
            robot::RobotError::Model(e) => Error::Input(e),
            e => Error::BadInput(e.to_string()),
        }
    }
}
