//! The JSON messages of the log (one per control tick per topic, named numeric fields so that
//! Foxglove's Plot panel takes any field directly) and their JSON schemas.

use schemars::JsonSchema;
use schemars::generate::SchemaSettings;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};
use serde_json::{Value, json};

/// A JSON schema with every definition inlined (Foxglove resolves no `$ref`).
pub fn schema_of<T: JsonSchema>() -> Value {
    let settings = SchemaSettings::draft07().with(|o| o.inline_subschemas = true);
    let schema = settings.into_generator().into_root_schema_for::<T>();
    serde_json::to_value(schema).expect("schemas serialise")
}

/// One value per arm, written into its message as the fields `{prefix}arm1`, `{prefix}arm2`, …
/// (arms numbered from 1, as the `/armN/…` topics are), so that a plot path names the arm. Its
/// schema depends on the number of arms: [`schema_with_arms`], [`add_arm_fields`].
#[derive(Debug, Clone)]
pub struct PerArm<T> {
    pub prefix: &'static str,
    /// The number of the arm of `values[0]`: 1, or 2 for what only arms 2 … K have (their
    /// relative errors).
    pub first: usize,
    pub values: Vec<T>,
}

impl<T> PerArm<T> {
    /// `values` of arms 1, 2, …
    pub fn new(prefix: &'static str, values: Vec<T>) -> Self {
        Self {
            prefix,
            first: 1,
            values,
        }
    }
}

/// The name of arm `number`'s field (from 1): `{prefix}arm{number}` (or `pad{number}`: a
/// contact grasp's pads, [`PerPad`]), written without a `String` (a message's keys are
/// serialised every tick).
struct ArmField<'a> {
    prefix: &'a str,
    noun: &'static str,
    number: usize,
}

impl std::fmt::Display for ArmField<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}{}{}", self.prefix, self.noun, self.number)
    }
}

impl Serialize for ArmField<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<T: Serialize> Serialize for PerArm<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.values.len()))?;
        for (index, v) in self.values.iter().enumerate() {
            let key = ArmField {
                prefix: self.prefix,
                noun: "arm",
                number: self.first + index,
            };
            map.serialize_entry(&key, v)?;
        }
        map.end()
    }
}

/// The schema of message `T` (whose [`PerArm`] field is skipped by its derived schema) with
/// the per-arm fields `{prefix}arm1 … {prefix}arm{arms}`, each of schema `item` described by
/// `describe(k)` (k from 1).
pub fn schema_with_arms<T: JsonSchema>(
    arms: usize,
    prefix: &str,
    item: Value,
    describe: impl Fn(usize) -> String,
) -> Value {
    let mut schema = schema_of::<T>();
    add_arm_fields(&mut schema, 1..=arms, prefix, &item, describe);
    schema
}

/// Adds to `schema` (a message's) the required per-arm fields `{prefix}armN` for the arm numbers
/// `numbers`, each of schema `item` described by `describe(N)`: a second [`PerArm`] field of
/// one message, or one from arm 2 on.
pub fn add_arm_fields(
    schema: &mut Value,
    numbers: impl IntoIterator<Item = usize>,
    prefix: &str,
    item: &Value,
    describe: impl Fn(usize) -> String,
) {
    add_numbered_fields(schema, "arm", numbers, prefix, item, describe);
}

/// [`add_arm_fields`] of fields named `{prefix}{noun}N`.
fn add_numbered_fields(
    schema: &mut Value,
    noun: &'static str,
    numbers: impl IntoIterator<Item = usize>,
    prefix: &str,
    item: &Value,
    describe: impl Fn(usize) -> String,
) {
    for number in numbers {
        let name = ArmField {
            prefix,
            noun,
            number,
        }
        .to_string();
        let mut field = item.clone();
        field["description"] = json!(describe(number));
        schema["properties"][&name] = field;
        if let Some(required) = schema["required"].as_array_mut() {
            required.push(json!(name));
        }
    }
}

/// The schema of `T` as a field of another message (no `$schema`, no title).
pub fn field_schema<T: JsonSchema>() -> Value {
    let mut schema = schema_of::<T>();
    if let Some(o) = schema.as_object_mut() {
        o.remove("$schema");
        o.remove("title");
    }
    schema
}

#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub fn from_slice(v: &[f64]) -> Self {
        Self {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
}

impl From<nalgebra::Vector3<f64>> for Vec3 {
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

/// `[f; μ]`.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct Wrench {
    /// N.
    pub force: Vec3,
    /// N·m.
    pub torque: Vec3,
    /// |f|, N.
    pub force_norm: f64,
    /// |μ|, N·m.
    pub torque_norm: f64,
}

impl Wrench {
    pub fn new(f: nalgebra::Vector3<f64>, mu: nalgebra::Vector3<f64>) -> Self {
        Self {
            force: f.into(),
            torque: mu.into(),
            force_norm: f.norm(),
            torque_norm: mu.norm(),
        }
    }
}

/// `/armN/wrench`: the F/T sensor of one arm, in its sensor frame.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SensorWrench {
    /// The sensor frame (the arm's end-effector frame), a `/tf` frame id.
    pub frame_id: String,
    /// What the sensor reads (noise, range): the wrench the end effector exerts on the object.
    pub measured: Wrench,
    /// The plant's true wrench, same frame and sense.
    pub truth: Wrench,
    /// A component hit the sensor's range during the last period.
    pub saturated: bool,
}

/// A planar wrench `[f_x, f_y, μ_z]` in the planar frame (compression negative).
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct PlanarWrench {
    pub f_x: f64,
    pub f_y: f64,
    pub mu_z: f64,
}

/// `/object/wrench`: the object's internal and external wrenches.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ObjectWrenches {
    /// Frame of `internal` and `external` (a `/tf` frame id); moments about the object centre.
    pub frame_id: String,
    /// The point the moments are taken about, a `/tf` frame id (its origin).
    pub point: String,
    /// True `h_int = V† h` (½(h₂ − h₁) for the midpoint grasp): compression negative.
    pub internal: Wrench,
    /// True `h_ext = W h`.
    pub external: Wrench,
    /// Frame of the `*_planar` fields (a `/tf` frame id).
    pub planar_frame_id: String,
    /// True internal wrench in the planar frame (the run table's `f_int,x`, `μ_int`).
    pub internal_planar: PlanarWrench,
    /// Internal wrench the controller computed from the sensors.
    pub measured_internal_planar: PlanarWrench,
    /// External wrench the controller computed from the sensors.
    pub measured_external_planar: PlanarWrench,
}

/// `/object/wrench` of a cell of K > 2 arms (`testbed.ObjectExcesses`): each arm's excess over
/// its equal share of the resultant, `h_int,k = W_k h_k − (1/K) Σ_j W_j h_j` at the centroid of
/// the grasps (W), and that resultant. Arms 2 … K's excesses are the 6(K − 1) internal
/// components (`V† h`); arm 1's is minus their sum (the excesses sum to zero).
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ObjectExcesses {
    /// Frame of every wrench (a `/tf` frame id: `world`).
    pub frame_id: String,
    /// The point the moments are taken about, a `/tf` frame id (its origin): `object`, the
    /// centroid of the grasps.
    pub point: String,
    /// True `h_ext = Σ W_k h_k`.
    pub external: Wrench,
    /// External wrench the controller computed from the sensors.
    pub measured_external: Wrench,
    /// `armN`: arm N's true excess (a squeeze toward the centre points its force there).
    #[serde(flatten)]
    #[schemars(skip)]
    pub excess: PerArm<Wrench>,
    /// `measured_armN`: arm N's excess as the controller computed it from the sensors.
    #[serde(flatten)]
    #[schemars(skip)]
    pub measured_excess: PerArm<Wrench>,
}

/// The schema of [`ObjectExcesses`] for `arms` arms.
pub fn object_excesses_schema(arms: usize) -> Value {
    let mut schema = schema_of::<ObjectExcesses>();
    let wrench = field_schema::<Wrench>();
    add_arm_fields(&mut schema, 1..=arms, "", &wrench, |k| {
        format!(
            "Arm {k}'s true excess W_k h_k − h_ext/K at the centroid (W){}.",
            if k == 1 {
                ": minus the others' sum"
            } else {
                ""
            }
        )
    });
    add_arm_fields(&mut schema, 1..=arms, "measured_", &wrench, |k| {
        format!("Arm {k}'s excess as the controller computed it from the sensors.")
    });
    schema
}

/// Position and orientation error of one cooperative variable.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct PoseError {
    /// m.
    pub position: Vec3,
    /// rad (planar: `z` is the angle ϑ about the plane normal).
    pub orientation: Vec3,
    pub position_norm: f64,
    pub orientation_norm: f64,
}

/// `/errors`: tracking errors in the cooperative space and in joint space.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct TrackingErrors {
    /// Frame of the cooperative errors (a `/tf` frame id: `planar` or `world`).
    pub frame_id: String,
    /// Absolute variables `p_a, ϑ_a` (reference minus actual).
    pub absolute: PoseError,
    /// Relative variables `p_r, ϑ_r`.
    pub relative: PoseError,
    /// `joint_norm_armN`: |q_d − q| of arm N's free joints.
    #[serde(flatten)]
    #[schemars(skip)]
    pub joint_norm: PerArm<f64>,
}

/// `/errors` of a cell of K > 2 arms (`testbed.CooperativeErrors`): the absolute variables'
/// error and each arm's relative one, `[e_a, e_r,2, …, e_r,K]` of the spatial laws (W), and the
/// joint errors.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct CooperativeErrors {
    /// Frame of the cooperative errors (a `/tf` frame id: `world`).
    pub frame_id: String,
    /// Absolute variables `p_a, R_a` (reference minus actual): the centroid and mean orientation.
    pub absolute: PoseError,
    /// `relative_armN` (N from 2): arm N's relative variables `p_N − p_1`, `R_1ᵀ R_N`.
    #[serde(flatten)]
    #[schemars(skip)]
    pub relative: PerArm<PoseError>,
    /// `joint_norm_armN`: |q_d − q| of arm N's free joints.
    #[serde(flatten)]
    #[schemars(skip)]
    pub joint_norm: PerArm<f64>,
}

/// The schema of [`CooperativeErrors`] for `arms` arms.
pub fn cooperative_errors_schema(arms: usize) -> Value {
    let mut schema = schema_of::<CooperativeErrors>();
    add_arm_fields(
        &mut schema,
        2..=arms,
        "relative_",
        &field_schema::<PoseError>(),
        |k| {
            format!(
                "Arm {k}'s relative variables p_{k} − p_1, R_1ᵀ R_{k} (reference minus actual)."
            )
        },
    );
    add_arm_fields(
        &mut schema,
        1..=arms,
        "joint_norm_",
        &json!({ "type": "number" }),
        |k| format!("|q_d − q| of arm {k}'s free joints."),
    );
    schema
}

/// One arm's controller outputs.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct ArmController {
    /// Exact smallest singular value of the arm's Jacobian.
    pub sigma_min: f64,
    /// On-line estimate σ̂_m of the smallest singular value (CLIK; 0 otherwise).
    pub sigma_estimate_min: f64,
    /// On-line estimate σ̂_{m−1} of the next one (CLIK; 0 otherwise).
    pub sigma_estimate_next: f64,
    /// Damping factor λ of (3.11) (CLIK; 0 otherwise).
    pub damping: f64,
    /// Joint-torque saturations since the start.
    pub torque_saturations: u64,
}

/// `/controller`: outputs of interest.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ControllerOutputs {
    /// `armN`: arm N's outputs.
    #[serde(flatten)]
    #[schemars(skip)]
    pub arms: PerArm<ArmController>,
    /// Manipulability (regulation: |det J₁|·|det J₂| of the planar Jacobians).
    pub manipulability: f64,
}

/// Planar cooperative variables.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct PlanarVariables {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// `/reference`: the task's reference in the planar frame.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct Reference {
    pub frame_id: String,
    pub absolute: PlanarVariables,
    pub relative: PlanarVariables,
}

/// One joint of `/armN/joints`.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct JointSample {
    pub position: f64,
    pub velocity: f64,
    /// Torque applied by the plant in the last period (after saturation); 0 when braked.
    pub torque: f64,
    /// Torque the controller commanded (0 for braked joints and position commands).
    pub command: f64,
    /// The controller's joint reference (`q + q̃`; the brake value when braked).
    pub reference: f64,
    /// `q̃ = reference − position`.
    pub error: f64,
    pub braked: bool,
}

/// The JSON schema of `/armN/joints` for these joint names: one object per joint.
pub fn joints_schema(names: &[&str]) -> Value {
    let num = |d: &str| json!({ "type": "number", "description": d });
    let sample = json!({
        "type": "object",
        "properties": {
            "position": num("rad or m"),
            "velocity": num("rad/s or m/s"),
            "torque": num("applied torque (after saturation), N·m or N"),
            "command": num("commanded torque, N·m or N"),
            "reference": num("joint reference, rad or m"),
            "error": num("reference − position"),
            "braked": { "type": "boolean" }
        },
        "required": ["position", "velocity", "torque", "command", "reference", "error", "braked"],
        "additionalProperties": false
    });
    let props: serde_json::Map<String, Value> = names
        .iter()
        .map(|n| (n.to_string(), sample.clone()))
        .collect();
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": "ArmJoints",
        "description": "Joint states of one arm at a control tick, one object per joint",
        "type": "object",
        "properties": props,
        "required": names,
        "additionalProperties": false
    })
}

/// The schema of `/robot_description` (`std_msgs/msg/String`).
pub fn string_schema() -> Value {
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": "std_msgs/msg/String",
        "type": "object",
        "properties": { "data": { "type": "string" } },
        "required": ["data"]
    })
}

/// The schema of `/parameters` for this run's `parameters`, `cell` and `spec` (what they hold
/// varies with the law and the object, so their part of the schema is derived from the values).
pub fn parameters_schema(parameters: &Value, cell: &Value, spec: &Value) -> Value {
    let object = |v: &Value| {
        value_schema(v).unwrap_or_else(|| json!({ "type": "object", "properties": {} }))
    };
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": "RunParameters",
        "type": "object",
        "properties": {
            "scenario": { "type": "string" },
            "variant": { "type": "string" },
            "description": { "type": "string" },
            "duration_s": { "type": "number" },
            "parameters": object(parameters),
            "cell": object(cell),
            "spec": described(object(spec), "the variant as read, every default filled in")
        },
        "required": ["scenario", "variant", "description", "duration_s", "parameters", "cell", "spec"]
    })
}

fn described(mut schema: Value, description: &str) -> Value {
    schema["description"] = json!(description);
    schema
}

/// A JSON schema `v` satisfies, in the subset both Foxglove builds read: every object with its
/// `properties` (Studio 1.48 fails on an object without), arrays of booleans, numbers, strings
/// or objects. A value outside it (`null`, an empty, mixed or nested array) gets no schema: its
/// field is left out of its object's `properties` (the message still carries it).
pub fn value_schema(v: &Value) -> Option<Value> {
    Some(match v {
        Value::Null => return None,
        Value::Bool(_) => json!({ "type": "boolean" }),
        Value::Number(_) => json!({ "type": "number" }),
        Value::String(_) => json!({ "type": "string" }),
        Value::Array(a) => {
            let items = value_schema(a.first()?)?;
            if items["type"] == "array"
                || a.iter().any(|x| value_schema(x).as_ref() != Some(&items))
            {
                return None;
            }
            json!({ "type": "array", "items": items })
        }
        Value::Object(m) => {
            let props: serde_json::Map<String, Value> = m
                .iter()
                .filter_map(|(k, x)| Some((k.clone(), value_schema(x)?)))
                .collect();
            json!({ "type": "object", "properties": props })
        }
    })
}

/// One value per pad of a contact grasp, written as the fields `pad1`, `pad2`, … (the object's
/// pad order, from 1) so that a plot path names the pad: `/grasp/pads.pad1.normal_force`.
#[derive(Debug, Clone)]
pub struct PerPad<T>(pub Vec<T>);

impl<T: Serialize> Serialize for PerPad<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (index, v) in self.0.iter().enumerate() {
            let key = ArmField {
                prefix: "",
                noun: "pad",
                number: index + 1,
            };
            map.serialize_entry(&key, v)?;
        }
        map.end()
    }
}

/// A unit quaternion `x, y, z, w`.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct Quat {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

/// The contact object's state (W): its frame O and the velocity of its centre of mass.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct ContactObjectState {
    /// O's origin, m (`z` shows a lift, a sag or a drop).
    pub position: Vec3,
    pub orientation: Quat,
    /// Of the centre of mass, m/s.
    pub velocity: Vec3,
    /// rad/s.
    pub angular_velocity: Vec3,
}

/// One pad of `/grasp/pads`: what it does to the object in the last step (the plant's
/// `sim::contact::PadReading`).
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
pub struct PadSample {
    /// Touching the object (some contact point pushes).
    pub in_contact: bool,
    /// Sum of the contact points' normal forces, N.
    pub normal_force: f64,
    /// Norm of the summed tangential (friction) force, N.
    pub tangential_force: f64,
    /// `‖f_t‖ / (μ f_n)` of the summed force: 1 on the cone (sliding), 0 without contact; the
    /// largest `f64` for a tangential force on a pad of μ = 0 (JSON has no infinity, and both
    /// viewers refuse a schema of number or null).
    pub friction_use: f64,
    /// Distance the object has slid on the pad since the start, m.
    pub slip: f64,
    /// Mean of the contact points (zero without contact), m.
    pub centre: Vec3,
    /// Mean contact normal, pad into object (zero without contact).
    pub normal: Vec3,
}

/// `/grasp/pads` (`testbed.GraspPads`), a contact grasp's runs only: the object's state and
/// every pad's forces, friction use and slip, all in W.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct GraspPads {
    /// Frame of every vector (a `/tf` frame id: `world`).
    pub frame_id: String,
    pub object: ContactObjectState,
    /// `padN`: pad N's figures (the object's pad order).
    #[serde(flatten)]
    #[schemars(skip)]
    pub pads: PerPad<PadSample>,
}

/// The schema of [`GraspPads`] for pads described by `mounts` (one line per pad: where it is
/// fixed and its μ).
pub fn grasp_pads_schema(mounts: &[String]) -> Value {
    let mut schema = schema_of::<GraspPads>();
    add_numbered_fields(
        &mut schema,
        "pad",
        1..=mounts.len(),
        "",
        &field_schema::<PadSample>(),
        |k| format!("Pad {k}: {}.", mounts[k - 1]),
    );
    schema
}
