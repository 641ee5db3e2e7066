//! Time series of a run, recorded tick by tick from the runner's [`scenario::run::Tick`].
//! Forces are the sensed ones (what the thesis plots), errors those of the controller.

use std::collections::BTreeMap;

use scenario::run::Tick;

/// Named channels sampled at the control ticks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub time: Vec<f64>,
    pub channels: BTreeMap<String, Vec<f64>>,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl Trace {
    fn put(&mut self, name: &str, value: f64) {
        self.channels
            .entry(name.to_string())
            .or_default()
            .push(value);
    }

    /// A planar regulation tick: internal wrench `f_x, f_y, mu_z` (N, N·m; sensed, planar frame,
    /// compression negative), task errors `abs_x … rel_theta` (m, rad: sin(ϑ̃/2)), joint errors
    /// `arm1_q2, arm1_q3, arm1_q5, arm2_…` (rad).
    pub fn push_planar(&mut self, tick: &Tick) {
        let t = tick.telemetry;
        self.time.push(tick.time);
        for (k, name) in ["f_x", "f_y", "mu_z"].iter().enumerate() {
            self.put(name, t.internal_wrench[k]);
        }
        for (k, name) in ["abs_x", "abs_y", "abs_theta", "rel_x", "rel_y", "rel_theta"]
            .iter()
            .enumerate()
        {
            self.put(name, t.task_error[k]);
        }
        for arm in 0..2 {
            for (k, joint) in ["q2", "q3", "q5"].iter().enumerate() {
                self.put(&format!("arm{}_{joint}", arm + 1), t.joint_error[arm][k]);
            }
        }
    }

    /// A kinematic (CLIK) tick: norms of the algorithmic errors `abs_pos, abs_orient, rel_pos,
    /// rel_orient`, servo-error norms `servo_arm1, servo_arm2`, `manipulability`, the exact
    /// smallest singular value and its two on-line estimates of arm 2, and λ of arm 2.
    pub fn push_kinematic(&mut self, tick: &Tick) {
        let t = tick.telemetry;
        self.time.push(tick.time);
        for (k, name) in ["abs_pos", "abs_orient", "rel_pos", "rel_orient"]
            .iter()
            .enumerate()
        {
            self.put(name, norm(&t.task_error[3 * k..3 * k + 3]));
        }
        for arm in 0..2 {
            let n = t.dofs[arm];
            self.put(
                &format!("servo_arm{}", arm + 1),
                norm(&t.joint_error[arm][..n]),
            );
        }
        self.put("manipulability", t.manipulability);
        self.put("sigma_min_arm2", t.sigma_min[1]);
        self.put("sigma_hat_m_arm2", t.sigma_estimate[1][0]);
        self.put("sigma_hat_m1_arm2", t.sigma_estimate[1][1]);
        self.put("lambda_arm2", t.damping[1]);
    }

    /// `(t, value)` points of a channel.
    pub fn points(&self, name: &str) -> Vec<(f64, f64)> {
        self.channels.get(name).map_or_else(Vec::new, |v| {
            self.time.iter().copied().zip(v.iter().copied()).collect()
        })
    }
}
