//! Small dense kernels on the active leading block of fixed-capacity buffers: the Cholesky
//! factorisation and its triangular solves, for the arms' `M` (n ≤ 7) and the closure's Schur
//! complement (rank r ≤ 6). Written by hand because nalgebra's decompositions own a matrix of
//! one size: on the heap for dynamic sizes (an allocation per factorisation), or the padded
//! fixed size, which for the planar cell's 3-joint arms and 3 closure rows does several times
//! the work (measured with callgrind: the planar rigid step took 32 k instructions padded to
//! 7 × 7, 25 k on the active blocks). Generic over the storage: the N-arm closure's Schur
//! complement (6(N − 1) rows) is a dynamic matrix allocated once, at construction.

use nalgebra::{Dim, Matrix, Storage, StorageMut};

/// In-place Cholesky `A = L Lᵀ` of the leading `n × n` block: `L` overwrites the lower
/// triangle (the strict upper triangle is left as it was). False when the block is not
/// positive definite (NaN included).
#[inline]
pub fn cholesky<D: Dim, S: StorageMut<f64, D, D>>(a: &mut Matrix<f64, D, D, S>, n: usize) -> bool {
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    true
}

/// `b ← L⁻¹ b` on the first `n` entries, `L` from [`cholesky`].
#[inline]
pub fn forward<D: Dim, S: Storage<f64, D, D>>(l: &Matrix<f64, D, D, S>, n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// `b ← L⁻ᵀ b` on the first `n` entries.
#[inline]
pub fn backward<D: Dim, S: Storage<f64, D, D>>(l: &Matrix<f64, D, D, S>, n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// `b ← A⁻¹ b = L⁻ᵀ L⁻¹ b`.
#[inline]
pub fn solve<D: Dim, S: Storage<f64, D, D>>(l: &Matrix<f64, D, D, S>, n: usize, b: &mut [f64]) {
    forward(l, n, b);
    backward(l, n, b);
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix6, Vector6};

    use super::*;

    /// Against nalgebra's Cholesky on the leading block of a padded SPD matrix.
    #[test]
    fn factor_and_solves_match_nalgebra_on_the_active_block() {
        let g = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 / 5.0 - 1.0);
        for n in 1..=6 {
            let spd = g.view((0, 0), (n, n)) * g.view((0, 0), (n, n)).transpose()
                + nalgebra::DMatrix::identity(n, n) * 0.5;
            let mut a = Matrix6::from_element(f64::NAN);
            a.view_mut((0, 0), (n, n)).copy_from(&spd);
            assert!(cholesky(&mut a, n));
            let want = spd.clone().cholesky().unwrap();
            let b = Vector6::from_fn(|i, _| i as f64 - 2.5);
            let mut x = b;
            solve(&a, n, x.as_mut_slice());
            let x_want = want.solve(&b.rows(0, n).into_owned());
            assert!((x.rows(0, n) - &x_want).amax() < 1e-12, "n = {n}");
            let mut y = b;
            forward(&a, n, y.as_mut_slice());
            let l = want.l();
            assert!(
                (l * y.rows(0, n) - b.rows(0, n)).amax() < 1e-12,
                "n = {n}: L y = b"
            );
            assert_eq!(
                x.rows(n, 6 - n),
                b.rows(n, 6 - n),
                "n = {n}: entries beyond n untouched"
            );
        }
        let mut not_pd = Matrix6::identity();
        not_pd[(2, 2)] = -1.0;
        assert!(!cholesky(&mut not_pd, 3));
        let mut nan = Matrix6::identity();
        nan[(1, 1)] = f64::NAN;
        assert!(!cholesky(&mut nan, 2));
    }
}
