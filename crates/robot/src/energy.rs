//! Kinetic and potential energy, and the manipulability measure.

use nalgebra::{Matrix6, Matrix6xX};

use crate::{Model, Workspace, crba, forward_kinematics};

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

/// Kinetic energy `½ q̇ᵀ M(q) q̇` (armature included), J.
pub fn kinetic_energy(model: &Model, ws: &mut Workspace, q: &[f64], qd: &[f64]) -> f64 {
    let m = crba(model, ws, q);
    let mut e = 0.0;
    for i in 0..qd.len() {
        for k in 0..qd.len() {
            e += qd[i] * m[(i, k)] * qd[k];
        }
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
