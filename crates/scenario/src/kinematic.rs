//! Kinematic control of the spatial cell (thesis §6.3, digest §10): the two arms with every
//! joint free (6 + 7 with the slide, no object), the CLIK of ch. 3 computing joint references
//! every 2 ms, and the C3G axis loops tracking them at 1 kHz.
//!
//! The loop of one control period `T = 2 ms`:
//! 1. the plant is sensed; the task gives the reference `{p_a,d, R_a,d, p_r,d¹, R_r,d¹}` and its
//!    rates at that instant ([`SpatialTask`]);
//! 2. the CLIK ([`control::clik::Clik`]) takes one step at its own state `q_k` and answers
//!    `Position { q: q_{k+1}, qd: q̇_k }` (Euler, `q_{k+1} = q_k + T q̇_k`);
//! 3. the plant-side servo ([`AxisLoops`]) then advances the plant by two 1 ms halves; before
//!    each half it reads the plant's joint state and updates the PID torques against the
//!    reference interpolated along the CLIK step, `q_r = q_k + q̇_k (t − t_k)`, `q̇_r = q̇_k`
//!    (the set-point interpolation of the axis controllers between two 2 ms set-points).
//!
//! The servo error reported in [`Telemetry::joint_error`] of each [`Tick`] is the error the
//! axis loop sees at the control instant, `q_r(t_k) − q(t_k) = q_k − q(t_k)` (the CLIK's own
//! telemetry would report `q_{k+1} − q(t_k)`, one period of lead `T q̇_k` on top).

use std::path::Path;
use std::time::Instant;

use control::clik::{Clik, ClikParams, ClikReference, SpatialArm};
use control::damped_least_squares::DampingSchedule;
use control::position_loop::{AXIS_LOOP_RATE_HZ, JointPid};
use control::{ControlError, Controller, Telemetry};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};
use ports::{ArmCommand, ArmMeasurement, CONTROL_PERIOD, Measurement};
use robot::{JointKind, Model, Workspace, crba, gravity, lock_joints};
use serde::Serialize;
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ArmPlant, ObjectModel, Plant, PlantConfig, Timing};

use crate::InputError;
use crate::cell::Cell;
use crate::run::{Outcome, RunError, Steady, Tick};
use crate::spec::{CooperativePoseSpec, KinematicSpec, PlantKind, RunSpec};
use crate::task::quintic;

/// One phase of a spatial task (see [`crate::spec::SpatialPhaseSpec`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialPhase {
    pub duration: f64,
    /// `Δp_a`, W.
    pub p_a: Vector3<f64>,
    /// Rotation vector of the absolute frame, W axes: `R_a,d = Rot(s·rot_a) R_a,0`.
    pub rot_a: Vector3<f64>,
    /// `Δp_r¹`, frame 1.
    pub p_r: Vector3<f64>,
    /// Rotation vector of the relative frame, frame-1 axes: `R_r,d¹ = Rot(s·rot_r) R_r,0¹`.
    pub rot_r: Vector3<f64>,
    /// Redundancy resolution (3.8)–(3.9) during this phase.
    pub secondary_task: bool,
}

/// A spatial task: the start `{p_a, R_a}` (W), `{p_r¹, R_r¹}` (frame 1) and phases run one
/// after the other with the quintic time law, then held.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialTask {
    pub absolute: Isometry3<f64>,
    pub relative: Isometry3<f64>,
    pub phases: Vec<SpatialPhase>,
}

impl SpatialTask {
    /// The reference at time `t` and the phase in progress (`None` once every phase is over).
    /// A phase owns `[t₀, t₀ + duration)`.
    pub fn at(&self, t: f64) -> (ClikReference, Option<usize>) {
        let mut p_a = self.absolute.translation.vector;
        let mut r_a = self.absolute.rotation;
        let mut p_r = self.relative.translation.vector;
        let mut r_r = self.relative.rotation;
        let mut twist = Vector6::zeros();
        let mut rate = Vector6::zeros();
        let mut active = None;
        let mut t0 = 0.0;
        for (k, ph) in self.phases.iter().enumerate() {
            let (s, ds) = if t >= t0 + ph.duration {
                (1.0, 0.0)
            } else if t < t0 {
                (0.0, 0.0)
            } else {
                active = Some(k);
                quintic((t - t0) / ph.duration)
            };
            p_a += ph.p_a * s;
            r_a = UnitQuaternion::from_scaled_axis(ph.rot_a * s) * r_a;
            p_r += ph.p_r * s;
            r_r = UnitQuaternion::from_scaled_axis(ph.rot_r * s) * r_r;
            if active == Some(k) {
                let k = ds / ph.duration;
                twist.fixed_rows_mut::<3>(0).copy_from(&(ph.p_a * k));
                twist.fixed_rows_mut::<3>(3).copy_from(&(ph.rot_a * k));
                rate.fixed_rows_mut::<3>(0).copy_from(&(ph.p_r * k));
                rate.fixed_rows_mut::<3>(3).copy_from(&(ph.rot_r * k));
            }
            t0 += ph.duration;
        }
        (
            ClikReference {
                absolute: Isometry3::from_parts(Translation3::from(p_a), r_a),
                absolute_twist: twist,
                relative: Isometry3::from_parts(Translation3::from(p_r), r_r),
                relative_rate: rate,
            },
            active,
        )
    }

    /// When the last phase ends, s.
    pub fn motion_time(&self) -> f64 {
        self.phases.iter().map(|p| p.duration).sum()
    }

    /// Whether the secondary task is on at `t` (never during the final hold).
    pub fn secondary_task(&self, t: f64) -> bool {
        self.at(t).1.is_some_and(|k| self.phases[k].secondary_task)
    }
}

/// The spatial set-up of a kinematic run: both full models placed in the cell, the CLIK
/// parameters, the start and the task.
#[derive(Debug, Clone)]
pub struct KinematicSetup {
    pub arms: [SpatialArm; 2],
    /// (3.8) without the secondary term (`redundancy_gain = None`).
    pub params: ClikParams,
    /// `k_c` of the phases with the secondary task.
    pub k_c: f64,
    pub q0: [DVector<f64>; 2],
    /// Residual `max(|e_a|, |e_r|)` of the start solve against the file's `start.pose` (0
    /// without one).
    pub start_residual: f64,
    pub task: SpatialTask,
    pub servo_bandwidth: f64,
}

fn pose_of(p: &CooperativePoseSpec) -> (Isometry3<f64>, Isometry3<f64>) {
    (
        Isometry3::from_parts(
            Translation3::from(Vector3::from(p.p_a)),
            UnitQuaternion::from_scaled_axis(Vector3::from(p.rot_a)),
        ),
        Isometry3::from_parts(
            Translation3::from(Vector3::from(p.p_r)),
            UnitQuaternion::from_scaled_axis(Vector3::from(p.rot_r)),
        ),
    )
}

/// Solves joint positions reaching `{absolute, relative}` from `seed` by CLIK (gain 50 1/s,
/// damped least squares, 10 s of iterations), with arm 2's first joint (the slide) locked at
/// its seed value. Returns the joints and the residual `max(|e_a|, |e_r|)` of (3.3)–(3.4).
pub fn solve_start(
    arms: &[SpatialArm; 2],
    seed: &[DVector<f64>; 2],
    absolute: &Isometry3<f64>,
    relative: &Isometry3<f64>,
) -> Result<([DVector<f64>; 2], f64), ControlError> {
    let slide = seed[1][0];
    let locked = lock_joints(&arms[1].model, &[(0, slide)])?;
    let sub = [arms[0].clone(), SpatialArm::new(locked, arms[1].base)?];
    let params = ClikParams {
        k: 50.0,
        redundancy_gain: None,
        damping: Some(DampingSchedule::THESIS),
        period: CONTROL_PERIOD,
    };
    let q2 = DVector::from_iterator(seed[1].len() - 1, seed[1].iter().skip(1).copied());
    let mut c = Clik::new(sub, params, [seed[0].clone(), q2])?;
    c.set_reference(ClikReference::fixed(*absolute, *relative));
    for _ in 0..5000 {
        c.step()?;
    }
    let [e_a, e_r] = c.task_error();
    let mut q2 = vec![slide];
    q2.extend(c.q()[1].iter());
    Ok((
        [c.q()[0].clone(), DVector::from_vec(q2)],
        e_a.norm().max(e_r.norm()),
    ))
}

impl KinematicSetup {
    pub fn new(spec: &RunSpec, cell: &Cell, file: &Path) -> Result<Self, InputError> {
        let at = |field: &str| format!("variants (`{}`).{field}", spec.name);
        let bad = |field: &str, why: String| InputError::new(file, at(field), why);
        let kin: &KinematicSpec = spec
            .kinematic
            .as_ref()
            .ok_or_else(|| bad("kinematic", "missing".into()))?;
        let arms = [0, 1].map(|k| {
            let a = &cell.arms[k];
            SpatialArm {
                model: a.model.clone(),
                base: a.base,
                ee: a.ee_frame,
            }
        });
        let seed = [&kin.start.q_arm1, &kin.start.q_arm2];
        for (k, (q, arm)) in seed.iter().zip(&arms).enumerate() {
            if q.len() != arm.model.dof() {
                return Err(bad(
                    &format!("kinematic.start.q_arm{}", k + 1),
                    format!(
                        "`{}` has {} joints, got {}",
                        arm.model.name,
                        arm.model.dof(),
                        q.len()
                    ),
                ));
            }
        }
        let seed = seed.map(|q| DVector::from_column_slice(q));
        let (q0, start_residual) = match &kin.start.pose {
            None => (seed, 0.0),
            Some(p) => {
                let (a, r) = pose_of(p);
                solve_start(&arms, &seed, &a, &r)
                    .map_err(|e| bad("kinematic.start.pose", e.to_string()))?
            }
        };
        for (k, arm) in arms.iter().enumerate() {
            for (j, &v) in arm.model.joints.iter().zip(q0[k].iter()) {
                if !(v >= j.limits.lower && v <= j.limits.upper) {
                    return Err(bad(
                        "kinematic.start",
                        format!(
                            "the start puts {} {} at {v:.6}, outside its limits [{}, {}]",
                            cell.arms[k].name, j.name, j.limits.lower, j.limits.upper
                        ),
                    ));
                }
            }
        }
        let params = ClikParams {
            k: kin.k,
            redundancy_gain: None,
            damping: kin.damped.then_some(DampingSchedule {
                epsilon: kin.epsilon,
                lambda_max: kin.lambda_max,
            }),
            period: CONTROL_PERIOD,
        };
        let clik = Clik::new(arms.clone(), params, q0.clone())
            .map_err(|e| bad("kinematic", e.to_string()))?;
        let (absolute, relative) = clik.cooperative_pose();
        let phases = kin
            .phases
            .iter()
            .map(|p| SpatialPhase {
                duration: p.duration,
                p_a: p.p_a.into(),
                rot_a: p.rot_a.into(),
                p_r: p.p_r.into(),
                rot_r: p.rot_r.into(),
                secondary_task: p.secondary_task,
            })
            .collect();
        Ok(Self {
            arms,
            params,
            k_c: kin.k_c,
            q0,
            start_residual,
            task: SpatialTask {
                absolute,
                relative,
                phases,
            },
            servo_bandwidth: kin.servo_bandwidth,
        })
    }

    /// The CLIK at joints `q`, with or without the secondary task.
    pub fn clik(&self, q: [DVector<f64>; 2], secondary: bool) -> Result<Clik, ControlError> {
        let params = ClikParams {
            redundancy_gain: secondary.then_some(self.k_c),
            ..self.params
        };
        Clik::new(self.arms.clone(), params, q)
    }

    /// The plant configuration: both full models with their URDF collision geometry (Rapier
    /// then sees self-contacts between non-adjacent links), no object, at rest at the start.
    pub fn plant_config(&self, spec: &RunSpec, cell: &Cell) -> PlantConfig {
        let arms = [0, 1].map(|k| {
            let a = &cell.arms[k];
            ArmPlant {
                name: a.name.clone(),
                model: a.model.clone(),
                base: a.base,
                ee_frame: a.ee_frame,
                q0: self.q0[k].clone(),
                urdf: Some(a.urdf.clone()),
            }
        });
        let mut config = PlantConfig::new(arms, ObjectModel::None);
        config.timing = Timing {
            dt: spec.plant.dt,
            substeps: spec.plant.substeps,
        };
        config.friction = spec.plant.friction;
        config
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
/// the slide). With ω = 50 rad/s (the scenario files) and the 1 kHz loop, `ω T = 0.05`: the sampled loop stays
/// within a few per cent of the continuous design, and it stays stable (spectral radius < 1)
/// for inertias from a quarter to four times `M_jj(q₀)` — the variation over the workspace and
/// the couplings the decoupled design neglects (checked in `tests/kinematic.rs`). With
/// `q̇_r` fed forward through the `K_d` term, the tracking error of the smooth CLIK references is
/// `≈ (m q̈_r + friction) / K_p`, largest on the light wrist axes against their Coulomb friction
/// (≈ 3e-3 rad); the integral takes up gravity and friction.
pub fn servo_gains(model: &Model, q0: &[f64], omega: f64) -> Result<JointPid, ControlError> {
    let mut ws = Workspace::new(model);
    let m = crba(model, &mut ws, q0).diagonal();
    JointPid::new(
        m.map(|m| 3.0 * m * omega * omega),
        m.map(|m| m * omega.powi(3)),
        m.map(|m| 3.0 * m * omega),
    )
}

/// The axis loops of both arms on the plant side: a [`JointPid`] per arm run every 1 ms on the
/// plant's joint state, plus the torque that held the arm at rest at `q₀` before the run
/// (`g(q₀)`: the state the loops' integrators had when the experiment started — without it the
/// arms would first sag under gravity until the integral builds up).
#[derive(Debug, Clone)]
pub struct AxisLoops {
    pub pid: [JointPid; 2],
    pub hold: [DVector<f64>; 2],
    tau: [DVector<f64>; 2],
    q_r: [DVector<f64>; 2],
}

impl AxisLoops {
    pub fn new(
        models: [&Model; 2],
        q0: &[DVector<f64>; 2],
        omega: f64,
    ) -> Result<Self, ControlError> {
        let mut pid = Vec::new();
        let mut hold = Vec::new();
        for k in 0..2 {
            pid.push(servo_gains(models[k], q0[k].as_slice(), omega)?);
            let mut ws = Workspace::new(models[k]);
            hold.push(gravity(models[k], &mut ws, q0[k].as_slice()).clone());
        }
        let [p1, p2]: [JointPid; 2] = pid.try_into().expect("two arms");
        let [h1, h2]: [DVector<f64>; 2] = hold.try_into().expect("two arms");
        let n = [h1.len(), h2.len()];
        Ok(Self {
            pid: [p1, p2],
            hold: [h1, h2],
            tau: n.map(DVector::zeros),
            q_r: n.map(DVector::zeros),
        })
    }

    /// One 1 ms step of the loops: torques against `q_r = q − lag·q̇` of the `Position` command
    /// (`lag` = time left until the command's `q` is due), from the measured joint state.
    pub fn torques(
        &mut self,
        cmd: &ports::Command,
        lag: f64,
        m: &Measurement,
    ) -> [&DVector<f64>; 2] {
        let dt = 1.0 / AXIS_LOOP_RATE_HZ;
        for k in 0..2 {
            let ArmCommand::Position { q, qd } = &cmd.arms[k] else {
                unreachable!("the CLIK commands positions")
            };
            self.q_r[k].copy_from(q);
            self.q_r[k].axpy(-lag, qd, 1.0);
            self.pid[k].torque(
                self.q_r[k].as_slice(),
                qd.as_slice(),
                m.arms[k].q.as_slice(),
                m.arms[k].qd.as_slice(),
                dt,
                self.tau[k].as_mut_slice(),
            );
            self.tau[k] += &self.hold[k];
        }
        [&self.tau[0], &self.tau[1]]
    }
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
    pub q_start: [Vec<f64>; 2],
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
    pub sigma_min_start: [f64; 2],
    pub sigma_min_min: [f64; 2],
    /// On-line estimates `[σ̂_m, σ̂_{m−1}]` at the start, and the worst |σ̂_m − σ_m| over the run.
    pub sigma_estimate_start: [[f64; 2]; 2],
    pub max_sigma_estimate_error: f64,
    /// Largest damping λ of (3.11), per arm.
    pub max_damping: [f64; 2],
    pub manipulability_start: f64,
    pub manipulability_final: f64,
    pub manipulability_min: f64,
    pub phases: Vec<PhaseFigures>,
    /// The axis-loop gains `K_p`, `K_i`, `K_d` per arm.
    pub servo_kp: [Vec<f64>; 2],
    pub servo_ki: [Vec<f64>; 2],
    pub servo_kd: [Vec<f64>; 2],
}

fn rotation_vector(q: &UnitQuaternion<f64>) -> [f64; 3] {
    q.scaled_axis().into()
}

/// Runs a kinematic variant (`controller.space = "kinematic"`).
pub fn run_kinematic(
    spec: &RunSpec,
    file: &Path,
    models_dir: &Path,
    on_tick: &mut dyn FnMut(&Tick),
) -> Result<Outcome, RunError> {
    let wall = Instant::now();
    let dir = file.parent().unwrap_or(Path::new("."));
    let cell = Cell::from_file(&dir.join(&spec.cell), models_dir)?;
    let setup = KinematicSetup::new(spec, &cell, file)?;
    let config = setup.plant_config(spec, &cell);
    let plant_error =
        |e: sim::PlantError| InputError::new(file, format!("variants (`{}`).plant", spec.name), e);
    let mut plant: Box<dyn Plant> = match spec.plant.kind {
        PlantKind::Rapier => Box::new(RapierPlant::new(&config).map_err(plant_error)?),
        PlantKind::Reference => Box::new(ReferencePlant::new(&config).map_err(plant_error)?),
    };
    let control_error = |time: f64, error: ControlError| RunError::Control {
        variant: spec.name.clone(),
        time,
        error,
    };
    let task = &setup.task;
    let mut secondary = task.secondary_task(0.0);
    let mut clik = setup
        .clik(setup.q0.clone(), secondary)
        .map_err(|e| control_error(0.0, e))?;
    let mut servo = AxisLoops::new(
        [&setup.arms[0].model, &setup.arms[1].model],
        &setup.q0,
        setup.servo_bandwidth,
    )
    .map_err(|e| control_error(0.0, e))?;
    let dofs = clik.dofs();
    let mut m = Measurement {
        time: 0.0,
        arms: dofs.map(ArmMeasurement::zeros),
    };
    let mut m_half = m.clone();
    let mut cmd = clik.new_command();
    let period = CONTROL_PERIOD;
    let half = 0.5 * period;
    let ticks = (spec.duration / period).round() as usize;
    let window_start = ticks.saturating_sub((spec.steady_state_window / period).round() as usize);
    let prismatic = |k: usize, j: usize| setup.arms[k].model.joints[j].kind == JointKind::Prismatic;

    let (a0, r0) = (task.absolute, task.relative);
    let mut out = KinematicOutcome {
        q_start: setup.q0.clone().map(|q| q.iter().copied().collect()),
        start_residual: setup.start_residual,
        start_p_a: a0.translation.vector.into(),
        start_rot_a: rotation_vector(&a0.rotation),
        start_p_r1: r0.translation.vector.into(),
        start_rot_r1: rotation_vector(&r0.rotation),
        sigma_min_min: [f64::INFINITY; 2],
        manipulability_min: f64::INFINITY,
        servo_kp: servo.pid.each_ref().map(|p| p.kp.iter().copied().collect()),
        servo_ki: servo.pid.each_ref().map(|p| p.ki.iter().copied().collect()),
        servo_kd: servo.pid.each_ref().map(|p| p.kd.iter().copied().collect()),
        ..KinematicOutcome::default()
    };
    let mut phase: Option<PhaseFigures> = None;
    let mut manip_sum = (0.0, 0usize);
    let mut telemetry = Telemetry::default();
    let mut window_task_max = 0.0f64;
    for tick in 0..ticks {
        plant.sense(&mut m);
        let (reference, active) = task.at(m.time);
        let want = active.is_some_and(|k| task.phases[k].secondary_task);
        if want != secondary {
            secondary = want;
            clik = setup
                .clik(clik.q().clone(), secondary)
                .map_err(|e| control_error(m.time, e))?;
        }
        clik.set_reference(reference);
        clik.update(&m, &mut cmd)
            .map_err(|e| control_error(m.time, e))?;
        telemetry.clone_from(clik.telemetry());
        // The servo error at this instant: q_k = q_{k+1} − T q̇_k against the measurement.
        let mut servo_max = 0.0f64;
        for (k, &n) in dofs.iter().enumerate() {
            let ArmCommand::Position { q, qd } = &cmd.arms[k] else {
                unreachable!("the CLIK commands positions")
            };
            for j in 0..n {
                let e = q[j] - period * qd[j] - m.arms[k].q[j];
                telemetry.joint_error[k][j] = e;
                if prismatic(k, j) {
                    out.max_slide_servo_error = out.max_slide_servo_error.max(e.abs());
                    out.max_slide_speed = out.max_slide_speed.max(qd[j].abs());
                } else {
                    servo_max = servo_max.max(e.abs());
                    out.max_joint_speed = out.max_joint_speed.max(qd[j].abs());
                    out.max_measured_joint_speed =
                        out.max_measured_joint_speed.max(m.arms[k].qd[j].abs());
                }
            }
        }
        out.max_servo_error = out.max_servo_error.max(servo_max);
        let t = &telemetry;
        let e_t = nalgebra::SVector::<f64, 12>::from_column_slice(&t.task_error);
        let e_norm = e_t.norm();
        let pos = e_t
            .fixed_rows::<3>(0)
            .norm()
            .max(e_t.fixed_rows::<3>(6).norm());
        let ori = e_t
            .fixed_rows::<3>(3)
            .norm()
            .max(e_t.fixed_rows::<3>(9).norm());
        out.max_task_error = out.max_task_error.max(e_norm);
        out.max_position_error = out.max_position_error.max(pos);
        out.max_orientation_error = out.max_orientation_error.max(ori);
        out.final_task_error = e_norm;
        if tick == 0 {
            out.sigma_min_start = t.sigma_min;
            out.sigma_estimate_start = t.sigma_estimate;
            out.manipulability_start = t.manipulability;
        } else {
            for i in 0..2 {
                out.max_sigma_estimate_error = out
                    .max_sigma_estimate_error
                    .max((t.sigma_estimate[i][0] - t.sigma_min[i]).abs());
            }
        }
        for i in 0..2 {
            out.sigma_min_min[i] = out.sigma_min_min[i].min(t.sigma_min[i]);
            out.max_damping[i] = out.max_damping[i].max(t.damping[i]);
        }
        out.manipulability_min = out.manipulability_min.min(t.manipulability);
        out.manipulability_final = t.manipulability;
        if tick >= window_start {
            out.final_servo_error = out.final_servo_error.max(servo_max);
            window_task_max = window_task_max.max(e_norm);
        }
        // Per-phase figures.
        if phase.as_ref().is_none_or(|p| p.index != active) {
            if let Some(mut p) = phase.take() {
                p.manipulability_mean = manip_sum.0 / manip_sum.1.max(1) as f64;
                out.phases.push(p);
            }
            manip_sum = (0.0, 0);
            phase = Some(PhaseFigures {
                index: active,
                start_s: m.time,
                secondary_task: secondary,
                manipulability_start: t.manipulability,
                ..PhaseFigures::default()
            });
        }
        if let Some(p) = phase.as_mut() {
            p.end_s = m.time;
            p.manipulability_end = t.manipulability;
            p.max_task_error = p.max_task_error.max(e_norm);
            p.max_servo_error = p.max_servo_error.max(servo_max);
            manip_sum.0 += t.manipulability;
            manip_sum.1 += 1;
        }
        on_tick(&Tick {
            time: m.time,
            measurement: &m,
            telemetry: &telemetry,
            truth: plant.truth(),
            reference: &cell.start,
            spatial_reference: Some(&reference),
            command: &cmd,
            internal_world: Vector6::zeros(),
        });
        // The axis loops: two 1 ms halves, each on the plant's joint state at its start.
        for h in 0..2 {
            let meas = if h == 0 {
                &m
            } else {
                plant.sense(&mut m_half);
                &m_half
            };
            let lag = period - half * h as f64;
            let torques = servo.torques(&cmd, lag, meas);
            plant
                .advance(torques, half)
                .map_err(|divergence| RunError::Diverged {
                    variant: spec.name.clone(),
                    divergence,
                })?;
        }
    }
    if let Some(mut p) = phase.take() {
        p.manipulability_mean = manip_sum.0 / manip_sum.1.max(1) as f64;
        out.phases.push(p);
    }
    if ticks == 0 {
        out.sigma_min_min = [0.0; 2];
        out.manipulability_min = 0.0;
    }
    // Settled: over the final window the task is met (|e_t| < 1e-4) and the axes sit on their
    // references (|q_r − q| < 1e-3 rad).
    let settled = ticks > 0 && window_task_max < 1e-4 && out.final_servo_error < 1e-3;
    let truth = plant.truth();
    Ok(Outcome {
        name: spec.name.clone(),
        description: spec.description.clone(),
        space: "kinematic",
        alpha: spec.controller.alpha,
        force_loop: false,
        object: "none",
        plant: match spec.plant.kind {
            PlantKind::Rapier => "rapier",
            PlantKind::Reference => "reference",
        },
        steady_state: Steady::default(),
        drift: Steady::default(),
        window_std: [0.0; 3],
        settled,
        predicted: Steady::default(),
        sensor_saturated: false,
        torque_saturations: truth.torque_saturations,
        sim_time_s: truth.time,
        wall_time_s: wall.elapsed().as_secs_f64(),
        kinematic: Some(out),
    })
}
