//! A control law written in Python, plugged into the run as a `scenario::run::ExternalLaw`:
//! every 2 ms the law gets a [`Measurement`] and answers the joint torques of both arms.
//!
//! Whatever the law does wrong stops the run with a `ControllerError`, never a crash: an
//! exception it raises (kept as the error's `__cause__`, traceback included), an answer that is
//! not two torque vectors, a vector of the wrong length (the error names the arm and the length
//! expected), a non-finite torque.

use std::sync::{Arc, Mutex};

use control::ControlError;
use cooperative::planar::PlanarCooperative;
use nalgebra::DVector;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use scenario::run::ExternalLaw;

use crate::convert::{array1, type_name};
use crate::errors::{ControllerError, input};
use crate::planar::cooperative_array;

/// What the law sees at one control instant: the same measurement the crate's laws get, and
/// the task's reference.
///
/// * `time`: s, simulated.
/// * `q`, `qd`: per arm (a pair `(arm 1, arm 2)`), the free joints (planar runs: joints 2, 3, 5),
///   rad and rad/s, as sampled (the variant's velocity source and resolver quantum).
/// * `wrench`: per arm, the F/T sensor's `[f; μ]` in the end-effector frame: what the end
///   effector exerts on the object (compression shows as forces into it).
/// * `wrench_saturated`: per arm, whether the sensor hit its range in the last period.
/// * `reference`: the desired cooperative variables `[x_a, y_a, ϑ_a, x_r, y_r, ϑ_r]` at this
///   instant (planar frame, eq. (6.1)), following the task's phases.
#[pyclass(frozen, module = "coop_testbed")]
pub struct Measurement {
    #[pyo3(get)]
    time: f64,
    #[pyo3(get)]
    q: Py<PyTuple>,
    #[pyo3(get)]
    qd: Py<PyTuple>,
    #[pyo3(get)]
    wrench: Py<PyTuple>,
    #[pyo3(get)]
    wrench_saturated: (bool, bool),
    #[pyo3(get)]
    reference: Py<PyArray1<f64>>,
}

#[pymethods]
impl Measurement {
    fn __repr__(&self) -> String {
        format!("Measurement(time={:.4})", self.time)
    }
}

impl Measurement {
    fn new(
        py: Python<'_>,
        m: &ports::Measurement,
        reference: &PlanarCooperative,
    ) -> PyResult<Self> {
        let pair = |f: &dyn Fn(&ports::ArmMeasurement) -> &[f64]| -> PyResult<Py<PyTuple>> {
            Ok(PyTuple::new(py, m.arms.iter().map(|a| array1(py, f(a))))?.unbind())
        };
        Ok(Self {
            time: m.time,
            q: pair(&|a| a.q.as_slice())?,
            qd: pair(&|a| a.qd.as_slice())?,
            wrench: pair(&|a| a.wrench.as_slice())?,
            wrench_saturated: (m.arms[0].wrench_saturated, m.arms[1].wrench_saturated),
            reference: array1(py, &cooperative_array(reference)).unbind(),
        })
    }
}

/// The Python law and the slot where its failure waits for the run to return.
pub struct PyLaw {
    law: Py<PyAny>,
    pub failure: Arc<Mutex<Option<PyErr>>>,
}

impl std::fmt::Debug for PyLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("PyLaw")
    }
}

impl PyLaw {
    /// Checks `law` is callable and calls its `reset()` when it has one.
    pub fn new(law: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !law.is_callable() {
            return Err(input(format!(
                "controller: expected a callable law(measurement) -> torques, or an object with \
                 __call__ (and optionally reset()), got {}",
                type_name(law)
            )));
        }
        if let Ok(reset) = law.getattr("reset")
            && reset.is_callable()
        {
            reset.call0().map_err(|e| {
                let err = ControllerError::new_err(format!("controller.reset() raised: {e}"));
                err.set_cause(law.py(), Some(e));
                err
            })?;
        }
        Ok(Self {
            law: law.clone().unbind(),
            failure: Arc::new(Mutex::new(None)),
        })
    }

    fn call(
        &self,
        py: Python<'_>,
        m: &ports::Measurement,
        reference: &PlanarCooperative,
        tau: &mut [DVector<f64>],
    ) -> PyResult<()> {
        let at = format!("t = {:.4} s", m.time);
        let meas = Bound::new(py, Measurement::new(py, m, reference)?)?;
        let out = self.law.bind(py).call1((meas,)).map_err(|e| {
            let err = ControllerError::new_err(format!("the law raised at {at}: {e}"));
            err.set_cause(py, Some(e));
            err
        })?;
        let bad =
            |why: String| ControllerError::new_err(format!("the law's answer at {at}: {why}"));
        let arms: Vec<Bound<'_, PyAny>> = out
            .extract()
            .ok()
            .filter(|v: &Vec<Bound<'_, PyAny>>| v.len() == tau.len())
            .ok_or_else(|| {
                bad(format!(
                    "expected two torque vectors [arm 1, arm 2], got {}{}",
                    type_name(&out),
                    out.len()
                        .map(|n| format!(" of length {n}"))
                        .unwrap_or_default()
                ))
            })?;
        for (i, (a, t)) in arms.iter().zip(tau.iter_mut()).enumerate() {
            let n = t.len();
            let v: Vec<f64> = a.extract().map_err(|_| {
                bad(format!(
                    "arm {}: expected {n} torques (numbers), got {}",
                    i + 1,
                    type_name(a)
                ))
            })?;
            if v.len() != n {
                return Err(bad(format!(
                    "arm {}: {} torques, expected {n} (one per free joint)",
                    i + 1,
                    v.len()
                )));
            }
            if let Some((k, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(bad(format!("arm {}: torque {k} is {x}", i + 1)));
            }
            t.as_mut_slice().copy_from_slice(&v);
        }
        Ok(())
    }
}

impl ExternalLaw for PyLaw {
    fn torques(
        &mut self,
        m: &ports::Measurement,
        reference: &PlanarCooperative,
        tau: &mut [DVector<f64>],
    ) -> Result<(), ControlError> {
        Python::attach(|py| {
            self.call(py, m, reference, tau).map_err(|e| {
                let reason = e.to_string();
                *self.failure.lock().expect("no panic while held") = Some(e);
                ControlError::External { reason }
            })
        })
    }
}
