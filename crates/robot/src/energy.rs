//! Kinetic and potential energy, and the manipulability measure.

use nalgebra::{Matrix6, Matrix6xX};

use crate::spatial::{Motion, act_inv_motion, inertia_times};
use crate::{Model, Workspace, forward_kinematics};

/// Potential energy of the moving bodies, `−Σ m_i gᵀ c_i` (zero at the base origin), J.
pub fn potential_energy(model: &Model, ws: &mut Workspace, q: &[f64]) -> f64 {
    forward_kinematics(model, ws, q);
    model
        .joints
        .iter()
        .zip(&ws.body_placements)
        .map(|(j, m)| {
            -j.body.mass
                * model
                    .gravity
                    .dot(&m.transform_point(&j.body.com.into()).coords)
        })
        .sum()
}

/// Kinetic energy `½ q̇ᵀ M(q) q̇` (armature included), J, in O(n): the bodies' energies
/// `½ v_iᵀ I_i v_i` from the velocity recursion, plus the rotors' `½ J_a q̇²`, without forming `M`.
pub fn kinetic_energy(model: &Model, ws: &mut Workspace, q: &[f64], qd: &[f64]) -> f64 {
    let mut v = Motion::zero();
    let mut e = 0.0;
    for (i, joint) in model.joints.iter().enumerate() {
        let local = joint.local_placement(q[i]);
        ws.local[i] = local;
        v = act_inv_motion(&local, &v).add(&crate::joint_motion_subspace(joint).scaled(qd[i]));
        e += v.dot(&inertia_times(&joint.body, &v)) + joint.armature * qd[i] * qd[i];
    }
    0.5 * e
}

/// Manipulability `√det(J_r J_rᵀ)` of the selected rows `rows` of a 6×n Jacobian (all six for the
/// full measure, `[0, 1, 2]` for the position part, a planar triple for a planar arm).
pub fn manipulability(j: &Matrix6xX<f64>, rows: &[usize]) -> f64 {
    // The Gram matrix of the chosen rows sits in the top-left block of an identity, so the
    // determinant of the 6×6 equals that of the block, with no allocation.
    let mut gram = Matrix6::identity();
    for (a, &ra) in rows.iter().enumerate() {
        for (b, &rb) in rows.iter().enumerate() {
            gram[(a, b)] = j.row(ra).dot(&j.row(rb));
        }
    }
    gram.determinant().max(0.0).sqrt()
}
