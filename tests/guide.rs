//! The user guide (`docs/`) stays true to the code:
//!
//! - its field reference (`docs/guide/scenario-files.md`) lists every field a variant holds once
//!   read, no other, with the defaults the code fills in;
//! - every `sh` code block of the guide and the README runs as written, from the repository
//!   root with `run-scenario` (this build's) on the `PATH`, each to exit 0 (the Python blocks run in
//!   `crates/python/tests/test_guide.py`).

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{root, scratch};
use serde_json::Value;

const FIELDS: &str = "docs/guide/scenario-files.md";

/// Every leaf of `v` by its dotted path (`plant.runaway.internal_force`; an array of tables as
/// `phases[].duration`) with its value, into `out`.
fn leaves(v: &Value, at: &str, out: &mut BTreeMap<String, Value>) {
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| leaves(x, &join(k), out)),
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_object) => {
            a.iter().for_each(|x| leaves(x, &format!("{at}[]"), out))
        }
        _ => {
            out.entry(at.to_string()).or_insert_with(|| v.clone());
        }
    }
}

/// The keys of a guide table: the backticked names in the first column of its rows, from the
/// heading `from` up to the next `## ` heading; each with its row's default column.
fn table_keys(text: &str, from: &str) -> BTreeMap<String, String> {
    let start = text
        .find(from)
        .unwrap_or_else(|| panic!("{FIELDS}: no `{from}`"));
    let section = &text[start..];
    let end = section[from.len()..]
        .find("\n## ")
        .map_or(section.len(), |e| e + from.len());
    let mut keys = BTreeMap::new();
    for line in section[..end].lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        for key in cells[1].split(", ") {
            keys.insert(key.trim_matches('`').to_string(), cells[2].to_string());
        }
    }
    keys
}

/// The fields every variant of every shipped scenario holds once read (defaults filled in).
fn shipped_fields() -> BTreeMap<String, Value> {
    let mut fields = BTreeMap::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        // Cell files (`cell.toml`, `panda-cell.toml`) are the other table.
        .filter(|p| {
            p.extension().is_some_and(|x| x == "toml")
                && !p
                    .file_stem()
                    .is_some_and(|s| s.to_string_lossy().ends_with("cell"))
        })
        .collect();
    files.sort();
    for file in files {
        let scenario = scenario::Scenario::from_file(&file, &[]).unwrap();
        for run in &scenario.runs {
            leaves(&serde_json::to_value(run).unwrap(), "", &mut fields);
        }
    }
    fields
}

/// Variants that leave every optional field out, one per kind of object, law, profile and
/// task: what the code fills in is each field's default.
const MINIMAL: &str = r#"
name = "minimal"
description = "the defaults"
cell = "CELL"
duration = 1.0
plant = { kind = "reference", dt = 0.001 }
object = { kind = "none" }
controller = { kind = "joint", alpha = 1.0, force_loop = true }
phases = [{ duration = 1.0 }]

[[variants]]
name = "rigid"
object = { kind = "rigid" }

[[variants]]
name = "beam"
object = { kind = "beam" }

[[variants]]
name = "periodic"
phases = [{ duration = 1.0, profile = { kind = "periodic", period = 1.0 } }]

[[variants]]
name = "whole"
arms = "whole"
phases = []
object = { kind = "rigid" }
spatial = { phases = [{ duration = 1.0 }] }

[[variants]]
name = "contact"
arms = "whole"
phases = []
object = { kind = "contact", shape = { kind = "cylinder", diameter = 0.08 }, mass = 1.0, friction = 0.5 }
controller = { kind = "operational", alpha = 1.0, force_loop = true, set_point = { kind = "friction_cones", margin = 0.2 } }
spatial = { phases = [{ duration = 1.0 }] }

[[variants]]
name = "kinematic"
controller = { kind = "kinematic" }
phases = []
[variants.spatial]
phases = [{ duration = 1.0 }]
start = { q = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]], pose = { p_a = [1.0, 0.0, 0.0], p_r = [0.0, 0.1, 0.0] } }

[[variants]]
name = "tracking"
controller = { kind = "joint_tracking", alpha = 1.0, force_loop = false }

[[variants]]
name = "master-slave"
controller = { kind = "master_slave" }
"#;

/// Each field's default: its value in the first minimal variant that has it, or, where the
/// variant leaves it unset (`null`), the value the resolved controller runs with (the joint
/// law with its force loop first: without it `k_f` resolves to 0).
fn defaults() -> BTreeMap<String, Value> {
    let dir = scratch("guide", "minimal");
    let file = dir.join("minimal.toml");
    let cell = root().join("scenarios/cell.toml");
    std::fs::write(&file, MINIMAL.replace("CELL", cell.to_str().unwrap())).unwrap();
    let scenario = scenario::Scenario::from_file(&file, &[]).unwrap();
    let mut found = BTreeMap::new();
    for run in &scenario.runs {
        let mut here = BTreeMap::new();
        leaves(&serde_json::to_value(run).unwrap(), "", &mut here);
        let resolved = serde_json::to_value(run.controller(2)).unwrap();
        // The tracking laws resolve ω and ζ into `K_p = ω² I`, `K_d = 2ζω I`.
        let omega = resolved["k_p"][0][0].as_f64().map(f64::sqrt);
        let derived = |field: &str| match (field, omega) {
            ("bandwidth", Some(w)) => Value::from(w),
            ("damping_ratio", Some(w)) => {
                Value::from(resolved["k_d"][0].as_f64().unwrap() / (2.0 * w))
            }
            _ => Value::Null,
        };
        for (k, v) in here {
            let v = match (&v, k.strip_prefix("controller.")) {
                (Value::Null, Some(field)) => resolved
                    .get(field)
                    .cloned()
                    .unwrap_or_else(|| derived(field)),
                _ => v,
            };
            if !v.is_null() {
                found.entry(k).or_insert(v);
            }
        }
    }
    found
}

/// A default as the guide writes it: the backticked TOML value at the start of its cell.
fn written_default(cell: &str) -> Option<Value> {
    let literal = cell.strip_prefix('`')?.split('`').next()?;
    let v: toml::Value = toml::from_str::<toml::Table>(&format!("v = {literal}"))
        .ok()?
        .remove("v")?;
    serde_json::to_value(v).ok()
}

/// Numbers compared as numbers (`1` and `1.0`), everything else as JSON.
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same(a, b))
        }
        _ => a == b,
    }
}

#[test]
fn the_field_reference_lists_every_field_with_the_code_s_default() {
    let text = std::fs::read_to_string(root().join(FIELDS)).unwrap();
    let mut guide = BTreeMap::new();
    for heading in [
        "## The run",
        "## `[plant]`",
        "## `[object]`",
        "## `[controller]`",
        "## The planar task",
        "## The spatial task",
        "## `[sensor]`",
    ] {
        guide.extend(table_keys(&text, heading));
    }
    let code = shipped_fields();
    // The guide lists the leaves; a table the code holds as `null` (an optional table left
    // out: `spatial`, `spatial.start`, `object.pieces`) or as an empty list is described by its
    // fields.
    let code_keys: BTreeSet<&String> = code
        .iter()
        .filter(|(k, v)| {
            !(v.is_null() || *v == &Value::Array(vec![]))
                || !guide
                    .keys()
                    .any(|g| g.starts_with(&format!("{k}.")) || g.starts_with(&format!("{k}[]")))
        })
        .map(|(k, _)| k)
        .collect();
    let missing: Vec<_> = code_keys
        .iter()
        .filter(|k| !guide.contains_key(**k))
        .collect();
    assert!(
        missing.is_empty(),
        "{FIELDS}: fields not listed: {missing:?}"
    );
    let minimal = defaults();
    let unknown: Vec<_> = guide
        .keys()
        .filter(|k| !code.contains_key(*k) && !minimal.contains_key(*k))
        .filter(|k| !k.starts_with("phases[].profile.f"))
        .collect();
    assert!(unknown.is_empty(), "{FIELDS}: no such field: {unknown:?}");
    let mut checked = 0;
    let mut wrong = Vec::new();
    for (key, cell) in &guide {
        let Some(written) = written_default(cell) else {
            continue;
        };
        match minimal.get(key) {
            Some(v) if same(v, &written) => checked += 1,
            v => wrong.push(format!("{key}: the guide says {written}, the code {v:?}")),
        }
    }
    assert!(wrong.is_empty(), "{FIELDS}:\n{}", wrong.join("\n"));
    // Most rows give a literal default (the others are "required" or worked out per cell).
    assert!(checked >= 40, "only {checked} defaults checked");
}

/// The cell file's table lists exactly the keys of the shipped cell files.
#[test]
fn the_cell_reference_lists_every_key_of_the_cell_files() {
    let text = std::fs::read_to_string(root().join(FIELDS)).unwrap();
    let guide: BTreeSet<String> = table_keys(&text, "## The cell file").into_keys().collect();
    let mut keys = BTreeMap::new();
    for file in [
        "scenarios/cell.toml",
        "scenarios/panda-cell.toml",
        "scenarios/mixed-cell.toml",
        "scenarios/three-arm-cell.toml",
        "scenarios/four-arm-cell.toml",
    ] {
        let cell: toml::Value =
            toml::from_str(&std::fs::read_to_string(root().join(file)).unwrap()).unwrap();
        leaves(&serde_json::to_value(cell).unwrap(), "", &mut keys);
    }
    let keys: BTreeSet<String> = keys
        .into_keys()
        .map(|k| {
            if k.starts_with("planar.braked.") {
                "planar.braked.<arm>.<joint>".to_string()
            } else if k.starts_with("arms[].q0.") {
                // A q0 table: one key per joint of the model.
                "arms[].q0".to_string()
            } else {
                k
            }
        })
        .collect();
    assert_eq!(guide, keys, "{FIELDS}: the cell file's keys");
}

/// The fenced blocks of `text` whose info string is `lang` (exactly), with the line each starts on.
fn blocks(text: &str, lang: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (n, line) in text.lines().enumerate() {
        match (&mut current, line.strip_prefix("```")) {
            (None, Some(info)) if info.trim() == lang => current = Some((n + 1, String::new())),
            (Some(_), Some("")) => out.extend(current.take()),
            (Some((_, body)), _) => {
                body.push_str(line);
                body.push('\n');
            }
            _ => {}
        }
    }
    out
}

/// The guide's chapters and the README.
fn documents() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut out = vec![root().join("README.md")];
    walk(&root().join("docs"), &mut out);
    out.sort();
    out
}

#[test]
fn every_shell_block_of_the_guide_runs_as_written() {
    let bin = Path::new(env!("CARGO_BIN_EXE_run-scenario"))
        .parent()
        .unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    let mut failures = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        for (line, body) in blocks(&text, "sh") {
            // From the repository root, as a user types them: outputs go to `out/` (ignored by
            // git), as the guide says.
            let o = Command::new("bash")
                .arg("-euo")
                .arg("pipefail")
                .arg("-c")
                .arg(&body)
                .current_dir(root())
                .env("PATH", &path)
                .output()
                .unwrap();
            ran += 1;
            if !o.status.success() {
                failures.push(format!(
                    "{}:{line}: {}\n{}",
                    doc.strip_prefix(root()).unwrap().display(),
                    o.status,
                    String::from_utf8_lossy(&o.stderr)
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(ran >= 5, "only {ran} shell blocks found");
}

/// The README is outside the book (the link check of `mdbook build docs` does not see it):
/// every relative link and picture of it names a file of the repository.
#[test]
fn every_relative_link_of_the_readme_names_a_file() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let mut checked = 0;
    for (i, _) in text.match_indices("](") {
        let target = text[i + 2..].split(')').next().unwrap();
        if target.contains("://") || target.starts_with('#') {
            continue;
        }
        let file = target.split('#').next().unwrap();
        assert!(
            root().join(file).is_file(),
            "README.md: `{target}` is not a file"
        );
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} links");
}
