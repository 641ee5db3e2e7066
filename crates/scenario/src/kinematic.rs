//! Kinematic control of the spatial cell (thesis §6.3, digest §10): the two arms with every
//! joint free (6 + 7 with the slide, no object), the CLIK of ch. 3 computing joint references
//! every 2 ms, and the C3G axis loops tracking them at 1 kHz.
//!
//! The loop of one control period `T = 2 ms`:
//! 1. the plant is sensed; the task gives the reference `{p_a,d, R_a,d, p_r,d¹, R_r,d¹}` and its
//!    rates at that instant ([`SpatialTask`]);
//! 2. the CLIK ([`control::clik::Clik`]) takes one step at its own state `q_k` and answers
//!    `Position { q: q_{k+1}, qd: q̇_k }` (Euler, `q_{k+1} = q_k + T q̇_k`);
//! 3. the plant's drives ([`sim::Drives`]) then advance it by two 1 ms slices; before each they
//!    read the joint state and update the PID torques against the reference interpolated
//!    along the CLIK step, `q_r = q_k + q̇_k (t − t_k)`, `q̇_r = q̇_k` (the set-point
//!    interpolation of the axis controllers between two 2 ms set-points).
//!
//! The servo error reported in [`Telemetry::joint_error`] of each [`Tick`] ([`ClikTasked`]) is the error the
//! axis loop sees at the control instant, `q_r(t_k) − q(t_k) = q_k − q(t_k)` (the CLIK's own
//! telemetry would report `q_{k+1} − q(t_k)`, one period of lead `T q̇_k` on top).

use control::clik::{Clik, ClikParams, ClikReference, SpatialArm};
use control::damped_least_squares::DampingSchedule;
use control::{ControlError, Controller, Telemetry};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};
use ports::{ArmCommand, CONTROL_PERIOD, Command, Measurement};
use robot::{JointKind, lock_joints};
use sim::{ObjectModel, Plant, PlantConfig};

use crate::InputError;
use crate::cell::Cell;
use crate::closed_loop::ClosedLoop;
use crate::controllers::ResolvedController;
use crate::outcome::{Figures, KinematicOutcome, Outcome, PhaseFigures, RunError, Tick};
use crate::sampling::Sampling;
use crate::spec::{CooperativePoseSpec, RunSpec, SpatialTaskSpec};
use crate::task::quintic;
use crate::variant::Variant;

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
    /// Each grasp's move toward the object's centre, m (three arms or more).
    pub squeeze: f64,
    /// Redundancy resolution (3.8)–(3.9) during this phase.
    pub secondary_task: bool,
}

impl From<&crate::spec::SpatialPhaseSpec> for SpatialPhase {
    fn from(p: &crate::spec::SpatialPhaseSpec) -> Self {
        Self {
            duration: p.duration,
            p_a: p.p_a.into(),
            rot_a: p.rot_a.into(),
            p_r: p.p_r.into(),
            rot_r: p.rot_r.into(),
            squeeze: p.squeeze,
            secondary_task: p.secondary_task,
        }
    }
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

    /// How far each grasp has moved toward the object's centre at `t`, m (the phases'
    /// `squeeze` on the same quintic time law).
    pub fn squeeze_at(&self, t: f64) -> f64 {
        let mut t0 = 0.0;
        let mut squeeze = 0.0;
        for ph in &self.phases {
            let s = if t >= t0 + ph.duration {
                1.0
            } else if t < t0 {
                0.0
            } else {
                quintic((t - t0) / ph.duration).0
            };
            squeeze += ph.squeeze * s;
            t0 += ph.duration;
        }
        squeeze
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

/// The spatial set-up of a kinematic run: the full models placed in the cell (one per arm), the
/// CLIK parameters, the start and the task.
#[derive(Debug, Clone)]
pub struct KinematicSetup {
    pub arms: Vec<SpatialArm>,
    /// (3.8) without the secondary term (`redundancy_gain = None`).
    pub params: ClikParams,
    /// `k_c` of the phases with the secondary task.
    pub k_c: f64,
    pub q0: Vec<DVector<f64>>,
    /// Residual `max(|e_a|, |e_r|)` of the start solve against the file's `start.pose` (0
    /// without one).
    pub start_residual: f64,
    pub task: SpatialTask,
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
    arms: &[SpatialArm],
    seed: &[DVector<f64>],
    absolute: &Isometry3<f64>,
    relative: &Isometry3<f64>,
) -> Result<(Vec<DVector<f64>>, f64), ControlError> {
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
        vec![c.q()[0].clone(), DVector::from_vec(q2)],
        e_a.norm().max(e_r.norm()),
    ))
}

impl KinematicSetup {
    pub fn new(variant: &Variant) -> Result<Self, InputError> {
        let (spec, cell) = (&variant.spec, &*variant.cell);
        let bad = |field: &str, why: String| variant.input_error(field, why);
        let kin: &SpatialTaskSpec = spec
            .spatial
            .as_ref()
            .ok_or_else(|| bad("spatial", "missing".into()))?;
        let ResolvedController::Kinematic {
            k,
            k_c,
            damped,
            epsilon,
            lambda_max,
            ..
        } = variant.controller
        else {
            return Err(bad("controller.kind", "not a kinematic controller".into()));
        };
        let arms: Vec<SpatialArm> = (cell.arms.iter())
            .map(|a| SpatialArm {
                model: a.model.clone(),
                base: a.base,
                ee: a.ee_frame,
            })
            .collect();
        let start = kin
            .start
            .as_ref()
            .ok_or_else(|| bad("spatial.start", "missing".into()))?;
        // One joint list per arm: checked at compile (`Variant::in_cell`).
        for (k, (q, arm)) in start.q.iter().zip(&arms).enumerate() {
            if q.len() != arm.model.dof() {
                return Err(bad(
                    &format!("spatial.start.q[{k}]"),
                    format!(
                        "`{}` has {} joints, got {}",
                        arm.model.name,
                        arm.model.dof(),
                        q.len()
                    ),
                ));
            }
        }
        let seed: Vec<DVector<f64>> = start
            .q
            .iter()
            .map(|q| DVector::from_column_slice(q))
            .collect();
        let (q0, start_residual) = match &start.pose {
            None => (seed, 0.0),
            Some(p) => {
                let (a, r) = pose_of(p);
                solve_start(&arms, &seed, &a, &r)
                    .map_err(|e| bad("spatial.start.pose", e.to_string()))?
            }
        };
        for (k, arm) in arms.iter().enumerate() {
            for (j, &v) in arm.model.joints.iter().zip(q0[k].iter()) {
                if !(v >= j.limits.lower && v <= j.limits.upper) {
                    return Err(bad(
                        "spatial.start",
                        format!(
                            "the start puts {} {} at {v:.6}, outside its limits [{}, {}]",
                            cell.arms[k].name, j.name, j.limits.lower, j.limits.upper
                        ),
                    ));
                }
            }
        }
        let params = ClikParams {
            k,
            redundancy_gain: None,
            damping: damped.then_some(DampingSchedule {
                epsilon,
                lambda_max,
            }),
            period: CONTROL_PERIOD,
        };
        let clik =
            two_arm_clik(&arms, params, &q0).map_err(|e| bad("controller", e.to_string()))?;
        let (absolute, relative) = clik.cooperative_pose();
        let phases = kin.phases.iter().map(SpatialPhase::from).collect();
        Ok(Self {
            arms,
            params,
            k_c,
            q0,
            start_residual,
            task: SpatialTask {
                absolute,
                relative,
                phases,
            },
        })
    }

    /// The CLIK at joints `q` (one vector per arm), with or without the secondary task.
    pub fn clik(&self, q: &[DVector<f64>], secondary: bool) -> Result<Clik, ControlError> {
        let params = ClikParams {
            redundancy_gain: secondary.then_some(self.k_c),
            ..self.params
        };
        two_arm_clik(&self.arms, params, q)
    }

    /// The plant configuration: the full models with their URDF collision geometry (Rapier
    /// then sees self-contacts between non-adjacent links), no object, at rest at the start.
    pub fn plant_config(&self, spec: &RunSpec, cell: &Cell) -> PlantConfig {
        let arms = (cell.arms.iter().zip(&self.q0))
            .map(|(a, q0)| crate::spec::plant_arm(a, &a.model, q0.as_slice()))
            .collect();
        spec.plant_config(arms, ObjectModel::None)
    }
}

/// The thesis' CLIK of two arms (3.8) on the cell's arms and joints `q`, refused for another
/// number of arms (its cooperative variables are the two-arm ones of (3.3)–(3.4)).
fn two_arm_clik(
    arms: &[SpatialArm],
    params: ClikParams,
    q: &[DVector<f64>],
) -> Result<Clik, ControlError> {
    let ([a1, a2], [q1, q2]) = (control::two_arms(arms)?, control::two_arms(q)?);
    Clik::new([a1.clone(), a2.clone()], params, [q1.clone(), q2.clone()])
}

fn rotation_vector(q: &UnitQuaternion<f64>) -> [f64; 3] {
    q.scaled_axis().into()
}

/// The CLIK following its spatial task; the secondary task switched on and off with the
/// phases. Its telemetry reports the servo error `q_k − q(t_k)` as the joint error.
#[derive(Debug, Clone)]
pub struct ClikTasked {
    setup: KinematicSetup,
    clik: Clik,
    secondary: bool,
    reference: ClikReference,
    active: Option<usize>,
    telemetry: Telemetry,
}

impl ClikTasked {
    pub fn new(setup: KinematicSetup) -> Result<Self, ControlError> {
        let secondary = setup.task.secondary_task(0.0);
        let clik = setup.clik(&setup.q0, secondary)?;
        let (reference, active) = setup.task.at(0.0);
        Ok(Self {
            setup,
            clik,
            secondary,
            reference,
            active,
            telemetry: Telemetry::default(),
        })
    }

    /// The reference of the last update and the phase it belongs to.
    pub fn reference(&self) -> (&ClikReference, Option<usize>) {
        (&self.reference, self.active)
    }
}

impl Controller for ClikTasked {
    fn dofs(&self) -> &[usize] {
        self.clik.dofs()
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let task = &self.setup.task;
        let (reference, active) = task.at(m.time);
        let want = active.is_some_and(|k| task.phases[k].secondary_task);
        if want != self.secondary {
            self.secondary = want;
            self.clik = self.setup.clik(&self.clik.q().clone(), want)?;
        }
        self.clik.set_reference(reference);
        self.clik.update(m, cmd)?;
        self.telemetry.clone_from(self.clik.telemetry());
        // The servo error at this instant: q_k = q_{k+1} − T q̇_k against the measurement.
        for (k, arm) in cmd.arms.iter().enumerate() {
            let ArmCommand::Position { q, qd } = arm else {
                return Err(ControlError::BadParameter {
                    name: "CLIK command (position references expected)",
                    value: k as f64,
                });
            };
            for j in 0..q.len() {
                self.telemetry.joint_error[k][j] = q[j] - CONTROL_PERIOD * qd[j] - m.arms[k].q[j];
            }
        }
        self.reference = reference;
        self.active = active;
        Ok(())
    }

    fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }

    fn new_command(&self) -> Command {
        self.clik.new_command()
    }
}

/// A kinematic run in progress: its set-up and the figures gathered tick by tick.
pub(crate) struct KinematicRun<'a> {
    spec: &'a RunSpec,
    /// The cell's planar start, which the log's `/reference` holds throughout (so a kinematic
    /// run still needs the cell's planar set-up).
    start: cooperative::planar::PlanarCooperative,
    setup: KinematicSetup,
    config: PlantConfig,
    window_start: usize,
    out: KinematicOutcome,
    phase: Option<PhaseFigures>,
    manip_sum: (f64, usize),
    window_task_max: f64,
}

impl<'a> KinematicRun<'a> {
    pub(crate) fn new(variant: &'a Variant) -> Result<Self, RunError> {
        let (spec, cell) = (&variant.spec, &*variant.cell);
        let setup = KinematicSetup::new(variant)?;
        let config = setup.plant_config(spec, cell);
        let start = cell.planar()?.start;
        let ticks = (spec.duration / CONTROL_PERIOD).round() as usize;
        let (a0, r0) = (setup.task.absolute, setup.task.relative);
        let arms = setup.arms.len();
        let out = KinematicOutcome {
            q_start: setup
                .q0
                .iter()
                .map(|q| q.iter().copied().collect())
                .collect(),
            start_residual: setup.start_residual,
            start_p_a: a0.translation.vector.into(),
            start_rot_a: rotation_vector(&a0.rotation),
            start_p_r1: r0.translation.vector.into(),
            start_rot_r1: rotation_vector(&r0.rotation),
            sigma_min_start: vec![0.0; arms],
            sigma_min_min: vec![f64::INFINITY; arms],
            sigma_estimate_start: vec![[0.0; 2]; arms],
            max_damping: vec![0.0; arms],
            manipulability_min: f64::INFINITY,
            ..KinematicOutcome::default()
        };
        Ok(Self {
            spec,
            start,
            setup,
            config,
            window_start: ticks
                .saturating_sub((spec.steady_state_window / CONTROL_PERIOD).round() as usize),
            out,
            phase: None,
            manip_sum: (0.0, 0),
            window_task_max: 0.0,
        })
    }

    fn close_phase(&mut self) {
        if let Some(mut p) = self.phase.take() {
            p.manipulability_mean = self.manip_sum.0 / self.manip_sum.1.max(1) as f64;
            self.out.phases.push(p);
        }
    }
}

impl crate::experiment::Experiment for KinematicRun<'_> {
    type Law = ClikTasked;

    fn plant_config(&self) -> &PlantConfig {
        &self.config
    }

    fn law(&mut self) -> Result<ClikTasked, RunError> {
        ClikTasked::new(self.setup.clone()).map_err(|error| RunError::Control {
            variant: self.spec.name.clone(),
            time: 0.0,
            error,
        })
    }

    fn sampling(&self) -> Sampling {
        let c = &self.spec.controller;
        Sampling::new(c.velocity, c.delay, CONTROL_PERIOD)
    }

    fn observe(
        &mut self,
        tick: usize,
        lp: &ClosedLoop<dyn Plant, ClikTasked>,
        on_tick: &mut dyn FnMut(&Tick) -> std::ops::ControlFlow<()>,
    ) -> std::ops::ControlFlow<()> {
        let (m, cmd, t) = (&lp.measurement, &lp.command, lp.controller.telemetry());
        let (reference, active) = lp.controller.reference();
        let prismatic =
            |k: usize, j: usize| self.setup.arms[k].model.joints[j].kind == JointKind::Prismatic;
        let out = &mut self.out;
        let mut servo_max = 0.0f64;
        for (k, arm) in cmd.arms.iter().enumerate() {
            let ArmCommand::Position { qd, .. } = arm else {
                continue;
            };
            for j in 0..qd.len() {
                let e = t.joint_error[k][j];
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
        let e_t = nalgebra::SVector::<f64, 12>::from_column_slice(&t.task_error[..12]);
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
            out.sigma_min_start = t.sigma_min[..2].to_vec();
            out.sigma_estimate_start = t.sigma_estimate[..2].to_vec();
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
        if tick >= self.window_start {
            out.final_servo_error = out.final_servo_error.max(servo_max);
            self.window_task_max = self.window_task_max.max(e_norm);
        }
        // Per-phase figures.
        if self.phase.as_ref().is_none_or(|p| p.index != active) {
            self.close_phase();
            self.manip_sum = (0.0, 0);
            self.phase = Some(PhaseFigures {
                index: active,
                start_s: m.time,
                secondary_task: active.is_some_and(|k| self.setup.task.phases[k].secondary_task),
                manipulability_start: t.manipulability,
                ..PhaseFigures::default()
            });
        }
        if let Some(p) = self.phase.as_mut() {
            p.end_s = m.time;
            p.manipulability_end = t.manipulability;
            p.max_task_error = p.max_task_error.max(e_norm);
            p.max_servo_error = p.max_servo_error.max(servo_max);
            self.manip_sum.0 += t.manipulability;
            self.manip_sum.1 += 1;
        }
        on_tick(&Tick {
            time: m.time,
            measurement: m,
            telemetry: t,
            truth: lp.plant.truth(),
            reference: Some(&self.start),
            spatial_reference: Some(reference),
            command: cmd,
            internal_world: Default::default(),
        })
    }

    fn finish(
        mut self,
        lp: ClosedLoop<dyn Plant, ClikTasked>,
        ticks: usize,
    ) -> Result<Outcome, RunError> {
        self.close_phase();
        let drives = &lp.plant.core().drives;
        let gains = |f: fn(&sim::JointPid) -> &DVector<f64>| {
            drives
                .pid
                .iter()
                .map(|p| f(p).iter().copied().collect())
                .collect()
        };
        let mut out = self.out;
        out.servo_kp = gains(|p| &p.kp);
        out.servo_ki = gains(|p| &p.ki);
        out.servo_kd = gains(|p| &p.kd);
        if ticks == 0 {
            out.sigma_min_min.fill(0.0);
            out.manipulability_min = 0.0;
        }
        // Settled: over the final window the task is met (|e_t| < 1e-4) and the axes sit on
        // their references (|q_r − q| < 1e-3 rad).
        let settled = ticks > 0 && self.window_task_max < 1e-4 && out.final_servo_error < 1e-3;
        Ok(Outcome::of_run(
            self.spec,
            lp.plant.as_ref(),
            settled,
            false,
            Figures::Kinematic {
                kinematic: Box::new(out),
            },
        ))
    }
}
