//! The robot as data: a DH table plus the physical parameters the thesis does not give,
//! read from `models/*.toml`.
//!
//! Frames. Row `i` of the (standard) DH table gives `A_i = Rz(θ_i + q_i) Tz(d_i) Tx(a_i) Rx(α_i)`
//! (prismatic rows: `Tz(d_i + q_i)`). The URDF link moved by joint `i` has its frame on the
//! joint axis, `L_i = F_{i−1} · Rz(θ_i) · motion(q_i)` with `z` along the axis, and the DH frame is
//! `F_i = L_i · Tz(d_i) Tx(a_i) Rx(α_i)`. Link geometry (`parts`) is written in `L_i`: a link runs
//! from its own joint, `d_i` along `z`, then `a_i` along `x`, to the next joint. `F_0` is placed in
//! the URDF `base_link` by `base_to_dh0`; the flange is `F_n`; the `ee` frame (virtual-stick
//! origin) is `F_n · Tz(ee_offset)`.

mod mass_properties;

use std::path::Path;

use serde::Deserialize;

use crate::error::ModelError;
use crate::inertia::Inertia;
use crate::model::JointKind;

pub use mass_properties::part_inertia;

/// One robot: `models/<name>.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub name: String,
    pub description: String,
    /// Pose of the DH base frame `F_0` in `base_link` (identity when omitted).
    #[serde(default)]
    pub base_to_dh0: PoseSpec,
    /// Distance from the flange to the end-effector (virtual-stick) frame along the flange `z`, m.
    pub ee_offset: f64,
    /// The fixed base: geometry only (its mass never moves).
    pub base: BodySpec,
    /// The joints from base to tip, each with the link it moves.
    pub joints: Vec<JointSpec>,
    /// What the flange carries between flange and `ee` (F/T sensor and adapter plates).
    pub flange: BodySpec,
}

/// A rigid transform, `xyz` in m and `rpy` (roll, pitch, yaw about fixed x, y, z) in rad.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    #[serde(default)]
    pub xyz: [f64; 3],
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// One row of the DH table with the joint's drive and the link it moves.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    pub name: String,
    /// Name of the URDF link this joint moves.
    pub link: String,
    #[serde(rename = "type")]
    pub kind: JointKind,
    pub dh: DhRow,
    pub limits: LimitSpec,
    pub motor: MotorSpec,
    pub friction: FrictionSpec,
    /// The link this joint moves, as solid primitives in its link frame `L_i`.
    pub parts: Vec<PartSpec>,
}

/// Standard DH parameters (m, rad). For a revolute joint `theta` is the offset added to `q`;
/// for a prismatic joint `d` is.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DhRow {
    pub a: f64,
    pub d: f64,
    pub theta: f64,
    pub alpha: f64,
}

/// Joint limits: position (rad or m), speed (rad/s or m/s), torque (N·m) or force (N).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LimitSpec {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

/// The joint's motor and reduction. Reflected (joint-side) inertia is `rotor_inertia ·
/// gear_ratio²`; for a prismatic joint `gear_ratio` is in rad/m and the result is a mass.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// kg·m².
    pub rotor_inertia: f64,
    /// Motor turns per joint turn (rad/rad), or rad of motor per m of slide.
    pub gear_ratio: f64,
}

impl MotorSpec {
    /// Joint-side reflected motor inertia, `J_rotor · n²`.
    pub fn reflected_inertia(&self) -> f64 {
        self.rotor_inertia * self.gear_ratio * self.gear_ratio
    }
}

/// Joint friction of eq. (6.4), joint side: viscous `F_v` (N·m·s/rad), Coulomb `F_c` (N·m),
/// and the velocity threshold `q̇_s` (rad/s) below which the law is linear.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    pub viscous: f64,
    pub coulomb: f64,
    pub velocity_threshold: f64,
}

/// A rigid body made of primitives.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    pub parts: Vec<PartSpec>,
}

/// A solid primitive. Cylinders and tubes run from `from` to `to` (their axis); boxes are
/// centred at `center` with edges along the link axes. Either `density` (kg/m³) or `mass` (kg)
/// is given, never both. In TOML: `{ name = …, shape = "tube", from = …, to = …, radius = …,
/// wall = …, density = … }`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(from = "RawPart")]
pub struct PartSpec {
    pub name: String,
    pub shape: ShapeSpec,
    pub density: Option<f64>,
    pub mass: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ShapeSpec {
    /// Solid cylinder.
    Cylinder {
        from: [f64; 3],
        to: [f64; 3],
        radius: f64,
    },
    /// Tube of outer `radius` and wall thickness `wall`.
    Tube {
        from: [f64; 3],
        to: [f64; 3],
        radius: f64,
        wall: f64,
    },
    /// Solid box.
    Box { center: [f64; 3], size: [f64; 3] },
}

/// The TOML form of a part: one flat table tagged by `shape`, unknown keys rejected (serde
/// cannot deny unknown fields through `flatten`, so the table is read whole and then split).
#[derive(Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
enum RawPart {
    Cylinder {
        name: String,
        from: [f64; 3],
        to: [f64; 3],
        radius: f64,
        density: Option<f64>,
        mass: Option<f64>,
    },
    Tube {
        name: String,
        from: [f64; 3],
        to: [f64; 3],
        radius: f64,
        wall: f64,
        density: Option<f64>,
        mass: Option<f64>,
    },
    Box {
        name: String,
        center: [f64; 3],
        size: [f64; 3],
        density: Option<f64>,
        mass: Option<f64>,
    },
}

impl From<RawPart> for PartSpec {
    fn from(raw: RawPart) -> Self {
        let (name, shape, density, mass) = match raw {
            RawPart::Cylinder {
                name,
                from,
                to,
                radius,
                density,
                mass,
            } => (
                name,
                ShapeSpec::Cylinder { from, to, radius },
                density,
                mass,
            ),
            RawPart::Tube {
                name,
                from,
                to,
                radius,
                wall,
                density,
                mass,
            } => (
                name,
                ShapeSpec::Tube {
                    from,
                    to,
                    radius,
                    wall,
                },
                density,
                mass,
            ),
            RawPart::Box {
                name,
                center,
                size,
                density,
                mass,
            } => (name, ShapeSpec::Box { center, size }, density, mass),
        };
        Self {
            name,
            shape,
            density,
            mass,
        }
    }
}

impl RobotSpec {
    /// Reads and validates `models/<name>.toml`.
    pub fn from_file(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::new(path, "(file)", format!("cannot read: {e}")))?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates a specification; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ModelError> {
        let spec: Self = toml::from_str(text).map_err(|e| {
            let field = e.span().map_or_else(
                || "(document)".to_string(),
                |s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!("line {line}")
                },
            );
            ModelError::new(file, field, e.message().to_string())
        })?;
        spec.validate(file)?;
        Ok(spec)
    }

    fn validate(&self, file: &Path) -> Result<(), ModelError> {
        let err = |field: String, reason: String| Err(ModelError::new(file, field, reason));
        if self.joints.is_empty() {
            return err("joints".into(), "at least one joint is needed".into());
        }
        if !(self.ee_offset.is_finite() && self.ee_offset >= 0.0) {
            return err(
                "ee_offset".into(),
                format!("must be finite and ≥ 0, got {}", self.ee_offset),
            );
        }
        let mut names = std::collections::BTreeSet::new();
        for (i, j) in self.joints.iter().enumerate() {
            let at = |f: &str| format!("joints[{i}] (`{}`).{f}", j.name);
            if !names.insert(j.name.as_str()) || !names.insert(j.link.as_str()) {
                return err(at("name"), "duplicate joint or link name".into());
            }
            let dh = [j.dh.a, j.dh.d, j.dh.theta, j.dh.alpha];
            if dh.iter().any(|v| !v.is_finite()) {
                return err(at("dh"), "non-finite DH parameter".into());
            }
            let l = &j.limits;
            if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
                return err(
                    at("limits"),
                    format!("need finite lower < upper, got [{}, {}]", l.lower, l.upper),
                );
            }
            for (f, v) in [("limits.velocity", l.velocity), ("limits.effort", l.effort)] {
                if !(v.is_finite() && v > 0.0) {
                    return err(at(f), format!("must be finite and > 0, got {v}"));
                }
            }
            for (f, v) in [
                ("motor.rotor_inertia", j.motor.rotor_inertia),
                ("motor.gear_ratio", j.motor.gear_ratio),
                ("friction.viscous", j.friction.viscous),
                ("friction.coulomb", j.friction.coulomb),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return err(at(f), format!("must be finite and ≥ 0, got {v}"));
                }
            }
            let qs = j.friction.velocity_threshold;
            if !(qs.is_finite() && qs > 0.0) {
                return err(
                    at("friction.velocity_threshold"),
                    format!("must be finite and > 0, got {qs}"),
                );
            }
            check_parts(&j.parts, &at("parts"), file)?;
            if self.link_inertia(i).mass <= 0.0 {
                return err(at("parts"), "a moving link needs a positive mass".into());
            }
        }
        check_parts(&self.base.parts, "base.parts", file)?;
        check_parts(&self.flange.parts, "flange.parts", file)?;
        Ok(())
    }

    /// Mass properties of the link moved by joint `i`, in its link frame `L_i`.
    pub fn link_inertia(&self, i: usize) -> Inertia {
        body_inertia(&self.joints[i].parts)
    }
}

/// Mass properties of a body made of parts, in the frame the parts are written in.
pub fn body_inertia(parts: &[PartSpec]) -> Inertia {
    parts
        .iter()
        .map(part_inertia)
        .fold(Inertia::zero(), |acc, p| acc.combined(&p))
}

fn check_parts(parts: &[PartSpec], at: &str, file: &Path) -> Result<(), ModelError> {
    for (k, p) in parts.iter().enumerate() {
        let field = |f: &str| format!("{at}[{k}] (`{}`).{f}", p.name);
        let fail = |f: &str, reason: String| Err(ModelError::new(file, field(f), reason));
        match (p.density, p.mass) {
            (Some(_), Some(_)) => {
                return fail("mass", "give either density or mass, not both".into());
            }
            (None, None) => {
                return fail("mass", "missing: give density (kg/m³) or mass (kg)".into());
            }
            (Some(v), None) if !(v.is_finite() && v > 0.0) => {
                return fail("density", format!("must be finite and > 0, got {v}"));
            }
            (None, Some(v)) if !(v.is_finite() && v > 0.0) => {
                return fail("mass", format!("must be finite and > 0, got {v}"));
            }
            _ => {}
        }
        let positive = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                fail(f, format!("must be finite and > 0, got {v}"))
            }
        };
        match &p.shape {
            ShapeSpec::Cylinder { from, to, radius }
            | ShapeSpec::Tube {
                from, to, radius, ..
            } => {
                positive("radius", *radius)?;
                let len = (0..3)
                    .map(|c| (to[c] - from[c]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                positive("to", len).map_err(|_| {
                    ModelError::new(file, field("to"), "axis of zero length".to_string())
                })?;
                if let ShapeSpec::Tube { wall, .. } = &p.shape {
                    positive("wall", *wall)?;
                    if *wall > *radius {
                        return fail(
                            "wall",
                            format!("wall {wall} m thicker than the radius {radius} m"),
                        );
                    }
                }
            }
            ShapeSpec::Box { size, .. } => {
                for v in size {
                    positive("size", *v)?;
                }
            }
        }
    }
    Ok(())
}
