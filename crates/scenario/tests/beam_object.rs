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
            beam.regulation()
                .unwrap()
                .steady_state
                .internal_force_planar,
            condensed
                .regulation()
                .unwrap()
                .steady_state
                .internal_force_planar,
            beam.regulation().unwrap().predicted.internal_force_planar,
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

/// The four force-loop schemes through the stiff beam at a gain the sampled loop allows
/// (K_f = 0.5 < 1; the scenario's 3.5 is unstable through so stiff an object, as through the
/// rigid one). α = 0.5: within 1 % of the predictor on both plants. α = 1: the squeeze goes
/// beyond the F/T sensors' ±130 N, so the loop feeds back the saturated reading and holds more
/// than the predictor's ideal sensors say — the run reports the saturation.
#[test]
fn the_force_loop_through_the_beam_settles_at_a_stable_gain_as_the_predictor_says() {
    for plant in ["rapier", "reference"] {
        let sets = [
            "controller.k_f=0.5".to_string(),
            format!("plant.kind=\"{plant}\""),
        ];
        for law in ["joint", "operational"] {
            let o = outcome(&format!("{law}-a05-loop"), &sets);
            let (b, p) = (
                o.regulation().unwrap().steady_state.internal_force_planar,
                o.regulation().unwrap().predicted.internal_force_planar,
            );
            eprintln!("{law}-a05-loop on {plant}: {b:?}, predicted {p:?}");
            assert!(!o.sensor_saturated, "{law} on {plant}");
            assert!(
                close(&b, &p, 0.01),
                "{law}-a05-loop on {plant}: {b:?} against the predictor {p:?}"
            );
            let o = outcome(&format!("{law}-a1-loop"), &sets);
            assert!(o.sensor_saturated, "{law}-a1-loop on {plant}: saturated");
            assert!(
                o.regulation().unwrap().steady_state.internal_force_planar[0]
                    < o.regulation().unwrap().predicted.internal_force_planar[0],
                "{law}-a1-loop on {plant}: more squeeze than the ideal sensors' predictor"
            );
        }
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
            reference
                .regulation()
                .unwrap()
                .steady_state
                .internal_force_planar,
            rapier
                .regulation()
                .unwrap()
                .steady_state
                .internal_force_planar,
        );
        eprintln!("{variant}: reference {a:?}, rapier {b:?}");
        assert!(
            close(&a, &b, 0.005),
            "{variant}: reference {a:?} against rapier {b:?}"
        );
    }
}

/// beam-modes' tap on both plants: the internal moment rings at the held beam's first bending
/// frequency (the clamped–clamped mode of `beam::modes`, the arms being far heavier than the
/// 11 g beam) within 2 %, the two plants' frequencies within 0.1 % of each other and their
/// ring-downs' amplitudes (RMS about the rest value over the 0.3 s after the tap) within 0.5 %.
/// The amplitudes' difference is the plants' step error (the ring starts from the tap's forced
/// response through the arms, Rapier's multibodies at its own semi-implicit step, the
/// reference's in the beam's θ-step): 1.0 % at 0.1 ms, 0.27 % at the scenario's 0.05 ms, and it
/// falls again when both steps are halved.
#[test]
fn the_tapped_soft_beam_rings_at_its_first_mode_on_both_plants() {
    let file = root().join("scenarios/beam-modes.toml");
    let cell =
        scenario::Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models"))
            .unwrap();
    let normal = cell.planar().unwrap().plane.normal();
    let ring = |plant: &str, dt: Option<f64>| -> (f64, f64) {
        let mut sets = vec![
            format!("plant.kind=\"{plant}\""),
            "duration=0.4".to_string(),
        ];
        sets.extend(dt.map(|dt| format!("plant.dt={dt}")));
        let s = Scenario::from_file(&file, &sets).unwrap();
        let spec = s.runs.into_iter().find(|r| r.name == "joint-a1").unwrap();
        let mut mu = Vec::new();
        run(&spec, &file, &root().join("models"), &mut |t| {
            mu.push((
                t.time,
                t.internal_world.pair().fixed_rows::<3>(3).dot(&normal),
            ));
        })
        .unwrap();
        let after: Vec<(f64, f64)> = mu
            .into_iter()
            .filter(|p| p.0 > 0.012 && p.0 < 0.312)
            .collect();
        let rest = after.iter().rev().take(20).map(|p| p.1).sum::<f64>() / 20.0;
        let mut crossings = Vec::new();
        for w in after.windows(2) {
            let (a, b) = (w[0].1 - rest, w[1].1 - rest);
            if a.signum() != b.signum() && a != 0.0 {
                crossings.push(w[0].0 + (w[1].0 - w[0].0) * a / (a - b));
            }
        }
        // The first ten half-periods, while the ring is well above the noise of the settling.
        let half = (crossings[10] - crossings[0]) / 10.0;
        let rms =
            (after.iter().map(|p| (p.1 - rest).powi(2)).sum::<f64>() / after.len() as f64).sqrt();
        (1.0 / (2.0 * half), rms)
    };
    let design = Scenario::from_file(&file, &[]).unwrap().runs[0]
        .object
        .beam_design()
        .unwrap();
    let start = &cell.start_config;
    let beam = design.build(&start.ee[0], &start.ee[1]).unwrap();
    let held = beam::modes::frequencies(
        &beam,
        beam::modes::Boundary::ClampedClamped,
        beam::modes::ModeKind::BendingXz,
        1,
    )[0] / std::f64::consts::TAU;
    let (reference, rapier) = (ring("reference", None), ring("rapier", None));
    eprintln!("held mode {held:.2} Hz; reference {reference:?}, rapier {rapier:?}");
    for (plant, (f, _)) in [("reference", reference), ("rapier", rapier)] {
        assert!(
            (f / held - 1.0).abs() < 0.02,
            "{plant}: {f} Hz against {held} Hz"
        );
    }
    assert!(
        (reference.0 / rapier.0 - 1.0).abs() < 1e-3,
        "{reference:?} {rapier:?}"
    );
    let apart = (reference.1 / rapier.1 - 1.0).abs();
    assert!(apart < 0.005, "{reference:?} {rapier:?}");
    // A step error: halving both steps brings the plants closer still.
    let dt = Scenario::from_file(&file, &[]).unwrap().runs[0].plant.dt / 2.0;
    let (reference, rapier) = (ring("reference", Some(dt)), ring("rapier", Some(dt)));
    let halved = (reference.1 / rapier.1 - 1.0).abs();
    eprintln!("at {dt} s: reference {reference:?}, rapier {rapier:?}: {halved:.2e} vs {apart:.2e}");
    assert!(halved < 0.5 * apart, "{halved} vs {apart}");
}
