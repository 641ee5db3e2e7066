//! One regulation experiment for every dimension: a regulator holding its task's goal, the
//! steady-state window, the settled rule, the predictor's equilibrium and the outcome — written
//! once here, instantiated for the planar joints (`crate::planar::Planar`: the thesis' planar
//! cell, joints 1, 4, 6 and the slide braked) and for the whole arms (`crate::spatial::Spatial`:
//! the laws of dimension 6). A [`Dimension`] says what it samples at each tick, where in a sample
//! the internal wrench and the task errors sit, and how its window projects onto the reported
//! figures (the planar figures of a whole-arm run are made there, once).

use std::ops::{ControlFlow, Range};

use control::{Controller, Telemetry};
use cooperative::planar::PlanarCooperative;
use sim::{Plant, PlantConfig};

use crate::closed_loop::ClosedLoop;
use crate::experiment::Experiment;
use crate::outcome::internal_world;
use crate::outcome::{Figures, InternalComponents, Outcome, RunError, Tick, WindowSums};
use crate::outcome::{Regulation, regulation_settled};
use crate::sampling::Sampling;
use crate::spec::RunSpec;
use crate::variant::Variant;

/// Where the figures of a window sample sit.
pub(crate) struct Layout {
    /// Entries of a sample.
    pub len: usize,
    /// The internal wrench the settled rule reads (planar: `[f_x, f_y, μ_z]`; whole arms: the
    /// six components in W).
    pub force: Range<usize>,
    /// The task errors the settled rule reads.
    pub errors: Range<usize>,
    /// The entries whose spread over the window is kept: `force` first, then any others.
    pub spread: Vec<usize>,
}

/// The window's statistics at the end of a run: mean and drift of every sample entry, the spread
/// of the layout's `spread` entries (in their order).
pub(crate) struct Window {
    pub mean: Vec<f64>,
    pub drift: Vec<f64>,
    pub spread: Vec<f64>,
}

/// What one dimension of regulation adds to the experiment.
pub(crate) trait Dimension {
    type Law: Controller;

    fn plant_config(&self) -> &PlantConfig;
    /// The law following its task (taken once, when the run starts).
    fn take_law(&mut self) -> Self::Law;
    fn layout(&self) -> Layout;
    /// The figures of one tick, into `out` (`layout().len` entries), from the true internal
    /// wrench `world` (W) and the law's telemetry.
    fn sample(&self, world: &InternalComponents, telemetry: &Telemetry, out: &mut [f64]);
    /// The planar reference the tick hands the logs (none without a planar set-up).
    fn reference(&self, law: &Self::Law) -> Option<PlanarCooperative>;
    /// Sees every tick (the figures of the motion).
    fn observe(&mut self, tick: &Tick);
    /// The report of the run at time `time`, its law `law` and window `window`: the steady
    /// state, its drift and the predictor's equilibrium in `regulation`'s common form, beside the
    /// dimension's own figures.
    fn figures(
        self,
        law: &Self::Law,
        time: f64,
        window: Window,
        regulation: RegulationHeader,
    ) -> Result<Figures, RunError>;
}

/// What every regulation report starts from: the law's α and whether its force loop is on.
pub(crate) struct RegulationHeader {
    pub alpha: f64,
    pub force_loop: bool,
}

impl RegulationHeader {
    /// The common figures of a window projected by `steady`.
    pub fn regulation(
        self,
        steady_state: crate::outcome::Steady,
        drift: crate::outcome::Steady,
        window_std: [f64; 3],
        predicted: crate::outcome::Steady,
    ) -> Regulation {
        Regulation {
            alpha: self.alpha,
            force_loop: self.force_loop,
            steady_state,
            drift,
            window_std,
            predicted,
        }
    }
}

/// A regulation run in progress, of dimension `D`.
pub(crate) struct RegulationRun<'a, D: Dimension> {
    variant: &'a Variant,
    dimension: D,
    window: WindowSums,
    layout: Layout,
    /// Scratch: the current tick's sample.
    sample: Vec<f64>,
    saturated: bool,
}

impl<'a, D: Dimension> RegulationRun<'a, D> {
    pub(crate) fn new(variant: &'a Variant, dimension: D) -> Self {
        let spec = &variant.spec;
        let period = ports::CONTROL_PERIOD;
        let ticks = (spec.duration / period).round() as usize;
        let layout = dimension.layout();
        Self {
            variant,
            window: WindowSums::new(
                ticks,
                spec.steady_state_window,
                period,
                layout.len,
                &layout.spread,
            ),
            sample: vec![0.0; layout.len],
            layout,
            dimension,
            saturated: false,
        }
    }

    fn spec(&self) -> &RunSpec {
        &self.variant.spec
    }
}

impl<D: Dimension> Experiment for RegulationRun<'_, D> {
    type Law = D::Law;

    fn plant_config(&self) -> &PlantConfig {
        self.dimension.plant_config()
    }

    fn law(&mut self) -> Result<D::Law, RunError> {
        Ok(self.dimension.take_law())
    }

    fn sampling(&self) -> Sampling {
        let c = &self.spec().controller;
        Sampling::new(c.velocity, c.delay, ports::CONTROL_PERIOD)
    }

    fn observe(
        &mut self,
        tick: usize,
        lp: &ClosedLoop<dyn Plant, D::Law>,
        on_tick: &mut dyn FnMut(&Tick) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        let m = &lp.measurement;
        let world = internal_world(lp.plant.truth());
        self.saturated |= m.arms.iter().any(|a| a.wrench_saturated);
        let reference = self.dimension.reference(&lp.controller);
        let view = Tick {
            time: m.time,
            measurement: m,
            telemetry: lp.controller.telemetry(),
            truth: lp.plant.truth(),
            reference: reference.as_ref(),
            spatial_reference: None,
            command: &lp.command,
            internal_world: world,
        };
        self.dimension.observe(&view);
        if tick >= self.window.start() {
            self.dimension
                .sample(&world, lp.controller.telemetry(), &mut self.sample);
            self.window.add(tick, &self.sample);
        }
        on_tick(&view)
    }

    fn finish(self, lp: ClosedLoop<dyn Plant, D::Law>, ticks: usize) -> Result<Outcome, RunError> {
        let window = Window {
            mean: self.window.mean(ticks),
            drift: self.window.drift(),
            spread: self.window.std(ticks),
        };
        let (force, errors) = (self.layout.force.clone(), self.layout.errors.clone());
        let settled = regulation_settled(
            (
                &window.mean[force.clone()],
                &window.spread[..force.len()],
                &window.drift[force],
            ),
            (&window.mean[errors.clone()], &window.drift[errors]),
        );
        let resolved = &self.variant.controller;
        let header = RegulationHeader {
            alpha: resolved.alpha(),
            force_loop: resolved.force_loop(),
        };
        let time = lp.plant.truth().time;
        let figures = self
            .dimension
            .figures(&lp.controller, time, window, header)?;
        Ok(Outcome::of_run(
            &self.variant.spec,
            lp.plant.as_ref(),
            settled,
            self.saturated,
            figures,
        ))
    }
}
