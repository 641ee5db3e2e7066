//! Small-deflection statics of the discretised beam: the assembled stiffness, the static
//! condensation onto the two grasps, and the grasps' reactions to the beam's own weight.
//!
//! Coordinates (beam axes): each body node (grasp 1, the segments, grasp 2; see
//! [`Beam::node_position`]) has `[u; θ]`, the displacement of its reference point (a grasp's
//! point, a segment's centre of mass) and a small rotation. A joint at `x_j` sees the relative
//! motion of the two bodies' points at `x_j`: `G_b [u_b; θ_b] − G_a [u_a; θ_a]`,
//! `G = [[I, −S(r)], [O, I]]`, `r = (x_j − x_node) e_x`.

use nalgebra::{DMatrix, Matrix6, SMatrix, Vector3, Vector6};

use crate::chain::Beam;

/// `G = [[I, −S(r)], [O, I]]`: the motion `[u + θ × r; θ]` (or twist `[v + ω × r; ω]`) of the
/// point `r` from a body's reference point. Here `r = (x_j − x_node) e_x` in beam axes; the
/// moving beam uses it in W ([`crate::dynamics`]).
pub(crate) fn point_map(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut g = Matrix6::identity();
    g.fixed_view_mut::<3, 3>(0, 3).copy_from(&-r.cross_matrix());
    g
}

/// [`point_map`] of a point `r` along the beam axis.
fn along(r: f64) -> Matrix6<f64> {
    point_map(&Vector3::new(r, 0.0, 0.0))
}

/// The stiffness of every joint in node coordinates (6 per node, `N + 2` nodes, grasps
/// included), the damping likewise when `damping` is true.
pub fn assembled(beam: &Beam, damping: bool) -> DMatrix<f64> {
    let nodes = beam.segments.len() + 2;
    let mut k = DMatrix::zeros(6 * nodes, 6 * nodes);
    for (j, joint) in beam.joints.iter().enumerate() {
        let kj = Matrix6::from_diagonal(if damping {
            &joint.damping
        } else {
            &joint.stiffness
        });
        let g = [
            -along(joint.at - beam.node_position(j)),
            along(joint.at - beam.node_position(j + 1)),
        ];
        for a in 0..2 {
            for b in 0..2 {
                let block = g[a].transpose() * kj * g[b];
                let mut view = k.fixed_view_mut::<6, 6>(6 * (j + a), 6 * (j + b));
                view += block;
            }
        }
    }
    k
}

/// The beam condensed onto its grasps (both clamped, the segments in equilibrium).
#[derive(Debug, Clone, PartialEq)]
pub struct Condensed {
    /// `K_c = K_bb − K_bi K_ii⁻¹ K_ib`, 12 × 12 on `[grasp 1; grasp 2]` (beam axes, moments
    /// about each grasp's point).
    pub stiffness: SMatrix<f64, 12, 12>,
    /// The wrenches the clamped grasps exert on the beam per unit gravity acceleration along
    /// each beam axis: `[h_1; h_2] = reactions · g` (`h = K_bi K_ii⁻¹ f_i`, `f_i` the segments'
    /// weights), N per m/s².
    pub reactions: SMatrix<f64, 12, 3>,
}

impl Condensed {
    /// The end-to-end stiffness: grasp 2's wrench against its displacement with grasp 1
    /// clamped, `[f; μ]` about grasp 2 — the stiffness of a 6-DOF spring between the grasps
    /// equal to the beam's statically.
    pub fn end_to_end(&self) -> Matrix6<f64> {
        self.stiffness.fixed_view::<6, 6>(6, 6).into_owned()
    }

    /// The wrenches `[h_1, h_2]` the clamped grasps exert on the beam under gravity `g` (beam
    /// axes, m/s²).
    pub fn weight_reactions(&self, g: &Vector3<f64>) -> [Vector6<f64>; 2] {
        let r = self.reactions * g;
        [
            r.fixed_rows::<6>(0).into_owned(),
            r.fixed_rows::<6>(6).into_owned(),
        ]
    }
}

/// Static condensation of the beam onto its two grasps.
pub fn condense(beam: &Beam) -> Condensed {
    let k = assembled(beam, false);
    let n = 6 * beam.segments.len();
    let total = n + 12;
    let interior = |m: &DMatrix<f64>, cols: &[usize]| -> DMatrix<f64> {
        DMatrix::from_fn(n, cols.len(), |r, c| m[(6 + r, cols[c])])
    };
    let boundary: Vec<usize> = (0..6).chain(total - 6..total).collect();
    let k_ii = k.view((6, 6), (n, n)).into_owned();
    let k_ib = interior(&k, &boundary);
    let k_bb = DMatrix::from_fn(12, 12, |r, c| k[(boundary[r], boundary[c])]);
    let chol = k_ii
        .cholesky()
        .expect("a clamped beam's stiffness is positive definite");
    let x = chol.solve(&k_ib);
    let kc = k_bb - k_ib.transpose() * x;
    // Weights of the segments per unit gravity along each axis.
    let mut f = DMatrix::zeros(n, 3);
    for (i, s) in beam.segments.iter().enumerate() {
        for a in 0..3 {
            f[(6 * i + a, a)] = s.mass;
        }
    }
    let u = chol.solve(&f);
    let reactions = k_ib.transpose() * u;
    Condensed {
        stiffness: SMatrix::from_fn(|r, c| kc[(r, c)]),
        reactions: SMatrix::from_fn(|r, c| reactions[(r, c)]),
    }
}

/// Grasp 2's displacement `[u; θ]` (beam axes) under the wrench `load` at grasp 2 (about its
/// point) with grasp 1 clamped: the cantilever's tip.
pub fn cantilever_tip(beam: &Beam, load: &Vector6<f64>) -> Vector6<f64> {
    let k = condense(beam).end_to_end();
    k.cholesky().expect("positive definite").solve(load)
}
