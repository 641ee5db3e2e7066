//! The symmetric formulation of chapter 2 for `N ≥ 2` arms holding one object: the grasp
//! matrix `W = [W_1 … W_N]` (6×6N), its pseudo-inverse `W†`, a basis `V` (6N×6(N−1)) of its null
//! space and the left inverse `V†` that completes `W` to `U = [W; V†]`, `U⁻¹ = [W† V]` — the
//! generalisation of eqs. (2.9)–(2.15), which it is exactly for `N = 2`.
//!
//! With the stick transforms `W_i = [[I, O], [S(r_i), I]]` ([`stick_transform`], `r_i` from
//! `C` to end effector `i`, W):
//! * `W† = (1/N) [W_1⁻¹; …; W_N⁻¹]`: each arm an equal share of the external wrench, moved to
//!   its end effector (`W W† = I`; for `N = 2` Walker's `½ W_i⁻¹` of (2.14));
//! * `V`'s block column `k − 1` (`k = 2 … N`) is `−W_1⁻¹` in block row 1 and `W_k⁻¹` in block row
//!   `k` (`W V = O`; for `N = 2` the `V` of (2.15));
//! * `V†`'s block row `k − 1` is `(δ_jk − 1/N) W_j` in block column `j`: `V† V = I`,
//!   `V† W† = O`, and `W†W + V V† = I` (so `U⁻¹ U = I`).
//!
//! What the internal wrench means: its component `k − 1` is
//! `h_int,k = W_k h_k − h_ext / N`, the wrench end effector `k` exerts at `C` beyond its equal
//! share of the resultant — **arm `k`'s excess** ([`Grasps::excess`]; arm 1's is
//! `−Σ_k h_int,k`, the excesses of all arms sum to zero). For `N = 2` it is the thesis'
//! `h_int = ½ (W_2 h_2 − W_1 h_1)` (4.25), compression negative along the line from end
//! effector 1 to 2; for `N` arms a squeeze of arm `k` toward the others makes the force of
//! `h_int,k` point from `k` toward `C`. The 6(N − 1) components are ordered arm 2's six, then
//! arm 3's, …
//!
//! The maps act on stacked wrenches `[h_1, …, h_N]` without forming a matrix (no allocation);
//! the matrices themselves are built only by [`Grasps::grasp_matrix`] and its siblings (dynamic
//! sizes), for checks and printing.
//!
//! The compliant object ([`SpringNetwork`]) joins every pair of grasps with the thesis' spring;
//! [`DynSpringNetwork`] is the same network for an arm count known only at run time (a plant's
//! cell), on slices and allocation-free once built.
//!
//! The task variables ([`CooperativePoses`]) generalise (2.26)–(2.30): the absolute frame is
//! the mean of the end-effector poses — positions averaged, orientations by their geodesic
//! (Karcher) mean, the rotation `R_a` with `Σ_i log(R_aᵀ R_i) = 0`, which for two arms is the
//! midpoint `R_1 Rot(r²¹, ϑ_21/2)` of (2.27) — and each arm's relative pose is its pose in that
//! frame, `x_a⁻¹ x_i`. For `N = 2` the thesis' `p_r = p_2 − p_1`, `R_r¹ = R_1ᵀ R_2` follow
//! from the two relative poses ([`CooperativePoses::pair`]).

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6, UnitQuaternion, Vector3, Vector6};

use crate::held_object::{HeldObject, Spring};

use crate::virtual_stick::{stick_transform, stick_wrench};

/// The grasp of `N` arms: the vectors `r_i` from the object point `C` to each end-effector
/// origin (W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grasps<const N: usize> {
    /// `r_i`, from `C` to end effector `i` (W), arm by arm.
    pub r: [Vector3<f64>; N],
}

/// `W_i⁻¹ x = [f; μ − r_i × f]`: the wrench `x` at `C` moved to end effector `i` (the inverse
/// of [`stick_wrench`]).
fn to_end_effector(r: &Vector3<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let f = x.fixed_rows::<3>(0);
    let mu = x.fixed_rows::<3>(3) - r.cross(&f);
    Vector6::new(f[0], f[1], f[2], mu[0], mu[1], mu[2])
}

impl<const N: usize> Grasps<N> {
    /// The grasp of the vectors `r` (from `C` to each end effector, W).
    pub fn new(r: [Vector3<f64>; N]) -> Self {
        const { assert!(N >= 2, "a cooperative grasp has two arms or more") };
        Self { r }
    }

    /// The grasp of end effectors at `p` (W) about the object point `c`.
    pub fn from_positions(p: &[Vector3<f64>; N], c: &Vector3<f64>) -> Self {
        Self::new(std::array::from_fn(|i| p[i] - c))
    }

    /// `h_ext = W h = Σ W_i h_i`, eq. (2.9).
    pub fn external(&self, h: &[Vector6<f64>; N]) -> Vector6<f64> {
        (0..N).fold(Vector6::zeros(), |s, i| s + stick_wrench(&self.r[i], &h[i]))
    }

    /// Each arm's excess `W_i h_i − h_ext / N` (at `C`; they sum to zero). Entries 2 … N are
    /// the internal wrench `V† h`; entry 1 is minus their sum.
    pub fn excess(&self, h: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let share = self.external(h) / N as f64;
        std::array::from_fn(|i| stick_wrench(&self.r[i], &h[i]) - share)
    }

    /// `W† h_ext`: each arm's equal share of `h_ext`, at its end effector (2.14).
    pub fn share_external(&self, h_ext: &Vector6<f64>) -> [Vector6<f64>; N] {
        let share = h_ext / N as f64;
        std::array::from_fn(|i| to_end_effector(&self.r[i], &share))
    }

    /// `V h_int` for the internal wrench given as the excesses `e` of arms 2 … N (`e[0]` is not
    /// read: arm 1 takes `−Σ e_k`), eq. (2.15).
    pub fn spread_internal(&self, e: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let first = -(1..N).fold(Vector6::zeros(), |s, k| s + e[k]);
        std::array::from_fn(|i| {
            let at_c = if i == 0 { first } else { e[i] };
            to_end_effector(&self.r[i], &at_c)
        })
    }

    /// `h = W† h_ext + V h_int`, eq. (2.13), `h_int` as in [`Self::spread_internal`].
    pub fn compose(&self, h_ext: &Vector6<f64>, e: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let a = self.share_external(h_ext);
        let b = self.spread_internal(e);
        std::array::from_fn(|i| a[i] + b[i])
    }

    /// The kinetostatic filter `(W†W + α V V†) x` of (4.5) and (5.20): the external part of the
    /// end-effector wrenches `x` kept, their internal part scaled by α.
    pub fn filter(&self, alpha: f64, x: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let e = self.excess(x);
        self.compose(&self.external(x), &e.map(|e| e * alpha))
    }

    /// `W` (6×6N), eq. (2.9).
    pub fn grasp_matrix(&self) -> DMatrix<f64> {
        let mut w = DMatrix::zeros(6, 6 * N);
        for i in 0..N {
            w.view_mut((0, 6 * i), (6, 6))
                .copy_from(&stick_transform(&self.r[i]));
        }
        w
    }

    /// `W† = (1/N) [W_1⁻¹; …; W_N⁻¹]` (6N×6), eq. (2.14).
    pub fn grasp_matrix_pinv(&self) -> DMatrix<f64> {
        let mut w = DMatrix::zeros(6 * N, 6);
        for i in 0..N {
            w.view_mut((6 * i, 0), (6, 6))
                .copy_from(&(inverse_stick_transform(&self.r[i]) / N as f64));
        }
        w
    }

    /// `V` (6N×6(N−1)): block column `k − 1` is `−W_1⁻¹` in block row 1 and `W_k⁻¹` in block
    /// row `k`, eq. (2.15).
    pub fn internal_basis(&self) -> DMatrix<f64> {
        let mut v = DMatrix::zeros(6 * N, 6 * (N - 1));
        let first = -inverse_stick_transform(&self.r[0]);
        for k in 1..N {
            let c = 6 * (k - 1);
            v.view_mut((0, c), (6, 6)).copy_from(&first);
            v.view_mut((6 * k, c), (6, 6))
                .copy_from(&inverse_stick_transform(&self.r[k]));
        }
        v
    }

    /// `V†` (6(N−1)×6N): block row `k − 1`, block column `j` is `(δ_jk − 1/N) W_j`; for
    /// `N = 2` the `V† = [−½ W_1, ½ W_2]` of (2.15).
    pub fn internal_basis_left_inverse(&self) -> DMatrix<f64> {
        let mut v = DMatrix::zeros(6 * (N - 1), 6 * N);
        let share = 1.0 / N as f64;
        for k in 1..N {
            for j in 0..N {
                let a = if j == k { 1.0 - share } else { -share };
                v.view_mut((6 * (k - 1), 6 * j), (6, 6))
                    .copy_from(&(stick_transform(&self.r[j]) * a));
            }
        }
        v
    }

    /// The 6(N − 1) internal components `V† h` in one vector: arm 2's excess, then arm 3's, …
    pub fn internal(&self, h: &[Vector6<f64>; N]) -> DVector<f64> {
        let e = self.excess(h);
        DVector::from_iterator(6 * (N - 1), e[1..].iter().flat_map(|x| x.iter().copied()))
    }
}

/// `W_i⁻¹ = [[I, O], [−S(r_i), I]]`.
fn inverse_stick_transform(r: &Vector3<f64>) -> Matrix6<f64> {
    stick_transform(&-r)
}

/// Newton's iterations of the rotations' mean at most, and the step (rad) at which it stops.
const MEAN_ITERATIONS: usize = 50;
const MEAN_TOLERANCE: f64 = 1e-15;

/// The cooperative task variables of `N` arms: the absolute frame `x_a` and each end
/// effector's pose in it (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CooperativePoses<const N: usize> {
    /// `{p_a, R_a}` in W.
    pub absolute: Isometry3<f64>,
    /// `x_a⁻¹ x_i`, arm by arm.
    pub relative: [Isometry3<f64>; N],
}

impl<const N: usize> CooperativePoses<N> {
    /// The variables of the end-effector poses `x` (W). For two arms the absolute frame is the
    /// thesis' (2.26)–(2.27) exactly ([`crate::absolute_pose::absolute_pose`]); for more, the
    /// geodesic mean by Newton's iteration from `R_1`, which converges for rotations within π/2
    /// of one another (a grasp; farther apart the mean need not be unique).
    pub fn of(x: &[Isometry3<f64>; N]) -> Self {
        const { assert!(N >= 2, "a cooperative grasp has two arms or more") };
        let absolute = if N == 2 {
            crate::absolute_pose::absolute_pose(&x[0], &x[1])
        } else {
            let p_a = x
                .iter()
                .fold(Vector3::zeros(), |s, x| s + x.translation.vector)
                / N as f64;
            Isometry3::from_parts(p_a.into(), mean_rotation(x))
        };
        let to_a = absolute.inverse();
        Self {
            absolute,
            relative: std::array::from_fn(|i| to_a * x[i]),
        }
    }

    /// The end-effector poses (W): `x_i = x_a (x_a⁻¹ x_i)`.
    pub fn poses(&self) -> [Isometry3<f64>; N] {
        std::array::from_fn(|i| self.absolute * self.relative[i])
    }

    /// The thesis' relative variables of arms `i` and `j` (0-based): `p_r = p_j − p_i` (W) and
    /// `R_r = R_iᵀ R_j`, (2.28)–(2.29).
    pub fn pair(&self, i: usize, j: usize) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let (a, b) = (&self.relative[i], &self.relative[j]);
        (
            self.absolute.rotation * (b.translation.vector - a.translation.vector),
            a.rotation.inverse() * b.rotation,
        )
    }
}

/// The geodesic mean of the orientations of `x` ([`mean_orientation`]).
fn mean_rotation<const N: usize>(x: &[Isometry3<f64>; N]) -> UnitQuaternion<f64> {
    mean_orientation(&x.each_ref().map(|x| x.rotation))
}

/// The geodesic (Karcher) mean of the rotations `rotations`: `R` with `Σ log(Rᵀ R_i) = 0`, by
/// Newton's iteration `R ← R exp(mean_i log(Rᵀ R_i))` from `R_1`, which converges for rotations
/// within π/2 of one another (written here: no crate offers it on `nalgebra`'s quaternions).
pub fn mean_orientation<const N: usize>(
    rotations: &[UnitQuaternion<f64>; N],
) -> UnitQuaternion<f64> {
    let mut r = rotations[0];
    for _ in 0..MEAN_ITERATIONS {
        let step = rotations
            .iter()
            .fold(Vector3::zeros(), |s, x| s + (r.inverse() * x).scaled_axis())
            / N as f64;
        r *= UnitQuaternion::from_scaled_axis(step);
        if step.amax() <= MEAN_TOLERANCE {
            break;
        }
    }
    r
}

/// A compliant object held by `N` arms: the thesis' 6-DOF [`Spring`] between every pair of
/// grasps, each at rest in the start poses, all of the same stiffness and damping (a truss of
/// `N(N − 1)/2` springs; for `N = 2` the thesis' compliant object itself). Massless: the
/// wrenches the end effectors exert on it balance, `W h = 0`, pair by pair.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringNetwork<const N: usize> {
    /// `(i, j, spring from grasp i to grasp j)`, `i < j`.
    pub springs: Vec<(usize, usize, Spring)>,
}

impl<const N: usize> SpringNetwork<N> {
    /// The network at rest in the end-effector poses `rest` (W).
    pub fn new(stiffness: Matrix6<f64>, damping: Matrix6<f64>, rest: &[Isometry3<f64>; N]) -> Self {
        const { assert!(N >= 2, "a cooperative grasp has two arms or more") };
        Self {
            springs: pair_springs(stiffness, damping, rest),
        }
    }

    /// The wrenches the end effectors exert on the object (W, moments about each end-effector
    /// origin), from their poses `x` and twists `v` (W): the sum over the springs at each grasp.
    pub fn wrenches(&self, x: &[Isometry3<f64>; N], v: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let mut h = [Vector6::zeros(); N];
        pair_wrenches(&self.springs, x, v, &mut h);
        h
    }

    /// The elastic energy stored at the poses `x`, J: the springs'.
    pub fn energy(&self, x: &[Isometry3<f64>; N]) -> f64 {
        pair_energy(&self.springs, x)
    }
}

/// The [`SpringNetwork`] of a number of arms known at run time (a plant's cell), on slices:
/// the same springs, the same sums, and nothing allocated once built.
#[derive(Debug, Clone, PartialEq)]
pub struct DynSpringNetwork {
    arms: usize,
    /// `(i, j, spring from grasp i to grasp j)`, `i < j`.
    pub springs: Vec<(usize, usize, Spring)>,
}

impl DynSpringNetwork {
    /// The network at rest in the end-effector poses `rest` (W), one per arm; `None` for fewer
    /// than two arms (no pair to join).
    pub fn new(
        stiffness: Matrix6<f64>,
        damping: Matrix6<f64>,
        rest: &[Isometry3<f64>],
    ) -> Option<Self> {
        (rest.len() >= 2).then(|| Self {
            arms: rest.len(),
            springs: pair_springs(stiffness, damping, rest),
        })
    }

    /// The number of grasps it joins.
    pub fn arms(&self) -> usize {
        self.arms
    }

    /// Writes into `out` the wrenches the end effectors exert on the object (W, moments about
    /// each end-effector origin), from their poses `x` and twists `v` (W). Every slice has one
    /// entry per arm (panics otherwise).
    pub fn wrenches(&self, x: &[Isometry3<f64>], v: &[Vector6<f64>], out: &mut [Vector6<f64>]) {
        let n = self.arms;
        assert!(
            x.len() == n && v.len() == n && out.len() == n,
            "{n} arms: poses, twists and wrenches one per arm"
        );
        out.fill(Vector6::zeros());
        pair_wrenches(&self.springs, x, v, out);
    }

    /// The elastic energy stored at the poses `x` (one per arm), J.
    pub fn energy(&self, x: &[Isometry3<f64>]) -> f64 {
        assert_eq!(x.len(), self.arms, "one pose per arm");
        pair_energy(&self.springs, x)
    }
}

impl<const N: usize> From<SpringNetwork<N>> for DynSpringNetwork {
    fn from(net: SpringNetwork<N>) -> Self {
        Self {
            arms: N,
            springs: net.springs,
        }
    }
}

/// A spring between every pair `i < j` of the poses `rest`, in the order `(0, 1), (0, 2), …`.
fn pair_springs(
    stiffness: Matrix6<f64>,
    damping: Matrix6<f64>,
    rest: &[Isometry3<f64>],
) -> Vec<(usize, usize, Spring)> {
    let n = rest.len();
    (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .map(|(i, j)| (i, j, Spring::new(stiffness, damping, &rest[i], &rest[j])))
        .collect()
}

/// Adds each spring's wrenches to its two grasps' entries of `h`.
fn pair_wrenches(
    springs: &[(usize, usize, Spring)],
    x: &[Isometry3<f64>],
    v: &[Vector6<f64>],
    h: &mut [Vector6<f64>],
) {
    for (i, j, spring) in springs {
        let [a, b] = spring.wrenches(&x[*i], &x[*j], &v[*i], &v[*j]);
        h[*i] += a;
        h[*j] += b;
    }
}

fn pair_energy(springs: &[(usize, usize, Spring)], x: &[Isometry3<f64>]) -> f64 {
    (springs.iter())
        .map(|(i, j, spring)| spring.energy(&x[*i], &x[*j]))
        .sum()
}
