//! Fuzzing of every parser a user feeds, on stable Rust: structured generation and byte/field
//! mutation (proptest strategies) of the shipped files — scenario files, the cell file, model
//! TOML, URDFs through `run-scenario model`, `--set` values, sweep files — run through the real
//! entry points (the functions the commands call). Each case must:
//!
//! * not panic and finish within [`CASE_TIME_LIMIT`] (a worker thread; a hang fails the test);
//! * when rejected, name the file and a field (`file: field: reason`, the CLI's exit 2);
//! * when accepted, run a 0.1 s simulation of its first variants (or evaluate the model) without
//!   a panic — a divergence or a refused state is an answer, not a crash.
//!
//! `FUZZ_CASES` cases per target (default 400: 10 000 over the 25 targets, a fixed seed, in every
//! `cargo test`); `FUZZ_SEED` another seed. The campaigns of the guide (docs/guide/bad-input.md):
//! `FUZZ_CASES=8000 cargo test --release --test fuzz -- --nocapture` (200 000 cases). What the campaigns found
//! is in `crates/*/tests` and below as regression tests.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use robot::ModelError;
use scenario::Scenario;

use common::{root, scratch};

/// Longest a case may take (parse + a 0.1 s simulation take milliseconds).
const CASE_TIME_LIMIT: Duration = Duration::from_secs(60);
/// The name of the threads that run the cases.
const CASE_THREAD: &str = "fuzz-case";

/// One edit of a file.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the leaf at this (wrapped) index with a value.
    Set(prop::sample::Index, toml::Value),
    /// Multiply the numeric leaf at this index.
    Scale(prop::sample::Index, f64),
    Remove(prop::sample::Index),
    /// Add a key next to the leaf at this index.
    Add(prop::sample::Index, String, toml::Value),
    /// Byte edits of the text.
    Flip(prop::sample::Index, u8),
    Delete(prop::sample::Index, usize),
    Insert(prop::sample::Index, String),
    /// Replace the k-th number in the text (works for XML too).
    Number(prop::sample::Index, String),
}

fn leaf_value() -> impl Strategy<Value = toml::Value> {
    use toml::Value::*;
    prop_oneof![
        prop::sample::select(vec![
            0i64,
            -1,
            1,
            2,
            3,
            7,
            1000,
            1 << 40,
            i64::MAX,
            i64::MIN
        ])
        .prop_map(Integer),
        any::<i64>().prop_map(Integer),
        prop::sample::select(vec![
            0.0,
            -0.0,
            -1.0,
            0.5,
            2.0,
            1e-12,
            1e-300,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            std::f64::consts::PI
        ])
        .prop_map(Float),
        any::<f64>().prop_map(Float),
        any::<bool>().prop_map(Boolean),
        prop::sample::select(vec![
            "",
            "rigid",
            "compliant",
            "none",
            "rapier",
            "reference",
            "joint",
            "operational",
            "kinematic",
            "master_slave",
            "exact",
            "difference",
            "cell.toml",
            "../../x.toml",
            "/dev/null",
            "ünï☃",
            "up",
            "down",
            "ee",
            "flange",
            "z",
            "-x",
        ])
        .prop_map(|s| String(s.to_string())),
        "[a-z_]{0,12}".prop_map(String),
    ]
}

fn value() -> impl Strategy<Value = toml::Value> {
    leaf_value().prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..7).prop_map(toml::Value::Array),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..3)
                .prop_map(|m| toml::Value::Table(m.into_iter().collect())),
        ]
    })
}

fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "0",
            "-1",
            "1e308",
            "-1e308",
            "1e-320",
            "nan",
            "inf",
            "-inf",
            "NaN",
            "1e",
            ".",
            "--1",
            "99999999999999999999999",
            "0x10",
            "1_000",
        ])
        .prop_map(str::to_string),
        any::<f64>().prop_map(|x| format!("{x:e}")),
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    let i = any::<prop::sample::Index>;
    prop_oneof![
        4 => (i(), value()).prop_map(|(i, v)| Edit::Set(i, v)),
        2 => (i(), prop::sample::select(vec![-1.0, 0.0, 1e-6, 0.5, 2.0, 10.0, 1e6, 1e12]))
            .prop_map(|(i, f)| Edit::Scale(i, f)),
        2 => i().prop_map(Edit::Remove),
        1 => (i(), "[a-z_]{1,10}", value()).prop_map(|(i, k, v)| Edit::Add(i, k, v)),
        1 => (i(), any::<u8>()).prop_map(|(i, b)| Edit::Flip(i, b)),
        1 => (i(), 1..40usize).prop_map(|(i, n)| Edit::Delete(i, n)),
        1 => (i(), prop::sample::select(vec!["[", "]", "\"", "=", "\n[[variants]]\n", "#", "\0", "<", "/>", "\u{feff}"]))
            .prop_map(|(i, s)| Edit::Insert(i, s.to_string())),
        2 => (i(), number_text()).prop_map(|(i, s)| Edit::Number(i, s)),
    ]
}

/// A path to a leaf of a TOML document.
#[derive(Debug, Clone)]
enum Seg {
    Key(String),
    At(usize),
}

fn leaves(v: &toml::Value, at: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                at.push(Seg::Key(k.clone()));
                leaves(x, at, out);
                at.pop();
            }
        }
        toml::Value::Array(a) if !a.is_empty() => {
            for (k, x) in a.iter().enumerate() {
                at.push(Seg::At(k));
                leaves(x, at, out);
                at.pop();
            }
        }
        _ => out.push(at.clone()),
    }
}

fn get_mut<'a>(v: &'a mut toml::Value, path: &[Seg]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(v, |v, s| match (s, v) {
        (Seg::Key(k), toml::Value::Table(t)) => t.get_mut(k),
        (Seg::At(i), toml::Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// `text` with the edits applied: structured ones on the parsed document (when it parses),
/// byte ones on the text.
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut text = text.to_string();
    for e in edits {
        let structured = matches!(
            e,
            Edit::Set(..) | Edit::Scale(..) | Edit::Remove(..) | Edit::Add(..)
        );
        if structured {
            let Ok(doc) = toml::from_str::<toml::Table>(&text) else {
                continue;
            };
            let mut doc = toml::Value::Table(doc);
            let mut all = Vec::new();
            leaves(&doc, &mut Vec::new(), &mut all);
            if all.is_empty() {
                continue;
            }
            let pick = |i: &prop::sample::Index| all[i.index(all.len())].clone();
            match e {
                Edit::Set(i, v) => {
                    if let Some(x) = get_mut(&mut doc, &pick(i)) {
                        *x = v.clone();
                    }
                }
                Edit::Scale(i, f) => match get_mut(&mut doc, &pick(i)) {
                    Some(toml::Value::Float(x)) => *x *= f,
                    Some(toml::Value::Integer(x)) => *x = (*x as f64 * f) as i64,
                    _ => {}
                },
                Edit::Remove(i) | Edit::Add(i, ..) => {
                    let path = pick(i);
                    let (last, parent) = path.split_last().expect("a leaf has a path");
                    match (get_mut(&mut doc, parent), last, e) {
                        (Some(toml::Value::Table(t)), Seg::Key(k), Edit::Remove(_)) => {
                            t.remove(k);
                        }
                        (Some(toml::Value::Array(a)), Seg::At(k), Edit::Remove(_)) => {
                            a.remove(*k);
                        }
                        (Some(toml::Value::Table(t)), _, Edit::Add(_, k, v)) => {
                            t.insert(k.clone(), v.clone());
                        }
                        _ => {}
                    }
                }
                _ => unreachable!("structured edits only"),
            }
            text = toml::to_string(&doc).unwrap_or(text);
        } else {
            let n = text.len().max(1);
            let mut bytes = text.into_bytes();
            match e {
                Edit::Flip(i, b) => {
                    if !bytes.is_empty() {
                        let k = i.index(n);
                        bytes[k] = *b;
                    }
                }
                Edit::Delete(i, len) => {
                    let k = i.index(n).min(bytes.len());
                    let end = (k + len).min(bytes.len());
                    bytes.drain(k..end);
                }
                Edit::Insert(i, s) => {
                    let k = i.index(n + 1).min(bytes.len());
                    bytes.splice(k..k, s.bytes());
                }
                Edit::Number(i, s) => {
                    let t = String::from_utf8_lossy(&bytes).into_owned();
                    let spans = number_spans(&t);
                    if !spans.is_empty() {
                        let (a, b) = spans[i.index(spans.len())];
                        bytes = format!("{}{s}{}", &t[..a], &t[b..]).into_bytes();
                    }
                }
                _ => unreachable!("byte edits only"),
            }
            text = String::from_utf8_lossy(&bytes).into_owned();
        }
    }
    text
}

/// Byte ranges of the numbers in `t` (digits with a sign, point and exponent).
fn number_spans(t: &str) -> Vec<(usize, usize)> {
    let b = t.as_bytes();
    let mut out = Vec::new();
    let mut k = 0;
    while k < b.len() {
        if b[k].is_ascii_digit() && (k == 0 || !b[k - 1].is_ascii_alphanumeric()) {
            let mut s = k;
            if s > 0 && b[s - 1] == b'-' {
                s -= 1;
            }
            let mut e = k;
            while e < b.len()
                && (b[e].is_ascii_digit() || matches!(b[e], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                e += 1;
            }
            out.push((s, e));
            k = e;
        } else {
            k += 1;
        }
    }
    out
}

/// What a case did.
#[derive(Debug, Default, Clone, Copy)]
struct Tally {
    rejected: u64,
    accepted: u64,
    simulated: u64,
    sim_refused: u64,
}

/// A rejection must name the file and a field.
fn named(e: &ModelError, files: &[&Path]) -> Result<(), String> {
    if !files.iter().any(|f| e.file == *f) {
        return Err(format!(
            "error names {} instead of {files:?}: {e}",
            e.file.display()
        ));
    }
    if e.field.trim().is_empty() || e.reason.trim().is_empty() {
        return Err(format!("error without a field or reason: {e:?}"));
    }
    Ok(())
}

/// Runs the first two variants of an accepted scenario for 0.1 s.
fn simulate(s: &Scenario, file: &Path, t: &mut Tally) -> Result<(), String> {
    for spec in s.runs.iter().take(2) {
        let mut spec = spec.clone();
        spec.duration = 0.1;
        spec.steady_state_window = 0.05;
        match scenario::run::run(&spec, file, &root().join("models"), &mut |_| {}) {
            Ok(_) => t.simulated += 1,
            Err(scenario::run::RunError::Input(e)) => {
                named(
                    &e,
                    &[
                        file,
                        &file.with_file_name("cell.toml"),
                        &file.with_file_name("panda-cell.toml"),
                        &file.with_file_name("mixed-cell.toml"),
                    ],
                )?;
                t.sim_refused += 1;
            }
            Err(_) => t.sim_refused += 1,
        }
    }
    Ok(())
}

/// The targets: each a shipped file and the entry point that reads it.
#[derive(Debug, Clone, Copy)]
enum Target {
    Scenario(&'static str),
    Cell,
    ModelToml(&'static str),
    Urdf(&'static str),
    /// An arm file (`models/<name>/arm.toml`), its URDF beside it.
    ArmFile(&'static str),
    Set,
    Sweep(&'static str),
}

const TARGETS: [Target; 25] = [
    Target::Scenario("compress-5mm"),
    Target::Scenario("abs-move"),
    Target::Scenario("alpha0-drift"),
    Target::Scenario("clik-singular"),
    Target::Scenario("clik-redundant"),
    Target::Scenario("compress-5mm-beam"),
    Target::Scenario("beam-modes"),
    Target::Scenario("track-circle"),
    Target::Scenario("abs-move-fast"),
    Target::Scenario("squeeze-while-moving"),
    Target::Cell,
    Target::ModelToml("smart3s_6ax"),
    Target::ModelToml("smart3s_7ax"),
    Target::Urdf("smart3s_6ax"),
    Target::Urdf("smart3s_7ax"),
    Target::ArmFile("panda"),
    Target::Scenario("panda-squeeze"),
    Target::ArmFile("ur5"),
    Target::Scenario("mixed-squeeze"),
    Target::Scenario("panda-whole-squeeze"),
    Target::Set,
    Target::Sweep("alpha-kf"),
    Target::Sweep("stiffness-stability"),
    Target::Sweep("gravity-error"),
    Target::Sweep("tracking-speed"),
];

fn source(t: Target) -> PathBuf {
    let r = root();
    match t {
        Target::Scenario(n) => r.join(format!("scenarios/{n}.toml")),
        Target::Cell => r.join("scenarios/cell.toml"),
        Target::ModelToml(n) => r.join(format!("models/{n}.toml")),
        Target::Urdf(n) => r.join(format!("models/{n}.urdf")),
        Target::ArmFile(n) => r.join(format!("models/{n}/arm.toml")),
        Target::Set => r.join("scenarios/compress-5mm.toml"),
        Target::Sweep(n) => r.join(format!("sweeps/{n}.toml")),
    }
}

/// One case of `target` with the mutated `text` (or, for `Set`, the override `set`), in `dir`.
fn case(target: Target, text: &str, set: &str, dir: &Path, t: &mut Tally) -> Result<(), String> {
    let models = root().join("models");
    std::fs::create_dir_all(dir).unwrap();
    let cell = dir.join("cell.toml");
    let scen = dir.join("case.toml");
    match target {
        Target::Scenario(_) | Target::Set => {
            std::fs::copy(root().join("scenarios/cell.toml"), &cell).unwrap();
            // The cells of URDF arms and the layouts they name (`../foxglove/…`, relative to them).
            for c in ["panda-cell.toml", "mixed-cell.toml"] {
                std::fs::copy(root().join("scenarios").join(c), dir.join(c)).unwrap();
            }
            let layouts = dir.parent().unwrap().join("foxglove");
            std::fs::create_dir_all(&layouts).unwrap();
            for l in ["panda-layout.json", "mixed-layout.json"] {
                std::fs::copy(root().join("foxglove").join(l), layouts.join(l)).unwrap();
            }
            std::fs::write(&scen, text).unwrap();
            let sets: Vec<String> = if matches!(target, Target::Set) {
                vec![set.to_string()]
            } else {
                vec![]
            };
            match Scenario::from_file(&scen, &sets) {
                Err(e) => {
                    named(
                        &e,
                        &[
                            &scen,
                            &cell,
                            &dir.join("panda-cell.toml"),
                            &dir.join("mixed-cell.toml"),
                        ],
                    )?;
                    t.rejected += 1;
                }
                Ok(s) => {
                    t.accepted += 1;
                    simulate(&s, &scen, t)?;
                }
            }
        }
        Target::Cell => {
            std::fs::write(&cell, text).unwrap();
            std::fs::copy(root().join("scenarios/compress-5mm.toml"), &scen).unwrap();
            match scenario::Cell::from_file(&cell, &models) {
                Err(e) => {
                    named(&e, &[&cell])?;
                    t.rejected += 1;
                }
                Ok(_) => {
                    t.accepted += 1;
                    let s = Scenario::from_file(&scen, &[]).map_err(|e| e.to_string())?;
                    simulate(&s, &scen, t)?;
                }
            }
        }
        Target::ModelToml(_) => {
            let file = dir.join("model.toml");
            match robot::spec::RobotSpec::from_toml_str(text, &file) {
                Err(e) => {
                    named(&e, &[&file])?;
                    t.rejected += 1;
                }
                Ok(spec) => {
                    // Counted as accepted (or not) with its generated URDF.
                    let urdf = robot::generate_urdf(&spec);
                    let path = dir.join("model.urdf");
                    std::fs::write(&path, urdf).unwrap();
                    evaluate_urdf(&path, t)?;
                }
            }
        }
        Target::Urdf(_) => {
            let path = dir.join("model.urdf");
            std::fs::write(&path, text).unwrap();
            evaluate_urdf(&path, t)?;
        }
        Target::ArmFile(n) => {
            let file = dir.join("arm.toml");
            std::fs::write(&file, text).unwrap();
            std::fs::copy(
                root().join(format!("models/{n}/{n}.urdf")),
                dir.join(format!("{n}.urdf")),
            )
            .unwrap();
            evaluate_urdf(&file, t)?;
        }
        Target::Sweep(_) => {
            let file = dir.join("sweep.toml");
            // Name the shipped scenario by path, relative to the sweep file.
            std::fs::copy(root().join("scenarios/cell.toml"), &cell).unwrap();
            for n in ["compress-5mm", "alpha0-drift", "abs-move-fast"] {
                std::fs::copy(
                    root().join(format!("scenarios/{n}.toml")),
                    dir.join(format!("{n}.toml")),
                )
                .unwrap();
            }
            let text = text
                .replace("\"compress-5mm\"", "\"compress-5mm.toml\"")
                .replace("\"alpha0-drift\"", "\"alpha0-drift.toml\"")
                .replace("\"abs-move-fast\"", "\"abs-move-fast.toml\"");
            std::fs::write(&file, &text).unwrap();
            match runner::sweep::check(&file) {
                Err(e) => {
                    let m = e.to_string();
                    if e.exit_code() != 2
                        || !m.contains(&*file.to_string_lossy())
                            && !m.contains(&*dir.to_string_lossy())
                    {
                        return Err(format!("sweep rejection without its file or exit 2: {m}"));
                    }
                    t.rejected += 1;
                }
                Ok(c) => {
                    t.accepted += 1;
                    if let Some(spec) = c.specs.first() {
                        let s = Scenario {
                            name: c.scenario_name.clone(),
                            description: String::new(),
                            file: c.scenario.clone(),
                            runs: vec![spec.clone()],
                        };
                        simulate(&s, &c.scenario, t)?;
                    }
                }
            }
        }
    }
    Ok(())
}

/// `run-scenario model <urdf or arm file>` at the zero configuration and at the joints'
/// limits (its frame `ee`, or the arm file's tip).
fn evaluate_urdf(path: &Path, t: &mut Tally) -> Result<(), String> {
    let arm_file = path.extension().is_some_and(|x| x == "toml");
    let model = match robot::Model::load(path).map(|l| l.model) {
        Err(e) => {
            // An arm file's URDF is beside it: a rejection names one of the two.
            let urdf = robot::ArmFile::read(path).map(|a| a.urdf);
            let mut files = vec![path];
            if let Ok(u) = &urdf {
                files.push(u);
            }
            named(&e, &files)?;
            t.rejected += 1;
            return Ok(());
        }
        Ok(m) => m,
    };
    t.accepted += 1;
    let n = model.dof();
    for q in [
        vec![0.0; n],
        model.joints.iter().map(|j| j.limits.lower).collect(),
        model.joints.iter().map(|j| j.limits.upper).collect(),
    ] {
        if q.iter().any(|x| !x.is_finite()) {
            continue;
        }
        let args = testbed::commands::model::Args {
            robot: path.display().to_string(),
            q,
            frame: (!arm_file).then(|| "ee".into()),
            json: true,
        };
        match testbed::commands::model::report(&args) {
            Ok(_) => t.simulated += 1,
            Err(e) if e.exit_code() == 2 => t.sim_refused += 1,
            Err(e) => return Err(format!("model: exit {}: {e}", e.exit_code())),
        }
    }
    Ok(())
}

/// A `--set key=value` for compress-5mm: a key of the file (or a made-up one) and a value
/// (a TOML value, or raw text).
fn set_override() -> impl Strategy<Value = (prop::sample::Index, String, Option<String>)> {
    (
        any::<prop::sample::Index>(),
        prop_oneof![
            value().prop_map(|v| toml::Value::Array(vec![v]).to_string()),
            "[ -~]{0,16}",
        ],
        prop::option::of("[a-z_.]{1,24}"),
    )
}

fn overrides_of(
    text: &str,
    (i, value, key): &(prop::sample::Index, String, Option<String>),
) -> String {
    let doc: toml::Value = toml::Value::Table(toml::from_str(text).unwrap());
    let mut all = Vec::new();
    leaves(&doc, &mut Vec::new(), &mut all);
    let key = key.clone().unwrap_or_else(|| {
        all[i.index(all.len())]
            .iter()
            .filter_map(|s| match s {
                Seg::Key(k) if k != "variants" => Some(k.clone()),
                _ => None,
            })
            .collect::<Vec<_>>()
            .join(".")
    });
    // A one-element array printed `[v]`: strip the brackets for the value itself.
    let v = value
        .strip_prefix('[')
        .and_then(|v| v.strip_suffix(']'))
        .unwrap_or(value)
        .trim();
    format!("{key}={v}")
}

/// Runs `cases` cases of every target; returns the tallies and the failures found.
fn campaign(cases: u32, seed: u64) -> (Vec<(Target, Tally)>, Vec<String>) {
    // The cases' panics are findings, reported below; any other thread's still print.
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() != Some(CASE_THREAD) {
            default(info);
        }
    }));
    let base = scratch("fuzz", &format!("seed{seed}"));
    let mut failures = Vec::new();
    let mut tallies = Vec::new();
    for (ti, target) in TARGETS.iter().enumerate() {
        let text = std::fs::read_to_string(source(*target)).unwrap();
        let mut seed_bytes = [0u8; 32];
        seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
        seed_bytes[8] = ti as u8;
        let mut runner = TestRunner::new_with_rng(
            Config::default(),
            TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
        );
        let edits = prop::collection::vec(edit(), 1..4);
        let sets = set_override();
        let mut tally = Tally::default();
        for k in 0..cases {
            let (mutated, set) = if matches!(target, Target::Set) {
                let s = sets.new_tree(&mut runner).unwrap().current();
                (text.clone(), overrides_of(&text, &s))
            } else {
                let e = edits.new_tree(&mut runner).unwrap().current();
                (mutate(&text, &e), String::new())
            };
            let dir = base.join(format!("{ti}-{k}"));
            let (tx, rx) = mpsc::channel();
            let (m, s, d, tg) = (mutated.clone(), set.clone(), dir.clone(), *target);
            let mut local = tally;
            std::thread::Builder::new()
                .name(CASE_THREAD.into())
                .spawn(move || {
                    let started = Instant::now();
                    let r = catch_unwind(AssertUnwindSafe(|| case(tg, &m, &s, &d, &mut local)));
                    let _ = tx.send((r, local, started.elapsed()));
                })
                .expect("a thread");
            let failure = match rx.recv_timeout(CASE_TIME_LIMIT) {
                Ok((Ok(Ok(())), t, _)) => {
                    tally = t;
                    None
                }
                Ok((Ok(Err(why)), _, _)) => Some(why),
                Ok((Err(panic), _, _)) => Some(format!(
                    "panic: {}",
                    panic
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default()
                )),
                Err(_) => Some(format!("no answer within {CASE_TIME_LIMIT:?}")),
            };
            if let Some(why) = failure {
                let keep = base.join(format!("finding-{ti}-{k}.txt"));
                std::fs::write(&keep, format!("{target:?}\nset: {set}\n---\n{mutated}")).unwrap();
                failures.push(format!(
                    "{target:?} case {k}: {why} (input: {})",
                    keep.display()
                ));
            } else {
                let _ = std::fs::remove_dir_all(&dir);
            }
        }
        tallies.push((*target, tally));
    }
    if !failures.is_empty() {
        // The findings' inputs stay for a look.
        let _ = base.keep();
    }
    (tallies, failures)
}

#[test]
fn fuzzed_inputs_are_answered_never_crash() {
    let cases: u32 = std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let seed: u64 = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1997);
    let started = Instant::now();
    let (tallies, failures) = campaign(cases, seed);
    let mut total = Tally::default();
    for (target, t) in &tallies {
        println!(
            "{:<32} rejected {:>6}  accepted {:>6}  simulated/evaluated {:>6}  refused at run {:>6}",
            format!("{target:?}"),
            t.rejected,
            t.accepted,
            t.simulated,
            t.sim_refused
        );
        total.rejected += t.rejected;
        total.accepted += t.accepted;
        total.simulated += t.simulated;
        total.sim_refused += t.sim_refused;
    }
    println!(
        "{} cases (seed {seed}) in {:.1} s: {} rejected, {} accepted, {} simulations or model evaluations, {} refused at run; {} findings",
        cases as usize * TARGETS.len(),
        started.elapsed().as_secs_f64(),
        total.rejected,
        total.accepted,
        total.simulated,
        total.sim_refused,
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} findings:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // The mutations reach both sides: some inputs are accepted and run, most are rejected.
    assert!(total.rejected > 0 && total.simulated > 0);
}

/// What the campaigns found, each now refused with exit 2 naming the field (they ran for hours,
/// or named the missing file without the field that named it).
#[test]
fn regressions_found_by_the_campaigns() {
    let cases = [
        // A step that "divides" 2 ms only because the quotient is infinite or huge: a hang.
        ("compress-5mm", "plant.dt=8.68937685216005e-310", "plant.dt"),
        ("compress-5mm", "plant.dt=1e-300", "plant.dt"),
        ("compress-5mm", "plant.dt=1e-9", "plant.dt"),
        // A million Rapier substeps per step: a hang.
        ("compress-5mm", "plant.substeps=1000000", "plant.substeps"),
        (
            "compress-5mm",
            "plant.substeps=1000000000000",
            "plant.substeps",
        ),
        // A cell file that does not exist: the scenario's `cell` is the field at fault.
        ("compress-5mm", "cell=\"joint\"", ".cell"),
        ("compress-5mm", "cell=\"cel\u{feff}l.toml\"", ".cell"),
        // A beam of 1 000 segments: its dense set-up took longer than the case's minute.
        ("beam-modes", "object.segments=1_000", "object.segments"),
    ];
    for (scenario, set, field) in cases {
        let e = Scenario::from_file(
            &root().join(format!("scenarios/{scenario}.toml")),
            &[set.to_string()],
        )
        .expect_err(set);
        assert!(e.field.contains(field), "{set}: {e}");
        let variant = Scenario::from_file(&root().join(format!("scenarios/{scenario}.toml")), &[])
            .unwrap()
            .runs[0]
            .name
            .clone();
        let o = common::run(&[scenario, "--variant", &variant, "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        assert!(
            common::stderr(&o).contains(&format!("{scenario}.toml")),
            "{set}: {}",
            common::stderr(&o)
        );
    }
}

#[test]
fn a_cell_naming_a_missing_model_names_its_field() {
    let dir = scratch("fuzz", "cell-model");
    let text = std::fs::read_to_string(root().join("scenarios/cell.toml")).unwrap();
    let bad = text.replacen("model = \"smart3s_6ax\"", "model = \"smart3s_6ax<\"", 1);
    assert_ne!(bad, text);
    let cell = dir.join("cell.toml");
    std::fs::write(&cell, bad).unwrap();
    let e = scenario::Cell::from_file(&cell, &root().join("models")).expect_err("a missing model");
    assert_eq!(e.file, cell);
    assert!(
        e.field.ends_with(".model") && e.reason.contains("smart3s_6ax<"),
        "{e}"
    );
}

#[test]
fn a_sweep_naming_a_missing_scenario_names_its_field() {
    let dir = scratch("fuzz", "sweep-scenario");
    let text = std::fs::read_to_string(root().join("sweeps/alpha-kf.toml")).unwrap();
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        text.replace("\"compress-5mm\"", "\"compress-/>5mm\""),
    )
    .unwrap();
    let e = runner::sweep::check(&file)
        .err()
        .expect("a missing scenario");
    assert_eq!(e.exit_code(), 2);
    let m = e.to_string();
    assert!(
        m.starts_with(&format!("{}: scenario: ", file.display())),
        "{m}"
    );
}
