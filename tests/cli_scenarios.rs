//! `run-scenario <scenario>`: every scenario runs, compress-5mm meets the predictor and the
//! thesis' findings, runs are deterministic, and malformed scenario files are rejected with exit
//! code 2 and a message naming the field.

mod common;

use common::{root, run, scratch, stderr};
use std::path::Path;

use serde_json::Value;

fn summary(out: &Path, scenario: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join(scenario).join("summary.json")).unwrap())
        .unwrap()
}

fn variant<'a>(s: &'a Value, name: &str) -> &'a Value {
    s["variants"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["name"] == name)
        .unwrap_or_else(|| panic!("variant {name}"))
}

fn f(v: &Value, path: &[&str], k: usize) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x[k].as_f64().unwrap()
}

fn norm(v: &Value, path: &[&str]) -> f64 {
    (0..3).map(|k| f(v, path, k).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn every_scenario_runs_a_shortened_version() {
    let out = scratch("scenarios", "short");
    for entry in std::fs::read_dir(root().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.extension().is_none_or(|e| e != "toml") || name.ends_with("cell") {
            continue;
        }
        let o = run(&[&name, "--duration", "0.2", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(
            summary(&out, &name)["variants"]
                .as_array()
                .is_some_and(|v| !v.is_empty())
        );
    }
}

#[test]
fn compress_5mm_meets_the_predictor_and_the_thesis_findings() {
    for plant in ["rapier", "reference"] {
        let out = scratch("scenarios", &format!("compress-{plant}"));
        let o = run(&[
            "compress-5mm",
            "--plant",
            plant,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let s = summary(&out, "compress-5mm");
        // The filtering laws (the classic schemes have their own derivations:
        // crates/scenario/tests/classic_schemes.rs).
        for v in s["variants"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|v| filtering(v))
        {
            let name = v["name"].as_str().unwrap();
            let (sim, predicted) = (
                f(v, &["steady_state", "internal_force_planar"], 0),
                f(v, &["predicted", "internal_force_planar"], 0),
            );
            let rigid_loop = v["object"] == "rigid" && v["force_loop"] == true;
            if rigid_loop {
                // A sampled internal-force loop of gain K_f = 3.5 through a rigid contact flips sign
                // every tick: it cannot settle where the static theory (4.28) puts it.
                assert_eq!(v["settled"], false, "{plant} {name}");
                continue;
            }
            let rel = (sim - predicted).abs() / predicted.abs();
            println!(
                "{plant} {name}: f_int,x {sim:.3} N vs predicted {predicted:.3} N ({:.3} %)",
                100.0 * rel
            );
            assert!(rel < 0.01, "{plant} {name}: {sim} vs {predicted}");
            assert_eq!(v["settled"], true, "{plant} {name}");
            // Compression is negative.
            assert!(sim < 0.0);
        }
        let fx = |n: &str| {
            f(
                variant(&s, n),
                &["steady_state", "internal_force_planar"],
                0,
            )
            .abs()
        };
        let joint_error = |n: &str| {
            (0..6)
                .map(|k| f(variant(&s, n), &["steady_state", "joint_error"], k).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        // (a), (b), (d) on the internal force (tests/common), and (a)'s price: larger joint
        // errors.
        common::assert_thesis_findings(&s, plant);
        assert!(
            joint_error("joint-a05-loop") > joint_error("joint-a1"),
            "(a) joint errors"
        );
        // The rigid α = 1 squeeze exceeds the ±130 N of the ATI sensor: reported.
        assert_eq!(variant(&s, "joint-a1-rigid")["sensor_saturated"], true);
        assert!(fx("joint-a1-rigid") > 130.0);
        assert_eq!(variant(&s, "joint-a1")["sensor_saturated"], false);
    }
}

/// A variant of the thesis' filtering laws (joint or operational space).
fn filtering(v: &Value) -> bool {
    v["space"] == "joint" || v["space"] == "operational"
}

/// summary.json without its wall-clock fields.
fn deterministic_part(mut s: Value) -> Value {
    for v in s["variants"].as_array_mut().unwrap() {
        let o = v.as_object_mut().unwrap();
        o.remove("wall_time_s");
        o.remove("real_time_factor");
    }
    s
}

#[test]
fn the_same_command_gives_the_same_numbers() {
    let (a, b) = (scratch("scenarios", "det-a"), scratch("scenarios", "det-b"));
    for out in [&a, &b] {
        let o = run(&[
            "compress-5mm",
            "--duration",
            "1.0",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let (sa, sb) = (summary(&a, "compress-5mm"), summary(&b, "compress-5mm"));
    assert!(
        sa["variants"][0]["wall_time_s"].is_number(),
        "wall-clock fields are named as such"
    );
    assert_eq!(deterministic_part(sa), deterministic_part(sb));
}

#[test]
fn a_diverging_variant_is_reported_and_exits_3() {
    let dir = scratch("scenarios", "diverge");
    std::fs::copy(root().join("scenarios/cell.toml"), dir.join("cell.toml")).unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/compress-5mm.toml")).unwrap();
    // A 1e9 N/m spring integrated explicitly at 1 ms is unstable: the plant must stop it.
    let text = text.replace(
        "stiffness = [3e4, 3e4, 3e4, 3e3, 3e3, 3e3]",
        "stiffness = [1e9, 1e9, 1e9, 1e8, 1e8, 1e8]",
    );
    std::fs::write(dir.join("stiff.toml"), text).unwrap();
    let out = dir.join("out");
    let o = run(&[
        dir.join("stiff.toml").to_str().unwrap(),
        "--variant",
        "joint-a1",
        "--variant",
        "joint-a1-rigid",
        "--duration",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("diverged at t ="), "{}", stderr(&o));
    let s = summary(&out, "compress-5mm");
    let diverged = variant(&s, "joint-a1");
    assert!(diverged["diverged"]["time_s"].as_f64().unwrap() > 0.0);
    assert!(
        variant(&s, "joint-a1-rigid")["steady_state"].is_object(),
        "the other variant still reports"
    );
    assert!(
        !std::fs::read_to_string(out.join("compress-5mm/summary.json"))
            .unwrap()
            .contains("NaN")
    );
}

/// A malformed copy of compress-5mm (and, optionally, of the cell) must exit with 2 and name
/// the field.
fn assert_rejected(
    case: &str,
    edit: &dyn Fn(String) -> String,
    edit_cell: &dyn Fn(String) -> String,
    extra: &[&str],
    needles: &[&str],
) {
    let dir = scratch("scenarios", &format!("bad-{case}"));
    let cell = std::fs::read_to_string(root().join("scenarios/cell.toml")).unwrap();
    std::fs::write(dir.join("cell.toml"), edit_cell(cell)).unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/compress-5mm.toml")).unwrap();
    let edited = edit(text.clone());
    let path = dir.join("bad.toml");
    std::fs::write(&path, edited).unwrap();
    let out = dir.join("out");
    // Short runs unless the case sets its own options (a --duration would override them).
    let mut args = vec![path.to_str().unwrap(), "--out", out.to_str().unwrap()];
    if extra.is_empty() {
        args.extend_from_slice(&["--duration", "0.1"]);
    }
    args.extend_from_slice(extra);
    let o = run(&args);
    let err = stderr(&o);
    println!("{case}: {}", err.trim());
    assert_eq!(o.status.code(), Some(2), "{case}: {err}");
    assert!(!err.contains("panicked"), "{case}: {err}");
    for n in needles {
        assert!(err.contains(n), "{case}: `{err}` should name `{n}`");
    }
    assert!(
        !out.join("compress-5mm/summary.json").exists(),
        "{case}: nothing written"
    );
}

/// A malformed case: name, edit of the scenario, edit of the cell, extra arguments, what the
/// message must name.
type Case = (
    &'static str,
    Edit,
    Edit,
    Vec<&'static str>,
    Vec<&'static str>,
);
type Edit = Box<dyn Fn(String) -> String>;

fn same(s: String) -> String {
    s
}

#[test]
fn malformed_scenario_files_exit_2_naming_the_field() {
    let r = |a: &'static str, b: &'static str| {
        move |s: String| {
            assert!(s.contains(a), "`{a}` not in the file");
            s.replacen(a, b, 1)
        }
    };
    let cases: Vec<Case> = vec![
        (
            "a field missing at the top of a variant",
            Box::new(r("duration = 4.0\n", "")),
            Box::new(same),
            vec!["--variant", "joint-a1"],
            vec!["bad.toml: variants[0] (`joint-a1`): missing field `duration`"],
        ),
        (
            "delay beyond the limit",
            Box::new(r("k_f = 3.5", "k_f = 3.5\ndelay = 11")),
            Box::new(same),
            vec![],
            vec!["controller.delay", "at most 10"],
        ),
        (
            "unknown velocity source",
            Box::new(r("k_f = 3.5", "k_f = 3.5\nvelocity = \"observer\"")),
            Box::new(same),
            vec![],
            vec!["controller", "observer"],
        ),
        (
            "non-positive resolver quantum",
            Box::new(r(
                "[controller]",
                "[sensor]\nresolver_quantum = 0.0\n\n[controller]",
            )),
            Box::new(same),
            vec![],
            vec!["sensor.resolver_quantum", "> 0"],
        ),
        (
            "unknown top-level field",
            Box::new(r("duration = 4.0", "duration = 4.0\ntempo = 2")),
            Box::new(same),
            vec![],
            vec!["unknown field `tempo`"],
        ),
        (
            "unknown controller field",
            Box::new(r("k_f = 3.5", "k_f = 3.5\ngain = 1")),
            Box::new(same),
            vec![],
            vec!["controller", "unknown field `gain`"],
        ),
        (
            "the whole arms without a spatial task",
            Box::new(r(
                "cell = \"cell.toml\"",
                "cell = \"cell.toml\"\narms = \"whole\"",
            )),
            Box::new(same),
            vec![],
            vec!["spatial", "needs a [spatial] task"],
        ),
        (
            "a torsion gain on the planar arms",
            Box::new(r("k_f = 3.5", "k_f = 3.5\nk_f_torsion = 2.0")),
            Box::new(same),
            vec![],
            vec!["controller.k_f_torsion", "only with `arms = \"whole\"`"],
        ),
        (
            "wrong type",
            Box::new(r(
                "controller = { kind = \"joint\", alpha = 1.0, force_loop = true }",
                "controller = { kind = \"joint\", alpha = \"one\", force_loop = true }",
            )),
            Box::new(same),
            vec![],
            vec!["joint-a1-loop", "controller.alpha"],
        ),
        (
            "missing phase duration",
            Box::new(r("duration = 1.0\np_r", "p_r")),
            Box::new(same),
            vec![],
            vec!["phases", "duration"],
        ),
        (
            "negative stiffness",
            Box::new(r("stiffness = [3e4,", "stiffness = [-3e4,")),
            Box::new(same),
            vec![],
            vec!["object.stiffness"],
        ),
        (
            "alpha above one",
            Box::new(r(
                "controller = { kind = \"joint\", alpha = 1.0, force_loop = false }",
                "controller = { kind = \"joint\", alpha = 1.5, force_loop = false }",
            )),
            Box::new(same),
            vec![],
            vec!["joint-a1", "controller.alpha", "[0, 1]"],
        ),
        (
            "negative damping",
            Box::new(r("damping = [100.0,", "damping = [-100.0,")),
            Box::new(same),
            vec![],
            vec!["object.damping"],
        ),
        (
            "negative k_f",
            Box::new(r("k_f = 3.5", "k_f = -3.5")),
            Box::new(same),
            vec![],
            vec!["controller.k_f"],
        ),
        (
            "step not dividing the period",
            Box::new(r("dt = 0.001", "dt = 0.0007")),
            Box::new(same),
            vec![],
            vec!["plant.dt", "2 ms"],
        ),
        (
            "unknown plant",
            Box::new(r("kind = \"rapier\"", "kind = \"bullet\"")),
            Box::new(same),
            vec![],
            vec!["plant.kind", "bullet"],
        ),
        (
            "unknown object kind",
            Box::new(r("kind = \"compliant\"", "kind = \"elastic\"")),
            Box::new(same),
            vec![],
            vec!["object", "elastic"],
        ),
        (
            "zero substeps",
            Box::new(r("substeps = 1", "substeps = 0")),
            Box::new(same),
            vec![],
            vec!["plant.substeps"],
        ),
        (
            "negative duration",
            Box::new(same),
            Box::new(same),
            vec!["--set", "duration=-4.0"],
            vec!["duration", "> 0"],
        ),
        (
            "window longer than the run",
            Box::new(same),
            Box::new(same),
            vec!["--set", "steady_state_window=9.0"],
            vec!["steady_state_window", "longer than the run"],
        ),
        (
            "duplicate variant",
            Box::new(r("name = \"joint-a1-loop\"", "name = \"joint-a1\"")),
            Box::new(same),
            vec![],
            vec!["name", "two variants"],
        ),
        (
            "phase vector of the wrong length",
            Box::new(r("p_r = [-0.005, 0.0]", "p_r = [-0.005, 0.0, 0.0]")),
            Box::new(same),
            vec![],
            vec!["phases"],
        ),
        (
            "missing cell file",
            Box::new(r("cell = \"cell.toml\"", "cell = \"nowhere.toml\"")),
            Box::new(same),
            vec![],
            vec!["nowhere.toml", ".cell", "no such cell file"],
        ),
        (
            "output path escaping the output folder",
            Box::new(r("name = \"compress-5mm\"", "name = \"../../escape\"")),
            Box::new(same),
            vec![],
            vec!["name", "outside the output folder"],
        ),
        (
            "negative sensor noise",
            Box::new(r(
                "duration = 4.0",
                "duration = 4.0\nsensor = { noise = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0] }",
            )),
            Box::new(same),
            vec![],
            vec!["sensor.noise"],
        ),
        (
            "TOML syntax error",
            Box::new(r("duration = 4.0", "duration = = 4.0")),
            Box::new(same),
            vec![],
            vec!["bad.toml", "line"],
        ),
        (
            "missing description",
            Box::new(r("description = \"Squeeze", "summary = \"Squeeze")),
            Box::new(same),
            vec![],
            vec!["description"],
        ),
        (
            "unreachable start pose",
            Box::new(same),
            Box::new(|c: String| c.replacen("p_r = [0.0984, 0.0]", "p_r = [6.0, 0.0]", 1)),
            vec![],
            vec!["start", "unreachable"],
        ),
        (
            "braked joint beyond its limits",
            Box::new(same),
            Box::new(|c: String| c.replacen("joint7 = 0.4", "joint7 = 2.5", 1)),
            vec![],
            vec!["planar.braked.arm2.joint7", "outside the joint limits"],
        ),
        (
            "bad override",
            Box::new(same),
            Box::new(same),
            vec!["--set", "controller.alpha"],
            vec!["--set", "key.path=value"],
        ),
        (
            "unknown variant",
            Box::new(same),
            Box::new(same),
            vec!["--variant", "joint-a7"],
            vec!["--variant", "joint-a7"],
        ),
        (
            "non-positive sensor range",
            Box::new(same),
            Box::new(same),
            vec!["--set", "sensor.range=[0.0, 10.0]"],
            vec!["sensor.range"],
        ),
        (
            "gains not positive definite",
            Box::new(same),
            Box::new(same),
            vec!["--set", "controller.kd=[2000.0, 0.0, 80.0]"],
            vec!["controller.kd", "positive definite"],
        ),
        (
            "non-positive mass estimate",
            Box::new(same),
            Box::new(same),
            vec!["--set", "controller.arm_mass_estimate=[1.0, -1.0]"],
            vec!["controller.arm_mass_estimate"],
        ),
        (
            "a mass estimate for one arm of two",
            Box::new(same),
            Box::new(same),
            vec!["--set", "controller.arm_mass_estimate=[1.0]"],
            vec![
                "controller.arm_mass_estimate",
                "one factor per arm: 1 given, the cell has 2 arms",
            ],
        ),
    ];
    assert!(cases.len() >= 20);
    for (name, edit, edit_cell, extra, needles) in &cases {
        assert_rejected(name, edit.as_ref(), edit_cell.as_ref(), extra, needles);
    }
}

#[test]
fn a_kinematic_start_needs_one_joint_list_per_arm() {
    let out = scratch("scenarios", "start-per-arm");
    let o = run(&[
        "clik-redundant",
        "--set",
        "spatial.start.q=[[0.0]]",
        "--duration",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("spatial.start.q: one joint list per arm: 1 given, the cell has 2 arms"),
        "{err}"
    );
    assert!(!out.join("clik-redundant/summary.json").exists());
}

#[test]
fn a_singular_start_is_rejected_for_a_law_that_needs_the_inverse_jacobian() {
    // Arm 1 with its elbow straight (joints 2, 3, 5 of the planar arm collinear): its planar
    // Jacobian is singular. Find that q3 by bisection on det J, then start the cell there.
    let cell =
        scenario::Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models"))
            .unwrap();
    let arm = &cell.planar().unwrap().arms[0].arm;
    let det = |q3: f64| {
        let q = [-0.3, q3, -0.8];
        let h = 1e-6;
        let mut j = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let (mut a, mut b) = (q, q);
            a[k] += h;
            b[k] -= h;
            let (pa, pb) = (arm.forward(&a), arm.forward(&b));
            j[(0, k)] = (pa.x - pb.x) / (2.0 * h);
            j[(1, k)] = (pa.y - pb.y) / (2.0 * h);
            j[(2, k)] = (pa.theta - pb.theta) / (2.0 * h);
        }
        j.determinant()
    };
    let (mut lo, mut hi) = (-2.5, 2.5);
    let mut best = (f64::INFINITY, 0.0);
    for k in 0..=500 {
        let q3 = lo + (hi - lo) * k as f64 / 500.0;
        if det(q3).abs() < best.0 {
            best = (det(q3).abs(), q3);
        }
    }
    (lo, hi) = (best.1 - 0.01, best.1 + 0.01);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if det(lo).signum() == det(mid).signum() {
            lo = mid
        } else {
            hi = mid
        }
    }
    let q_singular = [-0.3, 0.5 * (lo + hi), -0.8];
    let p1 = arm.forward(&q_singular);
    let start = cell.planar().unwrap().start;
    let p2 = (
        start.p_a + 0.5 * start.p_r,
        start.theta_a + 0.5 * start.theta_r,
    );
    let text = std::fs::read_to_string(root().join("scenarios/cell.toml")).unwrap();
    let at = text.find("[start]").unwrap();
    let new_start = format!(
        "[start]\np_a = [{}, {}]\ntheta_a = {}\np_r = [{}, {}]\ntheta_r = {}\n",
        0.5 * (p1.x + p2.0.x),
        0.5 * (p1.y + p2.0.y),
        0.5 * (p1.theta + p2.1),
        p2.0.x - p1.x,
        p2.0.y - p1.y,
        p2.1 - p1.theta
    );
    let edit_cell = move |_: String| format!("{}{new_start}", &text[..at]);
    assert_rejected(
        "singular start",
        &|s| s.replacen("duration = 4.0", "duration = 4.0 ", 1),
        &edit_cell,
        &["--variant", "joint-a1"],
        &["joint-a1", "singular", "σ_min"],
    );
}

#[test]
fn alpha_zero_leaves_the_relative_variables_to_the_object() {
    let out = scratch("scenarios", "alpha0");
    let o = run(&["alpha0-drift", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out, "alpha0-drift");
    let rel = |n: &str| norm(variant(&s, n), &["steady_state", "relative_error"]);
    // Without an object the internal part of the gravity-estimate error moves the relative
    // variables unopposed: they are still drifting at the end of the run.
    assert_eq!(variant(&s, "joint-a0-none")["settled"], false);
    assert!(rel("joint-a0-none") > 0.02);
    // A very compliant object stops them, far from the reference; α = 1 keeps them close.
    assert_eq!(variant(&s, "joint-a0-soft")["settled"], true);
    assert!(
        rel("joint-a0-soft") > 10.0 * rel("joint-a1-soft"),
        "{} vs {}",
        rel("joint-a0-soft"),
        rel("joint-a1-soft")
    );
    // Finding (e): without friction the α = 0 joint-space law flutters with that object (the
    // growth itself is checked against the linearisation in crates/scenario/tests/stability.rs):
    // the internal force still swings by tens of newtons at the end, where α = 0.5 settles on
    // the predictor.
    let swing = |n: &str| f(variant(&s, n), &["window_std"], 0);
    let unstable = variant(&s, "joint-a0-soft-frictionless");
    assert_eq!(unstable["settled"], false);
    assert!(
        swing("joint-a0-soft-frictionless") > 10.0,
        "{}",
        swing("joint-a0-soft-frictionless")
    );
    let stable = variant(&s, "joint-a05-soft-frictionless");
    assert_eq!(stable["settled"], true);
    let (got, want) = (
        f(stable, &["steady_state", "internal_force_planar"], 0),
        f(stable, &["predicted", "internal_force_planar"], 0),
    );
    assert!((got / want - 1.0).abs() < 0.01, "{got} vs {want}");
    assert!(
        swing("joint-a05-soft-frictionless") < 0.05,
        "{}",
        swing("joint-a05-soft-frictionless")
    );
}

#[test]
fn rigid_object_internal_force_scales_as_eq_4_28_and_5_49_while_the_sampled_loop_is_stable() {
    // Through a rigid contact the measured internal force answers the torques within the same
    // 2 ms period: the force loop is a sampled loop of gain K_f, stable for K_f < 1. There the
    // steady state is h_int = α (1 + K_f)⁻¹ h_int(α = 1, no loop): (4.28) in joint space, (5.49)
    // in operational space. Above 1 it never settles. The sensor range is widened so that the
    // α = 1 reference squeeze (≈ 400 N) is read, not clipped.
    let fx = |s: &Value, n: &str| f(variant(s, n), &["steady_state", "internal_force_planar"], 0);
    let out = scratch("scenarios", "scaling-ref");
    let o = run(&[
        "compress-5mm",
        "--variant",
        "joint-a1-rigid",
        "--variant",
        "operational-a1-rigid",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = summary(&out, "compress-5mm");
    for k_f in [0.5, 0.9, 1.1] {
        let out = scratch("scenarios", &format!("scaling-{k_f}"));
        let set = format!("controller.k_f={k_f}");
        let o = run(&[
            "compress-5mm",
            "--variant",
            "joint-a05-loop-rigid",
            "--variant",
            "operational-a05-loop-rigid",
            "--set",
            &set,
            "--set",
            "sensor.range=[1e4, 1e3]",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let s = summary(&out, "compress-5mm");
        for (space, base) in [
            ("joint", "joint-a1-rigid"),
            ("operational", "operational-a1-rigid"),
        ] {
            let name = format!("{space}-a05-loop-rigid");
            let expected = 0.5 / (1.0 + k_f) * fx(&reference, base);
            let v = variant(&s, &name);
            if k_f < 1.0 {
                let got = fx(&s, &name);
                println!(
                    "K_f = {k_f}, {space}: {got:.3} N vs α(1 + K_f)⁻¹ h(1, 0) = {expected:.3} N"
                );
                assert_eq!(v["settled"], true);
                assert!(
                    (got - expected).abs() < 0.01 * expected.abs(),
                    "{got} vs {expected}"
                );
            } else {
                assert_eq!(
                    v["settled"], false,
                    "K_f = {k_f} > 1 must not settle ({space})"
                );
            }
        }
    }
}

/// Runs `scenario` on `plant` into a scratch folder and returns its summary.
fn run_summary(scenario: &str, plant: &str) -> Value {
    let out = scratch("scenarios", &format!("{scenario}-{plant}-regression"));
    let o = run(&[scenario, "--plant", plant, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{scenario} on {plant}: {}", stderr(&o));
    summary(&out, scenario)
}

#[test]
fn steady_state_internal_force_regression_on_both_plants() {
    // compress-5mm and abs-move, every variant, compliant and rigid: simulated vs predicted
    // within 1 % (abs-move settles with almost no internal force, so 0.05 N / 0.01 N·m of
    // absolute slack) on both plants, and Rapier vs the reference integrator within 0.5 %.
    // The rigid force-loop variants are the sampled loop of gain 3.5 > 1: asserted unsettled.
    for scenario in ["compress-5mm", "abs-move"] {
        let (rapier, reference) = (
            run_summary(scenario, "rapier"),
            run_summary(scenario, "reference"),
        );
        for v in rapier["variants"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|v| filtering(v))
        {
            let name = v["name"].as_str().unwrap();
            let w = variant(&reference, name);
            if v["object"] == "rigid" && v["force_loop"] == true {
                assert_eq!(
                    (v["settled"].as_bool(), w["settled"].as_bool()),
                    (Some(false), Some(false)),
                    "{scenario} {name}"
                );
                continue;
            }
            for (k, slack) in [(0, 0.05), (2, 0.01)] {
                let predicted = f(v, &["predicted", "internal_force_planar"], k);
                let (sim_r, sim_f) = (
                    f(v, &["steady_state", "internal_force_planar"], k),
                    f(w, &["steady_state", "internal_force_planar"], k),
                );
                for (plant, sim) in [("rapier", sim_r), ("reference", sim_f)] {
                    assert!(
                        (sim - predicted).abs() <= 0.01 * predicted.abs() + slack,
                        "{scenario} {name} {plant} [{k}]: {sim} vs predicted {predicted}"
                    );
                }
                assert!(
                    (sim_r - sim_f).abs() <= 0.005 * sim_f.abs() + slack,
                    "{scenario} {name} [{k}]: Rapier {sim_r} vs reference {sim_f}"
                );
            }
            assert_eq!(v["settled"], true, "{scenario} {name}");
        }
    }
}

#[test]
fn finding_c_compliance_lets_the_unfiltered_references_be_partly_reached() {
    // (c) Without loop and filtering, the 5 mm relative reference is partly reached thanks to the
    // object's compliance; against a rigid object it is not reached at all.
    let s = run_summary("compress-5mm", "reference");
    let rel_x = |n: &str| f(variant(&s, n), &["steady_state", "relative_error"], 0).abs();
    assert!(
        rel_x("joint-a1") > 0.1e-3 && rel_x("joint-a1") < 0.5 * 5e-3,
        "{}",
        rel_x("joint-a1")
    );
    assert!(
        (rel_x("joint-a1-rigid") - 5e-3).abs() < 1e-4,
        "{}",
        rel_x("joint-a1-rigid")
    );
}

#[test]
fn a_negative_duration_is_named() {
    let o = run(&["compress-5mm", "--variant", "joint-a1", "--duration", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--duration: must be finite and > 0, got -1"),
        "{}",
        stderr(&o)
    );
}

/// A scenario without `[[variants]]` is one variant, named and described as the scenario.
#[test]
fn a_scenario_without_variants_is_one_variant_named_and_described_as_the_scenario() {
    let dir = scratch("scenarios", "one-variant");
    let cell = root().join("scenarios/cell.toml");
    let file = dir.join("one.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"one\"\ndescription = \"a squeeze\"\ncell = \"{}\"\nduration = 0.1\nsteady_state_window = 0.05\n\
             plant = {{ kind = \"reference\", dt = 0.001 }}\n\
             object = {{ kind = \"compliant\", stiffness = [3e4, 3e4, 3e4, 3e3, 3e3, 3e3], damping = [100.0, 100.0, 100.0, 5.0, 5.0, 5.0] }}\n\
             controller = {{ kind = \"joint\", alpha = 1.0, force_loop = false }}\n\
             phases = [{{ duration = 0.1, p_r = [-0.005, 0.0] }}]\n",
            cell.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let o = run(&[
        file.to_str().unwrap(),
        "--no-logs",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out, "one");
    assert_eq!(s["variants"][0]["name"], "one");
    assert_eq!(s["variants"][0]["description"], "a squeeze");
}

/// A scenario on a cell whose arms give `q0` (no planar set-up) is refused with exit code 2 and
/// no panic: on three or four arms by the two-arm laws' count (or the per-arm start), on two arms (the thesis' start as
/// `q0`) by the missing planar set-up, naming the cell file; for a planar law (compress-5mm), the
/// kinematic CLIK (clik-redundant) and the whole arms (spatial-squeeze).
#[test]
fn a_scenario_on_a_q0_cell_is_refused_clearly() {
    let dir = scratch("scenarios", "q0-cells");
    // The thesis' cell with its start as q0 of both arms: `run-scenario cell cell`'s joints.
    let thesis =
        scenario::Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models"))
            .unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/cell.toml")).unwrap();
    let arms = &text[..text.find("# Regulation experiments").unwrap()];
    let parts: Vec<&str> = arms.split("ee_frame = \"ee\"").collect();
    let q = &thesis.start_config.q_full;
    let two = dir.join("two-arm-q0-cell.toml");
    std::fs::write(
        &two,
        format!(
            "{}ee_frame = \"ee\"\nq0 = {:?}{}ee_frame = \"ee\"\nq0 = {:?}{}",
            parts[0], q[0], parts[1], q[1], parts[2]
        ),
    )
    .unwrap();
    let three = root().join("scenarios/three-arm-cell.toml");
    let four = root().join("scenarios/four-arm-cell.toml");
    for scenario in ["compress-5mm", "clik-redundant", "spatial-squeeze"] {
        let text =
            std::fs::read_to_string(root().join(format!("scenarios/{scenario}.toml"))).unwrap();
        for (cell, needles) in [
            // The laws' "written for two arms; the cell has 3", or clik-redundant's start: "one
            // joint list per arm: 2 given, the cell has 3 arms".
            (&three, vec!["the cell has 3"]),
            (&four, vec!["the cell has 4"]),
            (&two, vec!["two-arm-q0-cell.toml", "planar", "missing"]),
        ] {
            let path = dir.join(format!("{scenario}.toml"));
            let cell_line = format!("cell = {:?}", cell.to_str().unwrap());
            std::fs::write(&path, text.replacen("cell = \"cell.toml\"", &cell_line, 1)).unwrap();
            let out = dir.join("out");
            let o = run(&[
                path.to_str().unwrap(),
                "--duration",
                "0.1",
                "--out",
                out.to_str().unwrap(),
            ]);
            let err = stderr(&o);
            let case = format!("{scenario} on {}", cell.display());
            println!("{case}: {}", err.trim());
            assert_eq!(o.status.code(), Some(2), "{case}: {err}");
            assert!(!err.contains("panicked"), "{case}: {err}");
            for n in &needles {
                assert!(err.contains(n), "{case}: `{err}` should name `{n}`");
            }
        }
    }
}
