//! Controllers of the two-arm cell (F. Caccavale's thesis, ch. 3–5) and the steady-state
//! predictor the regression tests compare the plant against. No physics engine here.
//!
//! # Conventions (stated once)
//! * 6-vectors `[linear; angular]`; planar 3-vectors `[x, y, ϑ]` (twists) or `[f_x, f_y, μ_z]`
//!   (wrenches) in the planar frame of [`planar`] (`x = +y_W`, `y = +z_W`, normal `+x_W`).
//! * Jacobians are world-aligned, linear rows first; `h_i` is the wrench end effector `i`
//!   exerts **on the object**, moment about the EE origin; `r_i` goes from the object point `C`
//!   to EE `i`; `h_int = V† h = ½ (h_s,2 − h_s,1)`: **compression negative**.
//! * Arm statics (2.50): `τ_i − g_i − J_iᵀ h_i = 0`; object statics (2.52): `W h = g_e`,
//!   `g_e = [−m_e g; 0]` (the arms hold the weight up).
//! * Two-arm quantities are [`Pair`]s `[arm 1, arm 2]`; gains of the regulation laws are per-arm
//!   blocks (decentralised), `K_p,t = blockdiag(K_p,a, K_p,r)` in the task space.
//! * Orientation errors use the textbook quaternion sign (⚠ digest §8): planar `sin(ϑ̃/2)`.
//!
//! # Map
//! * [`Controller`] / [`Telemetry`]: the 2 ms interface.
//! * [`kinetostatic_filtering`]: (4.1), (4.5), (4.17), (4.24), (4.26).
//! * [`task_space_filtering`]: (5.10), (5.20), (5.38), (5.39), (5.46).
//! * [`planar`], [`planar_regulator`]: the planar cell and the regulators of §6.4, around one
//!   [`PlanarScheme`] trait; [`master_slave`], [`leader_follower`]: the classic schemes of §1.
//! * [`spatial`], [`spatial_regulator`], [`spatial_steady_state`]: the same laws of dimension 6
//!   on the whole arms (the 7-axis slide braked), with on-line inverse kinematics, quaternion
//!   errors and their predictor (compliant object).
//! * [`redundancy`]: (4.5) and (5.20) for arms of more than six joints (the dynamically
//!   consistent inverse, the posture term); the whole-arm modules take the joint count `N`.
//! * [`steady_state`], [`closed_forms`]: the predictor and (4.8)…(5.50).
//! * [`friction_grasp`]: friction grasps — the cone check, their predictor and the internal-force
//!   set points from the friction cones.
//! * [`clik`], [`damped_least_squares`], [`singular_values`], [`manipulability_gradient`],
//!   kinematic control of ch. 3 (spatial, 13 DOF); the C3G axis loops are the plant's
//!   (`sim::drives`).

// Loops over the two arms index several parallel arrays at once: clearer than zipped iterators.
#![allow(clippy::needless_range_loop)]

pub mod clik;
pub mod closed_forms;
pub mod controller;
pub mod damped_least_squares;
pub mod error;
pub mod friction_grasp;
pub mod gains;
pub mod grasp;
pub mod kinetostatic_filtering;
pub mod leader_follower;
pub mod linalg;
pub mod load_distribution;
pub mod manipulability_gradient;
pub mod master_slave;
pub mod planar;
pub mod planar_regulator;
pub mod redundancy;
pub mod regulation;
pub mod singular_values;
pub mod spatial;
pub mod spatial_gains;
pub mod spatial_regulator;
pub mod spatial_steady_state;
pub mod steady_state;
pub mod task_space_filtering;
pub mod trajectory_tracking;

pub use controller::{Controller, Telemetry, TelemetrySpace, write_torque};
pub use error::{ControlError, two_arms};
pub use gains::ThesisGains;
pub use grasp::{GraspMaps, Pair};
pub use kinetostatic_filtering::KinetostaticFiltering;
pub use leader_follower::LeaderFollower;
pub use load_distribution::{Distribution, LoadDistribution};
pub use master_slave::MasterSlave;
pub use planar::{PlanarCell, PlanarGrasp};
pub use planar_regulator::{
    ArmAnswer, Needs, PlanarLaw, PlanarRegulator, PlanarScheme, SchemeInputs,
};
pub use regulation::{InternalForceLoop, RegulationInputs};
pub use spatial::SpatialCell;
pub use spatial_regulator::{SpatialLaw, SpatialRegulator};
pub use steady_state::{PlanarObject, SteadyState, predict_planar};
pub use task_space_filtering::{Damping, TaskSpaceFiltering};
pub use trajectory_tracking::{Feedback, TrackingSpace, TrajectoryTracking};
