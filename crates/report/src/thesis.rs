//! The thesis report (`run-scenario report`): every thesis scenario, the figures that mirror the thesis' Figs.
//! 6.6–6.18 (PNG + SVG), and a Markdown report with the table of steady-state internal forces on
//! both plants beside the predictor; then the trajectory-tracking scenarios (the regulators
//! against the model-based tracking laws), and the studies of the shipped sweeps.

use std::fmt::Write;
use std::path::Path;

use rayon::prelude::*;
use runner::Error;
use runner::paths::{models_dir, resolve_scenario};
use scenario::Scenario;
use scenario::run::{Outcome, Regulation, run, run_variant};
use scenario::spec::PlantKind;
use scenario::stability::{Spectrum, spectrum};

use crate::record::Trace;
use crate::{Dash, Figure, Panel, Series, draw, tidy};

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
    std::fs::create_dir_all(&figures_dir)
        .map_err(|e| Error::Io(format!("{}: cannot create: {e}", figures_dir.display())))?;
    // The tracking section's runs beside the others (most of which run one variant at a time).
    let tracking = std::thread::spawn(tracking_runs);
    let mut md = String::new();
    let figure = |name: &str, f: &Figure, md: &mut String| -> Result<(), Error> {
        draw(f, &figures_dir.join(name)).map_err(Error::Io)?;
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
    std::fs::write(&file, md)
        .map_err(|e| Error::Io(format!("{}: cannot write: {e}", file.display())))?;
    Ok(format!(
        "wrote {} and its figures in {}",
        file.display(),
        figures_dir.display()
    ))
}

/// Kinematic control, §6.3: the CLIK tests on the Rapier plant, Figs. 6.6–6.10.
fn kinematic_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
    let (_, redundant) = run_all("clik-redundant", "rapier", Some(Trace::push_kinematic))?;
    let (_, singular) = run_all("clik-singular", "rapier", Some(Trace::push_kinematic))?;
    let _ = writeln!(md, "## Kinematic control (§6.3)\n");
    redundancy_figures(md, figure, &redundant)?;
    singular_start_figures(md, figure, &singular[0].1)
}

/// Norms of the absolute and relative algorithmic errors of a CLIK run.
fn errors_figure(caption: &str, t: &Trace) -> Figure {
    Figure {
        caption: caption.into(),
        x_label: "t (s)".into(),
        panels: vec![
            Panel {
                title: "absolute variables".into(),
                y_label: "‖e‖ (m, rad)".into(),
                series: vec![
                    series(t, "abs_pos", "position", Dash::Solid, 0),
                    series(t, "abs_orient", "orientation", Dash::Dashed, 1),
                ],
            },
            Panel {
                title: "relative variables".into(),
                y_label: "‖e‖ (m, rad)".into(),
                series: vec![
                    series(t, "rel_pos", "position", Dash::Solid, 0),
                    series(t, "rel_orient", "orientation", Dash::Dashed, 1),
                ],
            },
        ],
    }
}

/// Test 1 (clik-redundant): algorithmic and servo errors of the `thesis` variant, and the
/// manipulability of every variant (Figs. 6.6–6.8).
fn redundancy_figures(
    md: &mut String,
    figure: &DrawFigure<'_>,
    redundant: &[(Outcome, Trace)],
) -> Result<(), Error> {
    let thesis = &redundant
        .iter()
        .find(|(o, _)| o.name == "thesis")
        .unwrap_or(&redundant[0])
        .1;
    figure(
        "fig_6_06_clik_algorithmic_errors",
        &errors_figure("Test 1: algorithmic errors of the CLIK (Fig. 6.6)", thesis),
        md,
    )?;
    let servo = Figure {
        caption: "Test 1: servo errors ‖q_ref − q‖ of the axis loops (Fig. 6.7)".into(),
        x_label: "t (s)".into(),
        panels: vec![Panel {
            title: "servo errors".into(),
            y_label: "‖q_ref − q‖ (rad, m)".into(),
            series: vec![
                series(thesis, "servo_arm1", "arm 1 (6 axes)", Dash::Solid, 0),
                series(thesis, "servo_arm2", "arm 2 (7 axes)", Dash::Dashed, 1),
            ],
        }],
    };
    figure("fig_6_07_clik_servo_errors", &servo, md)?;
    let manip = Figure {
        caption: "Test 1: manipulability of the absolute position (Fig. 6.8); phase 5 maximises it"
            .into(),
        x_label: "t (s)".into(),
        panels: vec![Panel {
            title: "manipulability".into(),
            y_label: "w (m³)".into(),
            series: redundant
                .iter()
                .enumerate()
                .map(|(k, (o, t))| {
                    series(
                        t,
                        "manipulability",
                        &o.name,
                        if k == 0 { Dash::Solid } else { Dash::Dashed },
                        k,
                    )
                })
                .collect(),
        }],
    };
    figure("fig_6_08_clik_manipulability", &manip, md)?;
    Ok(())
}

/// Test 2 (clik-singular), from the singular start: algorithmic errors, and the exact and
/// estimated smallest singular values of the 7-axis arm with the damping factor (Figs. 6.9–6.10).
fn singular_start_figures(
    md: &mut String,
    figure: &DrawFigure<'_>,
    st: &Trace,
) -> Result<(), Error> {
    figure(
        "fig_6_09_singular_errors",
        &errors_figure(
            "Test 2: algorithmic errors from the singular start (Fig. 6.9)",
            st,
        ),
        md,
    )?;
    let sigma = Figure {
        caption: "Test 2: smallest singular values of the 7-axis arm, exact and estimated on line (Fig. 6.10)".into(),
        x_label: "t (s)".into(),
        panels: vec![
            Panel { title: "singular values".into(), y_label: "σ".into(), series: vec![series(st, "sigma_min_arm2", "σ_min (SVD)", Dash::Solid, 0), series(st, "sigma_hat_m_arm2", "σ̂_m (estimate)", Dash::Dashed, 1), series(st, "sigma_hat_m1_arm2", "σ̂_m−1 (estimate)", Dash::Dotted, 2)] },
            Panel { title: "damping factor of (3.11)".into(), y_label: "λ".into(), series: vec![series(st, "lambda_arm2", "λ", Dash::Solid, 3)] },
        ],
    };
    figure("fig_6_10_singular_values", &sigma, md)?;
    Ok(())
}

/// Joint errors of the planar regulation figures: `(channel, title, unit, scale)`.
const JOINT_ERRORS: [(&str, &str, &str, f64); 3] = [
    ("arm1_q2", "joint 2 (arm 1)", "q̃ (mrad)", 1e3),
    ("arm1_q3", "joint 3 (arm 1)", "q̃ (mrad)", 1e3),
    ("arm1_q5", "joint 5 (arm 1)", "q̃ (mrad)", 1e3),
];

/// Internal wrench of the planar regulation figures.
const INTERNAL_FORCES: [(&str, &str, &str, f64); 3] = [
    (
        "f_x",
        "internal force along planar x (compression negative)",
        "f_int,x (N)",
        1.0,
    ),
    ("f_y", "internal force along planar y", "f_int,y (N)", 1.0),
    (
        "mu_z",
        "internal moment about the normal",
        "μ_int (N·m)",
        1.0,
    ),
];

/// The cooperative errors a task is about: relative for the squeeze, absolute for the move.
fn cooperative_errors(task: &str) -> [(&'static str, &'static str, &'static str, f64); 3] {
    if task == "compress-5mm" {
        [
            ("rel_x", "relative position error x", "ẽ (mm)", 1e3),
            ("rel_y", "relative position error y", "ẽ (mm)", 1e3),
            (
                "rel_theta",
                "relative orientation error",
                "sin(ϑ̃/2) (·10⁻³)",
                1e3,
            ),
        ]
    } else {
        [
            ("abs_x", "absolute position error x", "ẽ (mm)", 1e3),
            ("abs_y", "absolute position error y", "ẽ (mm)", 1e3),
            (
                "abs_theta",
                "absolute orientation error",
                "sin(ϑ̃/2) (·10⁻³)",
                1e3,
            ),
        ]
    }
}

/// Regulation, §6.4: each task on both plants, its figures (Figs. 6.11–6.18); returns the
/// table of steady-state internal forces.
fn regulation_sections(md: &mut String, figure: &DrawFigure<'_>) -> Result<String, Error> {
    let mut table = String::new();
    let _ = writeln!(
        table,
        "| scenario | variant | object | Rapier f_int,x (N) | reference f_int,x (N) | predicted (N) | Rapier vs predicted | Rapier vs reference | settled | sensor saturated |"
    );
    let _ = writeln!(table, "|---|---|---|---|---|---|---|---|---|---|");
    for (task, fig_base, title) in [
        ("compress-5mm", 11, "Task 1, compress-5mm"),
        ("abs-move", 15, "Task 2, abs-move"),
    ] {
        let (_, rapier) = run_all(task, "rapier", Some(Trace::push_planar))?;
        let (_, reference) = run_all(task, "reference", None)?;
        let _ = writeln!(md, "## {title} (§6.4)\n");
        regulation_figures(md, figure, task, fig_base, title, &rapier)?;
        steady_state_rows(&mut table, task, &rapier, &reference)?;
    }
    Ok(table)
}

/// The four figures of a regulation task on the Rapier plant: joint errors and internal forces
/// of the joint-space schemes, cooperative errors and internal forces of the operational-space
/// ones.
fn regulation_figures(
    md: &mut String,
    figure: &DrawFigure<'_>,
    task: &str,
    fig_base: usize,
    title: &str,
    rapier: &[(Outcome, Trace)],
) -> Result<(), Error> {
    figure(
        &format!("fig_6_{fig_base:02}_{task}_joint_errors"),
        &scheme_figure(
            &format!("{title}: joint-space schemes, joint errors (Fig. 6.{fig_base})"),
            rapier,
            "joint",
            &JOINT_ERRORS,
        ),
        md,
    )?;
    figure(
        &format!("fig_6_{:02}_{task}_joint_forces", fig_base + 1),
        &scheme_figure(
            &format!(
                "{title}: joint-space schemes, internal forces (Fig. 6.{})",
                fig_base + 1
            ),
            rapier,
            "joint",
            &INTERNAL_FORCES,
        ),
        md,
    )?;
    figure(
        &format!("fig_6_{:02}_{task}_operational_errors", fig_base + 2),
        &scheme_figure(
            &format!(
                "{title}: operational-space schemes, cooperative errors (Fig. 6.{})",
                fig_base + 2
            ),
            rapier,
            "operational",
            &cooperative_errors(task),
        ),
        md,
    )?;
    figure(
        &format!("fig_6_{:02}_{task}_operational_forces", fig_base + 3),
        &scheme_figure(
            &format!(
                "{title}: operational-space schemes, internal forces (Fig. 6.{})",
                fig_base + 3
            ),
            rapier,
            "operational",
            &INTERNAL_FORCES,
        ),
        md,
    )?;
    Ok(())
}

/// One row per variant: the Rapier and reference steady states beside the predictor.
fn steady_state_rows(
    table: &mut String,
    task: &str,
    rapier: &[(Outcome, Trace)],
    reference: &[(Outcome, Trace)],
) -> Result<(), Error> {
    for ((o, _), (r, _)) in rapier.iter().zip(reference) {
        let (fr, ff, fp) = (
            regulation(o)?.steady_state.internal_force_planar[0],
            regulation(r)?.steady_state.internal_force_planar[0],
            regulation(o)?.predicted.internal_force_planar[0],
        );
        let _ = writeln!(
            table,
            "| {task} | {} | {} | {fr:.3} | {ff:.3} | {fp:.3} | {} | {} | {} | {} |",
            o.name,
            o.object,
            pct(fr, fp),
            pct(fr, ff),
            if o.settled && r.settled {
                "yes"
            } else {
                "**no**"
            },
            if o.sensor_saturated { "yes" } else { "no" }
        );
    }
    Ok(())
}

/// A regulation run's steady state and prediction (the regulation sections run regulation
/// scenarios only).
fn regulation(o: &Outcome) -> Result<&Regulation, Error> {
    o.regulation()
        .ok_or_else(|| Error::Failed(format!("{}: not a regulation run", o.name)))
}

/// Finding (e) of digest §10: the alpha0-drift variants over time and their spectra.
fn alpha_zero_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
    let (_, runs) = run_all("alpha0-drift", "rapier", Some(Trace::push_planar))?;
    let curves = [
        (
            "joint-a0-soft-frictionless",
            "joint, α = 0, no friction",
            Dash::Solid,
        ),
        (
            "joint-a05-soft-frictionless",
            "joint, α = 0.5, no friction",
            Dash::Dashed,
        ),
        (
            "operational-a0-soft-frictionless",
            "operational, α = 0, no friction",
            Dash::Dotted,
        ),
        ("joint-a0-soft", "joint, α = 0, with friction", Dash::Solid),
    ]
    .map(|(name, label, dash)| (name.to_string(), label, dash));
    let _ = writeln!(
        md,
        "## Finding (e): α = 0 with a very compliant object\n\nThe alpha0-drift scenario: the 5 mm squeeze with an object of 1e3 N/m and 1e2 N·m/rad and the arm masses estimated 5 % off. Without joint friction the α = 0 joint-space law flutters; the growth rate and frequency are those of the linearised loop (`run-scenario stability alpha0-drift`, table below; checked in `crates/scenario/tests/stability.rs`) and do not depend on the sampling period.\n"
    );
    figure(
        "alpha0_flutter",
        &variants_figure(
            "α = 0 with a very compliant object (Rapier plant): internal force and relative position error",
            &runs,
            &curves,
            &[
                (
                    "f_x",
                    "internal force along planar x (compression negative)",
                    "f_int,x (N)",
                    1.0,
                ),
                ("rel_x", "relative position error x", "ẽ (mm)", 1e3),
            ],
        ),
        md,
    )?;
    let path = resolve_scenario("alpha0-drift")?;
    let scenario = Scenario::from_file(&path, &[])?;
    let models = models_dir();
    let _ = writeln!(
        md,
        "| variant | ρ of the 2 ms map | growth or decay ln ρ / T (1/s) | neutral modes | linearised about |\n|---|---|---|---|---|"
    );
    for spec in &scenario.runs {
        let s = scenario::stability::spectrum(spec, &path, &models, ports::CONTROL_PERIOD)
            .map_err(Error::from)?;
        let _ = writeln!(
            md,
            "| {} | {:.6} | {:+.3} | {} | {} |",
            s.name,
            s.spectral_radius,
            s.spectral_radius.ln() / s.period_s,
            s.neutral_modes,
            s.about
        );
    }
    let _ = writeln!(md);
    Ok(())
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
            let plane = variant.cell.plane;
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
    let w = &tick.internal_world;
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

/// The bending directions of a beam held along planar x: shear force and moment (the soft
/// beam's are millinewtons).
const BENDING: [(&str, &str, &str, f64); 2] = [
    (
        "f_y",
        "internal force along planar y (shear)",
        "f_int,y (mN)",
        1e3,
    ),
    (
        "mu_z",
        "internal moment about the normal (bending)",
        "μ_int (mN·m)",
        1e3,
    ),
];

/// Variants of the beam tables, with the scenario's variant names in backticks: the rows must
/// not start like alpha0-drift's (`| joint-a0…`), which `tests/cli_report.rs` counts by prefix.
fn variant_cell(name: &str) -> String {
    format!("`{name}`")
}

/// The elastic beam: compress-5mm-beam's steady states beside the predictor (the beam and its
/// condensed spring on both plants), beam-modes' tap and sweep, and finding (e) with the beam.
fn beam_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
    let _ = writeln!(
        md,
        "## Elastic objects: the beam\n\n`[object] kind = \"beam\"`: an elastic beam of rigid segments joined by Timoshenko springs between the grippers (`crates/beam`), or (`condensed = true`) its static 6 × 6 stiffness onto the grasps, a massless spring carrying the beam's weight.\n"
    );
    beam_steady_states(md)?;
    beam_mode_figures(md, figure)?;
    beam_stability(md)
}

/// compress-5mm-beam: f_int,x and μ_int of the α = 1 laws with the beam and its condensed
/// spring, on both plants, beside the predictor.
fn beam_steady_states(md: &mut String) -> Result<(), Error> {
    const VARIANTS: [&str; 4] = [
        "joint-a1",
        "operational-a1",
        "joint-a1-condensed",
        "operational-a1-condensed",
    ];
    let mut rows = Vec::new();
    let mut window = None;
    for plant in PlantKind::ALL {
        let (scenario, runs) = run_variants(
            "compress-5mm-beam",
            &[format!("plant.kind=\"{plant}\"")],
            &VARIANTS,
            None,
        )?;
        window = scenario.runs.first().map(|r| r.steady_state_window);
        rows.extend(runs.into_iter().map(|(o, _)| o));
    }
    // Variant by variant, the two plants together.
    rows.sort_by_key(|o| VARIANTS.iter().position(|v| *v == o.name));
    let _ = writeln!(
        md,
        "### compress-5mm-beam: the thesis' object as a beam\n\nThe 5 mm squeeze of task 1 with the thesis' metal object (`preset = \"thesis\"`) as a beam; the condensed variants run at a 0.1 ms step (their spring is explicit and stiff). Mean over the last {} s of each run, true wrenches, planar frame.\n",
        window.map_or_else(|| "?".into(), |w| format!("{w}"))
    );
    let _ = writeln!(
        md,
        "| variant | plant | f_int,x (N) | predicted (N) | difference | μ_int (N·m) | predicted (N·m) | difference | settled |\n|---|---|---|---|---|---|---|---|---|"
    );
    for o in &rows {
        let r = regulation(o)?;
        let (f, fp) = (
            r.steady_state.internal_force_planar[0],
            r.predicted.internal_force_planar[0],
        );
        let (mu, mup) = (
            r.steady_state.internal_force_planar[2],
            r.predicted.internal_force_planar[2],
        );
        let _ = writeln!(
            md,
            "| {} | {} | {f:.3} | {fp:.3} | {} | {mu:.4} | {mup:.4} | {} | {} |",
            variant_cell(&o.name),
            o.plant.label(),
            pct(f, fp),
            difference(mu, mup, "N·m"),
            if o.settled { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(md);
    Ok(())
}

/// spatial-squeeze on both plants: the six components of the internal wrench of every variant
/// beside the 6-D predictor's.
fn spatial_section(md: &mut String) -> Result<(), Error> {
    let mut rows = Vec::new();
    let mut order = Vec::new();
    for plant in PlantKind::ALL {
        let (scenario, runs) = run_variants(
            "spatial-squeeze",
            &[format!("plant.kind=\"{plant}\"")],
            &[],
            None,
        )?;
        order = scenario.runs.iter().map(|r| r.name.clone()).collect();
        rows.extend(runs.into_iter().map(|(o, _)| o));
    }
    rows.sort_by_key(|o| order.iter().position(|v| *v == o.name));
    let _ = writeln!(
        md,
        "## Beyond the plane: spatial-squeeze on the whole arms\n\nThe laws of dimension 6 on both arms' six revolute joints (`arms = \"whole\"`, the slide braked): 5 mm of squeeze and 0.005 rad of twist about the object's axis, the object 0.10 m out of the plane and turned 0.2 rad about the vertical. The internal wrench `h_int` in W (N, N·m; the object's axis is W's y, compression negative), mean over the last 0.5 s, true wrenches; second line of each pair: the 6-D predictor. The rigid force loops with K_f = 3.5 do not settle, as in the plane.\n"
    );
    let _ = writeln!(
        md,
        "| variant | plant | f_x | f_y | f_z | μ_x | μ_y | μ_z | settled |\n|---|---|---|---|---|---|---|---|---|"
    );
    let six = |v: &[f64; 6]| {
        format!(
            "{:.3} | {:.3} | {:.3} | {:.4} | {:.4} | {:.4}",
            tidy(v[0], 3),
            tidy(v[1], 3),
            tidy(v[2], 3),
            tidy(v[3], 4),
            tidy(v[4], 4),
            tidy(v[5], 4)
        )
    };
    for o in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |\n| | predicted | {} | |",
            variant_cell(&o.name),
            o.plant.label(),
            six(&regulation(o)?.steady_state.internal_force_world),
            if o.settled { "yes" } else { "**no**" },
            six(&regulation(o)?.predicted.internal_force_world),
        );
    }
    let _ = writeln!(md);
    Ok(())
}

/// beam-modes on the reference plant: the tap's ring-down at α = 1 and 0, and the sweeps.
fn beam_mode_figures(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
    const TAPPED: [(&str, &str, Dash); 2] = [
        ("joint-a1", "joint, α = 1", Dash::Solid),
        ("joint-a0", "joint, α = 0", Dash::Dashed),
    ];
    const SWEPT: [(&str, &str, Dash); 2] = [
        ("joint-a1-sweep", "joint, α = 1", Dash::Solid),
        ("joint-a0-sweep", "joint, α = 0", Dash::Dashed),
    ];
    // The free ring-down shown after the tap, s: the first mode's envelope (5 % damping at
    // ≈ 65 Hz) has decayed well before.
    const RING_DOWN: f64 = 0.3;
    let names: Vec<&str> = TAPPED.iter().chain(&SWEPT).map(|c| c.0).collect();
    let (scenario, runs) = run_variants(
        "beam-modes",
        &["plant.kind=\"reference\"".to_string()],
        &names,
        Some(push_true_internal),
    )?;
    let curves = |c: &[(&str, &'static str, Dash)]| -> Vec<(String, &'static str, Dash)> {
        c.iter().map(|&(n, l, d)| (n.to_string(), l, d)).collect()
    };
    let tapped = variant(&scenario, TAPPED[0].0)?;
    let swept = variant(&scenario, SWEPT[0].0)?;
    let (tap, sweep) = (task_end(tapped), task_end(swept));
    let tap_mm = 1e3 * tapped.phases.first().map_or(0.0, |p| p.p_a[1].abs());
    // The sweep's chirp: its start, duration and band, to read the reference's frequency at a time.
    let mut start = 0.0;
    let mut chirp = None;
    for p in &swept.phases {
        if let scenario::spec::ProfileSpec::Chirp { f0, f1 } = p.profile {
            chirp = Some((start, p.duration, f0, f1));
            break;
        }
        start += p.duration;
    }
    let band = chirp.map_or_else(String::new, |(_, _, f0, f1)| format!("{f0}–{f1} Hz "));
    let theta = match tapped.object {
        scenario::spec::ObjectSpec::Beam { theta, .. } => format!("a θ = {theta} step"),
        _ => "its step".into(),
    };
    let _ = writeln!(
        md,
        "### beam-modes: a soft beam's modes in the loop's band\n\nA soft rubber bar between the grippers whose first held bending mode lies within the 2 ms loop's band; reference plant (the beam's segments in {theta} at {} ms), {} the models' friction. The true internal force and moment across the beam (its bending directions) after a tap (the object lifted {tap_mm} mm and put back within {:.0} ms: the beam's inertia bends it in its first, symmetric mode), then the squeeze force during a {sweep} s {band}frequency sweep of the squeeze reference.\n",
        1e3 * tapped.plant.dt,
        if tapped.plant.friction {
            "with"
        } else {
            "without"
        },
        1e3 * tap
    );
    figure(
        "beam_modes_tap",
        &until(
            variants_figure(
                &format!(
                    "beam-modes: the tap and the free ring-down, the first {RING_DOWN} s after it (reference plant)"
                ),
                &runs,
                &curves(&TAPPED),
                &BENDING,
            ),
            tap + RING_DOWN,
        ),
        md,
    )?;
    // What rings after the tap, and how much the laws differ there.
    let window = tap + RING_DOWN;
    let (a1, a0) = (trace_of(&runs, TAPPED[0].0)?, trace_of(&runs, TAPPED[1].0)?);
    let mu = a1.points("mu_z");
    let rest = mean_over(&mu, window - RING_DOWN / 3.0, window);
    let ring = rest.and_then(|r| crossing_frequency(&mu, r, 0.0, window));
    let mu_peak = peak(&mu, window).map_or(0.0, |p| p.1);
    let mu_laws = max_difference(a1, a0, "mu_z", window);
    let fy = |t: &Trace| peak(&t.points("f_y"), window).map_or(0.0, |p| p.1);
    let _ = writeln!(
        md,
        "After the tap the moment rings{} about its rest value of {} N·m (the beam's sag under its weight), at most {mu_peak:.2e} N·m; the two laws' moments differ by at most {mu_laws:.1e} N·m. The shear force peaks at {:+.2e} N (α = 1) and {:+.2e} N (α = 0).\n",
        ring.map_or_else(String::new, |f| format!(" at {f:.1} Hz")),
        rest.map_or_else(|| "?".into(), |r| format!("{r:.2e}")),
        fy(a1),
        fy(a0),
    );
    // One panel per law: over a sweep the curves fill their envelopes, which overlaid would hide
    // each other. The squeeze force only: the sweep runs along the beam.
    let swept_panels = SWEPT
        .iter()
        .enumerate()
        .map(|(k, &(name, label, _))| {
            let s = series(trace_of(&runs, name)?, "f_x", label, Dash::Solid, k);
            Ok(Panel {
                title: format!("internal force along planar x (squeeze), {label}"),
                y_label: "f_int,x (N)".into(),
                series: vec![s],
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    figure(
        "beam_modes_sweep",
        &until(
            Figure {
                caption: format!(
                    "beam-modes: the {band}sweep of the squeeze reference (reference plant)"
                ),
                x_label: "t (s)".into(),
                panels: swept_panels,
            },
            sweep,
        ),
        md,
    )?;
    // Where the sweep moves the squeeze force most, and the reference's frequency then.
    if let Some((start, duration, f0, f1)) = chirp {
        let at = |t: f64| f0 + (f1 - f0) * ((t - start) / duration).clamp(0.0, 1.0);
        let peaks = SWEPT
            .iter()
            .map(|&(name, label, _)| {
                let p = peak(&trace_of(&runs, name)?.points("f_x"), sweep);
                Ok(p.map_or_else(String::new, |(t, v)| {
                    format!(
                        "{label}: {:.3} N at t = {t:.2} s ({:.0} Hz)",
                        v.abs(),
                        at(t)
                    )
                }))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        // The traces are the control ticks': where the reference's frequency is a fifth or a
        // quarter of their rate the samples fall on few phases, and the envelope seems to dip.
        let rate = 1.0 / ports::CONTROL_PERIOD;
        let when = |f: f64| start + duration * (f - f0) / (f1 - f0);
        let dips: Vec<String> = [5.0, 4.0]
            .iter()
            .map(|d| rate / d)
            .filter(|f| (f0.min(f1)..=f0.max(f1)).contains(f))
            .map(|f| format!("t = {:.2} s ({f:.0} Hz)", when(f)))
            .collect();
        let _ = writeln!(
            md,
            "The squeeze force's largest swing in the sweep — {} (the reference's amplitude, in a Hann window, is largest at t = {:.1} s, {:.0} Hz).{}\n",
            peaks.join("; "),
            start + duration / 2.0,
            at(start + duration / 2.0),
            if dips.is_empty() {
                String::new()
            } else {
                format!(
                    " The curves are sampled at the {:.0} ms ticks: the envelope's dips near {} are the sampling's, not the beam's.",
                    1e3 * ports::CONTROL_PERIOD,
                    dips.join(" and ")
                )
            }
        );
    }
    Ok(())
}

/// Finding (e) with the beam: the frictionless loops' spectra and what their dominant mode is.
fn beam_stability(md: &mut String) -> Result<(), Error> {
    const VARIANTS: [&str; 5] = [
        "joint-a1",
        "joint-a05",
        "joint-a0",
        "operational-a05",
        "operational-a0",
    ];
    let path = resolve_scenario("beam-modes")?;
    let only: Vec<String> = VARIANTS.iter().map(|v| v.to_string()).collect();
    let scenario = Scenario::from_file_for(&path, &["plant.friction=false".to_string()], &only)?;
    let specs = runner::summary::selected(&scenario, &only)?;
    let models = models_dir();
    let period = ports::CONTROL_PERIOD;
    let spectra: Vec<Spectrum> = specs
        .par_iter()
        .map(|spec| spectrum(spec, &path, &models, period))
        .collect::<Result<_, _>>()
        .map_err(Error::from)?;
    let mut about: Vec<String> = spectra.iter().map(|s| s.about.to_string()).collect();
    about.dedup();
    let _ = writeln!(
        md,
        "### Finding (e) with the beam\n\nbeam-modes without joint friction (`run-scenario stability beam-modes --set plant.friction=false`): the sampled loop linearised about the {}, the beam's segments in its state. The dominant mode is the eigenvalue of largest modulus; its share of kinetic energy in the beam tells a beam mode (near 100 %) from the arms moving against the beam's static stiffness (near 0 %).\n",
        about.join(" or ")
    );
    let _ = writeln!(
        md,
        "| variant | ρ of the {:.0} ms map | growth or decay ln ρ / T (1/s) | dominant mode (Hz) | its kinetic energy in the beam | nearest held-beam mode |\n|---|---|---|---|---|---|",
        1e3 * period
    );
    for s in &spectra {
        let mode = s.dominant_mode.as_ref().map_or_else(
            || "– | – | –".to_string(),
            |m| {
                format!(
                    "{:.2} | {:.2} % | {} at {:.1} Hz",
                    m.frequency_hz,
                    100.0 * m.beam_energy_fraction,
                    m.nearest_beam_mode.0,
                    m.nearest_beam_mode.1
                )
            },
        );
        let _ = writeln!(
            md,
            "| {} | {:.6} | {:+.3} | {mode} |",
            variant_cell(&s.name),
            s.spectral_radius,
            s.spectral_radius.ln() / s.period_s,
        );
    }
    let _ = writeln!(md, "\n{}\n", beam_stability_finding(&spectra));
    Ok(())
}

/// One sentence on the spectra: which loops grow, what their mode is, how stable the others are.
fn beam_stability_finding(spectra: &[Spectrum]) -> String {
    let (unstable, stable): (Vec<&Spectrum>, Vec<&Spectrum>) =
        spectra.iter().partition(|s| s.spectral_radius > 1.0);
    let growing = unstable
        .iter()
        .map(|s| {
            let what = s.dominant_mode.as_ref().map_or_else(String::new, |m| {
                // A real eigenvalue has no frequency: the state creeps rather than vibrates.
                let shape = if m.frequency_hz < 0.01 {
                    "a non-oscillating mode".to_string()
                } else {
                    format!("a mode at {:.1} Hz", m.frequency_hz)
                };
                let share = 100.0 * m.beam_energy_fraction;
                let source = if m.beam_energy_fraction < 0.5 {
                    format!(
                        "the arms against the beam's static stiffness, not a beam mode (the nearest held one, {}, is at {:.1} Hz)",
                        m.nearest_beam_mode.0, m.nearest_beam_mode.1
                    )
                } else {
                    format!(
                        "the beam's own {} mode at {:.1} Hz",
                        m.nearest_beam_mode.0, m.nearest_beam_mode.1
                    )
                };
                format!(", {shape} with {share:.2} % of its kinetic energy in the beam, i.e. {source}")
            });
            format!(
                "`{}` grows (ρ = {:.4}, {:+.2}/s){what}",
                s.name,
                s.spectral_radius,
                s.spectral_radius.ln() / s.period_s
            )
        })
        .collect::<Vec<_>>();
    let least = stable
        .iter()
        .max_by(|a, b| a.spectral_radius.total_cmp(&b.spectral_radius));
    let rest = match least {
        None => String::new(),
        Some(l) => format!(
            "{} {} stable, the least damped `{}` at ρ = {:.6} ({:+.4}/s)",
            stable
                .iter()
                .map(|s| format!("`{}`", s.name))
                .collect::<Vec<_>>()
                .join(", "),
            if stable.len() == 1 { "is" } else { "are" },
            l.name,
            l.spectral_radius,
            l.spectral_radius.ln() / l.period_s
        ),
    };
    match (growing.is_empty(), rest.is_empty()) {
        (true, true) => "No loop was analysed.".into(),
        (true, false) => format!("Without friction every loop is stable: {rest}."),
        (false, true) => format!("Without friction {}.", growing.join("; ")),
        (false, false) => format!("Without friction {}; {rest}.", growing.join("; ")),
    }
}

/// A curve of the tracking figures: the variant, its legend, colour and dash. The colours are the
/// laws' in every figure; a dashed curve is a law with 10 %-off arm models.
type Curve = (&'static str, &'static str, usize, Dash);

/// One tracking figure: the scenario, the figure's stem, its caption, and its panels (title,
/// curves). The variants run are the curves'.
struct TrackingFigure {
    scenario: &'static str,
    stem: &'static str,
    caption: &'static str,
    intro: &'static str,
    panels: &'static [(&'static str, &'static [Curve])],
    /// Whether the task commands an internal force (the squeeze): the table gives the held one.
    squeeze: bool,
}

const TRACKING: [TrackingFigure; 3] = [
    TrackingFigure {
        scenario: "track-circle",
        stem: "tracking-circle",
        caption: "track-circle, 1 s circle: internal force ‖f_int‖ (reference plant)",
        intro: "The object centre on a 0.10 m circle at a 1 s period (a 0.5 s quintic ramp of its speed, two turns at 0.63 m/s, held 1 s), the relative variables constant: every internal force comes from the tracking errors.",
        panels: &[
            (
                "thesis regulator",
                &[("joint-a1", "joint regulator (4.5), α = 1", 0, Dash::Solid)],
            ),
            (
                "model-based tracking laws",
                &[
                    ("joint-tracking-a1", "joint tracking, α = 1", 1, Dash::Solid),
                    (
                        "joint-tracking-a05",
                        "joint tracking, α = 0.5",
                        2,
                        Dash::Solid,
                    ),
                ],
            ),
        ],
        squeeze: false,
    },
    TrackingFigure {
        scenario: "abs-move-fast",
        stem: "tracking-abs-move-fast",
        caption: "abs-move-fast, 4× speed: internal force ‖f_int‖ (reference plant)",
        intro: "Task 2 (−0.15 m along planar x and 0.3 rad of absolute rotation, relative variables constant) at 4× the thesis' speed: 0.5 s of quintic motion, then held 2 s.",
        panels: &[
            (
                "thesis regulator",
                &[(
                    "joint-a1-4x",
                    "joint regulator (4.5), α = 1",
                    0,
                    Dash::Solid,
                )],
            ),
            (
                "model-based tracking laws",
                &[
                    (
                        "joint-tracking-a1-4x",
                        "joint tracking, α = 1",
                        1,
                        Dash::Solid,
                    ),
                    (
                        "joint-tracking-a05-4x",
                        "joint tracking, α = 0.5",
                        2,
                        Dash::Solid,
                    ),
                ],
            ),
        ],
        squeeze: false,
    },
    TrackingFigure {
        scenario: "squeeze-while-moving",
        stem: "tracking-squeeze-while-moving",
        caption: "squeeze-while-moving: internal force ‖f_int‖ (reference plant)",
        intro: "The 5 mm squeeze of task 1 (from t = 1.5 s, 1 s quintic) while the object centre runs on the 0.10 m circle at a 2 s period (ramp 0.5 s, two turns, held 1 s): here the internal force is commanded, and the kinetostatic filter cuts the commanded squeeze (α = 0.5 below α = 1), the force loop further.",
        panels: &[
            (
                "thesis regulator",
                &[("joint-a1", "joint regulator (4.5), α = 1", 0, Dash::Solid)],
            ),
            (
                "model-based tracking laws, exact models",
                &[
                    ("joint-tracking-a1", "joint tracking, α = 1", 1, Dash::Solid),
                    (
                        "joint-tracking-a05",
                        "joint tracking, α = 0.5",
                        2,
                        Dash::Solid,
                    ),
                    (
                        "joint-tracking-a05-loop",
                        "joint tracking, α = 0.5 + force loop",
                        3,
                        Dash::Solid,
                    ),
                ],
            ),
            (
                "model-based tracking laws, arm models 10 % off (dashed) against exact (solid)",
                &[
                    ("joint-tracking-a1", "joint tracking, α = 1", 1, Dash::Solid),
                    ("joint-tracking-a1-off10", "", 1, Dash::Dashed),
                    (
                        "joint-tracking-a05",
                        "joint tracking, α = 0.5",
                        2,
                        Dash::Solid,
                    ),
                    ("joint-tracking-a05-off10", "", 2, Dash::Dashed),
                ],
            ),
        ],
        squeeze: true,
    },
];

/// The runs of a tracking figure's variants.
type TrackingRuns = Vec<(Scenario, Vec<(Outcome, Trace)>)>;

/// The variants of every tracking figure (each once, in the order of its curves), all in one
/// parallel batch: `run-scenario report` starts them beside the other sections.
fn tracking_runs() -> Result<TrackingRuns, Error> {
    TRACKING
        .par_iter()
        .map(|f| {
            let mut names: Vec<&str> = Vec::new();
            for name in f.panels.iter().flat_map(|p| p.1.iter().map(|c| c.0)) {
                if !names.contains(&name) {
                    names.push(name);
                }
            }
            run_variants(f.scenario, &[], &names, Some(push_internal_magnitude))
        })
        .collect()
}

/// `|[f_x, f_y]|` of the true planar internal wrench (N), channel `f`, from the first tick after
/// the start (at t = 0 the plants' wrenches are their initial guesses; see
/// `scenario::run::MotionFigures`).
fn push_internal_magnitude(
    trace: &mut Trace,
    tick: &scenario::run::Tick,
    plane: &robot::plane::PlanarFrame,
) {
    if tick.time <= 0.0 {
        return;
    }
    let w = &tick.internal_world;
    let h = plane.wrench(&w.fixed_rows::<3>(0).into(), &w.fixed_rows::<3>(3).into());
    trace.time.push(tick.time);
    trace
        .channels
        .entry("f".to_string())
        .or_default()
        .push(h.x.hypot(h.y));
}

/// `x` to three significant digits (fixed point).
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// Trajectory tracking (thesis ch. 7): per scenario, the internal force of the thesis' regulator
/// against the model-based tracking laws over time, and the tracking errors and internal force
/// during the motion.
fn tracking_section(
    md: &mut String,
    figure: &DrawFigure<'_>,
    runs: &[(Scenario, Vec<(Outcome, Trace)>)],
) -> Result<(), Error> {
    let _ = writeln!(
        md,
        "## Trajectory tracking\n\nThe thesis' regulators, their set point moved along the path, against the model-based tracking laws of `control::trajectory_tracking` (computed torque: the feedforward of the path's acceleration and of the object's dynamics, the feedback through the arms' inertia, its internal part filtered by α), on the compliant object of compress-5mm, reference plant at a 0.1 ms step. The figures show `‖f_int‖ = ‖[f_int,x, f_int,y]‖` of the true internal wrench over the motion and the first second of the hold; the tables give the RMS and peak over the motion (the control ticks up to the end of the last phase) of the absolute position error `‖p̃_a‖ = ‖p_a,d − p_a‖` and of `‖f_int‖`.\n"
    );
    for (f, (scenario, runs)) in TRACKING.iter().zip(runs) {
        // The motion and the first second of the hold.
        let t_max = runs
            .first()
            .and_then(|(o, _)| o.motion())
            .map_or(f64::INFINITY, |m| m.window_s + 1.0);
        let panels = f
            .panels
            .iter()
            .map(|&(title, curves)| {
                let series = curves
                    .iter()
                    .map(|&(name, label, color, dash)| {
                        let mut s = series(trace_of(runs, name)?, "f", label, dash, color);
                        s.points.retain(|&(t, _)| t <= t_max);
                        Ok(s)
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                Ok(legend_room(Panel {
                    title: title.to_string(),
                    y_label: "‖f_int‖ (N)".into(),
                    series,
                }))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let _ = writeln!(md, "### {}\n\n{}\n", scenario.name, f.intro);
        figure(
            f.stem,
            &Figure {
                caption: f.caption.to_string(),
                x_label: "t (s)".into(),
                panels,
            },
            md,
        )?;
        tracking_table(md, runs, f.squeeze)?;
    }
    Ok(())
}

/// The motion figures of `runs`, one row per variant.
fn tracking_table(md: &mut String, runs: &[(Outcome, Trace)], squeeze: bool) -> Result<(), Error> {
    let window = runs
        .first()
        .and_then(|(o, _)| o.motion())
        .map_or(0.0, |m| m.window_s);
    let _ = writeln!(
        md,
        "During the motion (the first {window} s){}:\n",
        if squeeze {
            "; the squeeze held at the end (mean over the steady-state window, planar x, compression negative) beside the predictor"
        } else {
            ""
        }
    );
    let _ = write!(
        md,
        "| variant | law | RMS ‖p̃_a‖ (mm) | peak ‖p̃_a‖ (mm) | RMS ‖f_int‖ (N) | peak ‖f_int‖ (N) |"
    );
    if squeeze {
        let _ = write!(md, " held f_int,x (N) | predicted (N) |");
    }
    let _ = writeln!(
        md,
        "\n|---|---|---|---|---|---|{}",
        if squeeze { "---|---|" } else { "" }
    );
    for (o, _) in runs {
        let m = o.motion().ok_or_else(|| {
            Error::Failed(format!("{}: no motion figures for the report", o.name))
        })?;
        let _ = write!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            variant_cell(&o.name),
            o.description,
            significant(1e3 * m.absolute_position_error.rms),
            significant(1e3 * m.absolute_position_error.peak),
            significant(m.internal_force.rms),
            significant(m.internal_force.peak),
        );
        if squeeze {
            let _ = write!(
                md,
                " {:.3} | {:.3} |",
                regulation(o)?.steady_state.internal_force_planar[0],
                regulation(o)?.predicted.internal_force_planar[0]
            );
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md);
    Ok(())
}

/// Room for the legend, which `report::draw` puts in a panel's upper right corner: where the
/// curves under it would reach it, an unlabelled point (a one-point line, not drawn) raises the
/// panel's top. The legend's size is estimated from its labels, in pixels of the drawn panels
/// (about 800 × 190 of plot; 17 px a line, 6.5 px a character).
fn legend_room(mut panel: Panel) -> Panel {
    let labels: Vec<usize> = panel
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| s.label.chars().count())
        .collect();
    let Some(&chars) = labels.iter().max() else {
        return panel;
    };
    let height = (17.0 * labels.len() as f64 + 24.0) / 190.0;
    let width = (6.5 * chars as f64 + 60.0) / 800.0;
    let points: Vec<(f64, f64)> = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let fold = |f: fn(f64, f64) -> f64, init: f64, k: usize| {
        points
            .iter()
            .map(|p| if k == 0 { p.0 } else { p.1 })
            .fold(init, f)
    };
    let (t0, t1) = (
        fold(f64::min, f64::INFINITY, 0),
        fold(f64::max, f64::NEG_INFINITY, 0),
    );
    let (y0, y1) = (
        fold(f64::min, f64::INFINITY, 1),
        fold(f64::max, f64::NEG_INFINITY, 1),
    );
    let from = t1 - width * (t1 - t0);
    let under = points
        .iter()
        .filter(|p| p.0 >= from)
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let top = y0 + (under - y0) / (1.0 - height);
    if points.len() > 1 && top > y1 {
        panel.series.push(Series {
            label: String::new(),
            dash: Dash::Solid,
            color: 0,
            points: vec![(t0, top)],
        });
    }
    panel
}

/// The studies of the report: each shipped sweep run into `scratch`, its map drawn and moved to
/// `figures/<stem>.png/.svg`; returns the Markdown of the section.
pub(crate) fn report_studies(scratch: &Path, figures: &Path) -> Result<String, Error> {
    let studies = [
        (
            "alpha-kf",
            "controller.k_f",
            "controller.alpha",
            "f_int_x",
            "The steady-state squeeze force of the filtered laws with the internal-force loop over α × K_f (compliant object): it shrinks with K_f and grows with α — for a rigid object exactly as α (1 + K_f)⁻¹, (4.28)/(5.49) — and vanishes at α = 0. The predictor's values in brackets agree within 0.3 %.",
        ),
        (
            "stiffness-stability",
            "controller.alpha",
            "object.stiffness",
            "spectral_radius",
            "Finding (e) as a map: the spectral radius of the frictionless joint-space loop over the object's stiffness × α. Above 1 at α = 0 with the 1e3 N/m object; α ≥ 0.25 is stable at every stiffness.",
        ),
    ];
    let mut md = String::from("## Studies (`run-scenario sweep`)\n\n");
    for (name, x, y, metric, text) in studies {
        let options = runner::sweep::SweepOptions {
            jobs: None,
            shard: None,
            out: scratch.to_path_buf(),
            keep_logs: false,
            slurm: None,
        };
        runner::sweep::run_sweep(name, &options)?;
        let axis = |s: &str| s.to_string();
        crate::sweep_plot::plot(
            &[scratch.join(name)],
            Some(&axis(x)),
            Some(&axis(y)),
            Some(&axis(metric)),
        )?;
        let stem = format!(
            "{metric}_over_{}_and_{}",
            x.replace(['.', '/'], "_"),
            y.replace(['.', '/'], "_")
        );
        let target = format!("sweep_{name}_{stem}");
        for ext in ["png", "svg"] {
            let from = scratch.join(name).join(format!("{stem}.{ext}"));
            let to = figures.join(format!("{target}.{ext}"));
            std::fs::copy(&from, &to)
                .map_err(|e| Error::Io(format!("{}: cannot write: {e}", to.display())))?;
        }
        md.push_str(&format!(
            "`sweeps/{name}.toml`: {text}\n\n![{name}: {metric}](figures/{target}.png)\n\n"
        ));
    }
    Ok(md)
}
