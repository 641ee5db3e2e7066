//! Runaway detection: a run that goes wrong without a NaN — an arm pressed against a hard stop,
//! an internal force far beyond any sensor, kinetic energy pumped in, a joint held in torque
//! saturation — stops with the time, the arm, the joint and the cause, as a divergence does.
//!
//! Checked after every advance of the plant (each control period, or each 1 ms slice of the
//! axis loops). The limits are per run ([`RunawayLimits`], the scenario's `[plant.runaway]`);
//! an infinite limit switches its check off.

use std::collections::VecDeque;

use nalgebra::{Vector3, Vector6};
use robot::{Workspace, kinetic_energy};

use crate::Truth;
use crate::config::{PlantConfig, RunawayLimits};
use crate::divergence::{Divergence, DivergenceCause};

/// The monitor's running state.
#[derive(Debug, Clone)]
pub struct RunawayMonitor {
    limits: RunawayLimits,
    /// Per arm and joint: since when (s) the joint is at a hard stop / saturated.
    at_stop: Vec<Vec<Option<f64>>>,
    saturated: Vec<Vec<Option<f64>>>,
    /// `(time, kinetic energy)` of the window's running minimum: times increasing, energies
    /// strictly increasing (a sample with a later, lower or equal sample can never be the
    /// window's minimum again), so the front is the minimum over the last window in O(1).
    energy: VecDeque<(f64, f64)>,
    ws: Vec<Workspace>,
    /// The largest value each check has seen so far (the summary's `runaway_peaks`: how close
    /// a run came to its limits).
    pub peaks: RunawayPeaks,
}

/// The largest value each check has seen: s at a hard stop, N of internal force, J of
/// kinetic-energy rise within the window, s of one joint saturated.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct RunawayPeaks {
    pub hard_stop_time: f64,
    pub internal_force: f64,
    pub energy_growth: f64,
    pub saturation_time: f64,
}

impl RunawayMonitor {
    pub fn new(config: &PlantConfig) -> Self {
        let joints: Vec<_> = config
            .arms
            .iter()
            .map(|a| vec![None; a.model.dof()])
            .collect();
        Self {
            limits: config.runaway,
            at_stop: joints.clone(),
            saturated: joints,
            energy: VecDeque::new(),
            ws: config
                .arms
                .iter()
                .map(|a| Workspace::new(&a.model))
                .collect(),
            peaks: RunawayPeaks::default(),
        }
    }

    /// Forgets the history (a state set from outside, as the linearisation does).
    pub fn reset(&mut self) {
        self.at_stop.iter_mut().flatten().for_each(|t| *t = None);
        self.saturated.iter_mut().flatten().for_each(|t| *t = None);
        self.energy.clear();
    }

    /// Checks the state after an advance; `requested` are the torques asked before saturation.
    pub fn check(
        &mut self,
        config: &PlantConfig,
        truth: &Truth,
        requested: &[nalgebra::DVector<f64>],
    ) -> Result<(), Divergence> {
        let t = truth.time;
        let l = self.limits;
        let fail = |cause| Err(Divergence { time: t, cause });
        for (k, arm) in config.arms.iter().enumerate() {
            for (i, joint) in arm.model.joints.iter().enumerate() {
                let q = truth.q[k][i];
                let lim = &joint.limits;
                let at = q <= lim.lower + l.hard_stop_margin || q >= lim.upper - l.hard_stop_margin;
                let since = held(&mut self.at_stop[k][i], at, t);
                self.peaks.hard_stop_time = self.peaks.hard_stop_time.max(since);
                if since > l.hard_stop_time {
                    let limit = if q < 0.5 * (lim.lower + lim.upper) {
                        lim.lower
                    } else {
                        lim.upper
                    };
                    return fail(DivergenceCause::HardStop {
                        arm: arm.name.clone(),
                        joint: joint.name.clone(),
                        value: q,
                        limit,
                        duration: since,
                    });
                }
                let sat = requested[k][i].abs() > lim.effort;
                let since = held(&mut self.saturated[k][i], sat, t);
                self.peaks.saturation_time = self.peaks.saturation_time.max(since);
                if since > l.saturation_time {
                    return fail(DivergenceCause::TorqueSaturation {
                        arm: arm.name.clone(),
                        joint: joint.name.clone(),
                        effort: lim.effort,
                        duration: since,
                    });
                }
            }
        }
        let f = internal_force(&truth.wrench);
        self.peaks.internal_force = self.peaks.internal_force.max(f);
        if f > l.internal_force {
            return fail(DivergenceCause::InternalForce {
                force: f,
                limit: l.internal_force,
            });
        }
        if l.energy_growth.is_finite() {
            let e: f64 = (0..config.arms.len())
                .map(|k| {
                    let a = &config.arms[k];
                    kinetic_energy(
                        &a.model,
                        &mut self.ws[k],
                        truth.q[k].as_slice(),
                        truth.qd[k].as_slice(),
                    )
                })
                .sum();
            while self.energy.back().is_some_and(|(_, b)| *b >= e) {
                self.energy.pop_back();
            }
            self.energy.push_back((t, e));
            while self
                .energy
                .front()
                .is_some_and(|(s, _)| *s < t - l.energy_window)
            {
                self.energy.pop_front();
            }
            let low = self.energy.front().map_or(e, |(_, low)| *low);
            self.peaks.energy_growth = self.peaks.energy_growth.max(e - low);
            if e - low > l.energy_growth {
                return fail(DivergenceCause::EnergyGrowth {
                    energy: e,
                    growth: e - low,
                    window: l.energy_window,
                });
            }
        }
        Ok(())
    }
}

/// The size of the internal force, N: for two arms `|f_int|`, `f_int = ½ (f_2 − f_1)` (4.25);
/// for N arms the largest force among the arms' excesses `W_k h_k − h_ext / N`
/// ([`cooperative::n_arms::Grasps::excess`]), whose force part `f_k − Σ f_i / N` does not depend
/// on the object point C (for two arms both excesses are `±f_int`: the same size).
pub fn internal_force(h: &[Vector6<f64>]) -> f64 {
    if let [h1, h2] = h {
        let f: Vector3<f64> = (0.5 * (h2.fixed_rows::<3>(0) - h1.fixed_rows::<3>(0))).into_owned();
        return f.norm();
    }
    let force = |h: &Vector6<f64>| -> Vector3<f64> { h.fixed_rows::<3>(0).into_owned() };
    let share = h.iter().fold(Vector3::zeros(), |s, h| s + force(h)) / h.len().max(1) as f64;
    h.iter()
        .map(|h| (force(h) - share).norm())
        .fold(0.0, |a, b| if b > a || b.is_nan() { b } else { a })
}

/// How long a condition has held at `t` (0 when it does not), updating when it started.
fn held(since: &mut Option<f64>, now: bool, t: f64) -> f64 {
    match (now, *since) {
        (false, _) => {
            *since = None;
            0.0
        }
        (true, None) => {
            *since = Some(t);
            0.0
        }
        (true, Some(s)) => t - s,
    }
}
