//! The `run-scenario` command line: argument parsing, exit codes and the commands.
//!
//! Exit codes: 0 success, 2 bad input (arguments, model or scenario files), 3 the simulation
//! diverged. Errors go to stderr as one line naming the file, the field and the reason.

pub mod commands;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A failure of a command, mapped to an exit code ([`runner::Error::exit_code`]).
pub use runner::Error as CliError;

#[derive(Parser, Debug)]
#[command(
    name = "run-scenario",
    version,
    about = "Simulation testbed for two cooperating COMAU SMART-3 S arms (Caccavale, 1997)",
    long_about = "Simulation testbed for two cooperating COMAU SMART-3 S arms holding one object.\n\n\
        `run-scenario <scenario>` replays a thesis experiment (scenarios/<scenario>.toml): its\n\
        variants run in parallel, a table compares the steady-state internal force and errors with\n\
        the steady-state predictor, and out/<scenario>/summary.json keeps the numbers.\n\
        Robot models are generated from the DH tables of the thesis (models/*.toml → models/*.urdf)\n\
        and can be inspected at any configuration.\n\
        Exit codes: 0 ok, 1 an output that cannot be written, 2 bad input, 3 the simulation diverged.\n\n\
        Examples:\n  \
        run-scenario compress-5mm                      the thesis' 5 mm squeeze, all 16 variants\n  \
        run-scenario compress-5mm --variant joint-a1 --plant reference --duration 2\n  \
        run-scenario track-circle                      model-based tracking laws against the regulators on a 0.1 m circle\n  \
        run-scenario list                              the scenarios, one line each\n  \
        run-scenario report                            every scenario: figures 6.6–6.18 and the steady-state table\n  \
        run-scenario plot out/compress-5mm/joint-a1.mcap /object/wrench.internal_planar.f_x\n  \
        run-scenario gen-urdf                          regenerate models/*.urdf from models/*.toml\n  \
        run-scenario model smart3s_6ax --q 0,0,0,0,0,0  pose, Jacobian, g(q), M(q) of the ee frame\n  \
        run-scenario model smart3s_7ax --q 0.4,1.57,0,0,0,0,0 --frame flange --json\n  \
        run-scenario cell cell                         the cell's start: p_a, R_a, p_r, R_r¹, W, V†, Φ\n  \
        run-scenario stability alpha0-drift            spectral radius of each variant's sampled loop\n  \
        run-scenario sweep alpha-kf --jobs 2           every point of sweeps/alpha-kf.toml, resumably\n  \
        run-scenario bench --rounds 5                  µs per physics step of both plants (bench/peers: beside MuJoCo)"
)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub run: commands::run::Args,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// List the scenarios with one line each.
    List,
    /// Run every thesis scenario and write a report with the figures of Figs. 6.6–6.18.
    Report(commands::report::Args),
    /// Plot logged fields of an MCAP log against time (PNG and SVG).
    Plot(commands::report::PlotArgs),
    /// Write models/<name>.urdf for every models/<name>.toml (or check that they are current).
    GenUrdf(commands::gen_urdf::Args),
    /// Print a frame's pose, its 6×n Jacobian, g(q) and M(q) for a robot at a configuration.
    Model(commands::model::Args),
    /// Print a scenario's initial configuration: p_a, R_a, p_r, R_r¹, the planar variables, W, V†, Φ.
    Cell(commands::cell::Args),
    /// Linearise each variant's sampled closed loop about its equilibrium: spectral radius, slowest mode.
    Stability(commands::stability::Args),
    /// Run every point of a sweep (sweeps/<name>.toml) on the cores, resumably; `sweep merge <dir>…` joins shards.
    Sweep(commands::sweep::Args),
    /// Time both plants' physics step on the cell (planar and spatial, rigid and compliant), with the closure residual.
    Bench(commands::bench::Args),
}

/// Runs the command line and returns the process exit code.
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let result = match cli.command {
        None => commands::run::run_scenario(&cli.run),
        Some(Command::List) => commands::run::list(),
        Some(Command::Report(a)) => commands::report::run_report(&a),
        Some(Command::Plot(a)) => commands::report::run_plot(&a),
        Some(Command::GenUrdf(a)) => commands::gen_urdf::run(&a),
        Some(Command::Model(a)) => commands::model::run(&a),
        Some(Command::Cell(a)) => commands::cell::run(&a),
        Some(Command::Stability(a)) => commands::stability::run(&a),
        Some(Command::Sweep(a)) => commands::sweep::run_sweep(&a),
        Some(Command::Bench(a)) => commands::bench::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
