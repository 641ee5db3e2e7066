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
