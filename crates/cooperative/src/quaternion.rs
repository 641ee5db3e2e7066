//! Unit quaternions, thesis §5.1, eqs. (5.1)–(5.3): Shepperd's conversion, the sign
//! convention used for half rotations, and the propagation rule.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Which of the four Shepperd branches a conversion takes: the one whose squared
/// component (`η²`, `ε_x²`, `ε_y²`, `ε_z²`) is the largest, so the division is by a
/// component of magnitude at least ½.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShepperdBranch {
    /// `η²` largest (rotations up to about 2π/3 from the identity).
    Scalar,
    /// `ε_x²` largest.
    X,
    /// `ε_y²` largest.
    Y,
    /// `ε_z²` largest.
    Z,
}

/// The branch Shepperd's algorithm takes for `r`, see [`shepperd`].
///
/// Compares `4η² = 1 + tr R` and `4ε_k² = 1 + 2R_kk − tr R` in the order `η, x, y, z`; on a
/// tie the first one wins, so the choice is deterministic.
pub fn shepperd_branch(r: &Matrix3<f64>) -> ShepperdBranch {
    let t = r.trace();
    let candidates = [
        (ShepperdBranch::Scalar, 1.0 + t),
        (ShepperdBranch::X, 1.0 + 2.0 * r[(0, 0)] - t),
        (ShepperdBranch::Y, 1.0 + 2.0 * r[(1, 1)] - t),
        (ShepperdBranch::Z, 1.0 + 2.0 * r[(2, 2)] - t),
    ];
    let mut best = candidates[0];
    for c in &candidates[1..] {
        if c.1 > best.1 {
            best = *c;
        }
    }
    best.0
}

/// Unit quaternion of a rotation matrix by Shepperd's algorithm (Shepperd, 1978), as
/// the thesis prescribes (§5.1).
///
/// The largest of `η², ε_x², ε_y², ε_z²` is taken from the diagonal and made positive;
/// the other three come from sums and differences of off-diagonal entries divided by
/// it. So the result has `η > 0` on the scalar branch, and otherwise a positive
/// component along the chosen axis (`η` may then be of either sign). For a rotation by
/// exactly π (`R` symmetric) `η = 0` and the axis returned is the one whose
/// largest-magnitude component is positive (first of `x, y, z` on a tie). The result is
/// normalised, which absorbs small departures of `r` from orthogonality.
pub fn shepperd(r: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let t = r.trace();
    let q = match shepperd_branch(r) {
        ShepperdBranch::Scalar => {
            let eta = 0.5 * (1.0 + t).sqrt();
            let k = 0.25 / eta;
            Quaternion::new(
                eta,
                (r[(2, 1)] - r[(1, 2)]) * k,
                (r[(0, 2)] - r[(2, 0)]) * k,
                (r[(1, 0)] - r[(0, 1)]) * k,
            )
        }
        ShepperdBranch::X => {
            let ex = 0.5 * (1.0 + 2.0 * r[(0, 0)] - t).sqrt();
            let k = 0.25 / ex;
            Quaternion::new(
                (r[(2, 1)] - r[(1, 2)]) * k,
                ex,
                (r[(0, 1)] + r[(1, 0)]) * k,
                (r[(0, 2)] + r[(2, 0)]) * k,
            )
        }
        ShepperdBranch::Y => {
            let ey = 0.5 * (1.0 + 2.0 * r[(1, 1)] - t).sqrt();
            let k = 0.25 / ey;
            Quaternion::new(
                (r[(0, 2)] - r[(2, 0)]) * k,
                (r[(0, 1)] + r[(1, 0)]) * k,
                ey,
                (r[(1, 2)] + r[(2, 1)]) * k,
            )
        }
        ShepperdBranch::Z => {
            let ez = 0.5 * (1.0 + 2.0 * r[(2, 2)] - t).sqrt();
            let k = 0.25 / ez;
            Quaternion::new(
                (r[(1, 0)] - r[(0, 1)]) * k,
                (r[(0, 2)] + r[(2, 0)]) * k,
                (r[(1, 2)] + r[(2, 1)]) * k,
                ez,
            )
        }
    };
    UnitQuaternion::new_normalize(q)
}

/// The representative of `±q` with `η ≥ 0`, i.e. rotation angle `ϑ ∈ [0, π]`.
///
/// At `η = 0` exactly (a rotation by π) the sign is fixed as Shepperd's algorithm fixes
/// it: the largest-magnitude component of `ε` is made positive (first of `x, y, z` on a
/// tie). The choice depends only on the rotation, never on the sign of the input.
pub fn canonical(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let eta = q.w;
    let flip = if eta != 0.0 {
        eta < 0.0
    } else {
        let e = q.imag();
        let mut k = 0;
        for i in 1..3 {
            if e[i].abs() > e[k].abs() {
                k = i;
            }
        }
        e[k] < 0.0
    };
    if flip {
        UnitQuaternion::new_unchecked(-q.into_inner())
    } else {
        *q
    }
}

/// The rotation by half the angle about the same axis, `Rot(r, ϑ/2)` for
/// `q = Rot(r, ϑ)`, after [`canonical`] has put `ϑ` in `[0, π]`.
///
/// Computed as `(1 + η, ε) / ‖·‖`, which is well conditioned for `η ≥ 0` (the norm is at
/// least √2); at `ϑ = π` it gives `Rot(r, π/2)` with the axis sign of [`canonical`].
pub fn half_rotation(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let c = canonical(q);
    UnitQuaternion::new_normalize(Quaternion::from_parts(1.0 + c.w, c.imag()))
}

/// Quaternion propagation rule, eq. (5.3): `η̇ = −½ εᵀω`, `ε̇ = ½ (η I − S(ε)) ω`, with
/// `ω` the angular velocity of the frame in the base frame. Returned as the (non-unit)
/// quaternion `{η̇, ε̇}`, equal to `½ {0, ω} ⊗ q`.
pub fn quaternion_rate(q: &UnitQuaternion<f64>, omega: &Vector3<f64>) -> Quaternion<f64> {
    let eta = q.w;
    let eps = q.imag();
    Quaternion::from_parts(
        -0.5 * eps.dot(omega),
        (omega * eta - eps.cross(omega)) * 0.5,
    )
}

/// Integrates eq. (5.3) over `dt` with `ω` (base frame) held constant:
/// `q(t + dt) = exp(½ {0, ω} dt) ⊗ q(t)`, exact for constant `ω` and norm-preserving.
pub fn propagate(q: &UnitQuaternion<f64>, omega: &Vector3<f64>, dt: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(omega * dt) * q
}
