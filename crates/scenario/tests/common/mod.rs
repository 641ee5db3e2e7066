//! What the scenario tests share: the repository's files and running a scenario's variants.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use scenario::outcome::Outcome;
use scenario::{RunSpec, Scenario};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn file(name: &str) -> PathBuf {
    root().join(format!("scenarios/{name}.toml"))
}

pub fn specs(name: &str, sets: &[&str]) -> Vec<RunSpec> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_file(&file(name), &sets).unwrap().runs
}

pub fn run_part(name: &str, part: &[RunSpec]) -> Vec<Outcome> {
    let (path, models) = (file(name), root().join("models"));
    part.iter()
        .map(|spec| {
            scenario::run::run(spec, &path, &models, &mut |_| {})
                .unwrap_or_else(|e| panic!("{name} {}: {e}", spec.name))
        })
        .collect()
}

/// Runs `specs` on two threads; a diverged run is a failure here.
pub fn run_all(name: &str, specs: Vec<RunSpec>) -> Vec<Outcome> {
    let (a, b) = specs.split_at(specs.len().div_ceil(2));
    std::thread::scope(|s| {
        let hb = s.spawn(|| run_part(name, b));
        let mut out = run_part(name, a);
        out.extend(hb.join().unwrap());
        out
    })
}
