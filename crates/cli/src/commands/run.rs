//! `run-scenario <scenario>`: run every variant of a scenario (in parallel), print the table of
//! steady states beside the predictor's, and write `out/<scenario>/summary.json`.

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::PathBuf;

use rayon::prelude::*;
use runner::paths::resolve_scenario;
use runner::summary::{
    SIGN_CONVENTION, Summary, VariantSummary, compile_selected, open_log, output_dir, overrides,
    variant_summary,
};
use runner::{Error, FileAction};
use scenario::Scenario;
use scenario::grasp::GraspOutcome;
use scenario::run::{Outcome, RunError, run_variant_until};
use scenario::spec::{ControllerKind, PlantKind};

#[derive(clap::Args, Debug, Default)]
pub struct Args {
    /// A scenario in scenarios/ (see `run-scenario list`) or a path to a scenario file.
    pub scenario: Option<String>,
    /// Run only this variant (repeatable).
    #[arg(long)]
    pub variant: Vec<String>,
    /// Override the plant of every variant.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(PlantKind::ALL.iter().map(|p| p.name())))]
    pub plant: Option<String>,
    /// Override the simulated duration, s.
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Override any field of every variant, e.g. `--set controller.alpha=0.25` (TOML values).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output folder; the run writes <out>/<scenario>/summary.json.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Variants run in parallel (default: the available cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Also serve the log's topics on a Foxglove WebSocket (127.0.0.1) while the run goes
    /// (one variant: pick it with --variant).
    #[arg(long)]
    pub live: bool,
    /// Port of the --live WebSocket (0: any free port).
    #[arg(long, default_value_t = 8765, requires = "live")]
    pub port: u16,
    /// Pace of a --live run: real time, or as fast as it computes.
    #[arg(long, value_enum, default_value_t = Pace::Realtime, requires = "live")]
    pub pace: Pace,
    /// Write no MCAP logs (summary.json only).
    #[arg(long, conflicts_with = "live")]
    pub no_logs: bool,
    /// Allow a variant longer than a simulated day (runner::summary::LONG_RUN_S).
    #[arg(long)]
    pub long: bool,
    /// Start even if the logs' bound (their size before compression, several times what zstd
    /// writes) exceeds the free space; a log that fills the disk still stops its run.
    #[arg(long, conflicts_with = "no_logs")]
    pub skip_space_check: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Pace {
    #[default]
    Realtime,
    Fast,
}

pub fn run_scenario(args: &Args) -> Result<(), Error> {
    let name = args
        .scenario
        .as_deref()
        .ok_or_else(|| Error::BadInput("no scenario given: see `run-scenario list`".into()))?;
    let path = resolve_scenario(name)?;
    let mut sets = overrides(&args.set, args.duration)?;
    if let Some(p) = &args.plant {
        sets.push(format!("plant.kind=\"{p}\""));
    }
    let scenario = Scenario::from_file_for(&path, &sets, &args.variant)?;
    let out_dir = output_dir(&args.out, &scenario.name, &path)?;
    let runs = compile_selected(&scenario, &args.variant)?;
    if !args.long {
        runner::summary::refuse_long_runs(&runs)?;
    }
    if args.live && runs.len() != 1 {
        return Err(Error::BadInput(format!(
            "--live: serves one variant, {} selected: pick one with --variant",
            runs.len()
        )));
    }
    // Every file the run writes is made (or probed) before the first step: a folder that cannot
    // take them fails here, whatever the duration; then the logs' bounds against its free space.
    std::fs::create_dir_all(&out_dir).map_err(Error::file(&out_dir, FileAction::Create))?;
    let file = out_dir.join("summary.json");
    probe_writable(&file)?;
    let mut plan = (!args.no_logs)
        .then(|| runner::space::LogPlan::new(&scenario.name, &runs, &out_dir))
        .transpose()?;
    if let Some(plan) = &plan {
        if !args.skip_space_check {
            plan.refuse_unless_it_fits()?;
        }
        eprintln!(
            "logs: {} variant(s), at most {} before compression",
            plan.logs.len(),
            runner::space::human(plan.bound())
        );
    }
    // One MCAP log per variant (crates/logbook): <out>/<scenario>/<variant>.mcap.
    let logs = runs
        .iter()
        .map(|variant| {
            (!args.no_logs)
                .then(|| open_log(&scenario.name, variant, &out_dir).opened())
                .transpose()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (_, pool) = runner::pool(args.jobs)?;
    let bars = std::io::stderr()
        .is_terminal()
        .then(indicatif::MultiProgress::new);
    let log_errors = std::sync::Mutex::new(Vec::<logbook::LogError>::new());
    let results: Vec<Result<Outcome, RunError>> = pool.install(|| {
        runs.par_iter()
            .zip(logs.into_par_iter())
            .map(|(variant, mut log)| {
                let spec = &variant.spec;
                let ticks = (spec.duration / ports::CONTROL_PERIOD).round() as u64;
                let bar = bars.as_ref().map(|m| {
                    let b = m.add(indicatif::ProgressBar::new(ticks));
                    b.set_style(
                        indicatif::ProgressStyle::with_template(
                            "{prefix:>28} {bar:30} {pos}/{len} ticks {elapsed}",
                        )
                        .expect("valid template"),
                    );
                    b.set_prefix(spec.name.clone());
                    b
                });
                if args.live
                    && let Some(log) = log.as_mut()
                {
                    match log.serve_live(args.port, args.pace == Pace::Realtime) {
                        Ok(port) => eprintln!(
                            "live: {} on ws://127.0.0.1:{port} (Foxglove: Open connection → Foxglove WebSocket)",
                            spec.name
                        ),
                        Err(e) => log_errors.lock().expect("no panics while held").push(e),
                    }
                }
                let mut count = 0u64;
                // A log that cannot be written (a full disk) stops its run at once.
                let result = run_variant_until(variant, None, &mut |tick| {
                    count += 1;
                    if count.is_multiple_of(50) {
                        bar.iter().for_each(|b| b.set_position(count));
                    }
                    log.as_mut()
                        .map_or(ControlFlow::Continue(()), |l| l.tick_or_stop(tick))
                });
                bar.iter().for_each(|b| b.finish());
                if let Some(Err(e)) = log.map(|l| l.finish()) {
                    log_errors.lock().expect("no panics while held").push(e);
                }
                result
            })
            .collect()
    });
    // A log that could not be written stops the scenario (exit 1, naming the file; the runs it
    // stopped have no outcome).
    if let Some(e) = log_errors
        .into_inner()
        .expect("no panics while held")
        .into_iter()
        .next()
    {
        return Err(Error::Log(e));
    }
    // Bad input anywhere stops the whole scenario (exit 2); a diverged variant is reported in
    // the table and the summary, and the scenario then exits with 3.
    let mut diverged = Vec::new();
    let mut entries = Vec::new();
    for (r, variant) in results.into_iter().zip(&runs) {
        let entry = variant_summary(variant, r).map_err(Error::from)?;
        if let VariantSummary::Diverged { name, diverged: d } = &entry {
            diverged.push(format!("{name}: {}", d.cause));
        }
        entries.push(entry);
    }
    print_table(&scenario, &entries);
    print_motion_table(&entries);
    if let Some(plan) = &mut plan {
        plan.measure();
    }
    let summary = Summary {
        scenario: scenario.name.clone(),
        description: scenario.description.clone(),
        sign_convention: SIGN_CONVENTION,
        variants: entries,
        logs: plan.as_ref().map(|p| p.logs.clone()),
    };
    let text =
        serde_json::to_string_pretty(&summary).expect("plain numbers and strings serialise") + "\n";
    std::fs::write(&file, text).map_err(Error::file(&file, FileAction::Write))?;
    println!("\nwrote {}", file.display());
    if args.no_logs {
        println!("logs: none (--no-logs)");
    } else if let Some(plan) = &plan {
        let written: u64 = plan.logs.iter().filter_map(|l| l.bytes).sum();
        // A contact grasp's logs have their own panels (the pads' forces, friction use, slip).
        let contact = (runs.first())
            .is_some_and(|v| v.spec.object.kind() == scenario::spec::ObjectKind::Contact);
        let layout = (runs.first().and_then(|v| v.cell.layout.clone())).unwrap_or_else(|| {
            if contact {
                "foxglove/grasp-layout.json".into()
            } else {
                "foxglove/layout.json".into()
            }
        });
        println!(
            "logs: {}/<variant>.mcap, one per variant ({} in all; bound {}); open one in Foxglove and import {}",
            out_dir.display(),
            runner::space::human(written),
            runner::space::human(plan.bound()),
            layout.display()
        );
    }
    if !diverged.is_empty() {
        return Err(Error::Diverged(diverged));
    }
    Ok(())
}

/// Whether `file` can be written, by creating and removing a file beside it (the file itself is
/// written only at the end, so that a run stopped before leaves none).
fn probe_writable(file: &std::path::Path) -> Result<(), Error> {
    let probe = file.with_extension(format!("probe{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(Error::file(file, FileAction::Write))
}

fn print_table(scenario: &Scenario, entries: &[VariantSummary]) {
    let kinematic = entries.iter().any(
        |e| matches!(e, VariantSummary::Finished { outcome, .. } if outcome.kinematic().is_some()),
    );
    if kinematic {
        return print_kinematic_table(scenario, entries);
    }
    let spatial = entries.iter().any(
        |e| matches!(e, VariantSummary::Finished { outcome, .. } if outcome.spatial().is_some()),
    );
    if spatial {
        return print_spatial_table(scenario, entries);
    }
    println!("{} — {}", scenario.name, scenario.description);
    println!(
        "steady state = mean over the last window; internal force h_int in the planar frame, compression negative\n"
    );
    let w = name_width(entries);
    println!(
        "{:<w$} {:>10} {:>10} {:>7} {:>9} {:>9} {:>7} {:>10} {:>10} {:>7} {:>5} {:>7} {:>6}",
        "variant",
        "f_int,x N",
        "predicted",
        "diff",
        "μ_int N·m",
        "predicted",
        "diff",
        "|e_abs|",
        "|e_rel|",
        "settled",
        "sat",
        "wall s",
        "RTF"
    );
    for entry in entries {
        let o = match entry {
            VariantSummary::Finished { outcome, .. } => outcome,
            VariantSummary::Diverged { name, diverged } => {
                println!("{name:<w$} DIVERGED: {}", diverged.cause);
                continue;
            }
        };
        let Some(r) = o.regulation() else { continue };
        let (s, p) = (&r.steady_state, &r.predicted);
        let diff = |a: f64, b: f64| {
            if b.abs() > 1e-9 {
                format!("{:+.2}%", 100.0 * (a - b) / b.abs())
            } else {
                format!("{:+.1e}", a - b)
            }
        };
        let norm = |v: &[f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        println!(
            "{:<w$} {:>10.3} {:>10.3} {:>7} {:>9.4} {:>9.4} {:>7} {:>10.3e} {:>10.3e} {:>7} {:>5} {:>7.2} {:>6.1}",
            o.name,
            s.internal_force_planar[0],
            p.internal_force_planar[0],
            diff(s.internal_force_planar[0], p.internal_force_planar[0]),
            s.internal_force_planar[2],
            p.internal_force_planar[2],
            diff(s.internal_force_planar[2], p.internal_force_planar[2]),
            norm(&s.absolute_error),
            norm(&s.relative_error),
            if o.settled { "yes" } else { "NO" },
            if o.sensor_saturated { "yes" } else { "no" },
            o.wall_time_s,
            o.sim_time_s / o.wall_time_s.max(1e-9),
        );
    }
}

/// The spatial form (`arms = "whole"`): the six components of `h_int` (W) beside the 6-D
/// predictor's, the largest difference against the 1 % / 0.05 N / 0.005 N·m criterion, the
/// 6-D task errors and the peak internal wrench during the motion.
fn print_spatial_table(scenario: &Scenario, entries: &[VariantSummary]) {
    println!("{} — {}", scenario.name, scenario.description);
    println!(
        "steady state = mean over the last window; h_int = [f; μ] in W (N, N·m), compression negative; \
         second line: the 6-D predictor; worst = largest |measured − predicted| / max(1 % of it, 0.05 N or 0.005 N·m)\n"
    );
    let arms = entries.iter().find_map(|e| match e {
        VariantSummary::Finished { outcome, .. } => outcome
            .regulation()
            .map(|r| r.steady_state.internal_force_world.len() / 6 + 1),
        VariantSummary::Diverged { .. } => None,
    });
    if let Some(arms @ 3..) = arms {
        println!(
            "{arms} arms: h_int = each arm's excess over its share (cooperative::n_arms), arm 2's on the variant's line, then arm 3's, …\n"
        );
    }
    let w = name_width(entries);
    println!(
        "{:<w$} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>6} {:>9} {:>9} {:>7} {:>5} {:>7} {:>6}",
        "variant",
        "f_x",
        "f_y",
        "f_z",
        "μ_x",
        "μ_y",
        "μ_z",
        "worst",
        "|e_a|",
        "|e_r|",
        "settled",
        "sat",
        "wall s",
        "RTF"
    );
    for entry in entries {
        let o = match entry {
            VariantSummary::Finished { outcome, .. } => outcome,
            VariantSummary::Diverged { name, diverged } => {
                println!("{name:<w$} DIVERGED: {}", diverged.cause);
                continue;
            }
        };
        let (Some(f), Some(r)) = (o.spatial(), o.regulation()) else {
            continue;
        };
        let (s, p) = (
            &r.steady_state.internal_force_world,
            &r.predicted.internal_force_world,
        );
        let worst = (0..s.len().min(p.len()))
            .map(|c| {
                let floor = if c % 6 < 3 { 0.05 } else { 0.005 };
                (s[c] - p[c]).abs() / (0.01 * p[c].abs()).max(floor)
            })
            .fold(0.0, f64::max);
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let six = |v: &[f64]| {
            format!(
                "{:>9.3} {:>9.3} {:>9.3} {:>8.4} {:>8.4} {:>8.4}",
                report::tidy(v[0], 3),
                report::tidy(v[1], 3),
                report::tidy(v[2], 3),
                report::tidy(v[3], 4),
                report::tidy(v[4], 4),
                report::tidy(v[5], 4)
            )
        };
        println!(
            "{:<w$} {} {:>6.2} {:>9.2e} {:>9.2e} {:>7} {:>5} {:>7.2} {:>6.1}",
            o.name,
            six(s),
            worst,
            norm(&f.task_error[..6]),
            norm(&f.task_error[6..]),
            if o.settled { "yes" } else { "NO" },
            if o.sensor_saturated { "yes" } else { "no" },
            o.wall_time_s,
            o.sim_time_s / o.wall_time_s.max(1e-9),
        );
        // Three arms or more: arm 2's excess on the variant's line, then one line per arm.
        let blocks = s.len() / 6;
        for b in 1..blocks {
            let label = format!("  arm {} excess", b + 2);
            println!("{label:<w$} {}", six(&s[6 * b..]));
        }
        println!("{:<w$} {}", "  predicted", six(p));
        for b in 1..blocks {
            let label = format!("  predicted, arm {}", b + 2);
            println!("{label:<w$} {}", six(&p[6 * b..]));
        }
    }
    println!("\nduring the motion: peak |h_int| component by component (W)");
    println!(
        "{:<w$} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8}",
        "variant", "f_x", "f_y", "f_z", "μ_x", "μ_y", "μ_z"
    );
    for entry in entries {
        let VariantSummary::Finished { outcome: o, .. } = entry else {
            continue;
        };
        let Some(f) = o.spatial() else { continue };
        let m: Vec<f64> = f.motion_internal.iter().map(|m| m.peak).collect();
        for (b, m) in m.chunks_exact(6).enumerate() {
            let label = match b {
                0 => o.name.clone(),
                _ => format!("  arm {} excess", b + 2),
            };
            println!(
                "{label:<w$} {:>9.3} {:>9.3} {:>9.3} {:>8.4} {:>8.4} {:>8.4}",
                m[0], m[1], m[2], m[3], m[4], m[5]
            );
        }
    }
    print_grasp_table(entries, w);
}

/// A contact grasp's outcome (held, or slipped / dropped with the time) beside the predictor's
/// hold or slip, and the two pads' normal forces and friction use beside the predicted ones;
/// nothing for the other objects (their printouts stay as they were).
fn print_grasp_table(entries: &[VariantSummary], w: usize) {
    let grasps: Vec<_> = (entries.iter())
        .filter_map(|e| match e {
            VariantSummary::Finished { outcome, .. } => {
                Some((&outcome.name, outcome.spatial()?.grasp.as_ref()?))
            }
            VariantSummary::Diverged { .. } => None,
        })
        .collect();
    if grasps.is_empty() {
        return;
    }
    println!(
        "\ngrasp: the object held, slipped (beyond {} mm on a pad) or dropped, at t s, beside the predictor's; \
         per pad the normal force f_n and the friction use ‖f_t‖/(μ f_n), means over the last window, and the slip since the start",
        1000.0 * scenario::grasp::SLIP_LIMIT
    );
    println!(
        "{:<w$} {:>16} {:>9} {:>8} {:>8} {:>8} {:>8} {:>6} {:>6} {:>6} {:>6} {:>8}",
        "variant",
        "outcome",
        "predicted",
        "f_n,1 N",
        "pred",
        "f_n,2 N",
        "pred",
        "use 1",
        "pred",
        "use 2",
        "pred",
        "slip mm",
    );
    let outcome = |o: GraspOutcome| match o {
        GraspOutcome::Held => "held",
        GraspOutcome::Slipped => "slipped",
        GraspOutcome::Dropped => "dropped",
    };
    for (name, g) in grasps {
        let happened = match g.time {
            Some(t) => format!("{} at {t:.3}", outcome(g.outcome)),
            None => outcome(g.outcome).to_string(),
        };
        let pad = |pads: &[scenario::grasp::PadFigures], k: usize| {
            pads.get(k)
                .map_or((f64::NAN, f64::NAN), |p| (p.normal_force, p.friction_use))
        };
        let (s1, s2) = (pad(&g.pads, 0), pad(&g.pads, 1));
        let (p1, p2) = (pad(&g.predicted.pads, 0), pad(&g.predicted.pads, 1));
        println!(
            "{name:<w$} {happened:>16} {:>9} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>8.3}",
            outcome(g.predicted.outcome),
            s1.0,
            p1.0,
            s2.0,
            p2.0,
            s1.1,
            p1.1,
            s2.1,
            p2.1,
            1000.0 * g.slip,
        );
    }
}

/// The variant column's width: 28, or the longest name.
fn name_width(entries: &[VariantSummary]) -> usize {
    entries
        .iter()
        .map(|e| match e {
            VariantSummary::Finished { outcome, .. } => outcome.name.chars().count(),
            VariantSummary::Diverged { name, .. } => name.chars().count(),
        })
        .max()
        .unwrap_or(0)
        .max(28)
}

/// With a tracking law among the variants: the figures of the motion (RMS and peak over the
/// phases) for every variant, after the steady-state table.
fn print_motion_table(entries: &[VariantSummary]) {
    let tracking = entries.iter().any(|e| {
        matches!(e, VariantSummary::Finished { outcome, .. }
            if matches!(outcome.space, ControllerKind::JointTracking | ControllerKind::OperationalTracking))
    });
    if !tracking {
        return;
    }
    let w = name_width(entries);
    println!("\nduring the motion (from the first tick to the end of the last phase): RMS / peak");
    println!(
        "{:<w$} {:>21} {:>21} {:>17} {:>17}",
        "variant", "|e_abs| m", "|e_rel| m", "|f_int| N", "|μ_int| N·m"
    );
    for entry in entries {
        let VariantSummary::Finished { outcome: o, .. } = entry else {
            continue;
        };
        let Some(m) = o.motion() else { continue };
        let pair = |f: &scenario::run::RmsPeak, e: bool| {
            if e {
                format!("{:.2e} / {:.2e}", f.rms, f.peak)
            } else {
                format!("{:.3} / {:.3}", f.rms, f.peak)
            }
        };
        println!(
            "{:<w$} {:>21} {:>21} {:>17} {:>17}",
            o.name,
            pair(&m.absolute_position_error, true),
            pair(&m.relative_position_error, true),
            pair(&m.internal_force, false),
            pair(&m.internal_moment, false),
        );
    }
}

/// The kinematic form: algorithmic and servo errors, σ_min and manipulability.
fn print_kinematic_table(scenario: &Scenario, entries: &[VariantSummary]) {
    println!("{} — {}", scenario.name, scenario.description);
    println!(
        "e_t: algorithmic error (3.3)–(3.4), max over the run and at the end; servo error q_r − q of the axis loops (rad), max and over the final window;\nσ_min: exact smallest singular value of J_1 / J_2 at the start and its minimum; |q̇|: largest CLIK joint speed (rad/s); manipulability of the absolute position\n"
    );
    println!(
        "{:<20} {:>9} {:>9} {:>9} {:>9} {:>17} {:>17} {:>7} {:>24} {:>7} {:>7} {:>6}",
        "variant",
        "max e_t",
        "end e_t",
        "max servo",
        "end servo",
        "σ_min start",
        "σ_min min",
        "|q̇|max",
        "manip start/min/end",
        "settled",
        "wall s",
        "RTF"
    );
    for entry in entries {
        let (o, k) = match entry {
            VariantSummary::Finished { outcome, .. } => match outcome.kinematic() {
                Some(k) => (outcome, k),
                None => continue,
            },
            VariantSummary::Diverged { name, diverged } => {
                println!("{name:<20} DIVERGED: {}", diverged.cause);
                continue;
            }
        };
        println!(
            "{:<20} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>8.2e}/{:>8.2e} {:>8.2e}/{:>8.2e} {:>7.3} {:>7.4}/{:>7.4}/{:>7.4} {:>7} {:>7.2} {:>6.1}",
            o.name,
            k.max_task_error,
            k.final_task_error,
            k.max_servo_error,
            k.final_servo_error,
            k.sigma_min_start[0],
            k.sigma_min_start[1],
            k.sigma_min_min[0],
            k.sigma_min_min[1],
            k.max_joint_speed,
            k.manipulability_start,
            k.manipulability_min,
            k.manipulability_final,
            if o.settled { "yes" } else { "NO" },
            o.wall_time_s,
            o.sim_time_s / o.wall_time_s.max(1e-9),
        );
        for p in &k.phases {
            let label = p
                .index
                .map_or("hold".to_string(), |i| format!("phase {}", i + 1));
            println!(
                "  {:<18} {:>5.2}–{:<5.2} s  max e_t {:>9.2e}  max servo {:>9.2e}  manipulability {:.4} → {:.4} (mean {:.4}){}",
                label,
                p.start_s,
                p.end_s,
                p.max_task_error,
                p.max_servo_error,
                p.manipulability_start,
                p.manipulability_end,
                p.manipulability_mean,
                if p.secondary_task {
                    "  secondary task"
                } else {
                    ""
                }
            );
        }
    }
}

/// `run-scenario list`: every scenario file with its one-line description.
pub fn list() -> Result<(), Error> {
    let dir = runner::paths::scenarios_dir();
    let names = runner::paths::model_names(&dir);
    let w = names
        .iter()
        .map(|n| n.chars().count())
        .max()
        .unwrap_or(0)
        .max(16);
    for name in names {
        let path = dir.join(format!("{name}.toml"));
        // A cell file (its `[[arms]]`, no `name`): the arms it places, for `cell = "…"`.
        let table: Option<toml::Table> =
            (std::fs::read_to_string(&path).ok()).and_then(|text| toml::from_str(&text).ok());
        if let Some(arms) = table
            .as_ref()
            .filter(|t| !t.contains_key("name"))
            .and_then(|t| t.get("arms")?.as_array())
        {
            let models: Vec<String> = (arms.iter())
                .map(|a| {
                    let field = |k: &str| a.get(k).and_then(|v| v.as_str()).unwrap_or("?");
                    format!("{} ({})", field("name"), field("model"))
                })
                .collect();
            println!(
                "{:<w$} a cell: {} (for a scenario's `cell` and `run-scenario cell`)",
                name,
                models.join(", ")
            );
            continue;
        }
        match Scenario::from_file(&path, &[]) {
            Ok(s) => println!(
                "{:<w$} {} ({} variants)",
                s.name,
                s.description,
                s.runs.len()
            ),
            Err(e) => println!("{:<w$} (invalid: {e})", name),
        }
    }
    Ok(())
}
