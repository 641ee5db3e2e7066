//! The decentralised joint position loops of the COMAU C3G controllers ("mode 6": the PC sends
//! joint position and velocity references every 2 ms, each axis servo closes a PID loop at
//! 1 kHz), used to track the references of kinematic control (ch. 3).

use nalgebra::DVector;
use ports::{ArmCommand, CONTROL_PERIOD, Command, Measurement};

use crate::controller::{Controller, Telemetry, write_torque};
use crate::error::ControlError;
use crate::gains::check_positive;

/// Rate of the C3G axis loops, Hz.
pub const AXIS_LOOP_RATE_HZ: f64 = 1000.0;

/// Independent PID per joint: `τ = K_p (q_r − q) + K_i ∫(q_r − q) + K_d (q̇_r − q̇)`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPid {
    pub kp: DVector<f64>,
    pub ki: DVector<f64>,
    pub kd: DVector<f64>,
    integral: DVector<f64>,
}

impl JointPid {
    pub fn new(kp: DVector<f64>, ki: DVector<f64>, kd: DVector<f64>) -> Result<Self, ControlError> {
        for (&p, &d) in kp.iter().zip(kd.iter()) {
            check_positive("PID K_p", p)?;
            check_positive("PID K_d", d)?;
        }
        if ki.iter().any(|&x| !(x.is_finite() && x >= 0.0))
            || ki.len() != kp.len()
            || kd.len() != kp.len()
        {
            return Err(ControlError::BadParameter {
                name: "PID K_i",
                value: f64::NAN,
            });
        }
        let n = kp.len();
        Ok(Self {
            kp,
            ki,
            kd,
            integral: DVector::zeros(n),
        })
    }

    /// One step of the loop of period `dt` (1 ms on the C3G); writes the torques into `tau`.
    pub fn torque(
        &mut self,
        q_r: &[f64],
        qd_r: &[f64],
        q: &[f64],
        qd: &[f64],
        dt: f64,
        tau: &mut [f64],
    ) {
        for k in 0..tau.len() {
            let e = q_r[k] - q[k];
            self.integral[k] += e * dt;
            tau[k] =
                self.kp[k] * e + self.ki[k] * self.integral[k] + self.kd[k] * (qd_r[k] - qd[k]);
        }
    }
}

/// A kinematic controller whose position references are tracked by [`JointPid`]s, so the
/// plant receives torques. Here the loops run once per control period (2 ms) on the
/// measurement of that period; a plant able to simulate the 1 kHz axis loops should instead
/// take the `Position` command and run a `JointPid` every 1 ms itself.
#[derive(Debug, Clone)]
pub struct Servoed<C> {
    pub inner: C,
    pub pid: [JointPid; 2],
    refs: Command,
    tau: [DVector<f64>; 2],
}

impl<C: Controller> Servoed<C> {
    pub fn new(inner: C, pid: [JointPid; 2]) -> Self {
        let refs = inner.new_command();
        let d = inner.dofs();
        Self {
            inner,
            pid,
            refs,
            tau: [DVector::zeros(d[0]), DVector::zeros(d[1])],
        }
    }
}

impl<C: Controller> Controller for Servoed<C> {
    fn dofs(&self) -> [usize; 2] {
        self.inner.dofs()
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        self.inner.update(m, &mut self.refs)?;
        for i in 0..2 {
            let a = &m.arms[i];
            match &self.refs.arms[i] {
                ArmCommand::Position { q, qd } => self.pid[i].torque(
                    q.as_slice(),
                    qd.as_slice(),
                    a.q.as_slice(),
                    a.qd.as_slice(),
                    CONTROL_PERIOD,
                    self.tau[i].as_mut_slice(),
                ),
                ArmCommand::Torque(t) => self.tau[i].copy_from(t),
            }
            write_torque(cmd, i, self.tau[i].as_slice());
        }
        Ok(())
    }

    fn telemetry(&self) -> &Telemetry {
        self.inner.telemetry()
    }
}
