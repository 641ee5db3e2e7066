//! Tasks as phases: displacements of the cooperative variables, each over a duration with a
//! smooth (quintic) time profile, chained from a start pose; an oscillation about the pose (a
//! chirp) that ends where it began; or a periodic path (a circle of the object centre, sinusoids
//! of the other variables). Every phase gives the reference, its rate and its acceleration
//! (`p, ṗ, p̈`), so that tracking laws have their feedforward.

use cooperative::planar::PlanarCooperative;
use nalgebra::{Rotation2, Vector2};

/// The quintic time law `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `τ ∈ [0, 1]`: zero speed and acceleration at
/// both ends. Returns `(s, ds/dτ)`.
pub fn quintic(tau: f64) -> (f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let s = t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
    let ds = 30.0 * t * t * (1.0 - t) * (1.0 - t);
    (s, ds)
}

/// `d²s/dτ²` of [`quintic`]: `60τ − 180τ² + 120τ³`.
pub fn quintic_acceleration(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    60.0 * t * (1.0 - t) * (1.0 - 2.0 * t)
}

/// `∫₀^τ s` of [`quintic`]: `2.5τ⁴ − 3τ⁵ + τ⁶` (½ at τ = 1), the angle covered while a speed
/// ramps up quintically.
fn quintic_integral(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * t * (2.5 + t * (-3.0 + t))
}

/// The time profile of a phase, `τ ∈ [0, 1]` over its duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// [`quintic`]: from 0 to 1.
    Quintic,
    /// A linear chirp from `f0` to `f1` Hz in a Hann window, `s = sin²(πτ) sin φ`,
    /// `φ = 2π T (f0 τ + (f1 − f0) τ²/2)`: the displacements are its amplitudes, and the
    /// phase ends where it began (a frequency sweep of the reference).
    Chirp { f0: f64, f1: f64 },
    /// A periodic path of phase angle `φ(t)`, turning at `ω = 2π/period` once its speed has
    /// ramped up (quintically, over `ramp` s; down again over the last `ramp` s; `ramp = 0`
    /// starts and stops at full speed). The phase's `p_a` is the vector from the start to the
    /// centre of a counter-clockwise circle of the object centre, `p_a(φ) = p_a,0 + c − Rot(φ) c`;
    /// `theta_a`, `p_r`, `theta_r` are the amplitudes of sinusoids `A sin φ`.
    Periodic { period: f64, ramp: f64 },
}

/// `(value, d/dt, d²/dt²)` of a scalar of time.
type Jet = (f64, f64, f64);

impl Profile {
    /// `(s, ds/dτ)` at `τ ∈ [0, 1]` of a phase lasting `duration` s (the displacement
    /// profiles; a periodic phase answers its angle `φ` and `dφ/dτ`).
    pub fn at(&self, tau: f64, duration: f64) -> (f64, f64) {
        let (s, ds, _) = self.jet(tau, duration);
        (s, ds)
    }

    /// `(s, ds/dτ, d²s/dτ²)` at `τ ∈ [0, 1]` (of `φ` for a periodic phase).
    pub fn jet(&self, tau: f64, duration: f64) -> Jet {
        match *self {
            Profile::Quintic => {
                let (s, ds) = quintic(tau);
                (s, ds, quintic_acceleration(tau))
            }
            Profile::Chirp { f0, f1 } => {
                let t = tau.clamp(0.0, 1.0);
                let tau_2pi = std::f64::consts::TAU * duration;
                let phi = tau_2pi * (f0 * t + 0.5 * (f1 - f0) * t * t);
                let dphi = tau_2pi * (f0 + (f1 - f0) * t);
                let ddphi = tau_2pi * (f1 - f0);
                let pi = std::f64::consts::PI;
                let (sw, cw) = (pi * t).sin_cos();
                let w = sw * sw;
                let dw = 2.0 * pi * sw * cw;
                let ddw = 2.0 * pi * pi * (cw * cw - sw * sw);
                let (sp, cp) = phi.sin_cos();
                (
                    w * sp,
                    dw * sp + w * dphi * cp,
                    ddw * sp + 2.0 * dw * dphi * cp + w * (ddphi * cp - dphi * dphi * sp),
                )
            }
            Profile::Periodic { period, ramp } => {
                // In seconds, then scaled to τ: φ(t), φ̇, φ̈ with the speed ramped at both ends.
                let t = tau.clamp(0.0, 1.0) * duration;
                let w = std::f64::consts::TAU / period;
                let (phi, dphi, ddphi) = if ramp > 0.0 && t < ramp {
                    let u = t / ramp;
                    let (s, ds) = quintic(u);
                    (w * ramp * quintic_integral(u), w * s, w * ds / ramp)
                } else if ramp > 0.0 && t > duration - ramp {
                    let u = (duration - t) / ramp;
                    let (s, ds) = quintic(u);
                    let end = w * (duration - ramp);
                    (end - w * ramp * quintic_integral(u), w * s, -w * ds / ramp)
                } else {
                    (w * (t - 0.5 * ramp), w, 0.0)
                };
                (phi, dphi * duration, ddphi * duration * duration)
            }
        }
    }

    /// `s` once the phase is over.
    pub fn end(&self, duration: f64) -> f64 {
        match self {
            Profile::Quintic => 1.0,
            Profile::Chirp { .. } => 0.0,
            Profile::Periodic { .. } => self.jet(1.0, duration).0,
        }
    }
}

/// Desired cooperative variables at one instant, their rates and their accelerations (planar
/// frame, the units of [`PlanarCooperative`] per s and per s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarReference {
    pub x: PlanarCooperative,
    pub rate: PlanarCooperative,
    pub acceleration: PlanarCooperative,
}

/// All-zero cooperative variables (a rate or an acceleration at rest).
pub const AT_REST: PlanarCooperative = PlanarCooperative {
    p_a: Vector2::new(0.0, 0.0),
    theta_a: 0.0,
    p_r: Vector2::new(0.0, 0.0),
    theta_r: 0.0,
};

fn add_scaled(to: &mut PlanarCooperative, ph: &PlanarPhase, k: f64) {
    to.p_a += ph.p_a * k;
    to.theta_a += ph.theta_a * k;
    to.p_r += ph.p_r * k;
    to.theta_r += ph.theta_r * k;
}

/// One phase of a planar task: displacements of the planar cooperative variables (6.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPhase {
    /// When the phase begins, s; `None`: when the previous one ends (phases may overlap, their
    /// displacements add).
    pub start: Option<f64>,
    pub duration: f64,
    pub p_a: Vector2<f64>,
    pub theta_a: f64,
    pub p_r: Vector2<f64>,
    pub theta_r: f64,
    pub profile: Profile,
}

/// A planar task: a start pose and phases run one after the other, then held.
///
/// The relative position is carried by the absolute frame: the desired `p_r` is the start's
/// plus its phase displacements, turned by the absolute rotation made so far,
/// `p_r,d = Rot(ϑ_a,d − ϑ_a,0) (p_r,0 + Σ Δp_r s)`. "Relative variables constant" then means the
/// object moves rigidly, and internal forces arise only from tracking errors (thesis task 2).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarTask {
    pub start: PlanarCooperative,
    pub phases: Vec<PlanarPhase>,
}

impl PlanarTask {
    /// Each phase with its start time.
    fn timed(&self) -> impl Iterator<Item = (f64, &PlanarPhase)> {
        let mut end = 0.0;
        self.phases.iter().map(move |ph| {
            let t0 = ph.start.unwrap_or(end);
            end = t0 + ph.duration;
            (t0, ph)
        })
    }

    /// Desired variables, their rates and accelerations at time `t`.
    pub fn at(&self, t: f64) -> PlanarReference {
        let mut x = self.start;
        let (mut rate, mut acc) = (AT_REST, AT_REST);
        for (t0, ph) in self.timed() {
            let (s, ds, dds) = if t >= t0 + ph.duration {
                (ph.profile.end(ph.duration), 0.0, 0.0)
            } else if t <= t0 {
                (0.0, 0.0, 0.0)
            } else {
                ph.profile.jet((t - t0) / ph.duration, ph.duration)
            };
            let (k1, k2) = (ds / ph.duration, dds / (ph.duration * ph.duration));
            match ph.profile {
                Profile::Periodic { .. } => {
                    // The circle c − Rot(φ) c of the centre: ṗ = −φ̇ Rot(φ) J c,
                    // p̈ = −φ̈ Rot(φ) J c + φ̇² Rot(φ) c (J the quarter turn); A sin φ for the rest.
                    let (sn, cs) = s.sin_cos();
                    let rc = Rotation2::new(s) * ph.p_a;
                    let rjc = Vector2::new(-rc.y, rc.x);
                    x.p_a += ph.p_a - rc;
                    rate.p_a -= rjc * k1;
                    acc.p_a += rc * (k1 * k1) - rjc * k2;
                    let sine = PlanarPhase {
                        p_a: Vector2::zeros(),
                        ..*ph
                    };
                    add_scaled(&mut x, &sine, sn);
                    add_scaled(&mut rate, &sine, cs * k1);
                    add_scaled(&mut acc, &sine, cs * k2 - sn * k1 * k1);
                }
                _ => {
                    add_scaled(&mut x, ph, s);
                    add_scaled(&mut rate, ph, k1);
                    add_scaled(&mut acc, ph, k2);
                }
            }
        }
        // Carry p_r with the absolute rotation R = Rot(ϑ_a − ϑ_a,0):
        // d/dt (R p) = R ṗ + ϑ̇ R J p, d²/dt² (R p) = R p̈ + 2ϑ̇ R J ṗ + ϑ̈ R J p − ϑ̇² R p.
        let turn = Rotation2::new(x.theta_a - self.start.theta_a);
        let j = |v: Vector2<f64>| Vector2::new(-v.y, v.x);
        let (p, dp, ddp) = (x.p_r, rate.p_r, acc.p_r);
        let (w, dw) = (rate.theta_a, acc.theta_a);
        x.p_r = turn * p;
        rate.p_r = turn * dp + w * (turn * j(p));
        acc.p_r = turn * (ddp + 2.0 * w * j(dp) + dw * j(p) - w * w * p);
        PlanarReference {
            x,
            rate,
            acceleration: acc,
        }
    }

    /// The pose reached once every phase is over.
    pub fn goal(&self) -> PlanarCooperative {
        self.at(f64::INFINITY).x
    }

    /// When the last phase ends, s.
    pub fn motion_time(&self) -> f64 {
        self.timed()
            .map(|(t0, ph)| t0 + ph.duration)
            .fold(0.0, f64::max)
    }
}
