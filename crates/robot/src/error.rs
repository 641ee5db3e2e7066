//! Errors of model loading and of the algorithms that can fail on bad input.

use std::path::PathBuf;

/// An input file (model specification, URDF, scenario) that cannot be used, with the place and
/// the reason.
///
/// `Display` reads `file: field: reason`, e.g.
/// `models/x.urdf: link `link3` inertial/mass: negative mass -1 kg`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {field}: {reason}", file.display())]
pub struct ModelError {
    /// The file the model came from (`<string>` when parsed from memory).
    pub file: PathBuf,
    /// The element or key at fault, as a path (`joint[3].dh.a`, `link `link3` inertial/mass`).
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

impl ModelError {
    pub fn new(
        file: impl Into<PathBuf>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            file: file.into(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Failures of the algorithms on valid models (bad configuration, unreachable pose, …).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A frame name that the model does not have.
    #[error("unknown frame `{0}`")]
    UnknownFrame(String),
    /// A joint name or index that the model does not have.
    #[error("unknown joint `{0}`")]
    UnknownJoint(String),
    /// A configuration vector of the wrong length or with non-finite entries.
    #[error("bad configuration: {0}")]
    BadConfiguration(String),
    /// A sub-model that is not a planar 3R arm (for the planar inverse kinematics).
    #[error("not a planar 3R arm: {0}")]
    NotPlanar(String),
    /// A planar pose outside the workspace of the arm.
    #[error("pose unreachable: {0}")]
    Unreachable(String),
}
