//! `run-scenario sweep`: a sweep's rows are the single runs' numbers, whatever the job count or
//! the sharding; a killed sweep resumes without recomputing what it finished; bad sweep files
//! exit 2 naming the file and the field.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::{root, run, scratch, stderr, stdout};
use runner::sweep::csv_rows;

fn write_sweep(dir: &Path, body: &str) -> PathBuf {
    let scenario = root().join("scenarios/compress-5mm.toml");
    let text = format!(
        "name = \"study\"\ndescription = \"a test sweep\"\nscenario = \"{}\"\n{body}",
        scenario.display()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(args: &[&str]) -> std::process::Output {
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    run(&all)
}

fn table(out: &Path) -> String {
    std::fs::read_to_string(out.join("study/table.csv")).unwrap()
}

const GRID: &str = r#"variants = ["joint-a05-loop"]
[[axes]]
key = "controller.alpha"
values = [0.25, 0.75]
[[axes]]
key = "controller.k_f"
values = [0.5, 2.0]
"#;

#[test]
fn rows_are_the_single_runs_whatever_the_jobs_or_the_shards() {
    let dir = scratch("sweep", "grid");
    let file = write_sweep(&dir, GRID);
    let f = file.to_str().unwrap();
    let outs: Vec<PathBuf> = ["one", "two", "shards"]
        .iter()
        .map(|n| dir.join(n))
        .collect();
    for (out, jobs) in [(&outs[0], "1"), (&outs[1], "2")] {
        let o = sweep(&[f, "--jobs", jobs, "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for k in 0..3 {
        let s = format!("{k}/3");
        let o = sweep(&[f, "--shard", &s, "--out", outs[2].to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let t = table(&outs[0]);
    assert_eq!(t.lines().count(), 1 + 4, "{t}");
    assert_eq!(t, table(&outs[1]), "--jobs 1 and --jobs 2");
    assert_eq!(t, table(&outs[2]), "three shards in one folder");
    // Shards in their own folders, merged.
    let parts: Vec<PathBuf> = (0..3).map(|k| dir.join(format!("part{k}"))).collect();
    for (k, p) in parts.iter().enumerate() {
        let s = format!("{k}/3");
        assert!(
            sweep(&[f, "--shard", &s, "--out", p.to_str().unwrap()])
                .status
                .success()
        );
    }
    let merged: Vec<String> = parts
        .iter()
        .map(|p| p.join("study").to_str().unwrap().to_string())
        .collect();
    // Into a folder of their own (`--out`): the shards stay as they were.
    let shard_table = table(&parts[0]);
    let joined = dir.join("joined");
    let j = joined.join("study");
    let o = sweep(&[
        "merge",
        &merged[0],
        &merged[1],
        &merged[2],
        "--out",
        j.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(t, table(&joined), "shards merged into --out");
    assert_eq!(shard_table, table(&parts[0]), "the first shard left alone");
    assert!(stdout(&o).contains(&j.join("table.csv").display().to_string()));
    // An option merge does not use is refused, naming it; nothing is merged.
    let o = sweep(&["merge", &merged[0], &merged[1], "--jobs", "2"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("sweep merge does not use --jobs"),
        "{}",
        stderr(&o)
    );
    assert_eq!(shard_table, table(&parts[0]));
    // Without --out, into the first folder.
    let o = sweep(&["merge", &merged[0], &merged[1], &merged[2]]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(t, table(&parts[0]), "merged shards");
    // Every point: the same numbers as the single run with its --set.
    let header: Vec<&str> = t.lines().next().unwrap().split(',').collect();
    for (n, line) in t.lines().skip(1).enumerate() {
        let row: Vec<&str> = line.split(',').collect();
        let cell = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
        assert_eq!(cell("index"), n.to_string());
        let single = dir.join(format!("single-{n}"));
        let (alpha, k_f) = (
            format!("controller.alpha={}", cell("controller.alpha")),
            format!("controller.k_f={}", cell("controller.k_f")),
        );
        let o = run(&[
            "compress-5mm",
            "--variant",
            "joint-a05-loop",
            "--set",
            &alpha,
            "--set",
            &k_f,
            "--out",
            single.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(single.join("compress-5mm/summary.json")).unwrap(),
        )
        .unwrap();
        let v = &summary["variants"][0];
        for (col, path, k) in [
            ("f_int_x", "steady_state", 0),
            ("mu_int_z", "steady_state", 2),
            ("predicted_f_int_x", "predicted", 0),
        ] {
            let want = v[path]["internal_force_planar"][k].as_f64().unwrap();
            assert_eq!(cell(col).parse::<f64>().unwrap(), want, "point {n}, {col}");
        }
        for (col, k) in [("e_rel_x", 0), ("e_abs_y", 1)] {
            let key = if col.starts_with("e_rel") {
                "relative_error"
            } else {
                "absolute_error"
            };
            let want = v["steady_state"][key][k].as_f64().unwrap();
            assert_eq!(cell(col).parse::<f64>().unwrap(), want, "point {n}, {col}");
        }
        assert_eq!(cell("settled"), v["settled"].to_string());
    }
    assert_eq!(t.lines().nth(2).unwrap().split(',').nth(2), Some("0.25"));
}

#[test]
fn a_killed_sweep_resumes_without_recomputing_what_it_finished() {
    let dir = scratch("sweep", "kill");
    // Sixteen points of 8 s each: long enough to be killed midway.
    let body = r#"variants = ["joint-a05-loop"]
[[axes]]
key = "controller.alpha"
linspace = { start = 0.0, stop = 1.0, num = 16 }
[[axes]]
key = "duration"
values = [8.0]
"#;
    let file = write_sweep(&dir, body);
    let f = file.to_str().unwrap();
    let (killed, whole) = (dir.join("killed"), dir.join("whole"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_run-scenario"))
        .args(["sweep", f, "--jobs", "2", "--out", killed.to_str().unwrap()])
        .current_dir(root())
        .spawn()
        .unwrap();
    let points = killed.join("study/points");
    let start = Instant::now();
    let done = |p: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(p)
            .into_iter()
            .flatten()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        v.sort();
        v
    };
    while done(&points).is_empty() && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let before: Vec<(PathBuf, std::time::SystemTime, Vec<u8>)> = done(&points)
        .into_iter()
        .map(|p| {
            let m = std::fs::metadata(&p).unwrap().modified().unwrap();
            let bytes = std::fs::read(&p).unwrap();
            (p, m, bytes)
        })
        .collect();
    assert!(
        !before.is_empty() && before.len() < 16,
        "killed midway: {} done",
        before.len()
    );
    let o = sweep(&[f, "--jobs", "2", "--out", killed.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stdout(&o);
    assert!(
        said.contains(&format!("({} this run)", 16 - before.len())),
        "only the rest runs: {said}"
    );
    for (p, m, bytes) in &before {
        assert_eq!(
            std::fs::metadata(p).unwrap().modified().unwrap(),
            *m,
            "{}",
            p.display()
        );
        assert_eq!(&std::fs::read(p).unwrap(), bytes);
    }
    let o = sweep(&[f, "--out", whole.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(table(&killed), table(&whole));
}

#[test]
fn bad_sweep_files_exit_2_naming_the_file_and_the_field() {
    let dir = scratch("sweep", "bad");
    let cases: Vec<(&str, String, Vec<&str>, Vec<&str>)> = vec![
        ("unknown key", format!("gain = 1\n{GRID}"), vec![], vec!["gain"]),
        (
            "empty axis",
            "[[axes]]\nkey = \"controller.alpha\"\nvalues = []\n".into(),
            vec![],
            vec!["axes[0].values", "empty"],
        ),
        (
            "logspace through zero",
            "[[axes]]\nkey = \"object.damping\"\nlogspace = { start = 0.0, stop = 10.0, num = 3 }\n".into(),
            vec![],
            vec!["axes[0].logspace", "> 0"],
        ),
        (
            "linspace of no value",
            "[[axes]]\nkey = \"controller.alpha\"\nlinspace = { start = 0.0, stop = 1.0, num = 0 }\n".into(),
            vec![],
            vec!["axes[0].linspace.num"],
        ),
        (
            "two kinds of values",
            "[[axes]]\nkey = \"controller.alpha\"\nvalues = [0.5]\nlinspace = { start = 0.0, stop = 1.0, num = 2 }\n".into(),
            vec![],
            vec!["axes[0]", "exactly one"],
        ),
        ("no axis", "variants = [\"joint-a1\"]\n".into(), vec![], vec!["axes", "no axis"]),
        (
            "zip of unequal axes",
            "combine = \"zip\"\n[[axes]]\nkey = \"controller.alpha\"\nvalues = [0.5, 1.0]\n[[axes]]\nkey = \"controller.k_f\"\nvalues = [1.0]\n".into(),
            vec![],
            vec!["axes[1]", "one length"],
        ),
        (
            "no random point",
            "[design]\nkind = \"random\"\npoints = 0\nseed = 1\nranges = [{ key = \"controller.alpha\", min = 0.0, max = 1.0 }]\n".into(),
            vec![],
            vec!["design.points"],
        ),
        (
            "empty range",
            "[design]\nkind = \"latin_hypercube\"\npoints = 4\nseed = 1\nranges = [{ key = \"controller.alpha\", min = 1.0, max = 1.0 }]\n".into(),
            vec![],
            vec!["design.ranges[0]", "min < max"],
        ),
        (
            "a value of the wrong type",
            "variants = [\"joint-a1\"]\n[[axes]]\nkey = \"controller.alpha\"\nvalues = [\"one\"]\n".into(),
            vec![],
            vec!["point 0", "controller.alpha"],
        ),
        (
            "an unknown scenario key",
            "variants = [\"joint-a1\"]\n[[axes]]\nkey = \"controller.gain\"\nvalues = [1.0]\n".into(),
            vec![],
            vec!["point 0", "gain"],
        ),
        (
            "an unknown variant",
            "variants = [\"joint-a7\"]\n[[axes]]\nkey = \"controller.alpha\"\nvalues = [1.0]\n".into(),
            vec![],
            vec!["variants[0]", "joint-a7"],
        ),
        ("a shard beyond the count", GRID.into(), vec!["--shard", "3/3"], vec!["--shard"]),
        ("a shard that is not K/N", GRID.into(), vec!["--shard", "1-3"], vec!["--shard"]),
        (
            "a swept key twice",
            "[[axes]]\nkey = \"controller.alpha\"\nvalues = [1.0]\n[[axes]]\nkey = \"controller.alpha\"\nvalues = [0.5]\n".into(),
            vec![],
            vec!["axes[1].key", "twice"],
        ),
    ];
    assert!(cases.len() >= 12);
    for (name, body, extra, needles) in &cases {
        let case_dir = dir.join(name.replace(' ', "-"));
        std::fs::create_dir_all(&case_dir).unwrap();
        let file = write_sweep(&case_dir, body);
        let out = case_dir.join("out");
        // What the output folder already holds stays as it was.
        let earlier = out.join("earlier-results.txt");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(&earlier, "kept").unwrap();
        let mut args = vec![file.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend(extra.iter());
        let o = sweep(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        // The file is named, or the option at fault for a bad argument.
        let file_named = err.contains("study.toml") || extra.iter().any(|a| err.contains(a));
        assert!(
            file_named,
            "{name}: `{err}` should name the file or the option"
        );
        for n in needles {
            assert!(err.contains(n), "{name}: `{err}` should name `{n}`");
        }
        assert!(
            !out.join("study/table.csv").exists(),
            "{name}: nothing written"
        );
        assert_eq!(
            std::fs::read_to_string(&earlier).ok().as_deref(),
            Some("kept"),
            "{name}: nothing lost"
        );
    }
    // Merging two different sweeps is refused, and the first folder keeps its table.
    let a = dir.join("merge-a");
    let b = dir.join("merge-b");
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    let fa = write_sweep(&a, GRID);
    let fb = write_sweep(&b, &GRID.replace("0.75", "0.8"));
    for (f, d) in [(&fa, &a), (&fb, &b)] {
        let o = sweep(&[
            f.to_str().unwrap(),
            "--out",
            d.join("out").to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let before = table(&a.join("out"));
    let o = sweep(&[
        "merge",
        a.join("out/study").to_str().unwrap(),
        b.join("out/study").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another sweep"), "{}", stderr(&o));
    assert_eq!(table(&a.join("out")), before, "nothing lost");
    // And a folder of one sweep refuses another sweep file.
    let o = sweep(&[
        fb.to_str().unwrap(),
        "--out",
        a.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds another sweep"), "{}", stderr(&o));
    assert_eq!(table(&a.join("out")), before, "nothing lost");
}

#[test]
fn every_shipped_sweep_reads_and_its_first_point_runs() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("sweeps"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 2);
    for f in files {
        let out = scratch(
            "sweep",
            &format!("shipped-{}", f.file_stem().unwrap().to_string_lossy()),
        );
        // Shard 0 of a million: point 0 alone (every point is read and checked first).
        let o = sweep(&[
            f.to_str().unwrap(),
            "--shard",
            "0/1000000",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}: {}", f.display(), stderr(&o));
        assert!(
            common::stdout(&o).contains("(1 this run"),
            "{}",
            common::stdout(&o)
        );
    }
}

/// Whether a Slurm controller answers here (`.ci/run` brings one up with `.ci/slurm-up.sh`).
fn slurm_here() -> bool {
    Command::new("sinfo")
        .arg("-h")
        .output()
        .is_ok_and(|o| o.status.success() && !o.stdout.is_empty())
}

#[test]
fn a_slurm_job_array_gives_the_table_of_one_local_run() {
    if !slurm_here() {
        eprintln!("skipped: no Slurm controller answers here (run .ci/slurm-up.sh to have one)");
        return;
    }
    let dir = scratch("sweep", "slurm");
    let file = write_sweep(&dir, GRID);
    let f = file.to_str().unwrap();
    let (cluster, local) = (dir.join("cluster"), dir.join("local"));
    let o = sweep(&[
        f,
        "--slurm",
        "--shards",
        "3",
        "--submit",
        "--out",
        cluster.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stdout(&o);
    let merge_id = said
        .split("merge ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .unwrap_or_else(|| panic!("the merge job's id: {said}"))
        .to_string();
    let script = std::fs::read_to_string(cluster.join("study/slurm/array.sbatch")).unwrap();
    assert!(
        script.contains("#SBATCH --array=0-2")
            && script.contains("--shard \"${SLURM_ARRAY_TASK_ID}/3\"")
    );
    let start = Instant::now();
    loop {
        let q = Command::new("squeue")
            .args(["-h", "-j", &merge_id])
            .output()
            .unwrap();
        if String::from_utf8_lossy(&q.stdout).trim().is_empty() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the jobs did not finish"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    assert!(
        sweep(&[f, "--jobs", "2", "--out", local.to_str().unwrap()])
            .status
            .success()
    );
    assert_eq!(table(&cluster), table(&local));
}

#[test]
fn a_sweep_records_the_spectral_radius_of_the_stability_command() {
    // Point 4 of sweeps/stiffness-stability.toml: 1e3 N/m, α = 0, exact gravity (finding (e)).
    let out = scratch("sweep", "stability");
    let o = sweep(&[
        "stiffness-stability",
        "--shard",
        "4/16",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = std::fs::read_to_string(out.join("stiffness-stability/table.csv")).unwrap();
    let mut rows = csv_rows(&t);
    let header = rows.remove(0);
    let row = &rows[0];
    let cell = |name: &str| row[header.iter().position(|h| h == name).unwrap()].clone();
    assert_eq!(cell("index"), "4");
    let o = run(&[
        "stability",
        "alpha0-drift",
        "--variant",
        "joint-a0-soft-frictionless",
        "--set",
        &format!("object.stiffness={}", cell("object.stiffness")),
        "--set",
        &format!("controller.alpha={}", cell("controller.alpha")),
        "--set",
        &format!(
            "controller.arm_mass_estimate={}",
            cell("controller.arm_mass_estimate")
        ),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let spectra: serde_json::Value = serde_json::from_str(&common::stdout(&o)).unwrap();
    let rho = spectra[0]["spectral_radius"].as_f64().unwrap();
    assert_eq!(cell("spectral_radius").parse::<f64>().unwrap(), rho);
    assert!(rho > 1.0, "the flutter of finding (e): ρ = {rho}");
}

/// `sweep plot <folder> --x X --y Y --metric M`: a map over two axes.
fn plot_map(folder: &str, [x, y, metric]: [&str; 3]) -> std::process::Output {
    sweep(&["plot", folder, "--x", x, "--y", y, "--metric", metric])
}

#[test]
fn sweep_plot_draws_a_metric_against_an_axis_and_names_what_it_cannot() {
    let dir = scratch("sweep", "plot");
    let file = write_sweep(&dir, GRID);
    let out = dir.join("out");
    let o = sweep(&[file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let folder = out.join("study");
    let f = folder.to_str().unwrap();
    let o = sweep(&["plot", f, "--x", "controller.k_f", "--metric", "f_int_x"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let png = std::fs::read(folder.join("f_int_x_vs_controller_k_f.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(folder.join("f_int_x_vs_controller_k_f.svg").exists());
    // Two axes: a heat map.
    let o = plot_map(f, ["controller.k_f", "controller.alpha", "f_int_x"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let map = folder.join("f_int_x_over_controller_k_f_and_controller_alpha.png");
    assert_eq!(&std::fs::read(&map).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    // No contact object: no grasp columns, and no grasp map.
    assert!(!table(&out).lines().next().unwrap().contains("grasp"));
    let o = plot_map(f, ["controller.k_f", "controller.alpha", "grasp_outcome"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no grasp columns"), "{}", stderr(&o));
    for (args, needle) in [
        (vec!["--x", "controller.kd", "--metric", "f_int_x"], "--x"),
        (
            vec![
                "--x",
                "controller.k_f",
                "--y",
                "controller.k_f",
                "--metric",
                "f_int_x",
            ],
            "--y",
        ),
        (
            vec!["--x", "controller.k_f", "--metric", "force"],
            "--metric",
        ),
    ] {
        let mut all = vec!["plot", f];
        all.extend(args);
        let o = sweep(&all);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{}", stderr(&o));
    }
}

#[test]
fn keep_logs_writes_one_log_per_point_and_changes_no_number() {
    let dir = scratch("sweep", "logs");
    let file = write_sweep(&dir, GRID);
    let (with, without) = (dir.join("with"), dir.join("without"));
    for (out, extra) in [(&with, Some("--keep-logs")), (&without, None)] {
        let mut args = vec![file.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend(extra);
        let o = sweep(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for i in 0..4 {
        let log = with.join(format!("study/logs/{i}/joint-a05-loop.mcap"));
        let bytes = std::fs::read(&log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
        assert_eq!(&bytes[..8], b"\x89MCAP0\r\n", "{}", log.display());
    }
    assert!(!without.join("study/logs").exists());
    assert_eq!(table(&with), table(&without));
}

#[test]
fn zero_jobs_is_refused() {
    for args in [
        &["compress-5mm", "--jobs", "0"][..],
        &["sweep", "gravity-error", "--jobs", "0"][..],
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains("--jobs: 0"), "{args:?}: {}", stderr(&o));
    }
}

/// A sweep tabulates regulation figures (internal force, errors, the predictor): a point of
/// kinematic control has none of them and is refused when the sweep is read, nothing run.
#[test]
fn a_sweep_of_kinematic_control_is_refused_before_it_runs() {
    let dir = scratch("sweep", "kinematic");
    let file = dir.join("clik.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"clik\"\ndescription = \"CLIK gains\"\nscenario = \"{}\"\nvariants = [\"thesis\"]\n[[axes]]\nkey = \"controller.k\"\nvalues = [250.0, 500.0]\n",
            root().join("scenarios/clik-redundant.toml").display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let o = sweep(&[file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for needle in [
        "clik.toml",
        "point 0",
        "controller.kind",
        "kinematic control",
    ] {
        assert!(err.contains(needle), "`{err}` should name `{needle}`");
    }
    assert!(!out.join("clik").exists(), "nothing written");
}

/// `--keep-logs` checks the points' logs against the free space before the first point runs:
/// two points of 10⁷ s simulated (5·10⁹ ticks each) are refused at once with both figures,
/// nothing run.
#[test]
fn keep_logs_that_would_not_fit_are_refused_before_a_point_runs() {
    let dir = scratch("sweep", "no-space");
    let file = write_sweep(
        &dir,
        "variants = [\"joint-a1\"]\n[[axes]]\nkey = \"duration\"\nvalues = [1e7, 2e7]\n",
    );
    let out = dir.join("out");
    let o = sweep(&[
        file.to_str().unwrap(),
        "--keep-logs",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let expected = format!(
        "{}: the logs could take up to ",
        out.join("study/logs").display()
    );
    assert!(err.contains(&expected), "{err}");
    assert!(err.contains("TB and the file system has "), "{err}");
    assert!(!out.join("study/logs").exists(), "no log was made");
    let points = std::fs::read_dir(out.join("study/points")).unwrap().count();
    assert_eq!(points, 0, "no point ran");
}

/// A sweep over a cell of three arms (no plane): the planar columns empty, the third arm's
/// torque saturations and the twelve internal components in W beside the predictor's, each the
/// single run's number (`run-scenario three-arm-squeeze --no-logs --set …`).
#[test]
fn a_sweep_of_three_arms_writes_every_internal_component() {
    let dir = scratch("sweep", "three-arms");
    let scenario = root().join("scenarios/three-arm-squeeze.toml");
    let path = dir.join("study.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"study\"\ndescription = \"three arms\"\nscenario = \"{}\"\n\
             variants = [\"joint-a05-loop\"]\n[[axes]]\nkey = \"controller.alpha\"\n\
             values = [0.5, 1.0]\n",
            scenario.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let o = sweep(&[path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = table(&out);
    let header: Vec<&str> = t.lines().next().unwrap().split(',').collect();
    let extra = runner::sweep::n_arm_columns(3, 12);
    assert_eq!(&header[header.len() - extra.len()..], extra.as_slice());
    assert_eq!(t.lines().count(), 3, "{t}");
    for (n, line) in t.lines().skip(1).enumerate() {
        let row: Vec<&str> = line.split(',').collect();
        let cell = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
        assert_eq!(cell("f_int_x"), "", "no plane: no planar figures");
        let single = dir.join(format!("single-{n}"));
        let alpha = format!("controller.alpha={}", cell("controller.alpha"));
        let o = run(&[
            "three-arm-squeeze",
            "--variant",
            "joint-a05-loop",
            "--set",
            &alpha,
            "--no-logs",
            "--out",
            single.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(single.join("three-arm-squeeze/summary.json")).unwrap(),
        )
        .unwrap();
        let v = &summary["variants"][0];
        for c in 0..12 {
            for (col, path) in [("h_int", "steady_state"), ("predicted_h_int", "predicted")] {
                let want = v[path]["internal_force_world"][c].as_f64().unwrap();
                let got: f64 = cell(&format!("{col}_{}", c + 1)).parse().unwrap();
                assert_eq!(got, want, "point {n}, {col}_{}", c + 1);
            }
        }
        assert_eq!(
            cell("torque_saturations_3"),
            v["torque_saturations"][2].to_string()
        );
    }
}

#[test]
fn a_sweep_of_a_contact_grasp_writes_the_grasp_columns_and_maps_them() {
    let dir = scratch("sweep", "grasp");
    let scenario = root().join("scenarios/lift-box.toml");
    let file = dir.join("grasp.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"grasp\"\ndescription = \"a contact sweep\"\nscenario = \"{}\"\nvariants = [\"a1-mu03\"]\n[[axes]]\nkey = \"controller.alpha\"\nvalues = [0.25, 1.0]\n[[axes]]\nkey = \"object.friction\"\nvalues = [0.2, 0.8]\n",
            scenario.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let o = sweep(&[
        file.to_str().unwrap(),
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut rows = csv_rows(&std::fs::read_to_string(out.join("grasp/table.csv")).unwrap());
    let header = rows.remove(0);
    let extra = runner::sweep::grasp_columns(2);
    assert_eq!(&header[header.len() - extra.len()..], extra.as_slice());
    let cell =
        |r: &Vec<String>, name: &str| r[header.iter().position(|h| h == name).unwrap()].clone();
    // α = 0.25 squeezes ≈ 17 N per pad: short of the 24.5 N that holds 2.5 kg at μ = 0.2, more
    // than the 6.1 N at 0.8; α = 1 squeezes ≈ 69 N, enough at both.
    let outcomes: Vec<(String, String)> = (rows.iter())
        .map(|r| (cell(r, "grasp_outcome"), cell(r, "predicted_grasp_outcome")))
        .collect();
    assert_eq!(outcomes[0].1, "slipped", "{outcomes:?}");
    assert_ne!(outcomes[0].0, "held", "{outcomes:?}");
    for (sim, pred) in &outcomes[1..] {
        assert_eq!(
            (sim.as_str(), pred.as_str()),
            ("held", "held"),
            "{outcomes:?}"
        );
    }
    assert!(cell(&rows[0], "grasp_time").parse::<f64>().is_ok());
    assert_eq!(cell(&rows[3], "grasp_time"), "");
    let f: f64 = cell(&rows[3], "normal_force_1").parse().unwrap();
    let p: f64 = cell(&rows[3], "predicted_normal_force_1").parse().unwrap();
    assert!((f - p).abs() < 1e-2 * p, "{f} against {p}");
    let folder = out.join("grasp");
    let f = folder.to_str().unwrap();
    let o = sweep(&[
        "plot",
        f,
        "--x",
        "controller.alpha",
        "--metric",
        "grasp_outcome",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--y"), "{}", stderr(&o));
    let o = plot_map(f, ["controller.alpha", "object.friction", "grasp_outcome"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let map = folder.join("grasp_outcome_over_controller_alpha_and_object_friction.png");
    assert_eq!(&std::fs::read(&map).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    assert!(map.with_extension("svg").exists());
}
