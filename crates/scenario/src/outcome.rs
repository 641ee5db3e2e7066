//! What a run produces and what its observers see: the outcome of a variant (common figures,
//! the steady state of a regulation run, the figures of a kinematic run), the control tick
//! handed to logs and progress bars, and why a run stopped.

use control::controller::MAX_ARMS;
use control::{ControlError, Telemetry};
use cooperative::Grasp;
use cooperative::internal_wrench::internal_wrench;
use cooperative::planar::PlanarCooperative;
use cooperative::virtual_stick::stick_wrench;
use nalgebra::{Vector3, Vector6};
use ports::Measurement;
use serde::Serialize;
use sim::{Divergence, Truth};

use crate::InputError;
use crate::spec::{ControllerKind, ObjectKind, PlantKind};

/// Why a run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad input found while setting up (exit code 2).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The simulation diverged (exit code 3).
    #[error("{variant}: {divergence}")]
    Diverged {
        variant: String,
        divergence: Divergence,
    },
    /// The controller refused a state (a singular Jacobian for a law that needs J⁻¹, …).
    #[error("{variant}: controller at t = {time:.4} s: {error}")]
    Control {
        variant: String,
        time: f64,
        error: ControlError,
    },
    /// An analysis of the run could not be completed (exit code 1).
    #[error("{variant}: {reason}")]
    Analysis { variant: String, reason: String },
    /// The observer of the ticks stopped the run (its log could not be written, …) at `time`;
    /// the observer knows why.
    #[error("{variant}: stopped by its observer at t = {time:.4} s")]
    Stopped { variant: String, time: f64 },
}

/// The components of an internal wrench in W: six for two arms (`[f; μ]` of `h_int`), 6(K − 1)
/// for `K` arms — arm 2's excess `[f; μ]`, then arm 3's, … ([`control::grasp`]). Written as a
/// list of its entries; it reads as a slice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalComponents {
    values: [f64; 6 * (MAX_ARMS - 1)],
    len: usize,
}

impl InternalComponents {
    /// The components `values` (6(K − 1) of them, `K ≤ MAX_ARMS`).
    pub fn of(values: &[f64]) -> Self {
        let mut out = Self {
            values: [0.0; 6 * (MAX_ARMS - 1)],
            len: values.len(),
        };
        out.values[..values.len()].copy_from_slice(values);
        out
    }
}

impl InternalComponents {
    /// The first six: the internal wrench `h_int` of two arms (4.25), arm 2's excess of more.
    pub fn pair(&self) -> Vector6<f64> {
        Vector6::from_column_slice(&self.values[..6])
    }
}

impl Default for InternalComponents {
    /// Two arms' six zeros.
    fn default() -> Self {
        Self::of(&[0.0; 6])
    }
}

impl std::ops::Deref for InternalComponents {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

impl std::ops::DerefMut for InternalComponents {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.values[..self.len]
    }
}

impl Serialize for InternalComponents {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

/// Steady-state quantities (means over the final window). Planar quantities are in the
/// thesis' planar frame (`x = +y_W`, `y = +z_W`); compression is negative. A cell without a
/// planar set-up (three arms or more) has no planar quantities: they are zero and not written.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Steady {
    /// `h_int = V† h` at the object centre, W: `[f; μ]`, from the true wrenches; for `K` arms
    /// the 6(K − 1) components of [`InternalComponents`].
    pub internal_force_world: InternalComponents,
    /// `[f_x, f_y, μ_z]` of `h_int` in the planar frame.
    pub internal_force_planar: [f64; 3],
    /// `[x, y, ϑ]` errors of the absolute variables (6.1)–(6.3).
    pub absolute_error: [f64; 3],
    /// `[x, y, ϑ]` errors of the relative variables.
    pub relative_error: [f64; 3],
    /// `q_d − q` of joints 2, 3, 5 of arm 1 then arm 2 (joint-space laws).
    pub joint_error: [f64; 6],
    /// No planar set-up: the planar quantities are not written.
    pub no_plane: bool,
}

impl Serialize for Steady {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut out = s.serialize_struct("Steady", if self.no_plane { 1 } else { 5 })?;
        out.serialize_field("internal_force_world", &self.internal_force_world)?;
        if !self.no_plane {
            out.serialize_field("internal_force_planar", &self.internal_force_planar)?;
            out.serialize_field("absolute_error", &self.absolute_error)?;
            out.serialize_field("relative_error", &self.relative_error)?;
            out.serialize_field("joint_error", &self.joint_error)?;
        }
        out.end()
    }
}

impl Steady {
    /// Entries of [`Self::flat`]: `internal_force_world`, `internal_force_planar`,
    /// `absolute_error`, `relative_error`, `joint_error`, one after the other.
    pub(crate) const LEN: usize = 21;
    /// Where [`Self::flat`] holds `internal_force_planar`.
    pub(crate) const PLANAR_FORCE: std::ops::Range<usize> = 6..9;
    /// Where [`Self::flat`] holds the absolute and relative task errors.
    pub(crate) const TASK_ERRORS: std::ops::Range<usize> = 9..15;

    /// The figures as one vector (for the window's sums).
    pub(crate) fn flat(&self) -> [f64; Self::LEN] {
        let mut v = [0.0; Self::LEN];
        let parts: [&[f64]; 5] = [
            &self.internal_force_world,
            &self.internal_force_planar,
            &self.absolute_error,
            &self.relative_error,
            &self.joint_error,
        ];
        let mut at = 0;
        for p in parts {
            v[at..at + p.len()].copy_from_slice(p);
            at += p.len();
        }
        v
    }

    /// The figures of a vector of [`Self::flat`]'s layout.
    pub(crate) fn from_flat(v: &[f64]) -> Self {
        let mut s = Self::default();
        let mut at = 0;
        for p in [
            &mut s.internal_force_world[..],
            &mut s.internal_force_planar[..],
            &mut s.absolute_error[..],
            &mut s.relative_error[..],
            &mut s.joint_error[..],
        ] {
            p.copy_from_slice(&v[at..at + p.len()]);
            at += p.len();
        }
        s
    }
}

/// Whether a regulation run settled, planar or spatial alike: over the steady-state window each
/// internal component (`force`: its mean, standard deviation and drift) varies by less than 1 %
/// of its mean, or 0.5 N (N·m), and each task error (`errors`: its mean and drift) drifts by less
/// than 1 % of its value, or 1e-4 m (rad).
pub(crate) fn regulation_settled(
    force: (&[f64], &[f64], &[f64]),
    errors: (&[f64], &[f64]),
) -> bool {
    let (mean, std, drift) = force;
    let steady = mean.iter().zip(std).zip(drift).all(|((m, s), d)| {
        let tol = (0.01 * m.abs()).max(0.5);
        *s < tol && d.abs() < tol
    });
    let (mean, drift) = errors;
    steady
        && mean
            .iter()
            .zip(drift)
            .all(|(m, d)| d.abs() < (0.01 * m.abs()).max(1e-4))
}

/// Root mean square and peak of a magnitude over a window.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct RmsPeak {
    pub rms: f64,
    pub peak: f64,
}

/// Running sums of [`RmsPeak`].
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RmsPeakSum {
    sum_sq: f64,
    peak: f64,
    n: usize,
}

impl RmsPeakSum {
    pub(crate) fn add(&mut self, x: f64) {
        self.sum_sq += x * x;
        self.peak = self.peak.max(x.abs());
        self.n += 1;
    }

    pub(crate) fn figures(&self) -> RmsPeak {
        RmsPeak {
            rms: (self.sum_sq / self.n.max(1) as f64).sqrt(),
            peak: self.peak,
        }
    }
}

/// Figures of a planar run *during* its motion (the control ticks after the first, up to the
/// end of the last phase), not only at the steady state: how well the law tracks and what internal force the
/// motion costs. Planar frame; angles in rad (`2 asin` of the errors (6.2)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct MotionFigures {
    /// Length of the window, s.
    pub window_s: f64,
    /// `|p_a,d − p_a|`, m.
    pub absolute_position_error: RmsPeak,
    /// `|ϑ_a,d − ϑ_a|`.
    pub absolute_orientation_error: RmsPeak,
    /// `|p_r,d − p_r|`, m.
    pub relative_position_error: RmsPeak,
    /// `|ϑ_r,d − ϑ_r|`.
    pub relative_orientation_error: RmsPeak,
    /// `|[f_x, f_y]|` of the true internal wrench, N.
    pub internal_force: RmsPeak,
    /// `|μ_z|` of the true internal wrench, N·m.
    pub internal_moment: RmsPeak,
    /// `|m a_C|` of the object (its true mass, the acceleration of the midpoint of the true end
    /// effectors by second differences), N: the external force the motion needs.
    pub inertial_force: RmsPeak,
    /// `|h_ext − g_e − m a_C|` of the true external force at `C` (`g_e` the weight held up), N:
    /// what the grasp's resultant misses of Newton's law (0 for a rigid object up to the
    /// differences' error; a compliant object's spring is massless).
    pub external_residual: RmsPeak,
}

/// Running sums over a run's steady-state window (the ticks from `start` on) of a sample vector:
/// its mean, its drift (last minus first value) and the spread of the entries `spread` — from
/// the sums of their deviations from their first value and of their squares, the variance
/// without the cancellation of `E[x²] − E[x]²` (which, at 400 N, leaves a few µN of rounding as
/// "standard deviation").
#[derive(Debug, Clone)]
pub(crate) struct WindowSums {
    start: usize,
    sum: Vec<f64>,
    first: Option<Vec<f64>>,
    last: Vec<f64>,
    spread: Vec<usize>,
    dev: Vec<f64>,
    dev_sq: Vec<f64>,
}

impl WindowSums {
    /// The last `window` s of a run of `ticks` control periods of `period` s, samples of `len`
    /// entries, the spread of the entries `spread`.
    pub(crate) fn new(
        ticks: usize,
        window: f64,
        period: f64,
        len: usize,
        spread: &[usize],
    ) -> Self {
        Self {
            start: ticks.saturating_sub((window / period).round() as usize),
            sum: vec![0.0; len],
            first: None,
            last: vec![0.0; len],
            spread: spread.to_vec(),
            dev: vec![0.0; spread.len()],
            dev_sq: vec![0.0; spread.len()],
        }
    }

    /// The first tick of the window.
    pub(crate) fn start(&self) -> usize {
        self.start
    }

    /// Adds the sample `v` of tick `tick` (ignored before the window).
    pub(crate) fn add(&mut self, tick: usize, v: &[f64]) {
        if tick < self.start {
            return;
        }
        self.sum.iter_mut().zip(v).for_each(|(s, x)| *s += x);
        let first = self.first.get_or_insert_with(|| v.to_vec());
        for (j, &k) in self.spread.iter().enumerate() {
            let d = v[k] - first[k];
            self.dev[j] += d;
            self.dev_sq[j] += d * d;
        }
        self.last.copy_from_slice(v);
    }

    /// Ticks in the window of a run of `ticks` (at least 1).
    fn count(&self, ticks: usize) -> f64 {
        (ticks - self.start).max(1) as f64
    }

    pub(crate) fn mean(&self, ticks: usize) -> Vec<f64> {
        let n = self.count(ticks);
        self.sum.iter().map(|s| s / n).collect()
    }

    /// Last minus first value (the last value when the window saw no tick).
    pub(crate) fn drift(&self) -> Vec<f64> {
        let first = self.first.as_deref().unwrap_or_default();
        self.last
            .iter()
            .zip(first.iter().chain(std::iter::repeat(&0.0)))
            .map(|(l, f)| l - f)
            .collect()
    }

    /// Standard deviation of each of the `spread` entries, in their order.
    pub(crate) fn std(&self, ticks: usize) -> Vec<f64> {
        let n = self.count(ticks);
        self.dev
            .iter()
            .zip(&self.dev_sq)
            .map(|(d, d2)| {
                let mean_dev = d / n;
                (d2 / n - mean_dev * mean_dev).max(0.0).sqrt()
            })
            .collect()
    }
}

/// What one run produced: what every kind of run reports, then the figures of its own kind
/// ([`Figures`]: a regulation run's steady state beside the predictor's, a kinematic run's
/// errors — no kind carries fields it has not measured).
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    pub name: String,
    pub description: String,
    /// The controller's kind.
    pub space: ControllerKind,
    pub object: ObjectKind,
    pub plant: PlantKind,
    /// Whether the run settled, by its kind's rule (regulation: over the window the internal
    /// force varies by less than 1 % of its mean, or 0.5 N, and the absolute and relative errors
    /// drift by less than 1 % of their value, or 1e-4 m, rad; kinematic: the task error and the
    /// axis loops' error small over the window).
    pub settled: bool,
    pub sensor_saturated: bool,
    /// Per arm: control periods with a torque saturated.
    pub torque_saturations: Vec<u64>,
    /// The largest value of each runaway check over the run (its limits: `plant.runaway`).
    pub runaway_peaks: sim::runaway::RunawayPeaks,
    pub sim_time_s: f64,
    /// Wall-clock time (varies from run to run).
    pub wall_time_s: f64,
    #[serde(flatten)]
    pub figures: Figures,
}

/// The figures of one kind of run (written into `summary.json` beside the common fields).
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum Figures {
    /// Planar regulation: the steady state, and the figures of the motion (when the task moves).
    Planar {
        #[serde(flatten)]
        regulation: Regulation,
        #[serde(skip_serializing_if = "Option::is_none")]
        motion: Option<MotionFigures>,
    },
    /// Spatial regulation (`arms = "whole"`): the steady state (its planar entries the
    /// projections on the thesis' plane), the 6-D errors, the six components' spread, the
    /// predictor's state.
    Spatial {
        #[serde(flatten)]
        regulation: Regulation,
        spatial: Box<SpatialFigures>,
    },
    /// Kinematic control: errors, singular values, manipulability.
    Kinematic { kinematic: Box<KinematicOutcome> },
}

/// What a regulation run measured at its steady state, beside the predictor's equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Regulation {
    /// The filtering constant α of the law (1 for the laws without filtering).
    pub alpha: f64,
    pub force_loop: bool,
    pub steady_state: Steady,
    /// Last value minus first value over the steady-state window.
    pub drift: Steady,
    /// Standard deviation of the planar internal force `[f_x, f_y, μ_z]` over the window.
    pub window_std: [f64; 3],
    pub predicted: Steady,
}

impl Outcome {
    /// The outcome of the run of `spec` that ended on `plant` (its truth and runaway peaks), with
    /// its kind's `figures` (the wall clock is the caller's to stamp).
    pub(crate) fn of_run(
        spec: &crate::spec::RunSpec,
        plant: &dyn sim::Plant,
        settled: bool,
        sensor_saturated: bool,
        figures: Figures,
    ) -> Self {
        let truth = plant.truth();
        Self {
            name: spec.name.clone(),
            description: spec.description.clone(),
            space: spec.controller.kind,
            object: spec.object.kind(),
            plant: spec.plant.kind,
            settled,
            sensor_saturated,
            torque_saturations: truth.torque_saturations.clone(),
            runaway_peaks: plant.core().runaway.peaks,
            sim_time_s: truth.time,
            wall_time_s: 0.0,
            figures,
        }
    }

    /// A regulation run's steady state and prediction (planar or spatial).
    pub fn regulation(&self) -> Option<&Regulation> {
        match &self.figures {
            Figures::Planar { regulation, .. } | Figures::Spatial { regulation, .. } => {
                Some(regulation)
            }
            Figures::Kinematic { .. } => None,
        }
    }

    /// A planar run's figures of the motion.
    pub fn motion(&self) -> Option<&MotionFigures> {
        match &self.figures {
            Figures::Planar { motion, .. } => motion.as_ref(),
            _ => None,
        }
    }

    /// A spatial run's 6-D figures.
    pub fn spatial(&self) -> Option<&SpatialFigures> {
        match &self.figures {
            Figures::Spatial { spatial, .. } => Some(spatial),
            _ => None,
        }
    }

    /// A kinematic run's figures.
    pub fn kinematic(&self) -> Option<&KinematicOutcome> {
        match &self.figures {
            Figures::Kinematic { kinematic } => Some(kinematic),
            _ => None,
        }
    }
}

/// One control tick, for logs and progress.
pub struct Tick<'a> {
    pub time: f64,
    pub measurement: &'a Measurement,
    pub telemetry: &'a Telemetry,
    pub truth: &'a Truth,
    /// Planar runs: the planar reference. Kinematic and spatial runs hand the cell's planar
    /// start, which the log's `/reference` then holds throughout; `None` on a cell without a
    /// planar set-up (three arms or more).
    pub reference: Option<&'a PlanarCooperative>,
    /// Kinematic runs: the CLIK reference of this tick.
    pub spatial_reference: Option<&'a control::clik::ClikReference>,
    pub command: &'a ports::Command,
    /// The true internal wrench (W, [`internal_world`]): 6(K − 1) components.
    pub internal_world: InternalComponents,
}

/// Figures of one phase (or of the final hold, `index = None`).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PhaseFigures {
    pub index: Option<usize>,
    pub start_s: f64,
    pub end_s: f64,
    pub secondary_task: bool,
    /// Manipulability of the absolute position at the first and last tick and its mean.
    pub manipulability_start: f64,
    pub manipulability_end: f64,
    pub manipulability_mean: f64,
    /// Largest `|e_t|` (12-vector) of (3.3)–(3.4).
    pub max_task_error: f64,
    /// Largest |q_r − q| over the joints of both arms (rad; the slide in m).
    pub max_servo_error: f64,
}

/// What a kinematic run measured (in `summary.json` under `kinematic`).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct KinematicOutcome {
    /// Joint positions at the start: arm 1's six joints, arm 2's slide (m) and six joints.
    pub q_start: Vec<Vec<f64>>,
    /// `max(|e_a|, |e_r|)` of the start solve against the file's `start.pose`.
    pub start_residual: f64,
    /// The cooperative pose at the start: `p_a`, `R_a` (rotation vector), `p_r¹`, `R_r¹`.
    pub start_p_a: [f64; 3],
    pub start_rot_a: [f64; 3],
    pub start_p_r1: [f64; 3],
    pub start_rot_r1: [f64; 3],
    /// Largest `|e_t|` over the run, and its position and orientation parts.
    pub max_task_error: f64,
    pub max_position_error: f64,
    pub max_orientation_error: f64,
    pub final_task_error: f64,
    /// Largest |q_r − q| of a revolute joint (rad) and of the slide (m) over the run.
    pub max_servo_error: f64,
    pub max_slide_servo_error: f64,
    /// The same over the final steady-state window.
    pub final_servo_error: f64,
    /// Largest |q̇| asked by the CLIK of a revolute joint (rad/s) and of the slide (m/s).
    pub max_joint_speed: f64,
    pub max_slide_speed: f64,
    /// Largest measured |q̇| of a revolute joint (rad/s).
    pub max_measured_joint_speed: f64,
    /// Exact smallest singular value of each `J_i` at the start, and its minimum over the run.
    pub sigma_min_start: Vec<f64>,
    pub sigma_min_min: Vec<f64>,
    /// On-line estimates `[σ̂_m, σ̂_{m−1}]` at the start, and the worst |σ̂_m − σ_m| over the run.
    pub sigma_estimate_start: Vec<[f64; 2]>,
    pub max_sigma_estimate_error: f64,
    /// Largest damping λ of (3.11), per arm.
    pub max_damping: Vec<f64>,
    pub manipulability_start: f64,
    pub manipulability_final: f64,
    pub manipulability_min: f64,
    pub phases: Vec<PhaseFigures>,
    /// The axis-loop gains `K_p`, `K_i`, `K_d` per arm.
    pub servo_kp: Vec<Vec<f64>>,
    pub servo_ki: Vec<Vec<f64>>,
    pub servo_kd: Vec<Vec<f64>>,
}

/// What a spatial regulation run (`arms = "whole"`, [`crate::spatial`]) measured beside the common [`Steady`] figures (whose planar
/// entries are the projections of these on the thesis' plane). Means over the final window.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SpatialFigures {
    /// `[e_a; e_r]` of (5.12)–(5.15) (W; orientation parts the quaternion errors' vectors);
    /// for `K` arms `[e_a; e_r,2; …; e_r,K]` (6K entries).
    pub task_error: Vec<f64>,
    /// `q_d − q` of the `N` joints of arm 1, then arm 2, … (rad; `KN` entries).
    pub joint_error: Vec<f64>,
    /// Standard deviation of each of the 6(K − 1) internal components (W) over the window.
    pub window_std: Vec<f64>,
    /// The predictor's: joints (`KN`), task and joint errors, its residual.
    pub predicted_q: Vec<f64>,
    pub predicted_task_error: Vec<f64>,
    pub predicted_joint_error: Vec<f64>,
    pub predictor_residual: f64,
    pub predictor_iterations: usize,
    /// Root mean square and peak of each component of the true `h_int` (W) during the motion
    /// (the ticks after the first up to the end of the last phase): what the laws' tracking
    /// errors cost the object while it moves.
    pub motion_internal: Vec<RmsPeak>,
    /// A contact grasp: held, slipped or dropped, the pads' figures and the prediction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grasp: Option<crate::grasp::GraspFigures>,
}

/// `h_int = V† h` at the centroid of the end effectors (the midpoint of two), W, from the
/// plant's true wrenches (the sensors may saturate; their readings are what the controller
/// sees): for two arms (4.25), for `K` arms each arm's excess `W_k h_k − (1/K) Σ_j W_j h_j`,
/// arm 2's six components, then arm 3's, … ([`cooperative::n_arms`]).
pub fn internal_world(truth: &Truth) -> InternalComponents {
    if let [x1, x2] = truth.ee.as_slice() {
        let (p1, p2) = (x1.translation.vector, x2.translation.vector);
        let grasp = Grasp::from_positions(&p1, &p2, &(0.5 * (p1 + p2)));
        let mut stacked = cooperative::Vector12::zeros();
        stacked.fixed_rows_mut::<6>(0).copy_from(&truth.wrench[0]);
        stacked.fixed_rows_mut::<6>(6).copy_from(&truth.wrench[1]);
        return InternalComponents::of(internal_wrench(&grasp, &stacked).as_slice());
    }
    let k = truth.ee.len().min(MAX_ARMS);
    let c = truth.ee[..k]
        .iter()
        .map(|x| x.translation.vector)
        .sum::<Vector3<f64>>()
        / k as f64;
    let at_c: [Vector6<f64>; MAX_ARMS] = std::array::from_fn(|i| match i < k {
        true => stick_wrench(&(truth.ee[i].translation.vector - c), &truth.wrench[i]),
        false => Vector6::zeros(),
    });
    let share = at_c.iter().sum::<Vector6<f64>>() / k as f64;
    let mut out = InternalComponents::of(&[0.0; 6 * (MAX_ARMS - 1)][..6 * (k - 1)]);
    for (j, h) in at_c[1..k].iter().enumerate() {
        out[6 * j..6 * j + 6].copy_from_slice((h - share).as_slice());
    }
    out
}
