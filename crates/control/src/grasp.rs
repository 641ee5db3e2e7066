//! The kinetostatics the laws need, in a wrench space of dimension `M` (6 spatial, 3 planar),
//! arm by arm: the grasp matrix `W`, `W†`, `V`, `V†` of eqs. (2.9), (2.13)–(2.15) and the
//! task-space map `T` of (2.37).
//!
//! Every matrix is built from the stick transforms `W_i = [[I, O], [S(r_i), I]]`: with
//! `N_i = W_i − I` nilpotent (`N_i² = O`), `W_i⁻¹ = I − N_i`, and (digest §3)
//! `W†_i = ½ W_i⁻¹`, `V_1 = −W_1⁻¹`, `V_2 = W_2⁻¹`, `V† = [−½ W_1, ½ W_2]`.
//! Stacked 2M-vectors are kept as [`Pair`]s `[x_1, x_2]`, so no product ever forms a 2M×2M
//! matrix. In the planar case a wrench is `[f_x, f_y, μ_z]` in the planar frame and
//! `S(r) f = r_x f_y − r_y f_x` (the normal component of `r × f`).

use cooperative::Grasp;
use nalgebra::{SMatrix, SVector, Vector2};

/// A stacked quantity of the two arms, `[x_1, x_2]` (the thesis' `x = [x_1; x_2]`).
pub type Pair<const M: usize> = [SVector<f64, M>; 2];

/// A stacked pair of per-arm matrices, `blockdiag(A_1, A_2)`.
pub type BlockPair<const R: usize, const C: usize> = [SMatrix<f64, R, C>; 2];

/// The stick transforms `W_1`, `W_2` and their inverses: everything of eqs. (2.9)–(2.15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspMaps<const M: usize> {
    /// `W_i`, moving the wrench of end effector `i` to the object point `C` (2.6).
    pub w: BlockPair<M, M>,
    /// `W_i⁻¹ = 2I − W_i`.
    pub w_inv: BlockPair<M, M>,
}

impl<const M: usize> GraspMaps<M> {
    fn from_w(w: BlockPair<M, M>) -> Self {
        let two = SMatrix::<f64, M, M>::identity() * 2.0;
        Self {
            w,
            w_inv: [two - w[0], two - w[1]],
        }
    }

    /// External wrench `h_ext = W h = W_1 h_1 + W_2 h_2`, eq. (2.9).
    pub fn external(&self, h: &Pair<M>) -> SVector<f64, M> {
        self.w[0] * h[0] + self.w[1] * h[1]
    }

    /// Internal wrench `h_int = V† h = ½ (W_2 h_2 − W_1 h_1)`, eq. (4.25)
    /// (compression negative along the line from EE 1 to EE 2).
    pub fn internal(&self, h: &Pair<M>) -> SVector<f64, M> {
        (self.w[1] * h[1] - self.w[0] * h[0]) * 0.5
    }

    /// `W† h_ext`: the share of each arm in the external wrench, eq. (2.14).
    pub fn share_external(&self, h_ext: &SVector<f64, M>) -> Pair<M> {
        [self.w_inv[0] * h_ext * 0.5, self.w_inv[1] * h_ext * 0.5]
    }

    /// `V h_int`: end-effector wrenches producing a pure internal wrench, eq. (2.15).
    pub fn spread_internal(&self, h_int: &SVector<f64, M>) -> Pair<M> {
        [-(self.w_inv[0] * h_int), self.w_inv[1] * h_int]
    }

    /// `h = W† h_ext + V h_int = Uᵀ h_o`, eq. (2.13).
    pub fn compose(&self, h_ext: &SVector<f64, M>, h_int: &SVector<f64, M>) -> Pair<M> {
        let a = self.share_external(h_ext);
        let b = self.spread_internal(h_int);
        [a[0] + b[0], a[1] + b[1]]
    }

    /// Kinetostatic filter `(W†W + α V V†) x`, the projector of eqs. (4.5) and (5.20): keeps
    /// the external part of the end-effector wrenches `x` and scales their internal part by α.
    pub fn filter(&self, alpha: f64, x: &Pair<M>) -> Pair<M> {
        self.compose(&self.external(x), &(self.internal(x) * alpha))
    }
}

impl GraspMaps<6> {
    /// Spatial maps from the grasp vectors `r_i` (from `C` to EE `i`, world frame).
    pub fn spatial(grasp: &Grasp) -> Self {
        Self::from_w([
            cooperative::virtual_stick::stick_transform(&grasp.r1),
            cooperative::virtual_stick::stick_transform(&grasp.r2),
        ])
    }
}

impl GraspMaps<3> {
    /// Planar maps from the planar grasp vectors `r_i` (planar frame): the restriction of
    /// the spatial maps to in-plane forces and normal moments (an invariant subspace when the
    /// `r_i` lie in the plane).
    pub fn planar(r1: &Vector2<f64>, r2: &Vector2<f64>) -> Self {
        let w = |r: &Vector2<f64>| {
            SMatrix::<f64, 3, 3>::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -r.y, r.x, 1.0)
        };
        Self::from_w([w(r1), w(r2)])
    }
}

/// `Tᵀ h_t = [½ h_a − h_r; ½ h_a + h_r]`: end-effector wrenches of a task-space wrench
/// `h_t = [h_a; h_r]`, eq. (2.38).
pub fn task_to_ee<const M: usize>(h_t: &Pair<M>) -> Pair<M> {
    [h_t[0] * 0.5 - h_t[1], h_t[0] * 0.5 + h_t[1]]
}

/// `v_t = T v = [½ (v_1 + v_2); v_2 − v_1]`, eq. (2.37).
pub fn ee_to_task<const M: usize>(v: &Pair<M>) -> Pair<M> {
    [(v[0] + v[1]) * 0.5, v[1] - v[0]]
}

/// `T⁻¹ v_t = [v_a − ½ v_r; v_a + ½ v_r]` (⚠ digest §4: (2.43) drops the minus).
pub fn task_to_ee_twist<const M: usize>(v_t: &Pair<M>) -> Pair<M> {
    [v_t[0] - v_t[1] * 0.5, v_t[0] + v_t[1] * 0.5]
}
