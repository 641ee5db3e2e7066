//! The discretisation: `N` rigid segments of equal length `ℓ = L/N` along the beam axis `x`,
//! joined by `N + 1` elastic joints at the segment boundaries `x_j = j ℓ`. Joint 0 clamps
//! segment 0 to grasp 1 (`x = 0`), joint `N` segment `N − 1` to grasp 2 (`x = L`).
//!
//! Each joint is a 6-DOF spring whose compliance is that of the beam between the centres of the
//! two bodies it joins (a grasp counts as a body at its own point): per axis
//! `1/k = ∫ dx / R(x)` over that span, `R = [EA, κGA, κGA, GJ, EI_y, EI_z]` — the lumped
//! (Hencky-chain) model of a Timoshenko beam. Axial, torsion and shear compliances are then
//! exact; bending is a midpoint quadrature of the curvature, second order in `ℓ`
//! (`tests/beam_theory.rs` fits the order). The segments' masses and inertias are integrals of
//! the pieces over each segment; a segment's body sits at its centre of mass.
//!
//! Stiffness-proportional (structural) damping `D_j = β K_j`, `β = 2ζ/ω_1` with `ω_1` the first
//! clamped–clamped mode: ratio ζ at the held beam's first mode, more above it.

use nalgebra::{Vector3, Vector6};

use crate::BeamError;
use crate::section::{Piece, Rigidities};

/// What the user gives: the pieces from grasp 1 to grasp 2, the segment count, the damping.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamSpec {
    pub pieces: Vec<Piece>,
    /// N.
    pub segments: usize,
    /// ζ at the first clamped–clamped mode (0: undamped).
    pub damping_ratio: f64,
}

/// One rigid segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// kg.
    pub mass: f64,
    /// Principal inertia about the centre of mass in beam axes `[x, y, z]`, kg·m².
    pub inertia: Vector3<f64>,
    /// Centre of mass along the beam axis, m from grasp 1.
    pub com: f64,
}

/// One elastic joint, between body `j − 1` (grasp 1 for `j = 0`) and body `j` (grasp 2 for
/// `j = N`), at `x_j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// m from grasp 1.
    pub at: f64,
    /// Diagonal stiffness in beam axes `[x, y, z, rx, ry, rz]`, N/m and N·m/rad.
    pub stiffness: Vector6<f64>,
    /// Diagonal damping, the same axes.
    pub damping: Vector6<f64>,
}

/// The discretised beam, in its own axes (`x` from grasp 1 to grasp 2). Constant once built.
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    pub length: f64,
    pub segments: Vec<Segment>,
    pub joints: Vec<Joint>,
    /// β of `D = β K`, s.
    pub beta: f64,
    /// `[start, end)` of each piece along `x` and its constants.
    spans: Vec<(f64, f64, Rigidities)>,
}

impl Beam {
    /// The spec's segments and joints over the grasp distance `length`, without damping and
    /// unchecked ([`Beam::new`] finishes it).
    pub(crate) fn raw(spec: &BeamSpec, length: f64) -> Result<Self, BeamError> {
        let spans = lay_out(spec, length)?;
        let n = spec.segments;
        if n == 0 {
            return Err(BeamError::NoSegments);
        }
        if !(spec.damping_ratio >= 0.0 && spec.damping_ratio.is_finite()) {
            return Err(BeamError::DampingRatio(spec.damping_ratio));
        }
        let l = length / n as f64;
        let segments = (0..n)
            .map(|i| segment(&spans, i as f64 * l, (i + 1) as f64 * l))
            .collect::<Vec<_>>();
        let centre = |b: usize| -> f64 {
            match b {
                0 => 0.0,
                b if b == n + 1 => length,
                b => segments[b - 1].com,
            }
        };
        // Joint j joins body nodes j and j + 1 (node 0 = grasp 1, node N + 1 = grasp 2).
        let joints = (0..=n)
            .map(|j| {
                let compliance = integrate(&spans, centre(j), centre(j + 1), |r| {
                    r.stiffness.map(|k| 1.0 / k)
                });
                Joint {
                    at: j as f64 * l,
                    stiffness: Vector6::from(compliance.map(|c| 1.0 / c)),
                    damping: Vector6::zeros(),
                }
            })
            .collect();
        Ok(Self {
            length,
            segments,
            joints,
            beta: 0.0,
            spans,
        })
    }

    /// Total mass, kg.
    pub fn mass(&self) -> f64 {
        self.segments.iter().map(|s| s.mass).sum()
    }

    /// The cross-section at `x` (m from grasp 1).
    pub fn section_at(&self, x: f64) -> crate::Section {
        self.spans
            .iter()
            .find(|(a, b, _)| x >= *a && x < *b)
            .unwrap_or(self.spans.last().expect("a piece"))
            .2
            .section
    }

    /// Segment `i`'s extent along the beam, `[start, end)`, m from grasp 1.
    pub fn segment_span(&self, i: usize) -> (f64, f64) {
        let l = self.length / self.segments.len() as f64;
        (i as f64 * l, (i + 1) as f64 * l)
    }

    /// Along-axis position of body node `b` (0 = grasp 1, `1..=N` segments, `N + 1` = grasp 2).
    pub fn node_position(&self, b: usize) -> f64 {
        let n = self.segments.len();
        match b {
            0 => 0.0,
            b if b == n + 1 => self.length,
            b => self.segments[b - 1].com,
        }
    }
}

/// The pieces laid end to end over `length`; the one piece without a length fills the rest.
fn lay_out(spec: &BeamSpec, length: f64) -> Result<Vec<(f64, f64, Rigidities)>, BeamError> {
    if !(length > 0.0 && length.is_finite()) {
        return Err(BeamError::Length(length));
    }
    if spec.pieces.is_empty() {
        return Err(BeamError::NoPieces);
    }
    let open = spec.pieces.iter().filter(|p| p.length.is_none()).count();
    if open > 1 {
        return Err(BeamError::OpenPieces(open));
    }
    let given: f64 = spec.pieces.iter().filter_map(|p| p.length).sum();
    for (i, p) in spec.pieces.iter().enumerate() {
        let m = &p.material;
        let positive = |v: f64| v > 0.0 && v.is_finite();
        if !p.section.is_valid()
            || !positive(m.young)
            || !positive(m.shear)
            || !positive(m.density)
            || p.length.is_some_and(|l| !positive(l))
        {
            return Err(BeamError::Piece(i));
        }
    }
    let rest = length - given;
    if (open == 1 && rest <= 0.0) || (open == 0 && (rest.abs() > 1e-9 * length)) {
        return Err(BeamError::Lengths { given, length });
    }
    let mut at = 0.0;
    let mut spans = Vec::new();
    for p in &spec.pieces {
        let l = p.length.unwrap_or(rest);
        spans.push((at, at + l, p.rigidities()));
        at += l;
    }
    // The last piece ends exactly at the grasp.
    if let Some(last) = spans.last_mut() {
        last.1 = length;
    }
    Ok(spans)
}

/// `∫_a^b f(R(x)) dx` over the pieces, `f` per piece constant (component-wise).
fn integrate(
    spans: &[(f64, f64, Rigidities)],
    a: f64,
    b: f64,
    f: impl Fn(&Rigidities) -> [f64; 6],
) -> [f64; 6] {
    let mut sum = [0.0; 6];
    for (s, e, r) in spans {
        let len = (b.min(*e) - a.max(*s)).max(0.0);
        if len > 0.0 {
            for (acc, v) in sum.iter_mut().zip(f(r)) {
                *acc += v * len;
            }
        }
    }
    sum
}

/// The rigid segment `[a, b)`: mass, centre of mass, inertia about it (exact integrals over
/// the pieces it covers).
fn segment(spans: &[(f64, f64, Rigidities)], a: f64, b: f64) -> Segment {
    let parts: Vec<(f64, f64, &Rigidities)> = spans
        .iter()
        .filter_map(|(s, e, r)| {
            let (lo, hi) = (a.max(*s), b.min(*e));
            (hi > lo).then_some((lo, hi, r))
        })
        .collect();
    let mass: f64 = parts.iter().map(|(lo, hi, r)| r.mass * (hi - lo)).sum();
    let com = parts
        .iter()
        .map(|(lo, hi, r)| r.mass * (hi - lo) * 0.5 * (lo + hi))
        .sum::<f64>()
        / mass;
    let mut inertia = Vector3::zeros();
    for (lo, hi, r) in &parts {
        let len = hi - lo;
        // ∫ (x − x̄)² dx over [lo, hi].
        let second = ((hi - com).powi(3) - (lo - com).powi(3)) / 3.0;
        inertia += Vector3::new(
            r.rotary[0] * len,
            r.rotary[1] * len + r.mass * second,
            r.rotary[2] * len + r.mass * second,
        );
    }
    Segment { mass, inertia, com }
}
