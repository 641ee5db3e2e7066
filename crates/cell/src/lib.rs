//! The cell of design notes §4: two arms placed in the world frame W (the base of arm 1,
//! `y` along the slide of arm 2, `z` up), the planar set-up of the regulation experiments
//! (braked joints, the plane, the end-effector axis whose angle is ϑ) and a start pose given in
//! the planar cooperative variables of eq. (6.1).

use std::collections::BTreeMap;
use std::path::Path;

use cooperative::planar::{
    EeAxis, PlanarCooperative, PlanarFrame, PlanarPose, planar_poses_from_cooperative,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use robot::planar::{Elbow, PlanarArm};
use robot::{Model, Workspace, forward_kinematics, lock_joints};
use serde::Deserialize;

/// Errors name the file, the field and the reason, like the model files'.
pub use robot::ModelError as InputError;

/// `scenarios/cell.toml` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    pub arms: Vec<ArmSpec>,
    pub planar: PlanarSpec,
    pub start: StartSpec,
    /// The Foxglove layout the cell's logs are best opened with, relative to the cell file
    /// (default `foxglove/layout.json` of the checkout: the thesis' cell).
    #[serde(default)]
    pub layout: Option<String>,
}

/// One arm: its model (a name in `models/` or a path to a URDF), the pose of its `base_link`
/// in W, and the frame whose pose the controllers use.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    pub name: String,
    pub model: String,
    pub base: BasePose,
    pub ee_frame: String,
}

/// `xyz` (m) and `rpy` (rad, URDF convention `Rz(yaw) Ry(pitch) Rx(roll)`).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasePose {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
}

/// The planar set-up of the regulation experiments.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarSpec {
    pub origin: [f64; 3],
    pub x: [f64; 3],
    pub y: [f64; 3],
    /// `"x"`, `"y"`, `"z"`, `"-x"`, `"-y"` or `"-z"`: the end-effector axis measuring ϑ.
    pub ee_axis: String,
    /// Braked joints per arm name: joint name → position.
    pub braked: BTreeMap<String, BTreeMap<String, f64>>,
    /// Inverse-kinematics branch: `"up"` or `"down"`.
    pub elbow: String,
}

/// A start pose in the planar cooperative variables (6.1), planar frame.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    pub p_a: [f64; 2],
    pub theta_a: f64,
    pub p_r: [f64; 2],
    pub theta_r: f64,
}

/// One arm, loaded: the full model, its braked (planar) sub-model and where it stands.
#[derive(Debug, Clone)]
pub struct ArmSetup {
    pub name: String,
    /// The URDF the model was loaded from (an arm file's `urdf`: the whole tree, for the
    /// viewers and the collision geometry).
    pub urdf: std::path::PathBuf,
    pub model: Model,
    /// The free-joint sub-model of the planar experiments.
    pub planar_model: Model,
    /// Braked joints: (index in `model`, position).
    pub braked: Vec<(usize, f64)>,
    pub base: Isometry3<f64>,
    pub ee_frame: usize,
    pub planar_arm: PlanarArm,
}

/// The start pose of the arms, one entry per arm in the cell's order.
#[derive(Debug, Clone)]
pub struct StartPose {
    /// Free joints of each planar sub-model.
    pub q_planar: Vec<[f64; 3]>,
    /// All joints of each full model.
    pub q_full: Vec<Vec<f64>>,
    /// End-effector poses in W.
    pub ee: Vec<Isometry3<f64>>,
}

/// The cell, loaded and checked.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The arms in the file's order (two: the start is given in the two-arm cooperative
    /// variables).
    pub arms: Vec<ArmSetup>,
    pub plane: PlanarFrame,
    pub ee_axis: EeAxis,
    pub elbow: Elbow,
    /// The start in the planar cooperative variables (6.1), as the cell file gives it.
    pub start: PlanarCooperative,
    /// The joint positions and end-effector poses of [`Self::start`], solved once at load.
    pub start_config: StartPose,
    /// The cell file's `layout`, relative to the cell file, `..` resolved.
    pub layout: Option<std::path::PathBuf>,
}

impl Cell {
    /// Reads a cell file; model names resolve in `models_dir`.
    pub fn from_file(path: &Path, models_dir: &Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(path, "(file)", format!("cannot read: {e}")))?;
        let spec: CellSpec = toml::from_str(&text).map_err(|e| {
            let field = e.span().map_or_else(
                || "(document)".to_string(),
                |s| {
                    format!(
                        "line {}",
                        text[..s.start.min(text.len())].matches('\n').count() + 1
                    )
                },
            );
            InputError::new(path, field, e.message().to_string())
        })?;
        Self::from_spec(&spec, path, models_dir)
    }

    pub fn from_spec(spec: &CellSpec, file: &Path, models_dir: &Path) -> Result<Self, InputError> {
        let err = |field: String, reason: String| InputError::new(file, field, reason);
        let [a1, a2] = &spec.arms[..] else {
            return Err(err(
                "arms".into(),
                format!("exactly two arms are needed, got {}", spec.arms.len()),
            ));
        };
        let p = &spec.planar;
        let plane = PlanarFrame::new(
            Vector3::from(p.origin),
            Vector3::from(p.x),
            Vector3::from(p.y),
        )
        .ok_or_else(|| {
            err(
                "planar.x".into(),
                "planar x and y must be non-zero and orthogonal".into(),
            )
        })?;
        let ee_axis = match p.ee_axis.as_str() {
            "x" => EeAxis::X,
            "y" => EeAxis::Y,
            "z" => EeAxis::Z,
            "-x" => EeAxis::NegX,
            "-y" => EeAxis::NegY,
            "-z" => EeAxis::NegZ,
            other => {
                return Err(err(
                    "planar.ee_axis".into(),
                    format!("`{other}` is not one of x, y, z, -x, -y, -z"),
                ));
            }
        };
        let elbow = match p.elbow.as_str() {
            "up" => Elbow::Up,
            "down" => Elbow::Down,
            other => {
                return Err(err(
                    "planar.elbow".into(),
                    format!("`{other}` is not `up` or `down`"),
                ));
            }
        };
        for name in p.braked.keys() {
            if name != &a1.name && name != &a2.name {
                return Err(err(
                    format!("planar.braked.{name}"),
                    "no arm of that name".into(),
                ));
            }
        }
        let load = |k: usize, a: &ArmSpec| -> Result<ArmSetup, InputError> {
            let at = |f: &str| format!("arms[{k}] (`{}`).{f}", a.name);
            // A path (a URDF or an arm file, relative to the cell file), or a name in models/:
            // an arm file `<name>/arm.toml` or a URDF `<name>.urdf`.
            let here = file.parent().unwrap_or(Path::new("."));
            let source = if a.model.ends_with(".urdf") || a.model.ends_with(".toml") {
                here.join(&a.model)
            } else {
                robot::model_file(models_dir, &a.model)
            };
            if !source.is_file() {
                return Err(err(
                    at("model"),
                    format!(
                        "`{}`: no such model (a name in models/, or a .urdf or arm-file .toml path relative to the cell file)",
                        source.display()
                    ),
                ));
            }
            let robot::LoadedModel { model, urdf, .. } = Model::load(&source)?;
            let ee_frame = model.frame_index(&a.ee_frame).ok_or_else(|| {
                err(
                    at("ee_frame"),
                    format!("`{}` is not a frame of `{}`", a.ee_frame, model.name),
                )
            })?;
            let base = Isometry3::from_parts(
                Translation3::from(Vector3::from(a.base.xyz)),
                UnitQuaternion::from_euler_angles(a.base.rpy[0], a.base.rpy[1], a.base.rpy[2]),
            );
            let mut braked = Vec::new();
            for (joint, &value) in p.braked.get(&a.name).into_iter().flatten() {
                let field = format!("planar.braked.{}.{joint}", a.name);
                let i = model.joint_index(joint).ok_or_else(|| {
                    err(
                        field.clone(),
                        format!("`{}` has no joint `{joint}`", model.name),
                    )
                })?;
                let l = model.joints[i].limits;
                if !(value >= l.lower && value <= l.upper) {
                    return Err(err(
                        field,
                        format!(
                            "{value} is outside the joint limits [{}, {}]",
                            l.lower, l.upper
                        ),
                    ));
                }
                braked.push((i, value));
            }
            braked.sort_by_key(|b| b.0);
            let planar_model = lock_joints(&model, &braked)
                .map_err(|e| err(format!("planar.braked.{}", a.name), e.to_string()))?;
            let planar_arm = PlanarArm::new(&planar_model, &base, &a.ee_frame, ee_axis, plane)
                .map_err(|e| err(format!("planar.braked.{}", a.name), e.to_string()))?;
            Ok(ArmSetup {
                name: a.name.clone(),
                urdf: urdf.clone(),
                model,
                planar_model,
                braked,
                base,
                ee_frame,
                planar_arm,
            })
        };
        let s = &spec.start;
        let start = PlanarCooperative {
            p_a: Vector2::from(s.p_a),
            theta_a: s.theta_a,
            p_r: Vector2::from(s.p_r),
            theta_r: s.theta_r,
        };
        let arms = vec![load(0, a1)?, load(1, a2)?];
        let start_config =
            solve_start(&arms, elbow, &start).map_err(|why| err("start".into(), why))?;
        let layout = (spec.layout.as_ref())
            .map(|l| {
                let p = lexical(&file.parent().unwrap_or(Path::new(".")).join(l));
                if p.is_file() {
                    Ok(p)
                } else {
                    Err(err(
                        "layout".into(),
                        format!(
                            "`{}`: no such file (relative to the cell file)",
                            p.display()
                        ),
                    ))
                }
            })
            .transpose()?;
        Ok(Self {
            arms,
            plane,
            ee_axis,
            elbow,
            start,
            start_config,
            layout,
        })
    }

    /// Joint positions of both arms reaching planar cooperative variables `c`, by the planar
    /// analytic inverse kinematics, and the resulting end-effector poses in W.
    pub fn start_pose(&self, c: &PlanarCooperative) -> Result<StartPose, String> {
        solve_start(&self.arms, self.elbow, c)
    }
}

/// `p` with its `..` and `.` folded away, without touching the file system.
fn lexical(p: &Path) -> std::path::PathBuf {
    use std::path::Component;
    let mut out = std::path::PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// [`Cell::start_pose`] of `arms` on the branch `elbow`.
fn solve_start(
    arms: &[ArmSetup],
    elbow: Elbow,
    c: &PlanarCooperative,
) -> Result<StartPose, String> {
    let (pose1, pose2): (PlanarPose, PlanarPose) = planar_poses_from_cooperative(c);
    let mut q_planar = Vec::with_capacity(arms.len());
    let mut q_full = Vec::with_capacity(arms.len());
    let mut ee = Vec::with_capacity(arms.len());
    for (arm, pose) in arms.iter().zip([pose1, pose2]) {
        let q = arm
            .planar_arm
            .inverse(&pose, elbow)
            .map_err(|e| format!("{}: {e}", arm.name))?;
        for (j, &v) in arm.planar_model.joints.iter().zip(&q) {
            if !(v >= j.limits.lower && v <= j.limits.upper) {
                return Err(format!(
                    "{}: {} = {v:.6} rad is outside its limits [{}, {}]",
                    arm.name, j.name, j.limits.lower, j.limits.upper
                ));
            }
        }
        let mut full = vec![0.0; arm.model.dof()];
        arm.braked.iter().for_each(|&(i, v)| full[i] = v);
        let free = (0..arm.model.dof()).filter(|i| !arm.braked.iter().any(|b| b.0 == *i));
        free.zip(q).for_each(|(i, v)| full[i] = v);
        let mut ws = Workspace::new(&arm.model);
        forward_kinematics(&arm.model, &mut ws, &full);
        ee.push(arm.base * ws.frame_placements[arm.ee_frame]);
        q_planar.push(q);
        q_full.push(full);
    }
    Ok(StartPose {
        q_planar,
        q_full,
        ee,
    })
}
