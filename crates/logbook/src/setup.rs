//! The parts of [`Logbook::create`](crate::Logbook::create): the file and its writer, the
//! channels, the once-only messages, the metadata and the attachments. Channel and schema ids
//! follow the order the channels are made in, and records are written in call order, so each
//! part keeps its place for the logs to stay byte-identical.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use foxglove::schemas::{
    FrameTransform, FrameTransforms, Quaternion, SceneUpdate, Vector3 as FgVector3,
};
use foxglove::{
    Channel, Context, McapAttachment, McapCompression, McapWriteOptions, PartialMetadata,
    RawChannel, Schema,
};

use crate::messages::*;
use crate::urdf::CombinedRobot;
use crate::{LogError, LogInfo, Writer};
use serde_json::json;

/// Where a log's bytes go: its file, or a counter of them (the size estimate of [`crate::size`]).
pub(crate) enum Sink {
    File(BufWriter<File>),
    Count(Arc<AtomicU64>),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::File(f) => f.write(buf),
            Sink::Count(n) => {
                n.fetch_add(buf.len() as u64, Ordering::Relaxed);
                Ok(buf.len())
            }
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::File(f) => f.flush(),
            Sink::Count(_) => Ok(()),
        }
    }
}

/// Creates `path` (and its folder), replacing it, with a non-seeking, zstd-compressed MCAP
/// writer on a new foxglove context; with `count`, writes nothing and counts the bytes of the
/// same records uncompressed instead.
pub(crate) fn open_writer(
    path: &Path,
    count: Option<Arc<AtomicU64>>,
) -> Result<(Arc<Context>, Writer), LogError> {
    let io = |error| LogError::Io {
        path: path.to_path_buf(),
        error,
    };
    let (sink, compression) = match count {
        Some(n) => (Sink::Count(n), None),
        None => {
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent).map_err(io)?;
            }
            let file = File::create(path).map_err(io)?;
            (
                Sink::File(BufWriter::new(file)),
                Some(McapCompression::Zstd),
            )
        }
    };
    let context = Context::new();
    let options = McapWriteOptions::new()
        .disable_seeking(true)
        .compression(compression)
        .compression_threads(0)
        .chunk_size(Some(1 << 20));
    let writer = context
        .mcap_writer_with_options(options)
        .create(mcap::write::NoSeek::new(sink))
        .map_err(|error| LogError::Mcap {
            path: path.to_path_buf(),
            error,
        })?;
    Ok((context, writer))
}

/// Every channel of a log.
pub(crate) struct Channels {
    pub tf: Channel<FrameTransforms>,
    pub scene: Channel<SceneUpdate>,
    /// `/armN/joints` and `/armN/wrench`, per arm.
    pub joints: Vec<Arc<RawChannel>>,
    pub wrench: Vec<Arc<RawChannel>>,
    pub object: Arc<RawChannel>,
    pub errors: Arc<RawChannel>,
    pub controller: Arc<RawChannel>,
    /// Two arms only (the planar reference).
    pub reference: Option<Arc<RawChannel>>,
    pub description: Arc<RawChannel>,
    pub parameters: Arc<RawChannel>,
}

pub(crate) fn json_channel(
    ctx: &Arc<Context>,
    topic: &str,
    schema_name: &str,
    schema: &serde_json::Value,
    path: &Path,
) -> Result<Arc<RawChannel>, LogError> {
    ctx.channel_builder(topic)
        .message_encoding("json")
        .schema(Schema::new(
            schema_name,
            "jsonschema",
            serde_json::to_vec(schema).expect("schemas serialise"),
        ))
        .build_raw()
        .map_err(|error| LogError::Mcap {
            path: path.to_path_buf(),
            error,
        })
}

/// The channels on `context`, one `/armN/…` pair per arm, the `/armN/joints` schemas keyed
/// by `joint_names` (per arm). Channel ids follow the order made here: every arm's joints,
/// every arm's wrench, then the object's and the controller's topics. Two arms get the
/// messages in their plane (`/object/wrench` with planar fields, `/errors` of one relative
/// variable, `/reference`); more arms their own `/object/wrench` and `/errors` schemas
/// (every arm's excess, each arm's relative error) and no `/reference`.
pub(crate) fn channels(
    context: &Arc<Context>,
    joint_names: &[Vec<String>],
    parameters_schema: &serde_json::Value,
    path: &Path,
) -> Result<Channels, LogError> {
    let json = |topic: &str, schema_name: &str, schema: &serde_json::Value| {
        json_channel(context, topic, schema_name, schema, path)
    };
    let arms = joint_names.len();
    let joints = (joint_names.iter().enumerate())
        .map(|(k, names)| {
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            json(
                &format!("/arm{}/joints", k + 1),
                &format!("testbed.ArmJoints.arm{}", k + 1),
                &joints_schema(&names),
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let wrench_schema = schema_of::<SensorWrench>();
    let wrench = (1..=arms)
        .map(|k| {
            json(
                &format!("/arm{k}/wrench"),
                "testbed.SensorWrench",
                &wrench_schema,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (object, errors) = if arms == 2 {
        let object = json(
            "/object/wrench",
            "testbed.ObjectWrenches",
            &schema_of::<ObjectWrenches>(),
        )?;
        let errors = json(
            "/errors",
            "testbed.TrackingErrors",
            &schema_with_arms::<TrackingErrors>(
                arms,
                "joint_norm_",
                json!({ "type": "number" }),
                |k| format!("|q_d − q| of arm {k}'s free joints."),
            ),
        )?;
        (object, errors)
    } else {
        let object = json(
            "/object/wrench",
            "testbed.ObjectExcesses",
            &object_excesses_schema(arms),
        )?;
        let errors = json(
            "/errors",
            "testbed.CooperativeErrors",
            &cooperative_errors_schema(arms),
        )?;
        (object, errors)
    };
    let controller = json(
        "/controller",
        "testbed.ControllerOutputs",
        &schema_with_arms::<ControllerOutputs>(arms, "", field_schema::<ArmController>(), |k| {
            format!("Arm {k}'s controller outputs.")
        }),
    )?;
    let reference = (arms == 2)
        .then(|| json("/reference", "testbed.Reference", &schema_of::<Reference>()))
        .transpose()?;
    let description = json(
        "/robot_description",
        "std_msgs/msg/String",
        &string_schema(),
    )?;
    let parameters = json("/parameters", "testbed.RunParameters", parameters_schema)?;
    let tf = context.channel_builder("/tf").build::<FrameTransforms>();
    let scene = context.channel_builder("/scene").build::<SceneUpdate>();
    Ok(Channels {
        tf,
        scene,
        joints,
        wrench,
        object,
        errors,
        controller,
        reference,
        description,
        parameters,
    })
}

/// A message logged once at t = 0, with its channel: sent again to a late live subscriber.
pub(crate) type OnceMessage = (Arc<RawChannel>, Vec<u8>);

/// Logs the robot description and the run parameters at t = 0; returns both messages with
/// their channels, to be sent again to late live subscribers.
pub(crate) fn log_once(
    description: Arc<RawChannel>,
    parameters: Arc<RawChannel>,
    robot: &CombinedRobot,
    info: &LogInfo,
    cell_json: &serde_json::Value,
    spec_json: &serde_json::Value,
) -> Vec<OnceMessage> {
    let at0 = || PartialMetadata::with_log_time(0u64);
    let description_msg =
        serde_json::to_vec(&serde_json::json!({ "data": robot.urdf })).expect("a string");
    description.log_with_meta(&description_msg, at0());
    let params = serde_json::json!({
        "scenario": info.scenario,
        "variant": info.variant.spec.name,
        "description": info.variant.spec.description,
        "duration_s": info.variant.spec.duration,
        "parameters": info.parameters,
        "cell": cell_json,
        "spec": spec_json,
    });
    let parameters_msg = serde_json::to_vec(&params).expect("json");
    parameters.log_with_meta(&parameters_msg, at0());
    vec![(description, description_msg), (parameters, parameters_msg)]
}

/// Logs the arms' visual meshes once, at t = 0, on `/robot_meshes` (`foxglove.SceneUpdate`):
/// one entity per link, locked to the link's frame (so `/tf` moves it), each mesh file embedded
/// as a model (STL, Collada, OBJ or glTF by its extension) — a log draws its robots with
/// nothing beside it. Nothing is logged (no channel
/// made) for a cell without meshes. Returns the message with its channel, for late live
/// subscribers.
pub(crate) fn log_meshes(
    context: &Arc<Context>,
    robot: &CombinedRobot,
    path: &Path,
) -> Result<Option<OnceMessage>, LogError> {
    use foxglove::Encode;
    use foxglove::schemas::{Color, ModelPrimitive, SceneEntity};
    if robot.meshes.is_empty() {
        return Ok(None);
    }
    let mut update = SceneUpdate::default();
    for m in &robot.meshes {
        let data = std::fs::read(&m.file).map_err(|error| LogError::Io {
            path: m.file.clone(),
            error,
        })?;
        let model = ModelPrimitive {
            pose: Some(crate::fg_pose(&m.origin)),
            scale: Some(FgVector3 {
                x: m.scale[0],
                y: m.scale[1],
                z: m.scale[2],
            }),
            color: Some(Color {
                r: m.rgba[0],
                g: m.rgba[1],
                b: m.rgba[2],
                a: m.rgba[3],
            }),
            // STL carries no colour; the other formats keep their materials.
            override_color: media_type(&m.file) == "model/stl",
            url: String::new(),
            media_type: media_type(&m.file).into(),
            data: data.into(),
        };
        match update.entities.iter_mut().find(|e| e.id == m.link) {
            Some(e) => e.models.push(model),
            None => update.entities.push(SceneEntity {
                frame_id: m.link.clone(),
                id: m.link.clone(),
                frame_locked: true,
                models: vec![model],
                ..SceneEntity::default()
            }),
        }
    }
    let channel = context
        .channel_builder("/robot_meshes")
        .message_encoding(SceneUpdate::get_message_encoding())
        .schema(SceneUpdate::get_schema())
        .build_raw()
        .map_err(|error| LogError::Mcap {
            path: path.to_path_buf(),
            error,
        })?;
    let mut bytes = Vec::with_capacity(update.encoded_len().unwrap_or(0));
    update.encode(&mut bytes).expect("a Vec grows");
    channel.log_with_meta(&bytes, PartialMetadata::with_log_time(0u64));
    Ok(Some((channel, bytes)))
}

/// The media type a viewer reads a mesh file as, by its extension (STL when unknown: the
/// format of the shipped arms' meshes).
fn media_type(file: &Path) -> &'static str {
    let ext = file
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("dae") => "model/vnd.collada+xml",
        Some("obj") => "model/obj",
        Some("glb") => "model/gltf-binary",
        Some("gltf") => "model/gltf+json",
        _ => "model/stl",
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

/// The `run` metadata record: the run's parameters as strings.
pub(crate) fn write_metadata(
    writer: &Writer,
    info: &LogInfo,
    cell_json: &serde_json::Value,
    spec_json: &serde_json::Value,
    path: &Path,
) -> Result<(), LogError> {
    let meta = BTreeMap::from([
        ("scenario".to_string(), info.scenario.to_string()),
        ("variant".to_string(), info.variant.spec.name.clone()),
        (
            "description".to_string(),
            info.variant.spec.description.clone(),
        ),
        ("scenario_file".to_string(), file_name(&info.variant.file)),
        (
            "duration_s".to_string(),
            info.variant.spec.duration.to_string(),
        ),
        (
            "control_period_s".to_string(),
            ports::CONTROL_PERIOD.to_string(),
        ),
        ("parameters".to_string(), info.parameters.to_string()),
        ("cell".to_string(), cell_json.to_string()),
        ("spec".to_string(), spec_json.to_string()),
    ]);
    writer
        .write_metadata("run", meta)
        .map_err(|error| LogError::Mcap {
            path: path.to_path_buf(),
            error,
        })
}

/// Attaches the combined URDF, the scenario file and the cell file, in that order.
pub(crate) fn attach_files(
    writer: &Writer,
    robot: &CombinedRobot,
    info: &LogInfo,
    cell_file: &Path,
    path: &Path,
) -> Result<(), LogError> {
    let attach = |name: String, media: &str, data: Vec<u8>| {
        writer
            .attach(&McapAttachment {
                log_time: 0,
                create_time: 0,
                name,
                media_type: media.into(),
                data: Cow::Owned(data),
            })
            .map_err(|error| LogError::Mcap {
                path: path.to_path_buf(),
                error,
            })
    };
    attach(
        "robot_description.urdf".into(),
        "application/xml",
        robot.urdf.clone().into_bytes(),
    )?;
    for f in [info.variant.file.as_path(), cell_file] {
        let data = std::fs::read(f).map_err(|error| LogError::Io {
            path: f.to_path_buf(),
            error,
        })?;
        attach(file_name(f), "application/toml", data)?;
    }
    Ok(())
}

/// The `/tf` message reused every tick: one transform per URDF joint, then `extra` (`planar`
/// and `object`, or `object` alone: [`crate::verify::extra_frames`]) in the world, all at the
/// identity until the first tick.
pub(crate) fn tf_message(robot: &CombinedRobot, extra: &[&str]) -> FrameTransforms {
    FrameTransforms {
        transforms: robot
            .joints
            .iter()
            .map(|j| (j.parent.clone(), j.child.clone()))
            .chain(extra.iter().map(|f| ("world".to_string(), f.to_string())))
            .map(|(parent, child)| FrameTransform {
                timestamp: None,
                parent_frame_id: parent,
                child_frame_id: child,
                translation: Some(FgVector3::default()),
                rotation: Some(Quaternion::default()),
            })
            .collect(),
    }
}
