//! The URDF arms of `models/<name>/arm.toml` (example-robot-data's Panda, UR5, xArm7): the
//! chain from the root link to the tip moves, the joints off it are held where the arm file
//! says, every link's mass is kept; what the loader cannot model is refused naming the element.
//! (Their kinematics and dynamics against Pinocchio: `crates/python/tests/test_models.py`.)

mod common;

use std::path::{Path, PathBuf};

use common::models_dir;
use nalgebra::{Isometry3, Translation3};
use robot::{Chain, Model, Workspace, forward_kinematics};

fn arm(name: &str) -> robot::LoadedModel {
    Model::load(&models_dir().join(name).join("arm.toml")).expect("the shipped arm file loads")
}

/// Σ of every `<mass value>` of a URDF.
fn urdf_mass(path: &Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("mass"))
        .map(|n| n.attribute("value").unwrap().parse::<f64>().unwrap())
        .sum()
}

fn model_mass(m: &Model) -> f64 {
    m.base_body.mass + m.joints.iter().map(|j| j.body.mass).sum::<f64>()
}

#[test]
fn the_shipped_arms_load_as_their_chains_with_every_link_s_mass() {
    for (name, dof, tip, first) in [
        ("panda", 7, "panda_hand_tcp", "panda_joint1"),
        ("ur5", 6, "tool0", "shoulder_pan_joint"),
        ("xarm7", 7, "link_eef", "joint1"),
    ] {
        let robot::LoadedModel {
            model: m,
            urdf,
            tip: t,
        } = arm(name);
        assert_eq!(m.dof(), dof, "{name}");
        assert_eq!(t.as_deref(), Some(tip), "{name}");
        assert_eq!(m.joints[0].name, first, "{name}");
        assert!(m.frame_index(tip).is_some(), "{name}");
        assert_eq!(urdf, models_dir().join(name).join(format!("{name}.urdf")));
        let (a, b) = (model_mass(&m), urdf_mass(&urdf));
        assert!(
            (a - b).abs() < 1e-12 * b,
            "{name}: {a} kg in the model, {b} in the URDF"
        );
        assert!(
            m.joints.iter().all(|j| j.limits.effort > 0.0),
            "{name}: effort limits read"
        );
    }
}

#[test]
fn the_panda_s_fingers_are_held_where_the_arm_file_says() {
    // panda_finger_joint1: origin (0, 0, 0.0584) in the hand, axis +y; joint2 mimics it along −y.
    let m = arm("panda").model;
    let mut ws = Workspace::new(&m);
    forward_kinematics(&m, &mut ws, &[0.1, -0.3, 0.2, -1.8, 0.1, 1.6, 0.4]);
    let at = |f: &str| ws.frame_placements[m.frame_index(f).unwrap()];
    let hand = at("panda_hand");
    for (finger, y) in [("panda_leftfinger", 0.02), ("panda_rightfinger", -0.02)] {
        let expected = hand * Isometry3::from(Translation3::new(0.0, y, 0.0584));
        let d = (at(finger).inverse() * expected).translation.vector.norm();
        assert!(d < 1e-15, "{finger}: {d} m from where it is held");
    }
    // The same arm holding its fingers closed: the hand body's inertia about its axis changes
    // (its centre of mass does not: the fingers move apart symmetrically).
    let urdf = models_dir().join("panda/panda.urdf");
    let closed = Chain {
        tip: Some("panda_hand_tcp".into()),
        held: [("panda_finger_joint1".to_string(), 0.0)].into(),
    };
    let c = Model::from_urdf_file_chain(&urdf, &closed).unwrap();
    assert_eq!(c.joints[6].body.mass, m.joints[6].body.mass);
    assert!((c.joints[6].body.com - m.joints[6].body.com).norm() < 1e-15);
    assert!((c.joints[6].body.inertia - m.joints[6].body.inertia).norm() > 1e-6);
}

/// A URDF of a base, one revolute joint and a gripper of two fingers (the second a mimic).
fn gripper_urdf(extra: &str) -> String {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    format!(
        r#"<robot name="g">
  <link name="base">{inertial}</link>
  <link name="arm">{inertial}</link>
  <link name="left">{inertial}</link>
  <link name="right">{inertial}</link>
  <link name="tcp"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="f1" type="prismatic"><parent link="arm"/><child link="left"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="1"/></joint>
  <joint name="f2" type="prismatic"><parent link="arm"/><child link="right"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="10" velocity="1"/><mimic joint="f1"/></joint>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tcp"/></joint>
  {extra}
</robot>"#
    )
}

fn load(text: &str, tip: Option<&str>, held: &[(&str, f64)]) -> Result<Model, String> {
    let chain = Chain {
        tip: tip.map(String::from),
        held: held.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
    };
    Model::from_urdf_str_chain(text, &PathBuf::from("g.urdf"), &chain).map_err(|e| e.to_string())
}

#[test]
fn what_the_chain_cannot_model_is_refused_naming_the_element() {
    let g = gripper_urdf("");
    let ok = load(&g, Some("tcp"), &[("f1", 0.01)]).unwrap();
    assert_eq!(ok.dof(), 1);
    assert!((model_mass(&ok) - 4.0).abs() < 1e-15);
    for (text, tip, held, needle) in [
        (
            g.clone(),
            None,
            vec![],
            "g.urdf: joint `f2` mimic: a mimic joint on the arm's chain",
        ),
        (
            g.replace(r#"<mimic joint="f1"/>"#, ""),
            None,
            vec![],
            "g.urdf: joint `f1` parent: link `arm` has a second moving branch",
        ),
        (
            g.clone(),
            Some("nowhere"),
            vec![],
            "g.urdf: tip: `nowhere` is not a link of `g`",
        ),
        (
            g.clone(),
            Some("tcp"),
            vec![("j1", 0.1)],
            "g.urdf: held.j1: on the chain from the base to `tcp`: it moves",
        ),
        (
            g.clone(),
            Some("tcp"),
            vec![("f1", 0.5)],
            "g.urdf: held.f1: 0.5 is outside the joint's limits [0, 0.04]",
        ),
        (
            g.clone(),
            Some("tcp"),
            vec![("f2", 0.01)],
            "g.urdf: held.f2: a mimic joint follows `f1`: hold that one",
        ),
        (
            g.clone(),
            Some("tcp"),
            vec![("t", 0.0)],
            "g.urdf: held.t: a fixed joint: nothing to hold",
        ),
        (
            g.clone(),
            Some("tcp"),
            vec![("zz", 0.0)],
            "g.urdf: held.zz: `zz` is not a joint of `g`",
        ),
        (
            g.clone(),
            Some("right"),
            vec![],
            "g.urdf: joint `f2` mimic: a mimic joint on the arm's chain is not supported",
        ),
        (
            gripper_urdf(
                r#"<link name="free"/><joint name="fl" type="floating"><parent link="tcp"/><child link="free"/></joint>"#,
            ),
            Some("tcp"),
            vec![],
            "g.urdf: joint `fl` type: joint type `floating` is not supported by this serial-arm model",
        ),
    ] {
        let e = load(&text, tip, &held).expect_err(needle);
        assert!(e.starts_with(needle), "{e}");
    }
}

#[test]
fn an_arm_file_s_own_mistakes_name_the_arm_file() {
    let dir = std::env::temp_dir().join(format!("robot-arm-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("g.urdf"), gripper_urdf("")).unwrap();
    let file = dir.join("arm.toml");
    for (text, needle) in [
        (
            "urdf = \"g.urdf\"\ntip = \"tcp\"\n[held]\nf1 = 1.0\n",
            "arm.toml: held.f1: 1 is outside",
        ),
        ("urdf = \"none.urdf\"\n", "arm.toml: urdf: `"),
        (
            "urdf = \"g.urdf\"\ntips = \"tcp\"\n",
            "arm.toml: line 2: unknown field `tips`",
        ),
    ] {
        std::fs::write(&file, text).unwrap();
        let e = Model::load(&file).expect_err(needle).to_string();
        assert!(e.contains(needle), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
