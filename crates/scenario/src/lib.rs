//! The cell and the thesis experiments as data. `cell` reads the shared layout of both arms
//! (`scenarios/cell.toml`) and solves the start configuration it implies.

pub mod closed_loop;
pub mod controllers;
pub mod experiment;
pub mod grasp;
pub mod kinematic;
pub mod outcome;
pub mod planar;
mod regulation;
pub mod run;
pub mod sampling;
pub mod spatial;
pub mod spec;
pub mod stability;
pub mod sweep;
pub mod task;
pub mod variant;
pub mod whole_arm_gains;

/// The cell lives in its own crate (the controllers' tests read it too).
pub use ::cell;
pub use cell::{ArmSetup, Cell, CellSpec, PlanarArmSetup, PlanarSetup, StartPose};
/// Errors name the file, the field and the reason, like the model files'.
pub use robot::ModelError as InputError;
pub use spec::{RunKind, RunSpec, Scenario};
pub use variant::Variant;
