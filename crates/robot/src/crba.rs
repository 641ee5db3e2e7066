//! Composite-rigid-body algorithm: the joint-space mass matrix `M(q)` of eq. (2.50), with the
//! reflected motor inertia on its diagonal.
//!
//! Written in the base frame, as Pinocchio does: each body's spatial inertia is moved to the
//! base once, the composite inertias of the subtrees add up from the tip, and
//! `M_ij = S_jᵀ (I_i^c S_i)` with the joints' motion subspaces `S` in the base frame, so no
//! force is carried joint by joint (O(n) transforms and O(n²) dot products).

use nalgebra::DMatrix;

use crate::spatial::{BaseInertia, act_motion};
use crate::{Model, Workspace};

/// Mass matrix at `q`, stored (both triangles) in `ws.mass_matrix`; also leaves the body
/// placements of `q` in `ws`.
pub fn crba<'w>(model: &Model, ws: &'w mut Workspace, q: &[f64]) -> &'w DMatrix<f64> {
    crate::forward_kinematics_bodies(model, ws, q);
    base_frame_bodies(model, ws);
    composite_rigid_body(model, ws);
    &ws.mass_matrix
}

/// The joints' motion subspaces and the bodies' inertias in the base frame, from the body
/// placements in `ws` (the first half of the algorithm, shared with [`crate::all_terms`]).
pub(crate) fn base_frame_bodies(model: &Model, ws: &mut Workspace) {
    for (i, joint) in model.joints.iter().enumerate() {
        let m = &ws.body_placements[i];
        ws.s_world[i] = act_motion(m, &crate::joint_motion_subspace(joint));
        ws.inertia_world[i] = BaseInertia::of(&joint.body, m);
    }
}

/// The algorithm proper on the bodies of [`base_frame_bodies`].
pub(crate) fn composite_rigid_body(model: &Model, ws: &mut Workspace) {
    let n = model.dof();
    let mut composite = BaseInertia::zero();
    for i in (0..n).rev() {
        composite.add(&ws.inertia_world[i]);
        let f = composite.times(&ws.s_world[i]);
        // Column i above the diagonal (contiguous), mirrored below at the end.
        let column = &mut ws.mass_matrix.as_mut_slice()[i * n..i * n + i + 1];
        for (m, s) in column.iter_mut().zip(&ws.s_world) {
            *m = s.dot(&f);
        }
        column[i] += model.joints[i].armature;
    }
    ws.mass_matrix.fill_lower_triangle_with_upper_triangle();
}
