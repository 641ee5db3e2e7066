//! The kinetostatics the laws need, in a wrench space of dimension `M` (6 spatial, 3 planar),
//! arm by arm for `K ≥ 2` arms (two by default: the thesis' cell): the grasp matrix `W`, `W†`,
//! `V`, `V†` of eqs. (2.9), (2.13)–(2.15) and the task-space map `T` of (2.37).
//!
//! Every matrix is built from the stick transforms `W_i = [[I, O], [S(r_i), I]]`: with
//! `N_i = W_i − I` nilpotent (`N_i² = O`), `W_i⁻¹ = I − N_i`, and (digest §3)
//! `W†_i = ½ W_i⁻¹`, `V_1 = −W_1⁻¹`, `V_2 = W_2⁻¹`, `V† = [−½ W_1, ½ W_2]`.
//! Stacked KM-vectors are kept as arrays [`Arms`] `[x_1, …, x_K]` (a [`Pair`] for two), so no
//! product ever forms a KM×KM matrix. In the planar case a wrench is `[f_x, f_y, μ_z]` in the
//! planar frame and `S(r) f = r_x f_y − r_y f_x` (the normal component of `r × f`).
//!
//! For `K` arms (`cooperative::n_arms`, which derives them and builds the matrices):
//! `W† = (1/K) [W_i⁻¹]` (equal shares), and the internal wrench is held as **each arm's
//! excess** `e_i = W_i h_i − h_ext / K` at `C` ([`GraspMaps::excess`]; they sum to zero): its
//! 6(K − 1) components `V† h` are `e_2 … e_K`, arm 1's being minus their sum. For two arms
//! `e_2 = ½ (W_2 h_2 − W_1 h_1)`, the thesis' `h_int` (4.25), computed as the thesis writes it
//! (every `K = 2` map here is the two-arm arithmetic exactly).

use cooperative::Grasp;
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

/// A stacked quantity of `K` arms, `[x_1, …, x_K]` (the thesis' `x = [x_1; x_2]` for two).
pub type Arms<const M: usize, const K: usize> = [SVector<f64, M>; K];

/// A stacked quantity of the two arms, `[x_1, x_2]`.
pub type Pair<const M: usize> = Arms<M, 2>;

/// Per-arm matrices of `K` arms, `blockdiag(A_1, …, A_K)`.
pub type BlockArms<const R: usize, const C: usize, const K: usize> = [SMatrix<f64, R, C>; K];

/// A stacked pair of per-arm matrices, `blockdiag(A_1, A_2)`.
pub type BlockPair<const R: usize, const C: usize> = BlockArms<R, C, 2>;

/// The stick transforms `W_i` of `K` arms and their inverses: everything of eqs. (2.9)–(2.15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspMaps<const M: usize, const K: usize = 2> {
    /// `W_i`, moving the wrench of end effector `i` to the object point `C` (2.6).
    pub w: BlockArms<M, M, K>,
    /// `W_i⁻¹ = 2I − W_i`.
    pub w_inv: BlockArms<M, M, K>,
}

impl<const M: usize, const K: usize> GraspMaps<M, K> {
    fn from_w(w: BlockArms<M, M, K>) -> Self {
        const { assert!(K >= 2, "a cooperative grasp has two arms or more") };
        let two = SMatrix::<f64, M, M>::identity() * 2.0;
        Self {
            w,
            w_inv: w.map(|w| two - w),
        }
    }

    /// External wrench `h_ext = W h = Σ W_i h_i`, eq. (2.9).
    pub fn external(&self, h: &Arms<M, K>) -> SVector<f64, M> {
        let mut sum = self.w[0] * h[0];
        for i in 1..K {
            sum += self.w[i] * h[i];
        }
        sum
    }

    /// Each arm's excess `e_i = W_i h_i − h_ext / K` at `C` (module doc): entries 2 … K are the
    /// internal wrench `V† h`, entry 1 minus their sum. For two arms `e_2 = −e_1` is
    /// `h_int = ½ (W_2 h_2 − W_1 h_1)` of (4.25) (compression negative along the line from
    /// EE 1 to EE 2).
    pub fn excess(&self, h: &Arms<M, K>) -> Arms<M, K> {
        if K == 2 {
            let e = (self.w[1] * h[1] - self.w[0] * h[0]) * 0.5;
            return std::array::from_fn(|i| if i == 0 { -e } else { e });
        }
        let share = self.external(h) / K as f64;
        std::array::from_fn(|i| self.w[i] * h[i] - share)
    }

    /// `W† h_ext`: each arm's equal share of the external wrench at its end effector, eq. (2.14).
    pub fn share_external(&self, h_ext: &SVector<f64, M>) -> Arms<M, K> {
        std::array::from_fn(|i| self.w_inv[i] * h_ext / K as f64)
    }

    /// `V h_int` for the internal wrench given as the excesses `e` of arms 2 … K (`e[0]` is
    /// not read: arm 1 takes `−Σ e_k`): end-effector wrenches of a pure internal wrench, eq.
    /// (2.15).
    pub fn spread_excess(&self, e: &Arms<M, K>) -> Arms<M, K> {
        let mut others = e[1];
        for k in 2..K {
            others += e[k];
        }
        std::array::from_fn(|i| {
            if i == 0 {
                -(self.w_inv[0] * others)
            } else {
                self.w_inv[i] * e[i]
            }
        })
    }

    /// `h = W† h_ext + V h_int = Uᵀ h_o`, eq. (2.13), `h_int` as in [`Self::spread_excess`].
    pub fn compose_excess(&self, h_ext: &SVector<f64, M>, e: &Arms<M, K>) -> Arms<M, K> {
        let a = self.share_external(h_ext);
        let b = self.spread_excess(e);
        std::array::from_fn(|i| a[i] + b[i])
    }

    /// Kinetostatic filter `(W†W + α V V†) x`, the projector of eqs. (4.5) and (5.20): keeps
    /// the external part of the end-effector wrenches `x` and scales their internal part by α.
    pub fn filter(&self, alpha: f64, x: &Arms<M, K>) -> Arms<M, K> {
        self.compose_excess(&self.external(x), &self.excess(x).map(|e| e * alpha))
    }
}

/// The two-arm forms, with the internal wrench as the thesis' one vector `h_int`.
impl<const M: usize> GraspMaps<M> {
    /// Internal wrench `h_int = V† h = ½ (W_2 h_2 − W_1 h_1)`, eq. (4.25)
    /// (compression negative along the line from EE 1 to EE 2).
    pub fn internal(&self, h: &Pair<M>) -> SVector<f64, M> {
        self.excess(h)[1]
    }

    /// `V h_int`: end-effector wrenches producing a pure internal wrench, eq. (2.15).
    pub fn spread_internal(&self, h_int: &SVector<f64, M>) -> Pair<M> {
        self.spread_excess(&[-h_int, *h_int])
    }

    /// `h = W† h_ext + V h_int = Uᵀ h_o`, eq. (2.13).
    pub fn compose(&self, h_ext: &SVector<f64, M>, h_int: &SVector<f64, M>) -> Pair<M> {
        self.compose_excess(h_ext, &[-h_int, *h_int])
    }
}

impl GraspMaps<6> {
    /// Spatial maps from the grasp vectors `r_i` (from `C` to EE `i`, world frame).
    pub fn spatial(grasp: &Grasp) -> Self {
        Self::of_vectors(&[grasp.r1, grasp.r2])
    }
}

impl<const K: usize> GraspMaps<6, K> {
    /// Spatial maps of `K` arms from their grasp vectors `r_i` (from `C` to EE `i`, W).
    pub fn of_vectors(r: &[Vector3<f64>; K]) -> Self {
        Self::from_w(r.map(|r| cooperative::virtual_stick::stick_transform(&r)))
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

/// `Tᵀ h_t`: end-effector wrenches of a task-space wrench `h_t = [h_a; h_r,2; …; h_r,K]`
/// (the absolute one, then one per relative variable of arm `k` to arm 1, [`ee_to_task`]):
/// `h_1 = h_a / K − Σ_k h_r,k`, `h_k = h_a / K + h_r,k` — by the power `Σ h_iᵀ v_i = h_tᵀ v_t`;
/// for two arms `[½ h_a − h_r; ½ h_a + h_r]`, eq. (2.38).
pub fn task_to_ee<const M: usize, const K: usize>(h_t: &Arms<M, K>) -> Arms<M, K> {
    let share = h_t[0] / K as f64;
    let mut relative = h_t[1];
    for k in 2..K {
        relative += h_t[k];
    }
    std::array::from_fn(|i| {
        if i == 0 {
            share - relative
        } else {
            share + h_t[i]
        }
    })
}

/// `v_t = T v = [(1/K) Σ v_i; v_2 − v_1; …; v_K − v_1]`: the absolute velocity and each arm's
/// relative to arm 1; for two arms `[½ (v_1 + v_2); v_2 − v_1]`, eq. (2.37).
pub fn ee_to_task<const M: usize, const K: usize>(v: &Arms<M, K>) -> Arms<M, K> {
    let mut sum = v[0];
    for i in 1..K {
        sum += v[i];
    }
    std::array::from_fn(|i| if i == 0 { sum / K as f64 } else { v[i] - v[0] })
}

/// `T⁻¹ v_t = [v_a − ½ v_r; v_a + ½ v_r]` (⚠ digest §4: (2.43) drops the minus).
pub fn task_to_ee_twist<const M: usize>(v_t: &Pair<M>) -> Pair<M> {
    [v_t[0] - v_t[1] * 0.5, v_t[0] + v_t[1] * 0.5]
}
