//! The thesis' object as an elastic beam: its steady states, its modes in the loop, the
//! stability of the loop that holds it.

use super::*;

/// The bending directions of a beam held along planar x: shear force and moment (the soft
/// beam's are millinewtons).
pub(super) const BENDING: [(&str, &str, &str, f64); 2] = [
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

/// The elastic beam: compress-5mm-beam's steady states beside the predictor (the beam and its
/// condensed spring on both plants), beam-modes' tap and sweep, and finding (e) with the beam.
pub(super) fn beam_section(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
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
pub(super) fn beam_steady_states(md: &mut String) -> Result<(), Error> {
    const VARIANTS: [&str; 4] = [
        "joint-a1",
        "operational-a1",
        "joint-a1-condensed",
        "operational-a1-condensed",
    ];
    let mut rows = Vec::new();
    let mut window = None;
    for &plant in PlantKind::ALL {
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

/// beam-modes on the reference plant: the tap's ring-down at α = 1 and 0, and the sweeps.
pub(super) fn beam_mode_figures(md: &mut String, figure: &DrawFigure<'_>) -> Result<(), Error> {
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
pub(super) fn beam_stability(md: &mut String) -> Result<(), Error> {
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
pub(super) fn beam_stability_finding(spectra: &[Spectrum]) -> String {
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
