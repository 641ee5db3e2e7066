//! `run-scenario sweep <file>`: every point of a sweep (`scenario::sweep`) on the cores, each
//! written atomically to `<out>/<sweep>/points/<index>.json` as it finishes, so that rerunning the
//! same command after a kill skips the points already done; then `table.csv`, one row per done
//! point in index order, and the `sweep.json` manifest. `--shard K/N` runs the points whose index
//! is K modulo N (shards sharing the folder, or joined by `sweep merge <dir>…`, give the same
//! table as one run).

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use scenario::run::{Outcome, RunError, run_variant_until};
use scenario::sweep::{Point, Sweep, SweepSpec};
use scenario::{RunKind, RunSpec, Scenario, Variant};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::Error;
use crate::error::FileAction;
use crate::paths::{models_dir, resolve_scenario, resolve_sweep};

/// How a sweep runs (`run-scenario sweep`'s options, `coop_testbed.sweep`'s arguments).
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Points run in parallel (default: the available cores).
    pub jobs: Option<usize>,
    /// Run only the points whose index is K modulo N, `K/N`.
    pub shard: Option<String>,
    /// Output folder; the sweep writes `<out>/<sweep>/`.
    pub out: PathBuf,
    /// Also write each point's MCAP log, `<out>/<sweep>/logs/<index>/<variant>.mcap`.
    pub keep_logs: bool,
    /// With `keep_logs`: start even if the logs' bound exceeds the free space
    /// ([`crate::space`]).
    pub skip_space_check: bool,
    /// Write a Slurm job array instead of running.
    pub slurm: Option<SlurmOptions>,
}

/// A sweep as a Slurm job array (one task per shard) and a merge job that depends on it, under
/// `<out>/<sweep>/slurm/`.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// The number of shards (array tasks).
    pub shards: usize,
    /// The partition.
    pub partition: Option<String>,
    /// The time limit of each task (Slurm syntax, e.g. 00:30:00).
    pub time: Option<String>,
    /// Submit both jobs with sbatch (the merge job `--dependency=afterok`).
    pub submit: bool,
}

/// The manifest, `sweep.json`.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    pub name: String,
    /// SHA-256 of the sweep file's text: two folders hold the same sweep iff these agree.
    pub sweep_sha256: String,
    pub version: String,
    pub points: usize,
    pub keys: Vec<String>,
    /// Indices of the points done, ascending.
    pub done: Vec<usize>,
}

/// What one point recorded (`points/<index>.json`).
#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct Row {
    index: usize,
    variant: String,
    /// The axis values in TOML syntax, in the sweep's key order.
    values: Vec<String>,
    /// `None` when the run diverged or the controller refused a state.
    metrics: Option<Metrics>,
    /// When and why it diverged or failed.
    failure: Option<String>,
    /// Spectral radius of the linearised sampled loop (with `stability = true`): about the
    /// predicted equilibrium, so known for a point whose run diverged too.
    #[serde(default)]
    spectral_radius: Option<f64>,
    /// Wall-clock time of the run itself, s (not in the table: it varies from run to run).
    #[serde(default)]
    wall_time_s: f64,
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct Metrics {
    settled: bool,
    sensor_saturated: bool,
    /// Steady-state `[f_x, f_y, μ_z]` of `h_int` (planar frame, compression negative).
    internal: [f64; 3],
    /// The predictor's.
    predicted: [f64; 3],
    absolute_error: [f64; 3],
    relative_error: [f64; 3],
    /// Drift and standard deviation of the internal force over the window.
    drift: [f64; 3],
    window_std: [f64; 3],
    torque_saturations: Vec<u64>,
    /// During the motion: RMS and peak of `|e_a|`, `|e_r|` (position), `|f_int|`, `|μ_int|`.
    #[serde(default)]
    motion: Option<[f64; 8]>,
    /// A cell without a plane (three arms or more): the 6(K − 1) internal components in W and
    /// the predictor's (the planar figures above are then not defined, and their cells empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    world: Vec<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    predicted_world: Vec<f64>,
    /// A contact grasp (object kind `contact`): what the pads did beside the prediction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    grasp: Option<GraspRow>,
}

/// A contact run's grasp figures ([`scenario::grasp::GraspFigures`]) as the table writes them.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct GraspRow {
    /// `held`, `slipped` or `dropped`.
    outcome: String,
    /// When it slipped or dropped, s.
    time: Option<f64>,
    /// Largest slip over the pads, m.
    slip: f64,
    /// `held` or `slipped`.
    predicted_outcome: String,
    predicted_margin: f64,
    min_normal_force: f64,
    /// Each arm pad's mean normal force over the window, N, and the predictor's.
    normal_force: Vec<f64>,
    predicted_normal_force: Vec<f64>,
}

impl GraspRow {
    fn of(g: &scenario::grasp::GraspFigures) -> Self {
        Self {
            outcome: g.outcome.as_str().to_string(),
            time: g.time,
            slip: g.slip,
            predicted_outcome: g.predicted.outcome.as_str().to_string(),
            predicted_margin: g.predicted.margin,
            min_normal_force: g.predicted.min_normal_force,
            normal_force: g.pads.iter().map(|p| p.normal_force).collect(),
            predicted_normal_force: g.predicted.pads.iter().map(|p| p.normal_force).collect(),
        }
    }

    /// The cells of [`grasp_columns`]`(pads)`.
    fn cells(&self, pads: usize) -> Vec<String> {
        let forces = |v: &[f64]| {
            (0..pads)
                .map(|k| v.get(k).map_or(String::new(), |x| x.to_string()))
                .collect::<Vec<_>>()
        };
        let mut cells = vec![
            self.outcome.clone(),
            self.time.map_or(String::new(), |t| t.to_string()),
            self.slip.to_string(),
            self.predicted_outcome.clone(),
            self.predicted_margin.to_string(),
            self.min_normal_force.to_string(),
        ];
        cells.extend(forces(&self.normal_force));
        cells.extend(forces(&self.predicted_normal_force));
        cells
    }
}

impl Metrics {
    /// The figures of a regulation run (planar or spatial; `None` for kinematic control, which
    /// [`check`] refuses).
    fn of(o: &Outcome) -> Option<Self> {
        let r = o.regulation()?;
        let s = &r.steady_state;
        let no_plane = s.no_plane;
        let world = |s: &scenario::outcome::Steady| match no_plane {
            true => s.internal_force_world.to_vec(),
            false => Vec::new(),
        };
        Some(Self {
            world: world(s),
            predicted_world: world(&r.predicted),
            settled: o.settled,
            sensor_saturated: o.sensor_saturated,
            internal: s.internal_force_planar,
            predicted: r.predicted.internal_force_planar,
            absolute_error: s.absolute_error,
            relative_error: s.relative_error,
            drift: r.drift.internal_force_planar,
            window_std: r.window_std,
            torque_saturations: o.torque_saturations.clone(),
            grasp: o.spatial().and_then(|s| s.grasp.as_ref()).map(GraspRow::of),
            motion: o.motion().map(|m| {
                let figures = [
                    m.absolute_position_error,
                    m.relative_position_error,
                    m.internal_force,
                    m.internal_moment,
                ];
                let mut v = [0.0; 8];
                for (k, f) in figures.iter().enumerate() {
                    (v[2 * k], v[2 * k + 1]) = (f.rms, f.peak);
                }
                v
            }),
        })
    }
}

/// The columns of `table.csv` after the index, the variant and the axes.
pub const METRIC_COLUMNS: [&str; 33] = [
    "settled",
    "sensor_saturated",
    "f_int_x",
    "f_int_y",
    "mu_int_z",
    "predicted_f_int_x",
    "predicted_f_int_y",
    "predicted_mu_int_z",
    "e_abs_x",
    "e_abs_y",
    "e_abs_theta",
    "e_rel_x",
    "e_rel_y",
    "e_rel_theta",
    "drift_f_int_x",
    "drift_f_int_y",
    "drift_mu_int_z",
    "std_f_int_x",
    "std_f_int_y",
    "std_mu_int_z",
    "torque_saturations_1",
    "torque_saturations_2",
    "spectral_radius",
    "diverged",
    "failure",
    "motion_e_abs_rms",
    "motion_e_abs_peak",
    "motion_e_rel_rms",
    "motion_e_rel_peak",
    "motion_f_int_rms",
    "motion_f_int_peak",
    "motion_mu_int_rms",
    "motion_mu_int_peak",
];

/// The scenario file a sweep names: a path relative to the sweep file, or a scenario name.
fn scenario_path(name: &str, sweep: &Path) -> Result<PathBuf, Error> {
    if name.ends_with(".toml") {
        Ok(sweep.parent().unwrap_or(Path::new(".")).join(name))
    } else {
        resolve_scenario(name)
    }
}

fn shard(text: Option<&str>) -> Result<(usize, usize), Error> {
    let Some(t) = text else { return Ok((0, 1)) };
    let bad = || Error::BadInput(format!("--shard: expected K/N with 0 ≤ K < N, got `{t}`"));
    let (k, n) = t.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

fn hex(d: &[u8]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Writes `data` to `path` through a temporary file and a rename: a reader sees the old file
/// or the whole new one.
fn write_atomic(path: &Path, data: &[u8]) -> Result<(), Error> {
    // One temporary name per process: shards may share the folder.
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, data)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(Error::file(path, FileAction::Write))
}

/// The manifest of a sweep output folder, `None` when it has none.
pub fn read_manifest(dir: &Path) -> Result<Option<Manifest>, Error> {
    let path = dir.join("sweep.json");
    match std::fs::read_to_string(&path) {
        Err(_) => Ok(None),
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| Error::BadInput(format!("{}: not a sweep manifest: {e}", path.display()))),
    }
}

/// The rows done in `dir`, by index.
fn done_rows(dir: &Path) -> Result<Vec<Row>, Error> {
    let mut rows = Vec::new();
    let points = dir.join("points");
    for e in std::fs::read_dir(&points).into_iter().flatten() {
        let p = e.map_err(Error::file(&points, FileAction::Read))?.path();
        if p.extension().is_none_or(|x| x != "json") {
            continue;
        }
        let text = std::fs::read_to_string(&p).map_err(Error::file(&p, FileAction::Read))?;
        rows.push(
            serde_json::from_str::<Row>(&text)
                .map_err(|e| Error::BadInput(format!("{}: not a point: {e}", p.display())))?,
        );
    }
    rows.sort_by_key(|r| r.index);
    Ok(rows)
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The columns after [`METRIC_COLUMNS`] of a sweep over a cell of `arms` arms without a
/// plane (three or more) with `components` = 6(K − 1) internal components: the other arms'
/// torque saturations, then the components in W (`h_int_1` …, arm 2's six first) and the
/// predictor's. None for two arms.
pub fn n_arm_columns(arms: usize, components: usize) -> Vec<String> {
    (3..=arms)
        .map(|k| format!("torque_saturations_{k}"))
        .chain((1..=components).map(|c| format!("h_int_{c}")))
        .chain((1..=components).map(|c| format!("predicted_h_int_{c}")))
        .collect()
}

/// The columns after [`n_arm_columns`] of a sweep of contact grasps with `pads` pads on the
/// arms (none without a contact object, so that other sweeps' tables stay as they were): the
/// outcome (`held`, `slipped`, `dropped`), when (s) and the largest slip (m), the predictor's
/// outcome, its margin `μ f_n − ‖f_t‖` of the pad nearest to slipping (N) and the least normal
/// force that holds (N), then each pad's normal force (N), simulated and predicted.
pub fn grasp_columns(pads: usize) -> Vec<String> {
    [
        "grasp_outcome",
        "grasp_time",
        "grasp_slip",
        "predicted_grasp_outcome",
        "predicted_margin",
        "min_normal_force",
    ]
    .into_iter()
    .map(String::from)
    .chain((1..=pads).map(|k| format!("normal_force_{k}")))
    .chain((1..=pads).map(|k| format!("predicted_normal_force_{k}")))
    .collect()
}

/// `table.csv` of the done rows and the manifest.
fn write_outputs(dir: &Path, mut manifest: Manifest) -> Result<usize, Error> {
    let rows = done_rows(dir)?;
    let mut out = String::new();
    // Three arms or more (no plane): the rows that ran say how many components and arms.
    let components = (rows.iter().filter_map(|r| r.metrics.as_ref()))
        .map(|m| m.world.len())
        .max()
        .unwrap_or(0);
    let arms = if components > 0 {
        components / 6 + 1
    } else {
        2
    };
    // Contact grasps: the most pads any row reports (`None`: no grasp columns at all).
    let pads = (rows
        .iter()
        .filter_map(|r| r.metrics.as_ref()?.grasp.as_ref()))
    .map(|g| g.normal_force.len().max(g.predicted_normal_force.len()))
    .max();
    let grasp = pads.map_or(Vec::new(), grasp_columns);
    let header: Vec<String> = ["index", "variant"]
        .into_iter()
        .map(String::from)
        .chain(manifest.keys.iter().cloned())
        .chain(METRIC_COLUMNS.iter().map(|c| c.to_string()))
        .chain(n_arm_columns(arms, components))
        .chain(grasp.iter().cloned())
        .map(|c| csv_cell(&c))
        .collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for r in &rows {
        let mut cells = vec![r.index.to_string(), csv_cell(&r.variant)];
        // This row's cells of `n_arm_columns`.
        let mut extra = Vec::new();
        cells.extend(r.values.iter().map(|v| csv_cell(v)));
        match &r.metrics {
            Some(m) => {
                cells.push(m.settled.to_string());
                cells.push(m.sensor_saturated.to_string());
                for v in [
                    m.internal,
                    m.predicted,
                    m.absolute_error,
                    m.relative_error,
                    m.drift,
                    m.window_std,
                ] {
                    // Without a plane the planar figures are not defined: empty cells.
                    cells.extend(v.iter().map(|x| match components {
                        0 => x.to_string(),
                        _ => String::new(),
                    }));
                }
                let saturations = m.torque_saturations.iter().map(|x| x.to_string());
                cells.extend(saturations.clone().take(2));
                extra.extend(saturations.skip(2));
                extra.extend(m.world.iter().map(|x| x.to_string()));
                extra.extend(m.predicted_world.iter().map(|x| x.to_string()));
            }
            None => cells.extend(std::iter::repeat_n(String::new(), 22)),
        }
        cells.push(r.spectral_radius.map_or(String::new(), |x| x.to_string()));
        cells.push(r.metrics.is_none().to_string());
        cells.push(csv_cell(r.failure.as_deref().unwrap_or("")));
        match r.metrics.as_ref().and_then(|m| m.motion) {
            Some(v) => cells.extend(v.iter().map(|x| x.to_string())),
            None => cells.extend(std::iter::repeat_n(String::new(), 8)),
        }
        let n_arm = n_arm_columns(arms, components).len();
        extra.resize(n_arm, String::new());
        cells.extend(extra);
        if let Some(pads) = pads {
            match r.metrics.as_ref().and_then(|m| m.grasp.as_ref()) {
                Some(g) => cells.extend(g.cells(pads).iter().map(|c| csv_cell(c))),
                None => cells.extend(std::iter::repeat_n(String::new(), grasp.len())),
            }
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    write_atomic(&dir.join("table.csv"), out.as_bytes())?;
    manifest.done = rows.iter().map(|r| r.index).collect();
    let n = manifest.done.len();
    let text = serde_json::to_string_pretty(&manifest).expect("plain data serialises") + "\n";
    write_atomic(&dir.join("sweep.json"), text.as_bytes())?;
    Ok(n)
}

/// Runs one point: `spec` is its variant with its overrides (read when the sweep was checked),
/// of the scenario `name` in the file `scenario`, compiled here once for its run and its
/// linearisation.
fn run_point(
    scenario: &Path,
    name: &str,
    p: &Point,
    spec: &RunSpec,
    stability: bool,
    logs: Option<&Path>,
) -> Result<Row, Error> {
    let wall = std::time::Instant::now();
    let variant = Variant::compile(spec, scenario, &models_dir())?;
    let log_error = |e| Error::Failed(format!("point {}: log: {e}", p.index));
    let mut log = logs
        .map(|dir| crate::summary::open_log(name, &variant, &dir.join(p.index.to_string())))
        .map(|l| l.opened())
        .transpose()
        .map_err(log_error)?;
    // A log that cannot be written stops the point at once.
    let result = run_variant_until(&variant, None, &mut |tick| {
        log.as_mut()
            .map_or(ControlFlow::Continue(()), |l| l.tick_or_stop(tick))
    });
    if let Some(l) = log {
        l.finish().map_err(log_error)?;
    }
    let (metrics, mut failure) = match result {
        Ok(o) => match Metrics::of(&o) {
            Some(m) => (Some(m), None),
            None => (None, Some(format!("{}: not a regulation run", o.name))),
        },
        Err(
            e @ (RunError::Diverged { .. } | RunError::Control { .. } | RunError::Analysis { .. }),
        ) => (None, Some(e.to_string())),
        Err(e) => return Err(e.into()),
    };
    let mut spectral_radius = None;
    if stability {
        match scenario::stability::spectrum_of(&variant, ports::CONTROL_PERIOD) {
            Ok(s) => spectral_radius = Some(s.spectral_radius),
            Err(e) => {
                let why = format!("stability: {e}");
                failure = Some(failure.map_or(why.clone(), |f| format!("{f}; {why}")));
            }
        }
    }
    Ok(Row {
        index: p.index,
        variant: p.variant.clone(),
        values: p.values.iter().map(|(_, v)| v.to_string()).collect(),
        metrics,
        failure,
        spectral_radius,
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}

/// A sweep file read and every point of it read too, before anything runs.
pub struct Checked {
    pub sweep: Sweep,
    /// The scenario file the sweep names, and its name.
    pub scenario: PathBuf,
    pub scenario_name: String,
    /// The variant of each point with its overrides, in point order: what runs.
    pub specs: Vec<RunSpec>,
}

/// Reads the sweep file `path` and every point's variant (a bad key or value is named now,
/// and the specs read here are the ones that run).
pub fn check(path: &Path) -> Result<Checked, Error> {
    let (spec, text) = SweepSpec::from_file(path)?;
    let scenario = scenario_path(&spec.scenario, path)
        .map_err(|e| Error::BadInput(format!("{}: scenario: {e}", path.display())))?;
    if !scenario.is_file() {
        return Err(Error::BadInput(format!(
            "{}: scenario: `{}`: no such scenario file",
            path.display(),
            scenario.display()
        )));
    }
    let all: Vec<String> = Scenario::from_file(&scenario, &[])?
        .runs
        .into_iter()
        .map(|r| r.name)
        .collect();
    let sweep = Sweep::new(spec, text, path, &all)?;
    let mut scenario_name = String::new();
    let mut specs: Vec<RunSpec> = Vec::with_capacity(sweep.points.len());
    for p in &sweep.points {
        let s =
            Scenario::from_file_for(&scenario, &p.overrides(), std::slice::from_ref(&p.variant))
                .map_err(|e| {
                    Error::BadInput(format!("{}: point {}: {e}", path.display(), p.index))
                })?;
        scenario_name = s.name;
        let spec = s
            .runs
            .into_iter()
            .find(|r| r.name == p.variant)
            .expect("checked: the variant is the scenario's");
        if RunKind::of(&spec) == RunKind::Kinematic {
            return Err(Error::BadInput(format!(
                "{}: point {} (`{}`): controller.kind: a sweep tabulates regulation runs (internal force, errors, the predictor); kinematic control has none of them",
                path.display(),
                p.index,
                p.variant
            )));
        }
        if sweep.spec.stability
            && let Err((field, why)) = scenario::stability::analysable(&spec)
        {
            return Err(Error::BadInput(format!(
                "{}: stability: point {} (`{}`): {field}: {why}",
                path.display(),
                p.index,
                p.variant
            )));
        }
        specs.push(spec);
    }
    Ok(Checked {
        sweep,
        scenario,
        scenario_name,
        specs,
    })
}

/// Runs the sweep `sweep` (a name in `sweeps/` or a path): the points not yet done in
/// `<out>/<sweep>/`, then its table and manifest; or, with [`SweepOptions::slurm`], writes (and
/// submits) the job array instead. Returns what to tell the user.
pub fn run_sweep(sweep: &str, options: &SweepOptions) -> Result<String, Error> {
    let (k, n) = shard(options.shard.as_deref())?;
    let (jobs, pool) = crate::pool(options.jobs)?;
    if options.slurm.is_some() && options.shard.is_some() {
        return Err(Error::BadInput(
            "--slurm: the job array picks the shards itself: leave --shard out".into(),
        ));
    }
    let path = resolve_sweep(sweep)?;
    let Checked {
        sweep,
        scenario,
        scenario_name,
        specs,
    } = check(&path)?;
    let dir = options.out.join(&sweep.spec.name);
    let manifest = Manifest {
        name: sweep.spec.name.clone(),
        sweep_sha256: hex(&Sha256::digest(sweep.text.as_bytes())),
        version: env!("CARGO_PKG_VERSION").to_string(),
        points: sweep.points.len(),
        keys: sweep.keys.clone(),
        done: Vec::new(),
    };
    if let Some(old) = read_manifest(&dir)?
        && old.sweep_sha256 != manifest.sweep_sha256
    {
        return Err(Error::BadInput(format!(
            "{}: holds another sweep (a different sweep file): pick another --out",
            dir.join("sweep.json").display()
        )));
    }
    std::fs::create_dir_all(dir.join("points")).map_err(Error::file(&dir, FileAction::Create))?;
    if let Some(slurm_options) = &options.slurm {
        return slurm(slurm_options, &options.out, &path, &dir, &sweep);
    }
    let done: Vec<usize> = done_rows(&dir)?.iter().map(|r| r.index).collect();
    let todo: Vec<&Point> = sweep
        .points
        .iter()
        .filter(|p| p.index % n == k && !done.contains(&p.index))
        .collect();
    if options.keep_logs && !options.skip_space_check {
        let logs = dir.join("logs");
        let mut needed = 0u64;
        let mut replaced = Vec::new();
        for p in &todo {
            let variant = Variant::compile(&specs[p.index], &scenario, &models_dir())?;
            needed = needed.saturating_add(crate::space::bound(&scenario_name, &variant)?);
            replaced.push(
                logs.join(p.index.to_string())
                    .join(logbook::VariantLog::file_name(variant.name())),
            );
        }
        crate::space::refuse_unless_it_fits(&logs, needed, &replaced)?;
    }
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(todo.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} points {elapsed} ETA {eta}",
            )
            .expect("valid template"),
        );
        b
    });
    let started = std::time::Instant::now();
    let results: Vec<Result<f64, Error>> = pool.install(|| {
        todo.par_iter()
            .map(|p| {
                let logs = options.keep_logs.then(|| dir.join("logs"));
                let row = run_point(
                    &scenario,
                    &scenario_name,
                    p,
                    &specs[p.index],
                    sweep.spec.stability,
                    logs.as_deref(),
                )?;
                let text = serde_json::to_vec_pretty(&row).expect("plain data serialises");
                write_atomic(&dir.join(format!("points/{}.json", p.index)), &text)?;
                bar.iter().for_each(|b| b.inc(1));
                Ok(row.wall_time_s)
            })
            .collect()
    });
    let elapsed = started.elapsed().as_secs_f64();
    let runs: f64 = results.iter().filter_map(|r| r.as_ref().ok()).sum();
    bar.iter().for_each(|b| b.finish());
    let first_error = results.into_iter().find_map(Result::err);
    // Overhead: the time the cores spent beyond the runs themselves (reading, writing, waiting).
    let overhead = if elapsed > 0.0 && !todo.is_empty() {
        100.0 * (1.0 - runs / (elapsed * jobs.min(todo.len()) as f64))
    } else {
        0.0
    };
    let count = write_outputs(&dir, manifest)?;
    if let Some(e) = first_error {
        return Err(e);
    }
    let mut said = format!(
        "{}: {count} of {} points done ({} this run{}); table: {}",
        sweep.spec.name,
        sweep.points.len(),
        todo.len(),
        if n > 1 {
            format!(", shard {k}/{n}")
        } else {
            String::new()
        },
        dir.join("table.csv").display()
    );
    if !todo.is_empty() {
        said.push_str(&format!(
            "\n{} points in {elapsed:.2} s on {} cores: {:.1} points/s; the runs themselves {runs:.2} s, overhead {overhead:.1} %",
            todo.len(),
            jobs.min(todo.len()),
            todo.len() as f64 / elapsed.max(1e-9),
        ));
    }
    Ok(said)
}

fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', "'\\''"))
}

fn absolute(p: &Path) -> Result<PathBuf, Error> {
    std::path::absolute(p).map_err(|e| Error::System(format!("{}: {e}", p.display())))
}

/// `--slurm`: the job-array script (array task `i` runs `--shard i/N`), the merge script, and
/// with `--submit` both submitted, the merge after the array (`afterok`).
fn slurm(
    args: &SlurmOptions,
    out: &Path,
    sweep_file: &Path,
    dir: &Path,
    sweep: &Sweep,
) -> Result<String, Error> {
    let n = args.shards;
    if n == 0 {
        return Err(Error::BadInput("--shards: at least 1".into()));
    }
    let exe = std::env::current_exe().map_err(|e| Error::System(e.to_string()))?;
    let (file, out, dir, cwd) = (
        absolute(sweep_file)?,
        absolute(out)?,
        absolute(dir)?,
        absolute(Path::new("."))?,
    );
    let slurm_dir = dir.join("slurm");
    std::fs::create_dir_all(&slurm_dir).map_err(Error::file(&slurm_dir, FileAction::Create))?;
    let mut head = format!("#!/bin/bash\n#SBATCH --chdir={}\n", cwd.display());
    if let Some(p) = &args.partition {
        head.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &args.time {
        head.push_str(&format!("#SBATCH --time={t}\n"));
    }
    let name = &sweep.spec.name;
    let array = format!(
        "{head}#SBATCH --job-name={name}\n#SBATCH --array=0-{last}\n#SBATCH --output={log}/%A_%a.out\nset -euo pipefail\nexec {exe} sweep {file} --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" --out {out}\n",
        last = n - 1,
        log = slurm_dir.display(),
        exe = quote(&exe),
        file = quote(&file),
        out = quote(&out),
    );
    let merge = format!(
        "{head}#SBATCH --job-name={name}-merge\n#SBATCH --output={log}/merge_%j.out\nset -euo pipefail\nexec {exe} sweep merge {dir}\n",
        log = slurm_dir.display(),
        exe = quote(&exe),
        dir = quote(&dir),
    );
    let (array_file, merge_file) = (
        slurm_dir.join("array.sbatch"),
        slurm_dir.join("merge.sbatch"),
    );
    write_atomic(&array_file, array.as_bytes())?;
    write_atomic(&merge_file, merge.as_bytes())?;
    let mut said = format!("{}\n{}", array_file.display(), merge_file.display());
    if !args.submit {
        return Ok(said);
    }
    let sbatch = |extra: &[String], script: &Path| -> Result<String, Error> {
        let o = std::process::Command::new("sbatch")
            .arg("--parsable")
            .args(extra)
            .arg(script)
            .output()
            .map_err(|e| Error::Failed(format!("sbatch: cannot run it: {e}")))?;
        if !o.status.success() {
            return Err(Error::Failed(format!(
                "sbatch {}: {}",
                script.display(),
                String::from_utf8_lossy(&o.stderr).trim()
            )));
        }
        let id = String::from_utf8_lossy(&o.stdout);
        Ok(id.trim().split(';').next().unwrap_or("").to_string())
    };
    let array_id = sbatch(&[], &array_file)?;
    let merge_id = sbatch(&[format!("--dependency=afterok:{array_id}")], &merge_file)?;
    said.push_str(&format!(
        "\nsubmitted: job array {array_id} ({n} tasks), merge {merge_id} after it"
    ));
    Ok(said)
}

/// The cells of a CSV text written by [`write_outputs`] (quoted cells may hold commas).
pub fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|line| {
            let (mut cells, mut cell, mut quoted) = (Vec::new(), String::new(), false);
            let mut chars = line.chars().peekable();
            while let Some(c) = chars.next() {
                match c {
                    '"' if quoted && chars.peek() == Some(&'"') => {
                        cell.push('"');
                        chars.next();
                    }
                    '"' => quoted = !quoted,
                    ',' if !quoted => cells.push(std::mem::take(&mut cell)),
                    c => cell.push(c),
                }
            }
            cells.push(cell);
            cells
        })
        .collect()
}

/// `sweep merge <dir>… [--out <folder>]`: the points of every folder into `into` (a new or
/// existing output folder of the same sweep; the first folder when `None`), then its table. The
/// other folders are left as they were. Returns what to tell the user.
pub fn merge(dirs: &[PathBuf], into: Option<&Path>) -> Result<String, Error> {
    let Some(first) = dirs.first() else {
        return Err(Error::BadInput(
            "sweep merge: give the output folders to join".into(),
        ));
    };
    let target = into.unwrap_or(first);
    let manifests: Vec<Manifest> = dirs
        .iter()
        .map(|d| {
            read_manifest(d)?.ok_or_else(|| {
                Error::BadInput(format!(
                    "{}: no sweep.json: not a sweep's output",
                    d.display()
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    for (d, m) in dirs.iter().zip(&manifests).skip(1) {
        if m.sweep_sha256 != manifests[0].sweep_sha256 {
            return Err(Error::BadInput(format!(
                "{}: another sweep than {} (sweep files differ): not merged",
                d.join("sweep.json").display(),
                first.join("sweep.json").display()
            )));
        }
    }
    if target != first.as_path()
        && let Some(m) = read_manifest(target)?
        && m.sweep_sha256 != manifests[0].sweep_sha256
    {
        return Err(Error::BadInput(format!(
            "{}: another sweep than {} (sweep files differ): not merged",
            target.join("sweep.json").display(),
            first.join("sweep.json").display()
        )));
    }
    let points = target.join("points");
    std::fs::create_dir_all(&points).map_err(Error::file(&points, FileAction::Create))?;
    for d in dirs.iter().filter(|d| d.as_path() != target) {
        for r in done_rows(d)? {
            let point = points.join(format!("{}.json", r.index));
            if !point.exists() {
                let text = serde_json::to_vec_pretty(&r).expect("plain data serialises");
                write_atomic(&point, &text)?;
            }
        }
    }
    let mut m = manifests.into_iter().next().expect("one at least");
    m.done.clear();
    let count = write_outputs(target, m)?;
    Ok(format!(
        "merged: {count} points; table: {}",
        target.join("table.csv").display()
    ))
}
