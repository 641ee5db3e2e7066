//! Kinematic control, §6.3: the CLIK tests on the Rapier plant, Figs. 6.6–6.10.

use super::*;

/// Kinematic control, §6.3: the CLIK tests on the Rapier plant, Figs. 6.6–6.10.
pub(super) fn kinematic_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
    let (_, redundant) = run_all("clik-redundant", "rapier", Some(Trace::push_kinematic))?;
    let (_, singular) = run_all("clik-singular", "rapier", Some(Trace::push_kinematic))?;
    let _ = writeln!(md, "## Kinematic control (§6.3)\n");
    redundancy_figures(md, figure, &redundant)?;
    singular_start_figures(md, figure, &singular[0].1)
}

/// Norms of the absolute and relative algorithmic errors of a CLIK run.
pub(super) fn errors_figure(caption: &str, t: &Trace) -> Figure {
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
pub(super) fn redundancy_figures(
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
pub(super) fn singular_start_figures(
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
