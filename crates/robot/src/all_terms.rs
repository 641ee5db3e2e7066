//! Every term of the joint-space dynamics (2.50) at one state in one pass, Pinocchio's
//! `computeAllTerms`: the body poses of [`crate::forward_kinematics_bodies`] (frames on demand
//! with [`crate::update_frame_placement`]), `M(q)` of [`crate::crba`],
//! `b(q, q̇)` of [`crate::bias`] and the drift (velocity-product) accelerations of every body, so
//! that a plant step pays for the joint placements once instead of once per algorithm.
//!
//! Written in the base frame (Pinocchio's WORLD convention): the joints' motion subspaces and
//! the bodies' inertias are moved to the base once (the first half of [`crate::crba`]), then
//! velocities and drift accelerations add up from the base, `v_i = v_λ + S_i q̇_i`,
//! `a_i = a_λ + v_i × S_i q̇_i`, and forces from the tip, `f_λ += f_i`, with no transform between
//! body frames. Each term equals what its own algorithm computes at the same state, to
//! rounding (the single algorithms work in the body frames).

use nalgebra::Vector3;

use crate::spatial::Motion;
use crate::{Model, Workspace};

/// At `(q, q̇)` (`model.dof()` each): body placements (`ws.body_placements`), `M(q)` in `ws.mass_matrix`, `b(q, q̇) = C q̇ + g` in `ws.tau`, and
/// the body velocities and drift accelerations (those at `q̈ = 0`, gravity left out) for
/// [`frame_drift`].
pub fn all_terms(model: &Model, ws: &mut Workspace, q: &[f64], qd: &[f64]) {
    crate::forward_kinematics_bodies(model, ws, q);
    all_terms_at_placements(model, ws, qd);
}

/// [`all_terms`] on the joint and body placements already in `ws` (a
/// [`crate::forward_kinematics_bodies`] at the same `q`): the same numbers, without computing
/// the placements twice.
pub fn all_terms_at_placements(model: &Model, ws: &mut Workspace, qd: &[f64]) {
    debug_assert_eq!(qd.len(), model.dof());
    crate::crba::base_frame_bodies(model, ws);
    // Gravity enters as an upward acceleration of the base (Featherstone's trick): in the base
    // frame the same spatial vector for every body.
    let up = Motion {
        lin: -model.gravity,
        ang: Vector3::zeros(),
    };
    let (mut v, mut drift) = (Motion::zero(), Motion::zero());
    for (i, &qdi) in qd.iter().enumerate() {
        let vj = ws.s_world[i].scaled(qdi);
        v = v.add(&vj);
        // Ṡ_i = v_i × S_i for an axis fixed in body i.
        drift = drift.add(&v.cross_motion(&vj));
        ws.v_world[i] = v;
        ws.a_world[i] = drift;
        let inertia = &ws.inertia_world[i];
        let iv = inertia.times(&v);
        ws.f[i] = inertia.times(&drift.add(&up)).add(&v.cross_force(&iv));
    }
    for i in (0..model.dof()).rev() {
        let fi = ws.f[i];
        ws.tau[i] = ws.s_world[i].dot(&fi);
        if i > 0 {
            ws.f[i - 1] = ws.f[i - 1].add(&fi);
        }
    }
    crate::crba::composite_rigid_body(model, ws);
}

/// Drift acceleration `J̇ q̇` of `frame` (classical: `[p̈; ω̇]` of its origin at `q̈ = 0`),
/// base-frame axes, from the last [`all_terms`].
pub fn frame_drift(model: &Model, ws: &Workspace, frame: usize) -> (Vector3<f64>, Vector3<f64>) {
    let f = &model.frames[frame];
    let Some(b) = f.body else {
        return (Vector3::zeros(), Vector3::zeros());
    };
    let p = (ws.body_placements[b] * f.placement).translation.vector;
    let (v, a) = (ws.v_world[b], ws.a_world[b]);
    // Base-frame spatial to classical at p: ṗ = v + ω × p, p̈ = a + α × p + ω × ṗ.
    let v_point = v.lin + v.ang.cross(&p);
    (a.lin + a.ang.cross(&p) + v.ang.cross(&v_point), a.ang)
}
