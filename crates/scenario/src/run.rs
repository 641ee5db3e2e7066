//! One run of a compiled scenario variant ([`Variant`]), for every kind of experiment: the plant
//! built from the variant's configuration ([`crate::spec::PlantKind::build`]), the [`ClosedLoop`] driven for the
//! run's duration, and the experiment's own figures ([`Experiment`]): the steady state of a
//! planar regulation run ([`crate::planar`]), of a spatial one ([`crate::spatial`]), the errors
//! of a kinematic run ([`crate::kinematic`]).

use std::ops::ControlFlow;
use std::path::Path;
use std::time::Instant;

use sim::Plant;

pub use crate::outcome::internal_world;
pub use crate::outcome::{
    Figures, InternalComponents, KinematicOutcome, MotionFigures, Outcome, PhaseFigures,
    Regulation, RmsPeak, RunError, SpatialFigures, Steady, Tick,
};
pub use crate::planar::ExternalLaw;

use crate::closed_loop::{ClosedLoop, StepError};
use crate::experiment::Experiment;
use crate::regulation::RegulationRun;
use crate::spec::RunSpec;
use crate::variant::{RunKind, Variant};

/// A failed control period as the run's error.
pub(crate) fn step_error(variant: &str, e: StepError) -> RunError {
    match e {
        StepError::Control { time, error } => RunError::Control {
            variant: variant.to_string(),
            time,
            error,
        },
        StepError::Diverged(divergence) => RunError::Diverged {
            variant: variant.to_string(),
            divergence,
        },
    }
}

/// A spatial regulation run on arms of `N` joints.
fn drive_whole_arms<const N: usize, const K: usize>(
    variant: &Variant,
    on_tick: &mut dyn FnMut(&Tick) -> ControlFlow<()>,
) -> Result<Outcome, RunError> {
    let whole_arms = crate::spatial::Spatial::<N, K>::new(variant)?;
    drive(RegulationRun::new(variant, whole_arms), variant, on_tick)
}

fn drive<E: Experiment>(
    mut experiment: E,
    variant: &Variant,
    on_tick: &mut dyn FnMut(&Tick) -> ControlFlow<()>,
) -> Result<Outcome, RunError> {
    let spec = &variant.spec;
    let plant = spec
        .plant
        .kind
        .build(experiment.plant_config())
        .map_err(|e| variant.input_error("plant", e.to_string()))?;
    let law: Box<E::Law> = Box::new(experiment.law()?);
    let mut lp: ClosedLoop<dyn Plant, E::Law> =
        ClosedLoop::new(plant, law, experiment.sampling(), ports::CONTROL_PERIOD);
    let ticks = (spec.duration / ports::CONTROL_PERIOD).round() as usize;
    let fail = |e| step_error(&spec.name, e);
    for tick in 0..ticks {
        lp.sense();
        lp.control().map_err(fail)?;
        if experiment.observe(tick, &lp, on_tick).is_break() {
            return Err(RunError::Stopped {
                variant: spec.name.clone(),
                time: lp.measurement.time,
            });
        }
        lp.actuate().map_err(fail)?;
    }
    experiment.finish(lp, ticks)
}

/// Compiles and runs one variant ([`Variant::compile`], [`run_variant`]). `on_tick` sees every
/// control tick (logging, progress).
pub fn run(
    spec: &RunSpec,
    file: &Path,
    models_dir: &Path,
    on_tick: &mut dyn FnMut(&Tick),
) -> Result<Outcome, RunError> {
    let wall = Instant::now();
    let variant = Variant::compile(spec, file, models_dir)?;
    let mut outcome = run_variant(&variant, None, on_tick)?;
    outcome.wall_time_s = wall.elapsed().as_secs_f64();
    Ok(outcome)
}

/// Runs a compiled variant, the plant driven by `external` instead of the variant's law when
/// given (planar regulation variants only; see [`ExternalLaw`]).
pub fn run_variant(
    variant: &Variant,
    external: Option<Box<dyn ExternalLaw>>,
    on_tick: &mut dyn FnMut(&Tick),
) -> Result<Outcome, RunError> {
    run_variant_until(variant, external, &mut |tick| {
        on_tick(tick);
        ControlFlow::Continue(())
    })
}

/// [`run_variant`], stopped (with [`RunError::Stopped`]) at the first tick `on_tick` answers
/// `Break` to: an observer that cannot do its part (a log that cannot be written) ends the run
/// at once.
pub fn run_variant_until(
    variant: &Variant,
    external: Option<Box<dyn ExternalLaw>>,
    on_tick: &mut dyn FnMut(&Tick) -> ControlFlow<()>,
) -> Result<Outcome, RunError> {
    let wall = Instant::now();
    // An external law replaces a planar regulator; the other kinds refuse it.
    let refuse = |field: &str, what: &str| -> RunError {
        variant
            .input_error(
                field,
                format!("an external law drives planar regulation variants; this one {what}"),
            )
            .into()
    };
    let mut outcome = match variant.kind {
        RunKind::SpatialRegulation => {
            if external.is_some() {
                return Err(refuse("arms", "runs the whole arms"));
            }
            crate::whole_arm_gains::on_whole_arm_joints!(
                variant,
                drive_whole_arms(variant, on_tick)
            )?
        }
        RunKind::Kinematic => {
            if external.is_some() {
                return Err(refuse("controller.kind", "is kinematic (CLIK)"));
            }
            drive(
                crate::kinematic::KinematicRun::new(variant)?,
                variant,
                on_tick,
            )?
        }
        RunKind::PlanarRegulation => {
            let planar = crate::planar::Planar::new(variant, external)?;
            drive(RegulationRun::new(variant, planar), variant, on_tick)?
        }
    };
    outcome.wall_time_s = wall.elapsed().as_secs_f64();
    Ok(outcome)
}
