//! Forward kinematics of every body and frame.

use nalgebra::Isometry3;

use crate::{Model, Workspace};

/// World poses of all bodies and frames at configuration `q` (stored in the workspace).
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, q: &[f64]) {
    forward_kinematics_bodies(model, ws, q);
    frame_placements(model, ws);
}

/// World poses of the bodies only at `q` (`ws.body_placements`); a frame's pose on demand
/// with [`update_frame_placement`]. Pinocchio's `forwardKinematics` beside its
/// `framesForwardKinematics`.
pub fn forward_kinematics_bodies(model: &Model, ws: &mut Workspace, q: &[f64]) {
    debug_assert_eq!(q.len(), model.dof());
    let mut parent = Isometry3::identity();
    for (i, joint) in model.joints.iter().enumerate() {
        ws.local[i] = joint.local_placement(q[i]);
        parent *= ws.local[i];
        ws.body_placements[i] = parent;
    }
}

/// Updates `ws.frame_placements[frame]` from the body placements in `ws` and returns it.
#[inline]
pub fn update_frame_placement(model: &Model, ws: &mut Workspace, frame: usize) -> Isometry3<f64> {
    let f = &model.frames[frame];
    ws.frame_placements[frame] = match f.body {
        Some(b) => ws.body_placements[b] * f.placement,
        None => f.placement,
    };
    ws.frame_placements[frame]
}

/// Frame placements from the body placements in `ws`.
fn frame_placements(model: &Model, ws: &mut Workspace) {
    for k in 0..model.frames.len() {
        update_frame_placement(model, ws, k);
    }
}

/// World pose of one frame at `q` (runs [`forward_kinematics`]).
pub fn frame_placement(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    frame: usize,
) -> Isometry3<f64> {
    forward_kinematics(model, ws, q);
    ws.frame_placements[frame]
}
