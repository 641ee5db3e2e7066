//! What the discrete-time implementation does between the sensors and the law, and between the
//! law and the motors. On the thesis' set-up (§6.1.1) the PC answers each interrupt of the C3G:
//! it reads the shared memory (resolver positions, F/T readings), runs the law and writes the
//! torques back. Two consequences a run may model: velocities are not measured but taken as
//! backward differences of the resolver positions, and the torques computed from a measurement
//! may take effect only a whole number of periods later.

use std::collections::VecDeque;

use nalgebra::DVector;
use ports::{ArmCommand, Command, Measurement};
use serde::{Deserialize, Serialize};

/// Where the law's joint velocities come from.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySource {
    /// The plant's joint velocities.
    #[default]
    Exact,
    /// `(q_k − q_{k−1}) / T` of the measured (possibly quantised) positions.
    Difference,
}

/// The sampling between plant and law of one run; its state is what a linearisation must carry.
#[derive(Debug, Clone)]
pub struct Sampling {
    velocity: VelocitySource,
    delay: usize,
    period: f64,
    previous_q: Option<Vec<DVector<f64>>>,
    /// Commands computed and not yet applied, oldest first (`delay` of them once started).
    queue: VecDeque<Command>,
    /// The command being applied (with a delay).
    held: Option<Command>,
}

impl Sampling {
    /// `delay`: control periods between a measurement and its torques taking effect.
    pub fn new(velocity: VelocitySource, delay: usize, period: f64) -> Self {
        Self {
            velocity,
            delay,
            period,
            previous_q: None,
            queue: VecDeque::with_capacity(delay + 1),
            held: None,
        }
    }

    /// Replaces the measured velocities by backward differences of the measured positions
    /// (zero at the first instant: the cell starts at rest).
    pub fn measure(&mut self, m: &mut Measurement) {
        if self.velocity == VelocitySource::Exact {
            return;
        }
        let now = m.arms.iter().map(|a| a.q.clone()).collect();
        for (arm, before) in m.arms.iter_mut().zip(self.previous_q.iter().flatten()) {
            arm.qd = (&arm.q - before) / self.period;
        }
        if self.previous_q.is_none() {
            m.arms.iter_mut().for_each(|a| a.qd.fill(0.0));
        }
        self.previous_q = Some(now);
    }

    /// The command to hold over the coming period, given the one just computed: the one computed
    /// `delay` periods ago (before the first command, the first command stands in for them).
    pub fn actuate<'a>(&'a mut self, computed: &'a Command) -> &'a Command {
        if self.delay == 0 {
            return computed;
        }
        while self.queue.len() < self.delay {
            self.queue.push_back(computed.clone());
        }
        self.queue.push_back(computed.clone());
        self.held = self.queue.pop_front();
        self.held.as_ref().expect("delay ≥ 1 commands queued")
    }

    /// Control periods between a measurement and its torques taking effect.
    pub fn delay(&self) -> usize {
        self.delay
    }

    /// Length of [`Self::state`] for arms of `dofs` joints.
    pub fn state_len(&self, dofs: &[usize]) -> usize {
        let n: usize = dofs.iter().sum();
        n * (usize::from(self.velocity == VelocitySource::Difference) + self.delay)
    }

    /// `[q_{k−1}` (difference velocities)`; queued torques, oldest first]`, each the arms in
    /// order. Queued commands are torques (the linearised loops are torque-controlled).
    pub fn state(&self, dofs: &[usize]) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.state_len(dofs));
        if self.velocity == VelocitySource::Difference {
            match &self.previous_q {
                Some(q) => q.iter().for_each(|v| out.extend(v.iter().copied())),
                None => out.extend(std::iter::repeat_n(0.0, dofs.iter().sum())),
            }
        }
        for c in self.queue.iter().take(self.delay) {
            for a in &c.arms {
                let v = match a {
                    ArmCommand::Torque(t) => t,
                    ArmCommand::Position { q, .. } => q,
                };
                out.extend(v.iter().copied());
            }
        }
        out
    }

    /// The state of a loop resting at positions `q` whose law answers torques `tau` there
    /// (both arms stacked), in the layout of [`Self::state`].
    pub fn rest_state(&self, q: &[f64], tau: &[f64]) -> Vec<f64> {
        let previous = (self.velocity == VelocitySource::Difference).then_some(q);
        previous
            .into_iter()
            .chain(std::iter::repeat_n(tau, self.delay))
            .flatten()
            .copied()
            .collect()
    }

    /// Sets the state in the layout of [`Self::state`] (`z.len()` must be [`Self::state_len`]).
    pub fn set_state(&mut self, dofs: &[usize], z: &[f64]) {
        let mut at = 0;
        let mut take = || -> Vec<DVector<f64>> {
            dofs.iter()
                .map(|&n| {
                    let v = DVector::from_column_slice(&z[at..at + n]);
                    at += n;
                    v
                })
                .collect()
        };
        if self.velocity == VelocitySource::Difference {
            self.previous_q = Some(take());
        }
        self.queue.clear();
        for _ in 0..self.delay {
            let c = take();
            self.queue.push_back(Command {
                arms: c.into_iter().map(ArmCommand::Torque).collect(),
            });
        }
    }
}
