//! The two smallest singular values of a 6×n Jacobian: exactly (eigenvalues of `J Jᵀ`), and
//! on line by a recursive estimator in the spirit of Chiaverini (1993).
//!
//! The estimator keeps unit estimates `û_m`, `û_{m−1}` of the output singular vectors of the
//! two smallest singular values and, every period, refines them by one step of inverse
//! (subspace) iteration with the matrix `J Jᵀ + λ² I` that damped least squares factorises
//! anyway, Gram–Schmidt on `û_{m−1}`, and Rayleigh quotients `σ̂² = ûᵀ J Jᵀ û`. Since `J`
//! changes little in 2 ms, one step per period tracks the smallest pair. (Chiaverini's paper is
//! not at hand here: this reconstructs its idea — recursive, reusing the DLS factorisation —
//! not its exact formulas.)

use nalgebra::{Matrix6, Vector6};

/// Exact two smallest singular values `[σ_m, σ_{m−1}]` from `J Jᵀ` (6×6, no allocation).
pub fn two_smallest_exact(jjt: &Matrix6<f64>) -> [f64; 2] {
    let e = jjt.symmetric_eigenvalues();
    let (mut a, mut b) = (f64::INFINITY, f64::INFINITY);
    for &x in e.iter() {
        if x < a {
            b = a;
            a = x;
        } else if x < b {
            b = x;
        }
    }
    [a.max(0.0).sqrt(), b.max(0.0).sqrt()]
}

/// Recursive estimate of the two smallest singular values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularValueEstimator {
    /// `[û_m, û_{m−1}]`.
    pub u: [Vector6<f64>; 2],
    /// `[σ̂_m, σ̂_{m−1}]`.
    pub sigma: [f64; 2],
}

/// Shift added to `λ²` so the inverse iteration never factorises a singular matrix.
const SHIFT_FLOOR: f64 = 1e-10;

impl SingularValueEstimator {
    /// Starts from the exact decomposition of `J Jᵀ` (done once, at construction).
    pub fn new(jjt: &Matrix6<f64>) -> Self {
        let eig = jjt.symmetric_eigen();
        let mut idx = [0, 1, 2, 3, 4, 5];
        idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let u = [
            eig.eigenvectors.column(idx[0]).into_owned(),
            eig.eigenvectors.column(idx[1]).into_owned(),
        ];
        let sigma = [
            eig.eigenvalues[idx[0]].max(0.0).sqrt(),
            eig.eigenvalues[idx[1]].max(0.0).sqrt(),
        ];
        Self { u, sigma }
    }

    /// One update with the current `J Jᵀ` and damping `λ²`; returns `[σ̂_m, σ̂_{m−1}]`.
    pub fn update(&mut self, jjt: &Matrix6<f64>, lambda2: f64) -> [f64; 2] {
        let a = jjt + Matrix6::identity() * (lambda2 + SHIFT_FLOOR);
        let Some(chol) = a.cholesky() else {
            return self.sigma;
        };
        let mut w0 = chol.solve(&self.u[0]);
        if let Some(n) = w0.try_normalize_mut(1e-300) {
            let _ = n;
        }
        let mut w1 = chol.solve(&self.u[1]);
        w1 -= w0 * w0.dot(&w1);
        if w1.try_normalize_mut(1e-300).is_none() {
            w1 = self.u[1];
        }
        self.u = [w0, w1];
        let s0 = w0.dot(&(jjt * w0)).max(0.0).sqrt();
        let s1 = w1.dot(&(jjt * w1)).max(0.0).sqrt();
        self.sigma = if s0 <= s1 { [s0, s1] } else { [s1, s0] };
        if s0 > s1 {
            self.u.swap(0, 1);
        }
        self.sigma
    }
}
