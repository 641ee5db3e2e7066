//! The squeeze a ray of internal wrenches needs: the scales `s` of a squeeze direction at which
//! every cone holds, in closed form.
//!
//! Along `h(s) = h_0 + V (s d)` (eq. (2.13), `d` the direction as excesses) a pad's force is
//! affine, `f(s) = f_0 + s δ`, so with `f_n(s) = a + s b` and `f_t(s) = t_0 + s τ` its cone
//! `‖f_t(s)‖ ≤ μ f_n(s)` is, squared and with `f_n ≥ 0`, the quadratic inequality
//!
//! `q(s) = (‖τ‖² − μ² b²) s² + 2 (t_0·τ − μ² a b) s + (‖t_0‖² − μ² a²) ≤ 0`,   `a + s b ≥ 0`.
//!
//! The set is an interval (the preimage of a convex cone under an affine map), found from the
//! roots of `q` exactly (the cancellation-free form of the quadratic formula); for a pure
//! squeeze along the normal (`τ = 0`, `b > 0`) it is the linear bound `s ≥ (‖t_0‖/μ − a)/b`. The
//! grasp holds on the intersection of the pads' intervals with `s ≥ 0`.

use nalgebra::Vector3;

use super::contact::FrictionGrasp;
use super::error::FrictionGraspError;
use crate::grasp::Arms;

/// The scales of a squeeze direction at which every cone holds: `s ∈ [min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SqueezeRange {
    /// The minimum squeeze `s_min ≥ 0`.
    pub min: f64,
    /// The largest scale that still holds (`∞` when squeezing harder never hurts, as for a
    /// squeeze along every pad's normal).
    pub max: f64,
    /// The pad whose cone sets `min` (`None` when `s = 0` already holds).
    pub binding: Option<usize>,
}

/// `{s ∈ ℝ : ‖t_0 + s τ‖ ≤ μ (a + s b)}` as `(low, high)` (infinite ends allowed), `None` if
/// empty.
fn cone_interval(
    mu: f64,
    a: f64,
    b: f64,
    t0: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> Option<(f64, f64)> {
    let inf = f64::INFINITY;
    // f_n(s) ≥ 0.
    let pressing = if b > 0.0 {
        (-a / b, inf)
    } else if b < 0.0 {
        (-inf, -a / b)
    } else if a >= 0.0 {
        (-inf, inf)
    } else {
        return None;
    };
    let mu2 = mu * mu;
    let qa = tau.norm_squared() - mu2 * b * b;
    let qb = t0.dot(tau) - mu2 * a * b;
    let qc = t0.norm_squared() - mu2 * a * a;
    // q(s) ≤ 0 as at most two intervals; within `pressing` only one of them survives (the two
    // nappes of the double cone meet at the apex only).
    let pieces: [Option<(f64, f64)>; 2] = if qa == 0.0 {
        if qb == 0.0 {
            [(qc <= 0.0).then_some((-inf, inf)), None]
        } else if qb > 0.0 {
            [Some((-inf, -qc / (2.0 * qb))), None]
        } else {
            [Some((-qc / (2.0 * qb), inf)), None]
        }
    } else {
        let disc = qb * qb - qa * qc;
        if disc < 0.0 {
            [(qa < 0.0).then_some((-inf, inf)), None]
        } else {
            let t = -(qb + disc.sqrt().copysign(qb));
            let (r1, r2) = if t == 0.0 {
                (0.0, 0.0)
            } else {
                (t / qa, qc / t)
            };
            let (lo, hi) = (r1.min(r2), r1.max(r2));
            if qa > 0.0 {
                [Some((lo, hi)), None]
            } else {
                [Some((-inf, lo)), Some((hi, inf))]
            }
        }
    };
    pieces
        .into_iter()
        .flatten()
        .map(|(lo, hi)| (lo.max(pressing.0), hi.min(pressing.1)))
        .filter(|(lo, hi)| lo <= hi)
        .reduce(|x, y| (x.0.min(y.0), x.1.max(y.1)))
}

impl<const K: usize> FrictionGrasp<K> {
    /// The scales `s ≥ 0` at which `h(s) = base + V (s d)` keeps every pad in its cone (module
    /// doc): `base` the end-effector wrenches at `s = 0` (e.g. `W† h_ext`), `direction` the
    /// squeeze pattern as each arm's excess `d` ([`crate::GraspMaps::excess`]).
    ///
    /// The range is closed: at `min` the binding pad's use is 1 (to rounding), and the cone
    /// check's strict `f_n > 0` fails only at a cone's apex.
    pub fn squeeze_range(
        &self,
        base: &Arms<6, K>,
        direction: &Arms<6, K>,
    ) -> Result<SqueezeRange, FrictionGraspError> {
        let finite = |h: &Arms<6, K>| h.iter().all(|h| h.iter().all(|x| x.is_finite()));
        if !finite(base) || !finite(direction) {
            return Err(FrictionGraspError::NonFinite {
                what: "squeeze base or direction",
            });
        }
        let spread = self.maps().spread_excess(direction);
        let mut range = SqueezeRange {
            min: 0.0,
            max: f64::INFINITY,
            binding: None,
        };
        let mut capping = 0;
        for (i, pad) in self.pads().iter().enumerate() {
            let n = pad.normal.into_inner();
            let f0 = base[pad.arm].fixed_rows::<3>(0).into_owned();
            let delta = spread[pad.arm].fixed_rows::<3>(0).into_owned();
            let (a, b) = (f0.dot(&n), delta.dot(&n));
            let (t0, tau) = (f0 - n * a, delta - n * b);
            let (lo, hi) = cone_interval(pad.mu, a, b, &t0, &tau)
                .ok_or(FrictionGraspError::PadNeverHolds { pad: i })?;
            if hi < 0.0 {
                return Err(FrictionGraspError::PadNeverHolds { pad: i });
            }
            if lo > range.min {
                range.min = lo;
                range.binding = Some(i);
            }
            if hi < range.max {
                range.max = hi;
                capping = i;
            }
        }
        if range.min > range.max {
            return Err(FrictionGraspError::SqueezesConflict {
                low: range.binding.unwrap_or(0),
                needs: range.min,
                high: capping,
                allows: range.max,
            });
        }
        Ok(range)
    }
}
