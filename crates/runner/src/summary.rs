//! What a run reports: `summary.json` (one entry per variant: its outcome with the object and
//! the resolved controller it ran with, or when and why it diverged), its MCAP log opened with
//! the same parameters, and the output folder both go to.

use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use scenario::run::{Outcome, RunError};
use scenario::{Cell, Scenario, Variant};
use serde::Serialize;

use crate::Error;
use crate::paths::models_dir;

/// `summary.json`. Wall-clock fields (`wall_time_s`, `real_time_factor`) vary from run to run;
/// everything else is deterministic.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub description: String,
    pub sign_convention: &'static str,
    pub variants: Vec<VariantSummary>,
    /// Each variant's log, its bound and its size (absent with `--no-logs`; [`crate::space`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub logs: Option<Vec<LogFigures>>,
}

/// One variant's log as `summary.json` records it.
#[derive(Debug, Clone, Serialize)]
pub struct LogFigures {
    pub variant: String,
    /// The file, relative to the summary.
    pub file: String,
    /// The most it could take, bytes (known before the run).
    pub bytes_bound: u64,
    /// What it took, bytes (after the run).
    pub bytes: Option<u64>,
}

/// One variant in `summary.json`: its outcome, or when and why it diverged.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum VariantSummary {
    Finished {
        #[serde(flatten)]
        outcome: Box<Outcome>,
        object_params: serde_json::Value,
        gains: serde_json::Value,
        /// Simulated over wall-clock time (varies from run to run).
        real_time_factor: f64,
    },
    Diverged {
        name: String,
        diverged: Diverged,
    },
}

#[derive(Debug, Serialize)]
pub struct Diverged {
    pub time_s: f64,
    pub cause: String,
}

/// The entry of `summary.json` for one variant's result: the outcome with the parameters it ran
/// with, or when and why it diverged; any other failure is handed back.
pub fn variant_summary(
    variant: &Variant,
    result: Result<Outcome, RunError>,
) -> Result<VariantSummary, RunError> {
    match result {
        Ok(outcome) => {
            let (object_params, gains) = params(variant);
            let real_time_factor = outcome.sim_time_s / outcome.wall_time_s.max(1e-9);
            Ok(VariantSummary::Finished {
                outcome: Box::new(outcome),
                object_params,
                gains,
                real_time_factor,
            })
        }
        Err(RunError::Diverged {
            variant,
            divergence,
        }) => Ok(VariantSummary::Diverged {
            name: variant,
            diverged: Diverged {
                time_s: divergence.time,
                cause: divergence.to_string(),
            },
        }),
        Err(e) => Err(e),
    }
}

/// The MCAP log of one variant, `<out_dir>/<variant>.mcap`, with the parameters the summary
/// prints (errors surface at [`logbook::VariantLog::finish`]).
pub fn open_log(scenario: &str, variant: &Variant, out_dir: &Path) -> logbook::VariantLog {
    logbook::VariantLog::open(out_dir, &log_info(scenario, variant))
}

/// What the log of `variant` records besides its ticks.
pub fn log_info<'a>(scenario: &'a str, variant: &'a Variant) -> logbook::LogInfo<'a> {
    let (object, gains) = params(variant);
    logbook::LogInfo {
        scenario,
        variant,
        parameters: serde_json::json!({ "object": object, "gains": gains }),
    }
}

/// The sign convention `summary.json` states.
pub const SIGN_CONVENTION: &str =
    "h_int = V† h = ½(h_s2 − h_s1): compression negative; planar frame x = +y_W, y = +z_W";

/// The object's parameters and the resolved controller, as the summary and the log print them.
pub fn params(variant: &Variant) -> (serde_json::Value, serde_json::Value) {
    (
        variant.spec.object.params(),
        serde_json::to_value(&variant.controller).expect("plain numbers and strings serialise"),
    )
}

/// The longest simulated duration a run takes without `--long`, s (one simulated day): a
/// duration typed with a wrong exponent would otherwise run for days, its log filling the disk.
pub const LONG_RUN_S: f64 = 86_400.0;

/// Refuses a variant longer than [`LONG_RUN_S`] (the caller's `--long` lifts it).
pub fn refuse_long_runs(runs: &[Variant]) -> Result<(), Error> {
    match runs.iter().find(|v| v.spec.duration > LONG_RUN_S) {
        Some(v) => Err(Error::Input(v.input_error(
            "duration",
            format!(
                "{} s is more than a simulated day ({LONG_RUN_S} s): pass --long to run it",
                v.spec.duration
            ),
        ))),
        None => Ok(()),
    }
}

/// The variants picked with `--variant` (all when none is given), in the order given, each
/// compiled ([`Variant::compile`]; those naming the same cell file share one reading of it): a
/// bad cell or controller is refused before anything runs.
pub fn compile_selected(scenario: &Scenario, variants: &[String]) -> Result<Vec<Variant>, Error> {
    let models = models_dir();
    let mut cells: Vec<(PathBuf, Arc<Cell>)> = Vec::new();
    selected(scenario, variants)?
        .into_iter()
        .map(|spec| {
            let cell_file = spec.cell_file(&scenario.file);
            let cell = match cells.iter().find(|(f, _)| *f == cell_file) {
                Some((_, cell)) => Arc::clone(cell),
                None => {
                    let cell = Arc::new(Cell::from_file(&cell_file, &models)?);
                    cells.push((cell_file.clone(), Arc::clone(&cell)));
                    cell
                }
            };
            Ok(Variant::in_cell(spec, &scenario.file, cell_file, cell)?)
        })
        .collect()
}

/// The output folder of a scenario, refusing names that would leave `out`.
pub fn output_dir(out: &Path, name: &str, file: &Path) -> Result<PathBuf, Error> {
    let rel = Path::new(name);
    if name.is_empty() || rel.components().any(|c| !matches!(c, Component::Normal(_))) {
        return Err(Error::BadInput(format!(
            "{}: name: `{name}` would write outside the output folder",
            file.display()
        )));
    }
    Ok(out.join(rel))
}

/// The `--set` overrides with `--duration` folded in (the steady-state window follows it).
pub fn overrides(set: &[String], duration: Option<f64>) -> Result<Vec<String>, Error> {
    let mut sets = set.to_vec();
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::BadInput(format!(
                "--duration: must be finite and > 0, got {d}"
            )));
        }
        sets.push(format!("duration={d}"));
        sets.push(format!("steady_state_window={}", d.min(0.5)));
    }
    Ok(sets)
}

/// The variants picked with `--variant` (all when none is given), in the order given.
pub fn selected<'a>(
    scenario: &'a Scenario,
    variants: &[String],
) -> Result<Vec<&'a scenario::RunSpec>, Error> {
    if variants.is_empty() {
        return Ok(scenario.runs.iter().collect());
    }
    variants
        .iter()
        .map(|v| {
            scenario.runs.iter().find(|r| &r.name == v).ok_or_else(|| {
                let names: Vec<&str> = scenario.runs.iter().map(|r| r.name.as_str()).collect();
                Error::BadInput(format!(
                    "--variant: `{v}` is not a variant of {} ({})",
                    scenario.name,
                    names.join(", ")
                ))
            })
        })
        .collect()
}
