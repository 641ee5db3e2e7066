//! The elastic beam object in compress-5mm-beam: the settled laws' steady states against the
//! predictor (the beam condensed onto its grasps: its static stiffness and its weight's
//! reactions), the beam against its condensed 6-DOF spring, and both on both plants.

use std::path::{Path, PathBuf};

use scenario::run::{Outcome, run};
use scenario::{RunSpec, Scenario};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn file() -> PathBuf {
    root().join("scenarios/compress-5mm-beam.toml")
}

fn spec(variant: &str, sets: &[String]) -> RunSpec {
    let s = Scenario::from_file(&file(), sets).unwrap();
    s.runs.into_iter().find(|r| r.name == variant).unwrap()
}

fn outcome(variant: &str, sets: &[String]) -> Outcome {
    let o = run(
        &spec(variant, sets),
        &file(),
        &root().join("models"),
        &mut |_| {},
    )
    .unwrap();
    assert!(o.settled, "{} on {} settles", o.name, o.plant);
    o
}

/// `a` within `rel` of `b`, or within the sensors' resolution (0.05 N, 0.005 N·m) when small.
fn close(a: &[f64; 3], b: &[f64; 3], rel: f64) -> bool {
    a.iter()
        .zip(b)
        .zip([0.05, 0.05, 0.005])
        .all(|((x, y), floor)| (x - y).abs() <= (rel * y.abs()).max(floor))
}

#[test]
fn the_beam_settles_where_the_predictor_and_its_condensed_spring_say() {
    for law in ["joint", "operational"] {
        let beam = outcome(&format!("{law}-a1"), &[]);
        let condensed = outcome(&format!("{law}-a1-condensed"), &[]);
        let (b, c, p) = (
            beam.steady_state.internal_force_planar,
            condensed.steady_state.internal_force_planar,
            beam.predicted.internal_force_planar,
        );
        eprintln!("{law}: beam {b:?}, condensed {c:?}, predicted {p:?}");
        assert!(
            close(&b, &p, 0.01),
            "{law}: beam {b:?} against the predictor {p:?}"
        );
        assert!(
            close(&b, &c, 0.005),
            "{law}: beam {b:?} against its condensed spring {c:?}"
        );
        // The predictor is the condensed spring's statics: they agree to the settling.
        assert!(
            close(&c, &p, 1e-4),
            "{law}: condensed {c:?} against the predictor {p:?}"
        );
        // The squeeze of a stiff bar: most of the 5 mm stays in the controller's stiffness.
        assert!(b[0] < -300.0, "{law}: compression {}", b[0]);
    }
}

#[test]
fn both_plants_agree_on_the_beam_and_on_its_condensed_spring() {
    for variant in [
        "joint-a1",
        "operational-a1",
        "joint-a1-condensed",
        "operational-a1-condensed",
    ] {
        let rapier = outcome(variant, &[]);
        let reference = outcome(variant, &["plant.kind=\"reference\"".to_string()]);
        let (a, b) = (
            reference.steady_state.internal_force_planar,
            rapier.steady_state.internal_force_planar,
        );
        eprintln!("{variant}: reference {a:?}, rapier {b:?}");
        assert!(
            close(&a, &b, 0.005),
            "{variant}: reference {a:?} against rapier {b:?}"
        );
    }
}
