//! The cell of design notes §4: arms placed in the world frame W (the base of arm 1, `y`
//! along the slide of arm 2, `z` up) and their start. Two forms of start, exactly one per cell:
//! - the planar set-up of the thesis' regulation experiments (`[planar]`: braked joints, the
//!   plane, the end-effector axis whose angle is ϑ) with a start in the planar cooperative
//!   variables of eq. (6.1) (`[start]`): two arms only, solved by planar inverse kinematics;
//! - every arm's joint positions of its full model (`q0`): any number N ≥ 2 of arms, which in
//!   general share no plane, so such a cell has no planar set-up ([`Cell::planar`] says so).

use std::collections::BTreeMap;
use std::path::Path;

use cooperative::planar::{
    EeAxis, PlanarCooperative, PlanarFrame, PlanarPose, planar_poses_from_cooperative,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use robot::model::JointKind;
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
    /// With [`Self::start`]: the planar two-arm form; absent when the arms give `q0`.
    #[serde(default)]
    pub planar: Option<PlanarSpec>,
    #[serde(default)]
    pub start: Option<StartSpec>,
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
    /// The start joint positions of the full model: a list in the model's joint order, or a
    /// table joint name → position naming every joint (radians, metres for a slide).
    #[serde(default)]
    pub q0: Option<toml::Value>,
    /// The three revolute joints that take the planar laws' three joint gains on the whole arms
    /// (the thesis' joints 2, 3, 5 of a SMART-3 S: shoulder, elbow, wrist pitch), the others'
    /// then matched to them by inertia. A planar cell's are the joints its brakes leave free.
    #[serde(default)]
    pub gain_joints: Option<Vec<String>>,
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

/// One arm, loaded: the full model, its braked joints and where it stands.
#[derive(Debug, Clone)]
pub struct ArmSetup {
    pub name: String,
    /// The URDF the model was loaded from (an arm file's `urdf`: the whole tree, for the
    /// viewers and the collision geometry).
    pub urdf: std::path::PathBuf,
    pub model: Model,
    /// Braked joints: (index in `model`, position), ascending. A planar cell's `[planar.braked]`;
    /// for a `q0` cell the prismatic joints at their `q0` (a slide held by its brake, as the
    /// whole-arm laws and plants expect).
    pub braked: Vec<(usize, f64)>,
    pub base: Isometry3<f64>,
    pub ee_frame: usize,
    /// `gain_joints` (indices in `model`, ascending), if the cell gives them.
    pub gain_joints: Option<[usize; 3]>,
}

/// One arm's part of the planar set-up.
#[derive(Debug, Clone)]
pub struct PlanarArmSetup {
    /// The free-joint sub-model of the planar experiments.
    pub model: Model,
    pub arm: PlanarArm,
}

/// The planar set-up of the regulation experiments (`[planar]` and `[start]`): only two-arm
/// cells that give it have one.
#[derive(Debug, Clone)]
pub struct PlanarSetup {
    pub plane: PlanarFrame,
    pub ee_axis: EeAxis,
    pub elbow: Elbow,
    /// The start in the planar cooperative variables (6.1), as the cell file gives it.
    pub start: PlanarCooperative,
    /// The arms' planar sub-models, in the cell's order (two).
    pub arms: Vec<PlanarArmSetup>,
}

/// The start pose of the arms, one entry per arm in the cell's order.
#[derive(Debug, Clone)]
pub struct StartPose {
    /// Free joints of each planar sub-model (empty for a cell without a planar set-up).
    pub q_planar: Vec<[f64; 3]>,
    /// All joints of each full model.
    pub q_full: Vec<Vec<f64>>,
    /// End-effector poses in W.
    pub ee: Vec<Isometry3<f64>>,
}

/// The cell, loaded and checked.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The file the cell was read from (named by the errors of [`Self::planar`]).
    pub file: std::path::PathBuf,
    /// The arms in the file's order: two for a planar cell, N ≥ 2 for a `q0` cell.
    pub arms: Vec<ArmSetup>,
    /// The planar set-up, if the cell gives one; read it through [`Self::planar`] where it is
    /// needed, so that its absence is an error naming the file.
    pub planar: Option<PlanarSetup>,
    /// The start joint positions and end-effector poses: the planar start solved once at load,
    /// or the arms' `q0` and their forward kinematics.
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
        let with_q0 = spec.arms.iter().filter(|a| a.q0.is_some()).count();
        // Exactly one form of start: every arm's q0, or [planar] with [start].
        let q0_form = with_q0 > 0;
        if q0_form {
            if let Some((k, a)) = (spec.arms.iter().enumerate()).find(|(_, a)| a.q0.is_none()) {
                return Err(err(
                    format!("arms[{k}] (`{}`).q0", a.name),
                    "missing: when one arm gives its start as q0, every arm does".into(),
                ));
            }
            if spec.start.is_some() {
                return Err(err(
                    "start".into(),
                    "the arms give their start as q0: a cell gives either every arm's q0 or `[planar]` with `[start]`, not both".into(),
                ));
            }
            if spec.planar.is_some() {
                return Err(err(
                    "planar".into(),
                    "the arms give their start as q0: the planar set-up goes with a `[start]` in the planar cooperative variables instead of q0".into(),
                ));
            }
            if spec.arms.len() < 2 {
                return Err(err(
                    "arms".into(),
                    format!("at least two arms are needed, got {}", spec.arms.len()),
                ));
            }
        } else {
            if spec.planar.is_none() && spec.start.is_none() {
                return Err(err(
                    "start".into(),
                    "missing: give every arm's start as q0 (joint positions of its full model), or `[planar]` with `[start]` (two arms)".into(),
                ));
            }
            if spec.arms.len() != 2 {
                return Err(err(
                    "arms".into(),
                    format!(
                        "exactly two arms are needed for a `[planar]` and `[start]` cell (the start is in the two-arm cooperative variables), got {}; give every arm's q0 instead",
                        spec.arms.len()
                    ),
                ));
            }
        }
        for (k, a) in spec.arms.iter().enumerate() {
            if spec.arms[..k].iter().any(|b| b.name == a.name) {
                return Err(err(
                    format!("arms[{k}].name"),
                    format!("`{}` names an earlier arm too", a.name),
                ));
            }
        }
        let mut arms = Vec::with_capacity(spec.arms.len());
        for (k, a) in spec.arms.iter().enumerate() {
            arms.push(load_arm(k, a, file, models_dir)?);
        }
        let (planar, start_config) = match (&spec.planar, &spec.start) {
            (Some(p), Some(s)) => {
                let planar = planar_setup(p, s, &spec.arms, &mut arms, file)?;
                let start_config = solve_start(&arms, &planar, &planar.start)
                    .map_err(|why| err("start".into(), why))?;
                (Some(planar), start_config)
            }
            (None, Some(_)) => {
                return Err(err(
                    "planar".into(),
                    "missing: `[start]` is in the planar cooperative variables and needs `[planar]`".into(),
                ));
            }
            (Some(_), None) => {
                return Err(err(
                    "start".into(),
                    "missing: `[planar]` needs a `[start]` in the planar cooperative variables"
                        .into(),
                ));
            }
            (None, None) => {
                let mut q_full = Vec::with_capacity(arms.len());
                for (k, (a, setup)) in spec.arms.iter().zip(&mut arms).enumerate() {
                    let q = joint_positions(k, a, &setup.model, file)?;
                    // A slide stands where q0 puts it, held by its brake.
                    setup.braked = (0..q.len())
                        .filter(|&i| setup.model.joints[i].kind == JointKind::Prismatic)
                        .map(|i| (i, q[i]))
                        .collect();
                    q_full.push(q);
                }
                let ee = (arms.iter().zip(&q_full))
                    .map(|(arm, q)| ee_pose(arm, q))
                    .collect();
                let start_config = StartPose {
                    q_planar: Vec::new(),
                    q_full,
                    ee,
                };
                (None, start_config)
            }
        };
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
            file: file.to_path_buf(),
            arms,
            planar,
            start_config,
            layout,
        })
    }

    /// The planar set-up, for the laws, scenarios and reports written in the thesis' plane;
    /// an error naming the cell file when the cell has none (its arms give q0).
    pub fn planar(&self) -> Result<&PlanarSetup, InputError> {
        self.planar.as_ref().ok_or_else(|| {
            InputError::new(
                &self.file,
                "planar",
                format!(
                    "missing: this needs the planar set-up of a two-arm cell (`[planar]` and `[start]`), and the cell's {} arms give their start as q0",
                    self.arms.len()
                ),
            )
        })
    }

    /// Joint positions of both arms reaching planar cooperative variables `c`, by the planar
    /// analytic inverse kinematics, and the resulting end-effector poses in W.
    pub fn start_pose(&self, c: &PlanarCooperative) -> Result<StartPose, String> {
        let planar = self.planar().map_err(|e| e.to_string())?;
        solve_start(&self.arms, planar, c)
    }
}

/// Arm `k` of the cell file `file`: its model (a path to a URDF or an arm file, relative to the
/// cell file, or a name in `models_dir`), end-effector frame and base; nothing braked yet.
fn load_arm(k: usize, a: &ArmSpec, file: &Path, models_dir: &Path) -> Result<ArmSetup, InputError> {
    let err = |field: String, reason: String| InputError::new(file, field, reason);
    let at = |f: &str| format!("arms[{k}] (`{}`).{f}", a.name);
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
    let gain_joints = (a.gain_joints.as_ref())
        .map(|names| gain_joints(names, &model).map_err(|why| err(at("gain_joints"), why)))
        .transpose()?;
    Ok(ArmSetup {
        name: a.name.clone(),
        urdf,
        model,
        braked: Vec::new(),
        base,
        ee_frame,
        gain_joints,
    })
}

/// The indices in `model` of the `gain_joints` `names`: three distinct revolute joints, in the
/// chain's order; else why not.
fn gain_joints(names: &[String], model: &Model) -> Result<[usize; 3], String> {
    let mut found = Vec::with_capacity(names.len());
    for name in names {
        let j = (model.joints.iter().position(|j| &j.name == name))
            .ok_or_else(|| format!("`{name}` is not a joint of `{}`", model.name))?;
        if model.joints[j].kind != JointKind::Revolute {
            return Err(format!("`{name}` is not a revolute joint"));
        }
        found.push(j);
    }
    let joints: [usize; 3] = found.try_into().map_err(|f: Vec<usize>| {
        format!(
            "{} joints given; three are needed (shoulder, elbow, wrist pitch)",
            f.len()
        )
    })?;
    if !joints.is_sorted() || joints[0] == joints[1] || joints[1] == joints[2] {
        return Err("three distinct joints in the chain's order are needed".into());
    }
    Ok(joints)
}

/// `[planar]` and `[start]` of a two-arm cell: the plane, the axis of ϑ, the elbow branch, the
/// braked joints (written into `arms`) and each arm's planar sub-model.
fn planar_setup(
    p: &PlanarSpec,
    s: &StartSpec,
    specs: &[ArmSpec],
    arms: &mut [ArmSetup],
    file: &Path,
) -> Result<PlanarSetup, InputError> {
    let err = |field: String, reason: String| InputError::new(file, field, reason);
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
        if !specs.iter().any(|a| &a.name == name) {
            return Err(err(
                format!("planar.braked.{name}"),
                "no arm of that name".into(),
            ));
        }
    }
    let mut planar_arms = Vec::with_capacity(arms.len());
    for (a, setup) in specs.iter().zip(arms.iter_mut()) {
        let model = &setup.model;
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
        let planar_model = lock_joints(model, &braked)
            .map_err(|e| err(format!("planar.braked.{}", a.name), e.to_string()))?;
        let planar_arm = PlanarArm::new(&planar_model, &setup.base, &a.ee_frame, ee_axis, plane)
            .map_err(|e| err(format!("planar.braked.{}", a.name), e.to_string()))?;
        setup.braked = braked;
        planar_arms.push(PlanarArmSetup {
            model: planar_model,
            arm: planar_arm,
        });
    }
    Ok(PlanarSetup {
        plane,
        ee_axis,
        elbow,
        start: PlanarCooperative {
            p_a: Vector2::from(s.p_a),
            theta_a: s.theta_a,
            p_r: Vector2::from(s.p_r),
            theta_r: s.theta_r,
        },
        arms: planar_arms,
    })
}

/// Arm `k`'s `q0` as joint positions of `model`, in its joint order, each within its limits.
fn joint_positions(
    k: usize,
    a: &ArmSpec,
    model: &Model,
    file: &Path,
) -> Result<Vec<f64>, InputError> {
    let field = |f: String| format!("arms[{k}] (`{}`).q0{f}", a.name);
    let err = |f: String, reason: String| InputError::new(file, field(f), reason);
    let number = |v: &toml::Value| match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    let names = || {
        (model.joints.iter().map(|j| j.name.as_str()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let n = model.dof();
    let q: Vec<f64> = match a.q0.as_ref() {
        Some(toml::Value::Array(list)) => {
            if list.len() != n {
                return Err(err(
                    String::new(),
                    format!(
                        "{} values given; `{}` has {n} joints ({})",
                        list.len(),
                        model.name,
                        names()
                    ),
                ));
            }
            let mut q = Vec::with_capacity(n);
            for (i, v) in list.iter().enumerate() {
                q.push(
                    number(v)
                        .ok_or_else(|| err(format!("[{i}]"), format!("`{v}` is not a number")))?,
                );
            }
            q
        }
        Some(toml::Value::Table(table)) => {
            for (joint, v) in table {
                if model.joint_index(joint).is_none() {
                    return Err(err(
                        format!(".{joint}"),
                        format!(
                            "`{}` has no joint `{joint}` (its joints: {})",
                            model.name,
                            names()
                        ),
                    ));
                }
                if number(v).is_none() {
                    return Err(err(format!(".{joint}"), format!("`{v}` is not a number")));
                }
            }
            let mut q = Vec::with_capacity(n);
            for j in &model.joints {
                let v = table.get(&j.name).and_then(number).ok_or_else(|| {
                    err(
                        format!(".{}", j.name),
                        "missing: a q0 table names every joint of the model".into(),
                    )
                })?;
                q.push(v);
            }
            q
        }
        other => {
            return Err(err(
                String::new(),
                format!(
                    "expected a list of joint positions in the model's joint order or a table joint name → position, got `{}`",
                    other.map_or_else(String::new, |v| v.to_string())
                ),
            ));
        }
    };
    for (j, &v) in model.joints.iter().zip(&q) {
        if !(v >= j.limits.lower && v <= j.limits.upper) {
            return Err(err(
                format!(".{}", j.name),
                format!(
                    "arm `{}`, joint `{}`: {v} is outside the joint limits [{}, {}]",
                    a.name, j.name, j.limits.lower, j.limits.upper
                ),
            ));
        }
    }
    Ok(q)
}

/// The end-effector pose in W of `arm` at joint positions `q` of its full model.
fn ee_pose(arm: &ArmSetup, q: &[f64]) -> Isometry3<f64> {
    let mut ws = Workspace::new(&arm.model);
    forward_kinematics(&arm.model, &mut ws, q);
    arm.base * ws.frame_placements[arm.ee_frame]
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

/// [`Cell::start_pose`] of `arms` with their planar set-up `planar`.
fn solve_start(
    arms: &[ArmSetup],
    planar: &PlanarSetup,
    c: &PlanarCooperative,
) -> Result<StartPose, String> {
    let (pose1, pose2): (PlanarPose, PlanarPose) = planar_poses_from_cooperative(c);
    let mut q_planar = Vec::with_capacity(arms.len());
    let mut q_full = Vec::with_capacity(arms.len());
    let mut ee = Vec::with_capacity(arms.len());
    for ((arm, pa), pose) in arms.iter().zip(&planar.arms).zip([pose1, pose2]) {
        let q = (pa.arm)
            .inverse(&pose, planar.elbow)
            .map_err(|e| format!("{}: {e}", arm.name))?;
        for (j, &v) in pa.model.joints.iter().zip(&q) {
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
        ee.push(ee_pose(arm, &full));
        q_planar.push(q);
        q_full.push(full);
    }
    Ok(StartPose {
        q_planar,
        q_full,
        ee,
    })
}
