//! The one closed loop of every run, linearisation and study: plant, sampling, controller and
//! the command held between two control instants. One control period is three stages:
//!
//! 1. [`ClosedLoop::sense`]: the plant's sensors, then the [`Sampling`] (difference velocities);
//! 2. [`ClosedLoop::control`]: **the controller runs here** — a [`Controller`] reads the
//!    [`ports::Measurement`] and answers a [`ports::Command`] (torques or position references);
//! 3. [`ClosedLoop::actuate`]: the command (delayed by the sampling if asked) is held by the
//!    plant for one period; position references go through the plant's axis loops.
//!
//! [`ClosedLoop::step`] runs the three; a runner that logs or measures calls them one by one
//! and looks at the loop between stages 2 and 3.

use control::{ControlError, Controller};
use ports::{ArmMeasurement, Command, Measurement};
use sim::{Divergence, Plant};

use crate::sampling::Sampling;

/// Plant + sampling + controller + held command. `P` and `C` may be trait objects.
pub struct ClosedLoop<P: Plant + ?Sized, C: Controller + ?Sized> {
    pub plant: Box<P>,
    pub controller: Box<C>,
    pub sampling: Sampling,
    /// The measurement of the current period (after the sampling).
    pub measurement: Measurement,
    /// The controller's answer of the current period.
    pub command: Command,
    /// Control period, s.
    pub period: f64,
}

/// Why a control period could not be completed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The controller refused the measurement, at `time`.
    Control {
        time: f64,
        error: ControlError,
    },
    Diverged(Divergence),
}

impl<P: Plant + ?Sized, C: Controller + ?Sized> ClosedLoop<P, C> {
    pub fn new(plant: Box<P>, controller: Box<C>, sampling: Sampling, period: f64) -> Self {
        let measurement = Measurement {
            time: 0.0,
            arms: (controller.dofs().iter())
                .map(|&n| ArmMeasurement::zeros(n))
                .collect(),
        };
        let command = controller.new_command();
        Self {
            plant,
            controller,
            sampling,
            measurement,
            command,
            period,
        }
    }

    /// Stage 1: read the sensors into [`Self::measurement`] and apply the sampling.
    pub fn sense(&mut self) {
        self.plant.sense(&mut self.measurement);
        self.sampling.measure(&mut self.measurement);
    }

    /// Stage 2: the controller answers the measurement into [`Self::command`].
    pub fn control(&mut self) -> Result<(), StepError> {
        self.controller
            .update(&self.measurement, &mut self.command)
            .map_err(|error| StepError::Control {
                time: self.measurement.time,
                error,
            })
    }

    /// Stage 3: the plant holds the command (or, with a delay, the one computed `delay` periods
    /// ago) for one period.
    pub fn actuate(&mut self) -> Result<(), StepError> {
        let held = self.sampling.actuate(&self.command);
        self.plant
            .advance(held, self.period)
            .map_err(StepError::Diverged)
    }

    /// One control period: sense, control, actuate.
    pub fn step(&mut self) -> Result<(), StepError> {
        self.sense();
        self.control()?;
        self.actuate()
    }
}
