//! URDF → [`Model`]: our own loader on `urdf-rs`, with the checks a user needs when a file is
//! wrong (each error names the file, the element and the reason).
//!
//! Beyond the URDF core it reads, per joint, the reflected motor inertia from a ROS
//! `<transmission>` whose `<actuator>` carries Drake's `<drake:rotor_inertia value=…/>` and
//! `<drake:gear_ratio value=…/>` (armature = rotor inertia × ratio²), and the friction velocity
//! threshold of eq. (6.4) from `<testbed:coulomb_velocity_threshold value=…/>` in the
//! transmission's `<joint>`. `<dynamics damping friction>` give `F_v` and `F_c`. `urdf-rs` drops
//! elements it does not know, so these few are read with `roxmltree`.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::ModelError;
use crate::inertia::{Inertia, check_rotational_inertia};
use crate::model::{Frame, Friction, Joint, JointKind, Limits, Model, STANDARD_GRAVITY};

/// Namespace of the testbed's URDF extension elements.
pub const TESTBED_NS: &str = "https://github.com/cooperative-testbed/urdf";
/// Namespace of Drake's URDF extensions (rotor inertia, gear ratio).
pub const DRAKE_NS: &str = "http://drake.mit.edu";

const JOINT_TYPES: &[&str] = &["revolute", "continuous", "prismatic", "fixed"];

/// Which part of a URDF tree is the arm: the chain of joints from the root link to `tip`. Every
/// moving joint off that chain (a gripper's fingers) is held fixed at its `held` position — 0,
/// or the nearest limit when 0 is outside them, where none is given; a mimic joint at its
/// master's — and its links' mass is kept on the body that carries them. Without a tip the
/// whole tree must be one serial chain.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Chain {
    /// The link the chain ends at (its end-effector frame, or one a fixed offset away).
    pub tip: Option<String>,
    /// Positions of joints off the chain, rad or m.
    pub held: BTreeMap<String, f64>,
}

/// Per-joint data read from `<transmission>` elements.
#[derive(Debug, Default, Clone, Copy)]
struct Drive {
    armature: f64,
    velocity_threshold: Option<f64>,
}

impl Model {
    /// Loads a model from a URDF file.
    pub fn from_urdf_file(path: &Path) -> Result<Model, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::new(path, "(file)", format!("cannot read: {e}")))?;
        Self::from_urdf_str(&text, path)
    }

    /// Loads a model from URDF text; `file` names it in errors.
    pub fn from_urdf_str(text: &str, file: &Path) -> Result<Model, ModelError> {
        Self::from_urdf_str_chain(text, file, &Chain::default())
    }

    /// Loads the arm `chain` of a URDF file (the tree cut at its tip, the rest held).
    pub fn from_urdf_file_chain(path: &Path, chain: &Chain) -> Result<Model, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::new(path, "(file)", format!("cannot read: {e}")))?;
        Self::from_urdf_str_chain(&text, path, chain)
    }

    /// Loads the arm `chain` of URDF text; `file` names it in errors.
    pub fn from_urdf_str_chain(
        text: &str,
        file: &Path,
        chain: &Chain,
    ) -> Result<Model, ModelError> {
        let drives = prevalidate(text, file)?;
        let robot = urdf_rs::read_from_string(text)
            .map_err(|e| ModelError::new(file, "(urdf)", e.to_string()))?;
        build(&robot, &drives, file, chain)
    }
}

/// Structural checks `urdf-rs` does not make or reports without a location, plus the
/// transmission data.
fn prevalidate(text: &str, file: &Path) -> Result<HashMap<String, Drive>, ModelError> {
    let err = |field: String, reason: String| ModelError::new(file, field, reason);
    let doc = roxmltree::Document::parse(text).map_err(|e| err("(xml)".into(), e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(err(
            "(root)".into(),
            format!(
                "root element is <{}>, expected <robot>",
                root.tag_name().name()
            ),
        ));
    }
    for (k, el) in root.children().filter(|n| n.is_element()).enumerate() {
        let tag = el.tag_name().name();
        if tag != "link" && tag != "joint" {
            continue;
        }
        let Some(name) = el.attribute("name") else {
            return Err(err(
                format!("{tag}[{k}] name"),
                "missing attribute `name`".into(),
            ));
        };
        if tag == "link"
            && let Some(inertial) = el.children().find(|c| c.has_tag_name("inertial"))
        {
            let at = |f: &str| format!("link `{name}` inertial/{f}");
            let mass = inertial.children().find(|c| c.has_tag_name("mass"));
            if mass.and_then(|m| m.attribute("value")).is_none() {
                return Err(err(at("mass"), "missing <mass value=…/>".into()));
            }
            let Some(inertia) = inertial.children().find(|c| c.has_tag_name("inertia")) else {
                return Err(err(at("inertia"), "missing <inertia …/>".into()));
            };
            if let Some(a) = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                .into_iter()
                .find(|a| inertia.attribute(*a).is_none())
            {
                return Err(err(at("inertia"), format!("missing attribute `{a}`")));
            }
        }
        if tag == "joint" {
            let at = |f: &str| format!("joint `{name}` {f}");
            let Some(ty) = el.attribute("type") else {
                return Err(err(at("type"), "missing attribute `type`".into()));
            };
            if !JOINT_TYPES.contains(&ty) {
                let why = if ["floating", "planar", "spherical"].contains(&ty) {
                    format!("joint type `{ty}` is not supported by this serial-arm model")
                } else {
                    format!(
                        "unknown joint type `{ty}` (expected one of {})",
                        JOINT_TYPES.join(", ")
                    )
                };
                return Err(err(at("type"), why));
            }
            for child in ["parent", "child"] {
                let link = el
                    .children()
                    .find(|c| c.has_tag_name(child))
                    .and_then(|c| c.attribute("link"));
                if link.is_none() {
                    return Err(err(at(child), format!("missing <{child} link=…/>")));
                }
            }
        }
    }
    let mut drives = HashMap::new();
    for tr in root.children().filter(|n| n.has_tag_name("transmission")) {
        let tname = tr.attribute("name").unwrap_or("?");
        let Some(joint) = tr.children().find(|c| c.has_tag_name("joint")) else {
            continue;
        };
        let Some(jname) = joint.attribute("name") else {
            return Err(err(
                format!("transmission `{tname}` joint"),
                "missing attribute `name`".into(),
            ));
        };
        let value =
            |parent: roxmltree::Node, ns: &str, tag: &str| -> Result<Option<f64>, ModelError> {
                let Some(el) = parent.children().find(|c| c.has_tag_name((ns, tag))) else {
                    return Ok(None);
                };
                let field = format!("transmission `{tname}` {tag}");
                let raw = el
                    .attribute("value")
                    .ok_or_else(|| err(field.clone(), "missing attribute `value`".into()))?;
                let v: f64 = raw
                    .trim()
                    .parse()
                    .map_err(|_| err(field.clone(), format!("`{raw}` is not a number")))?;
                if !(v.is_finite() && v >= 0.0) {
                    return Err(err(field, format!("must be finite and ≥ 0, got {v}")));
                }
                Ok(Some(v))
            };
        let mut drive = Drive {
            velocity_threshold: value(joint, TESTBED_NS, "coulomb_velocity_threshold")?,
            ..Drive::default()
        };
        if let Some(act) = tr.children().find(|c| c.has_tag_name("actuator")) {
            let rotor = value(act, DRAKE_NS, "rotor_inertia")?.unwrap_or(0.0);
            let ratio = value(act, DRAKE_NS, "gear_ratio")?.unwrap_or(1.0);
            drive.armature = rotor * ratio * ratio;
        }
        if drive.velocity_threshold == Some(0.0) {
            return Err(err(
                format!("transmission `{tname}` coulomb_velocity_threshold"),
                "must be > 0".into(),
            ));
        }
        drives.insert(jname.to_string(), drive);
    }
    Ok(drives)
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

/// Mass properties of a URDF link in its own frame, checked.
fn link_inertia(link: &urdf_rs::Link, file: &Path) -> Result<Inertia, ModelError> {
    let at = |f: &str| format!("link `{}` inertial/{f}", link.name);
    let ine = &link.inertial;
    let m = ine.mass.value;
    if !m.is_finite() || m < 0.0 {
        return Err(ModelError::new(
            file,
            at("mass"),
            format!("mass must be finite and ≥ 0, got {m} kg"),
        ));
    }
    let i = &ine.inertia;
    let local = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    if local.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::new(file, at("inertia"), "non-finite entry"));
    }
    if m > 0.0 {
        check_rotational_inertia(&local)
            .map_err(|why| ModelError::new(file, at("inertia"), why))?;
    } else if local.abs().max() > 0.0 {
        return Err(ModelError::new(
            file,
            at("inertia"),
            "non-zero inertia on a body without mass",
        ));
    }
    let body = Inertia {
        mass: m,
        com: Vector3::zeros(),
        inertia: local,
    };
    Ok(body.transformed(&pose(&ine.origin)))
}

fn build(
    robot: &urdf_rs::Robot,
    drives: &HashMap<String, Drive>,
    file: &Path,
    chain: &Chain,
) -> Result<Model, ModelError> {
    let err = |field: String, reason: String| ModelError::new(file, field, reason);
    let mut links: BTreeMap<&str, &urdf_rs::Link> = BTreeMap::new();
    for l in &robot.links {
        if links.insert(l.name.as_str(), l).is_some() {
            return Err(err(
                format!("link `{}`", l.name),
                "duplicate link name".into(),
            ));
        }
    }
    let mut children: BTreeMap<&str, Vec<&urdf_rs::Joint>> = BTreeMap::new();
    let mut has_parent: BTreeMap<&str, &str> = BTreeMap::new();
    for j in &robot.joints {
        for l in [&j.parent.link, &j.child.link] {
            if !links.contains_key(l.as_str()) {
                return Err(err(
                    format!("joint `{}`", j.name),
                    format!("refers to unknown link `{l}`"),
                ));
            }
        }
        if let Some(other) = has_parent.insert(j.child.link.as_str(), j.name.as_str()) {
            return Err(err(
                format!("joint `{}` child", j.name),
                format!("link `{}` is already the child of `{other}`", j.child.link),
            ));
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let roots: Vec<&str> = links
        .keys()
        .copied()
        .filter(|l| !has_parent.contains_key(l))
        .collect();
    let [root] = roots[..] else {
        return Err(err(
            "(tree)".into(),
            format!("expected exactly one root link, found {roots:?}"),
        ));
    };

    let held = held_positions(robot, &has_parent, chain, file)?;

    let mut model = Model {
        name: robot.name.clone(),
        joints: Vec::new(),
        frames: Vec::new(),
        gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        base_body: Inertia::zero(),
    };
    // Depth-first walk: (link, body it belongs to, pose of the link frame in that body frame).
    let mut stack = vec![(root, None::<usize>, Isometry3::identity())];
    let mut moving_child: Vec<bool> = vec![false]; // index 0: base, k + 1: body k
    let mut visited = 0usize;
    while let Some((name, body, x)) = stack.pop() {
        visited += 1;
        let link = links[name];
        let inertia = link_inertia(link, file)?.transformed(&x);
        match body {
            Some(b) => model.joints[b].body = model.joints[b].body.combined(&inertia),
            None => model.base_body = model.base_body.combined(&inertia),
        }
        model.frames.push(Frame {
            name: name.to_string(),
            body,
            placement: x,
        });
        for j in children.get(name).into_iter().flatten().rev() {
            let origin = x * pose(&j.origin);
            let at = |f: &str| format!("joint `{}` {f}", j.name);
            if let Some(motion) = held.get(j.name.as_str()) {
                // Off the chain: a fixed joint at its held position.
                stack.push((j.child.link.as_str(), body, origin * motion));
                continue;
            }
            if j.mimic.is_some() {
                return Err(err(
                    at("mimic"),
                    "a mimic joint on the arm's chain is not supported: give the arm's `tip` \
                     in an arm file, and the joints off the chain are held"
                        .into(),
                ));
            }
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    stack.push((j.child.link.as_str(), body, origin));
                    continue;
                }
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    JointKind::Revolute
                }
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                ref other => {
                    return Err(err(
                        at("type"),
                        format!("joint type {other:?} is not supported"),
                    ));
                }
            };
            let slot = body.map_or(0, |b| b + 1);
            if moving_child[slot] {
                return Err(err(
                    at("parent"),
                    format!(
                        "link `{}` has a second moving branch: only serial chains are supported",
                        j.parent.link
                    ),
                ));
            }
            moving_child[slot] = true;
            let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
            if !(axis.iter().all(|v| v.is_finite()) && axis.norm() > 1e-9) {
                return Err(err(at("axis"), format!("axis {axis:?} is not a direction")));
            }
            let continuous = matches!(j.joint_type, urdf_rs::JointType::Continuous);
            let l = &j.limit;
            let limits = if continuous {
                Limits {
                    lower: f64::NEG_INFINITY,
                    upper: f64::INFINITY,
                    velocity: l.velocity,
                    effort: l.effort,
                }
            } else {
                Limits {
                    lower: l.lower,
                    upper: l.upper,
                    velocity: l.velocity,
                    effort: l.effort,
                }
            };
            let bounded = limits.lower.is_finite()
                && limits.upper.is_finite()
                && limits.lower <= limits.upper;
            if !continuous && !bounded {
                return Err(err(
                    at("limit"),
                    format!(
                        "need finite lower ≤ upper, got [{}, {}]",
                        limits.lower, limits.upper
                    ),
                ));
            }
            if !(limits.velocity >= 0.0 && limits.effort >= 0.0) {
                return Err(err(
                    at("limit"),
                    "velocity and effort limits must be ≥ 0".into(),
                ));
            }
            let drive = drives.get(j.name.as_str()).copied().unwrap_or_default();
            let friction = match &j.dynamics {
                Some(d) => {
                    if !(d.damping >= 0.0 && d.friction >= 0.0) {
                        return Err(err(
                            at("dynamics"),
                            format!(
                                "damping and friction must be ≥ 0, got {} and {}",
                                d.damping, d.friction
                            ),
                        ));
                    }
                    Friction {
                        viscous: d.damping,
                        coulomb: d.friction,
                        velocity_threshold: drive
                            .velocity_threshold
                            .unwrap_or(Friction::NONE.velocity_threshold),
                    }
                }
                None => Friction::NONE,
            };
            model.joints.push(Joint {
                name: j.name.clone(),
                kind,
                placement: origin,
                axis: Unit::new_normalize(axis),
                body: Inertia::zero(),
                armature: drive.armature,
                friction,
                limits,
            });
            moving_child.push(false);
            stack.push((
                j.child.link.as_str(),
                Some(model.joints.len() - 1),
                Isometry3::identity(),
            ));
        }
    }
    if visited != links.len() {
        return Err(err(
            "(tree)".into(),
            "some links are not connected to the root".into(),
        ));
    }
    for n in drives.keys() {
        if model.joint_index(n).is_none() && !held.contains_key(n.as_str()) {
            return Err(err(
                format!("transmission for `{n}`"),
                "refers to no moving joint".into(),
            ));
        }
    }
    Ok(model)
}

/// The moving joints off `chain`, each with the motion it is held at (its child's pose in the
/// joint frame).
fn held_positions<'a>(
    robot: &'a urdf_rs::Robot,
    has_parent: &BTreeMap<&'a str, &'a str>,
    chain: &Chain,
    file: &Path,
) -> Result<HashMap<&'a str, Isometry3<f64>>, ModelError> {
    let err = |field: String, reason: String| ModelError::new(file, field, reason);
    let Some(tip) = &chain.tip else {
        if let Some(name) = chain.held.keys().next() {
            return Err(err(
                format!("held.{name}"),
                "only a chain with a `tip` holds joints off it".into(),
            ));
        }
        return Ok(HashMap::new());
    };
    if !robot.links.iter().any(|l| &l.name == tip) {
        return Err(err(
            "tip".into(),
            format!("`{tip}` is not a link of `{}`", robot.name),
        ));
    }
    // The joints from the root to the tip.
    let mut on_chain = std::collections::HashSet::new();
    let mut link = tip.as_str();
    while let Some(&joint) = has_parent.get(link) {
        on_chain.insert(joint);
        let j = robot
            .joints
            .iter()
            .find(|j| j.name == joint)
            .expect("parent joint");
        link = j.parent.link.as_str();
    }
    let moving = |j: &urdf_rs::Joint| !matches!(j.joint_type, urdf_rs::JointType::Fixed);
    for name in chain.held.keys() {
        match robot.joints.iter().find(|j| &j.name == name) {
            None => {
                return Err(err(
                    format!("held.{name}"),
                    format!("`{name}` is not a joint of `{}`", robot.name),
                ));
            }
            Some(j) if !moving(j) => {
                return Err(err(
                    format!("held.{name}"),
                    "a fixed joint: nothing to hold".into(),
                ));
            }
            Some(_) if on_chain.contains(name.as_str()) => {
                return Err(err(
                    format!("held.{name}"),
                    format!("on the chain from the base to `{tip}`: it moves"),
                ));
            }
            Some(_) => {}
        }
    }
    let off: Vec<&urdf_rs::Joint> = (robot.joints.iter())
        .filter(|j| moving(j) && !on_chain.contains(j.name.as_str()))
        .collect();
    let mut q: HashMap<&str, f64> = HashMap::new();
    // Given or default positions first, then the mimic joints from their masters.
    for j in off.iter().filter(|j| j.mimic.is_none()) {
        let l = &j.limit;
        let continuous = matches!(j.joint_type, urdf_rs::JointType::Continuous);
        let v = match chain.held.get(&j.name) {
            Some(&v) => {
                if !(v.is_finite() && (continuous || (l.lower <= v && v <= l.upper))) {
                    return Err(err(
                        format!("held.{}", j.name),
                        format!(
                            "{v} is outside the joint's limits [{}, {}]",
                            l.lower, l.upper
                        ),
                    ));
                }
                v
            }
            None if continuous => 0.0,
            None => 0.0_f64.clamp(l.lower.min(l.upper), l.upper.max(l.lower)),
        };
        q.insert(j.name.as_str(), v);
    }
    for j in off.iter().filter(|j| j.mimic.is_some()) {
        let m = j.mimic.as_ref().expect("filtered");
        if chain.held.contains_key(&j.name) {
            return Err(err(
                format!("held.{}", j.name),
                format!("a mimic joint follows `{}`: hold that one", m.joint),
            ));
        }
        let Some(&master) = q.get(m.joint.as_str()) else {
            return Err(err(
                format!("joint `{}` mimic", j.name),
                format!("its master `{}` is not a held joint", m.joint),
            ));
        };
        q.insert(
            j.name.as_str(),
            m.multiplier.unwrap_or(1.0) * master + m.offset.unwrap_or(0.0),
        );
    }
    let mut out = HashMap::new();
    for j in off {
        let v = q[j.name.as_str()];
        let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        let Some(axis) = Unit::try_new(axis, 1e-9) else {
            return Err(err(
                format!("joint `{}` axis", j.name),
                format!("axis {axis:?} is not a direction"),
            ));
        };
        let motion = match j.joint_type {
            urdf_rs::JointType::Prismatic => Isometry3::from_parts(
                Translation3::from(axis.into_inner() * v),
                UnitQuaternion::identity(),
            ),
            _ => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&axis, v),
            ),
        };
        out.insert(j.name.as_str(), motion);
    }
    Ok(out)
}
