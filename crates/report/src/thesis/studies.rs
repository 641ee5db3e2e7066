//! The studies: the shipped sweeps run and drawn as maps.

use super::*;

/// The studies of the report: each shipped sweep run into `scratch`, its map drawn and moved to
/// `figures/<stem>.png/.svg`; returns the Markdown of the section.
pub(super) fn report_studies(scratch: &Path, figures: &Path) -> Result<String, Error> {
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
            skip_space_check: false,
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
            std::fs::copy(&from, &to).map_err(Error::file(&to, FileAction::Write))?;
        }
        md.push_str(&format!(
            "`sweeps/{name}.toml`: {text}\n\n![{name}: {metric}](figures/{target}.png)\n\n"
        ));
    }
    Ok(md)
}
