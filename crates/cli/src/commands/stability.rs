//! `run-scenario stability <scenario>`: the spectral radius of each variant's sampled closed
//! loop about the state its run reaches (`scenario::stability`).

use rayon::prelude::*;
use scenario::Scenario;
use scenario::stability::{NEUTRAL, Spectrum, analysable, spectrum};

use runner::Error;
use runner::paths::{models_dir, resolve_scenario};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scenario in scenarios/ or a path to a scenario file (planar regulation variants with a
    /// compliant object or none).
    pub scenario: String,
    /// Analyse only this variant (repeatable).
    #[arg(long)]
    pub variant: Vec<String>,
    /// Override any field of every variant (TOML values), as for a run.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Override the simulated duration before the linearisation, s.
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Control period of the analysed loop, s (the thesis': 0.002). The plant step (plant.dt)
    /// must divide it.
    #[arg(long, default_value_t = ports::CONTROL_PERIOD)]
    pub period: f64,
    /// Print the spectra (every eigenvalue) as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> Result<(), Error> {
    if !(args.period.is_finite() && args.period > 0.0) {
        return Err(Error::BadInput(format!(
            "--period: must be finite and > 0, got {}",
            args.period
        )));
    }
    let path = resolve_scenario(&args.scenario)?;
    let sets = runner::summary::overrides(&args.set, args.duration)?;
    let scenario = Scenario::from_file_for(&path, &sets, &args.variant)?;
    let mut runs = runner::summary::selected(&scenario, &args.variant)?;
    // Without --variant, the variants that cannot be analysed are named and left out.
    if args.variant.is_empty() {
        let (ok, skipped): (Vec<_>, Vec<_>) = runs.into_iter().partition(|r| analysable(r).is_ok());
        for r in &skipped {
            if let Err((_, why)) = analysable(r) {
                eprintln!("{}: not analysed: {why}", r.name);
            }
        }
        if ok.is_empty() {
            return Err(Error::BadInput(format!(
                "{}: no variant can be analysed (planar regulation with a compliant object or none)",
                path.display()
            )));
        }
        runs = ok;
    }
    let models = models_dir();
    let spectra: Vec<Spectrum> = runs
        .par_iter()
        .map(|spec| spectrum(spec, &path, &models, args.period))
        .collect::<Result<_, _>>()
        .map_err(Error::from)?;
    if args.json {
        super::print_json(&spectra);
        return Ok(());
    }
    println!(
        "{}: the sampled loop (T = {} ms) linearised about the predicted equilibrium (compliant object) \
         or the run's final state (no object); reference plant, ideal sensors",
        scenario.name,
        1e3 * args.period
    );
    let w = spectra
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(7);
    let sw = spectra
        .iter()
        .map(|s| s.space.to_string().chars().count())
        .max()
        .unwrap_or(0)
        .max(12);
    println!(
        "{:<w$} {:<sw$} {:>4} {:>5} {:<10} {:>12} {:>10} {:>12} {:>8} {:>10}",
        "variant",
        "space",
        "α",
        "loop",
        "object",
        "ρ",
        "1 − ρ",
        "slowest τ s",
        "neutral",
        "‖F(x)−x‖"
    );
    for s in &spectra {
        println!(
            "{:<w$} {:<sw$} {:>4} {:>5} {:<10} {:>12.9} {:>10.2e} {:>12} {:>8} {:>10.1e}",
            s.name,
            s.space,
            s.alpha,
            if s.force_loop { "yes" } else { "no" },
            s.object,
            s.spectral_radius,
            1.0 - s.spectral_radius,
            s.slowest_time_constant_s
                .map_or_else(|| "∞".to_string(), |t| format!("{t:.3}")),
            s.neutral_modes,
            s.fixed_point_residual,
        );
    }
    for s in spectra.iter().filter(|s| s.dominant_mode.is_some()) {
        let m = s.dominant_mode.as_ref().expect("filtered");
        println!(
            "{:<w$} dominant mode: {:.2} Hz, growth {:+.3}/s, {:.1} % of its kinetic energy in the beam; nearest held beam mode {} at {:.1} Hz",
            s.name,
            m.frequency_hz,
            m.growth_per_s,
            100.0 * m.beam_energy_fraction,
            m.nearest_beam_mode.0,
            m.nearest_beam_mode.1,
        );
    }
    println!(
        "ρ < 1: asymptotically stable there; neutral: eigenvalues within {NEUTRAL:.0e} of 1, directions the state can rest anywhere along (drift)"
    );
    Ok(())
}
