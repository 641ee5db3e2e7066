//! Runaway detection (`sim::runaway`): a run that stays finite but goes wrong stops with exit 3,
//! naming the time, the arm, the joint and the cause; its log up to then stays valid. The
//! thesis scenarios are never flagged: `tests/golden.rs` runs every one of them on both plants
//! and compares their summaries, each with its `runaway_peaks` well below the defaults.

mod common;

use std::path::Path;

use common::{run, scratch, stderr};
use logbook::verify::{check, scan};

/// Runs `args` into a fresh folder; expects exit 3 and returns stderr and the folder.
fn runaway(name: &str, args: &[&str]) -> (String, common::Scratch) {
    let out = scratch("runaway", name);
    let o = run(&[args, &["--out", out.to_str().unwrap()]].concat());
    assert_eq!(o.status.code(), Some(3), "{name}: {}", stderr(&o));
    (stderr(&o), out)
}

/// The summary's diverged entry of the one variant, and its log checked up to then.
fn diverged(out: &Path, scenario: &str, variant: &str) -> (f64, String) {
    let text = std::fs::read_to_string(out.join(scenario).join("summary.json")).unwrap();
    assert!(!text.contains("NaN"));
    let s: serde_json::Value = serde_json::from_str(&text).unwrap();
    let v = &s["variants"][0];
    assert_eq!(v["name"], variant);
    let time = v["diverged"]["time_s"].as_f64().unwrap();
    let cause = v["diverged"]["cause"].as_str().unwrap().to_string();
    // The tick that diverged was logged before the plant advanced.
    let ticks = (time / ports::CONTROL_PERIOD - 1e-9).ceil() as u64;
    let bytes = std::fs::read(out.join(scenario).join(format!("{variant}.mcap"))).unwrap();
    let problems = check(&scan(&bytes), ticks, 2);
    assert!(problems.is_empty(), "{variant}: {problems:#?}");
    (time, cause)
}

#[test]
fn one_period_of_delay_drives_the_frictionless_operational_law_into_a_hard_stop() {
    // The case of the issue: unsettled, hundreds of newtons, exit 0 before the detector.
    let variant = "operational-a0-soft-frictionless";
    let (err, out) = runaway(
        "delay",
        &[
            "alpha0-drift",
            "--variant",
            variant,
            "--plant",
            "rapier",
            "--set",
            "controller.delay=1",
        ],
    );
    assert!(
        err.contains("runaway: arm1 joint5 against its hard stop"),
        "{err}"
    );
    let (time, cause) = diverged(&out, "alpha0-drift", variant);
    assert!(
        cause.contains("hard stop at -2.182") && time > 1.0 && time < 4.0,
        "{cause}"
    );
}

#[test]
fn each_check_names_its_cause() {
    let cases: [(&str, &[&str], &str); 3] = [
        (
            "internal-force",
            &[
                "compress-5mm",
                "--variant",
                "joint-a1",
                "--plant",
                "reference",
                "--set",
                "plant.runaway.internal_force=50",
            ],
            "runaway: internal force 50.",
        ),
        (
            "energy",
            &[
                "alpha0-drift",
                "--variant",
                "joint-a0-soft-frictionless",
                "--plant",
                "reference",
                "--set",
                "plant.runaway.energy_growth=20",
            ],
            "runaway: the arms' kinetic energy rose by 20.",
        ),
        (
            "saturation",
            &[
                "abs-move",
                "--variant",
                "joint-a1-loop-rigid",
                "--plant",
                "reference",
                "--set",
                "plant.runaway.saturation_time=1",
            ],
            "runaway: arm1 joint5 torque saturated at ±75 for 1.00",
        ),
    ];
    for (name, args, want) in cases {
        let (err, out) = runaway(name, args);
        assert!(err.contains(want), "{name}: {err}");
        let (time, cause) = diverged(&out, args[0], args[2]);
        assert!(cause.contains("runaway") && time > 0.0, "{name}: {cause}");
    }
}

#[test]
fn bad_limits_are_refused() {
    for (set, field) in [
        (
            "plant.runaway.hard_stop_time=0",
            "plant.runaway.hard_stop_time",
        ),
        (
            "plant.runaway.energy_window=-1",
            "plant.runaway.energy_window",
        ),
        (
            "plant.runaway.hard_stop_margin=inf",
            "plant.runaway.hard_stop_margin",
        ),
        ("plant.runaway.bound=3", "plant.runaway.bound"),
    ] {
        let o = run(&["compress-5mm", "--variant", "joint-a1", "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        assert!(stderr(&o).contains(field), "{set}: {}", stderr(&o));
    }
}

#[test]
fn an_infinite_limit_switches_its_check_off() {
    let out = scratch("runaway", "off");
    let o = run(&[
        "alpha0-drift",
        "--variant",
        "operational-a0-soft-frictionless",
        "--plant",
        "rapier",
        "--set",
        "controller.delay=1",
        "--set",
        "plant.runaway.hard_stop_time=inf",
        "--set",
        "plant.runaway.energy_growth=inf",
        "--set",
        "plant.runaway.internal_force=inf",
        "--duration",
        "2.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
