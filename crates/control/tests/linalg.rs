//! The smallest eigenvalue of [`control::linalg::smallest_eigenvalue`] (what every law's
//! `σ_min` reads) against all the eigenvalues of the cyclic Jacobi method and of nalgebra, and
//! its determinant against the product of Jacobi's eigenvalues, on random symmetric positive semi-definite matrices
//! and on the structured ones of the laws: diagonal, multiple eigenvalues, singular, NaN.

use control::linalg::{
    sigma_min, smallest_eigenvalue, smallest_eigenvalue_and_determinant, symmetric_eigenvalues,
};
use nalgebra::{Matrix3, Matrix6, SMatrix};

/// A deterministic uniform sample in [−1, 1) (xorshift64*).
struct Sample(u64);

impl Sample {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        bits as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn matrix<const R: usize, const C: usize>(&mut self) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|_, _| self.next())
    }
}

/// `|λ − λ_min| ≤ 1e-14 · max λ` (backward stable: rounding of the largest entry), and the
/// determinant within `1e-13 · (max λ)^M` of the product of Jacobi's eigenvalues.
fn close<const M: usize>(a: &SMatrix<f64, M, M>) {
    let (got, det) = smallest_eigenvalue_and_determinant(a);
    let all = symmetric_eigenvalues(a);
    let scale = all.amax().max(f64::MIN_POSITIVE);
    let want = all.min().max(0.0);
    assert!(
        (got - want).abs() <= 1e-14 * scale,
        "λ_min {got:e}, Jacobi {want:e} (scale {scale:e}) of {a}"
    );
    let product = all.product();
    assert!(
        (det - product).abs() <= 1e-13 * scale.powi(M as i32),
        "det {det:e}, Π λ {product:e} (scale {scale:e}) of {a}"
    );
}

#[test]
fn random_jacobian_products_agree_with_jacobi_and_nalgebra() {
    let mut s = Sample(0x9e37_79b9_7f4a_7c15);
    for _ in 0..2000 {
        let j: Matrix6<f64> = s.matrix();
        close(&j.tr_mul(&j));
        let n: f64 = j.tr_mul(&j).symmetric_eigenvalues().min().max(0.0);
        assert!((smallest_eigenvalue(&j.tr_mul(&j)) - n).abs() <= 1e-14 * j.norm_squared());
        let r: SMatrix<f64, 6, 7> = s.matrix();
        close(&(r * r.transpose()));
        let p: Matrix3<f64> = s.matrix();
        close(&p.tr_mul(&p));
        // Graded: a Jacobian whose columns differ in scale by 10⁴ (metres against radians).
        let g = j * Matrix6::from_diagonal(&nalgebra::Vector6::new(1.0, 1e-2, 1.0, 1e-4, 1.0, 0.3));
        close(&g.tr_mul(&g));
    }
}

#[test]
fn structured_matrices() {
    // Diagonal (already tridiagonal: no reflection), identity (a six-fold eigenvalue),
    // block-diagonal, a double smallest eigenvalue, and singular ones.
    close(&Matrix6::<f64>::identity());
    assert_eq!(
        smallest_eigenvalue(&(Matrix6::<f64>::identity() * 2.5)),
        2.5
    );
    close(&Matrix6::from_diagonal(&nalgebra::Vector6::new(
        3.0, 0.2, 5.0, 0.2, 1.0, 7.0,
    )));
    let mut s = Sample(7);
    let q = s.matrix::<6, 6>().qr().q();
    let double = q
        * Matrix6::from_diagonal(&nalgebra::Vector6::new(0.1, 0.1, 1.0, 2.0, 3.0, 4.0))
        * q.transpose();
    close(&double);
    let mut rank5: Matrix6<f64> = s.matrix();
    rank5.set_column(4, &(rank5.column(1) * 2.0 - rank5.column(3)));
    assert!(sigma_min(&rank5) < 1e-7, "σ_min {:e}", sigma_min(&rank5));
    assert_eq!(smallest_eigenvalue(&Matrix6::<f64>::zeros()), 0.0);
    let mut block = Matrix6::<f64>::zeros();
    block
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::new(2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 1.0));
    block
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * 0.5));
    close(&block);
    let mut nan = Matrix6::<f64>::identity();
    nan[(3, 1)] = f64::NAN;
    assert!(smallest_eigenvalue(&nan).is_nan());
    assert!(sigma_min(&(Matrix6::<f64>::identity() * f64::NAN)).is_nan());
}
