//! Gains of the spatial laws on joints 1, 4, 6, which the thesis does not give (its experiments
//! brake them): each matched to the thesis' gain of the joint of the same role by the inertia
//! the joint sees at the start, so that it has its planar counterpart's closed-loop frequency
//! `√(K_p/M_jj)` and damping ratio `K_d/(2√(K_p M_jj))`. Joint 1 (the base, like the shoulder)
//! gets joint 2's, joints 4 and 6 (the wrist rolls) joint 5's (the wrist pitch).
//!
//! Why not the role's gains as they are: the wrists' inertias are below joint 5's (at the cell's
//! start `M_44 / M_55 ≈ 0.76`, `M_66 / M_55 ≈ 0.12`), and with joint 5's gains on them the 2 ms
//! sampled loop is unstable (spectral radius 1.41 against 0.97 with these:
//! `crates/scenario/tests/spatial_regulation.rs`).

use nalgebra::{Matrix6, SVector};

use crate::grasp::{BlockPair, Pair};
use crate::spatial::SpatialCell;

/// `(K_p, K_d)` per arm for the six joints of `cell` at `q0` (rad): each arm's planar gains
/// `kp[k]`, `kd[k]` (one per arm; joints 2, 3, 5; N·m/rad, N·m·s/rad) on the planar joints,
/// and on joints 1, 4, 6 those of their role scaled by `M_jj(q0) / M_role(q0)` (joint-space
/// mass matrix, rotor inertia included).
pub fn inertia_matched_gains(
    cell: &SpatialCell,
    q0: &Pair<6>,
    kp: &[[f64; 3]],
    kd: &[[f64; 3]],
) -> (BlockPair<6, 6>, BlockPair<6, 6>) {
    let per_arm = |k: usize, gains: &[f64; 3]| {
        let arm = &cell.arms[k];
        let maps = cell.planar_joints[k];
        let mut ws = robot::Workspace::new(&arm.model);
        let m = robot::crba(&arm.model, &mut ws, q0[k].as_slice()).clone();
        let mut d = [0.0; 6];
        for (p, &s) in maps.iter().enumerate() {
            d[s] = gains[p];
        }
        for s in (0..6).filter(|s| !maps.contains(s)) {
            // The base joint takes the shoulder's role (planar joint 2), the wrist rolls the
            // wrist pitch's (planar joint 5).
            let p = if s < maps[0] { 0 } else { 2 };
            d[s] = gains[p] * m[(s, s)] / m[(maps[p], maps[p])];
        }
        Matrix6::from_diagonal(&SVector::<f64, 6>::from(d))
    };
    (
        [per_arm(0, &kp[0]), per_arm(1, &kp[1])],
        [per_arm(0, &kd[0]), per_arm(1, &kd[1])],
    )
}
