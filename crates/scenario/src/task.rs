//! Tasks as phases: displacements of the cooperative variables, each over a duration with a
//! smooth (quintic) time profile, chained from a start pose.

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

/// One phase of a planar task: displacements of the planar cooperative variables (6.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPhase {
    pub duration: f64,
    pub p_a: Vector2<f64>,
    pub theta_a: f64,
    pub p_r: Vector2<f64>,
    pub theta_r: f64,
}

/// A planar task: a start pose and phases run one after the other, then held.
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
                (1.0, 0.0)
            } else if t <= t0 {
                (0.0, 0.0)
            } else {
                quintic((t - t0) / ph.duration)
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
