//! Discrete-time stability of a planar regulation variant about its steady state.
//!
//! The closed loop the thesis ran is sampled: every 2 ms the law reads the sensors and its
//! torques are held for the period. Its one-period map `x_{k+1} = F(x_k)`, `x = [q_1; q_2; q̇_1;
//! q̇_2]` (sense → law → torques held → reference plant), is linearised about the state the run
//! reaches at its end, by central differences, and `A = ∂F/∂x` is decomposed: the sampled loop
//! is asymptotically stable there iff its spectral radius `ρ(A) < 1`; an eigenvalue at 1 is a
//! direction along which the state may rest anywhere (a continuum of equilibria), i.e. drift.
//! Sensors are ideal for the linearisation (no range, quantisation or noise: none of them is
//! differentiable), and the object must be compliant or absent: the state of a rigid closed
//! chain is constrained and not a free `x`.

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use ports::{ArmCommand, ArmMeasurement, Command, Measurement};
use serde::Serialize;
use sim::reference::ReferencePlant;
use sim::{FtSensor, Plant};

use crate::InputError;
use crate::cell::Cell;
use crate::run::{RunError, plant_config, regulator, task};
use crate::spec::{ObjectSpec, RunSpec, Space};
use control::{Controller, PlanarRegulator};

/// Central-difference step on joint positions (rad, m) and velocities (rad/s, m/s).
const STEP: f64 = 1e-6;

/// Eigenvalues within this distance of 1 count as neutral (drift) modes.
pub const NEUTRAL: f64 = 1e-6;

/// The linearised sampled loop of one variant.
#[derive(Debug, Clone, Serialize)]
pub struct Spectrum {
    pub name: String,
    pub space: &'static str,
    pub alpha: f64,
    pub force_loop: bool,
    pub object: &'static str,
    /// Eigenvalues `(re, im)` of the one-period map, by decreasing modulus.
    pub eigenvalues: Vec<(f64, f64)>,
    /// `max |λ|`.
    pub spectral_radius: f64,
    /// Eigenvalues within [`NEUTRAL`] of 1.
    pub neutral_modes: usize,
    /// Control period `T` of the analysed loop, s.
    pub period_s: f64,
    /// Time constant of the slowest mode, `−T / ln ρ` (s); `None` when `ρ ≥ 1`.
    /// `ln ρ / T` is its growth (> 0) or decay (< 0) rate, 1/s.
    pub slowest_time_constant_s: Option<f64>,
    /// `‖F(x*) − x*‖∞` at the linearisation point: how far it is from an equilibrium.
    pub fixed_point_residual: f64,
}

/// Runs the variant on the reference plant with ideal sensors for its duration, then
/// linearises the one-period map at the state reached. `period` is the control period (s): the
/// thesis' [`ports::CONTROL_PERIOD`], or another to see how the sampling matters; the plant's
/// step must divide it.
pub fn spectrum(
    spec: &RunSpec,
    file: &Path,
    models_dir: &Path,
    period: f64,
) -> Result<Spectrum, RunError> {
    let bad = |field: &str, why: String| {
        RunError::Input(InputError::new(
            file,
            format!("variants (`{}`).{field}", spec.name),
            why,
        ))
    };
    if !matches!(spec.controller.space, Space::Joint | Space::Operational) {
        return Err(bad(
            "controller.space",
            "stability is analysed for the planar regulators (joint or operational)".into(),
        ));
    }
    if matches!(spec.object, ObjectSpec::Rigid { .. }) {
        return Err(bad(
            "object",
            "a rigid object constrains the state; analyse a compliant object or none".into(),
        ));
    }
    let steps = period / spec.plant.dt;
    if !(period.is_finite() && period > 0.0 && steps >= 0.5 && (steps - steps.round()).abs() < 1e-9)
    {
        return Err(bad(
            "plant.dt",
            format!(
                "the control period {period} s must be a whole number of plant steps of {} s",
                spec.plant.dt
            ),
        ));
    }
    let dir = file.parent().unwrap_or(Path::new("."));
    let cell = Cell::from_file(&dir.join(&spec.cell), models_dir)?;
    let mut config = plant_config(spec, &cell);
    config.ft_sensor = FtSensor::ideal();
    config.resolver_quantum = None;
    let mut plant = ReferencePlant::new(&config).map_err(|e| bad("plant", e))?;
    let (_, mut controller) = regulator(spec, &cell, file)?;
    let task = task(spec, &cell);
    let mut loop_ = SampledLoop {
        measurement: Measurement {
            time: 0.0,
            arms: [0, 1].map(|k| ArmMeasurement::zeros(config.arms[k].model.dof())),
        },
        command: controller.new_command(),
        name: &spec.name,
        period,
    };
    let ticks = (spec.duration / period).round() as usize;
    for _ in 0..ticks {
        let (reference, _) = task.at(plant.truth().time);
        controller.set_reference(reference);
        loop_.tick(&mut plant, &mut controller)?;
    }
    controller.set_reference(task.goal());
    let x0 = plant.state();
    let fx0 = loop_.map(&mut plant, &mut controller, &x0)?;
    let n = x0.len();
    let mut a = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut x = x0.clone();
        x[j] += STEP;
        let plus = loop_.map(&mut plant, &mut controller, &x)?;
        x[j] -= 2.0 * STEP;
        let minus = loop_.map(&mut plant, &mut controller, &x)?;
        a.set_column(j, &((plus - minus) / (2.0 * STEP)));
    }
    let eigenvalues = eigenvalues(a).ok_or_else(|| RunError::Analysis {
        variant: spec.name.clone(),
        reason: "the Schur iteration on the one-period map did not converge".into(),
    })?;
    let spectral_radius = eigenvalues.first().map_or(0.0, |l| l.0.hypot(l.1));
    Ok(Spectrum {
        name: spec.name.clone(),
        space: match spec.controller.space {
            Space::Joint => "joint",
            _ => "operational",
        },
        alpha: spec.controller.alpha,
        force_loop: spec.controller.force_loop,
        object: match spec.object {
            ObjectSpec::None => "none",
            _ => "compliant",
        },
        neutral_modes: eigenvalues
            .iter()
            .filter(|l| (l.0 - 1.0).hypot(l.1) < NEUTRAL)
            .count(),
        slowest_time_constant_s: (spectral_radius < 1.0).then(|| -period / spectral_radius.ln()),
        period_s: period,
        spectral_radius,
        eigenvalues,
        fixed_point_residual: (fx0 - x0).amax(),
    })
}

/// Eigenvalues by decreasing modulus; `None` if the Schur iteration does not converge.
fn eigenvalues(a: DMatrix<f64>) -> Option<Vec<(f64, f64)>> {
    let schur = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 10_000)?;
    let mut l: Vec<(f64, f64)> = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    l.sort_by(|p, q| {
        q.0.hypot(q.1)
            .total_cmp(&p.0.hypot(p.1))
            .then(q.1.total_cmp(&p.1))
    });
    Some(l)
}

/// One period of the sampled loop, the same as [`crate::run::run`]'s.
struct SampledLoop<'a> {
    measurement: Measurement,
    command: Command,
    name: &'a str,
    period: f64,
}

impl SampledLoop<'_> {
    fn tick(
        &mut self,
        plant: &mut ReferencePlant,
        controller: &mut PlanarRegulator,
    ) -> Result<(), RunError> {
        plant.sense(&mut self.measurement);
        controller
            .update(&self.measurement, &mut self.command)
            .map_err(|error| RunError::Control {
                variant: self.name.to_string(),
                time: self.measurement.time,
                error,
            })?;
        let torques = self.command.arms.each_ref().map(|a| match a {
            ArmCommand::Torque(t) => t,
            ArmCommand::Position { .. } => unreachable!("the planar regulators command torques"),
        });
        plant
            .advance(torques, self.period)
            .map_err(|divergence| RunError::Diverged {
                variant: self.name.to_string(),
                divergence,
            })
    }

    /// `F(x)`: the state one period after `x`.
    fn map(
        &mut self,
        plant: &mut ReferencePlant,
        controller: &mut PlanarRegulator,
        x: &DVector<f64>,
    ) -> Result<DVector<f64>, RunError> {
        plant.set_state(x).map_err(|reason| RunError::Analysis {
            variant: self.name.to_string(),
            reason,
        })?;
        self.tick(plant, controller)?;
        Ok(plant.state())
    }
}
