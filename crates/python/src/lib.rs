//! The Python package `coop_testbed` (module `coop_testbed._native`): the testbed's models,
//! kinetostatics, runs and sweeps from Python, NumPy arrays back, and control laws written in
//! Python. Everything here calls the Rust crates; nothing is re-implemented.
//!
//! * [`model`]: `Model` (the algorithms of `run-scenario model`);
//! * [`kinetostatics`]: `Grasp` (spatial or planar), `cooperative_variables`;
//! * [`planar`]: `PlanarCell`, the controller's model of the planar cell;
//! * [`runs`]: `Scenario`, `RunResult`, `sweep`;
//! * [`law`]: a Python law as the run's external law, and its `Measurement`;
//! * [`errors`]: the exceptions.

mod convert;
mod errors;
mod kinetostatics;
mod law;
mod model;
mod planar;
mod runs;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CONTROL_PERIOD", ports::CONTROL_PERIOD)?;
    m.add_class::<model::Model>()?;
    m.add_class::<kinetostatics::Grasp>()?;
    m.add_function(wrap_pyfunction!(kinetostatics::cooperative_variables, m)?)?;
    m.add_class::<planar::PlanarCell>()?;
    m.add_class::<planar::PlanarKinematics>()?;
    m.add_class::<law::Measurement>()?;
    m.add_class::<runs::Scenario>()?;
    m.add_class::<runs::RunResult>()?;
    m.add_function(wrap_pyfunction!(runs::sweep, m)?)?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("DivergedError", py.get_type::<errors::DivergedError>())?;
    m.add("ControllerError", py.get_type::<errors::ControllerError>())?;
    m.add("AnalysisError", py.get_type::<errors::AnalysisError>())?;
    Ok(())
}
