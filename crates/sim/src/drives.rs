//! The C3G drives between a controller's [`Command`] and the joints: a torque command passes
//! through; a position command (the C3G "mode 6": joint position and velocity references every
//! 2 ms) is tracked by one PID axis loop per joint closed at 1 kHz on the resolvers. Both plants
//! share them through [`crate::Plant::advance`], so a position-commanded arm behaves the same
//! whatever integrates it, and an arm may be position-commanded while the other takes torques.

use nalgebra::DVector;
use ports::{ArmCommand, Command};
use robot::{Model, Workspace, crba, gravity};

use crate::Truth;
use crate::config::ArmPlant;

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
    /// `None` unless `K_p`, `K_d` > 0 and `K_i` ≥ 0, finite, all of one length.
    pub fn new(kp: DVector<f64>, ki: DVector<f64>, kd: DVector<f64>) -> Option<Self> {
        let positive = |v: &DVector<f64>| v.iter().all(|x| x.is_finite() && *x > 0.0);
        let ok = positive(&kp)
            && positive(&kd)
            && ki.iter().all(|x| x.is_finite() && *x >= 0.0)
            && ki.len() == kp.len()
            && kd.len() == kp.len();
        let n = kp.len();
        ok.then(|| Self {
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

/// PID gains of the axis loop of every joint of `model`, from the diagonal of `M(q₀)`
/// (reflected motor inertia included).
///
/// Each axis is taken as the decoupled inertia `m = M_jj(q₀)` driven by its torque; the PID
/// `τ = K_p e + K_i ∫e + K_d ė` then gives the closed loop `m s³ + K_d s² + K_p s + K_i`, and
/// placing its three poles at `−ω` — `(s + ω)³` — gives
/// `K_d = 3 m ω`, `K_p = 3 m ω²`, `K_i = m ω³`: three real poles, no oscillatory mode (a raw
/// reference step still overshoots by 25 %, as any PID on an inertia must cross its target; a
/// slower integral pole trades that for settling time), one bandwidth for every
/// axis whatever its inertia (the gains scale with it, from 0.08 kg·m² at joint 6 to 650 kg on
/// the slide). With ω = 50 rad/s (the scenario files) and the 1 kHz loop, `ω T = 0.05`: the
/// sampled loop stays within a few per cent of the continuous design, and it stays stable
/// (spectral radius < 1) for inertias from a quarter to four times `M_jj(q₀)` — the variation
/// over the workspace and the couplings the decoupled design neglects (checked in
/// `crates/scenario/tests/kinematic.rs`). With `q̇_r` fed forward through the `K_d` term, the
/// tracking error of smooth references is `≈ (m q̈_r + friction) / K_p`; the integral takes up
/// gravity and friction.
pub fn servo_gains(model: &Model, q0: &[f64], omega: f64) -> Option<JointPid> {
    let mut ws = Workspace::new(model);
    let m = crba(model, &mut ws, q0).diagonal();
    JointPid::new(
        m.map(|m| 3.0 * m * omega * omega),
        m.map(|m| m * omega.powi(3)),
        m.map(|m| 3.0 * m * omega),
    )
}

/// The drives of the arms: a [`JointPid`] per arm for position commands, plus the torque that
/// held the arm at rest at `q₀` before the run (`g(q₀)`: the state the loops' integrators had
/// when the experiment started — without it the arms would first sag under gravity until the
/// integral builds up).
#[derive(Debug, Clone)]
pub struct Drives {
    pub pid: Vec<JointPid>,
    pub hold: Vec<DVector<f64>>,
    q_r: Vec<DVector<f64>>,
    q: Vec<DVector<f64>>,
}

impl Drives {
    /// Axis loops of bandwidth `omega` (rad/s) for the arms at rest at their `q0`; `None` if the
    /// gains are not positive (a non-positive `omega`).
    pub fn new(arms: &[ArmPlant], omega: f64) -> Option<Self> {
        let pid = arms
            .iter()
            .map(|a| servo_gains(&a.model, a.q0.as_slice(), omega))
            .collect::<Option<Vec<_>>>()?;
        let hold: Vec<DVector<f64>> = arms
            .iter()
            .map(|a| {
                let mut ws = Workspace::new(&a.model);
                gravity(&a.model, &mut ws, a.q0.as_slice()).clone()
            })
            .collect();
        let zeros = || hold.iter().map(|h| DVector::zeros(h.len())).collect();
        Some(Self {
            pid,
            q_r: zeros(),
            q: zeros(),
            hold,
        })
    }

    /// The torques of one 1 ms slice of the axis loops, into `tau` (one vector per arm): a
    /// torque command as it is; a position command against `q_r = q − lag·q̇` (`lag`: time left
    /// until the command's `q` is due), from the resolvers (`truth` quantised by `quantum`) and
    /// the joint velocities.
    pub fn slice(
        &mut self,
        cmd: &Command,
        lag: f64,
        truth: &Truth,
        quantum: Option<f64>,
        tau: &mut [DVector<f64>],
    ) {
        let dt = 1.0 / AXIS_LOOP_RATE_HZ;
        for (k, tau) in tau.iter_mut().enumerate() {
            match &cmd.arms[k] {
                ArmCommand::Torque(t) => tau.copy_from(t),
                ArmCommand::Position { q, qd } => {
                    self.q_r[k].copy_from(q);
                    self.q_r[k].axpy(-lag, qd, 1.0);
                    self.q[k].copy_from(&truth.q[k]);
                    if let Some(quantum) = quantum {
                        self.q[k].apply(|v| *v = (*v / quantum).round() * quantum);
                    }
                    self.pid[k].torque(
                        self.q_r[k].as_slice(),
                        qd.as_slice(),
                        self.q[k].as_slice(),
                        truth.qd[k].as_slice(),
                        dt,
                        tau.as_mut_slice(),
                    );
                    *tau += &self.hold[k];
                }
            }
        }
    }
}
