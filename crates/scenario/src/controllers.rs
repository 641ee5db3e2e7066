//! The controller of a run, resolved once. The `[controller]` table names its law with `kind`
//! and gives that law's own fields ([`check_fields`] refuses the others); [`ResolvedController`]
//! works out every default once, and is what builds the law, what `summary.json` and the log's
//! `/parameters` print and what the table shows — so they cannot disagree.
//!
//! Adding a planar law: its type in `control` (a [`control::PlanarScheme`], in its own file,
//! declared in `control/src/lib.rs`), and here its [`ControllerKind`], its fields, its resolved
//! form and its build.

use control::grasp::BlockPair;
use control::kinetostatic_filtering::same_for_both;
use control::task_space_filtering::Damping;
use control::{
    ControlError, Feedback, InternalForceLoop, KinetostaticFiltering, LeaderFollower, MasterSlave,
    PlanarLaw, PlanarScheme, TaskSpaceFiltering, ThesisGains, TrackingSpace, TrajectoryTracking,
    two_arms,
};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::sampling::VelocitySource;

/// Which law: the `kind` of the `[controller]` table (`space` is read as a synonym). Each kind
/// takes its own fields ([`crate::controllers`] says which and resolves them).
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Joint-space regulation with kinetostatic filtering (4.5)/(4.26).
    Joint,
    /// Operational-space regulation with kinetostatic filtering (5.20)/(5.46).
    Operational,
    /// Closed-loop inverse kinematics (3.1)/(3.8) of the spatial cell (13 DOF), joint references
    /// tracked by the axis position loops; its task is the `[spatial]` one
    /// ([`crate::spec::SpatialTaskSpec`]).
    Kinematic,
    /// Master/slave (§1): arm 1 position-controlled, arm 2 force-controlled
    /// ([`control::MasterSlave`]).
    MasterSlave,
    /// Leader/follower (§1): arm 1 position-controlled, arm 2 tracking arm 1 through the grasp
    /// ([`control::LeaderFollower`]).
    LeaderFollower,
    /// Model-based trajectory tracking in joint space with kinetostatic filtering
    /// ([`control::TrajectoryTracking`]).
    JointTracking,
    /// Model-based trajectory tracking in operational space with kinetostatic filtering.
    OperationalTracking,
}

impl ControllerKind {
    /// The laws with kinetostatic filtering (their `alpha` and `force_loop` are required): every
    /// arm torque-controlled, so the sampled loop's linearisation holds their whole state.
    pub fn filters(self) -> bool {
        matches!(
            self,
            ControllerKind::Joint
                | ControllerKind::Operational
                | ControllerKind::JointTracking
                | ControllerKind::OperationalTracking
        )
    }

    /// The laws that answer (some) arms with position references, held by the plant's 1 kHz
    /// axis loops: the plant step must divide the loops' period.
    pub fn answers_positions(self) -> bool {
        matches!(
            self,
            ControllerKind::Kinematic
                | ControllerKind::MasterSlave
                | ControllerKind::LeaderFollower
        )
    }

    /// The kind's name in scenario files and summaries.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Joint => "joint",
            ControllerKind::Operational => "operational",
            ControllerKind::Kinematic => "kinematic",
            ControllerKind::MasterSlave => "master_slave",
            ControllerKind::LeaderFollower => "leader_follower",
            ControllerKind::JointTracking => "joint_tracking",
            ControllerKind::OperationalTracking => "operational_tracking",
        }
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// Diagonal gains of the three free joints of the planar experiments (the thesis' joints 2, 3,
/// 5), written `[g1, g2, g3]` (`Same`: every arm's) or `[[…], […]]` (`PerArm`: one list per arm
/// in the cell's order, for a cell of different arms; [`crate::Variant::compile`] checks there
/// is one per arm); printed as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "expected three gains [g1, g2, g3] for every arm, or one such list per arm [[g1, g2, g3], [g1, g2, g3]]"
)]
pub enum JointGains {
    Same([f64; 3]),
    PerArm(Vec<[f64; 3]>),
}

impl JointGains {
    /// Arm `k`'s gains (cell order).
    pub fn arm(&self, k: usize) -> [f64; 3] {
        match self {
            Self::Same(g) => *g,
            Self::PerArm(g) => g[k],
        }
    }

    /// Each arm's gains for a cell of `arms` arms.
    pub fn per_arm(&self, arms: usize) -> Vec<[f64; 3]> {
        (0..arms).map(|k| self.arm(k)).collect()
    }

    /// How many lists are written, when one per arm.
    pub fn lists(&self) -> Option<usize> {
        match self {
            Self::Same(_) => None,
            Self::PerArm(g) => Some(g.len()),
        }
    }

    /// Every gain written.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Self::Same(g) => g.to_vec(),
            Self::PerArm(g) => g.iter().flatten().copied().collect(),
        }
    }

    /// The diagonal matrices of the two arms of a two-arm law.
    fn matrices(&self) -> Result<BlockPair<3, 3>, ControlError> {
        match self {
            Self::Same(g) => Ok(same_for_both(matrix(*g))),
            Self::PerArm(g) => {
                let [a, b] = two_arms(g)?;
                Ok([matrix(*a), matrix(*b)])
            }
        }
    }
}

/// The `[controller]` table as written; which fields a kind takes is checked on the table
/// ([`check_fields`]) and the values are resolved once
/// ([`ResolvedController`]).
/// A load-distribution baseline of the whole arms (`controller.distribution`).
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DistributionKind {
    NonSqueezing,
    TorqueLimited,
}

impl From<DistributionKind> for control::Distribution {
    fn from(d: DistributionKind) -> Self {
        match d {
            DistributionKind::NonSqueezing => Self::NonSqueezing,
            DistributionKind::TorqueLimited => Self::TorqueLimited,
        }
    }
}

#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Decoded by [`take_kind`] (the strict reading sees the table without it).
    #[serde(skip_deserializing, default = "kind_taken_before")]
    pub kind: ControllerKind,
    /// Kinetostatic filtering weight, eq. (4.5)/(5.20), in [0, 1] (joint, operational).
    #[serde(default)]
    pub alpha: Option<f64>,
    /// Internal-force loop (4.26)/(5.46) (joint, operational).
    #[serde(default)]
    pub force_loop: Option<bool>,
    /// The internal-force loop's set point `h_int,d` of a contact grasp (joint, operational
    /// with the loop on the whole arms): from the friction cones ([`SetPoint`]); none, the
    /// loop drives the internal wrench to zero, when omitted (and then not written: the logs'
    /// and summaries' copies of the spec stay as they were).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set_point: Option<SetPoint>,
    /// Gain of the internal-force loop (diagonal, planar), `K_f = k_f I3`: 3.5, the thesis',
    /// when omitted; master/slave: the slave's force feedback, 0.5 when omitted.
    #[serde(default)]
    pub k_f: Option<f64>,
    /// The whole arms' loop (`arms = "whole"`): `K_f`'s gain on the torsion about the object's
    /// axis (the line from EE 1 to EE 2 at the start), `min(k_f, 2)` when omitted
    /// ([`SPATIAL_TORSION_KF`]); `k_f` on the five other components.
    #[serde(default)]
    pub k_f_torsion: Option<f64>,
    /// The whole arms' operational law replaced by a load-distribution baseline
    /// ([`control::load_distribution`]): the absolute gains `kp_absolute` make the object's
    /// wrench, shared by `"non-squeezing"` (Walker's `W†`) or `"torque-limited"` (the QP);
    /// no filtering, no loop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distribution: Option<DistributionKind>,
    /// Joint-space `K_p` of the three free joints (both arms, or one list per arm; leader/follower:
    /// the follower's), N·m/rad; the thesis' when omitted.
    #[serde(default)]
    pub kp: Option<JointGains>,
    /// Joint damping `K_d` of the three free joints (both spaces; both arms, or one list per arm;
    /// the slave's, the follower's), N·m·s/rad; the thesis' when omitted.
    #[serde(default)]
    pub kd: Option<JointGains>,
    /// Operational-space `K_p` of the absolute variables `[x, y, ϑ]`, N/m and N·m/rad.
    #[serde(default)]
    pub kp_absolute: Option<[f64; 3]>,
    /// Operational-space `K_p` of the relative variables `[x, y, ϑ]`.
    #[serde(default)]
    pub kp_relative: Option<[f64; 3]>,
    /// CLIK gain `K = k I₁₂` of (3.1)/(3.8), 1/s (kinematic; the thesis' 500 when omitted).
    #[serde(default)]
    pub k: Option<f64>,
    /// `k_c` of (3.9), for the phases with `secondary_task = true` (kinematic; 0 when omitted).
    #[serde(default)]
    pub k_c: Option<f64>,
    /// Damped least squares (3.10)–(3.11); `false` is the plain pseudo-inverse (kinematic;
    /// damped when omitted).
    #[serde(default)]
    pub damped: Option<bool>,
    /// Width ε of the singular region of (3.11) (kinematic; the thesis' 0.1 when omitted).
    #[serde(default)]
    pub epsilon: Option<f64>,
    /// Largest damping λ_M of (3.11) (kinematic; the thesis' 0.1 when omitted).
    #[serde(default)]
    pub lambda_max: Option<f64>,
    /// Master/slave: the desired internal wrench `[f_x, f_y, μ_z]` (planar, compression
    /// negative), zero when omitted.
    #[serde(default)]
    pub h_int_d: Option<[f64; 3]>,
    /// The controller's estimate of each arm's link masses and inertias, as a factor of the
    /// true ones, one per arm of the cell: 1 is perfect arm-gravity compensation, anything else
    /// is (4.24). Every factor 1 when omitted.
    #[serde(default)]
    pub arm_mass_estimate: Option<Vec<f64>>,
    /// The controller's estimate of the object mass, kg (4.17); the true mass when omitted.
    #[serde(default)]
    pub object_mass_estimate: Option<f64>,
    /// The tracking laws' estimate of the object's moment of inertia about `C` and the plane's
    /// normal, kg·m²; the true one when omitted.
    #[serde(default)]
    pub object_inertia_estimate: Option<f64>,
    /// Tracking laws: `"inertia"` (the default: computed torque, gains from `bandwidth` and
    /// `damping_ratio`) or `"stiffness"` (the thesis' PD gains `kp`, `kd`, …).
    #[serde(default)]
    pub feedback: Option<FeedbackKind>,
    /// Tracking laws with inertia feedback: the error dynamics' natural frequency ω, rad/s
    /// (`K_p = ω² I`, 40 when omitted).
    #[serde(default)]
    pub bandwidth: Option<f64>,
    /// Tracking laws with inertia feedback: ζ (`K_d = 2ζω I`, 1 when omitted).
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// Tracking laws: the model terms `M̂ q̈_d + Ĉ q̇ + F̂(q̇_d)` and the object's `M̂_o a`
    /// (on when omitted; off with stiffness feedback and a set point is the thesis' regulator).
    #[serde(default)]
    pub feedforward: Option<bool>,
    /// Where the law's joint velocities come from: `exact` (the default) or `difference`,
    /// backward differences of the resolver positions over the 2 ms period ([`crate::sampling`]).
    #[serde(default)]
    pub velocity: VelocitySource,
    /// Control periods between a measurement and the torques computed from it taking effect
    /// (0, the default: at once; at most [`crate::spec::MAX_DELAY`]).
    #[serde(default)]
    pub delay: usize,
}

/// An internal-force set point from the friction cones of a contact grasp (issue 29,
/// [`control::friction_grasp`]): `{ kind = "friction_cones", margin = 0.2 }` keeps each pad's
/// friction use at `1 − margin` under the object's weight (`load = "static"`, the default) or
/// under its weight and the task's largest acceleration (`load = "motion"`).
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SetPoint {
    FrictionCones {
        margin: f64,
        #[serde(default)]
        load: SetPointLoad,
    },
}

/// The load a friction-cone set point is sized for.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SetPointLoad {
    #[default]
    Static,
    Motion,
}

/// How a tracking law's feedback becomes torques ([`control::Feedback`]).
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FeedbackKind {
    Inertia,
    Stiffness,
}

/// The tracking laws' default natural frequency of the error dynamics, rad/s: at the 2 ms
/// period `ωT = 0.08`, well inside the sampled loop's stable range, and the errors of a
/// 0.1 m circle in 1 s stay below 1e-4 m (docs/guide/thesis/tracking.md).
pub const TRACKING_BANDWIDTH: f64 = 40.0;

/// Fields every kind takes.
const SHARED: [&str; 7] = [
    "kind",
    "space",
    "arm_mass_estimate",
    "object_mass_estimate",
    "object_inertia_estimate",
    "velocity",
    "delay",
];

/// The gains of stiffness feedback, refused with inertia feedback (and the reverse).
const STIFFNESS_GAINS: [&str; 4] = ["kp", "kd", "kp_absolute", "kp_relative"];
const INERTIA_GAINS: &[&str] = &["bandwidth", "damping_ratio"];

/// The fields of `[controller]` a kind takes beyond [`SHARED`].
pub fn fields(kind: ControllerKind) -> &'static [&'static str] {
    match kind {
        ControllerKind::Joint => &[
            "alpha",
            "force_loop",
            "set_point",
            "k_f",
            "k_f_torsion",
            "kp",
            "kd",
        ],
        ControllerKind::Operational => &[
            "alpha",
            "force_loop",
            "set_point",
            "k_f",
            "k_f_torsion",
            "kp_absolute",
            "kp_relative",
            "kd",
            "distribution",
        ],
        ControllerKind::Kinematic => &["k", "k_c", "damped", "epsilon", "lambda_max"],
        ControllerKind::MasterSlave => &["k_f", "kd", "h_int_d"],
        ControllerKind::LeaderFollower => &["kp", "kd"],
        ControllerKind::JointTracking => &[
            "alpha",
            "force_loop",
            "k_f",
            "feedback",
            "feedforward",
            "bandwidth",
            "damping_ratio",
            "kp",
            "kd",
        ],
        ControllerKind::OperationalTracking => &[
            "alpha",
            "force_loop",
            "k_f",
            "feedback",
            "feedforward",
            "bandwidth",
            "damping_ratio",
            "kp_absolute",
            "kp_relative",
            "kd",
        ],
    }
}

/// Whether `key` of `[controller]` is one every kind shares (kept when a variant changes kind).
pub fn is_shared(key: &str) -> bool {
    SHARED.contains(&key)
}

/// The placeholder of [`ControllerSpec::kind`] while the strict reading runs: `take_kind`'s
/// kind replaces it before anything reads the spec.
fn kind_taken_before() -> ControllerKind {
    ControllerKind::Joint
}

/// The law a variant's merged table names (`controller.kind`, or its old name `space`), taken
/// out of the table: the one place a controller kind is decoded, before the strict reading, for
/// the fields each law takes ([`check_fields`]), the task a kinematic run needs and the
/// [`ControllerSpec`] the strict reading completes. `Ok(None)` without a `[controller]` table
/// (the strict reading names it); `(field, reason)` for a missing or unknown kind, in serde's
/// words as the strict reading gave them.
pub fn take_kind(table: &mut toml::Table) -> Result<Option<ControllerKind>, (String, String)> {
    let Some(toml::Value::Table(c)) = table.get_mut("controller") else {
        return Ok(None);
    };
    if c.contains_key("kind") && c.contains_key("space") {
        return Err((
            "controller.space".into(),
            "`space` is the old name of `kind`: give one of them".into(),
        ));
    }
    let (key, value) = match (c.remove("kind"), c.remove("space")) {
        (Some(v), _) => ("kind", v),
        (None, Some(v)) => ("space", v),
        (None, None) => return Err(("controller".into(), "missing field `kind`".into())),
    };
    ControllerKind::deserialize(value)
        .map(Some)
        .map_err(|e| (format!("controller.{key}"), e.message().to_string()))
}

/// Refuses a field of `[controller]` that its kind (`kind`, [`table_kind`]) does not take:
/// `(field, reason)`.
pub fn check_fields(
    table: &toml::Table,
    kind: Option<ControllerKind>,
) -> Result<(), (String, String)> {
    let (Some(toml::Value::Table(c)), Some(kind)) = (table.get("controller"), kind) else {
        return Ok(());
    };
    if matches!(
        kind,
        ControllerKind::JointTracking | ControllerKind::OperationalTracking
    ) {
        let stiffness = c.get("feedback").and_then(|v| v.as_str()) == Some("stiffness");
        let (refused, other) = if stiffness {
            (INERTIA_GAINS, "inertia")
        } else {
            (&STIFFNESS_GAINS[..], "stiffness")
        };
        if let Some(key) = c.keys().find(|k| refused.contains(&k.as_str())) {
            return Err((
                format!("controller.{key}"),
                format!("a gain of `feedback = \"{other}\"`, not of this law's feedback"),
            ));
        }
    }
    let own = fields(kind);
    for key in c.keys() {
        if !is_shared(key) && !own.contains(&key.as_str()) && is_known(key) {
            return Err((
                format!("controller.{key}"),
                format!(
                    "not a field of the `{}` law (it takes {})",
                    kind.name(),
                    if own.is_empty() {
                        "none beyond the estimates and the sampling".to_string()
                    } else {
                        own.join(", ")
                    }
                ),
            ));
        }
    }
    Ok(())
}

/// A field some kind takes (unknown ones are left to the strict reading, which names them).
fn is_known(key: &str) -> bool {
    [
        ControllerKind::Joint,
        ControllerKind::Operational,
        ControllerKind::Kinematic,
        ControllerKind::MasterSlave,
        ControllerKind::LeaderFollower,
        ControllerKind::JointTracking,
        ControllerKind::OperationalTracking,
    ]
    .into_iter()
    .any(|k| fields(k).contains(&key))
}

/// What a controller's resolution needs from the rest of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerContext {
    /// `plant.servo_bandwidth`, rad/s.
    pub servo_bandwidth: f64,
    /// `sensor.resolver_quantum`.
    pub resolver_quantum: Option<f64>,
    /// `arms = "whole"`: the laws of dimension 6 (their loop has a torsion gain).
    pub whole_arms: bool,
    /// The number of arms of the cell.
    pub arms: usize,
}

/// The controller's estimates of the dynamics, (4.17) and (4.24).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimates {
    /// Factor on each arm's link masses and inertias, one per arm.
    pub arm_mass: Vec<f64>,
    /// Object mass, kg; `null`: the true mass.
    pub object_mass: Option<f64>,
    /// Object moment of inertia about the plane's normal, kg·m² (tracking laws); `null`: the
    /// true one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object_inertia: Option<f64>,
}

/// The sampling between plant and law ([`crate::sampling`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SamplingParams {
    pub velocity: VelocitySource,
    pub delay_periods: usize,
    pub resolver_quantum: Option<f64>,
}

/// The controller of a run with every default worked out (SI units; planar gains are the
/// diagonals for the three free joints, as [`JointGains`], or of `[x, y, ϑ]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ResolvedController {
    /// (4.5)/(4.26). `k_f` is 0 without the loop; `k_f_torsion` only on the whole arms.
    Joint {
        k_p: JointGains,
        k_d: JointGains,
        alpha: f64,
        k_f: f64,
        #[serde(skip_serializing_if = "Option::is_none")]
        k_f_torsion: Option<f64>,
        #[serde(skip)]
        force_loop: bool,
        estimates: Estimates,
        sampling: SamplingParams,
        /// On the whole arms: the gains of every joint and `K_f` as the law is built.
        #[serde(skip_serializing_if = "Option::is_none")]
        whole_arms: Option<Box<WholeArmGains>>,
    },
    /// (5.20)/(5.46) with joint damping (5.38). `k_f` is 0 without the loop.
    Operational {
        k_p_absolute: [f64; 3],
        k_p_relative: [f64; 3],
        k_d_joint: JointGains,
        alpha: f64,
        k_f: f64,
        #[serde(skip_serializing_if = "Option::is_none")]
        k_f_torsion: Option<f64>,
        #[serde(skip)]
        force_loop: bool,
        /// A load-distribution baseline instead of the filtering law (whole arms).
        #[serde(skip_serializing_if = "Option::is_none")]
        distribution: Option<DistributionKind>,
        estimates: Estimates,
        sampling: SamplingParams,
        /// On the whole arms: the joint damping, the task gains and `K_f` as the law is built.
        #[serde(skip_serializing_if = "Option::is_none")]
        whole_arms: Option<Box<WholeArmGains>>,
    },
    /// CLIK (3.1)/(3.8) with damped least squares (3.10)–(3.11) and the axis loops' bandwidth.
    Kinematic {
        k: f64,
        k_c: f64,
        damped: bool,
        epsilon: f64,
        lambda_max: f64,
        servo_bandwidth: f64,
    },
    /// [`control::MasterSlave`]: the slave's damping and force feedback, the desired internal
    /// wrench, the master's axis-loop bandwidth.
    MasterSlave {
        k_d_slave: [f64; 3],
        k_f: f64,
        h_int_d: [f64; 3],
        servo_bandwidth: f64,
        estimates: Estimates,
        sampling: SamplingParams,
    },
    /// [`control::LeaderFollower`]: the follower's PD gains, the leader's axis-loop bandwidth.
    LeaderFollower {
        k_p_follower: [f64; 3],
        k_d_follower: [f64; 3],
        servo_bandwidth: f64,
        estimates: Estimates,
        sampling: SamplingParams,
    },
    /// [`control::TrajectoryTracking`]. Gains: inertia feedback `K_p = ω² I` (s⁻²),
    /// `K_d = 2ζω I` (s⁻¹) on every row of both blocks; stiffness feedback the thesis' (joint
    /// `K_p` per arm, or the task's `[absolute, relative]`, and the joint damping).
    /// `k_f` is 0 without the loop.
    Tracking {
        space: TrackingSpaceName,
        feedback: FeedbackKind,
        feedforward: bool,
        k_p: [[f64; 3]; 2],
        k_d: JointGains,
        alpha: f64,
        k_f: f64,
        #[serde(skip)]
        force_loop: bool,
        estimates: Estimates,
        sampling: SamplingParams,
    },
}

/// The gains a law of dimension 6 on the whole arms is built with ([`crate::spatial::spatial_law`]),
/// worked out once when the variant is compiled: the planar gains carried to every joint and
/// axis, `K_f` with its torsion gain about the object's axis at the start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WholeArmGains {
    /// Each arm's revolute joints (the slide braked).
    pub arms: Vec<ArmJointGains>,
    /// The operational law's diagonal `K_p` of the absolute, then the relative variables (of
    /// arm 2, …, arm `K`),
    /// `[x, y, z, rx, ry, rz]` in W (N/m, N·m/rad); empty for the joint law.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub k_p_task: Vec<[f64; 6]>,
    /// The internal-force loop's `K_f` (W, `[f; μ]`), row by row; zero without the loop.
    pub k_f_matrix: [[f64; 6]; 6],
}

/// One arm's joint gains on the whole arms: the planar gains on the planar joints (the
/// SMART-3 S' 2, 3, 5), their inertia-matched values on the others ([`control::spatial_gains`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArmJointGains {
    /// The cell's name of the arm.
    pub arm: String,
    /// Its `N` revolute joints, in chain order.
    pub joints: Vec<String>,
    /// `K_p` per joint, N·m/rad (the joint law; empty for the operational law, whose stiffness
    /// is the task's).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub k_p: Vec<f64>,
    /// `K_d` per joint, N·m·s/rad.
    pub k_d: Vec<f64>,
    /// The operational law's posture stiffness `K_n` per joint on redundant arms, N·m/rad
    /// ([`control::spatial_gains::posture_gains`]); empty otherwise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub k_n: Vec<f64>,
}

/// The space of a tracking law in summaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackingSpaceName {
    Joint,
    Operational,
}

fn diag(m: Matrix3<f64>) -> [f64; 3] {
    [m[(0, 0)], m[(1, 1)], m[(2, 2)]]
}

fn matrix(v: [f64; 3]) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::from(v))
}

/// The force-loop gain of the thesis' laws, `K_f = k_f I` (written as the thesis' 3.5 I scaled,
/// as it always was, so that every run keeps its numbers to the last bit).
fn force_gain(k_f: f64) -> Matrix3<f64> {
    ThesisGains::kf() * (k_f / ThesisGains::KF)
}

impl ResolvedController {
    /// The controller of a run (its `[controller]` table `c`, read and checked by
    /// [`crate::Scenario::from_file`]) in its context: the plant's axis-loop bandwidth and the
    /// resolver quantum.
    /// `RunSpec::controller` calls it.
    pub fn resolve(c: &ControllerSpec, context: &ControllerContext) -> Self {
        // The thesis' gains for every arm when omitted.
        let or_thesis = |g: &Option<JointGains>, thesis: Matrix3<f64>| {
            g.clone().unwrap_or(JointGains::Same(diag(thesis)))
        };
        let kd = or_thesis(&c.kd, ThesisGains::joint_kd());
        let kp = or_thesis(&c.kp, ThesisGains::joint_kp());
        // The laws of one arm (the slave's, the follower's) take one list ([`crate::spec`]
        // refuses one per arm): arm 2's.
        let second = |g: &JointGains| g.arm(1);
        let estimates = Estimates {
            arm_mass: (c.arm_mass_estimate.clone()).unwrap_or_else(|| vec![1.0; context.arms]),
            object_mass: c.object_mass_estimate,
            object_inertia: c.object_inertia_estimate,
        };
        let sampling = SamplingParams {
            velocity: c.velocity,
            delay_periods: c.delay,
            resolver_quantum: context.resolver_quantum,
        };
        let alpha = c.alpha.unwrap_or(1.0);
        let force_loop = c.force_loop.unwrap_or(false);
        let loop_gain = if force_loop {
            c.k_f.unwrap_or(ThesisGains::KF)
        } else {
            0.0
        };
        let servo_bandwidth = context.servo_bandwidth;
        let k_f_torsion = context.whole_arms.then(|| {
            if force_loop {
                c.k_f_torsion.unwrap_or(loop_gain.min(SPATIAL_TORSION_KF))
            } else {
                0.0
            }
        });
        match c.kind {
            ControllerKind::Joint => Self::Joint {
                k_p: kp,
                k_d: kd,
                alpha,
                k_f: loop_gain,
                k_f_torsion,
                force_loop,
                estimates,
                sampling,
                whole_arms: None,
            },
            ControllerKind::Operational => {
                let [kpa, kpr] = ThesisGains::task_kp();
                Self::Operational {
                    k_p_absolute: c.kp_absolute.unwrap_or(diag(kpa)),
                    k_p_relative: c.kp_relative.unwrap_or(diag(kpr)),
                    k_d_joint: kd,
                    alpha,
                    k_f: loop_gain,
                    k_f_torsion,
                    force_loop,
                    distribution: c.distribution,
                    estimates,
                    sampling,
                    whole_arms: None,
                }
            }
            ControllerKind::Kinematic => Self::Kinematic {
                k: c.k.unwrap_or(ThesisGains::CLIK_K),
                k_c: c.k_c.unwrap_or(0.0),
                damped: c.damped.unwrap_or(true),
                epsilon: c.epsilon.unwrap_or(ThesisGains::DLS_EPSILON),
                lambda_max: c.lambda_max.unwrap_or(ThesisGains::DLS_LAMBDA_MAX),
                servo_bandwidth,
            },
            ControllerKind::MasterSlave => Self::MasterSlave {
                k_d_slave: second(&kd),
                k_f: c.k_f.unwrap_or(MASTER_SLAVE_KF),
                h_int_d: c.h_int_d.unwrap_or([0.0; 3]),
                servo_bandwidth,
                estimates,
                sampling,
            },
            ControllerKind::LeaderFollower => Self::LeaderFollower {
                k_p_follower: second(&kp),
                k_d_follower: second(&kd),
                servo_bandwidth,
                estimates,
                sampling,
            },
            ControllerKind::JointTracking | ControllerKind::OperationalTracking => {
                let joint = c.kind == ControllerKind::JointTracking;
                let feedback = c.feedback.unwrap_or(FeedbackKind::Inertia);
                let (k_p, k_d) = match feedback {
                    FeedbackKind::Inertia => {
                        let w = c.bandwidth.unwrap_or(TRACKING_BANDWIDTH);
                        let z = c.damping_ratio.unwrap_or(1.0);
                        ([[w * w; 3]; 2], JointGains::Same([2.0 * z * w; 3]))
                    }
                    FeedbackKind::Stiffness if joint => ([kp.arm(0), kp.arm(1)], kd),
                    FeedbackKind::Stiffness => {
                        let [kpa, kpr] = ThesisGains::task_kp();
                        (
                            [
                                c.kp_absolute.unwrap_or(diag(kpa)),
                                c.kp_relative.unwrap_or(diag(kpr)),
                            ],
                            kd,
                        )
                    }
                };
                Self::Tracking {
                    space: if joint {
                        TrackingSpaceName::Joint
                    } else {
                        TrackingSpaceName::Operational
                    },
                    feedback,
                    feedforward: c.feedforward.unwrap_or(true),
                    k_p,
                    k_d,
                    alpha,
                    k_f: loop_gain,
                    force_loop,
                    estimates,
                    sampling,
                }
            }
        }
    }

    /// The same controller with the gains of its law on the whole arms (a joint or operational
    /// law; the others are returned as they are).
    pub fn with_whole_arms(mut self, gains: WholeArmGains) -> Self {
        if let Self::Joint { whole_arms, .. } | Self::Operational { whole_arms, .. } = &mut self {
            *whole_arms = Some(Box::new(gains));
        }
        self
    }

    /// The gains of the law on the whole arms, when the variant runs them.
    pub fn whole_arms(&self) -> Option<&WholeArmGains> {
        match self {
            Self::Joint { whole_arms, .. } | Self::Operational { whole_arms, .. } => {
                whole_arms.as_deref()
            }
            _ => None,
        }
    }

    /// The filtering constant α (1, no filtering, for the laws without one).
    pub fn alpha(&self) -> f64 {
        match self {
            Self::Joint { alpha, .. }
            | Self::Operational { alpha, .. }
            | Self::Tracking { alpha, .. } => *alpha,
            _ => 1.0,
        }
    }

    /// Whether the internal-force loop (4.26)/(5.46) is on.
    pub fn force_loop(&self) -> bool {
        match self {
            Self::Joint { force_loop, .. }
            | Self::Operational { force_loop, .. }
            | Self::Tracking { force_loop, .. } => *force_loop,
            _ => false,
        }
    }

    /// The estimates of a planar law.
    pub fn estimates(&self) -> Option<&Estimates> {
        match self {
            Self::Joint { estimates, .. }
            | Self::Operational { estimates, .. }
            | Self::MasterSlave { estimates, .. }
            | Self::LeaderFollower { estimates, .. }
            | Self::Tracking { estimates, .. } => Some(estimates),
            Self::Kinematic { .. } => None,
        }
    }

    /// The planar scheme, or the field at fault and why.
    pub fn planar_scheme(&self) -> Result<Box<dyn PlanarScheme>, (&'static str, ControlError)> {
        let at = |field: &'static str| move |e: ControlError| (field, e);
        let force_loop = |k_f: f64| {
            InternalForceLoop::new(force_gain(k_f), Vector3::zeros()).map_err(at("controller.k_f"))
        };
        Ok(match *self {
            Self::Joint {
                ref k_p,
                ref k_d,
                alpha,
                k_f,
                force_loop: on,
                ..
            } => {
                let mut law = KinetostaticFiltering::new(
                    k_p.matrices().map_err(at("controller.kp"))?,
                    k_d.matrices().map_err(at("controller.kd"))?,
                    alpha,
                )
                .map_err(at("controller"))?;
                if on {
                    law = law.with_force_loop(force_loop(k_f)?);
                }
                Box::new(PlanarLaw::JointSpace(law))
            }
            Self::Operational {
                k_p_absolute,
                k_p_relative,
                ref k_d_joint,
                alpha,
                k_f,
                force_loop: on,
                ..
            } => {
                let mut law = TaskSpaceFiltering::new(
                    [matrix(k_p_absolute), matrix(k_p_relative)],
                    Damping::Joint(k_d_joint.matrices().map_err(at("controller.kd"))?),
                    alpha,
                )
                .map_err(at("controller"))?;
                if on {
                    law = law.with_force_loop(force_loop(k_f)?);
                }
                Box::new(PlanarLaw::TaskSpace(law))
            }
            Self::MasterSlave {
                k_d_slave,
                k_f,
                h_int_d,
                ..
            } => Box::new(
                MasterSlave::new(matrix(k_d_slave), k_f, Vector3::from(h_int_d))
                    .map_err(at("controller"))?,
            ),
            Self::LeaderFollower {
                k_p_follower,
                k_d_follower,
                ..
            } => Box::new(
                LeaderFollower::new(matrix(k_p_follower), matrix(k_d_follower))
                    .map_err(at("controller"))?,
            ),
            Self::Tracking {
                space,
                feedback,
                feedforward,
                k_p,
                ref k_d,
                alpha,
                k_f,
                force_loop: on,
                ..
            } => {
                let space = match space {
                    TrackingSpaceName::Joint => TrackingSpace::Joint,
                    TrackingSpaceName::Operational => TrackingSpace::Operational,
                };
                let feedback = match feedback {
                    FeedbackKind::Inertia => Feedback::Inertia,
                    FeedbackKind::Stiffness => Feedback::Stiffness,
                };
                let mut law = TrajectoryTracking::new(
                    space,
                    feedback,
                    [matrix(k_p[0]), matrix(k_p[1])],
                    k_d.matrices().map_err(at("controller.kd"))?,
                    alpha,
                    feedforward,
                )
                .map_err(at("controller"))?;
                if on {
                    law = law.with_force_loop(force_loop(k_f)?);
                }
                Box::new(law)
            }
            Self::Kinematic { .. } => {
                return Err((
                    "controller.kind",
                    ControlError::BadParameter {
                        name: "planar law of a kinematic controller",
                        value: f64::NAN,
                    },
                ));
            }
        })
    }
}

/// The whole arms' default gain of the internal-force loop on the torsion about the object's
/// axis (when `k_f` is above it). The thesis' 3.5 on all six components makes the 2 ms sampled
/// loop of spatial-squeeze unstable, through the torsion alone: `run-scenario stability
/// spatial-squeeze --set controller.k_f_torsion=3.5` gives ρ = 1.054 (joint, α = 1) and 1.084
/// (operational); the operational loop turns unstable between 3.2 and 3.3, the joint one
/// between 3.3 and 3.4. At 2, with a margin, every loop variant's ρ is within 4e-4 of its α = 1
/// law's (0.9718 joint, 0.984 operational): the torsion mode no longer dominates.
pub const SPATIAL_TORSION_KF: f64 = 2.0;

/// The slave's default force feedback: below 1, where the sampled loop through a rigid contact
/// is stable (see [`control::master_slave`]).
pub const MASTER_SLAVE_KF: f64 = 0.5;
