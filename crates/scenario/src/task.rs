//! Tasks as phases: displacements of the cooperative variables, each over a duration with a
//! smooth (quintic) time profile, chained from a start pose; or an oscillation about the pose
//! (a chirp) that ends where it began.

use cooperative::planar::PlanarCooperative;
use nalgebra::Vector2;

/// The quintic time law `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `τ ∈ [0, 1]`: zero speed and acceleration at
/// both ends. Returns `(s, ds/dτ)`.
pub fn quintic(tau: f64) -> (f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let s = t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
    let ds = 30.0 * t * t * (1.0 - t) * (1.0 - t);
    (s, ds)
}

/// The time profile `s(τ)` of a phase's displacements, `τ ∈ [0, 1]` over its duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// [`quintic`]: from 0 to 1.
    Quintic,
    /// A linear chirp from `f0` to `f1` Hz in a Hann window, `s = sin²(πτ) sin φ`,
    /// `φ = 2π T (f0 τ + (f1 − f0) τ²/2)`: the displacements are its amplitudes, and the
    /// phase ends where it began (a frequency sweep of the reference).
    Chirp { f0: f64, f1: f64 },
}

impl Profile {
    /// `(s, ds/dτ)` at `τ ∈ [0, 1]` of a phase lasting `duration` s.
    pub fn at(&self, tau: f64, duration: f64) -> (f64, f64) {
        match *self {
            Profile::Quintic => quintic(tau),
            Profile::Chirp { f0, f1 } => {
                let t = tau.clamp(0.0, 1.0);
                let tau_2pi = std::f64::consts::TAU * duration;
                let phi = tau_2pi * (f0 * t + 0.5 * (f1 - f0) * t * t);
                let dphi = tau_2pi * (f0 + (f1 - f0) * t);
                let (sw, cw) = (std::f64::consts::PI * t).sin_cos();
                let w = sw * sw;
                let dw = 2.0 * std::f64::consts::PI * sw * cw;
                (w * phi.sin(), dw * phi.sin() + w * dphi * phi.cos())
            }
        }
    }

    /// `s` once the phase is over.
    pub fn end(&self) -> f64 {
        match self {
            Profile::Quintic => 1.0,
            Profile::Chirp { .. } => 0.0,
        }
    }
}

/// One phase of a planar task: displacements of the planar cooperative variables (6.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPhase {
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
    /// Desired variables and their rates at time `t`.
    pub fn at(&self, t: f64) -> (PlanarCooperative, PlanarCooperative) {
        let mut x = self.start;
        let mut rate = PlanarCooperative {
            p_a: Vector2::zeros(),
            theta_a: 0.0,
            p_r: Vector2::zeros(),
            theta_r: 0.0,
        };
        let mut t0 = 0.0;
        for ph in &self.phases {
            let (s, ds) = if t >= t0 + ph.duration {
                (ph.profile.end(), 0.0)
            } else if t <= t0 {
                (0.0, 0.0)
            } else {
                ph.profile.at((t - t0) / ph.duration, ph.duration)
            };
            x.p_a += ph.p_a * s;
            x.theta_a += ph.theta_a * s;
            x.p_r += ph.p_r * s;
            x.theta_r += ph.theta_r * s;
            if ds != 0.0 {
                let k = ds / ph.duration;
                rate = PlanarCooperative {
                    p_a: ph.p_a * k,
                    theta_a: ph.theta_a * k,
                    p_r: ph.p_r * k,
                    theta_r: ph.theta_r * k,
                };
            }
            t0 += ph.duration;
        }
        // Carry p_r with the absolute rotation: d/dt (R p) = R ṗ + ϑ̇ R (n × p).
        let turn = nalgebra::Rotation2::new(x.theta_a - self.start.theta_a);
        let p_local = x.p_r;
        x.p_r = turn * p_local;
        rate.p_r = turn * rate.p_r + rate.theta_a * (turn * Vector2::new(-p_local.y, p_local.x));
        (x, rate)
    }

    /// The pose reached once every phase is over.
    pub fn goal(&self) -> PlanarCooperative {
        self.at(f64::INFINITY).0
    }

    /// When the last phase ends, s.
    pub fn motion_time(&self) -> f64 {
        self.phases.iter().map(|p| p.duration).sum()
    }
}
