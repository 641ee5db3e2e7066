//! The part of a run that depends on the kind of experiment, behind one trait that the run loop
//! ([`crate::run`]) drives.

use std::ops::ControlFlow;

use control::Controller;
use sim::{Plant, PlantConfig};

use crate::closed_loop::ClosedLoop;
use crate::outcome::{Outcome, RunError, Tick};
use crate::sampling::Sampling;

/// What differs from one kind of experiment to another: the plant it needs, its law (with the
/// task), its sampling, what it measures at each tick and what it reports at the end.
pub trait Experiment {
    type Law: Controller;
    fn plant_config(&self) -> &PlantConfig;
    fn law(&mut self) -> Result<Self::Law, RunError>;
    fn sampling(&self) -> Sampling;
    /// Sees the loop after the controller answered, before the plant advances, and hands the
    /// tick to `on_tick`; its answer (`Break`: stop the run now).
    fn observe(
        &mut self,
        tick: usize,
        lp: &ClosedLoop<dyn Plant, Self::Law>,
        on_tick: &mut dyn FnMut(&Tick) -> ControlFlow<()>,
    ) -> ControlFlow<()>;
    fn finish(
        self,
        lp: ClosedLoop<dyn Plant, Self::Law>,
        ticks: usize,
    ) -> Result<Outcome, RunError>;
}
