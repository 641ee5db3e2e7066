//! Planar regulation runs (thesis §6.4): the braked arms (joints 2, 3, 5) closed through the
//! object, a planar law following the task's phases, the predictor's equilibrium, and the planar
//! dimension ([`Planar`]) of the one regulation experiment ([`crate::regulation`]).

use control::{
    ControlError, Controller, PlanarCell, PlanarObject, PlanarRegulator, PlanarScheme, Telemetry,
    predict_planar,
};
use cooperative::Grasp;
use cooperative::planar::{PlanarCooperative, PlanarFrame};
use nalgebra::{DVector, Vector6};
use ports::{Command, Measurement};
use sim::PlantConfig;

use crate::InputError;
use crate::cell::Cell;
use crate::outcome::{
    Figures, InternalComponents, MotionFigures, RmsPeakSum, RunError, Steady, Tick,
};
use crate::regulation::{Dimension, Layout, RegulationHeader, Window};
use crate::spec::{ObjectSpec, RunSpec};
use crate::task::{PlanarPhase, PlanarTask};
use crate::variant::{RunKind, Variant};

/// Builds the plant configuration of a run: the braked planar arms, so the cell's planar set-up.
pub fn plant_config(spec: &RunSpec, cell: &Cell) -> Result<PlantConfig, InputError> {
    let start = &cell.start_config;
    let arms = crate::spec::start_arms(cell, start, false)?;
    Ok(spec.plant_config(arms, spec.object.model(&start.ee)))
}

/// The regulator of a planar run (its scheme from the resolved controller) and the true model
/// of the cell.
pub fn regulator(variant: &Variant) -> Result<(PlanarCell, Regulator), InputError> {
    let (spec, cell) = (&variant.spec, &*variant.cell);
    let bad = |field: &str, e: String| variant.input_error(field, e);
    // A kinematic controller is refused by `planar_scheme` below, as it always was.
    if variant.kind == RunKind::SpatialRegulation {
        return Err(bad(
            "arms",
            "a planar regulator drives the planar arms; this variant runs the whole arms".into(),
        ));
    }
    let model = PlanarCell::from_cell(cell).map_err(|e| bad("cell", e.to_string()))?;
    let planar = cell.planar()?;
    let resolved = &variant.controller;
    let law = resolved
        .planar_scheme()
        .map_err(|(field, e)| bad(field, e.to_string()))?;
    let estimates = resolved.estimates().ok_or_else(|| {
        bad(
            "controller.kind",
            "kinematic control has no planar regulator".into(),
        )
    })?;
    let start = &cell.start_config;
    let q0 = planar_start(&start.q_planar);
    let (mass, inertia) = object_inertia(variant);
    // The controller works with its own estimate of the dynamics, (4.17) and (4.24); the
    // returned cell is the true one, for the predictor.
    // Its friction model (the tracking laws' F̂) is the plant's: none on a frictionless plant.
    let mut estimate = model.with_scaled_dynamics(&estimates.arm_mass);
    if !spec.plant.friction {
        estimate = estimate.without_friction();
    }
    let reg = PlanarRegulator::new(estimate, law, &q0, estimates.object_mass.unwrap_or(mass))
        .map_err(|e| bad("controller", e.to_string()))?
        .with_elbow(planar.elbow)
        .with_object_inertia(estimates.object_inertia.unwrap_or(inertia));
    Ok((model, reg))
}

/// The planar start `q_planar` of the cell's two arms as the planar laws take it.
fn planar_start(q_planar: &[[f64; 3]]) -> control::Pair<3> {
    [q_planar[0].into(), q_planar[1].into()]
}

/// The object's true mass (kg) and moment of inertia about `C` and the plane's normal (kg·m²):
/// the rigid object's inertia is about `C` in W axes (the normal is W's x); a beam of length `L`
/// between the grasps, `m L²/12`; the compliant spring is massless.
pub fn object_inertia(variant: &Variant) -> (f64, f64) {
    match variant.spec.object {
        ObjectSpec::Rigid { mass, inertia } => (mass, inertia[0]),
        ObjectSpec::Beam { .. } => {
            let ee = &variant.cell.start_config.ee;
            let length = (ee[1].translation.vector - ee[0].translation.vector).norm();
            variant.beam.as_deref().map_or((0.0, 0.0), |b| {
                (b.mass(), b.mass() * length * length / 12.0)
            })
        }
        _ => (0.0, 0.0),
    }
}

/// The planar task of a run: the cell's planar start and the file's phases, run `speed` times
/// faster.
pub fn task(spec: &RunSpec, cell: &Cell) -> Result<PlanarTask, InputError> {
    let k = spec.speed;
    let phases = spec
        .phases
        .iter()
        .map(|p| PlanarPhase {
            start: p.start.map(|t| t / k),
            duration: p.duration / k,
            p_a: p.p_a.into(),
            theta_a: p.theta_a,
            p_r: p.p_r.into(),
            theta_r: p.theta_r,
            profile: match p.profile {
                crate::spec::ProfileSpec::Quintic => crate::task::Profile::Quintic,
                crate::spec::ProfileSpec::Chirp { f0, f1 } => crate::task::Profile::Chirp {
                    f0: f0 * k,
                    f1: f1 * k,
                },
                crate::spec::ProfileSpec::Periodic { period, ramp } => {
                    crate::task::Profile::Periodic {
                        period: period / k,
                        ramp: ramp / k,
                    }
                }
            },
        })
        .collect();
    Ok(PlanarTask {
        start: cell.planar()?.start,
        phases,
    })
}

/// The regulator of a planar run, whatever its scheme.
pub type Regulator = PlanarRegulator<Box<dyn PlanarScheme>>;

/// A planar law written outside the crates (the Python package's `controller=`): every control
/// period the same [`Measurement`] the crate's laws get and the task's reference in, the joint
/// torques of both arms out. The run's own regulator still evaluates the variant's law beside
/// it, for the telemetry (task and joint errors, internal wrench) and the predictor, which
/// therefore predicts the *variant's* law.
pub trait ExternalLaw: Send + std::fmt::Debug {
    /// Writes the torques of both arms (joints 2, 3, 5 of each planar arm) into `tau`, whose
    /// lengths are the arms' free joints. A failure stops the run as a
    /// [`ControlError::External`] at the measurement's time.
    fn torques(
        &mut self,
        m: &Measurement,
        reference: &PlanarCooperative,
        tau: &mut [DVector<f64>],
    ) -> Result<(), ControlError>;
}

/// A planar regulator following its task: at each control instant the task's reference, then
/// the law. [`Self::hold`] fixes the reference instead (the goal, for a linearisation).
/// With an [`ExternalLaw`] the external law's torques are what the plant gets.
#[derive(Debug)]
pub struct PlanarTasked {
    pub law: Regulator,
    task: PlanarTask,
    held: Option<PlanarCooperative>,
    reference: PlanarCooperative,
    motion: control::planar::ReferenceMotion,
    external: Option<External>,
}

/// An external law and the torque buffers it writes.
#[derive(Debug)]
struct External {
    law: Box<dyn ExternalLaw>,
    tau: Vec<DVector<f64>>,
}

impl PlanarTasked {
    pub fn new(law: Regulator, task: PlanarTask) -> Self {
        let reference = task.start;
        Self {
            law,
            task,
            held: None,
            reference,
            motion: control::planar::ReferenceMotion::AT_REST,
            external: None,
        }
    }

    /// The plant gets `external`'s torques instead of the regulator's.
    pub fn with_external(mut self, external: Box<dyn ExternalLaw>) -> Self {
        let tau = self.law.dofs().iter().map(|&n| DVector::zeros(n)).collect();
        self.external = Some(External { law: external, tau });
        self
    }

    /// From now on the reference is `reference`, whatever the time.
    pub fn hold(&mut self, reference: PlanarCooperative) {
        self.held = Some(reference);
    }

    /// The reference of the last update.
    pub fn reference(&self) -> &PlanarCooperative {
        &self.reference
    }

    /// The rates and accelerations of the last update's reference.
    pub fn motion(&self) -> &control::planar::ReferenceMotion {
        &self.motion
    }

    pub fn task(&self) -> &PlanarTask {
        &self.task
    }
}

impl Controller for PlanarTasked {
    fn dofs(&self) -> &[usize] {
        self.law.dofs()
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let r = match self.held {
            Some(x) => crate::task::PlanarReference {
                x,
                rate: crate::task::AT_REST,
                acceleration: crate::task::AT_REST,
            },
            None => self.task.at(m.time),
        };
        // The torques are held for one period (ZOH): the acceleration feedforward is the
        // reference's at the middle of that period, its mean over the period to O(T²).
        let acceleration = match self.held {
            Some(_) => r.acceleration,
            None => {
                self.task
                    .at(m.time + 0.5 * ports::CONTROL_PERIOD)
                    .acceleration
            }
        };
        self.reference = r.x;
        self.motion = control::planar::ReferenceMotion {
            rate: r.rate,
            acceleration,
        };
        self.law.set_reference(self.reference);
        self.law.set_motion(self.motion);
        self.law.update(m, cmd)?;
        if let Some(External { law, tau }) = &mut self.external {
            law.torques(m, &self.reference, tau)?;
            for (arm, t) in tau.iter().enumerate() {
                control::write_torque(cmd, arm, t.as_slice());
            }
        }
        Ok(())
    }

    fn telemetry(&self) -> &Telemetry {
        self.law.telemetry()
    }

    fn new_command(&self) -> Command {
        self.law.new_command()
    }
}
/// The predictor's steady state for the run's goal.
pub(crate) fn predict(
    variant: &Variant,
    model: &PlanarCell,
    controller: &Regulator,
    task: &PlanarTask,
    time: f64,
) -> Result<Steady, RunError> {
    let (spec, cell) = (&variant.spec, &*variant.cell);
    let plane = &cell.planar()?.plane;
    let Some(object) = planar_object(variant, plane) else {
        return Ok(Steady::default());
    };
    let q0 = planar_start(&cell.start_config.q_planar);
    let mut reg = controller.clone();
    reg.set_reference(task.goal());
    let ss =
        predict_planar(model, &object, &q0, &mut reg, None).map_err(|e| RunError::Control {
            variant: spec.name.clone(),
            time,
            error: e,
        })?;
    let mut s = Steady::default();
    s.internal_force_planar
        .copy_from_slice(ss.internal_wrench.as_slice());
    s.absolute_error
        .copy_from_slice(ss.task_error[0].as_slice());
    s.relative_error
        .copy_from_slice(ss.task_error[1].as_slice());
    for k in 0..2 {
        s.joint_error[3 * k..3 * k + 3].copy_from_slice(ss.joint_error[k].as_slice());
    }
    // World form of the planar internal wrench: planar x, y forces and the moment about the normal.
    let (x, y, nrm) = (plane.x_axis(), plane.y_axis(), plane.normal());
    let f = x * ss.internal_wrench[0] + y * ss.internal_wrench[1];
    let mu = nrm * ss.internal_wrench[2];
    s.internal_force_world = InternalComponents::of(&[f.x, f.y, f.z, mu.x, mu.y, mu.z]);
    Ok(s)
}

/// The predictor's steady state of a variant at its goal, without running it (what its run's
/// `predicted` holds): the planar predictor's, or a spatial variant's 6-D one
/// ([`crate::spatial`]).
pub fn predicted(variant: &Variant) -> Result<Steady, RunError> {
    if variant.kind == RunKind::SpatialRegulation {
        return crate::spatial::predict_steady(variant);
    }
    let (model, reg) = regulator(variant)?;
    let (spec, cell) = (&variant.spec, &*variant.cell);
    predict(variant, &model, &reg, &task(spec, cell)?, 0.0)
}

/// The predictor's model of the run's object, reduced to the cell's `plane`; `None` without an
/// object.
pub(crate) fn planar_object(variant: &Variant, plane: &PlanarFrame) -> Option<PlanarObject> {
    let (spec, cell) = (&variant.spec, &*variant.cell);
    Some(match &spec.object {
        ObjectSpec::None => return None,
        ObjectSpec::Rigid { mass, .. } => PlanarObject::Rigid { mass: *mass },
        ObjectSpec::Beam { .. } => {
            // The beam condensed onto its grasps: its static stiffness, its mass, and its
            // weight's reactions at rest (exact statics of the discretised beam).
            let start = &cell.start_config;
            let (x1, x2) = (&start.ee[0], &start.ee[1]);
            let beam = variant.beam.as_deref()?;
            let gravity = nalgebra::Vector3::new(0.0, 0.0, -robot::model::STANDARD_GRAVITY);
            let condensed = beam::condensed::CondensedBeam::new(beam, x1, x2, gravity);
            let weight = condensed.weight_wrenches(x1).map(|h| {
                plane.wrench(
                    &h.fixed_rows::<3>(0).into_owned(),
                    &h.fixed_rows::<3>(3).into_owned(),
                )
            });
            PlanarObject::Compliant {
                mass: condensed.mass(),
                stiffness: cooperative::held_object::HeldObject::planar_stiffness(
                    &condensed, plane,
                ),
                weight: Some(weight),
            }
        }
        deformable => {
            // The plants' object at its rest poses, reduced to the plane (massless, as there).
            let start = &cell.start_config;
            let object = deformable
                .model(&start.ee)
                .held_object(&start.ee[0], &start.ee[1])?;
            PlanarObject::Compliant {
                mass: 0.0,
                stiffness: object.planar_stiffness(plane),
                weight: None,
            }
        }
    })
}

fn steady_of(
    telemetry: &Telemetry,
    world: &Vector6<f64>,
    plane: &cooperative::planar::PlanarFrame,
) -> Steady {
    let mut s = Steady::default();
    s.internal_force_world.copy_from_slice(world.as_slice());
    s.internal_force_planar = plane
        .wrench(
            &world.fixed_rows::<3>(0).into(),
            &world.fixed_rows::<3>(3).into(),
        )
        .into();
    s.absolute_error.copy_from_slice(&telemetry.task_error[..3]);
    s.relative_error
        .copy_from_slice(&telemetry.task_error[3..6]);
    for k in 0..2 {
        s.joint_error[3 * k..3 * k + 3].copy_from_slice(&telemetry.joint_error[k][..3]);
    }
    s
}

/// The planar dimension of the regulation experiment ([`crate::regulation`]): the planar laws
/// on the thesis' planar cell (joints 1, 4, 6 and the slide braked), each tick sampled as the
/// [`Steady`] figures themselves ([`Steady::flat`]), and the figures of the motion.
pub(crate) struct Planar<'a> {
    variant: &'a Variant,
    /// The cell's plane (its planar set-up, checked when the run is set up).
    plane: PlanarFrame,
    model: PlanarCell,
    config: PlantConfig,
    law: Option<PlanarTasked>,
    motion: MotionSums,
}

/// The sums behind [`MotionFigures`] (ticks in `(0, until]`) and the last two ticks' object
/// centre and external force (the acceleration at a tick needs the next one).
struct MotionSums {
    until: f64,
    mass: f64,
    errors: [RmsPeakSum; 4],
    internal_force: RmsPeakSum,
    internal_moment: RmsPeakSum,
    inertial: RmsPeakSum,
    residual: RmsPeakSum,
    /// `(p_C, h_ext − g_e)` of the last two ticks, planar.
    history: Vec<(nalgebra::Vector2<f64>, nalgebra::Vector2<f64>)>,
}

impl MotionSums {
    fn observe(
        &mut self,
        tick: &Tick,
        plane: &cooperative::planar::PlanarFrame,
        gravity: f64,
        period: f64,
    ) {
        // From the first tick after a step: at t = 0 the plants' wrenches are their initial
        // guesses, before any solve of the closure (Rapier's hangs a rigid object's weight on
        // arm 1 alone).
        if tick.time <= 0.0 || tick.time > self.until + 1e-9 {
            return;
        }
        let e = &tick.telemetry.task_error;
        let angle = |s: f64| 2.0 * s.clamp(-1.0, 1.0).asin();
        self.errors[0].add(e[0].hypot(e[1]));
        self.errors[1].add(angle(e[2]));
        self.errors[2].add(e[3].hypot(e[4]));
        self.errors[3].add(angle(e[5]));
        let w = tick.internal_world.pair();
        let h = plane.wrench(&w.fixed_rows::<3>(0).into(), &w.fixed_rows::<3>(3).into());
        self.internal_force.add(h.x.hypot(h.y));
        self.internal_moment.add(h.z);
        let truth = tick.truth;
        let (p1, p2) = (
            truth.ee[0].translation.vector,
            truth.ee[1].translation.vector,
        );
        let c = 0.5 * (p1 + p2);
        let grasp = Grasp::from_positions(&p1, &p2, &c);
        let mut stacked = cooperative::Vector12::zeros();
        stacked.fixed_rows_mut::<6>(0).copy_from(&truth.wrench[0]);
        stacked.fixed_rows_mut::<6>(6).copy_from(&truth.wrench[1]);
        let ext = cooperative::grasp_matrix::external_wrench(&grasp, &stacked);
        let f = plane.wrench(
            &ext.fixed_rows::<3>(0).into(),
            &ext.fixed_rows::<3>(3).into(),
        );
        let held = nalgebra::Vector2::new(f.x, f.y - self.mass * gravity);
        self.history.push((plane.project(&c), held));
        if let [(a, _), (b, held_b), (c, _)] = self.history[..] {
            let m_a = (a - 2.0 * b + c) * (self.mass / (period * period));
            self.inertial.add(m_a.norm());
            self.residual.add((held_b - m_a).norm());
            self.history.remove(0);
        }
    }

    fn figures(&self) -> Option<MotionFigures> {
        (self.until > 0.0).then(|| MotionFigures {
            window_s: self.until,
            absolute_position_error: self.errors[0].figures(),
            absolute_orientation_error: self.errors[1].figures(),
            relative_position_error: self.errors[2].figures(),
            relative_orientation_error: self.errors[3].figures(),
            internal_force: self.internal_force.figures(),
            internal_moment: self.internal_moment.figures(),
            inertial_force: self.inertial.figures(),
            external_residual: self.residual.figures(),
        })
    }
}

impl<'a> Planar<'a> {
    pub(crate) fn new(
        variant: &'a Variant,
        external: Option<Box<dyn ExternalLaw>>,
    ) -> Result<Self, RunError> {
        let (spec, cell) = (&variant.spec, &*variant.cell);
        let (model, regulator) = regulator(variant)?;
        let task = task(spec, cell)?;
        let motion = MotionSums {
            until: task.motion_time().min(spec.duration),
            mass: object_inertia(variant).0,
            errors: Default::default(),
            internal_force: Default::default(),
            internal_moment: Default::default(),
            inertial: RmsPeakSum::default(),
            residual: RmsPeakSum::default(),
            history: Vec::with_capacity(3),
        };
        let mut law = PlanarTasked::new(regulator, task);
        if let Some(external) = external {
            law = law.with_external(external);
        }
        Ok(Self {
            variant,
            plane: cell.planar()?.plane,
            model,
            config: plant_config(spec, cell)?,
            law: Some(law),
            motion,
        })
    }
}

impl Dimension for Planar<'_> {
    type Law = PlanarTasked;

    fn plant_config(&self) -> &PlantConfig {
        &self.config
    }

    fn take_law(&mut self) -> PlanarTasked {
        self.law.take().expect("the law is taken once")
    }

    fn layout(&self) -> Layout {
        Layout {
            len: Steady::LEN,
            force: Steady::PLANAR_FORCE,
            errors: Steady::TASK_ERRORS,
            spread: Steady::PLANAR_FORCE.collect(),
        }
    }

    fn sample(&self, world: &InternalComponents, telemetry: &Telemetry, out: &mut [f64]) {
        out.copy_from_slice(&steady_of(telemetry, &world.pair(), &self.plane).flat());
    }

    fn reference(&self, law: &PlanarTasked) -> Option<PlanarCooperative> {
        Some(*law.reference())
    }

    fn observe(&mut self, tick: &Tick) {
        self.motion.observe(
            tick,
            &self.plane,
            robot::model::STANDARD_GRAVITY,
            ports::CONTROL_PERIOD,
        );
    }

    fn figures(
        self,
        law: &PlanarTasked,
        time: f64,
        window: Window,
        header: RegulationHeader,
    ) -> Result<Figures, RunError> {
        let predicted = predict(self.variant, &self.model, &law.law, law.task(), time)?;
        let spread = &window.spread;
        Ok(Figures::Planar {
            regulation: header.regulation(
                Steady::from_flat(&window.mean),
                Steady::from_flat(&window.drift),
                [spread[0], spread[1], spread[2]],
                predicted,
            ),
            motion: self.motion.figures(),
        })
    }
}
