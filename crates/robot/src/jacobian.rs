//! Geometric Jacobian of a frame, world-aligned, linear rows first (eq. (2.3): `v = J q̇` with
//! `v = [ṗ; ω]` in the base frame, `ṗ` the velocity of the frame origin).

use nalgebra::{Dim, Matrix, StorageMut, U6};

use crate::model::JointKind;
use crate::{Model, Workspace};

/// Writes the 6×n Jacobian of `frame` into `j` (6 × n or wider: columns beyond n are zeroed).
/// Uses the body placements of the last [`crate::forward_kinematics`] call and the frame's
/// placement: run it first with the same `q`.
pub fn frame_jacobian<C: Dim, S: StorageMut<f64, U6, C>>(
    model: &Model,
    ws: &Workspace,
    frame: usize,
    j: &mut Matrix<f64, U6, C, S>,
) {
    debug_assert!(j.ncols() >= model.dof());
    j.fill(0.0);
    let Some(body) = model.frames[frame].body else {
        return;
    };
    let p = ws.frame_placements[frame].translation.vector;
    for (k, joint) in model.joints.iter().enumerate().take(body + 1) {
        let m = &ws.body_placements[k];
        let z = m.rotation * joint.axis.into_inner();
        let (lin, ang) = match joint.kind {
            JointKind::Revolute => (z.cross(&(p - m.translation.vector)), z),
            JointKind::Prismatic => (z, nalgebra::Vector3::zeros()),
        };
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, k).copy_from(&ang);
    }
}
