//! Undamped modes of the discretised beam: `K φ = ω² M φ` on the segments' coordinates
//! ([`crate::statics`]), `M = blockdiag(m I, diag I_c)` per segment (beam axes are principal).
//! Free–free: the two grasp joints removed; clamped–clamped: the grasps fixed.

use nalgebra::{DMatrix, DVector, Vector6};

use crate::chain::Beam;
use crate::statics::assembled;

/// How the beam's ends are held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    FreeFree,
    ClampedClamped,
}

/// Which way a mode moves the beam, by where its kinetic energy sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// Along `x`.
    Axial,
    /// About `x`.
    Torsion,
    /// Deflection along `z` (rotation about `y`): bending in the `x–z` plane, `EI_y`.
    BendingXz,
    /// Deflection along `y`: bending in the `x–y` plane, `EI_z`.
    BendingXy,
    /// A rigid-body mode (free–free, `ω ≈ 0`).
    Rigid,
}

/// One mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// rad/s.
    pub omega: f64,
    pub kind: ModeKind,
    /// Mass-normalised shape (`φᵀ M φ = 1`), 6 per segment.
    pub shape: DVector<f64>,
}

/// Every mode, lowest first.
pub fn modes(beam: &Beam, boundary: Boundary) -> Vec<Mode> {
    let n = beam.segments.len();
    // Free ends: the two grasp joints without stiffness; either way the segments' block.
    let mut held = beam.clone();
    if boundary == Boundary::FreeFree {
        held.joints[0].stiffness = Vector6::zeros();
        held.joints[n].stiffness = Vector6::zeros();
    }
    let k = assembled(&held, false)
        .view((6, 6), (6 * n, 6 * n))
        .into_owned();
    let m: DVector<f64> = DVector::from_iterator(
        6 * n,
        beam.segments.iter().flat_map(|s| {
            [
                s.mass,
                s.mass,
                s.mass,
                s.inertia.x,
                s.inertia.y,
                s.inertia.z,
            ]
        }),
    );
    let w = m.map(|v| 1.0 / v.sqrt());
    let a = DMatrix::from_fn(6 * n, 6 * n, |r, c| w[r] * k[(r, c)] * w[c]);
    let eig = a.symmetric_eigen();
    let mut out: Vec<Mode> = (0..6 * n)
        .map(|i| {
            let shape = eig.eigenvectors.column(i).component_mul(&w);
            let omega = eig.eigenvalues[i].max(0.0).sqrt();
            let kind = classify(&shape, &m, omega, &eig.eigenvalues);
            Mode { omega, kind, shape }
        })
        .collect();
    out.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    out
}

fn classify(shape: &DVector<f64>, m: &DVector<f64>, omega: f64, all: &DVector<f64>) -> ModeKind {
    let top = all.max().max(0.0).sqrt();
    if omega < 1e-6 * top {
        return ModeKind::Rigid;
    }
    // Kinetic energy per coordinate: axial u_x, torsion θ_x, x–z bending (u_z, θ_y), x–y
    // bending (u_y, θ_z).
    let mut e = [0.0; 4];
    for (i, v) in shape.iter().enumerate() {
        let k = m[i] * v * v;
        let slot = match i % 6 {
            0 => 0,
            3 => 1,
            2 | 4 => 2,
            _ => 3,
        };
        e[slot] += k;
    }
    let best = (0..4).max_by(|&a, &b| e[a].total_cmp(&e[b])).expect("four");
    [
        ModeKind::Axial,
        ModeKind::Torsion,
        ModeKind::BendingXz,
        ModeKind::BendingXy,
    ][best]
}

/// The lowest `count` modes of one kind (rad/s).
pub fn frequencies(beam: &Beam, boundary: Boundary, kind: ModeKind, count: usize) -> Vec<f64> {
    modes(beam, boundary)
        .into_iter()
        .filter(|m| m.kind == kind)
        .take(count)
        .map(|m| m.omega)
        .collect()
}
