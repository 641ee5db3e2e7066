//! Small dense algorithms for any fixed size `M` (nalgebra's decompositions need type-level
//! bounds on `Const<M>` that would spread over every generic law): Gaussian elimination with
//! partial pivoting, the cyclic Jacobi eigenvalue method, and the smallest eigenvalue alone by
//! Householder's tridiagonal form and Newton's iteration (what `σ_min` needs every tick).
//! Allocation-free.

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

/// Smallest eigenvalue of a symmetric positive semi-definite matrix (only its lower triangle
/// is read), to rounding; `0` for one found indefinite to rounding, NaN for a NaN entry
/// ([`smallest_eigenvalue_and_determinant`]).
pub fn smallest_eigenvalue<const M: usize>(a: &SMatrix<f64, M, M>) -> f64 {
    smallest_eigenvalue_and_determinant(a).0
}

/// [`smallest_eigenvalue`] and the determinant (the product of all the eigenvalues) of a
/// symmetric positive semi-definite matrix, from one reduction.
///
/// Householder's reflections reduce `a` to a tridiagonal `T = Qᵀ a Q` (the same eigenvalues),
/// whose characteristic polynomial `p(x) = det(T − x I) = Π (λ_i − x)` and `p′` follow from the
/// three-term recurrence of its leading minors; `det a = p(0)`. Newton's iteration on `p` from
/// a lower bound of the eigenvalues (Gershgorin's, or 0) climbs monotonically to `λ_min`: left
/// of it `−p/p′ = 1/Σ 1/(λ_i − x) ≤ λ_min − x`, so it never passes it; it stops where rounding
/// does (`p` no longer positive, or no progress). A fraction of the cost of all the eigenvalues
/// by [`symmetric_eigenvalues`], whose smallest it gives to rounding.
pub fn smallest_eigenvalue_and_determinant<const M: usize>(a: &SMatrix<f64, M, M>) -> (f64, f64) {
    let (d, e) = tridiagonal(a);
    // p(x), p′(x) by the leading minors: p_k = (d_k − x) p_{k−1} − e_{k−1}² p_{k−2}.
    let poly = |x: f64| {
        let (mut p, mut p_prev) = (d[0] - x, 1.0);
        let (mut dp, mut dp_prev) = (-1.0, 0.0);
        for k in 1..M {
            let e2 = e[k - 1] * e[k - 1];
            let next = (d[k] - x) * p - e2 * p_prev;
            let next_dp = (d[k] - x) * dp - p - e2 * dp_prev;
            (p_prev, p, dp_prev, dp) = (p, next, dp, next_dp);
        }
        (p, dp)
    };
    if d.iter().chain(e.iter()).any(|v| v.is_nan()) {
        return (f64::NAN, f64::NAN);
    }
    // Gershgorin's lower bound of the eigenvalues of T (0 if below: a ≥ 0).
    let bound = (0..M)
        .map(|k| d[k] - e[k].abs() - if k > 0 { e[k - 1].abs() } else { 0.0 })
        .fold(f64::INFINITY, f64::min);
    let mut x = bound.max(0.0);
    let (mut p, mut dp) = poly(x);
    let determinant = if x == 0.0 { p } else { poly(0.0).0 };
    for _ in 0..NEWTON_ITERATIONS {
        // At λ_min to rounding (or a found indefinite: λ_min ≤ 0 < x = 0).
        if p.is_nan() || p <= 0.0 {
            break;
        }
        let next = x - p / dp;
        if next.is_nan() || next <= x {
            break;
        }
        x = next;
        (p, dp) = poly(x);
    }
    (x, determinant)
}

/// Newton's iterations of [`smallest_eigenvalue`] at most (a double eigenvalue halves the
/// distance per step: 53 steps to rounding).
const NEWTON_ITERATIONS: usize = 100;

/// The diagonal and sub-diagonal of `Qᵀ a Q`, tridiagonal, by Householder's reflections on the
/// lower triangle of the symmetric `a` (entry `M − 1` of the sub-diagonal is 0).
fn tridiagonal<const M: usize>(a: &SMatrix<f64, M, M>) -> (SVector<f64, M>, SVector<f64, M>) {
    let mut a = *a;
    let mut e = SVector::<f64, M>::zeros();
    for k in 0..M.saturating_sub(2) {
        // The reflection I − v vᵀ / h that maps a[k+1.., k] onto its first axis.
        let x0 = a[(k + 1, k)];
        let mut tail = 0.0;
        for i in k + 2..M {
            tail += a[(i, k)] * a[(i, k)];
        }
        if tail == 0.0 {
            e[k] = x0;
            continue;
        }
        let norm = (x0 * x0 + tail).sqrt();
        let alpha = if x0 > 0.0 { -norm } else { norm };
        e[k] = alpha;
        let h = x0 * x0 + tail - alpha * x0;
        let mut v = SVector::<f64, M>::zeros();
        v[k + 1] = x0 - alpha;
        for i in k + 2..M {
            v[i] = a[(i, k)];
        }
        // p = A v / h on the trailing block, w = p − (vᵀp / 2h) v, A ← A − v wᵀ − w vᵀ.
        let inv_h = 1.0 / h;
        let mut p = SVector::<f64, M>::zeros();
        for i in k + 1..M {
            let mut s = 0.0;
            for j in k + 1..M {
                let aij = if i >= j { a[(i, j)] } else { a[(j, i)] };
                s += aij * v[j];
            }
            p[i] = s * inv_h;
        }
        let mut vp = 0.0;
        for i in k + 1..M {
            vp += v[i] * p[i];
        }
        let half = vp * 0.5 * inv_h;
        for i in k + 1..M {
            p[i] -= half * v[i];
        }
        for j in k + 1..M {
            for i in j..M {
                a[(i, j)] -= v[i] * p[j] + p[i] * v[j];
            }
        }
    }
    if M >= 2 {
        e[M - 2] = a[(M - 1, M - 2)];
    }
    (SVector::from_fn(|i, _| a[(i, i)]), e)
}

/// Smallest singular value of a square matrix, `√λ_min(aᵀa)` ([`smallest_eigenvalue`]).
pub fn sigma_min<const M: usize>(a: &SMatrix<f64, M, M>) -> f64 {
    smallest_eigenvalue(&a.tr_mul(a)).sqrt()
}
