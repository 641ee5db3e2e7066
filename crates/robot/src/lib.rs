//! Kinematic and dynamic model of a serial arm (the two COMAU SMART-3 S of the thesis), on
//! nalgebra in f64.
//!
//! The [`Model`] holds constant data loaded from a URDF; a [`Workspace`] holds scratch buffers.
//! Each algorithm is a plain function in its own module, Pinocchio style:
//! [`forward_kinematics`], [`frame_jacobian`], [`all_terms`] (one pass: poses, `M`, `b`, `J̇q̇`), [`rnea`], [`gravity`], [`bias`], [`crba`],
//! [`aba`] (forward dynamics), [`coriolis_matrix`], [`frame_acceleration`], [`manipulability`]; [`lock_joints`] brakes joints into a sub-model and
//! [`planar::PlanarArm`] solves the planar 3R inverse kinematics. `spec` and `urdf_gen` turn
//! the TOML description of `models/` into URDF.

mod aba;
mod all_terms;
pub mod arm_file;
mod coriolis;
mod crba;
pub mod dh;
mod energy;
pub mod error;
mod forward_kinematics;
mod frame_acceleration;
pub mod inertia;
mod jacobian;
mod lock;
pub mod model;
pub mod planar;
pub mod plane;
mod rnea;
pub mod spatial;
pub mod spec;
mod urdf_gen;
mod urdf_load;
mod workspace;

pub use aba::aba;
pub use all_terms::{all_terms, all_terms_at_placements, frame_drift};
pub use arm_file::{ArmFile, LoadedModel, model_file};
pub use coriolis::coriolis_matrix;
pub use crba::crba;
pub use energy::{kinetic_energy, manipulability, potential_energy};
pub use error::{ModelError, RobotError};
pub use forward_kinematics::{
    forward_kinematics, forward_kinematics_bodies, frame_placement, update_frame_placement,
};
pub use frame_acceleration::frame_acceleration;
pub use jacobian::frame_jacobian;
pub use lock::lock_joints;
pub use model::{Frame, Friction, Joint, JointKind, Limits, Model};
pub use rnea::{bias, gravity, rnea};
pub use urdf_gen::generate_urdf;
pub use urdf_load::{Chain, DRAKE_NS, TESTBED_NS};
pub use workspace::Workspace;

/// Unit motion of a joint in its own frame (the motion subspace `S`).
#[inline]
pub(crate) fn joint_motion_subspace(joint: &Joint) -> spatial::Motion {
    let z = joint.axis.into_inner();
    match joint.kind {
        JointKind::Revolute => spatial::Motion {
            lin: nalgebra::Vector3::zeros(),
            ang: z,
        },
        JointKind::Prismatic => spatial::Motion {
            lin: z,
            ang: nalgebra::Vector3::zeros(),
        },
    }
}
