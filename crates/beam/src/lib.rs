//! Elastic beam objects held between the two end effectors (thesis ch. 7: "oggetti elastici").
//!
//! A straight beam from grasp 1 to grasp 2, made of uniform [`Piece`]s (material, section),
//! discretised into rigid segments joined by 6-DOF springs from Timoshenko beam theory
//! ([`chain`]); its small-deflection statics and the static condensation onto the grasps
//! ([`statics`]); its modes ([`modes`]); and the state and implicit step the plants integrate
//! it with ([`dynamics`]).
//!
//! Frames. Beam axes: `x` from grasp 1 to grasp 2, `y` and `z` the section's axes
//! ([`section`]). In W the beam's rest frame is grasp 1's frame turned so that `x` points at
//! grasp 2 ([`dynamics::beam_frame`]). Wrenches follow the project's sign: `h_k` is what end
//! effector `k` exerts on the beam, moment about its own origin.

mod build;
pub mod chain;
pub mod condensed;
pub mod dynamics;
pub mod modes;
pub mod presets;
pub mod section;
pub mod statics;

pub use chain::{Beam, BeamSpec, Joint, Segment};
pub use section::{Material, Piece, Section};

/// A beam that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BeamError {
    #[error("the grasp distance {0} m is not a positive length")]
    Length(f64),
    #[error("a beam needs at least one piece")]
    NoPieces,
    #[error("{0} pieces have no length; at most one may fill the rest of the grasp distance")]
    OpenPieces(usize),
    #[error("the pieces' lengths ({given} m) do not fit the grasp distance {length} m")]
    Lengths { given: f64, length: f64 },
    #[error(
        "piece {0}: every length, modulus, density and section size must be positive and finite"
    )]
    Piece(usize),
    #[error("a beam needs at least one segment")]
    NoSegments,
    #[error("damping ratio {0} is not a non-negative number")]
    DampingRatio(f64),
    #[error(
        "the pieces' sizes and moduli give stiffnesses or inertias beyond floating point (a clamped beam that is not positive definite)"
    )]
    Degenerate,
}
