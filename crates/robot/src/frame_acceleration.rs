//! Classical acceleration of a frame: `[p̈; ω̇] = J q̈ + J̇ q̇` in the base frame, with `q̈ = 0`
//! giving the velocity-product term `J̇ q̇` the closed-chain constraint needs.

use nalgebra::{Isometry3, Vector3};

use crate::spatial::{Motion, act_inv_motion};
use crate::{Model, Workspace};

/// Linear (origin of the frame) and angular acceleration of `frame` at `(q, q̇, q̈)`, base-frame
/// axes. Also leaves the body placements of `q` in the workspace.
pub fn frame_acceleration(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    frame: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    let (mut v, mut a) = (Motion::zero(), Motion::zero());
    let mut placement = Isometry3::identity();
    for (i, joint) in model.joints.iter().enumerate() {
        let local = joint.local_placement(q[i]);
        placement *= local;
        ws.body_placements[i] = placement;
        let s = crate::joint_motion_subspace(joint);
        let vj = s.scaled(qd[i]);
        let vi = act_inv_motion(&local, &v).add(&vj);
        a = act_inv_motion(&local, &a)
            .add(&s.scaled(qdd[i]))
            .add(&vi.cross_motion(&vj));
        v = vi;
        ws.v[i] = v;
        ws.a[i] = a;
    }
    let f = &model.frames[frame];
    let Some(b) = f.body else {
        return (Vector3::zeros(), Vector3::zeros());
    };
    let r = f.placement.translation.vector;
    let (vb, ab) = (ws.v[b], ws.a[b]);
    // Spatial to classical: a_point = a_lin + α × r + ω × (v_lin + ω × r), body axes.
    let v_point = vb.lin + vb.ang.cross(&r);
    let lin = ab.lin + ab.ang.cross(&r) + vb.ang.cross(&v_point);
    let rot = ws.body_placements[b].rotation;
    (rot * lin, rot * ab.ang)
}
