//! One module per subcommand.

pub mod bench;
pub mod cell;
pub mod gen_urdf;
pub mod model;
pub mod report;
pub mod run;
pub mod stability;
pub mod sweep;

use scenario::run::RunError;

use crate::CliError;

/// Prints a report as pretty JSON.
pub(crate) fn print_json<T: serde::Serialize>(report: &T) {
    println!(
        "{}",
        serde_json::to_string_pretty(report).expect("plain numbers and strings serialise")
    );
}

/// Numbers right-aligned in columns of `width`, six decimals.
pub(crate) fn columns(v: &[f64], width: usize) -> String {
    v.iter()
        .map(|x| format!("{x:>width$.6}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A pool of `jobs` threads (the available cores when `None`) for runs in parallel.
pub(crate) fn pool(jobs: Option<usize>) -> Result<(usize, rayon::ThreadPool), CliError> {
    if jobs == Some(0) {
        return Err(CliError::BadInput(
            "--jobs: 0 would run nothing: give 1 or more (default: the available cores)".into(),
        ));
    }
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::Io(e.to_string()))?;
    Ok((jobs, pool))
}

/// The exit code of a run that failed: bad input and refused states 2, divergence 3, an
/// analysis that could not be completed 1.
pub(crate) fn run_failed(e: RunError) -> CliError {
    match e {
        RunError::Input(e) => CliError::BadInput(e.to_string()),
        e @ RunError::Diverged { .. } => CliError::Diverged(e.to_string()),
        e @ RunError::Control { .. } => CliError::BadInput(e.to_string()),
        e @ RunError::Analysis { .. } => CliError::Failed(e.to_string()),
    }
}

/// `x` for printing with `decimals` decimals: 0 when it rounds to zero, so that a component
/// computed as ±1e-15 prints as `0.000` whichever sign its last bits have (reports and tables
/// compared as text stay stable).
pub(crate) fn tidy(x: f64, decimals: i32) -> f64 {
    if x.abs() < 0.5 * 10f64.powi(-decimals) {
        0.0
    } else {
        x
    }
}
