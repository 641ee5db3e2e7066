//! The rules of `docs/architecture.md`, checked on the sources: what each crate may depend on,
//! and no import circle between the modules of any crate (a module's `crate::m` references, in
//! code, not comments, define its edges; a folder module counts as one).

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use common::root;

/// The workspace crates a crate's `[dependencies]` name (dev-dependencies excluded).
fn dependencies(krate: &str) -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join(format!("crates/{krate}/Cargo.toml"))).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    table
        .get("dependencies")
        .and_then(|d| d.as_table())
        .map(|d| d.keys().cloned().collect())
        .unwrap_or_default()
}

#[test]
fn each_crate_depends_only_on_the_rooms_below_it() {
    let forbidden: [(&str, &[&str]); 7] = [
        (
            "robot",
            &[
                "cooperative",
                "cell",
                "control",
                "sim",
                "scenario",
                "logbook",
                "ports",
            ],
        ),
        (
            "cooperative",
            &["cell", "control", "sim", "scenario", "logbook"],
        ),
        ("cell", &["control", "sim", "scenario", "logbook"]),
        (
            "beam",
            &["cell", "control", "sim", "scenario", "logbook", "ports"],
        ),
        ("ports", &["robot", "control", "sim", "scenario"]),
        (
            "control",
            &["sim", "scenario", "logbook", "rapier3d-f64", "report"],
        ),
        ("sim", &["control", "scenario", "logbook", "report"]),
    ];
    for (krate, not) in forbidden {
        let deps = dependencies(krate);
        for n in not {
            assert!(
                !deps.contains(*n),
                "{krate} must not depend on {n} ({deps:?})"
            );
        }
    }
    // The runner is the library both fronts call: neither the figures nor a front below it.
    for n in ["report", "testbed", "coop-testbed-python"] {
        assert!(
            !dependencies("runner").contains(n),
            "runner must not depend on {n}"
        );
    }
    // The controllers meet the plant only through the ports.
    assert!(dependencies("control").contains("ports"));
    assert!(dependencies("sim").contains("ports"));
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `crate::m` references of a crate's modules (top-level modules; `lib.rs` excluded).
fn module_edges(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let entry = edges.entry(top.clone()).or_default();
        for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for (at, _) in line.match_indices("crate::") {
                let name: String = line[at + 7..]
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || *c == '_' || c.is_ascii_digit())
                    .collect();
                if !name.is_empty() && name != top {
                    entry.insert(name);
                }
            }
        }
    }
    let names: BTreeSet<String> = edges.keys().cloned().collect();
    edges
        .into_iter()
        .map(|(m, e)| (m, e.intersection(&names).cloned().collect()))
        .collect()
}

/// A cycle through `edges`, if any.
fn cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    // 0 unvisited, 1 on the stack, 2 done.
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in &edges[n] {
            match state.get(m).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|s| s == m).unwrap();
                    let mut c = stack[at..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, edges, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in edges.keys() {
        if state.get(n).copied().unwrap_or(0) == 0
            && let Some(c) = visit(n, edges, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_crate_has_an_import_circle_between_its_modules() {
    let mut crates: Vec<_> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    crates.sort();
    assert!(crates.len() >= 10);
    for c in crates {
        let edges = module_edges(&c.join("src"));
        assert!(
            cycle(&edges).is_none(),
            "{}: modules import each other: {:?}",
            c.display(),
            cycle(&edges)
        );
    }
    // The detector sees a circle when there is one.
    let mut e = BTreeMap::new();
    e.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    e.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert_eq!(cycle(&e), Some(vec!["a".into(), "b".into(), "a".into()]));
}

/// The packages a manifest's `[dependencies]` resolve to (a renamed dependency by its
/// `package`).
fn dependency_packages(manifest: &str) -> BTreeSet<String> {
    let table: toml::Table = toml::from_str(manifest).unwrap();
    table
        .get("dependencies")
        .and_then(|d| d.as_table())
        .map(|d| {
            d.iter()
                .map(|(k, v)| {
                    v.get("package")
                        .and_then(|p| p.as_str())
                        .unwrap_or(k)
                        .to_string()
                })
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn no_library_crate_depends_on_the_command_line() {
    // The root package is the command line (`run-scenario`, library `testbed`): it parses
    // arguments, calls the library crates and prints. The Python package calls the same crates.
    let root_manifest: toml::Table =
        toml::from_str(&std::fs::read_to_string(root().join("Cargo.toml")).unwrap()).unwrap();
    let cli = root_manifest["package"]["name"]
        .as_str()
        .unwrap()
        .to_string();
    let mut crates: Vec<String> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    crates.sort();
    assert!(crates.contains(&"python".to_string()) && crates.contains(&"runner".to_string()));
    for krate in crates {
        let manifest =
            std::fs::read_to_string(root().join(format!("crates/{krate}/Cargo.toml"))).unwrap();
        let deps = dependency_packages(&manifest);
        assert!(
            !deps.contains(&cli),
            "{krate} depends on the command-line package {cli} ({deps:?})"
        );
    }
    // The check sees a renamed dependency on the command line.
    let renamed =
        format!("[dependencies]\ntestbed = {{ package = \"{cli}\", path = \"../..\" }}\n");
    assert!(dependency_packages(&renamed).contains(&cli));
}

/// A line's code: the text before a `//` comment, string literals blanked.
fn code_of(line: &str) -> String {
    let mut out = String::new();
    let mut in_string = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if in_string => {
                chars.next();
            }
            '"' => in_string = !in_string,
            '/' if !in_string && chars.peek() == Some(&'/') => break,
            _ if in_string => {}
            _ => out.push(c),
        }
    }
    out
}

/// Whether `code` spells a fixed pair `[…; 2]` (an array type or an array repeat).
fn spells_a_pair(code: &str) -> bool {
    code.match_indices(';').any(|(i, _)| {
        let rest = code[i + 1..].trim_start();
        rest.starts_with('2') && rest[1..].trim_start().starts_with(']')
    })
}

/// Whether `code` names an `arm1`/`arm2` identifier (a field `arm1`, `q_arm2`, …).
fn names_arm_one_or_two(code: &str) -> bool {
    ["arm1", "arm2"].iter().any(|w| {
        code.match_indices(w).any(|(i, _)| {
            code[i + w.len()..]
                .chars()
                .next()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
        })
    })
}

/// The fixed pairs left in the crates that carry a cell's arms, each with why it is not a pair
/// of arms: `(file under crates/, a fragment of its line, why)`. The two-grasp objects' kernels
/// and the two-arm cooperative task keep their pairs until the "Any number" issue gives them
/// their N-arm forms.
const PAIRS_THAT_STAY: &[(&str, &str, &str)] = &[
    (
        "scenario/src/grasp.rs",
        "ee: &[Isometry3<f64>; 2],",
        "a contact grasp is two pads on two end effectors (ContactObject::equivalent, FrictionGrasp<2>)",
    ),
    (
        "sim/src/contact/mod.rs",
        ") -> [Vector6<f64>; 2] {",
        "HeldObject::wrenches of the contact grasp's linearised model: the trait's object joins two end effectors",
    ),
    (
        "cell/src/lib.rs",
        "pub p_a: [f64; 2]",
        "a point of the plane",
    ),
    (
        "cell/src/lib.rs",
        "pub p_r: [f64; 2]",
        "a point of the plane",
    ),
    (
        "scenario/src/spec.rs",
        "pub p_a: [f64; 2]",
        "a point of the plane",
    ),
    (
        "scenario/src/spec.rs",
        "pub p_r: [f64; 2]",
        "a point of the plane",
    ),
    (
        "scenario/src/spec.rs",
        "pub range: [f64; 2]",
        "the F/T range (force, moment)",
    ),
    (
        "scenario/src/spec.rs",
        "fn ati_range()",
        "the F/T range (force, moment)",
    ),
    (
        "scenario/src/outcome.rs",
        "sigma_estimate_start: Vec<[f64; 2]>",
        "σ̂_m, σ̂_{m−1} of one arm",
    ),
    (
        "scenario/src/kinematic.rs",
        "sigma_estimate_start: vec![[0.0; 2]; arms]",
        "σ̂_m, σ̂_{m−1} of each arm",
    ),
    (
        "scenario/src/controllers.rs",
        "k_p: [[f64; 3]; 2]",
        "the two-arm tracking law's gain blocks",
    ),
    (
        "scenario/src/controllers.rs",
        "([[w * w; 3]; 2]",
        "the two-arm tracking law's gain blocks",
    ),
    (
        "scenario/src/spatial.rs",
        "frames: &[UnitQuaternion<f64>; 2]",
        "the two-arm cooperative task",
    ),
    (
        "scenario/src/spatial.rs",
        "-> [Isometry3<f64>; 2]",
        "the two-arm cooperative task",
    ),
    (
        "sim/src/reference/closure.rs",
        "",
        "the rigid closure of two grasps",
    ),
    (
        "sim/src/reference/mod.rs",
        "fn pair(",
        "the two grasps of a held object",
    ),
    (
        "sim/src/reference/mod.rs",
        "fn beam_step(",
        "a beam's two clamped ends",
    ),
    (
        "sim/src/rapier/mod.rs",
        "wrench: [Vector6<f64>; 2]",
        "a beam's two clamped ends",
    ),
];

#[test]
fn no_fixed_two_arm_pair_in_the_crates_that_carry_the_arms() {
    let mut pairs = Vec::new();
    let mut arm_names = Vec::new();
    for krate in ["scenario", "sim", "logbook", "cell", "python"] {
        let mut files = Vec::new();
        rust_files(&root().join(format!("crates/{krate}/src")), &mut files);
        files.sort();
        for f in files {
            let rel = f
                .strip_prefix(root().join("crates"))
                .unwrap()
                .to_string_lossy()
                .into_owned();
            let text = std::fs::read_to_string(&f).unwrap();
            // Unit tests at the end of a file are not the crate's types.
            let text = text.split("#[cfg(test)]").next().unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = code_of(line);
                if spells_a_pair(&code) {
                    pairs.push((rel.clone(), n + 1, line.trim().to_string()));
                }
                if names_arm_one_or_two(&code) {
                    arm_names.push(format!("{rel}:{}: {}", n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        arm_names.is_empty(),
        "arm1/arm2 names:\n{}",
        arm_names.join("\n")
    );
    let mut used = BTreeSet::new();
    let unexplained: Vec<String> = pairs
        .iter()
        .filter(|(file, _, line)| {
            let hit = PAIRS_THAT_STAY
                .iter()
                .position(|(f, fragment, _)| f == file && line.contains(fragment));
            hit.map(|i| used.insert(i)).is_none()
        })
        .map(|(file, n, line)| format!("{file}:{n}: {line}"))
        .collect();
    assert!(
        unexplained.is_empty(),
        "fixed pairs: make them a list per arm (or say in PAIRS_THAT_STAY why one is not an arm pair):\n{}",
        unexplained.join("\n")
    );
    let stale: Vec<_> = (0..PAIRS_THAT_STAY.len())
        .filter(|i| !used.contains(i))
        .map(|i| PAIRS_THAT_STAY[i])
        .collect();
    assert!(
        stale.is_empty(),
        "PAIRS_THAT_STAY entries that match nothing: {stale:?}"
    );
    // The scan sees what it must: a pair type, an array repeat, a named arm; not a comment or
    // a string.
    assert!(spells_a_pair("q: [DVector<f64>; 2],") && spells_a_pair("[0.0;2 ]"));
    assert!(!spells_a_pair(&code_of("x: Vec<f64>, // [f64; 2] before")));
    assert!(!spells_a_pair(&code_of(r#"let s = "[f64; 2]";"#)));
    assert!(names_arm_one_or_two("pub joint_norm_arm1: f64,") && names_arm_one_or_two("arm2: a"));
    assert!(!names_arm_one_or_two(&code_of(
        r#"format!("/arm1/joints")"#
    )));
    assert!(!names_arm_one_or_two("let arm10 = 0;"));
}
