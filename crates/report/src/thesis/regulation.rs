//! Regulation, §6.4: the figures of tasks 1 and 2 (Figs. 6.11–6.18), the steady-state table on
//! both plants beside the predictor, and finding (e) with α = 0.

use super::*;

/// Joint errors of the planar regulation figures: `(channel, title, unit, scale)`.
pub(super) const JOINT_ERRORS: [(&str, &str, &str, f64); 3] = [
    ("arm1_q2", "joint 2 (arm 1)", "q̃ (mrad)", 1e3),
    ("arm1_q3", "joint 3 (arm 1)", "q̃ (mrad)", 1e3),
    ("arm1_q5", "joint 5 (arm 1)", "q̃ (mrad)", 1e3),
];

/// Internal wrench of the planar regulation figures.
pub(super) const INTERNAL_FORCES: [(&str, &str, &str, f64); 3] = [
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
pub(super) fn cooperative_errors(
    task: &str,
) -> [(&'static str, &'static str, &'static str, f64); 3] {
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
pub(super) fn regulation_sections(
    md: &mut String,
    figure: &DrawFigure<'_>,
) -> Result<String, Error> {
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
pub(super) fn regulation_figures(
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
pub(super) fn steady_state_rows(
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

/// Finding (e) of digest §10: the alpha0-drift variants over time and their spectra.
pub(super) fn alpha_zero_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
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
