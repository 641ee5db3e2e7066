//! Kinetostatics of two cooperating arms holding a common object: chapter 2 of
//! F. Caccavale's PhD thesis (Naples, 1997), with the corrections of
//! `docs/thesis-digest.md` (marked ⚠ there; they override the printed thesis).
//!
//! Pure math on fixed-size `nalgebra` `f64` types; no function allocates (but the matrix
//! forms of [`n_arms`], of sizes known at run time). Each
//! concept of the thesis is a small module of plain functions, and each function
//! cites the equation it implements.
//!
//! # Conventions (stated once, used everywhere)
//!
//! * Every vector is expressed in the **common base frame**, except relative quantities
//!   whose name ends in `1` (`p_r1`, `q_r1`, `omega_r1`, `r_int1`): the superscript 1 of
//!   the thesis, "expressed in the end-effector frame `T_1` of arm 1". Elsewhere `1` and
//!   `2` index the arms (`x1`, `r1`, `omega2`).
//! * 6-vectors are `[linear; angular]`: twists `v = [ṗ; ω]`, wrenches `h = [f; μ]`.
//!   12-vectors stack arm 1 over arm 2: `v = [v1; v2]`, `h = [h1; h2]`.
//! * `h_i` is the wrench that end-effector `i` exerts **on the object**, with the moment
//!   taken about the origin of the end-effector frame `T_i`.
//! * `S(a)` is the skew matrix with `S(a) b = a × b` ([`skew`]).
//! * `r_i` points **from the object point `C` to the origin of `T_i`**; the virtual
//!   stick of arm `i` is `−r_i`, rigidly attached to end-effector `i`, and its tip lies
//!   on `C` while the object is undeformed (see [`Grasp`]). "Kinematics at the virtual
//!   sticks" means `r_i = 0`.
//! * Object-space quantities `h_o = [h_ext; h_int]`, `v_o = [v_ext; v_int]`; task-space
//!   quantities `h_t = [h_a; h_r]`, `v_t = [v_a; v_r]`.
//! * Internal force `f_int = ½ (f_s,2 − f_s,1) = ½ (f_2 − f_1)`: with end-effector 2 on
//!   the `+x` side of end-effector 1, squeezing the object gives `f_int,x < 0`:
//!   **compression is negative**, tension positive.
//! * Unit quaternions are `{η, ε}`, `η = cos(ϑ/2)`, `ε = r sin(ϑ/2)`; `nalgebra`'s
//!   `UnitQuaternion` stores them as `w = η`, `(i, j, k) = ε`.
//! * Poses are `Isometry3<f64>`: the pose of a frame in the base frame
//!   (`translation = p`, `rotation = R`).

#![warn(missing_docs)]

pub mod absolute_pose;
pub mod closed_chain;
pub mod grasp_matrix;
pub mod held_object;
pub mod internal_wrench;
pub mod kinetostatics;
pub mod n_arms;
pub mod object_dynamics;
pub mod orientation_error;
pub mod planar;
pub mod quaternion;
pub mod relative_pose;
pub mod symmetric_pose;
pub mod task_space;
pub mod virtual_stick;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

pub use virtual_stick::Grasp;

/// A stacked twist or wrench of both arms, `[x1; x2]`.
pub type Vector12 = SVector<f64, 12>;
/// A 12×12 matrix acting on stacked twists or wrenches (`U`, `T`, `Φ`, …).
pub type Matrix12 = SMatrix<f64, 12, 12>;
/// A 6×12 matrix such as the grasp matrix `W` or `V†`.
pub type Matrix6x12 = SMatrix<f64, 6, 12>;
/// A 12×6 matrix such as `W†` or `V`.
pub type Matrix12x6 = SMatrix<f64, 12, 6>;

/// Skew-symmetric matrix `S(a)`, with `S(a) b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    a.cross_matrix()
}
