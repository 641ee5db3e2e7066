//! Small dense algorithms for any fixed size `M` (nalgebra's decompositions need type-level
//! bounds on `Const<M>` that would spread over every generic law): Gaussian elimination with
//! partial pivoting and the cyclic Jacobi eigenvalue method. Allocation-free.

use nalgebra::{SMatrix, SVector};

/// Solves `a x = b`; `None` if a pivot vanishes (singular to working precision).
pub fn solve<const M: usize>(
    a: &SMatrix<f64, M, M>,
    b: &SVector<f64, M>,
) -> Option<SVector<f64, M>> {
    let mut a = *a;
    let mut x = *b;
    let scale = a.abs().max();
    for c in 0..M {
        let (mut p, mut best) = (c, a[(c, c)].abs());
        for r in c + 1..M {
            if a[(r, c)].abs() > best {
                (p, best) = (r, a[(r, c)].abs());
            }
        }
        if best.is_nan() || best <= scale * 1e-15 {
            return None;
        }
        if p != c {
            a.swap_rows(c, p);
            x.swap_rows(c, p);
        }
        for r in c + 1..M {
            let f = a[(r, c)] / a[(c, c)];
            for k in c..M {
                a[(r, k)] -= f * a[(c, k)];
            }
            x[r] -= f * x[c];
        }
    }
    for c in (0..M).rev() {
        let mut s = x[c];
        for k in c + 1..M {
            s -= a[(c, k)] * x[k];
        }
        x[c] = s / a[(c, c)];
    }
    Some(x)
}

/// Eigenvalues of a symmetric matrix (cyclic Jacobi; only the symmetric part is used).
pub fn symmetric_eigenvalues<const M: usize>(a: &SMatrix<f64, M, M>) -> SVector<f64, M> {
    let mut a = (a + a.transpose()) * 0.5;
    for _sweep in 0..50 {
        let mut off = 0.0;
        for p in 0..M {
            for q in p + 1..M {
                off += a[(p, q)] * a[(p, q)];
            }
        }
        if off <= 1e-30 * a.norm_squared().max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..M {
            for q in p + 1..M {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..M {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..M {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
            }
        }
    }
    SVector::from_fn(|i, _| a[(i, i)])
}

/// Smallest singular value of a square matrix, `√λ_min(aᵀa)`.
pub fn sigma_min<const M: usize>(a: &SMatrix<f64, M, M>) -> f64 {
    symmetric_eigenvalues(&a.tr_mul(a)).min().max(0.0).sqrt()
}
