//! The `run-scenario` binary: `model` and `gen-urdf` outputs, and bad input giving exit code 2
//! with a message naming the file and the field (never a panic).

mod common;

use common::{run, scratch, stderr};
use std::path::{Path, PathBuf};
use std::process::Output;

/// Exit code 2, a one-line error naming every `needle`, and no panic.
fn assert_bad_input(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{err}` should name `{n}`");
    }
}

fn edited_urdf(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/smart3s_6ax.urdf"),
    )
    .unwrap();
    let path = scratch("cli", name).keep().join("robot.urdf");
    std::fs::write(&path, edit(text)).unwrap();
    path
}

#[test]
fn model_json_has_the_documented_keys_and_the_library_values() {
    let q = [0.3, -0.5, 0.2, 0.1, -0.7, 0.4];
    let qs = q.map(|v| v.to_string()).join(",");
    let o = run(&[
        "model",
        "smart3s_6ax",
        "--q",
        &qs,
        "--frame",
        "ee",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let matrix = |key: &str| -> Vec<Vec<f64>> { serde_json::from_value(v[key].clone()).unwrap() };
    let names: Vec<String> = serde_json::from_value(v["joint_names"].clone()).unwrap();
    assert_eq!(
        names,
        ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]
    );
    let (pose, jac, m) = (matrix("pose"), matrix("jacobian"), matrix("mass_matrix"));
    let g: Vec<f64> = serde_json::from_value(v["gravity"].clone()).unwrap();
    assert_eq!(
        (
            pose.len(),
            pose[0].len(),
            jac.len(),
            jac[0].len(),
            g.len(),
            m.len()
        ),
        (4, 4, 6, 6, 6, 6)
    );
    assert_eq!(pose[3], [0.0, 0.0, 0.0, 1.0]);

    let model = robot::Model::from_urdf_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("models/smart3s_6ax.urdf"),
    )
    .unwrap();
    let mut ws = robot::Workspace::new(&model);
    robot::forward_kinematics(&model, &mut ws, &q);
    let t = ws.frame_placements[model.frame_index("ee").unwrap()].to_homogeneous();
    let mut j = nalgebra::Matrix6xX::zeros(6);
    robot::frame_jacobian(&model, &ws, model.frame_index("ee").unwrap(), &mut j);
    let gl = robot::gravity(&model, &mut ws, &q).clone();
    let ml = robot::crba(&model, &mut ws, &q).clone();
    // JSON carries shortest round-trip decimals: the values are the library's to the last bit.
    for r in 0..4 {
        for c in 0..4 {
            assert_eq!(pose[r][c], t[(r, c)]);
        }
    }
    for r in 0..6 {
        assert_eq!(g[r], gl[r]);
        for c in 0..6 {
            assert_eq!(jac[r][c], j[(r, c)]);
            assert_eq!(m[r][c], ml[(r, c)]);
        }
    }
}

#[test]
fn model_text_output_shows_every_block() {
    let o = run(&[
        "model",
        "smart3s_7ax",
        "--q",
        "0.4,1.5707963267948966,-0.83,0.1,0,-0.84,-1.57",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for block in [
        "pose (4×4",
        "jacobian (6×7",
        "gravity g(q)",
        "mass matrix M(q)",
    ] {
        assert!(out.contains(block), "missing `{block}` in\n{out}");
    }
}

#[test]
fn model_rejects_a_wrong_number_of_joint_values() {
    assert_bad_input(
        &run(&["model", "smart3s_6ax", "--q", "0,0,0"]),
        &["--q", "3 values", "6 joints"],
    );
}

#[test]
fn model_rejects_an_unknown_frame_and_an_unknown_robot() {
    assert_bad_input(
        &run(&[
            "model",
            "smart3s_6ax",
            "--q",
            "0,0,0,0,0,0",
            "--frame",
            "tcp",
        ]),
        &["--frame", "tcp"],
    );
    assert_bad_input(
        &run(&["model", "smart4", "--q", "0"]),
        &["smart4", "smart3s_6ax"],
    );
    assert_bad_input(
        &run(&["model", "/nonexistent/robot.urdf", "--q", "0"]),
        &["/nonexistent/robot.urdf", "cannot read"],
    );
}

#[test]
fn model_rejects_a_urdf_with_a_negative_mass() {
    let p = edited_urdf("negmass", |t| {
        t.replacen("<mass value=\"", "<mass value=\"-", 1)
    });
    assert_bad_input(
        &run(&["model", p.to_str().unwrap(), "--q", "0,0,0,0,0,0"]),
        &[p.to_str().unwrap(), "link `base_link` inertial/mass"],
    );
}

#[test]
fn model_rejects_a_urdf_with_an_unknown_joint_type() {
    let p = edited_urdf("jointtype", |t| {
        t.replace("type=\"revolute\"", "type=\"rotary\"")
    });
    assert_bad_input(
        &run(&["model", p.to_str().unwrap(), "--q", "0,0,0,0,0,0"]),
        &["joint `joint1` type", "unknown joint type `rotary`"],
    );
}

#[test]
fn model_rejects_a_urdf_with_a_non_positive_definite_inertia() {
    let p = edited_urdf("inertia", |t| t.replacen("izz=\"", "izz=\"-", 2));
    assert_bad_input(
        &run(&["model", p.to_str().unwrap(), "--q", "0,0,0,0,0,0"]),
        &["inertial/inertia", "not positive definite"],
    );
}

#[test]
fn model_rejects_a_urdf_with_a_missing_field() {
    let p = edited_urdf("missing", |t| t.replacen("<child link=\"link1\"/>", "", 1));
    assert_bad_input(
        &run(&["model", p.to_str().unwrap(), "--q", "0,0,0,0,0,0"]),
        &["joint `joint1` child", "missing"],
    );
}

#[test]
fn gen_urdf_check_confirms_the_committed_urdfs() {
    let o = run(&["gen-urdf", "--check"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn gen_urdf_rejects_a_bad_specification_and_writes_nothing() {
    let dir = scratch("cli", "spec");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/smart3s_6ax.toml"),
    )
    .unwrap();
    std::fs::write(
        dir.join("smart3s_6ax.toml"),
        text.replacen(
            "wall = 0.02, density = 7200.0",
            "wall = 0.02, density = -7200.0",
            1,
        ),
    )
    .unwrap();
    let o = run(&["gen-urdf", "--models", dir.to_str().unwrap()]);
    assert_bad_input(
        &o,
        &["smart3s_6ax.toml", "base.parts[0] (`pedestal`).density"],
    );
    assert!(!dir.join("smart3s_6ax.urdf").exists());
}

#[test]
fn generated_urdfs_round_trip_through_the_loader() {
    let dir = scratch("cli", "regen");
    for name in ["smart3s_6ax", "smart3s_7ax"] {
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/{name}.toml")),
            dir.join(format!("{name}.toml")),
        )
        .unwrap();
    }
    let o = run(&["gen-urdf", "--models", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["smart3s_6ax", "smart3s_7ax"] {
        let fresh = std::fs::read(dir.join(format!("{name}.urdf"))).unwrap();
        let committed = std::fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/{name}.urdf")),
        )
        .unwrap();
        assert!(
            fresh == committed,
            "{name}: the generator is not deterministic"
        );
    }
}

#[test]
fn help_teaches_and_usage_errors_exit_2() {
    let o = run(&["--help"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("run-scenario model smart3s_6ax"));
    assert_eq!(run(&["model"]).status.code(), Some(2));
    assert_eq!(run(&["no-such-command"]).status.code(), Some(2));
}
