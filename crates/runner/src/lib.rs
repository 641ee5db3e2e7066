//! The scenario runner, between the experiments (`scenario`) and their two fronts (the
//! `run-scenario` command line and the Python package `coop_testbed`): where scenarios, sweeps and
//! models are found by name ([`paths`]), what a run reports (`summary.json` and its MCAP log,
//! [`summary`]), and sweeps run resumably on the cores or as a Slurm job array ([`sweep`]).
//! Neither front holds library code: each parses its arguments, calls this crate and prints.

pub mod error;
pub mod paths;
pub mod space;
pub mod summary;
pub mod sweep;

pub use error::{Error, FileAction};

/// A pool of `jobs` threads (the available cores when `None`) for runs in parallel.
pub fn pool(jobs: Option<usize>) -> Result<(usize, rayon::ThreadPool), Error> {
    if jobs == Some(0) {
        return Err(Error::BadInput(
            "--jobs: 0 would run nothing: give 1 or more (default: the available cores)".into(),
        ));
    }
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::System(e.to_string()))?;
    Ok((jobs, pool))
}
