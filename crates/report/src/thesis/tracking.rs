//! Trajectory tracking: the regulators against the model-based tracking laws.

use super::*;

/// A curve of the tracking figures: the variant, its legend, colour and dash. The colours are the
/// laws' in every figure; a dashed curve is a law with 10 %-off arm models.
pub(super) type Curve = (&'static str, &'static str, usize, Dash);

/// One tracking figure: the scenario, the figure's stem, its caption, and its panels (title,
/// curves). The variants run are the curves'.
pub(super) struct TrackingFigure {
    scenario: &'static str,
    stem: &'static str,
    caption: &'static str,
    intro: &'static str,
    panels: &'static [(&'static str, &'static [Curve])],
    /// Whether the task commands an internal force (the squeeze): the table gives the held one.
    squeeze: bool,
}

pub(super) const TRACKING: [TrackingFigure; 3] = [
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
pub(super) type TrackingRuns = Vec<(Scenario, Vec<(Outcome, Trace)>)>;

/// The variants of every tracking figure (each once, in the order of its curves), all in one
/// parallel batch: `run-scenario report` starts them beside the other sections.
pub(super) fn tracking_runs() -> Result<TrackingRuns, Error> {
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
pub(super) fn push_internal_magnitude(
    trace: &mut Trace,
    tick: &scenario::run::Tick,
    plane: &robot::plane::PlanarFrame,
) {
    if tick.time <= 0.0 {
        return;
    }
    let w = tick.internal_world.pair();
    let h = plane.wrench(&w.fixed_rows::<3>(0).into(), &w.fixed_rows::<3>(3).into());
    trace.time.push(tick.time);
    trace
        .channels
        .entry("f".to_string())
        .or_default()
        .push(h.x.hypot(h.y));
}

/// `x` to three significant digits (fixed point).
pub(super) fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// Trajectory tracking (thesis ch. 7): per scenario, the internal force of the thesis' regulator
/// against the model-based tracking laws over time, and the tracking errors and internal force
/// during the motion.
pub(super) fn tracking_section(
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
pub(super) fn tracking_table(
    md: &mut String,
    runs: &[(Outcome, Trace)],
    squeeze: bool,
) -> Result<(), Error> {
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
pub(super) fn legend_room(mut panel: Panel) -> Panel {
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
