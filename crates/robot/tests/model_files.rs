//! The model files: committed URDFs are exactly what the generator writes; physical parameters
//! are sane; bad files give errors naming the file, the field and the reason.

mod common;

use std::path::Path;

use common::{ROBOTS, models_dir, spec};
use robot::spec::RobotSpec;
use robot::{Model, ModelError, generate_urdf};

#[test]
fn committed_urdfs_are_byte_identical_to_a_fresh_generation() {
    for name in ROBOTS {
        let committed = std::fs::read_to_string(models_dir().join(format!("{name}.urdf"))).unwrap();
        assert!(
            committed == generate_urdf(&spec(name)),
            "models/{name}.urdf is stale: run `run-scenario gen-urdf`"
        );
    }
}

#[test]
fn loaded_model_carries_the_specified_drive_and_mass_parameters() {
    for name in ROBOTS {
        let (spec, model) = (spec(name), common::model(name));
        assert_eq!(model.dof(), spec.joints.len());
        for (j, s) in model.joints.iter().zip(&spec.joints) {
            assert_eq!(j.name, s.name);
            assert!((j.armature - s.motor.reflected_inertia()).abs() <= 1e-12 * j.armature);
            assert_eq!(
                (
                    j.friction.viscous,
                    j.friction.coulomb,
                    j.friction.velocity_threshold
                ),
                (
                    s.friction.viscous,
                    s.friction.coulomb,
                    s.friction.velocity_threshold
                )
            );
            assert_eq!(
                (j.limits.lower, j.limits.upper, j.limits.effort),
                (s.limits.lower, s.limits.upper, s.limits.effort)
            );
        }
        // Every moving mass of the specification is in the model: links plus the flange's
        // sensor and adapter, merged into the last body.
        let spec_mass: f64 = (0..spec.joints.len())
            .map(|i| spec.link_inertia(i).mass)
            .sum::<f64>()
            + robot::spec::body_inertia(&spec.flange.parts).mass;
        assert!((model.moving_mass() - spec_mass).abs() < 1e-9 * spec_mass);
        println!("{name}: moving mass {:.2} kg", model.moving_mass());
    }
}

#[test]
fn friction_law_is_continuous_and_linear_below_the_threshold() {
    // Eq. (6.4) at both sides of the threshold q̇_s, and its slope F_v + F_c/q̇_s inside.
    let f = robot::Friction {
        viscous: 3.0,
        coulomb: 4.0,
        velocity_threshold: 0.05,
    };
    let qs = f.velocity_threshold;
    assert!((f.torque(qs) - (3.0 * qs + 4.0)).abs() < 1e-15);
    assert!((f.torque(qs * (1.0 - 1e-12)) - f.torque(qs)).abs() < 1e-9);
    assert!((f.torque(-0.01) - (3.0 + 4.0 / qs) * -0.01).abs() < 1e-15);
    assert_eq!(f.torque(0.0), 0.0);
    assert!((f.torque(-1.0) + 7.0).abs() < 1e-15);
}

fn urdf_error(edit: impl Fn(String) -> String) -> ModelError {
    let text = edit(std::fs::read_to_string(models_dir().join("smart3s_6ax.urdf")).unwrap());
    Model::from_urdf_str(&text, Path::new("bad.urdf"))
        .expect_err("the edited URDF must be rejected")
}

fn spec_error(edit: impl Fn(String) -> String) -> ModelError {
    let text = edit(std::fs::read_to_string(models_dir().join("smart3s_6ax.toml")).unwrap());
    RobotSpec::from_toml_str(&text, Path::new("bad.toml"))
        .expect_err("the edited specification must be rejected")
}

fn assert_names(e: &ModelError, file: &str, field: &str, reason: &str) {
    let msg = e.to_string();
    println!("{msg}");
    assert_eq!(e.file, Path::new(file));
    assert!(
        e.field.contains(field),
        "field `{}` should name `{field}`",
        e.field
    );
    assert!(msg.contains(reason), "`{msg}` should say `{reason}`");
}

#[test]
fn urdf_with_a_negative_mass_is_rejected() {
    let e = urdf_error(|t| t.replacen("<mass value=\"", "<mass value=\"-", 3));
    assert_names(&e, "bad.urdf", "inertial/mass", "≥ 0");
}

#[test]
fn urdf_with_a_non_positive_definite_inertia_is_rejected() {
    let e = urdf_error(|t| {
        let at = t.find("<link name=\"link3\">").unwrap();
        let i = at + t[at..].find("ixx=\"").unwrap() + 5;
        format!("{}-{}", &t[..i], &t[i..])
    });
    assert_names(
        &e,
        "bad.urdf",
        "link `link3` inertial/inertia",
        "not positive definite",
    );
}

#[test]
fn urdf_violating_the_triangle_inequality_is_rejected() {
    let e = urdf_error(|t| {
        let at = t.find("<link name=\"link2\">").unwrap();
        let i = at + t[at..].find("izz=\"").unwrap() + 5;
        format!("{}1000{}", &t[..i], &t[i..])
    });
    assert_names(
        &e,
        "bad.urdf",
        "link `link2` inertial/inertia",
        "triangle inequality",
    );
}

#[test]
fn urdf_with_an_unknown_joint_type_is_rejected() {
    let e = urdf_error(|t| {
        t.replace(
            "<joint name=\"joint3\" type=\"revolute\">",
            "<joint name=\"joint3\" type=\"helical\">",
        )
    });
    assert_names(
        &e,
        "bad.urdf",
        "joint `joint3` type",
        "unknown joint type `helical`",
    );
}

#[test]
fn urdf_with_a_missing_element_is_rejected() {
    let e = urdf_error(|t| t.replacen("<parent link=\"link2\"/>", "", 1));
    assert_names(&e, "bad.urdf", "joint `joint3` parent", "missing <parent");
    let e = urdf_error(|t| {
        let at = t.find("<link name=\"link4\">").unwrap();
        let i = at + t[at..].find("<mass").unwrap();
        let j = i + t[i..].find("/>").unwrap() + 2;
        format!("{}{}", &t[..i], &t[j..])
    });
    assert_names(
        &e,
        "bad.urdf",
        "link `link4` inertial/mass",
        "missing <mass",
    );
}

#[test]
fn urdf_with_a_bad_transmission_value_is_rejected() {
    let e = urdf_error(|t| {
        t.replacen(
            "<drake:rotor_inertia value=\"",
            "<drake:rotor_inertia value=\"x",
            1,
        )
    });
    assert_names(
        &e,
        "bad.urdf",
        "transmission `joint1_transmission` rotor_inertia",
        "not a number",
    );
}

#[test]
fn specification_with_a_missing_field_is_rejected() {
    let e = spec_error(|t| t.replacen("dh = { a = 0.61, d = 0.0,", "dh = { d = 0.0,", 1));
    assert_names(&e, "bad.toml", "line", "missing field `a`");
}

#[test]
fn specification_with_an_unknown_field_is_rejected() {
    let e = spec_error(|t| t.replacen("ee_offset = 0.10", "ee_offset = 0.10\nee_ofset = 0.2", 1));
    assert_names(&e, "bad.toml", "line", "unknown field `ee_ofset`");
}

#[test]
fn specification_with_a_negative_mass_is_rejected() {
    let e = spec_error(|t| {
        t.replacen(
            "radius = 0.07, mass = 16.0",
            "radius = 0.07, mass = -16.0",
            1,
        )
    });
    assert_names(
        &e,
        "bad.toml",
        "joints[1] (`joint2`).parts[3] (`joint3_drive`).mass",
        "> 0",
    );
}

#[test]
fn specification_with_inverted_limits_is_rejected() {
    let e = spec_error(|t| {
        t.replacen(
            "lower = -2.356, upper = 2.356",
            "lower = 2.356, upper = -2.356",
            1,
        )
    });
    assert_names(
        &e,
        "bad.toml",
        "joints[1] (`joint2`).limits",
        "lower < upper",
    );
}

#[test]
fn specification_with_an_unknown_joint_type_is_rejected() {
    let e = spec_error(|t| t.replacen("type = \"revolute\"", "type = \"helical\"", 1));
    assert_names(&e, "bad.toml", "line", "unknown variant `helical`");
}

#[test]
fn torque_limits_hold_the_arm_against_gravity_with_room_to_spare() {
    // Anywhere in the joint range, holding the arm still takes less than the effort limit, with
    // 25 % left for payload and control; otherwise the limits or the masses are implausible.
    for name in ROBOTS {
        let model = common::model(name);
        let mut ws = robot::Workspace::new(&model);
        let mut rng = common::Rng::new(31);
        let mut worst = vec![0.0f64; model.dof()];
        for _ in 0..500 {
            let q = rng.config(&model);
            let g = robot::gravity(&model, &mut ws, &q);
            for (w, gi) in worst.iter_mut().zip(g.iter()) {
                *w = w.max(gi.abs());
            }
        }
        for (j, w) in model.joints.iter().zip(&worst) {
            println!(
                "{name} {}: max |g| {w:.1}, effort limit {}",
                j.name, j.limits.effort
            );
            assert!(
                1.25 * w < j.limits.effort,
                "{name} {}: {w} vs {}",
                j.name,
                j.limits.effort
            );
        }
    }
}
