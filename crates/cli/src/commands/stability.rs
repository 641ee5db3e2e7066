//! `run-scenario stability <scenario>`: the spectral radius of each variant's sampled closed
//! loop about the state its run reaches (`scenario::stability`).

use rayon::prelude::*;
use scenario::Scenario;
use scenario::stability::{NEUTRAL, Spectrum, spectrum};

use crate::CliError;
use crate::models::{models_dir, resolve_scenario};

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
    #[arg(long)]
    pub duration: Option<f64>,
    /// Control period of the analysed loop, s (the thesis': 0.002). The plant step (plant.dt)
    /// must divide it.
    #[arg(long, default_value_t = ports::CONTROL_PERIOD)]
    pub period: f64,
    /// Print the spectra (every eigenvalue) as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let path = resolve_scenario(&args.scenario)?;
    let sets = super::run::overrides(&args.set, args.duration)?;
    let scenario = Scenario::from_file(&path, &sets)?;
    let runs = super::run::selected(&scenario, &args.variant)?;
    let models = models_dir();
    let spectra: Vec<Spectrum> = runs
        .par_iter()
        .map(|spec| spectrum(spec, &path, &models, args.period))
        .collect::<Result<_, _>>()
        .map_err(super::run_failed)?;
    if args.json {
        super::print_json(&spectra);
        return Ok(());
    }
    println!(
        "{}: the sampled loop (T = {} ms) linearised about each variant's final state (reference plant, ideal sensors)",
        scenario.name,
        1e3 * args.period
    );
    println!(
        "{:<24} {:<12} {:>4} {:>5} {:<10} {:>12} {:>10} {:>12} {:>8} {:>10}",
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
            "{:<24} {:<12} {:>4} {:>5} {:<10} {:>12.9} {:>10.2e} {:>12} {:>8} {:>10.1e}",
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
    println!(
        "ρ < 1: asymptotically stable there; neutral: eigenvalues within {NEUTRAL:.0e} of 1, directions the state can rest anywhere along (drift)"
    );
    Ok(())
}
