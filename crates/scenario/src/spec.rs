//! Scenario files (`scenarios/<name>.toml`): one experiment of the thesis with its variants.
//!
//! A file is a base run (every key of [`RunSpec`]) plus `[[variants]]`, each a partial table
//! merged over the base (a variant may change a few fields: the controller's kind, α, force
//! loop, object, plant). `--set key.path=value` overrides apply to every variant that runs
//! ([`Scenario::from_file_for`]). The merged table is then
//! read strictly: unknown fields, wrong types and out-of-range values are errors naming the
//! file, the variant and the field.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::InputError;
use crate::sampling::VelocitySource;

/// One run: a variant of a scenario, fully specified.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Variant name (unique in the file).
    pub name: String,
    /// One line on what the run shows.
    pub description: String,
    /// The cell file, relative to the scenario file.
    pub cell: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Window at the end of the run over which steady state is averaged, s.
    #[serde(default = "default_window")]
    pub steady_state_window: f64,
    pub plant: PlantSpec,
    pub object: ObjectSpec,
    pub controller: ControllerSpec,
    /// The task: displacements of the planar cooperative variables from the start.
    pub phases: Vec<PhaseSpec>,
    /// The planar phases run this many times faster (1 when omitted): their starts, durations,
    /// periods and ramps divided by it, chirp frequencies multiplied; the run's `duration` is
    /// kept. A sweep axis for "how fast may the object move".
    #[serde(default = "unit_speed")]
    pub speed: f64,
    #[serde(default = "SensorSpec::ati")]
    pub sensor: SensorSpec,
    /// The spatial task: of kinematic control (ch. 3, `controller.kind = "kinematic"`: its
    /// start and phases) and of the whole arms (`arms = "whole"`: the phases, from the cell's
    /// start). Required by those, refused by the planar laws (whose task is the planar
    /// `phases`).
    #[serde(default)]
    pub spatial: Option<SpatialTaskSpec>,
    /// Which joints the regulation laws drive: `"planar"` (the default, the thesis' set-up:
    /// joints 2, 3, 5, the others braked) or `"whole"` (the six revolute joints of each arm, the
    /// 7-axis arm's slide braked; the laws of dimension 6, the task the `[spatial]` phases from
    /// the cell's start: [`crate::spatial`]).
    #[serde(default)]
    pub arms: ArmsSpec,
}

/// The kind of experiment a variant runs: decided once, here ([`RunKind::of`]), from the file
/// format's `arms` and `controller.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// Regulation on the planar arms (§6.4): joints 2, 3, 5 of each arm free, the others
    /// braked; a planar law ([`crate::planar`]).
    PlanarRegulation,
    /// Regulation on the whole arms (`arms = "whole"`): the laws of dimension 6
    /// ([`crate::spatial`]).
    SpatialRegulation,
    /// Kinematic control (§6.3, `controller.kind = "kinematic"`): CLIK references held by the
    /// axis loops ([`crate::kinematic`]).
    Kinematic,
}

impl RunKind {
    /// The kind of run of `spec` (the file format lets `arms = "whole"` take only the joint
    /// and operational laws, and a kinematic controller only the planar `arms`).
    pub fn of(spec: &RunSpec) -> Self {
        match (spec.arms, spec.controller.kind) {
            (ArmsSpec::Whole, _) => RunKind::SpatialRegulation,
            (ArmsSpec::Planar, ControllerKind::Kinematic) => RunKind::Kinematic,
            (ArmsSpec::Planar, _) => RunKind::PlanarRegulation,
        }
    }
}

/// The `arms` of a run.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ArmsSpec {
    #[default]
    Planar,
    Whole,
}

fn default_window() -> f64 {
    0.5
}

fn unit_speed() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    Rapier,
    Reference,
}

impl std::fmt::Display for PlantKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

impl PlantKind {
    /// Every plant, in the order `--plant` lists them.
    pub const ALL: &[PlantKind] = &[PlantKind::Rapier, PlantKind::Reference];

    /// The plant of this kind built from `config` (the one place a plant is chosen).
    pub fn build(self, config: &sim::PlantConfig) -> Result<Box<dyn sim::Plant>, sim::PlantError> {
        Ok(match self {
            PlantKind::Rapier => Box::new(sim::rapier::RapierPlant::new(config)?),
            PlantKind::Reference => Box::new(sim::reference::ReferencePlant::new(config)?),
        })
    }

    /// The name scenario files and `--plant` use.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Rapier => "rapier",
            PlantKind::Reference => "reference",
        }
    }

    /// The name reports and tables print.
    pub fn label(self) -> &'static str {
        match self {
            PlantKind::Rapier => "Rapier",
            PlantKind::Reference => "reference",
        }
    }

    /// Whether `plant.substeps` (solver substeps per physics step) means anything to it.
    pub fn has_substeps(self) -> bool {
        matches!(self, PlantKind::Rapier)
    }
}

#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    pub kind: PlantKind,
    /// Physics step, s (a divisor of the 2 ms control period).
    pub dt: f64,
    /// Solver substeps per physics step (Rapier).
    #[serde(default = "one")]
    pub substeps: usize,
    /// Joint friction of eq. (6.4).
    #[serde(default = "yes")]
    pub friction: bool,
    /// Closed-loop bandwidth ω (rad/s) of the C3G axis loops that hold position references (a
    /// kinematic run's joints, the position-controlled arm of master/slave and
    /// leader/follower); 50 rad/s when omitted. Every joint gets its three closed-loop poles at
    /// `−ω` for the inertia `M_jj(q₀)` ([`sim::servo_gains`]).
    #[serde(default = "c3g_bandwidth")]
    pub servo_bandwidth: f64,
    /// When a run that stays finite counts as a runaway and stops with exit 3 (a hard stop
    /// held, an internal force, kinetic energy pumped in, a saturation held): `sim::runaway`.
    #[serde(default)]
    pub runaway: sim::RunawayLimits,
}

fn c3g_bandwidth() -> f64 {
    50.0
}

fn one() -> usize {
    1
}

fn yes() -> bool {
    true
}

/// The object: `kind = "none" | "rigid" | "compliant" | "beam" | "contact"`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectSpec {
    None,
    Rigid {
        /// kg.
        #[serde(default)]
        mass: f64,
        /// Principal moments about C, absolute-frame axes at the start, kg·m².
        #[serde(default)]
        inertia: [f64; 3],
    },
    Compliant {
        /// Diagonal stiffness in the absolute frame `[x, y, z, rx, ry, rz]`, N/m and N·m/rad.
        stiffness: [f64; 6],
        /// Diagonal damping, N·s/m and N·m·s/rad.
        damping: [f64; 6],
    },
    /// An elastic beam from grasp 1 to grasp 2 ([`beam`]): the thesis' object (`preset =
    /// "thesis"`, the default) or the user's `pieces`, in `segments` rigid segments.
    Beam {
        #[serde(default)]
        preset: Option<BeamPreset>,
        #[serde(default)]
        pieces: Option<Vec<PieceSpec>>,
        #[serde(default = "default_segments")]
        segments: usize,
        /// ζ at the held beam's first mode.
        #[serde(default = "default_damping_ratio")]
        damping_ratio: f64,
        /// θ of the implicit step: 1 backward Euler (default), ½ trapezoidal.
        #[serde(default = "backward_euler")]
        theta: f64,
        /// The beam condensed onto its grasps: a massless 6-DOF spring of its static stiffness
        /// carrying its weight (no modes), for comparison with the beam itself.
        #[serde(default)]
        condensed: bool,
    },
    /// A free object held between two flat pads by friction ([`sim::contact`]): a box or a
    /// cylinder whose length along the grasp axis fills the gap between the pads' faces at the
    /// start (each pad in front of its end effector along the end effector's `z` axis, which
    /// must point at the other end effector), optionally resting on a table at the start.
    Contact {
        /// Across the grasp axis, m (the object frame: end effector 1's axes at the start).
        shape: ContactShapeSpec,
        /// kg; or `density`, kg/m³ (one of the two).
        #[serde(default)]
        mass: Option<f64>,
        #[serde(default)]
        density: Option<f64>,
        /// Coulomb friction μ between the pads and the object.
        friction: f64,
        #[serde(default)]
        pad: PadSpec,
        /// A horizontal table under the object at the start, its top touching the object.
        #[serde(default)]
        table: Option<TableSpec>,
        /// The reference plant's contact law (per contact point), defaults of
        /// [`sim::contact::ContactLaw`].
        #[serde(default)]
        law: ContactLawSpec,
    },
}

/// The cross-section of a contact object: `{ kind = "box", width, height }` (along end
/// effector 1's `x`, `y`) or `{ kind = "cylinder", diameter }` (its axis the grasp axis), m.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactShapeSpec {
    Box { width: f64, height: f64 },
    Cylinder { diameter: f64 },
}

/// Each end effector's pad: `width` × `height` across (its `x`, `y`), `thickness` along its `z`,
/// m; its back face at the end-effector origin.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PadSpec {
    pub width: f64,
    pub height: f64,
    pub thickness: f64,
}

impl Default for PadSpec {
    fn default() -> Self {
        Self {
            width: 0.06,
            height: 0.06,
            thickness: 0.01,
        }
    }
}

/// The table a contact object rests on at the start: its friction against the object.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    pub friction: f64,
}

/// The reference plant's contact law, each field defaulting to [`sim::contact::ContactLaw`]'s.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ContactLawSpec {
    pub normal_stiffness: f64,
    pub normal_damping: f64,
    pub tangential_stiffness: f64,
    pub tangential_damping: f64,
    pub substeps: usize,
}

impl Default for ContactLawSpec {
    fn default() -> Self {
        let d = sim::contact::ContactLaw::default();
        Self {
            normal_stiffness: d.normal_stiffness,
            normal_damping: d.normal_damping,
            tangential_stiffness: d.tangential_stiffness,
            tangential_damping: d.tangential_damping,
            substeps: d.substeps,
        }
    }
}

impl ContactLawSpec {
    pub fn law(&self) -> sim::contact::ContactLaw {
        sim::contact::ContactLaw {
            substeps: self.substeps,
            normal_stiffness: self.normal_stiffness,
            normal_damping: self.normal_damping,
            tangential_stiffness: self.tangential_stiffness,
            tangential_damping: self.tangential_damping,
        }
    }
}

/// The table's half extents, m: wide and thin under any object of the cell.
const TABLE_HALF_EXTENTS: [f64; 3] = [0.3, 0.3, 0.01];

/// The most one end effector's `z` axis may turn away from the other end effector for a
/// contact grasp, rad.
const FACING_TOLERANCE: f64 = 0.05;

/// The most segments a beam may have (N = 30, the default, is within 6e-4 of N = 120 on the
/// thesis' object's condensed stiffness).
pub const MAX_SEGMENTS: usize = 200;

fn default_segments() -> usize {
    beam::presets::DEFAULT_SEGMENTS
}

fn default_damping_ratio() -> f64 {
    0.02
}

fn backward_euler() -> f64 {
    1.0
}

/// A beam preset.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BeamPreset {
    /// Bronze bars in an aluminium clamp between aluminium flanges ([`beam::presets`]).
    Thesis,
}

/// One piece of a user's beam.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PieceSpec {
    /// m; omitted on the one piece that fills the rest of the grasp distance.
    #[serde(default)]
    pub length: Option<f64>,
    pub material: MaterialSpec,
    pub section: SectionSpec,
}

/// `"bronze"`, `"aluminium"` or `{ young, shear, density }` (Pa, Pa, kg/m³).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum MaterialSpec {
    Named(MaterialName),
    Custom {
        young: f64,
        shear: f64,
        density: f64,
    },
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MaterialName {
    Bronze,
    Aluminium,
}

/// `{ kind = "rectangle", width, height }` or `{ kind = "circle", diameter }`, m.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SectionSpec {
    Rectangle { width: f64, height: f64 },
    Circle { diameter: f64 },
}

impl PieceSpec {
    fn piece(&self) -> beam::Piece {
        beam::Piece {
            length: self.length,
            material: match self.material {
                MaterialSpec::Named(MaterialName::Bronze) => beam::Material::BRONZE,
                MaterialSpec::Named(MaterialName::Aluminium) => beam::Material::ALUMINIUM,
                MaterialSpec::Custom {
                    young,
                    shear,
                    density,
                } => beam::Material {
                    young,
                    shear,
                    density,
                },
            },
            section: match self.section {
                SectionSpec::Rectangle { width, height } => {
                    beam::Section::Rectangle { width, height }
                }
                SectionSpec::Circle { diameter } => beam::Section::Circle { diameter },
            },
        }
    }
}

use crate::controllers::{ControllerContext, JointGains, ResolvedController};
pub use crate::controllers::{ControllerKind, ControllerSpec};

/// The kind of an [`ObjectSpec`], as summaries name it.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ObjectKind {
    None,
    Rigid,
    Compliant,
    Beam,
    Contact,
}

impl std::fmt::Display for ObjectKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            ObjectKind::None => "none",
            ObjectKind::Rigid => "rigid",
            ObjectKind::Compliant => "compliant",
            ObjectKind::Beam => "beam",
            ObjectKind::Contact => "contact",
        })
    }
}

impl ObjectSpec {
    pub fn kind(&self) -> ObjectKind {
        match self {
            ObjectSpec::None => ObjectKind::None,
            ObjectSpec::Rigid { .. } => ObjectKind::Rigid,
            ObjectSpec::Compliant { .. } => ObjectKind::Compliant,
            ObjectSpec::Beam { .. } => ObjectKind::Beam,
            ObjectSpec::Contact { .. } => ObjectKind::Contact,
        }
    }

    /// A contact object between the end effectors at `ee` (the cell's start): refused when the
    /// cell does not have two end effectors facing each other along their `z` axes with room
    /// for the pads, naming the field.
    pub fn contact_object(
        &self,
        ee: &[Isometry3<f64>],
    ) -> Result<Option<sim::contact::ContactObject>, (String, String)> {
        use sim::contact::{ContactObject, ObjectShape, Pad, PadMount};
        let ObjectSpec::Contact {
            shape,
            mass,
            density,
            friction,
            pad,
            table,
            law,
        } = self
        else {
            return Ok(None);
        };
        let [x1, x2] = ee else {
            return Err((
                "object.kind".into(),
                format!(
                    "a contact grasp is held by two arms; the cell has {}",
                    ee.len()
                ),
            ));
        };
        let axis = x2.translation.vector - x1.translation.vector;
        for (k, (x, toward)) in [(x1, axis), (x2, -axis)].into_iter().enumerate() {
            let z = x.rotation * Vector3::z();
            let angle = z.angle(&toward);
            if angle.is_nan() || angle > FACING_TOLERANCE {
                return Err((
                    "object.kind".into(),
                    format!(
                        "a contact grasp needs each end effector's z axis to point at the other;                          end effector {}'s is {:.3} rad off",
                        k + 1,
                        angle
                    ),
                ));
            }
        }
        let gap = axis.norm() - 2.0 * pad.thickness;
        if gap.is_nan() || gap <= 0.0 {
            return Err((
                "object.pad.thickness".into(),
                format!(
                    "two pads of {} m leave no room between end effectors {:.4} m apart",
                    pad.thickness,
                    axis.norm()
                ),
            ));
        }
        let shape = match *shape {
            ContactShapeSpec::Box { width, height } => ObjectShape::Box {
                half_extents: Vector3::new(width, height, gap) * 0.5,
            },
            ContactShapeSpec::Cylinder { diameter } => ObjectShape::Cylinder {
                radius: 0.5 * diameter,
                half_height: 0.5 * gap,
            },
        };
        let volume = match shape {
            ObjectShape::Box { half_extents: h } => 8.0 * h.x * h.y * h.z,
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => std::f64::consts::PI * radius * radius * 2.0 * half_height,
        };
        let density = match (mass, density) {
            (Some(m), None) => m / volume,
            (None, Some(d)) => *d,
            _ => {
                return Err((
                    "object.mass".into(),
                    "give the contact object's mass or its density, one of the two".into(),
                ));
            }
        };
        let centre = (x1.translation.vector + x2.translation.vector) * 0.5;
        let pose = Isometry3::from_parts(Translation3::from(centre), x1.rotation);
        let half = Vector3::new(pad.width, pad.height, pad.thickness) * 0.5;
        let mut pads: Vec<Pad> = (0..2)
            .map(|k| Pad {
                mount: PadMount::Arm(k),
                pose: Isometry3::translation(0.0, 0.0, half.z),
                half_extents: half,
                friction: *friction,
            })
            .collect();
        let mut object = ContactObject {
            shape,
            density,
            pose,
            pads: Vec::new(),
            law: law.law(),
        };
        if let Some(table) = table {
            // Under the object's lowest point: its top face touching it.
            let low = object.lowest_point();
            let t = Vector3::from(TABLE_HALF_EXTENTS);
            pads.push(Pad {
                mount: PadMount::World,
                pose: Isometry3::translation(centre.x, centre.y, low - t.z),
                half_extents: t,
                friction: table.friction,
            });
        }
        object.pads = pads;
        object
            .check(2)
            .map_err(|e| ("object".to_string(), e.to_string()))?;
        Ok(Some(object))
    }

    /// A beam's design (pieces, segments, damping); `None` for the other objects.
    pub fn beam_design(&self) -> Option<beam::presets::BeamDesign> {
        let ObjectSpec::Beam {
            pieces,
            segments,
            damping_ratio,
            ..
        } = self
        else {
            return None;
        };
        Some(beam::presets::BeamDesign {
            pieces: match pieces {
                Some(p) => beam::presets::Pieces::Given(p.iter().map(PieceSpec::piece).collect()),
                None => beam::presets::Pieces::Thesis,
            },
            segments: *segments,
            damping_ratio: *damping_ratio,
        })
    }

    /// The object as the plants and the predictor model it: a rigid closure, the compliant
    /// object (a [`sim::object::Spring`] with these diagonal gains in the rest absolute frame),
    /// or a contact grasp between the end effectors at `ee` (the cell's start;
    /// [`Self::contact_object`] has checked it, else there is no object).
    pub fn model(&self, ee: &[Isometry3<f64>]) -> sim::ObjectModel {
        let diag6 = |v: &[f64; 6]| {
            nalgebra::Matrix6::from_diagonal(&nalgebra::Vector6::from_column_slice(v))
        };
        match self {
            ObjectSpec::None => sim::ObjectModel::None,
            ObjectSpec::Rigid { mass, inertia } => sim::ObjectModel::Rigid {
                mass: *mass,
                inertia: nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(*inertia)),
                spherical_grasps: false,
            },
            ObjectSpec::Compliant { stiffness, damping } => sim::ObjectModel::Compliant {
                stiffness: diag6(stiffness),
                damping: diag6(damping),
            },
            ObjectSpec::Beam {
                theta, condensed, ..
            } => sim::ObjectModel::Beam {
                design: self.beam_design().expect("a beam"),
                theta: *theta,
                condensed: *condensed,
            },
            ObjectSpec::Contact { .. } => match self.contact_object(ee) {
                Ok(Some(object)) => sim::ObjectModel::Contact(Box::new(object)),
                _ => sim::ObjectModel::None,
            },
        }
    }

    /// The object's parameters as `summary.json` and the logs print them (the compliant
    /// object is massless).
    pub fn params(&self) -> serde_json::Value {
        match self {
            ObjectSpec::None => serde_json::json!({ "kind": "none" }),
            ObjectSpec::Rigid { mass, inertia } => {
                serde_json::json!({ "kind": "rigid", "mass": mass, "inertia": inertia })
            }
            ObjectSpec::Compliant { stiffness, damping } => serde_json::json!({
                "kind": "compliant", "mass": 0.0, "stiffness": stiffness, "damping": damping
            }),
            ObjectSpec::Beam {
                pieces,
                segments,
                damping_ratio,
                theta,
                condensed,
                ..
            } => serde_json::json!({
                "kind": "beam",
                "condensed": condensed,
                "preset": if pieces.is_some() { "none" } else { "thesis" },
                "pieces": pieces.as_ref().map(|p| p.iter().map(|p| {
                    let piece = p.piece();
                    serde_json::json!({
                        "length": piece.length,
                        "young": piece.material.young,
                        "shear": piece.material.shear,
                        "density": piece.material.density,
                        "section": match piece.section {
                            beam::Section::Rectangle { width, height } => serde_json::json!({
                                "kind": "rectangle", "width": width, "height": height
                            }),
                            beam::Section::Circle { diameter } => serde_json::json!({
                                "kind": "circle", "diameter": diameter
                            }),
                        },
                    })
                }).collect::<Vec<_>>()),
                "segments": segments,
                "damping_ratio": damping_ratio,
                "theta": theta,
            }),
            ObjectSpec::Contact {
                shape,
                mass,
                density,
                friction,
                pad,
                table,
                law,
            } => {
                let law = law.law();
                serde_json::json!({
                    "kind": "contact",
                    "shape": shape,
                    "mass": mass,
                    "density": density,
                    "friction": friction,
                    "pad": pad,
                    "table": table,
                    "law": {
                        "normal_stiffness": law.normal_stiffness,
                        "normal_damping": law.normal_damping,
                        "tangential_stiffness": law.tangential_stiffness,
                        "tangential_damping": law.tangential_damping,
                        "substeps": law.substeps,
                    },
                })
            }
        }
    }
}

/// The longest computation delay a scenario may ask for, in control periods.
pub const MAX_DELAY: usize = 10;

/// One phase: displacements of the planar cooperative variables over `duration`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhaseSpec {
    /// When the phase begins, s (default: when the previous one ends); overlapping phases add.
    #[serde(default)]
    pub start: Option<f64>,
    pub duration: f64,
    #[serde(default)]
    pub p_a: [f64; 2],
    #[serde(default)]
    pub theta_a: f64,
    #[serde(default)]
    pub p_r: [f64; 2],
    #[serde(default)]
    pub theta_r: f64,
    /// `{ kind = "quintic" }` (the default), `{ kind = "chirp", f0, f1 }` (Hz: the
    /// displacements as the amplitudes of a frequency sweep that ends where it began) or
    /// `{ kind = "periodic", period, ramp }` (s: `p_a` to the centre of a circle of the object
    /// centre, the rest as sinusoid amplitudes; [`crate::task::Profile::Periodic`]).
    #[serde(default)]
    pub profile: ProfileSpec,
}

/// A phase's time profile ([`crate::task::Profile`]).
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProfileSpec {
    #[default]
    Quintic,
    Chirp {
        f0: f64,
        f1: f64,
    },
    Periodic {
        period: f64,
        #[serde(default)]
        ramp: f64,
    },
}

/// The `[spatial]` table: the start and the phases of a spatial task (the CLIK's own
/// parameters are the `[controller]`'s, the axis loops' bandwidth the `[plant]`'s).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpatialTaskSpec {
    /// Required by kinematic control; spatial regulation (`arms = "whole"`) starts from the
    /// cell's start and refuses it.
    #[serde(default)]
    pub start: Option<SpatialStartSpec>,
    /// Displacements from the start, one after the other, then held.
    pub phases: Vec<SpatialPhaseSpec>,
}

/// The start of a spatial task: joint positions, and optionally the cooperative pose to solve
/// for from them (CLIK with the slide of arm 2 locked at its value in `q[1]`).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpatialStartSpec {
    /// Every joint of each arm, one list per arm in the cell's order (rad, m for a slide): the
    /// start, or the seed of the solve. In the thesis' cell arm 1's six joints, then arm 2's
    /// slide and six joints.
    pub q: Vec<Vec<f64>>,
    #[serde(default)]
    pub pose: Option<CooperativePoseSpec>,
}

/// `{p_a, R_a}` (W) and `{p_r¹, R_r¹}` (frame 1); rotations as rotation vectors (axis · angle).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CooperativePoseSpec {
    pub p_a: [f64; 3],
    #[serde(default)]
    pub rot_a: [f64; 3],
    pub p_r: [f64; 3],
    #[serde(default)]
    pub rot_r: [f64; 3],
}

/// One spatial phase over `duration` (quintic time law): `Δp_a` and a rotation `rot_a` of the
/// absolute frame about W axes (`R_a,d = Rot(s·rot_a) R_a,0`); `Δp_r¹` and a rotation `rot_r`
/// of the relative frame about frame-1 axes (`R_r,d¹ = Rot(s·rot_r) R_r,0¹`).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpatialPhaseSpec {
    pub duration: f64,
    #[serde(default)]
    pub p_a: [f64; 3],
    #[serde(default)]
    pub rot_a: [f64; 3],
    #[serde(default)]
    pub p_r: [f64; 3],
    #[serde(default)]
    pub rot_r: [f64; 3],
    /// Three arms or more (whole arms): how far each grasp moves toward the object's centre
    /// (the centroid of the end effectors at the start), m — a squeeze along every line from a
    /// grasp to the centre, with the arms' orientations in the absolute frame kept. Two arms
    /// squeeze by `p_r` instead.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub squeeze: f64,
    /// Redundancy resolution (3.8)–(3.9): ascend the manipulability of the absolute position.
    #[serde(default)]
    pub secondary_task: bool,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// F/T sensor options (the ATI F/T 130/10 characteristics are the plant's).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Standard deviation of additive noise per component `[fx, fy, fz, μx, μy, μz]`.
    #[serde(default)]
    pub noise: [f64; 6],
    /// Seed of the noise streams.
    #[serde(default)]
    pub seed: u64,
    /// Range `[force N, moment N·m]` beyond which the readings saturate (the ATI F/T 130/10's
    /// ±130 N, ±10 N·m when omitted).
    #[serde(default = "ati_range")]
    pub range: [f64; 2],
    /// Quantum of the resolver positions (rad, m for the slide); exact when omitted.
    #[serde(default)]
    pub resolver_quantum: Option<f64>,
}

fn ati_range() -> [f64; 2] {
    [130.0, 10.0]
}

impl SensorSpec {
    /// The thesis' sensor, noise-free.
    pub fn ati() -> Self {
        Self {
            noise: [0.0; 6],
            seed: 0,
            range: ati_range(),
            resolver_quantum: None,
        }
    }
}

/// The arms of `cell` at rest at its start pose `start`: the braked planar models at
/// `q_planar` (which needs the cell's planar set-up), or (`spatial`) the full ones at `q_full`
/// ([`plant_arm`]).
pub fn start_arms(
    cell: &crate::Cell,
    start: &cell::StartPose,
    spatial: bool,
) -> Result<Vec<sim::ArmPlant>, InputError> {
    if spatial {
        return Ok((cell.arms.iter().enumerate())
            .map(|(k, a)| plant_arm(a, &a.model, &start.q_full[k]))
            .collect());
    }
    let planar = cell.planar()?;
    Ok((cell.arms.iter().zip(&planar.arms).enumerate())
        .map(|(k, (a, p))| plant_arm(a, &p.model, &start.q_planar[k]))
        .collect())
}

/// An arm of the cell as a plant sees it: `model` (the full or the braked one) at rest at
/// `q0`, with the URDF's collision geometry.
pub fn plant_arm(arm: &crate::ArmSetup, model: &robot::Model, q0: &[f64]) -> sim::ArmPlant {
    sim::ArmPlant {
        name: arm.name.clone(),
        model: model.clone(),
        base: arm.base,
        ee_frame: arm.ee_frame,
        q0: nalgebra::DVector::from_column_slice(q0),
        urdf: Some(arm.urdf.clone()),
    }
}

impl RunSpec {
    /// The cell file of this variant of the scenario file `scenario_file` (`cell` is relative to
    /// it).
    pub fn cell_file(&self, scenario_file: &Path) -> PathBuf {
        scenario_file
            .parent()
            .unwrap_or(Path::new("."))
            .join(&self.cell)
    }

    /// The controller of this run in a cell of `arms` arms, every default worked out
    /// ([`ResolvedController`]).
    pub fn controller(&self, arms: usize) -> ResolvedController {
        let context = ControllerContext {
            servo_bandwidth: self.plant.servo_bandwidth,
            resolver_quantum: self.sensor.resolver_quantum,
            whole_arms: RunKind::of(self) == RunKind::SpatialRegulation,
            arms,
        };
        ResolvedController::resolve(&self.controller, &context)
    }

    /// The plant configuration of this run around `arms` and `object`: the physics step,
    /// friction and the sensors of the file.
    pub fn plant_config(
        &self,
        arms: Vec<sim::ArmPlant>,
        object: sim::ObjectModel,
    ) -> sim::PlantConfig {
        let mut config = sim::PlantConfig::new(arms, object);
        config.timing = sim::Timing {
            dt: self.plant.dt,
            substeps: self.plant.substeps,
        };
        config.friction = self.plant.friction;
        config.servo_bandwidth = self.plant.servo_bandwidth;
        config.runaway = self.plant.runaway;
        config.resolver_quantum = self.sensor.resolver_quantum;
        config.ft_sensor = sim::FtSensor {
            noise_std: self.sensor.noise,
            seed: self.sensor.seed,
            force_range: self.sensor.range[0],
            moment_range: self.sensor.range[1],
            ..sim::FtSensor::ati_130_10()
        };
        config
    }
}

/// A scenario file: its name, its description and the runs of its variants.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub file: PathBuf,
    pub runs: Vec<RunSpec>,
}

impl Scenario {
    /// Reads `path`, merges each variant over the base and applies `overrides` (`key.path=value`,
    /// the value in TOML syntax; a bare word is a string).
    pub fn from_file(path: &Path, overrides: &[String]) -> Result<Self, InputError> {
        Self::from_file_for(path, overrides, &[])
    }

    /// As [`Self::from_file`], the overrides applied only to the variants named in `only` (all
    /// when empty): the variants that will run. The others are still read and checked as the
    /// file gives them.
    pub fn from_file_for(
        path: &Path,
        overrides: &[String],
        only: &[String],
    ) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(path, "(file)", format!("cannot read: {e}")))?;
        let err = |field: String, reason: String| InputError::new(path, field, reason);
        let mut base: toml::Table = toml::from_str(&text).map_err(|e| {
            let field = e.span().map_or_else(
                || "(document)".into(),
                |s| {
                    format!(
                        "line {}",
                        text[..s.start.min(text.len())].matches('\n').count() + 1
                    )
                },
            );
            err(field, e.message().to_string())
        })?;
        let take_string = |base: &mut toml::Table, key: &str| -> Result<String, InputError> {
            match base.remove(key) {
                Some(toml::Value::String(s)) => Ok(s),
                Some(other) => Err(err(
                    key.into(),
                    format!("expected a string, got {}", other.type_str()),
                )),
                None => Err(err(key.into(), "missing".into())),
            }
        };
        let name = take_string(&mut base, "name")?;
        let description = take_string(&mut base, "description")?;
        let variants = match base.remove("variants") {
            None => vec![toml::Table::new()],
            Some(toml::Value::Array(items)) if !items.is_empty() => items
                .into_iter()
                .enumerate()
                .map(|(k, v)| match v {
                    toml::Value::Table(t) => Ok(t),
                    other => Err(err(
                        format!("variants[{k}]"),
                        format!("expected a table, got {}", other.type_str()),
                    )),
                })
                .collect::<Result<_, _>>()?,
            Some(_) => {
                return Err(err(
                    "variants".into(),
                    "expected a non-empty array of tables".into(),
                ));
            }
        };
        let mut runs = Vec::new();
        for (k, variant) in variants.into_iter().enumerate() {
            let mut table = base.clone();
            if !variant.contains_key("name") && k == 0 && !base.contains_key("name") {
                table.insert("name".into(), toml::Value::String(name.clone()));
            }
            // A variant that does not describe itself is what the scenario describes.
            if !variant.contains_key("description") {
                table.insert(
                    "description".into(),
                    toml::Value::String(description.clone()),
                );
            }
            merge(&mut table, variant);
            let picked = only.is_empty()
                || table
                    .get("name")
                    .and_then(|v| v.as_str())
                    .is_some_and(|n| only.iter().any(|o| o == n));
            for o in overrides.iter().filter(|_| picked) {
                apply_override(&mut table, o).map_err(|why| err(format!("--set {o}"), why))?;
            }
            let at = table
                .get("name")
                .and_then(|v| v.as_str())
                .map_or(format!("variants[{k}]"), |n| {
                    format!("variants[{k}] (`{n}`)")
                });
            let kind = crate::controllers::take_kind(&mut table)
                .map_err(|(field, why)| err(format!("{at}.{field}"), why))?;
            fill_kinematic_defaults(&mut table, kind);
            crate::controllers::check_fields(&table, kind)
                .map_err(|(field, why)| err(format!("{at}.{field}"), why))?;
            let mut run: RunSpec = serde_path_to_error::deserialize(toml::Value::Table(table))
                .map_err(|e| {
                    // The path of a field missing at the top is `.`: the variant itself.
                    let field = match e.path().to_string().as_str() {
                        "." => at.clone(),
                        p => format!("{at}.{p}"),
                    };
                    err(field, e.inner().message().to_string())
                })?;
            if let Some(kind) = kind {
                run.controller.kind = kind;
            }
            validate(&run).map_err(|(field, why)| err(format!("{at}.{field}"), why))?;
            if runs.iter().any(|r: &RunSpec| r.name == run.name) {
                return Err(err(
                    format!("{at}.name"),
                    "two variants with this name".into(),
                ));
            }
            let cell = run.cell_file(path);
            if !cell.is_file() {
                return Err(err(
                    format!("{at}.cell"),
                    format!(
                        "`{}`: no such cell file (relative to the scenario file)",
                        cell.display()
                    ),
                ));
            }
            runs.push(run);
        }
        Ok(Self {
            name,
            description,
            file: path.to_path_buf(),
            runs,
        })
    }
}

/// Deep merge: tables merge key by key, anything else is replaced; a table that names another
/// `kind` (another object type) replaces the old one whole, except that a `[controller]` of
/// another kind keeps the fields every law shares (estimates, sampling).
fn merge(into: &mut toml::Table, from: toml::Table) {
    for (k, v) in from {
        if k == "controller"
            && let (Some(toml::Value::Table(a)), toml::Value::Table(b)) = (into.get_mut(&k), &v)
        {
            let kind = |t: &toml::Table| t.get("kind").or_else(|| t.get("space")).cloned();
            if kind(b).is_some() && kind(a) != kind(b) {
                a.retain(|key, _| {
                    crate::controllers::is_shared(key) && key != "kind" && key != "space"
                });
            }
        }
        match (into.get_mut(&k), v) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b))
                if k == "controller"
                    || b.get("kind").is_none_or(|kind| a.get("kind") == Some(kind)) =>
            {
                merge(a, b)
            }
            (_, v) => {
                into.insert(k, v);
            }
        }
    }
}

/// Kinematic control has no planar phases: when `controller.kind = "kinematic"`, absent
/// `phases` read as none ([`validate`] refuses any other value). The planar laws still
/// require them.
fn fill_kinematic_defaults(table: &mut toml::Table, kind: Option<ControllerKind>) {
    let kinematic = kind == Some(ControllerKind::Kinematic);
    let whole = table.get("arms").and_then(|a| a.as_str()) == Some("whole");
    if kinematic || whole {
        table
            .entry("phases")
            .or_insert_with(|| toml::Value::Array(Vec::new()));
    }
}

fn apply_override(table: &mut toml::Table, text: &str) -> Result<(), String> {
    let (key, raw) = text.split_once('=').ok_or("expected key.path=value")?;
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").expect("parsed"),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    };
    let parts: Vec<&str> = key.trim().split('.').collect();
    let mut at = table;
    for p in &parts[..parts.len() - 1] {
        at = at
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("`{p}` is not a table"))?;
    }
    at.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

fn positive(field: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((field.into(), format!("must be finite and > 0, got {v}")))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((field.into(), format!("must be finite and ≥ 0, got {v}")))
    }
}

/// Most physics steps per 2 ms control period (`plant.dt` ≥ 10 µs).
pub const MAX_STEPS_PER_PERIOD: f64 = 200.0;
/// Most solver substeps per physics step (Rapier).
pub const MAX_SUBSTEPS: usize = 100;

fn validate(run: &RunSpec) -> Result<(), (String, String)> {
    positive("duration", run.duration)?;
    positive("speed", run.speed)?;
    if run.speed != 1.0 && run.controller.kind == ControllerKind::Kinematic {
        return Err((
            "speed".into(),
            "scales the planar phases; a kinematic run's task is the `[spatial]` one".into(),
        ));
    }
    positive("steady_state_window", run.steady_state_window)?;
    if run.steady_state_window > run.duration {
        return Err((
            "steady_state_window".into(),
            format!(
                "{} s is longer than the run ({} s)",
                run.steady_state_window, run.duration
            ),
        ));
    }
    positive("plant.dt", run.plant.dt)?;
    // At most MAX_STEPS_PER_PERIOD physics steps per control period: a smaller step is no
    // longer a simulation one waits for (found by tests/fuzz.rs: 1e-300 s "divides" 2 ms).
    let per_period = ports::CONTROL_PERIOD / run.plant.dt;
    if !(1.0..=MAX_STEPS_PER_PERIOD).contains(&per_period.round())
        || (per_period - per_period.round()).abs() > 1e-9
    {
        return Err((
            "plant.dt".into(),
            format!(
                "{} s must divide the 2 ms control period into 1 to {MAX_STEPS_PER_PERIOD} steps",
                run.plant.dt
            ),
        ));
    }
    if !(1..=MAX_SUBSTEPS).contains(&run.plant.substeps) {
        return Err((
            "plant.substeps".into(),
            format!("must be 1 to {MAX_SUBSTEPS}, got {}", run.plant.substeps),
        ));
    }
    let r = &run.plant.runaway;
    positive("plant.runaway.hard_stop_margin", r.hard_stop_margin)?;
    for (field, v) in [
        ("hard_stop_time", r.hard_stop_time),
        ("internal_force", r.internal_force),
        ("energy_growth", r.energy_growth),
        ("saturation_time", r.saturation_time),
    ] {
        if v.is_nan() || v <= 0.0 {
            return Err((
                format!("plant.runaway.{field}"),
                format!("must be > 0 (inf switches the check off), got {v}"),
            ));
        }
    }
    positive("plant.runaway.energy_window", r.energy_window)?;
    let c = &run.controller;
    for (field, value) in [
        ("bandwidth", c.bandwidth),
        ("damping_ratio", c.damping_ratio),
    ] {
        if let Some(v) = value {
            positive(&format!("controller.{field}"), v)?;
        }
    }
    if let Some(v) = c.object_inertia_estimate
        && !(v.is_finite() && v >= 0.0)
    {
        return Err((
            "controller.object_inertia_estimate".into(),
            format!("must be finite and ≥ 0 kg·m², got {v}"),
        ));
    }
    // A load-distribution baseline neither filters nor loops (checked with the whole arms).
    if c.kind.filters() && c.distribution.is_none() {
        for (field, given) in [
            ("alpha", c.alpha.is_some()),
            ("force_loop", c.force_loop.is_some()),
        ] {
            if !given {
                return Err((
                    format!("controller.{field}"),
                    format!("missing: the `{}` law needs it", c.kind.name()),
                ));
            }
        }
    }
    if let Some(alpha) = c.alpha
        && !(0.0..=1.0).contains(&alpha)
    {
        return Err((
            "controller.alpha".into(),
            format!("{alpha} is outside [0, 1]"),
        ));
    }
    if !(run.plant.servo_bandwidth.is_finite() && run.plant.servo_bandwidth > 0.0) {
        return Err((
            "plant.servo_bandwidth".into(),
            format!("must be finite and > 0, got {}", run.plant.servo_bandwidth),
        ));
    }
    // Position references are held by the 1 kHz axis loops: their period must be whole steps.
    if c.kind.answers_positions() {
        let per_half = 0.5 * ports::CONTROL_PERIOD / run.plant.dt;
        if (per_half - per_half.round()).abs() > 1e-9 || per_half.round() < 1.0 {
            return Err((
                "plant.dt".into(),
                format!(
                    "{} s does not divide the 1 ms period of the axis loops",
                    run.plant.dt
                ),
            ));
        }
    }
    for (field, gains) in [("controller.kp", &c.kp), ("controller.kd", &c.kd)] {
        if let Some(JointGains::PerArm(_)) = gains
            && matches!(
                c.kind,
                ControllerKind::MasterSlave | ControllerKind::LeaderFollower
            )
        {
            return Err((
                field.into(),
                format!(
                    "the `{}` law has one arm's gains (arm 2's): give one list of three, not one per arm",
                    c.kind.name()
                ),
            ));
        }
    }
    let joint = |g: &Option<JointGains>| g.as_ref().map(JointGains::values);
    for (field, gains) in [
        ("controller.kp", joint(&c.kp)),
        ("controller.kd", joint(&c.kd)),
        ("controller.kp_absolute", c.kp_absolute.map(Vec::from)),
        ("controller.kp_relative", c.kp_relative.map(Vec::from)),
    ] {
        if let Some(g) = gains
            && let Some(v) = g.iter().find(|v| !(v.is_finite() && **v > 0.0))
        {
            return Err((
                field.into(),
                format!("gains must be finite and > 0 (positive definite), got {v}"),
            ));
        }
    }
    if let Some(factors) = &c.arm_mass_estimate
        && factors.iter().any(|v| !(v.is_finite() && *v > 0.0))
    {
        return Err((
            "controller.arm_mass_estimate".into(),
            format!("factors must be finite and > 0, got {factors:?}"),
        ));
    }
    if let Some(m) = c.object_mass_estimate {
        non_negative("controller.object_mass_estimate", m)?;
    }
    if c.delay > MAX_DELAY {
        return Err((
            "controller.delay".into(),
            format!("{} periods: at most {MAX_DELAY}", c.delay),
        ));
    }
    if let Some(q) = run.sensor.resolver_quantum
        && !(q.is_finite() && q > 0.0)
    {
        return Err((
            "sensor.resolver_quantum".into(),
            format!("must be finite and > 0, got {q}"),
        ));
    }
    if let Some(k_f) = c.k_f {
        non_negative("controller.k_f", k_f)?;
    }
    if let Some(h) = c.h_int_d
        && h.iter().any(|v| !v.is_finite())
    {
        return Err((
            "controller.h_int_d".into(),
            "every entry must be finite".into(),
        ));
    }
    match &run.object {
        ObjectSpec::None => {}
        ObjectSpec::Contact {
            shape,
            mass,
            density,
            friction,
            pad,
            table,
            law,
        } => {
            if run.arms != ArmsSpec::Whole {
                return Err((
                    "object.kind".into(),
                    "a contact grasp runs on the whole arms (`arms = \"whole\"`)".into(),
                ));
            }
            match *shape {
                ContactShapeSpec::Box { width, height } => {
                    positive("object.shape.width", width)?;
                    positive("object.shape.height", height)?;
                }
                ContactShapeSpec::Cylinder { diameter } => {
                    positive("object.shape.diameter", diameter)?
                }
            }
            match (mass, density) {
                (Some(m), None) => positive("object.mass", *m)?,
                (None, Some(d)) => positive("object.density", *d)?,
                _ => {
                    return Err((
                        "object.mass".into(),
                        "give the contact object's mass or its density, one of the two".into(),
                    ));
                }
            }
            non_negative("object.friction", *friction)?;
            positive("object.pad.width", pad.width)?;
            positive("object.pad.height", pad.height)?;
            positive("object.pad.thickness", pad.thickness)?;
            if let Some(t) = table {
                non_negative("object.table.friction", t.friction)?;
            }
            for (field, v) in [
                ("object.law.normal_stiffness", law.normal_stiffness),
                ("object.law.normal_damping", law.normal_damping),
                ("object.law.tangential_stiffness", law.tangential_stiffness),
                ("object.law.tangential_damping", law.tangential_damping),
            ] {
                non_negative(field, v)?;
            }
            if law.substeps == 0 {
                return Err(("object.law.substeps".into(), "must be ≥ 1".into()));
            }
        }
        ObjectSpec::Rigid { mass, inertia } => {
            non_negative("object.mass", *mass)?;
            if inertia.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err((
                    "object.inertia".into(),
                    "principal moments must be finite and ≥ 0".into(),
                ));
            }
        }
        ObjectSpec::Compliant { stiffness, damping } => {
            if let Some(v) = stiffness.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err((
                    "object.stiffness".into(),
                    format!("every entry must be finite and > 0, got {v}"),
                ));
            }
            if let Some(v) = damping.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err((
                    "object.damping".into(),
                    format!("every entry must be finite and ≥ 0, got {v}"),
                ));
            }
        }
        ObjectSpec::Beam {
            preset,
            pieces,
            segments,
            damping_ratio,
            theta,
            ..
        } => {
            if preset.is_some() && pieces.is_some() {
                return Err((
                    "object.pieces".into(),
                    "give a preset or pieces, not both".into(),
                ));
            }
            // The beam's set-up is dense in its 6N coordinates (the first held mode for the
            // damping, the sag and the condensation): N = 200 takes ≈ 10 s, and it grows as N³.
            if !(1..=MAX_SEGMENTS).contains(segments) {
                return Err((
                    "object.segments".into(),
                    format!(
                        "must be between 1 and {MAX_SEGMENTS} (the set-up is dense in 6N), got {segments}"
                    ),
                ));
            }
            if !(damping_ratio.is_finite() && *damping_ratio >= 0.0) {
                return Err((
                    "object.damping_ratio".into(),
                    format!("must be finite and ≥ 0, got {damping_ratio}"),
                ));
            }
            if !(0.5..=1.0).contains(theta) {
                return Err((
                    "object.theta".into(),
                    format!("must be in [0.5, 1] (the implicit step's stable range), got {theta}"),
                ));
            }
            // Sizes and lengths: built over a nominal grasp distance of the pieces' own total
            // (the cell's distance is checked when the plant is built).
            if let (Some(p), Some(design)) = (pieces, run.object.beam_design()) {
                let given: f64 = p.iter().filter_map(|p| p.length).sum();
                let length = if p.iter().any(|p| p.length.is_none()) {
                    given + 1.0
                } else {
                    given
                };
                if let Err(e) = beam::Beam::new(&design.spec(length), length) {
                    return Err(("object.pieces".into(), e.to_string()));
                }
            }
        }
    }
    for (k, p) in run.phases.iter().enumerate() {
        positive(&format!("phases[{k}].duration"), p.duration)?;
        if let ProfileSpec::Chirp { f0, f1 } = p.profile {
            positive(&format!("phases[{k}].profile.f0"), f0)?;
            positive(&format!("phases[{k}].profile.f1"), f1)?;
        }
        if let ProfileSpec::Periodic { period, ramp } = p.profile {
            positive(&format!("phases[{k}].profile.period"), period)?;
            if !(ramp.is_finite() && ramp >= 0.0 && 2.0 * ramp <= p.duration) {
                return Err((
                    format!("phases[{k}].profile.ramp"),
                    format!(
                        "must be in [0, duration/2] = [0, {}] s (up and down), got {ramp}",
                        0.5 * p.duration
                    ),
                ));
            }
        }
        if let Some(t0) = p.start
            && !(t0.is_finite() && t0 >= 0.0)
        {
            return Err((
                format!("phases[{k}].start"),
                format!("must be a time ≥ 0 s, got {t0}"),
            ));
        }
        let all = p.p_a.iter().chain(&p.p_r).chain([&p.theta_a, &p.theta_r]);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err((format!("phases[{k}]"), "non-finite displacement".into()));
        }
    }
    if run.sensor.range.iter().any(|v| v.is_nan() || *v <= 0.0) {
        return Err((
            "sensor.range".into(),
            format!(
                "force and moment ranges must be > 0, got {:?}",
                run.sensor.range
            ),
        ));
    }
    validate_kinematic(run)?;
    if run
        .sensor
        .noise
        .iter()
        .any(|v| !(v.is_finite() && *v >= 0.0))
    {
        return Err((
            "sensor.noise".into(),
            "standard deviations must be finite and ≥ 0".into(),
        ));
    }
    Ok(())
}

fn finite3(field: &str, v: &[f64; 3]) -> Result<(), (String, String)> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err((field.into(), "every entry must be finite".into()))
    }
}

/// The spatial phases (kinematic control and spatial regulation read them alike).
fn validate_spatial_phases(phases: &[SpatialPhaseSpec]) -> Result<(), (String, String)> {
    if phases.is_empty() {
        return Err(("spatial.phases".into(), "at least one phase".into()));
    }
    for (k, p) in phases.iter().enumerate() {
        let at = format!("spatial.phases[{k}]");
        positive(&format!("{at}.duration"), p.duration)?;
        finite3(&format!("{at}.p_a"), &p.p_a)?;
        finite3(&format!("{at}.rot_a"), &p.rot_a)?;
        finite3(&format!("{at}.p_r"), &p.p_r)?;
        finite3(&format!("{at}.rot_r"), &p.rot_r)?;
    }
    Ok(())
}

/// Spatial regulation (`arms = "whole"`): a joint or operational law, the `[spatial]` phases
/// from the cell's start, a compliant or rigid object.
fn validate_whole_arms(run: &RunSpec) -> Result<(), (String, String)> {
    if !matches!(
        run.controller.kind,
        ControllerKind::Joint | ControllerKind::Operational
    ) {
        return Err((
            "arms".into(),
            format!(
                "the whole arms run the regulators of dimension 6 (`controller.kind = \"joint\"` or `\"operational\"`), not `{}`",
                run.controller.kind
            ),
        ));
    }
    let Some(task) = &run.spatial else {
        return Err((
            "spatial".into(),
            "missing: `arms = \"whole\"` needs a [spatial] task (its phases)".into(),
        ));
    };
    if task.start.is_some() {
        return Err((
            "spatial.start".into(),
            "spatial regulation starts from the cell's start: leave `start` out".into(),
        ));
    }
    if !run.phases.is_empty() {
        return Err((
            "phases".into(),
            "planar phases do not apply to the whole arms: use [[spatial.phases]]".into(),
        ));
    }
    if run.speed != 1.0 {
        return Err((
            "speed".into(),
            "scales the planar phases; a spatial run's task is the `[spatial]` one".into(),
        ));
    }
    if let Some(k) = task.phases.iter().position(|p| p.secondary_task) {
        return Err((
            format!("spatial.phases[{k}].secondary_task"),
            "a redundancy task of kinematic control; the whole arms have six joints each".into(),
        ));
    }
    if !matches!(
        run.object,
        ObjectSpec::Compliant { .. } | ObjectSpec::Rigid { .. } | ObjectSpec::Contact { .. }
    ) {
        return Err((
            "object.kind".into(),
            format!(
                "the spatial runs hold a compliant, a rigid or a contact object (their predictor's), not `{}`",
                run.object.kind()
            ),
        ));
    }
    if let Some(k) = run.controller.k_f_torsion {
        non_negative("controller.k_f_torsion", k)?;
    }
    if let Some(crate::controllers::SetPoint::FrictionCones { margin, .. }) =
        run.controller.set_point
    {
        if !matches!(run.object, ObjectSpec::Contact { .. }) {
            return Err((
                "controller.set_point".into(),
                format!(
                    "a friction-cone set point is a contact grasp's; the object is `{}`",
                    run.object.kind()
                ),
            ));
        }
        if run.controller.force_loop != Some(true) {
            return Err((
                "controller.set_point".into(),
                "the set point is the internal-force loop's: set `force_loop = true`".into(),
            ));
        }
        if !(0.0..1.0).contains(&margin) {
            return Err((
                "controller.set_point.margin".into(),
                format!("must be in [0, 1) (the fraction of μ kept in reserve), got {margin}"),
            ));
        }
    }
    if run.controller.distribution.is_some() {
        for (field, given) in [
            ("alpha", run.controller.alpha.is_some()),
            ("force_loop", run.controller.force_loop.is_some()),
        ] {
            if given {
                return Err((
                    format!("controller.{field}"),
                    "a load-distribution baseline has no filtering and no loop".into(),
                ));
            }
        }
    }
    validate_spatial_phases(&task.phases)
}

fn validate_kinematic(run: &RunSpec) -> Result<(), (String, String)> {
    let kind = RunKind::of(run);
    if kind == RunKind::SpatialRegulation {
        return validate_whole_arms(run);
    }
    if run.controller.k_f_torsion.is_some() {
        return Err((
            "controller.k_f_torsion".into(),
            "the planar laws have no torsion component: only with `arms = \"whole\"`".into(),
        ));
    }
    if run.controller.distribution.is_some() {
        return Err((
            "controller.distribution".into(),
            "a load-distribution baseline of the whole arms: only with `arms = \"whole\"`".into(),
        ));
    }
    let kin = match (kind, &run.spatial) {
        (RunKind::Kinematic, Some(k)) => k,
        (RunKind::Kinematic, None) => {
            return Err((
                "spatial".into(),
                "missing: `controller.kind = \"kinematic\"` needs a [spatial] task".into(),
            ));
        }
        (_, Some(_)) => {
            return Err((
                "spatial".into(),
                "only for `controller.kind = \"kinematic\"` (the planar laws take `phases`)".into(),
            ));
        }
        (_, None) => return Ok(()),
    };
    let c = &run.controller;
    if run.controller.velocity != VelocitySource::Exact || run.controller.delay != 0 {
        return Err((
            "controller".into(),
            "velocity and delay model the torque-controlled loop; kinematic control sends position references to 1 kHz axis loops".into(),
        ));
    }
    if !run.phases.is_empty() {
        return Err((
            "phases".into(),
            "planar phases do not apply to kinematic control: use [[spatial.phases]]".into(),
        ));
    }
    if !matches!(run.object, ObjectSpec::None) {
        return Err((
            "object.kind".into(),
            "kinematic control runs without an object (`kind = \"none\"`)".into(),
        ));
    }
    for (field, v) in [
        ("k", c.k),
        ("epsilon", c.epsilon),
        ("lambda_max", c.lambda_max),
    ] {
        if let Some(v) = v {
            positive(&format!("controller.{field}"), v)?;
        }
    }
    let k_c = c.k_c.unwrap_or(0.0);
    non_negative("controller.k_c", k_c)?;
    if k_c == 0.0 && kin.phases.iter().any(|p| p.secondary_task) {
        return Err((
            "controller.k_c".into(),
            "a phase has `secondary_task = true`: k_c must be > 0".into(),
        ));
    }
    let Some(s) = &kin.start else {
        return Err((
            "spatial.start".into(),
            "missing: kinematic control starts from its own joint positions".into(),
        ));
    };
    for (k, q) in s.q.iter().enumerate() {
        if q.iter().any(|v| !v.is_finite()) {
            return Err((
                format!("spatial.start.q[{k}]"),
                "every entry must be finite".into(),
            ));
        }
    }
    if let Some(p) = &s.pose {
        finite3("spatial.start.pose.p_a", &p.p_a)?;
        finite3("spatial.start.pose.rot_a", &p.rot_a)?;
        finite3("spatial.start.pose.p_r", &p.p_r)?;
        finite3("spatial.start.pose.rot_r", &p.rot_r)?;
    }
    validate_spatial_phases(&kin.phases)
}
