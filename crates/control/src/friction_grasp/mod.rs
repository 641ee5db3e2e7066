//! Friction grasps (issue 29): `K` arms hold the object by pressing flat pads on it, so the
//! internal force can be too **low** — the object slips — as well as too high. Pure math: the
//! cone check, the predictor and the internal-force set points from the friction cones.
//!
//! # Conventions (those of [`crate::grasp`] and `cooperative::n_arms`)
//! * `h_k = [f; μ]` is the wrench end effector `k` exerts **on the object** (W, moment about
//!   its origin `p_k`); the object's load `h_ext = Σ W_k h_k` (2.9) at `C` is what the arms
//!   supply in sum, `[m (a_C − g); Γα + ω × Γω]` (2.52) (`cooperative::object_dynamics`).
//! * The internal wrench is each arm's excess `e_k = W_k h_k − h_ext / K` at `C`
//!   ([`crate::GraspMaps::excess`]); `h = W† h_ext + V h_int` (2.13) is
//!   [`crate::GraspMaps::compose_excess`]. For two arms `e_2 = h_int` of (4.25), compression
//!   negative.
//! * One flat pad per arm ([`PadContact`]); its force is the force part of its arm's `h_k`, its
//!   normal `n` points from the pad into the object, and Coulomb's cone bounds it:
//!   `f_n = f·n > 0`, `‖f − f_n n‖ ≤ μ f_n`. The patch's moment is transmitted, not bounded.
//!
//! # Map
//! * [`FrictionGrasp`]: the pads and the grasp maps; [`FrictionGrasp::check`]: the cone check
//!   of given wrenches ([`ConeCheck`]).
//! * [`FrictionGrasp::squeeze_range`]: the scales of a squeeze direction that hold, in closed
//!   form (`ray`); [`FrictionGrasp::predict`]: the regulator's steady squeeze against the
//!   cones, with its minimum squeeze ([`FrictionPrediction`]).
//! * [`FrictionGrasp::parallel_squeeze`]: the closed form of two parallel pads,
//!   `f_n,min = max_k ‖t_k‖/μ − σ_k·n_k` (`parallel`), with its set point.
//! * [`FrictionGrasp::cone_set_point`]: the set point of general pads, a second-order-cone
//!   program (`socp`), keeping the margin of [`SetPointSpec`].

mod cone_check;
mod contact;
mod error;
mod parallel;
mod predictor;
mod ray;
mod socp;
mod spec;

pub use cone_check::{ConeCheck, PadCone};
pub use contact::{FrictionGrasp, PadContact};
pub use error::FrictionGraspError;
pub use parallel::ParallelSqueeze;
pub use predictor::FrictionPrediction;
pub use ray::SqueezeRange;
pub use socp::{ConeSetPoint, SOLVER_TOLERANCE};
pub use spec::SetPointSpec;
