//! Scenario files: every committed one parses; malformed ones are rejected naming the field.

use std::path::{Path, PathBuf};

use scenario::Scenario;
use scenario::spec::{ControllerKind, ObjectSpec};

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

#[test]
fn every_committed_scenario_parses() {
    for entry in std::fs::read_dir(scenarios()).unwrap() {
        let path = entry.unwrap().path();
        // Cell files (`cell.toml`, `panda-cell.toml`) are read by the cell crate.
        if path.extension().is_some_and(|e| e == "toml")
            && path
                .file_stem()
                .is_some_and(|s| !s.to_string_lossy().ends_with("cell"))
        {
            let s = Scenario::from_file(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            assert!(!s.runs.is_empty(), "{}", path.display());
        }
    }
}

#[test]
fn compress_5mm_has_the_six_schemes_for_each_object() {
    let s = Scenario::from_file(&scenarios().join("compress-5mm.toml"), &[]).unwrap();
    // Six filtering schemes per object, then master/slave and leader/follower per object.
    assert_eq!(s.runs.len(), 12 + 4);
    for rigid in [false, true] {
        let runs: Vec<_> = s
            .runs
            .iter()
            .filter(|r| matches!(r.object, ObjectSpec::Rigid { .. }) == rigid)
            .collect();
        let classic: Vec<_> = runs
            .iter()
            .map(|r| r.controller.kind)
            .filter(|k| !matches!(k, ControllerKind::Joint | ControllerKind::Operational))
            .collect();
        assert_eq!(
            classic,
            [ControllerKind::MasterSlave, ControllerKind::LeaderFollower]
        );
        for kind in [ControllerKind::Joint, ControllerKind::Operational] {
            let mut schemes: Vec<(f64, bool)> = runs
                .iter()
                .filter(|r| r.controller.kind == kind)
                .map(|r| {
                    (
                        r.controller.alpha.unwrap(),
                        r.controller.force_loop.unwrap(),
                    )
                })
                .collect();
            schemes.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(schemes, [(0.5, true), (1.0, false), (1.0, true)]);
        }
    }
    // Variants inherit what they do not change.
    let r = s
        .runs
        .iter()
        .find(|r| r.name == "joint-a05-loop-rigid")
        .unwrap();
    assert_eq!((r.plant.dt, r.plant.substeps, r.duration), (0.001, 4, 4.0));
    assert_eq!(r.phases.len(), 1);
}

#[test]
fn overrides_apply_to_every_variant() {
    let sets = [
        "duration=1.5".to_string(),
        "plant.kind=reference".to_string(),
    ];
    let s = Scenario::from_file(&scenarios().join("compress-5mm.toml"), &sets).unwrap();
    assert!(
        s.runs
            .iter()
            .all(|r| r.duration == 1.5 && r.plant.kind == scenario::spec::PlantKind::Reference)
    );
}

#[test]
fn sampling_options_parse_and_kinematic_control_refuses_them() {
    let sets = [
        "controller.velocity=\"difference\"".to_string(),
        "controller.delay=1".to_string(),
        "sensor.resolver_quantum=1e-5".to_string(),
    ];
    let s = Scenario::from_file(&scenarios().join("compress-5mm.toml"), &sets).unwrap();
    for r in &s.runs {
        assert_eq!(
            r.controller.velocity,
            scenario::sampling::VelocitySource::Difference
        );
        assert_eq!(r.controller.delay, 1);
        assert_eq!(r.sensor.resolver_quantum, Some(1e-5));
    }
    for set in ["controller.delay=1", "controller.velocity=\"difference\""] {
        let e = Scenario::from_file(&scenarios().join("clik-singular.toml"), &[set.to_string()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("controller") && e.contains("kinematic"), "{e}");
    }
}

#[test]
fn joint_gains_are_one_list_for_both_arms_or_one_per_arm() {
    use scenario::controllers::{JointGains, ResolvedController};
    let set = |s: &str| vec![s.to_string()];
    let per_arm = vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
    let s = Scenario::from_file(
        &scenarios().join("panda-squeeze.toml"),
        &set("controller.kd=[[1, 2, 3], [4, 5, 6]]"),
    )
    .unwrap();
    for r in &s.runs {
        assert_eq!(r.controller.kd, Some(JointGains::PerArm(per_arm.clone())));
        match r.controller(2) {
            ResolvedController::Joint { k_d, .. } => assert_eq!(k_d.per_arm(2), per_arm),
            ResolvedController::Operational { k_d_joint, .. } => {
                assert_eq!(k_d_joint.per_arm(2), per_arm)
            }
            other => panic!("{other:?}"),
        }
    }
    for (sets, file, field, reason) in [
        (
            set("controller.kp=[1, 2, 3, 4]"),
            "compress-5mm.toml",
            "controller.kp",
            "one such list per arm",
        ),
        (
            set("controller.kd=[[1, 2, 3], [4, 5, -6]]"),
            "compress-5mm.toml",
            "controller.kd",
            "got -6",
        ),
        (
            // Its master/slave and leader/follower variants.
            set("controller.kd=[[1, 2, 3], [4, 5, 6]]"),
            "compress-5mm.toml",
            "controller.kd",
            "one arm's gains",
        ),
    ] {
        let e = Scenario::from_file(&scenarios().join(file), &sets)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field) && e.contains(reason), "{e}");
    }
}

#[test]
fn one_list_of_gains_per_arm_of_the_cell() {
    let file = scenarios().join("mixed-squeeze.toml");
    let s = Scenario::from_file(
        &file,
        &["controller.kd=[[1, 2, 3], [4, 5, 6], [7, 8, 9]]".into()],
    )
    .unwrap();
    let e = match scenario::Variant::compile(&s.runs[0], &file, &scenarios().join("../models")) {
        Ok(_) => panic!("three lists for two arms were taken"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("controller.kd") && e.contains("3 given, the cell has 2 arms"),
        "{e}"
    );
}
