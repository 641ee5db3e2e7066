//! The combined URDF of the cell (design notes §5) and the joint chain that turns joint positions
//! into `/tf` transforms.
//!
//! The combined robot has a `world` link, fixed joints `world → arm1_base_link`,
//! `world → arm2_base_link`, … (one per arm of the cell, two to four) at the cell's base poses,
//! and every link, joint and material of arm N's URDF prefixed with `armN_`. Transmissions (actuator data for the plant) are not
//! part of it: the combined URDF is for viewers.

use std::path::Path;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use scenario::Cell;
use urdf_rs::{Joint, JointType, Link, LinkName, Pose, Robot, Vec3};

use crate::LogError;

/// How a URDF joint moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    Fixed,
    Revolute(Unit<Vector3<f64>>),
    Prismatic(Unit<Vector3<f64>>),
}

/// One joint of the combined robot: `parent → child` at `origin · motion(q)`.
#[derive(Debug, Clone)]
pub struct ChainJoint {
    pub name: String,
    pub parent: String,
    pub child: String,
    pub origin: Isometry3<f64>,
    pub motion: Motion,
    /// Arm (from 0) and index in that arm's full model, for moving joints.
    pub source: Option<(usize, usize)>,
}

impl ChainJoint {
    /// Pose of the child link in the parent link at joint position `q` (ignored when fixed).
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        match self.motion {
            Motion::Fixed => self.origin,
            Motion::Revolute(axis) => {
                self.origin
                    * Isometry3::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&axis, q),
                    )
            }
            Motion::Prismatic(axis) => {
                self.origin
                    * Isometry3::from_parts(
                        Translation3::from(axis.into_inner() * q),
                        UnitQuaternion::identity(),
                    )
            }
        }
    }
}

/// The combined URDF (text) and its joints in a parent-before-child order.
#[derive(Debug, Clone)]
pub struct CombinedRobot {
    pub urdf: String,
    pub joints: Vec<ChainJoint>,
    pub links: Vec<String>,
    /// The arms' visual meshes, left out of `urdf` (a viewer cannot resolve a mesh path from a
    /// log) and drawn from `/robot_meshes` instead.
    pub meshes: Vec<LinkMesh>,
}

/// One visual mesh of a link: the file, where it sits in the (prefixed) link's frame, its
/// scale and colour.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkMesh {
    pub link: String,
    pub origin: Isometry3<f64>,
    pub scale: [f64; 3],
    pub rgba: [f64; 4],
    pub file: std::path::PathBuf,
}

/// The colour of a mesh whose URDF gives none.
const MESH_GREY: [f64; 4] = [0.75, 0.75, 0.78, 1.0];

/// Prefix of arm `k`'s names.
pub fn prefix(k: usize) -> String {
    format!("arm{}_", k + 1)
}

fn pose_of(iso: &Isometry3<f64>) -> Pose {
    let (r, p, y) = iso.rotation.euler_angles();
    let t = iso.translation.vector;
    Pose {
        xyz: Vec3([t.x, t.y, t.z]),
        rpy: Vec3([r, p, y]),
    }
}

fn iso_of(pose: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(pose.xyz[0], pose.xyz[1], pose.xyz[2]),
        UnitQuaternion::from_euler_angles(pose.rpy[0], pose.rpy[1], pose.rpy[2]),
    )
}

fn fixed_joint(name: &str, parent: &str, child: &str, origin: &Isometry3<f64>) -> Joint {
    Joint {
        name: name.into(),
        joint_type: JointType::Fixed,
        origin: pose_of(origin),
        parent: LinkName {
            link: parent.into(),
        },
        child: LinkName { link: child.into() },
        axis: Default::default(),
        limit: Default::default(),
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

/// Builds the combined robot of a cell from each arm's URDF file.
pub fn combined_robot(cell: &Cell) -> Result<CombinedRobot, LogError> {
    let mut robot = Robot {
        name: "cooperative_cell".into(),
        version: None,
        links: vec![Link {
            name: "world".into(),
            inertial: Default::default(),
            visual: Vec::new(),
            collision: Vec::new(),
        }],
        joints: Vec::new(),
        materials: Vec::new(),
    };
    let mut chain = Vec::new();
    let mut chain_meshes = Vec::new();
    for (k, arm) in cell.arms.iter().enumerate() {
        let p = prefix(k);
        let mut r = read_urdf(&arm.urdf)?;
        let root = root_link(&r)
            .ok_or_else(|| LogError::Urdf(format!("{}: no root link", arm.urdf.display())))?;
        let base_joint = fixed_joint(
            &format!("{p}base_joint"),
            "world",
            &format!("{p}{root}"),
            &arm.base,
        );
        chain.push(ChainJoint {
            name: base_joint.name.clone(),
            parent: "world".into(),
            child: base_joint.child.link.clone(),
            origin: arm.base,
            motion: Motion::Fixed,
            source: None,
        });
        robot.joints.push(base_joint);
        let colours: std::collections::HashMap<String, [f64; 4]> = (r.materials.iter())
            .filter_map(|m| Some((m.name.clone(), m.color.as_ref()?.rgba.0)))
            .collect();
        let dir = arm.urdf.parent().unwrap_or(Path::new("."));
        for link in &mut r.links {
            let mut kept = Vec::new();
            for v in link.visual.drain(..) {
                let urdf_rs::Geometry::Mesh { filename, scale } = &v.geometry else {
                    kept.push(v);
                    continue;
                };
                let file = mesh_file(dir, filename).filter(|f| f.is_file()).ok_or_else(|| {
                    LogError::Urdf(format!(
                        "{}: link `{}`: mesh `{filename}`: not found (a path relative to the URDF, file://, or package:// of a folder above it)",
                        arm.urdf.display(),
                        link.name
                    ))
                })?;
                let rgba = (v.material.as_ref())
                    .and_then(|m| {
                        (m.color.as_ref().map(|c| c.rgba.0))
                            .or_else(|| colours.get(&m.name).copied())
                    })
                    .unwrap_or(MESH_GREY);
                chain_meshes.push(LinkMesh {
                    link: format!("{p}{}", link.name),
                    origin: iso_of(&v.origin),
                    scale: scale.map_or([1.0; 3], |s| s.0),
                    rgba,
                    file,
                });
            }
            link.visual = kept;
            // The combined URDF is for viewers: a collision mesh would be a path they cannot
            // resolve either.
            (link.collision).retain(|c| !matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }));
        }
        for m in &mut r.materials {
            m.name = format!("{p}{}", m.name);
        }
        for link in &mut r.links {
            link.name = format!("{p}{}", link.name);
            for v in &mut link.visual {
                if let Some(m) = &mut v.material {
                    m.name = format!("{p}{}", m.name);
                }
                v.name = v.name.take().map(|n| format!("{p}{n}"));
            }
            for c in &mut link.collision {
                c.name = c.name.take().map(|n| format!("{p}{n}"));
            }
        }
        // Parent before child: walk from the root.
        let mut order = Vec::new();
        let mut frontier = vec![root.clone()];
        while let Some(link) = frontier.pop() {
            for (i, j) in r.joints.iter().enumerate() {
                if j.parent.link == link {
                    order.push(i);
                    frontier.push(j.child.link.clone());
                }
            }
        }
        for &i in &order {
            let j = &r.joints[i];
            let axis =
                Unit::new_normalize(Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]));
            let held = !matches!(j.joint_type, JointType::Fixed)
                && arm.model.joint_index(&j.name).is_none();
            if held {
                // Off the arm's chain (a gripper's finger): fixed where the model holds it, the
                // child link's frame placed on the same body as the parent's.
                let origin =
                    held_origin(&arm.model, &j.parent.link, &j.child.link).ok_or_else(|| {
                        LogError::Urdf(format!(
                            "{}: joint `{}` is neither in the model nor held by it",
                            arm.urdf.display(),
                            j.name
                        ))
                    })?;
                chain.push(ChainJoint {
                    name: format!("{p}{}", j.name),
                    parent: format!("{p}{}", j.parent.link),
                    child: format!("{p}{}", j.child.link),
                    origin,
                    motion: Motion::Fixed,
                    source: None,
                });
                continue;
            }
            let motion = match j.joint_type {
                JointType::Fixed => Motion::Fixed,
                JointType::Revolute | JointType::Continuous => Motion::Revolute(axis),
                JointType::Prismatic => Motion::Prismatic(axis),
                ref other => {
                    return Err(LogError::Urdf(format!(
                        "{}: joint `{}`: type {other:?} is not supported",
                        arm.urdf.display(),
                        j.name
                    )));
                }
            };
            let source = match motion {
                Motion::Fixed => None,
                _ => Some((
                    k,
                    arm.model.joint_index(&j.name).ok_or_else(|| {
                        LogError::Urdf(format!(
                            "{}: joint `{}` is not in the model",
                            arm.urdf.display(),
                            j.name
                        ))
                    })?,
                )),
            };
            chain.push(ChainJoint {
                name: format!("{p}{}", j.name),
                parent: format!("{p}{}", j.parent.link),
                child: format!("{p}{}", j.child.link),
                origin: iso_of(&j.origin),
                motion,
                source,
            });
        }
        for j in &mut r.joints {
            j.name = format!("{p}{}", j.name);
            j.parent.link = format!("{p}{}", j.parent.link);
            j.child.link = format!("{p}{}", j.child.link);
            if let Some(m) = &mut j.mimic {
                m.joint = format!("{p}{}", m.joint);
            }
        }
        robot.links.append(&mut r.links);
        robot.joints.append(&mut r.joints);
        robot.materials.append(&mut r.materials);
    }
    let body = urdf_rs::write_to_string(&robot).map_err(|e| LogError::Urdf(e.to_string()))?;
    let urdf = format!(
        "<?xml version=\"1.0\"?>\n<!-- The cell: both arms of scenarios/cell.toml on one `world` link (run-scenario's log). -->\n{body}\n"
    );
    let links = robot.links.iter().map(|l| l.name.clone()).collect();
    Ok(CombinedRobot {
        urdf,
        joints: chain,
        links,
        meshes: chain_meshes,
    })
}

/// The file a URDF `<mesh filename>` names: relative to the URDF's folder, `file://`, or
/// `package://<package>/<path>` with `<package>` the nearest folder of that name above the URDF
/// (a ROS package as checked out or installed: `<package>/urdf/arm.urdf`).
fn mesh_file(dir: &Path, filename: &str) -> Option<std::path::PathBuf> {
    if let Some(abs) = filename.strip_prefix("file://") {
        return Some(abs.into());
    }
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, path) = rest.split_once('/')?;
        let root = dir
            .ancestors()
            .find(|a| a.file_name().is_some_and(|n| n == package))?;
        return Some(root.join(path));
    }
    (!filename.contains("://")).then(|| dir.join(filename))
}

/// The pose of link `child`'s frame in link `parent`'s, where the model carries both on one body
/// (a joint it holds fixed).
fn held_origin(model: &robot::Model, parent: &str, child: &str) -> Option<Isometry3<f64>> {
    let p = &model.frames[model.frame_index(parent)?];
    let c = &model.frames[model.frame_index(child)?];
    (p.body == c.body).then(|| p.placement.inverse() * c.placement)
}

fn read_urdf(path: &Path) -> Result<Robot, LogError> {
    urdf_rs::read_file(path).map_err(|e| LogError::Urdf(format!("{}: {e}", path.display())))
}

fn root_link(r: &Robot) -> Option<String> {
    r.links
        .iter()
        .find(|l| !r.joints.iter().any(|j| j.child.link == l.name))
        .map(|l| l.name.clone())
}

#[cfg(test)]
mod tests {
    use super::mesh_file;
    use std::path::Path;

    #[test]
    fn a_mesh_is_found_relative_by_file_url_or_in_its_ros_package() {
        let dir = Path::new("/opt/ros/share/my_arm/urdf");
        assert_eq!(
            mesh_file(dir, "meshes/a.stl").unwrap(),
            Path::new("/opt/ros/share/my_arm/urdf/meshes/a.stl")
        );
        assert_eq!(
            mesh_file(dir, "file:///m/a.stl").unwrap(),
            Path::new("/m/a.stl")
        );
        assert_eq!(
            mesh_file(dir, "package://my_arm/meshes/visual/a.stl").unwrap(),
            Path::new("/opt/ros/share/my_arm/meshes/visual/a.stl")
        );
        // example-robot-data's form: the package is a folder further up.
        let erd = Path::new("/p/share/example-robot-data/robots/panda_description/urdf");
        assert_eq!(
            mesh_file(
                erd,
                "package://example-robot-data/robots/panda_description/meshes/a.stl"
            )
            .unwrap(),
            Path::new("/p/share/example-robot-data/robots/panda_description/meshes/a.stl")
        );
        assert_eq!(mesh_file(dir, "package://elsewhere/a.stl"), None);
        assert_eq!(mesh_file(dir, "https://x/a.stl"), None);
    }
}
