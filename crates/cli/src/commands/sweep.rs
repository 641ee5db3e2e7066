//! `run-scenario sweep <file>`: every point of a sweep on the cores, resumably
//! ([`runner::sweep`]); `sweep merge <dir>…` joins shards; `sweep plot <dir>` draws a table
//! ([`report::sweep_plot`]).

use std::path::PathBuf;

use runner::Error;
use runner::sweep::{SlurmOptions, SweepOptions};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A sweep in sweeps/ or a path to a sweep file; or `merge` followed by output folders.
    pub sweep: String,
    /// With `merge`: the output folders of the shards, joined into `--out` (or, without it,
    /// into the first one).
    pub dirs: Vec<PathBuf>,
    /// Points run in parallel (default: the available cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only the points whose index is K modulo N, `K/N`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Output folder; the sweep writes <out>/<sweep>/ (default out/sweeps). With `merge`: the
    /// merged folder itself.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write each point's MCAP log, <out>/<sweep>/logs/<index>/<variant>.mcap.
    #[arg(long)]
    pub keep_logs: bool,
    /// With --keep-logs: start even if the logs' bound (their size before compression)
    /// exceeds the free space.
    #[arg(long, requires = "keep_logs")]
    pub skip_space_check: bool,
    /// Write a Slurm job array (one task per shard) and a merge job that depends on it, under
    /// <out>/<sweep>/slurm/, instead of running.
    #[arg(long)]
    pub slurm: bool,
    /// With --slurm: the number of shards (array tasks).
    #[arg(long, default_value_t = 4, requires = "slurm")]
    pub shards: usize,
    /// With --slurm: the partition.
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// With --slurm: the time limit of each task (Slurm syntax, e.g. 00:30:00).
    #[arg(long, requires = "slurm")]
    pub time: Option<String>,
    /// With --slurm: submit both jobs with sbatch (the merge job `--dependency=afterok`).
    #[arg(long, requires = "slurm")]
    pub submit: bool,
    /// With `plot`: the axis key along x.
    #[arg(long)]
    pub x: Option<String>,
    /// With `plot`: a second axis key, along y: a heat map.
    #[arg(long)]
    pub y: Option<String>,
    /// With `plot`: the column to plot (e.g. f_int_x, spectral_radius); its predictor's column,
    /// when there is one, is drawn dashed beside it. `grasp_outcome` (with --y): a contact
    /// sweep's held / slipped / dropped, a map per value of the other axes, with the predicted
    /// boundary drawn over it.
    #[arg(long)]
    pub metric: Option<String>,
}

/// The options `args` gives that `subcommand` does not use, as their flags.
fn unused_options(args: &Args, uses: &[&str]) -> Vec<&'static str> {
    let given = [
        ("--jobs", args.jobs.is_some()),
        ("--shard", args.shard.is_some()),
        ("--out", args.out.is_some()),
        ("--keep-logs", args.keep_logs),
        ("--skip-space-check", args.skip_space_check),
        ("--slurm", args.slurm),
        ("--x", args.x.is_some()),
        ("--y", args.y.is_some()),
        ("--metric", args.metric.is_some()),
    ];
    given
        .into_iter()
        .filter(|(flag, on)| *on && !uses.contains(flag))
        .map(|(flag, _)| flag)
        .collect()
}

pub fn run_sweep(args: &Args) -> Result<(), Error> {
    let uses: &[&str] = match args.sweep.as_str() {
        "merge" => &["--out"],
        "plot" => &["--x", "--y", "--metric"],
        _ => &[
            "--jobs",
            "--shard",
            "--out",
            "--keep-logs",
            "--skip-space-check",
            "--slurm",
        ],
    };
    let unused = unused_options(args, uses);
    if !unused.is_empty() {
        let what = match args.sweep.as_str() {
            "merge" | "plot" => format!("sweep {}", args.sweep),
            _ => "a sweep run".to_string(),
        };
        return Err(Error::BadInput(format!(
            "{what} does not use {}",
            unused.join(", ")
        )));
    }
    let said = match args.sweep.as_str() {
        "merge" => runner::sweep::merge(&args.dirs, args.out.as_deref())?,
        "plot" => report::sweep_plot::plot(
            &args.dirs,
            args.x.as_ref(),
            args.y.as_ref(),
            args.metric.as_ref(),
        )?,
        sweep => {
            if !args.dirs.is_empty() {
                return Err(Error::BadInput(format!(
                    "sweep {sweep}: unexpected arguments {:?} (folders go after `sweep merge`)",
                    args.dirs
                )));
            }
            let options = SweepOptions {
                jobs: args.jobs,
                shard: args.shard.clone(),
                out: args.out.clone().unwrap_or_else(|| "out/sweeps".into()),
                keep_logs: args.keep_logs,
                skip_space_check: args.skip_space_check,
                slurm: args.slurm.then(|| SlurmOptions {
                    shards: args.shards,
                    partition: args.partition.clone(),
                    time: args.time.clone(),
                    submit: args.submit,
                }),
            };
            runner::sweep::run_sweep(sweep, &options)?
        }
    };
    println!("{said}");
    Ok(())
}
