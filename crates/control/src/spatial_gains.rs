//! Gains of the spatial laws on the joints the thesis does not give (its experiments brake
//! them: the SMART-3 S' 1, 4, 6; a Panda's four off the plane): each matched to the thesis' gain
//! of the planar joint of its role by the inertia the joint sees at the start, so that it has
//! its planar counterpart's closed-loop frequency `√(K_p/M_jj)` and damping ratio
//! `K_d/(2√(K_p M_jj))`. The joints before the first planar joint (the base, like the
//! shoulder) get its gains, the others the last planar joint's (the wrist pitch's).
//!
//! Why not the role's gains as they are: the wrists' inertias are below joint 5's (at the cell's
//! start `M_44 / M_55 ≈ 0.76`, `M_66 / M_55 ≈ 0.12`), and with joint 5's gains on them the 2 ms
//! sampled loop is unstable (spectral radius 1.41 against 0.97 with these:
//! `crates/scenario/tests/spatial_regulation.rs`).
//!
//! The posture stiffness of the operational law on redundant arms ([`posture_gains`]) follows
//! the same idea: the stiffness that makes each joint's damping critical at its inertia.

use nalgebra::{SMatrix, SVector};

use crate::ControlError;
use crate::grasp::{Arms, BlockArms};
use crate::spatial::SpatialCell;

/// The joint-space mass matrix `M(q0)` (rotor inertia included) of arm `k` of `cell`.
fn mass_at<const N: usize, const K: usize>(
    cell: &SpatialCell<N, K>,
    q0: &Arms<N, K>,
    k: usize,
) -> SMatrix<f64, N, N> {
    let arm = &cell.arms[k];
    let mut ws = robot::Workspace::new(&arm.model);
    let m = robot::crba(&arm.model, &mut ws, q0[k].as_slice());
    SMatrix::from_fn(|r, c| m[(r, c)])
}

/// `(K_p, K_d)` per arm for the `N` joints of `cell` at `q0` (rad): each arm's planar gains
/// `kp[k]`, `kd[k]` (one per arm; joints 2, 3, 5; N·m/rad, N·m·s/rad) on the planar joints,
/// and on the others those of their role scaled by `M_jj(q0) / M_role(q0)` (joint-space
/// mass matrix, rotor inertia included). An error if an arm has no planar joints
/// ([`SpatialCell::planar_joints`]).
pub fn inertia_matched_gains<const N: usize, const K: usize>(
    cell: &SpatialCell<N, K>,
    q0: &Arms<N, K>,
    kp: &[[f64; 3]],
    kd: &[[f64; 3]],
) -> Result<(BlockArms<N, N, K>, BlockArms<N, N, K>), ControlError> {
    let roles = cell.planar_joints()?;
    let per_arm = |k: usize, gains: &[f64; 3]| {
        let maps = roles[k];
        let m = mass_at(cell, q0, k);
        let mut d = [0.0; N];
        for (p, &s) in maps.iter().enumerate() {
            d[s] = gains[p];
        }
        for s in (0..N).filter(|s| !maps.contains(s)) {
            // The joints before the first planar joint take its role (the shoulder's), the
            // others the last planar joint's (the wrist pitch's).
            let p = if s < maps[0] { 0 } else { 2 };
            d[s] = gains[p] * m[(s, s)] / m[(maps[p], maps[p])];
        }
        SMatrix::from_diagonal(&SVector::<f64, N>::from(d))
    };
    Ok((
        std::array::from_fn(|k| per_arm(k, &kp[k])),
        std::array::from_fn(|k| per_arm(k, &kd[k])),
    ))
}

/// The posture stiffness `K_n` of the operational law's null-space term on redundant arms:
/// per joint the stiffness at which the law's joint damping `K_d,jj` is critical at the joint's
/// inertia at `q0`, `K_n,jj = K_d,jj² / (4 M_jj(q0))` (damping ratio 1; a stated rule, not the
/// thesis', which has no redundant arm). `kd` diagonal, one per arm.
pub fn posture_gains<const N: usize, const K: usize>(
    cell: &SpatialCell<N, K>,
    q0: &Arms<N, K>,
    kd: &BlockArms<N, N, K>,
) -> BlockArms<N, N, K> {
    std::array::from_fn(|k| {
        let m = mass_at(cell, q0, k);
        SMatrix::from_fn(|r, c| {
            if r == c {
                kd[k][(r, r)].powi(2) / (4.0 * m[(r, r)])
            } else {
                0.0
            }
        })
    })
}
