//! Recursive Newton–Euler inverse dynamics: `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)` (the left side of
//! eq. (2.50) without friction), with the reflected motor inertia in `M`.

use nalgebra::DVector;

use crate::spatial::{Force, Motion, act_force, act_inv_motion, inertia_times};
use crate::{Model, Workspace};

/// Joint torques that produce accelerations `qdd` at `(q, qd)`, stored in `ws.tau`.
pub fn rnea<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> &'w DVector<f64> {
    debug_assert!(q.len() == model.dof() && qd.len() == model.dof() && qdd.len() == model.dof());
    // Gravity enters as an upward acceleration of the base (Featherstone's trick).
    let mut v_parent = Motion::zero();
    let mut a_parent = Motion {
        lin: -model.gravity,
        ang: nalgebra::Vector3::zeros(),
    };
    for (i, joint) in model.joints.iter().enumerate() {
        let local = joint.local_placement(q[i]);
        ws.local[i] = local;
        let s = crate::joint_motion_subspace(joint);
        let vj = s.scaled(qd[i]);
        let v = act_inv_motion(&local, &v_parent).add(&vj);
        let a = act_inv_motion(&local, &a_parent)
            .add(&s.scaled(qdd[i]))
            .add(&v.cross_motion(&vj));
        let iv = inertia_times(&joint.body, &v);
        ws.f[i] = inertia_times(&joint.body, &a).add(&v.cross_force(&iv));
        ws.v[i] = v;
        ws.a[i] = a;
        v_parent = v;
        a_parent = a;
    }
    backward_pass(model, ws, qdd);
    &ws.tau
}

/// Gravity torques `g(q)` (eq. (2.50)), stored in `ws.tau`.
pub fn gravity<'w>(model: &Model, ws: &'w mut Workspace, q: &[f64]) -> &'w DVector<f64> {
    let mut a_parent = Motion {
        lin: -model.gravity,
        ang: nalgebra::Vector3::zeros(),
    };
    for (i, joint) in model.joints.iter().enumerate() {
        let local = joint.local_placement(q[i]);
        ws.local[i] = local;
        let a = act_inv_motion(&local, &a_parent);
        ws.f[i] = inertia_times(&joint.body, &a);
        a_parent = a;
    }
    backward_pass(model, ws, &[]);
    &ws.tau
}

/// Bias torques `b(q, q̇) = C(q, q̇) q̇ + g(q)`, stored in `ws.tau`.
pub fn bias<'w>(model: &Model, ws: &'w mut Workspace, q: &[f64], qd: &[f64]) -> &'w DVector<f64> {
    let mut v_parent = Motion::zero();
    let mut a_parent = Motion {
        lin: -model.gravity,
        ang: nalgebra::Vector3::zeros(),
    };
    for (i, joint) in model.joints.iter().enumerate() {
        let local = joint.local_placement(q[i]);
        ws.local[i] = local;
        let vj = crate::joint_motion_subspace(joint).scaled(qd[i]);
        let v = act_inv_motion(&local, &v_parent).add(&vj);
        let a = act_inv_motion(&local, &a_parent).add(&v.cross_motion(&vj));
        let iv = inertia_times(&joint.body, &v);
        ws.f[i] = inertia_times(&joint.body, &a).add(&v.cross_force(&iv));
        v_parent = v;
        a_parent = a;
    }
    backward_pass(model, ws, &[]);
    &ws.tau
}

/// Projects body forces on the joint axes and passes them to the parents; `qdd` (empty for no
/// acceleration) adds the armature term.
fn backward_pass(model: &Model, ws: &mut Workspace, qdd: &[f64]) {
    for i in (0..model.dof()).rev() {
        let joint = &model.joints[i];
        let fi: Force = ws.f[i];
        let armature = qdd.get(i).map_or(0.0, |a| joint.armature * a);
        ws.tau[i] = crate::joint_motion_subspace(joint).dot(&fi) + armature;
        if i > 0 {
            let up = act_force(&ws.local[i], &fi);
            ws.f[i - 1] = ws.f[i - 1].add(&up);
        }
    }
}
