//! Golden outputs: what every thesis scenario prints and writes, on both plants, compared with
//! files committed before a refactor, so that a change of shape proves it changed no number.
//!
//! - `summary.json` of every scenario on each plant, wall-clock fields removed, equal as text;
//! - the SHA-256 of every MCAP log of those runs (the logs byte-identical), and of its messages
//!   alone (topic, times, payload of every message in order): the attachments hold the scenario
//!   and cell files, so an edit of a scenario file (a new variant, a comment) changes the file
//!   but must leave the messages of the other variants as they were (the `spec` field of
//!   `/parameters`, a dump of the variant as read, is left out of that digest: it follows the
//!   shape of the scenario schema, not the run);
//! - the `stability` table and its JSON for the scenarios it analyses;
//! - `run-scenario report` regenerated equal, byte for byte, to `docs/report/`.
//!
//! After a change that is *meant* to change outputs, rewrite them with
//! `GOLDEN_UPDATE=1 cargo test --release --test golden` and say why in the commit.
//!
//! A change meant to move numbers only at rounding level (a faster plant doing the same
//! arithmetic in another order) is checked first with `GOLDEN_TOLERANCE=1e-9`: every number of
//! the summaries and of the stability JSON within `tol · max(1, |golden|)` of the golden one
//! (the largest deviation printed), the log digests and the text tables not compared; then the
//! goldens are rewritten.

mod common;

use std::path::Path;

use common::{root, run, scratch, stderr, stdout};
use serde_json::Value;
use sha2::{Digest, Sha256};

const SCENARIOS: [&str; 16] = [
    "compress-5mm",
    "compress-5mm-beam",
    "abs-move",
    "alpha0-drift",
    "clik-redundant",
    "clik-singular",
    "track-circle",
    "abs-move-fast",
    "squeeze-while-moving",
    "spatial-squeeze",
    "panda-squeeze",
    "mixed-squeeze",
    "panda-whole-squeeze",
    "three-arm-squeeze",
    "four-arm-carry",
    "lift-box",
];
const PLANTS: [&str; 2] = ["rapier", "reference"];
const STABILITY: [&str; 6] = [
    "compress-5mm",
    "abs-move",
    "alpha0-drift",
    "compress-5mm-beam",
    "spatial-squeeze",
    "panda-whole-squeeze",
];

fn golden(name: &str) -> std::path::PathBuf {
    root().join("tests/golden").join(name)
}

fn updating() -> bool {
    std::env::var_os("GOLDEN_UPDATE").is_some()
}

/// The tolerance of `GOLDEN_TOLERANCE`, when set.
fn tolerance() -> Option<f64> {
    let t = std::env::var("GOLDEN_TOLERANCE").ok()?;
    Some(t.parse().expect("GOLDEN_TOLERANCE: a number"))
}

/// The largest deviation `|a − g| / max(scale, |g|)` between two JSON documents of one shape,
/// and where (`force_scale` for the fields that hold forces, 1 otherwise); `Err` when their
/// shapes or any non-number differ.
fn deviation(
    golden: &Value,
    actual: &Value,
    at: &str,
    force_scale: f64,
) -> Result<(f64, String), String> {
    match (golden, actual) {
        (Value::Number(g), Value::Number(a)) => {
            let (g, a) = (g.as_f64().unwrap(), a.as_f64().unwrap());
            let force = ["internal_force", "window_std", "wrench"]
                .iter()
                .any(|k| at.contains(k));
            // The linearisation's eigenvalues: its central differences resolve the Jacobian to
            // ≈ 1e-9 (scenario::stability), and a pair 0.008 apart amplifies that a hundredfold.
            let scale = if force {
                force_scale
            } else if at.contains("eigenvalues") {
                100.0
            } else {
                1.0
            };
            Ok(((a - g).abs() / g.abs().max(scale), at.to_string()))
        }
        (Value::Array(g), Value::Array(a)) if g.len() == a.len() => {
            g.iter()
                .zip(a)
                .enumerate()
                .try_fold((0.0, String::new()), |worst, (i, (g, a))| {
                    // A summary's variant: its forces on the scale of its peak internal force.
                    let scale = g["runaway_peaks"]["internal_force"]
                        .as_f64()
                        .map_or(force_scale, |f| f.max(1.0));
                    let d = deviation(g, a, &format!("{at}[{i}]"), scale)?;
                    Ok(if d.0 > worst.0 { d } else { worst })
                })
        }
        (Value::Object(g), Value::Object(a)) if g.len() == a.len() => {
            g.iter().try_fold((0.0, String::new()), |worst, (k, gv)| {
                let av = a.get(k).ok_or_else(|| format!("{at}.{k}: missing"))?;
                let d = deviation(gv, av, &format!("{at}.{k}"), force_scale)?;
                Ok(if d.0 > worst.0 { d } else { worst })
            })
        }
        (g, a) if g == a => Ok((0.0, String::new())),
        (g, a) => Err(format!("{at}: golden {g}, now {a}")),
    }
}

/// Under `GOLDEN_TOLERANCE`: compares JSON `actual` with the golden file `name` numerically.
fn check_within(name: &str, actual: &str, tol: f64) -> Option<String> {
    let path = golden(name);
    let expected: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let actual: Value = serde_json::from_str(actual).unwrap();
    match deviation(&expected, &actual, name, 1.0) {
        Ok((d, at)) => {
            println!("{name}: largest deviation {d:.2e} at {at}");
            (d > tol).then(|| format!("{name}: {d:.3e} > {tol:e} at {at}"))
        }
        Err(e) => Some(e),
    }
}

/// Compares `actual` with the golden file `name` (or writes it when updating); returns a
/// description of the mismatch.
fn check(name: &str, actual: &str) -> Option<String> {
    let path = golden(name);
    if updating() {
        std::fs::write(&path, actual).unwrap();
        return None;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (write it with GOLDEN_UPDATE=1)", path.display()));
    if expected == actual {
        return None;
    }
    let (e, a): (Vec<&str>, Vec<&str>) = (expected.lines().collect(), actual.lines().collect());
    let line = e
        .iter()
        .zip(&a)
        .position(|(x, y)| x != y)
        .unwrap_or(e.len().min(a.len()));
    Some(format!(
        "{name}: differs at line {}:\n  golden: {}\n  now:    {}",
        line + 1,
        e.get(line).unwrap_or(&"(end)"),
        a.get(line).unwrap_or(&"(end)")
    ))
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of the file and of its messages (topic, log and publish times, data), in order.
fn sha256(path: &Path) -> (String, String) {
    let bytes = std::fs::read(path).unwrap();
    let mut messages = Sha256::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let data = if m.channel.topic == "/parameters" {
            let mut v: Value = serde_json::from_slice(&m.data).unwrap();
            v.as_object_mut().unwrap().remove("spec");
            serde_json::to_vec(&v).unwrap()
        } else {
            m.data.to_vec()
        };
        messages.update(m.channel.topic.as_bytes());
        messages.update(m.log_time.to_le_bytes());
        messages.update(m.publish_time.to_le_bytes());
        messages.update((data.len() as u64).to_le_bytes());
        messages.update(&data);
    }
    (hex(&Sha256::digest(&bytes)), hex(&messages.finalize()))
}

/// summary.json without the fields that vary from run to run (wall clock) and without `logs`,
/// which [`log_bounds_hold`] checks: their sizes follow the bytes of the attached scenario file,
/// which the log digests already hold.
fn deterministic(mut s: Value) -> String {
    s.as_object_mut().unwrap().remove("logs");
    for v in s["variants"].as_array_mut().unwrap() {
        let o = v.as_object_mut().unwrap();
        o.remove("wall_time_s");
        o.remove("real_time_factor");
    }
    serde_json::to_string_pretty(&s).unwrap() + "\n"
}

/// Every log of a run is listed in `summary.json` with its size as written and the bound the
/// run checked the free space against before it started (`runner::space`); the bound holds.
/// The smallest and largest ratio of bound to size seen go into `ratios`.
fn log_bounds_hold(summary: &Value, dir: &Path, ratios: &mut (f64, f64)) -> Vec<String> {
    let logs = summary["logs"].as_array().expect("summary.json: logs");
    assert_eq!(logs.len(), summary["variants"].as_array().unwrap().len());
    let mut failures = Vec::new();
    for l in logs {
        let file = dir.join(l["file"].as_str().unwrap());
        let on_disk = std::fs::metadata(&file).unwrap().len();
        let (bytes, bound) = (
            l["bytes"].as_u64().unwrap(),
            l["bytes_bound"].as_u64().unwrap(),
        );
        if bytes != on_disk || bytes > bound {
            failures.push(format!(
                "{}: {bytes} bytes recorded, {on_disk} on disk, bound {bound}",
                file.display()
            ));
        }
        let r = bound as f64 / bytes as f64;
        *ratios = (ratios.0.min(r), ratios.1.max(r));
    }
    failures
}

#[test]
fn every_scenario_on_both_plants_writes_the_golden_summary_and_logs() {
    let mut failures = Vec::new();
    let mut ratios = (f64::INFINITY, 0.0_f64);
    for scenario in SCENARIOS {
        for plant in PLANTS {
            let out = scratch("golden", &format!("{scenario}-{plant}"));
            let o = run(&[scenario, "--plant", plant, "--out", out.to_str().unwrap()]);
            assert!(o.status.success(), "{scenario} on {plant}: {}", stderr(&o));
            let dir = out.join(scenario);
            let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
            let parsed: Value = serde_json::from_str(&text).unwrap();
            failures.extend(log_bounds_hold(&parsed, &dir, &mut ratios));
            let summary = deterministic(parsed);
            let name = format!("{scenario}.{plant}.summary.json");
            if let Some(tol) = tolerance() {
                failures.extend(check_within(&name, &summary, tol));
                let _ = std::fs::remove_dir_all(&out);
                continue;
            }
            failures.extend(check(&name, &summary));
            let mut logs: Vec<_> = std::fs::read_dir(&dir)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                .collect();
            logs.sort();
            assert!(!logs.is_empty(), "{scenario} on {plant} wrote no log");
            let hashes: String = logs
                .iter()
                .map(|p| {
                    let name = p.file_name().unwrap().to_string_lossy();
                    let (file, messages) = sha256(p);
                    format!("{file}  {name}\n{messages}  {name} (messages)\n")
                })
                .collect();
            failures.extend(check(&format!("{scenario}.{plant}.logs.sha256"), &hashes));
            let _ = std::fs::remove_dir_all(&out);
        }
    }
    println!(
        "log bound / size: {:.2} to {:.2} over every log of the golden runs",
        ratios.0, ratios.1
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn stability_tables_are_the_golden_ones() {
    let mut failures = Vec::new();
    for scenario in STABILITY {
        for (suffix, json) in [("txt", false), ("json", true)] {
            let mut args = vec!["stability", scenario];
            if json {
                args.push("--json");
            }
            let o = run(&args);
            assert!(o.status.success(), "stability {scenario}: {}", stderr(&o));
            if let Some(tol) = tolerance() {
                if json {
                    let name = format!("{scenario}.stability.json");
                    failures.extend(check_within(&name, &stdout(&o), tol));
                }
                continue;
            }
            failures.extend(check(
                &format!("{scenario}.stability.{suffix}"),
                &stdout(&o),
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn the_report_regenerates_identical_to_docs_report() {
    if tolerance().is_some() {
        return;
    }
    let out = scratch("golden", "report");
    let o = run(&["report", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "report: {}", stderr(&o));
    let committed = root().join("docs/report");
    let (now, then) = (files(&out), files(&committed));
    assert_eq!(now, then, "the report's files");
    for f in &now {
        assert!(
            std::fs::read(out.join(f)).unwrap() == std::fs::read(committed.join(f)).unwrap(),
            "{} differs from docs/report (regenerate it with `run-scenario report --out docs/report`)",
            f.display()
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
