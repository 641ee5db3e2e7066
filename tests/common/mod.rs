//! What the CLI tests share: the `run-scenario` binary run from the repository root, its output
//! as text, and fresh scratch folders. Each test crate uses a part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (the binary's working directory: `scenarios/`, `models/`).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `run-scenario` with `args` from the repository root.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_run-scenario"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// An empty folder of this test process: `<tmp>/testbed-<group>-<pid>-<name>`, removed when the
/// guard drops unless the test is failing (kept for a look). The first call of a process also
/// removes the folders that earlier test processes left (failed tests, or a kill), so that runs
/// do not pile logs up in the temporary folder: a full run writes ≈ 250 MB of logs.
pub fn scratch(group: &str, name: &str) -> Scratch {
    static SWEPT: std::sync::Once = std::sync::Once::new();
    SWEPT.call_once(remove_ended_scratch);
    let dir = std::env::temp_dir().join(format!("testbed-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch { dir, keep: false }
}

/// A scratch folder, used as a `Path`; see [`scratch`].
pub struct Scratch {
    dir: PathBuf,
    keep: bool,
}

impl Scratch {
    /// The folder, left in place after the guard (until the next run's first `scratch`).
    pub fn keep(mut self) -> PathBuf {
        self.keep = true;
        self.dir.clone()
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.dir
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.dir
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.dir.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !self.keep && !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Removes `<tmp>/testbed-<group>-<pid>-…` folders whose process has ended (Linux: no
/// `/proc/<pid>`; elsewhere nothing is removed).
fn remove_ended_scratch() {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let mut parts = name.splitn(4, '-');
        let (Some("testbed"), Some(_group), Some(pid), Some(_)) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// The thesis' findings on a regulation scenario's `summary.json` with compress-5mm's six
/// filtering variants (`joint-a1`, `joint-a1-loop`, `joint-a05-loop`, and the same
/// `operational-…`), checked on the steady-state internal force along the squeeze axis: (a)
/// filtering, even partial, cuts it at least by half; (b) a force loop without filtering does
/// less than loop + filtering; (d) in operational space the loop reduces it, α = 0.5 further,
/// and α = 0.5 + loop has the largest steady-state relative errors.
pub fn assert_thesis_findings(s: &serde_json::Value, label: &str) {
    let variant = |n: &str| {
        (s["variants"].as_array().unwrap().iter())
            .find(|v| v["name"] == n)
            .unwrap_or_else(|| panic!("{label}: no variant {n}"))
    };
    let fx = |n: &str| {
        variant(n)["steady_state"]["internal_force_planar"][0]
            .as_f64()
            .unwrap()
            .abs()
    };
    let rel_error = |n: &str| {
        (variant(n)["steady_state"]["relative_error"]
            .as_array()
            .unwrap()
            .iter())
        .map(|x| x.as_f64().unwrap().powi(2))
        .sum::<f64>()
        .sqrt()
    };
    assert!(fx("joint-a05-loop") < 0.5 * fx("joint-a1"), "{label}: (a)");
    assert!(
        fx("joint-a1-loop") < fx("joint-a1") && fx("joint-a1-loop") > fx("joint-a05-loop"),
        "{label}: (b)"
    );
    assert!(
        fx("operational-a1-loop") < fx("operational-a1")
            && fx("operational-a05-loop") < fx("operational-a1-loop"),
        "{label}: (d)"
    );
    assert!(
        rel_error("operational-a05-loop")
            > rel_error("operational-a1-loop").max(rel_error("operational-a1")),
        "{label}: (d) errors"
    );
}
