//! `Scenario`: a scenario file, its variants and overrides, its runs (GIL released, so Python
//! threads run variants in parallel), and the sweeps of `run-scenario sweep`.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use scenario::run::{RunError, Tick, run_variant_until};
use scenario::spec::PlantKind;
use scenario::{RunSpec, Variant, planar};

use crate::convert::{table, type_name, vec_out};
use crate::errors::{AnalysisError, DivergedError, from_cli, from_run, input};
use crate::law::PyLaw;
use crate::planar::PlanarCell;

/// One scenario file with the overrides set on it. Immutable: [`Scenario::set`] answers a new
/// one, so one object can be shared by threads.
#[pyclass(frozen, module = "coop_testbed")]
pub struct Scenario {
    path: PathBuf,
    sets: Vec<String>,
    /// The variants kept (all when empty), as `--variant` picks them.
    only: Vec<String>,
    inner: scenario::Scenario,
}

/// A value of `.set` in TOML syntax (what `--set key=value` takes).
fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(b.is_true().to_string());
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(v.extract::<i64>()?.to_string());
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml_float(v.extract()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(serde_json::to_string(&s.to_str()?.to_string()).expect("a string serialises"));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("__array__")? {
        let items: Vec<Bound<'_, PyAny>> = v.extract()?;
        let parts: PyResult<Vec<String>> = items.iter().map(|x| toml_value(key, x)).collect();
        return Ok(format!("[{}]", parts?.join(", ")));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut parts = Vec::new();
        for (k, x) in d.iter() {
            let k: String = k.extract()?;
            parts.push(format!(
                "{} = {}",
                serde_json::to_string(&k).expect("a string serialises"),
                toml_value(key, &x)?
            ));
        }
        return Ok(format!("{{ {} }}", parts.join(", ")));
    }
    // NumPy scalars and other numbers.
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml_float(x));
    }
    Err(input(format!(
        "set: `{key}`: a {} has no scenario-file form (numbers, booleans, strings, lists, dicts)",
        type_name(v)
    )))
}

/// A float in TOML syntax: `inf` switches a runaway check off; the scenario's checks decide
/// where a non-finite value is refused.
fn toml_float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).expect("plain numbers and strings serialise");
    py.import("json")?.call_method1("loads", (text,))
}

impl Scenario {
    fn load_with(path: PathBuf, sets: Vec<String>, only: Vec<String>) -> PyResult<Self> {
        let mut inner = scenario::Scenario::from_file_for(&path, &sets, &only)
            .map_err(|e| input(e.to_string()))?;
        if let Some(v) = only
            .iter()
            .find(|v| !inner.runs.iter().any(|r| &r.name == *v))
        {
            let names: Vec<&str> = inner.runs.iter().map(|r| r.name.as_str()).collect();
            return Err(input(format!(
                "variants: `{v}` is not a variant of {} ({})",
                inner.name,
                names.join(", ")
            )));
        }
        if !only.is_empty() {
            inner.runs.retain(|r| only.contains(&r.name));
        }
        Ok(Self {
            path,
            sets,
            only,
            inner,
        })
    }

    fn spec(&self, variant: &str) -> PyResult<&RunSpec> {
        self.inner
            .runs
            .iter()
            .find(|r| r.name == variant)
            .ok_or_else(|| {
                let names: Vec<&str> = self.inner.runs.iter().map(|r| r.name.as_str()).collect();
                input(format!(
                    "variant: `{variant}` is not a variant of {} ({})",
                    self.inner.name,
                    names.join(", ")
                ))
            })
    }

    /// `variant` compiled ([`Variant::compile`]): its cell read, its controller resolved.
    fn compiled(&self, variant: &str) -> PyResult<Variant> {
        self.compile(self.spec(variant)?)
    }

    fn compile(&self, spec: &RunSpec) -> PyResult<Variant> {
        Variant::compile(spec, &self.path, &runner::paths::models_dir())
            .map_err(|e| input(e.to_string()))
    }

    /// The spec of `variant` with the run's own overrides (plant, duration) on top.
    fn run_spec(
        &self,
        variant: &str,
        plant: Option<&str>,
        duration: Option<f64>,
    ) -> PyResult<RunSpec> {
        self.spec(variant)?;
        let mut sets = self.sets.clone();
        sets.extend(runner::summary::overrides(&[], duration).map_err(from_cli)?);
        if let Some(p) = plant {
            if !PlantKind::ALL.iter().any(|k| k.name() == p) {
                let names: Vec<&str> = PlantKind::ALL.iter().map(|k| k.name()).collect();
                return Err(input(format!(
                    "plant: `{p}` is not a plant ({})",
                    names.join(", ")
                )));
            }
            sets.push(format!("plant.kind=\"{p}\""));
        }
        let s = scenario::Scenario::from_file_for(&self.path, &sets, &[variant.to_string()])
            .map_err(|e| input(e.to_string()))?;
        Ok(s.runs
            .into_iter()
            .find(|r| r.name == variant)
            .expect("the variant exists"))
    }
}

/// The signals of a run, recorded at every control tick; per-arm signals one list per arm.
struct Recorder {
    /// The cell's plane; `None` for three arms or more (no planar signals).
    plane: Option<robot::plane::PlanarFrame>,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    q_measured: Vec<Vec<f64>>,
    qd_measured: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
    tau_command: Vec<Vec<f64>>,
    wrench_sensed: Vec<Vec<f64>>,
    wrench_true: Vec<Vec<f64>>,
    h_int_world: Vec<f64>,
    h_int_planar: Vec<f64>,
    h_int_measured: Vec<f64>,
    task_error: Vec<f64>,
    joint_error: Vec<Vec<f64>>,
    reference: Vec<f64>,
    closure: Vec<f64>,
    dofs: Vec<usize>,
    task_len: usize,
    wrench_len: usize,
    internal_len: usize,
}

impl Recorder {
    fn new(plane: Option<robot::plane::PlanarFrame>, arms: usize) -> Self {
        let e = || vec![Vec::new(); arms];
        Self {
            plane,
            t: Vec::new(),
            q: e(),
            qd: e(),
            q_measured: e(),
            qd_measured: e(),
            tau: e(),
            tau_command: e(),
            wrench_sensed: e(),
            wrench_true: e(),
            h_int_world: Vec::new(),
            h_int_planar: Vec::new(),
            h_int_measured: Vec::new(),
            task_error: Vec::new(),
            joint_error: e(),
            reference: Vec::new(),
            closure: Vec::new(),
            dofs: vec![0; arms],
            task_len: 0,
            wrench_len: 0,
            internal_len: 6,
        }
    }

    fn tick(&mut self, k: &Tick) {
        let tel = k.telemetry;
        let arms = self.dofs.len();
        self.dofs.copy_from_slice(&tel.dofs[..arms]);
        // K arms in space: 6K task errors, 6(K − 1) internal components.
        let spatial = tel.space == control::TelemetrySpace::Spatial;
        self.task_len = match spatial {
            true => 6 * arms,
            false => tel.space.task_error_len(),
        };
        self.internal_len = k.internal_world.len();
        self.wrench_len = match spatial {
            true => self.internal_len,
            false => tel.space.wrench_len(),
        };
        self.t.push(k.time);
        for i in 0..arms {
            let m = &k.measurement.arms[i];
            self.q[i].extend(k.truth.q[i].iter());
            self.qd[i].extend(k.truth.qd[i].iter());
            self.q_measured[i].extend(m.q.iter());
            self.qd_measured[i].extend(m.qd.iter());
            self.tau[i].extend(k.truth.torque[i].iter());
            match &k.command.arms[i] {
                ports::ArmCommand::Torque(t) => self.tau_command[i].extend(t.iter()),
                ports::ArmCommand::Position { q, .. } => self.tau_command[i].extend(q.iter()),
            }
            self.wrench_sensed[i].extend(m.wrench.iter());
            self.wrench_true[i].extend(k.truth.wrench[i].iter());
            self.joint_error[i].extend(&tel.joint_error[i][..tel.dofs[i]]);
        }
        self.h_int_world.extend(k.internal_world.iter());
        if let Some(plane) = &self.plane {
            let w = k.internal_world.pair();
            self.h_int_planar.extend(
                plane
                    .wrench(&w.fixed_rows::<3>(0).into(), &w.fixed_rows::<3>(3).into())
                    .iter(),
            );
        }
        self.h_int_measured
            .extend(&tel.internal_wrench[..self.wrench_len]);
        self.task_error.extend(&tel.task_error[..self.task_len]);
        if let Some(r) = k.reference {
            self.reference.extend(crate::planar::cooperative_array(r));
        }
        self.closure
            .extend([k.truth.closure_residual.0, k.truth.closure_residual.1]);
    }

    fn into_dict<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        // One array per arm, `cols[k]` columns for arm k.
        let per_arm = |v: Vec<Vec<f64>>, cols: &[usize]| -> PyResult<Bound<'py, PyTuple>> {
            PyTuple::new(py, v.into_iter().zip(cols).map(|(a, &n)| table(py, a, n)))
        };
        let wrench_cols = vec![6; self.dofs.len()];
        d.set_item("t", vec_out(py, self.t))?;
        d.set_item("q", per_arm(self.q, &self.dofs)?)?;
        d.set_item("qd", per_arm(self.qd, &self.dofs)?)?;
        d.set_item("q_measured", per_arm(self.q_measured, &self.dofs)?)?;
        d.set_item("qd_measured", per_arm(self.qd_measured, &self.dofs)?)?;
        d.set_item("tau", per_arm(self.tau, &self.dofs)?)?;
        d.set_item("tau_command", per_arm(self.tau_command, &self.dofs)?)?;
        d.set_item("wrench_sensed", per_arm(self.wrench_sensed, &wrench_cols)?)?;
        d.set_item("wrench_true", per_arm(self.wrench_true, &wrench_cols)?)?;
        d.set_item(
            "h_int_world",
            table(py, self.h_int_world, self.internal_len),
        )?;
        if self.plane.is_some() {
            d.set_item("h_int_planar", table(py, self.h_int_planar, 3))?;
        }
        d.set_item(
            "h_int_measured",
            table(py, self.h_int_measured, self.wrench_len.max(1)),
        )?;
        d.set_item(
            "task_error",
            table(py, self.task_error, self.task_len.max(1)),
        )?;
        d.set_item("joint_error", per_arm(self.joint_error, &self.dofs)?)?;
        if self.plane.is_some() {
            d.set_item("reference", table(py, self.reference, 6))?;
        }
        d.set_item("closure_residual", table(py, self.closure, 2))?;
        Ok(d)
    }
}

/// What a run gives back.
#[pyclass(frozen, module = "coop_testbed")]
pub struct RunResult {
    /// The variant's entry of `summary.json` (the same dict, wall-clock fields included).
    #[pyo3(get)]
    summary: Py<PyAny>,
    /// NumPy arrays over the control ticks (see `Scenario.run`).
    #[pyo3(get)]
    signals: Py<PyDict>,
    #[pyo3(get)]
    variant: String,
    #[pyo3(get)]
    plant: String,
    /// The MCAP log, when the run wrote one.
    #[pyo3(get)]
    log: Option<String>,
}

#[pymethods]
impl RunResult {
    fn __repr__(&self) -> String {
        format!(
            "RunResult(variant='{}', plant='{}')",
            self.variant, self.plant
        )
    }
}

#[pymethods]
impl Scenario {
    /// A scenario by name (`scenarios/<name>.toml`, see `run-scenario list`) or a path to a
    /// scenario file.
    #[staticmethod]
    fn load(scenario: &str) -> PyResult<Self> {
        let path = runner::paths::resolve_scenario(scenario).map_err(from_cli)?;
        Self::load_with(path, Vec::new(), Vec::new())
    }

    /// The same scenario with `overrides` on every variant kept: `{"controller.alpha": 0.25}`
    /// (any key of the scenario file, as `--set` takes them); `variants` keeps only those (as
    /// `--variant`: an override need only suit the variants kept). Checked now: a bad key or
    /// value is an `InputError` naming the file and the field.
    #[pyo3(signature = (overrides, variants = None))]
    fn set(&self, overrides: &Bound<'_, PyDict>, variants: Option<Vec<String>>) -> PyResult<Self> {
        let mut sets = self.sets.clone();
        for (k, v) in overrides.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("set: keys are strings, got {}", type_name(&k)))
            })?;
            sets.push(format!("{key}={}", toml_value(&key, &v)?));
        }
        Self::load_with(
            self.path.clone(),
            sets,
            variants.unwrap_or_else(|| self.only.clone()),
        )
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    #[getter]
    fn path(&self) -> String {
        self.path.display().to_string()
    }

    /// The variants' names, in file order.
    #[getter]
    fn variants(&self) -> Vec<String> {
        self.inner.runs.iter().map(|r| r.name.clone()).collect()
    }

    /// The overrides set so far, as `key=value` (TOML values).
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.sets.clone()
    }

    /// The resolved controller of `variant` (the `gains` of `summary.json`).
    fn gains<'py>(&self, py: Python<'py>, variant: &str) -> PyResult<Bound<'py, PyAny>> {
        let (_, gains) = runner::summary::params(&self.compiled(variant)?);
        json_to_py(py, &gains)
    }

    /// The controller's model of the planar cell of `variant` (its estimates of the dynamics
    /// and of the object's weight), for a law written in Python.
    fn planar_cell(&self, variant: &str) -> PyResult<PlanarCell> {
        let (_, reg) =
            planar::regulator(&self.compiled(variant)?).map_err(|e| input(e.to_string()))?;
        Ok(PlanarCell {
            cell: reg.cell().clone(),
            object_gravity: *reg.object_gravity(),
            elbow: reg.elbow(),
            grasp: *reg.grasp(),
        })
    }

    /// The steady-state predictor's equilibrium of `variant` at its goal (the `predicted` of
    /// `summary.json`), without running it.
    fn predict<'py>(&self, py: Python<'py>, variant: &str) -> PyResult<Bound<'py, PyAny>> {
        let compiled = self.compiled(variant)?;
        let s = py
            .detach(|| planar::predicted(&compiled))
            .map_err(from_run)?;
        json_to_py(
            py,
            &serde_json::to_value(s).expect("plain numbers serialise"),
        )
    }

    /// Runs `variant` and returns a `RunResult`. The GIL is released while it runs (a Python
    /// `controller` takes it back every tick: runs with Python laws parallelise across
    /// processes, not threads).
    ///
    /// * `plant`: `"rapier"` or `"reference"` (default: the variant's);
    /// * `duration`: simulated seconds (the steady-state window follows, as `--duration`);
    /// * `logs`: `False`, `True` (`out/<scenario>/<variant>.mcap`) or an output folder;
    /// * `controller`: a Python law, `law(measurement) -> (tau_1, tau_2)`, or an object with
    ///   `__call__` and `reset()`: it drives the plant instead of the variant's law (planar
    ///   variants), which still runs beside it for the telemetry and the predictor.
    #[pyo3(signature = (variant, plant = None, duration = None, logs = None, controller = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        variant: &str,
        plant: Option<&str>,
        duration: Option<f64>,
        logs: Option<&Bound<'py, PyAny>>,
        controller: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<RunResult> {
        let compiled = self.compile(&self.run_spec(variant, plant, duration)?)?;
        let (spec, cell) = (&compiled.spec, &*compiled.cell);
        let out_dir = log_dir(logs)?
            .map(|out| runner::summary::output_dir(&out, &self.inner.name, &self.path))
            .transpose()
            .map_err(from_cli)?;
        let law = controller.map(PyLaw::new).transpose()?;
        let failure = law.as_ref().map(|l| l.failure.clone());
        let external = law.map(|l| Box::new(l) as Box<dyn scenario::run::ExternalLaw>);
        // Two arms run in the cell's plane (the planar traces); three or more have none.
        let plane = match cell.arms.len() {
            2 => Some(cell.planar().map_err(|e| input(e.to_string()))?.plane),
            _ => None,
        };
        let mut rec = Recorder::new(plane, cell.arms.len());
        // The log's bound is checked against the free space and the log made before the first
        // step; one that cannot be written stops the run.
        if let Some(d) = &out_dir {
            runner::space::LogPlan::new(&self.inner.name, std::slice::from_ref(&compiled), d)
                .and_then(|plan| plan.refuse_unless_it_fits())
                .map_err(from_cli)?;
        }
        let mut log = out_dir
            .as_ref()
            .map(|d| runner::summary::open_log(&self.inner.name, &compiled, d).opened())
            .transpose()
            .map_err(|e| AnalysisError::new_err(format!("log: {e}")))?;
        let (result, log) = py.detach(|| {
            let r = run_variant_until(&compiled, external, &mut |tick| {
                rec.tick(tick);
                log.as_mut()
                    .map_or(ControlFlow::Continue(()), |l| l.tick_or_stop(tick))
            });
            (r, log.map(|l| l.finish()))
        });
        if let Some(e) = failure.and_then(|f| f.lock().expect("no panic while held").take()) {
            return Err(e);
        }
        let log = log
            .transpose()
            .map_err(|e| AnalysisError::new_err(format!("log: {e}")))?
            .map(|p| p.display().to_string());
        let diverged = match &result {
            Err(RunError::Diverged { divergence, .. }) => {
                Some((divergence.time, divergence.to_string()))
            }
            _ => None,
        };
        let error_text = result.as_ref().err().map(|e| e.to_string());
        let entry = runner::summary::variant_summary(&compiled, result).map_err(from_run)?;
        let summary = json_to_py(
            py,
            &serde_json::to_value(&entry).expect("plain numbers serialise"),
        )?;
        let res = RunResult {
            summary: summary.unbind(),
            signals: rec.into_dict(py)?.unbind(),
            variant: spec.name.clone(),
            plant: spec.plant.kind.name().to_string(),
            log,
        };
        if let Some((time, cause)) = diverged {
            let err = DivergedError::new_err(error_text.unwrap_or_default());
            let value = err.value(py);
            value.setattr("time", time)?;
            value.setattr("cause", cause)?;
            value.setattr("result", Bound::new(py, res)?)?;
            return Err(err);
        }
        Ok(res)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario('{}', {} variants{})",
            self.inner.name,
            self.inner.runs.len(),
            if self.sets.is_empty() {
                String::new()
            } else {
                format!(", overrides {:?}", self.sets)
            }
        )
    }
}

fn log_dir(logs: Option<&Bound<'_, PyAny>>) -> PyResult<Option<PathBuf>> {
    let Some(l) = logs else { return Ok(None) };
    if let Ok(b) = l.cast::<PyBool>() {
        return Ok(b.is_true().then(|| PathBuf::from("out")));
    }
    l.extract::<PathBuf>().map(Some).map_err(|_| {
        input(format!(
            "logs: expected False, True or an output folder, got {}",
            type_name(l)
        ))
    })
}

/// Runs a sweep (`sweeps/<name>.toml` or a path) as `run-scenario sweep` does — resumable, on
/// `jobs` cores, one shard `"K/N"` if given — and returns its table: one entry per column,
/// NumPy arrays for numeric columns, lists of strings otherwise.
#[pyfunction]
#[pyo3(signature = (sweep, jobs = None, out = None, shard = None, keep_logs = false))]
pub fn sweep<'py>(
    py: Python<'py>,
    sweep: &str,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    shard: Option<String>,
    keep_logs: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let out = out.unwrap_or_else(|| PathBuf::from("out/sweeps"));
    let path = runner::paths::resolve_sweep(sweep).map_err(from_cli)?;
    let (spec, _) =
        scenario::sweep::SweepSpec::from_file(&path).map_err(|e| input(e.to_string()))?;
    let options = runner::sweep::SweepOptions {
        jobs,
        shard,
        out: out.clone(),
        keep_logs,
        skip_space_check: false,
        slurm: None,
    };
    let path = path.display().to_string();
    py.detach(|| runner::sweep::run_sweep(&path, &options))
        .map_err(from_cli)?;
    read_table(py, &out.join(&spec.name).join("table.csv"))
}

fn read_table<'py>(py: Python<'py>, file: &Path) -> PyResult<Bound<'py, PyDict>> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| AnalysisError::new_err(format!("{}: cannot read: {e}", file.display())))?;
    let rows = runner::sweep::csv_rows(&text);
    let d = PyDict::new(py);
    let Some((header, body)) = rows.split_first() else {
        return Ok(d);
    };
    for (c, name) in header.iter().enumerate() {
        let cells: Vec<&str> = body
            .iter()
            .map(|r| r.get(c).map_or("", |s| s.as_str()))
            .collect();
        let numbers: Option<Vec<f64>> = cells.iter().map(|s| s.parse::<f64>().ok()).collect();
        match numbers {
            Some(v) if !v.is_empty() => d.set_item(name, PyArray1::from_vec(py, v))?,
            _ => d.set_item(name, cells)?,
        }
    }
    Ok(d)
}
