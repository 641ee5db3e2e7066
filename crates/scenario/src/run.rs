//! One run of a scenario variant: the 2 ms loop plant → [`ports::Measurement`] → controller →
//! [`ports::Command`] (held) → plant, the steady state over the final window, and the
//! predictor's equilibrium beside it.

use std::path::Path;
use std::time::Instant;

use control::kinetostatic_filtering::same_for_both;
use control::task_space_filtering::Damping;
use control::{
    ControlError, Controller, InternalForceLoop, KinetostaticFiltering, PlanarCell, PlanarLaw,
    PlanarObject, PlanarRegulator, TaskSpaceFiltering, Telemetry, ThesisGains, predict_planar,
};
use cooperative::Grasp;
use cooperative::internal_wrench::internal_wrench;
use cooperative::planar::PlanarCooperative;
use nalgebra::{DVector, Matrix3, Matrix6, Vector3, Vector6};
use ports::{ArmCommand, ArmMeasurement, Measurement};
use serde::Serialize;
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ArmPlant, Divergence, FtSensor, ObjectModel, Plant, PlantConfig, Timing, Truth};

use crate::InputError;
use crate::cell::Cell;
use crate::sampling::Sampling;
use crate::spec::{ObjectSpec, PlantKind, RunSpec, Space};
use crate::task::{PlanarPhase, PlanarTask};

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
}

/// Steady-state quantities (means over the final window). Planar quantities are in the
/// thesis' planar frame (`x = +y_W`, `y = +z_W`); compression is negative.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Steady {
    /// `h_int = V† h` at the object centre, W: `[f; μ]`, from the true wrenches.
    pub internal_force_world: [f64; 6],
    /// `[f_x, f_y, μ_z]` of `h_int` in the planar frame.
    pub internal_force_planar: [f64; 3],
    /// `[x, y, ϑ]` errors of the absolute variables (6.1)–(6.3).
    pub absolute_error: [f64; 3],
    /// `[x, y, ϑ]` errors of the relative variables.
    pub relative_error: [f64; 3],
    /// `q_d − q` of joints 2, 3, 5 of arm 1 then arm 2 (joint-space laws).
    pub joint_error: [f64; 6],
}

/// What one run produced.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    pub name: String,
    pub description: String,
    pub space: &'static str,
    pub alpha: f64,
    pub force_loop: bool,
    pub object: &'static str,
    pub plant: &'static str,
    pub steady_state: Steady,
    /// Last value minus first value over the steady-state window.
    pub drift: Steady,
    /// Standard deviation of the planar internal force `[f_x, f_y, μ_z]` over the window.
    pub window_std: [f64; 3],
    /// Whether the run settled: over the window the internal force varies by less than 1 % of
    /// its mean (or 0.5 N), and the absolute and relative errors drift by less than 1 % of their
    /// value (or 1e-4 m, rad).
    pub settled: bool,
    pub predicted: Steady,
    pub sensor_saturated: bool,
    pub torque_saturations: [u64; 2],
    pub sim_time_s: f64,
    /// Wall-clock time (varies from run to run).
    pub wall_time_s: f64,
    /// Kinematic runs (`space = "kinematic"`): errors, singular values, manipulability.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kinematic: Option<crate::kinematic::KinematicOutcome>,
}

/// One control tick, for logs and progress.
pub struct Tick<'a> {
    pub time: f64,
    pub measurement: &'a Measurement,
    pub telemetry: &'a Telemetry,
    pub truth: &'a Truth,
    /// Planar runs: the planar reference (kinematic runs: the cell's planar start, unused).
    pub reference: &'a PlanarCooperative,
    /// Kinematic runs: the CLIK reference of this tick.
    pub spatial_reference: Option<&'a control::clik::ClikReference>,
    pub command: &'a ports::Command,
    pub internal_world: Vector6<f64>,
}

fn diag6(v: &[f64; 6]) -> Matrix6<f64> {
    Matrix6::from_diagonal(&Vector6::from_column_slice(v))
}

/// Builds the plant configuration of a run.
pub fn plant_config(spec: &RunSpec, cell: &Cell) -> PlantConfig {
    let start = cell
        .start_pose(&cell.start)
        .expect("checked when the cell was loaded");
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        ArmPlant {
            name: a.name.clone(),
            model: a.planar_model.clone(),
            base: a.base,
            ee_frame: a.ee_frame,
            q0: DVector::from_column_slice(&start.q_planar[k]),
            urdf: Some(a.urdf.clone()),
        }
    });
    let object = match &spec.object {
        ObjectSpec::None => ObjectModel::None,
        ObjectSpec::Rigid { mass, inertia } => ObjectModel::Rigid {
            mass: *mass,
            inertia: Matrix3::from_diagonal(&Vector3::from(*inertia)),
            spherical_grasps: false,
        },
        ObjectSpec::Compliant { stiffness, damping } => ObjectModel::Compliant {
            stiffness: diag6(stiffness),
            damping: diag6(damping),
        },
    };
    let mut config = PlantConfig::new(arms, object);
    config.timing = Timing {
        dt: spec.plant.dt,
        substeps: spec.plant.substeps,
    };
    config.friction = spec.plant.friction;
    config.resolver_quantum = spec.sensor.resolver_quantum;
    config.ft_sensor = FtSensor {
        noise_std: spec.sensor.noise,
        seed: spec.sensor.seed,
        force_range: spec.sensor.range[0],
        moment_range: spec.sensor.range[1],
        ..FtSensor::ati_130_10()
    };
    config
}

/// The planar regulator of a run and the controller's model of the cell.
pub fn regulator(
    spec: &RunSpec,
    cell: &Cell,
    file: &Path,
) -> Result<(PlanarCell, PlanarRegulator), InputError> {
    let bad = |field: &str, e: String| {
        InputError::new(file, format!("variants (`{}`).{field}", spec.name), e)
    };
    let t = &cell.start;
    let full = [&cell.arms[0].model, &cell.arms[1].model];
    let brakes = [
        cell.arms[0].braked.as_slice(),
        cell.arms[1].braked.as_slice(),
    ];
    let model = PlanarCell::new(
        full,
        [cell.arms[0].base, cell.arms[1].base],
        brakes,
        [t.theta_a - 0.5 * t.theta_r, t.theta_a + 0.5 * t.theta_r],
    )
    .map_err(|e| bad("cell", e.to_string()))?;
    let c = &spec.controller;
    let diag = |v: [f64; 3]| nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(v));
    let kp = c.kp.map_or_else(ThesisGains::joint_kp, diag);
    let kd = c.kd.map_or_else(ThesisGains::joint_kd, diag);
    let [kpa, kpr] = ThesisGains::task_kp();
    let task_kp = [
        c.kp_absolute.map_or(kpa, diag),
        c.kp_relative.map_or(kpr, diag),
    ];
    let force_loop = || {
        InternalForceLoop::new(
            ThesisGains::kf() * (c.k_f / 3.5),
            nalgebra::Vector3::zeros(),
        )
    };
    let law = match c.space {
        Space::Joint => {
            let mut law = KinetostaticFiltering::new(same_for_both(kp), same_for_both(kd), c.alpha)
                .map_err(|e| bad("controller", e.to_string()))?;
            if c.force_loop {
                law = law.with_force_loop(
                    force_loop().map_err(|e| bad("controller.k_f", e.to_string()))?,
                );
            }
            PlanarLaw::JointSpace(law)
        }
        Space::Operational => {
            let mut law =
                TaskSpaceFiltering::new(task_kp, Damping::Joint(same_for_both(kd)), c.alpha)
                    .map_err(|e| bad("controller", e.to_string()))?;
            if c.force_loop {
                law = law.with_force_loop(
                    force_loop().map_err(|e| bad("controller.k_f", e.to_string()))?,
                );
            }
            PlanarLaw::TaskSpace(law)
        }
        Space::Kinematic => {
            return Err(bad(
                "controller.space",
                "kinematic control has no planar regulator".into(),
            ));
        }
    };
    let start = cell
        .start_pose(&cell.start)
        .expect("checked when the cell was loaded");
    let q0 = start.q_planar.map(nalgebra::Vector3::from);
    let mass = match spec.object {
        ObjectSpec::Rigid { mass, .. } => mass,
        _ => 0.0,
    };
    // The controller works with its own estimate of the dynamics, (4.17) and (4.24); the
    // returned cell is the true one, for the predictor.
    let estimate = model.with_scaled_dynamics(c.arm_mass_estimate);
    let reg = PlanarRegulator::new(estimate, law, &q0, c.object_mass_estimate.unwrap_or(mass))
        .map_err(|e| bad("controller", e.to_string()))?;
    Ok((model, reg))
}

pub(crate) fn task(spec: &RunSpec, cell: &Cell) -> PlanarTask {
    let phases = spec
        .phases
        .iter()
        .map(|p| PlanarPhase {
            duration: p.duration,
            p_a: p.p_a.into(),
            theta_a: p.theta_a,
            p_r: p.p_r.into(),
            theta_r: p.theta_r,
        })
        .collect();
    PlanarTask {
        start: cell.start,
        phases,
    }
}

/// `h_int = V† h` at the midpoint of the end effectors, W, from the plant's true wrenches (the
/// sensors may saturate; their readings are what the controller sees).
pub fn internal_world(truth: &Truth) -> Vector6<f64> {
    let (p1, p2) = (
        truth.ee[0].translation.vector,
        truth.ee[1].translation.vector,
    );
    let grasp = Grasp::from_positions(&p1, &p2, &(0.5 * (p1 + p2)));
    let mut stacked = cooperative::Vector12::zeros();
    stacked.fixed_rows_mut::<6>(0).copy_from(&truth.wrench[0]);
    stacked.fixed_rows_mut::<6>(6).copy_from(&truth.wrench[1]);
    internal_wrench(&grasp, &stacked)
}

fn steady_of(
    telemetry: &Telemetry,
    world: &Vector6<f64>,
    plane: &cooperative::planar::PlanarFrame,
) -> Steady {
    let mut s = Steady::default();
    s.internal_force_world.copy_from_slice(world.as_slice());
    let (f, mu) = (world.fixed_rows::<3>(0), world.fixed_rows::<3>(3));
    s.internal_force_planar = [
        f.dot(plane.x_axis()),
        f.dot(plane.y_axis()),
        mu.dot(&plane.normal()),
    ];
    s.absolute_error.copy_from_slice(&telemetry.task_error[..3]);
    s.relative_error
        .copy_from_slice(&telemetry.task_error[3..6]);
    for k in 0..2 {
        s.joint_error[3 * k..3 * k + 3].copy_from_slice(&telemetry.joint_error[k][..3]);
    }
    s
}

fn flatten(s: &Steady) -> Vec<f64> {
    s.internal_force_world
        .iter()
        .chain(&s.internal_force_planar)
        .chain(&s.absolute_error)
        .chain(&s.relative_error)
        .chain(&s.joint_error)
        .copied()
        .collect()
}

fn unflatten(v: &[f64]) -> Steady {
    let mut s = Steady::default();
    s.internal_force_world.copy_from_slice(&v[0..6]);
    s.internal_force_planar.copy_from_slice(&v[6..9]);
    s.absolute_error.copy_from_slice(&v[9..12]);
    s.relative_error.copy_from_slice(&v[12..15]);
    s.joint_error.copy_from_slice(&v[15..21]);
    s
}

/// Runs one variant. `on_tick` sees every control tick (logging, progress).
pub fn run(
    spec: &RunSpec,
    file: &Path,
    models_dir: &Path,
    on_tick: &mut dyn FnMut(&Tick),
) -> Result<Outcome, RunError> {
    if spec.controller.space == Space::Kinematic {
        return crate::kinematic::run_kinematic(spec, file, models_dir, on_tick);
    }
    let wall = Instant::now();
    let dir = file.parent().unwrap_or(Path::new("."));
    let cell = Cell::from_file(&dir.join(&spec.cell), models_dir)?;
    let config = plant_config(spec, &cell);
    let mut plant: Box<dyn Plant> =
        match spec.plant.kind {
            PlantKind::Rapier => Box::new(RapierPlant::new(&config).map_err(|e| {
                InputError::new(file, format!("variants (`{}`).plant", spec.name), e)
            })?),
            PlantKind::Reference => Box::new(ReferencePlant::new(&config).map_err(|e| {
                InputError::new(file, format!("variants (`{}`).plant", spec.name), e)
            })?),
        };
    let (model, mut controller) = regulator(spec, &cell, file)?;
    let task = task(spec, &cell);
    let mut m = Measurement {
        time: 0.0,
        arms: [0, 1].map(|k| ArmMeasurement::zeros(config.arms[k].model.dof())),
    };
    let mut cmd = controller.new_command();
    let period = ports::CONTROL_PERIOD;
    let ticks = (spec.duration / period).round() as usize;
    let window_start = ticks.saturating_sub((spec.steady_state_window / period).round() as usize);
    let (mut sum, mut first, mut last) = (vec![0.0; 21], None::<Vec<f64>>, vec![0.0; 21]);
    let mut sum_sq = [0.0; 3];
    let mut saturated = false;
    let control_error = |time: f64, error: ControlError| RunError::Control {
        variant: spec.name.clone(),
        time,
        error,
    };
    let mut sampling = Sampling::new(spec.controller.velocity, spec.controller.delay, period);
    for tick in 0..ticks {
        plant.sense(&mut m);
        sampling.measure(&mut m);
        let (reference, _) = task.at(m.time);
        controller.set_reference(reference);
        controller
            .update(&m, &mut cmd)
            .map_err(|e| control_error(m.time, e))?;
        let torques = cmd.arms.each_ref().map(|a| match a {
            ArmCommand::Torque(t) => t,
            ArmCommand::Position { .. } => unreachable!("the planar regulators command torques"),
        });
        let world = internal_world(plant.truth());
        saturated |= m.arms.iter().any(|a| a.wrench_saturated);
        on_tick(&Tick {
            time: m.time,
            measurement: &m,
            telemetry: controller.telemetry(),
            truth: plant.truth(),
            reference: &reference,
            spatial_reference: None,
            command: &cmd,
            internal_world: world,
        });
        if tick >= window_start {
            let v = flatten(&steady_of(controller.telemetry(), &world, &cell.plane));
            sum.iter_mut().zip(&v).for_each(|(s, x)| *s += x);
            sum_sq
                .iter_mut()
                .zip(&v[6..9])
                .for_each(|(s, x)| *s += x * x);
            first.get_or_insert_with(|| v.clone());
            last = v;
        }
        let applied = sampling.actuate(torques);
        plant
            .advance([&applied[0], &applied[1]], period)
            .map_err(|divergence| RunError::Diverged {
                variant: spec.name.clone(),
                divergence,
            })?;
    }
    let n = (ticks - window_start).max(1) as f64;
    let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
    let drift: Vec<f64> = last
        .iter()
        .zip(
            first
                .unwrap_or_default()
                .iter()
                .chain(std::iter::repeat(&0.0)),
        )
        .map(|(l, f)| l - f)
        .collect();
    let window_std = [0, 1, 2].map(|k| (sum_sq[k] / n - mean[6 + k] * mean[6 + k]).max(0.0).sqrt());
    // Settled: the internal force steady (1 % or 0.5 N) and the task errors no longer moving
    // (their drift over the window below 1 % of their value, or 0.1 mm / 0.1 mrad).
    let settled = (0..3).all(|k| {
        let tol = (0.01 * mean[6 + k].abs()).max(0.5);
        window_std[k] < tol && drift[6 + k].abs() < tol
    }) && (9..15).all(|k| drift[k].abs() < (0.01 * mean[k].abs()).max(1e-4));
    let predicted = predict(spec, &cell, &model, &controller, &task, plant.truth())?;
    let truth = plant.truth();
    Ok(Outcome {
        name: spec.name.clone(),
        description: spec.description.clone(),
        space: match spec.controller.space {
            Space::Joint => "joint",
            Space::Operational => "operational",
            Space::Kinematic => unreachable!("dispatched to the kinematic runner"),
        },
        alpha: spec.controller.alpha,
        force_loop: spec.controller.force_loop,
        object: match spec.object {
            ObjectSpec::None => "none",
            ObjectSpec::Rigid { .. } => "rigid",
            ObjectSpec::Compliant { .. } => "compliant",
        },
        plant: match spec.plant.kind {
            PlantKind::Rapier => "rapier",
            PlantKind::Reference => "reference",
        },
        steady_state: unflatten(&mean),
        drift: unflatten(&drift),
        window_std,
        settled,
        predicted,
        sensor_saturated: saturated,
        torque_saturations: truth.torque_saturations,
        sim_time_s: truth.time,
        wall_time_s: wall.elapsed().as_secs_f64(),
        kinematic: None,
    })
}

/// The predictor's steady state for the run's goal.
fn predict(
    spec: &RunSpec,
    cell: &Cell,
    model: &PlanarCell,
    controller: &PlanarRegulator,
    task: &PlanarTask,
    truth: &Truth,
) -> Result<Steady, RunError> {
    let Some(object) = planar_object(spec, cell) else {
        return Ok(Steady::default());
    };
    let q0 = cell
        .start_pose(&cell.start)
        .expect("checked when the cell was loaded")
        .q_planar
        .map(nalgebra::Vector3::from);
    let mut reg = controller.clone();
    reg.set_reference(task.goal());
    let ss =
        predict_planar(model, &object, &q0, &mut reg, None).map_err(|e| RunError::Control {
            variant: spec.name.clone(),
            time: truth.time,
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
    let (x, y, nrm) = (
        cell.plane.x_axis(),
        cell.plane.y_axis(),
        cell.plane.normal(),
    );
    let f = x * ss.internal_wrench[0] + y * ss.internal_wrench[1];
    let mu = nrm * ss.internal_wrench[2];
    s.internal_force_world = [f.x, f.y, f.z, mu.x, mu.y, mu.z];
    Ok(s)
}

/// The predictor's model of the run's object; `None` without an object.
pub(crate) fn planar_object(spec: &RunSpec, cell: &Cell) -> Option<PlanarObject> {
    Some(match &spec.object {
        ObjectSpec::None => return None,
        ObjectSpec::Rigid { mass, .. } => PlanarObject::Rigid { mass: *mass },
        ObjectSpec::Compliant { stiffness, .. } => {
            // The plant's spring acts along the rest absolute frame; pick its stiffness along
            // the planar x, y and the normal.
            let start = cell
                .start_pose(&cell.start)
                .expect("checked when the cell was loaded");
            let ra = cooperative::absolute_pose::absolute_pose(&start.ee[0], &start.ee[1]).rotation;
            let along = |u: Vector3<f64>| {
                let local = ra.inverse() * u;
                (0..3)
                    .max_by(|&a, &b| local[a].abs().total_cmp(&local[b].abs()))
                    .expect("three axes")
            };
            let (px, py, n) = (
                along(*cell.plane.x_axis()),
                along(*cell.plane.y_axis()),
                along(cell.plane.normal()),
            );
            PlanarObject::Compliant {
                mass: 0.0,
                stiffness: Matrix3::from_diagonal(&Vector3::new(
                    stiffness[px],
                    stiffness[py],
                    stiffness[3 + n],
                )),
            }
        }
    })
}
