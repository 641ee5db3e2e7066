//! `run-scenario stability`: the spectra of the alpha0-drift variants (finding (e)), the variants
//! it cannot analyse, and bad input with exit code 2.

mod common;

use common::{run, stderr, stdout};
use std::process::Output;

use serde_json::Value;

fn stability(args: &[&str]) -> Output {
    run(&[&["stability"], args].concat())
}

fn radius(spectra: &Value, name: &str) -> f64 {
    spectra
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("{name}"))["spectral_radius"]
        .as_f64()
        .unwrap()
}

#[test]
fn alpha0_drift_spectra_show_the_flutter_and_the_stable_schemes() {
    let o = stability(&["alpha0-drift", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let spectra: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(spectra.as_array().unwrap().len(), 6);
    assert!(radius(&spectra, "joint-a0-soft-frictionless") > 1.0);
    for stable in [
        "joint-a1-soft",
        "joint-a05-soft-frictionless",
        "joint-a0-soft",
    ] {
        assert!(radius(&spectra, stable) < 1.0, "{stable}");
    }
    // Each eigenvalue is a [re, im] pair, by decreasing modulus.
    let first = &spectra[0]["eigenvalues"];
    assert_eq!(first.as_array().unwrap().len(), 12);
    assert_eq!(first[0].as_array().unwrap().len(), 2);

    let o = stability(&["alpha0-drift", "--variant", "joint-a0-soft-frictionless"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("T = 2 ms") && out.contains("joint-a0-soft-frictionless"),
        "{out}"
    );
    assert!(
        out.contains("∞"),
        "an unstable loop has no time constant: {out}"
    );
}

#[test]
fn variants_it_cannot_analyse_are_named_or_refused() {
    // Without --variant the rigid-object variants are named on stderr and left out.
    let o = stability(&["compress-5mm"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("joint-a1-rigid: not analysed: a rigid object"));
    assert!(stdout(&o).contains("operational-a05-loop "));
    for (args, needles) in [
        (
            &["compress-5mm", "--variant", "joint-a1-rigid"][..],
            &["compress-5mm.toml", "joint-a1-rigid", "object", "rigid"][..],
        ),
        (
            &["clik-singular"][..],
            &["clik-singular.toml", "no variant"][..],
        ),
        (
            &[
                "compress-5mm",
                "--variant",
                "joint-a1",
                "--period",
                "0.0015",
            ][..],
            &["joint-a1", "plant.dt", "whole number"][..],
        ),
        (
            &["compress-5mm", "--variant", "joint-a1", "--period=-1"][..],
            &["--period", "-1"][..],
        ),
        (
            &["compress-5mm", "--variant", "nope"][..],
            &["--variant", "nope"][..],
        ),
    ] {
        let o = stability(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        for n in needles {
            assert!(err.contains(n), "{args:?}: `{n}` not in {err}");
        }
    }
}

/// `stability` for N arms: every compliant variant of three-arm-squeeze and four-arm-carry is
/// analysed about its N-arm predicted equilibrium and, at the gains the files state (k_f 1.5
/// and 1.0), asymptotically stable; at the thesis' k_f = 3.5 three arms' joint loop is not
/// (the reason the file gives). The rigid ones are named as not analysed.
#[test]
fn n_arm_loops_are_stable_at_the_stated_gains() {
    for (scenario, compliant) in [("three-arm-squeeze", 8), ("four-arm-carry", 4)] {
        let o = stability(&[scenario, "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let spectra: Value = serde_json::from_slice(&o.stdout).unwrap();
        let all = spectra.as_array().unwrap();
        assert_eq!(all.len(), compliant, "{scenario}");
        for s in all {
            let rho = s["spectral_radius"].as_f64().unwrap();
            println!("{scenario} {}: ρ = {rho:.4}", s["name"]);
            assert!(rho < 1.0, "{scenario} {}: ρ = {rho}", s["name"]);
        }
        let table = stability(&[scenario]);
        let text = stdout(&table) + &stderr(&table);
        assert!(text.contains("not analysed: a rigid object"), "{text}");
    }
    let o = stability(&[
        "three-arm-squeeze",
        "--json",
        "--variant",
        "joint-a1-loop",
        "--set",
        "controller.k_f=3.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rho = radius(&serde_json::from_slice(&o.stdout).unwrap(), "joint-a1-loop");
    // Measured 1.73.
    assert!(rho > 1.5, "{rho}");
}
