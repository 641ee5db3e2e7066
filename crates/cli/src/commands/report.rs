//! `run-scenario report`: every thesis scenario, the figures that mirror the thesis' Figs.
//! 6.6–6.18 (PNG + SVG), and a Markdown report with the table of steady-state internal forces on
//! both plants beside the predictor. `run-scenario plot`: a quick figure of logged fields.

use std::fmt::Write;
use std::path::PathBuf;

use report::record::Trace;
use report::{Dash, Figure, Panel, Series, draw};
use scenario::Scenario;
use scenario::run::{Outcome, run};

use crate::CliError;
use crate::models::{models_dir, resolve_scenario};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder of the report (report.md and figures/).
    #[arg(long, default_value = "out/report")]
    pub out: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// An MCAP log written by a run (out/<scenario>/<variant>.mcap).
    pub log: PathBuf,
    /// Fields to plot, `topic.key.key`, e.g. `/object/wrench.internal_planar.f_x`.
    #[arg(required = true)]
    pub fields: Vec<String>,
    /// Output file stem (writes .png and .svg); default: beside the log.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs every variant of `name` on `plant`, recording traces with `record`.
fn run_all(
    name: &str,
    plant: &str,
    record: Option<fn(&mut Trace, &scenario::run::Tick)>,
) -> Result<(Scenario, Vec<(Outcome, Trace)>), CliError> {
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
        .map_err(super::run_failed)?;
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
    if b.abs() > 0.5 {
        format!("{:+.2} %", 100.0 * (a - b) / b.abs())
    } else {
        format!("{:+.1e} N", a - b)
    }
}

/// Draws figure `name` (PNG + SVG in the report's `figures/`) and links it from the Markdown.
type DrawFigure<'a> = dyn Fn(&str, &Figure, &mut String) -> Result<(), CliError> + 'a;

pub fn run_report(args: &Args) -> Result<(), CliError> {
    let figures_dir = args.out.join("figures");
    std::fs::create_dir_all(&figures_dir)
        .map_err(|e| CliError::Io(format!("{}: cannot create: {e}", figures_dir.display())))?;
    let mut md = String::new();
    let figure = |name: &str, f: &Figure, md: &mut String| -> Result<(), CliError> {
        draw(f, &figures_dir.join(name)).map_err(CliError::Io)?;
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
    let studies = super::sweep::report_studies(&scratch, &figures_dir);
    let _ = std::fs::remove_dir_all(&scratch);
    md.push_str(&studies?);
    let _ = writeln!(
        md,
        "## Steady-state internal forces\n\nMean over the last 0.5 s of each run, true wrenches. The rigid force-loop variants do not settle: through a rigid contact the force loop is a sampled loop of gain K_f = 3.5 > 1 (it settles, at α (1 + K_f)⁻¹ of the α = 1 force, for K_f < 1; see `tests/cli_scenarios.rs`).\n\n{table}"
    );
    let file = args.out.join("report.md");
    std::fs::write(&file, md)
        .map_err(|e| CliError::Io(format!("{}: cannot write: {e}", file.display())))?;
    println!(
        "wrote {} and its figures in {}",
        file.display(),
        figures_dir.display()
    );
    Ok(())
}

/// Kinematic control, §6.3: the CLIK tests on the Rapier plant, Figs. 6.6–6.10.
fn kinematic_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), CliError> {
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
) -> Result<(), CliError> {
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
) -> Result<(), CliError> {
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
fn regulation_sections(md: &mut String, figure: &DrawFigure<'_>) -> Result<String, CliError> {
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
        steady_state_rows(&mut table, task, &rapier, &reference);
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
) -> Result<(), CliError> {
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
) {
    for ((o, _), (r, _)) in rapier.iter().zip(reference) {
        let (fr, ff, fp) = (
            o.steady_state.internal_force_planar[0],
            r.steady_state.internal_force_planar[0],
            o.predicted.internal_force_planar[0],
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
}

pub fn run_plot(args: &PlotArgs) -> Result<(), CliError> {
    let figure =
        report::log_plot::plot_fields(&args.log, &args.fields).map_err(CliError::BadInput)?;
    let stem = args.out.clone().unwrap_or_else(|| {
        let name = args
            .fields
            .iter()
            .map(|f| f.trim_start_matches('/').replace(['/', '.'], "_"))
            .collect::<Vec<_>>()
            .join("+");
        args.log.with_file_name(format!(
            "{}-{name}",
            args.log
                .file_stem()
                .map_or("plot".into(), |s| s.to_string_lossy())
        ))
    });
    draw(&figure, &stem).map_err(CliError::Io)?;
    println!("wrote {}.png and {}.svg", stem.display(), stem.display());
    Ok(())
}

/// Finding (e) of digest §10: the alpha0-drift variants over time and their spectra.
fn alpha_zero_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), CliError> {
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
            .map_err(super::run_failed)?;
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
