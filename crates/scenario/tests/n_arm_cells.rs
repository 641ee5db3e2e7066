//! Cells of N ≥ 2 arms whose start is each arm's `q0` (joint positions of its full model):
//! `scenarios/three-arm-cell.toml` and `four-arm-cell.toml` stand as their comments derive, a
//! `q0` cell has no planar set-up and says so, and bad `q0` cells name the file, field and reason.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Vector3};
use scenario::Cell;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn load(file: &str) -> Cell {
    Cell::from_file(&root().join("scenarios").join(file), &root().join("models"))
        .unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// The approach axis (EE z) of an end-effector pose, in W.
fn approach(x: &Isometry3<f64>) -> Vector3<f64> {
    x.rotation * Vector3::z()
}

#[test]
fn n_arm_cells_face_their_centre() {
    let thesis = load("cell.toml");
    let (q1, p1) = (&thesis.start_config.q_full[0], thesis.start_config.ee[0]);
    // Arm 1's approach axis points along +y_W at the thesis' start.
    let z1 = approach(&p1);
    assert!((z1 - Vector3::y()).amax() < 1e-15, "{z1}");
    for (file, n, rho) in [
        ("three-arm-cell.toml", 3, 0.1),
        ("four-arm-cell.toml", 4, 0.15),
    ] {
        let cell = load(file);
        assert_eq!(cell.arms.len(), n, "{file}");
        assert!(cell.planar.is_none() && cell.start_config.q_planar.is_empty());
        let c = p1.translation.vector + rho * z1;
        let ee = &cell.start_config.ee;
        let (mut radius, mut angle, mut height, mut facing) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        let d1 = p1.translation.vector - c;
        for (k, x) in ee.iter().enumerate() {
            // Every arm starts at arm 1's start joints, nothing braked (no slide).
            assert_eq!(&cell.start_config.q_full[k], q1, "{file} arm {k}");
            assert!(cell.arms[k].braked.is_empty());
            let d = x.translation.vector - c;
            radius = radius.max((d.norm() - rho).abs());
            height = height.max(d.z.abs());
            let turn = d1.y.atan2(d1.x) + std::f64::consts::TAU * k as f64 / n as f64;
            let want = Vector3::new(turn.cos(), turn.sin(), 0.0) * rho;
            angle = angle.max((d - want).amax());
            facing = facing.max((approach(x) + d / rho).amax());
        }
        println!(
            "{file}: |p_k − c| − ρ ≤ {radius:.1e}, p_k − c off the turned p_1 − c ≤ {angle:.1e} m, \
             height ≤ {height:.1e}, approach axis off (c − p_k)/ρ ≤ {facing:.1e}"
        );
        // Measured (three arms; four): radius 9.0e-16, 8.0e-16 m; angle 1.1e-15, 8.0e-16 m;
        // height 2.8e-17 m on both; facing 1.2e-14, 5.6e-15 (a direction: the positions'
        // round-off over ρ). Asserted at about ten times: 1e-14 m for the positions, 1e-13 for
        // the direction.
        for (what, e, tol) in [
            ("radius", radius, 1e-14),
            ("angle", angle, 1e-14),
            ("height", height, 1e-14),
            ("facing", facing, 1e-13),
        ] {
            assert!(e < tol, "{file}: {what} {e:e}");
        }
        // The distance between neighbouring grasps: ρ·√3 for three arms, ρ·√2 for four.
        let chord = (ee[1].translation.vector - ee[0].translation.vector).norm();
        let want = 2.0 * rho * (std::f64::consts::PI / n as f64).sin();
        assert!((chord - want).abs() < 1e-14, "{file}: {chord} vs {want}");
        if n == 3 {
            assert!((chord - 0.1 * 3f64.sqrt()).abs() < 1e-14, "{chord}");
        }
        // The bases stand well apart (pedestals of radius 0.25 m).
        for i in 0..n {
            for j in 0..i {
                let gap = (cell.arms[i].base.translation.vector
                    - cell.arms[j].base.translation.vector)
                    .norm();
                assert!(gap >= 1.0, "{file}: bases {i} and {j} {gap} m apart");
            }
        }
    }
}

#[test]
fn a_q0_cell_has_no_planar_set_up_and_says_so() {
    let cell = load("three-arm-cell.toml");
    let e = cell.planar().expect_err("no planar set-up");
    println!("{e}");
    assert!(e.file.ends_with("scenarios/three-arm-cell.toml"), "{e}");
    assert_eq!(e.field, "planar");
    assert!(
        e.reason.contains("missing") && e.reason.contains("q0"),
        "{e}"
    );
    let start = cell.start_pose(&load("cell.toml").planar().unwrap().start);
    assert!(start.is_err_and(|why| why.contains("planar")));
}

/// The thesis' cell given as `q0` (its planar start's joints): the same end-effector poses, and
/// the slide of arm 2 braked at its q0 as the whole-arm laws expect; no planar set-up.
#[test]
fn the_thesis_cell_as_q0_reproduces_its_start() {
    let thesis = load("cell.toml");
    let text = std::fs::read_to_string(root().join("scenarios/cell.toml")).unwrap();
    let arms = &text[..text.find("# Regulation experiments").unwrap()];
    let q = &thesis.start_config.q_full;
    let parts: Vec<&str> = arms.split("ee_frame = \"ee\"").collect();
    assert_eq!(parts.len(), 3);
    let with_q0 = format!(
        "{}ee_frame = \"ee\"\nq0 = {:?}{}ee_frame = \"ee\"\nq0 = {:?}{}",
        parts[0], q[0], parts[1], q[1], parts[2]
    );
    let dir = std::env::temp_dir().join(format!("testbed-q0-cell-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cell.toml");
    std::fs::write(&path, &with_q0).unwrap();
    let cell = Cell::from_file(&path, &root().join("models")).unwrap_or_else(|e| panic!("{e}"));
    assert!(cell.planar.is_none());
    assert_eq!(&cell.start_config.q_full, q);
    assert_eq!(cell.start_config.ee, thesis.start_config.ee);
    assert!(cell.arms[0].braked.is_empty());
    // Joint 0 of the 7-axis arm is its slide (`joint7`), at 0.4 m.
    assert_eq!(cell.arms[1].braked, vec![(0, 0.4)]);
    assert_eq!(cell.arms[1].model.joints[0].name, "joint7");
}

#[test]
fn bad_q0_cells_name_the_file_the_field_and_the_reason() {
    let three = std::fs::read_to_string(root().join("scenarios/three-arm-cell.toml")).unwrap();
    let four = std::fs::read_to_string(root().join("scenarios/four-arm-cell.toml")).unwrap();
    let thesis = std::fs::read_to_string(root().join("scenarios/cell.toml")).unwrap();
    let q0_table = "q0 = { joint1 = 1.5707963267948966, joint2 = -0.8320517551594651, joint3 = 0.09813171278913191, joint4 = 0.0, joint5 = -0.8368762844245634, joint6 = 1.5707963267948966 }";
    let q0_list = "q0 = [1.5707963267948966, -0.8320517551594651, 0.09813171278913191, 0.0, -0.8368762844245634, 1.5707963267948966]";
    let planar = &thesis[thesis.find("[planar]").unwrap()..];
    let start = &thesis[thesis.find("[start]").unwrap()..];
    let last_arm = &three[three.find("# θ_3").unwrap()..];
    // (case, file text, field, reason)
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "q0 on some arms only",
            three.replacen(q0_table, "", 2),
            "arms[0] (`arm1`).q0",
            "missing",
        ),
        (
            "q0 and [start]",
            format!("{three}\n{start}"),
            "start",
            "not both",
        ),
        (
            "q0 and [planar]",
            format!("{three}\n{}", &planar[..planar.find("[start]").unwrap()]),
            "planar",
            "q0",
        ),
        (
            "a list of the wrong length",
            four.replacen(", 1.5707963267948966]", "]", 1),
            "arms[0] (`arm1`).q0",
            "5 values given; `smart3s_6ax` has 6 joints",
        ),
        (
            "a joint the model does not have",
            three.replacen("joint4 = 0.0", "joint9 = 0.0", 1),
            "arms[0] (`arm1`).q0.joint9",
            "no joint `joint9`",
        ),
        (
            "a joint left out",
            three.replacen("joint4 = 0.0, ", "", 1),
            "arms[0] (`arm1`).q0.joint4",
            "missing",
        ),
        (
            "a joint beyond its limits",
            {
                // Arm 2's only: arm 1 is checked first.
                let second = three.match_indices(q0_table).nth(1).unwrap().0;
                let (head, tail) = three.split_at(second);
                let beyond = q0_table.replace("joint1 = 1.57", "joint1 = 3.57");
                format!("{head}{}", tail.replacen(q0_table, &beyond, 1))
            },
            "arms[1] (`arm2`).q0.joint1",
            "arm `arm2`, joint `joint1`: 3.5707963267948966 is outside the joint limits",
        ),
        (
            "not a number",
            four.replacen(q0_list, "q0 = [1.0, 0.0, 0.0, \"x\", 0.0, 0.0]", 1),
            "arms[0] (`arm1`).q0[3]",
            "not a number",
        ),
        (
            "neither list nor table",
            four.replacen(q0_list, "q0 = 1.0", 1),
            "arms[0] (`arm1`).q0",
            "expected a list",
        ),
        (
            "one arm",
            three[..three.find("# θ_2").unwrap()].to_string(),
            "arms",
            "at least two arms",
        ),
        (
            "no start of either form",
            thesis[..thesis.find("# Regulation experiments").unwrap()].to_string(),
            "start",
            "missing",
        ),
        (
            "[start] without [planar]",
            format!(
                "{}\n{start}",
                &thesis[..thesis.find("# Regulation experiments").unwrap()]
            ),
            "planar",
            "missing",
        ),
        (
            "a planar cell of three arms",
            thesis.replacen(
                "[planar]",
                &format!("{}\n[planar]", last_arm.replace(q0_table, "")),
                1,
            ),
            "arms",
            "exactly two arms",
        ),
        (
            "two arms of one name",
            three.replacen("name = \"arm3\"", "name = \"arm2\"", 1),
            "arms[2].name",
            "earlier arm",
        ),
    ];
    let dir = std::env::temp_dir().join(format!("testbed-bad-q0-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (k, (case, text, field, reason)) in cases.iter().enumerate() {
        let path = dir.join(format!("cell{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let e = Cell::from_file(&path, &root().join("models"))
            .err()
            .unwrap_or_else(|| panic!("{case}: must be rejected"));
        println!("{case}: {e}");
        assert_eq!(e.file, path, "{case}");
        assert_eq!(e.field, *field, "{case}: {e}");
        assert!(e.reason.contains(reason), "{case}: {e}");
    }
}
