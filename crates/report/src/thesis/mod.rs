//! The thesis report (`run-scenario report`): every thesis scenario, the figures that mirror
//! the thesis' Figs. 6.6–6.18 (PNG + SVG), and a Markdown report with the table of steady-state
//! internal forces on both plants beside the predictor; then the trajectory-tracking scenarios
//! (the regulators against the model-based tracking laws), and the studies of the shipped
//! sweeps. One section a submodule, in the report's order; here the run itself and the helpers
//! the sections share.

use std::fmt::Write;
use std::path::Path;

use rayon::prelude::*;
use runner::paths::{models_dir, resolve_scenario};
use runner::{Error, FileAction};
use scenario::Scenario;
use scenario::run::{Outcome, Regulation, run, run_variant};
use scenario::spec::PlantKind;
use scenario::stability::{Spectrum, spectrum};

use crate::record::Trace;
use crate::{Dash, Figure, Panel, Series, draw, tidy};

mod beam;
mod kinematic;
mod regulation;
mod spatial;
mod studies;
mod tracking;

use beam::beam_section;
use kinematic::kinematic_section;
use regulation::{alpha_zero_section, regulation_sections};
use spatial::spatial_section;
use studies::report_studies;
use tracking::{tracking_runs, tracking_section};

/// Runs every variant of `name` on `plant`, recording traces with `record`.
fn run_all(
    name: &str,
    plant: &str,
    record: Option<fn(&mut Trace, &scenario::run::Tick)>,
) -> Result<(Scenario, Vec<(Outcome, Trace)>), Error> {
    let path = resolve_scenario(name)?;
    let scenario = Scenario::from_file(&path, &[format!("plant.kind=\"{plant}\"")])?;
    let models = models_dir();
    let mut out = Vec::new();
    for spec in &scenario.runs {
        let mut trace = Trace::default();
        let outcome = run(spec, &path, &models, &mut |tick| {
            if let Some(f) = record {
                f(&mut trace, tick);
            }
        })
        .map_err(Error::from)?;
        out.push((outcome, trace));
    }
    Ok((scenario, out))
}

const SCHEMES: [(&str, &str, Dash); 3] = [
    ("a1", "α = 1", Dash::Solid),
    ("a1-loop", "α = 1 + force loop", Dash::Dashed),
    ("a05-loop", "α = 0.5 + force loop", Dash::Dotted),
];

/// One panel per channel, one curve per scheme of `space` (compliant object).
fn scheme_figure(
    caption: &str,
    runs: &[(Outcome, Trace)],
    space: &str,
    channels: &[(&str, &str, &str, f64)],
) -> Figure {
    let curves: Vec<(String, &str, Dash)> = SCHEMES
        .iter()
        .map(|&(suffix, label, dash)| (format!("{space}-{suffix}"), label, dash))
        .collect();
    variants_figure(caption, runs, &curves, channels)
}

/// One panel per channel `(channel, title, unit, scale)`, one curve per `(variant, label, dash)`.
fn variants_figure(
    caption: &str,
    runs: &[(Outcome, Trace)],
    curves: &[(String, &str, Dash)],
    channels: &[(&str, &str, &str, f64)],
) -> Figure {
    let panels = channels
        .iter()
        .map(|&(channel, title, unit, scale)| Panel {
            title: title.to_string(),
            y_label: unit.to_string(),
            series: curves
                .iter()
                .enumerate()
                .filter_map(|(k, (name, label, dash))| {
                    let (_, trace) = runs.iter().find(|(o, _)| &o.name == name)?;
                    let points = trace
                        .points(channel)
                        .into_iter()
                        .map(|(t, v)| (t, v * scale))
                        .collect();
                    Some(Series {
                        label: label.to_string(),
                        dash: *dash,
                        color: k,
                        points,
                    })
                })
                .collect(),
        })
        .collect();
    Figure {
        caption: caption.to_string(),
        x_label: "t (s)".into(),
        panels,
    }
}

fn series(trace: &Trace, channel: &str, label: &str, dash: Dash, color: usize) -> Series {
    Series {
        label: label.into(),
        dash,
        color,
        points: trace.points(channel),
    }
}

/// Relative difference, or the absolute one where the reference is below 0.5 N (a steady state
/// with almost no internal force makes percentages meaningless).
fn pct(a: f64, b: f64) -> String {
    difference(a, b, "N")
}

/// `a` against `b` as [`pct`] does, for a quantity in `unit`: relative, or absolute where
/// `|b| ≤ 0.5 unit`.
fn difference(a: f64, b: f64, unit: &str) -> String {
    if b.abs() > 0.5 {
        format!("{:+.2} %", 100.0 * (a - b) / b.abs())
    } else {
        format!("{:+.1e} {unit}", a - b)
    }
}

/// Draws figure `name` (PNG + SVG in the report's `figures/`) and links it from the Markdown.
type DrawFigure<'a> = dyn Fn(&str, &Figure, &mut String) -> Result<(), Error> + 'a;

/// Writes `<out>/report.md` and its figures in `<out>/figures/`; returns what to tell the user.
pub fn run_report(out: &Path) -> Result<String, Error> {
    let figures_dir = out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(Error::file(&figures_dir, FileAction::Create))?;
    // The tracking section's runs beside the others (most of which run one variant at a time).
    let tracking = std::thread::spawn(tracking_runs);
    let mut md = String::new();
    let figure = |name: &str, f: &Figure, md: &mut String| -> Result<(), Error> {
        draw(f, &figures_dir.join(name)).map_err(Error::Figure)?;
        let _ = writeln!(md, "![{}](figures/{name}.png)\n", f.caption);
        Ok(())
    };
    let _ = writeln!(md, "# Replaying the thesis: figures and steady states\n");
    let _ = writeln!(
        md,
        "Generated by `cargo run --release --bin run-scenario -- report`. Internal forces are `h_int = V† h = ½(h_s2 − h_s1)` in the thesis' planar frame (x = +y_W, y = +z_W): **compression is negative**. Orientation errors are `sin(ϑ̃/2)`. Figures of the regulation tasks show the compliant object, sensed forces, on the Rapier plant.\n"
    );
    kinematic_section(&mut md, &figure)?;
    let table = regulation_sections(&mut md, &figure)?;
    alpha_zero_section(&mut md, &figure)?;
    let scratch = std::env::temp_dir().join(format!("testbed-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    let studies = report_studies(&scratch, &figures_dir);
    let _ = std::fs::remove_dir_all(&scratch);
    md.push_str(&studies?);
    let _ = writeln!(
        md,
        "## Steady-state internal forces\n\nMean over the last 0.5 s of each run, true wrenches. The rigid force-loop variants do not settle: through a rigid contact the force loop is a sampled loop of gain K_f = 3.5 > 1 (it settles, at α (1 + K_f)⁻¹ of the α = 1 force, for K_f < 1; see `tests/cli_scenarios.rs`).\n\n{table}"
    );
    beam_section(&mut md, &figure)?;
    spatial_section(&mut md)?;
    let tracking = tracking
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))?;
    tracking_section(&mut md, &figure, &tracking)?;
    let file = out.join("report.md");
    std::fs::write(&file, md).map_err(Error::file(&file, FileAction::Write))?;
    Ok(format!(
        "wrote {} and its figures in {}",
        file.display(),
        figures_dir.display()
    ))
}

/// A regulation run's steady state and prediction (the regulation sections run regulation
/// scenarios only).
fn regulation(o: &Outcome) -> Result<&Regulation, Error> {
    o.regulation()
        .ok_or_else(|| Error::Failed(format!("{}: not a regulation run", o.name)))
}

/// Records a tick into a trace, given the run's plane (to project world quantities).
type PlaneRecorder = fn(&mut Trace, &scenario::run::Tick, &robot::plane::PlanarFrame);

/// Runs the variants `only` of `name` (in that order) with `overrides`, recording traces with
/// `record`. In parallel: the runs are independent, so their results do not depend on it.
fn run_variants(
    name: &str,
    overrides: &[String],
    only: &[&str],
    record: Option<PlaneRecorder>,
) -> Result<(Scenario, Vec<(Outcome, Trace)>), Error> {
    let path = resolve_scenario(name)?;
    let only: Vec<String> = only.iter().map(|v| v.to_string()).collect();
    let scenario = Scenario::from_file_for(&path, overrides, &only)?;
    let variants = runner::summary::compile_selected(&scenario, &only)?;
    let out = variants
        .par_iter()
        .map(|variant| {
            // The thesis' figures are drawn in the cell's plane.
            let plane = variant.cell.planar()?.plane;
            let mut trace = Trace::default();
            let outcome = run_variant(variant, None, &mut |tick| {
                if let Some(f) = record {
                    f(&mut trace, tick, &plane);
                }
            })
            .map_err(Error::from)?;
            Ok((outcome, trace))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    Ok((scenario, out))
}

/// The true planar internal wrench `f_x, f_y, mu_z` of a tick (N, N·m; compression negative).
/// Not the sensed one of [`Trace::push_planar`]: the soft beam's forces are a few of the F/T
/// sensor's quanta.
fn push_true_internal(
    trace: &mut Trace,
    tick: &scenario::run::Tick,
    plane: &robot::plane::PlanarFrame,
) {
    let w = tick.internal_world.pair();
    let planar = plane.wrench(&w.fixed_rows::<3>(0).into(), &w.fixed_rows::<3>(3).into());
    trace.time.push(tick.time);
    for (name, value) in ["f_x", "f_y", "mu_z"].into_iter().zip(planar.iter()) {
        trace
            .channels
            .entry(name.to_string())
            .or_default()
            .push(*value);
    }
}

/// The variant `name` of `scenario`.
fn variant<'a>(scenario: &'a Scenario, name: &str) -> Result<&'a scenario::RunSpec, Error> {
    scenario
        .runs
        .iter()
        .find(|r| r.name == name)
        .ok_or_else(|| {
            Error::BadInput(format!(
                "{}: no variant `{name}` for the report",
                scenario.name
            ))
        })
}

/// End of a variant's task (the sum of its phases), s.
fn task_end(spec: &scenario::RunSpec) -> f64 {
    spec.phases.iter().map(|p| p.duration).sum()
}

/// The trace of variant `name` among `runs`.
fn trace_of<'a>(runs: &'a [(Outcome, Trace)], name: &str) -> Result<&'a Trace, Error> {
    runs.iter()
        .find(|(o, _)| o.name == name)
        .map(|(_, t)| t)
        .ok_or_else(|| Error::Failed(format!("{name}: no run for the report")))
}

/// The mean of `points` over `t ∈ [t0, t1]`; `None` without a point there.
fn mean_over(points: &[(f64, f64)], t0: f64, t1: f64) -> Option<f64> {
    let v: Vec<f64> = points
        .iter()
        .filter(|p| (t0..=t1).contains(&p.0))
        .map(|p| p.1)
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The frequency of the oscillation of `points` about `rest` over `t ∈ [t0, t1]`, Hz: half a
/// period between successive crossings of `rest` (their times interpolated linearly, the 2 ms
/// samples being a few per period); `None` below three crossings.
fn crossing_frequency(points: &[(f64, f64)], rest: f64, t0: f64, t1: f64) -> Option<f64> {
    let crossings: Vec<f64> = points
        .windows(2)
        .filter(|w| w[0].0 >= t0 && w[1].0 <= t1)
        .filter_map(|w| {
            let (a, b) = (w[0].1 - rest, w[1].1 - rest);
            (a * b < 0.0).then(|| w[0].0 + (w[1].0 - w[0].0) * a / (a - b))
        })
        .collect();
    match crossings.as_slice() {
        [first, .., last] if crossings.len() >= 3 => {
            Some((crossings.len() - 1) as f64 / (2.0 * (last - first)))
        }
        _ => None,
    }
}

/// The largest `|a − b|` over the common samples of two traces' channel up to `t_max`.
fn max_difference(a: &Trace, b: &Trace, channel: &str, t_max: f64) -> f64 {
    a.points(channel)
        .iter()
        .zip(b.points(channel))
        .filter(|(p, _)| p.0 <= t_max)
        .map(|(p, q)| (p.1 - q.1).abs())
        .fold(0.0, f64::max)
}

/// The sample of largest `|v|` up to `t_max`: `(t, v)`.
fn peak(points: &[(f64, f64)], t_max: f64) -> Option<(f64, f64)> {
    points
        .iter()
        .filter(|p| p.0 <= t_max)
        .copied()
        .max_by(|p, q| p.1.abs().total_cmp(&q.1.abs()))
}

/// The figure cut to `t ≤ t_max`.
fn until(mut figure: Figure, t_max: f64) -> Figure {
    for series in figure.panels.iter_mut().flat_map(|p| &mut p.series) {
        series.points.retain(|&(t, _)| t <= t_max);
    }
    figure
}

/// Variants of the beam tables, with the scenario's variant names in backticks: the rows must
/// not start like alpha0-drift's (`| joint-a0…`), which `tests/cli_report.rs` counts by prefix.
fn variant_cell(name: &str) -> String {
    format!("`{name}`")
}
