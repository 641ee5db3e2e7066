//! Coriolis/centrifugal matrix `C(q, q̇)` of eq. (2.50), in the factorisation that makes
//! `Ṁ − 2C` skew-symmetric.
//!
//! With world-frame spatial quantities, body `i` has Jacobian `J_i` (columns `S_k`, `k ≤ i`),
//! `J̇_i` (columns `v_k × S_k`) and inertia `I_i` with `İ_i = v_i ×* I_i − I_i v_i ×`. Then
//! `C = Σ_i J_iᵀ (I_i J̇_i + v_i ×* I_i J_i)` gives `C q̇ = b − g` and
//! `Ṁ − 2C = Σ_i [J̇_iᵀ I_i J_i − J_iᵀ I_i J̇_i] + J_iᵀ [(v_i×)ᵀ I_i − I_i (v_i×)] J_i`, skew.

use nalgebra::{DMatrix, Isometry3};

use crate::spatial::{Motion, act_motion, inertia_times};
use crate::{Model, Workspace};

/// Coriolis matrix at `(q, q̇)`, stored in `ws.coriolis`.
pub fn coriolis_matrix<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
) -> &'w DMatrix<f64> {
    let n = model.dof();
    let mut placement = Isometry3::identity();
    let mut v = Motion::zero();
    for (k, joint) in model.joints.iter().enumerate() {
        placement *= joint.local_placement(q[k]);
        ws.body_placements[k] = placement;
        ws.s_world[k] = act_motion(&placement, &crate::joint_motion_subspace(joint));
        v = v.add(&ws.s_world[k].scaled(qd[k]));
        ws.v_world[k] = v;
    }
    ws.coriolis.fill(0.0);
    for i in 0..n {
        let inertia = model.joints[i].body.transformed(&ws.body_placements[i]);
        let vi = ws.v_world[i];
        for k in 0..=i {
            let sk = ws.s_world[k];
            let col = inertia_times(&inertia, &ws.v_world[k].cross_motion(&sk))
                .add(&vi.cross_force(&inertia_times(&inertia, &sk)));
            for j in 0..=i {
                ws.coriolis[(j, k)] += ws.s_world[j].dot(&col);
            }
        }
    }
    &ws.coriolis
}
