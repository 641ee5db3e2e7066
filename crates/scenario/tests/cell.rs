//! The cell of design notes §4: the compress-5mm start reproduces eq. (6.6).

use std::path::{Path, PathBuf};

use cooperative::planar::{planar_cooperative, planar_pose, unwrap_angle};
use scenario::Cell;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cell() -> Cell {
    Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models"))
        .expect("the committed cell loads")
}

#[test]
fn compress_5mm_start_reproduces_eq_6_6() {
    let cell = cell();
    let start = &cell.start_config;
    // Planar variables of the spatial end-effector poses (3-D forward kinematics of the full
    // models, braked joints included), angles unwrapped next to ϑ_a ∓ ϑ_r/2 = 0 and π.
    let t = cell.planar().unwrap().start;
    let refs = [t.theta_a - 0.5 * t.theta_r, t.theta_a + 0.5 * t.theta_r];
    let poses = [0, 1].map(|k| {
        let mut p = planar_pose(
            &start.ee[k],
            &cell.planar().unwrap().plane,
            cell.planar().unwrap().ee_axis,
        );
        p.theta = unwrap_angle(p.theta, refs[k]);
        p
    });
    let c = planar_cooperative(&poses[0], &poses[1]);
    let residual = [
        (c.p_a - t.p_a).amax(),
        (c.theta_a - t.theta_a).abs(),
        (c.p_r - t.p_r).amax(),
        (c.theta_r - t.theta_r).abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    println!(
        "eq. (6.6) residual: {residual:.3e} (p_a {:?}, ϑ_a {}, p_r {:?}, ϑ_r {})",
        c.p_a, c.theta_a, c.p_r, c.theta_r
    );
    assert!(residual < 1e-9);
    // Both end effectors move in one plane parallel to the planar frame (the wrist offset
    // d5 = −0.113 m puts it at x_W = 0.113 m for both arms).
    let n = cell.planar().unwrap().plane.normal();
    let offsets: Vec<f64> = start
        .ee
        .iter()
        .map(|x| x.translation.vector.dot(&n))
        .collect();
    assert!((offsets[0] - offsets[1]).abs() < 1e-12, "{offsets:?}");
    // Design notes §4: q2, q3, q5 = −0.832052, 0.098132, −0.836876 rad on both arms.
    for q in &start.q_planar {
        for (a, b) in q.iter().zip([-0.832052, 0.098132, -0.836876]) {
            assert!((a - b).abs() < 5e-7, "{q:?}");
        }
    }
}

#[test]
fn bad_cell_files_name_the_field() {
    let text = std::fs::read_to_string(root().join("scenarios/cell.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("testbed-cell-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [(&str, &str, &str, &str); 5] = [
        (
            "ee_axis = \"z\"",
            "ee_axis = \"w\"",
            "planar.ee_axis",
            "not one of",
        ),
        (
            "joint4 = 0.0\njoint6 = 1.5707963267948966",
            "joint4 = 0.0\njoint9 = 1.5707963267948966",
            "planar.braked.arm1.joint9",
            "no joint",
        ),
        (
            "p_r = [0.0984, 0.0]",
            "p_r = [6.0, 0.0]",
            "start",
            "unreachable",
        ),
        (
            "elbow = \"up\"",
            "elbow = \"sideways\"",
            "planar.elbow",
            "not `up`",
        ),
        (
            "ee_frame = \"ee\"",
            "ee_frame = \"tcp\"",
            "arms[0] (`arm1`).ee_frame",
            "not a frame",
        ),
    ];
    for (k, (from, to, field, reason)) in cases.iter().enumerate() {
        assert!(text.contains(from), "{from}");
        let path = dir.join(format!("cell{k}.toml"));
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let e = Cell::from_file(&path, &root().join("models")).expect_err("must be rejected");
        println!("{e}");
        assert_eq!(e.file, path);
        assert!(e.field.contains(field), "{e}");
        assert!(e.reason.contains(reason), "{e}");
    }
}

#[test]
fn quintic_profile_starts_and_ends_at_rest_and_phases_chain() {
    use scenario::task::{PlanarPhase, PlanarTask, Profile, quintic};
    assert_eq!(quintic(0.0), (0.0, 0.0));
    assert_eq!(quintic(1.0), (1.0, 0.0));
    // ds/dτ is the derivative of s: central difference.
    for k in 1..10 {
        let t = k as f64 / 10.0;
        let d = (quintic(t + 1e-6).0 - quintic(t - 1e-6).0) / 2e-6;
        assert!((d - quintic(t).1).abs() < 1e-8);
    }
    let start = cell().planar().unwrap().start;
    let squeeze = PlanarPhase {
        start: None,
        duration: 1.0,
        p_a: nalgebra::Vector2::zeros(),
        theta_a: 0.0,
        p_r: nalgebra::Vector2::new(-0.005, 0.0),
        theta_r: 0.0,
        profile: Profile::Quintic,
    };
    let turn = PlanarPhase {
        duration: 2.0,
        theta_a: 0.3,
        p_r: nalgebra::Vector2::zeros(),
        ..squeeze
    };
    let task = PlanarTask {
        start,
        phases: vec![squeeze, turn],
    };
    let scenario::task::PlanarReference { x: mid, rate, .. } = task.at(0.5);
    assert!(
        (mid.p_r.x - (start.p_r.x - 0.0025)).abs() < 1e-15,
        "half-way at half time (symmetric profile)"
    );
    assert!(
        (rate.p_r.x - (-0.005 * 1.875)).abs() < 1e-12,
        "peak speed 15/8 of the mean"
    );
    let goal = task.goal();
    // The squeezed p_r, carried by the 0.3 rad absolute rotation.
    let squeezed =
        nalgebra::Rotation2::new(0.3) * nalgebra::Vector2::new(start.p_r.x - 0.005, start.p_r.y);
    assert!(
        (goal.p_r - squeezed).norm() < 1e-15
            && (goal.theta_a - (start.theta_a + 0.3)).abs() < 1e-15
    );
    assert_eq!(task.motion_time(), 3.0);
}

#[test]
fn relative_position_turns_with_the_absolute_rotation() {
    use scenario::task::{PlanarPhase, PlanarTask, Profile};
    let start = cell().planar().unwrap().start;
    let turn = PlanarPhase {
        start: None,
        duration: 1.0,
        p_a: nalgebra::Vector2::zeros(),
        theta_a: 0.3,
        p_r: nalgebra::Vector2::zeros(),
        theta_r: 0.0,
        profile: Profile::Quintic,
    };
    let task = PlanarTask {
        start,
        phases: vec![turn],
    };
    for t in [0.0, 0.3, 0.5, 1.0, 2.0] {
        let scenario::task::PlanarReference { x, rate, .. } = task.at(t);
        // The length of p_r is kept and its angle follows ϑ_a: a rigid motion of the object.
        assert!((x.p_r.norm() - start.p_r.norm()).abs() < 1e-15);
        let angle = x.p_r.y.atan2(x.p_r.x) - start.p_r.y.atan2(start.p_r.x);
        assert!((angle - (x.theta_a - start.theta_a)).abs() < 1e-12);
        // The rate is the derivative of the pose (central difference).
        let h = 1e-6;
        let d = (task.at(t + h).x.p_r - task.at(t - h).x.p_r) / (2.0 * h);
        assert!((d - rate.p_r).norm() < 1e-8, "t = {t}: {d} vs {}", rate.p_r);
    }
}

/// The flat vector `[p_a, ϑ_a, p_r, ϑ_r]` of cooperative variables (or their rates).
fn flat(c: &cooperative::planar::PlanarCooperative) -> [f64; 6] {
    [c.p_a.x, c.p_a.y, c.theta_a, c.p_r.x, c.p_r.y, c.theta_r]
}

#[test]
fn every_profile_gives_rates_and_accelerations_that_are_the_derivatives_of_its_pose() {
    use scenario::task::{PlanarPhase, PlanarTask, Profile};
    let start = cell().planar().unwrap().start;
    let base = PlanarPhase {
        start: None,
        duration: 1.0,
        p_a: nalgebra::Vector2::zeros(),
        theta_a: 0.0,
        p_r: nalgebra::Vector2::zeros(),
        theta_r: 0.0,
        profile: Profile::Quintic,
    };
    // A squeeze and a rotation (p_r carried by ϑ_a), a chirp, and a ramped circle with a
    // sinusoidal rotation overlapping a squeeze.
    let task = PlanarTask {
        start,
        phases: vec![
            PlanarPhase {
                p_r: nalgebra::Vector2::new(-0.005, 0.001),
                theta_a: 0.3,
                ..base
            },
            PlanarPhase {
                duration: 2.0,
                p_r: nalgebra::Vector2::new(0.002, 0.0),
                theta_r: 0.01,
                profile: Profile::Chirp { f0: 1.0, f1: 4.0 },
                ..base
            },
            PlanarPhase {
                duration: 2.5,
                p_a: nalgebra::Vector2::new(0.0, 0.1),
                theta_a: 0.2,
                profile: Profile::Periodic {
                    period: 1.0,
                    ramp: 0.5,
                },
                ..base
            },
            PlanarPhase {
                start: Some(3.5),
                p_r: nalgebra::Vector2::new(-0.005, 0.0),
                ..base
            },
        ],
    };
    assert_eq!(task.motion_time(), 5.5);
    let h = 1e-5;
    for k in 1..110 {
        let t = k as f64 * 0.05 + 0.0123;
        let r = task.at(t);
        let (x0, xp, xm) = (flat(&r.x), flat(&task.at(t + h).x), flat(&task.at(t - h).x));
        let (v, a) = (flat(&r.rate), flat(&r.acceleration));
        for i in 0..6 {
            let d1 = (xp[i] - xm[i]) / (2.0 * h);
            let d2 = (xp[i] - 2.0 * x0[i] + xm[i]) / (h * h);
            assert!(
                (d1 - v[i]).abs() < 1e-6,
                "t = {t}, rate {i}: {d1} vs {}",
                v[i]
            );
            assert!(
                (d2 - a[i]).abs() < 2e-3,
                "t = {t}, acceleration {i}: {d2} vs {}",
                a[i]
            );
        }
    }
    // The ramped circle: back at its start after 2 turns (duration − ramp = 2 periods), at rest
    // at both ends; at full speed 2π r / period in between.
    let before = flat(&task.at(2.999).x);
    let after = flat(&task.at(5.5).x);
    let mid = task.at(4.25);
    assert!((mid.rate.p_a.norm() - std::f64::consts::TAU * 0.1).abs() < 1e-9);
    assert!(task.at(5.5).rate.p_a.norm() < 1e-12 && task.at(3.0).rate.p_a.norm() < 1e-12);
    assert!(
        ((after[0] - before[0]).abs() + (after[1] - before[1]).abs()) < 1e-6,
        "{before:?} {after:?}"
    );
}
