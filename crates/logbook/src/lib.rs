//! MCAP logs of the runs, for Foxglove (design notes §5).
//!
//! A [`Logbook`] is opened per variant, fed every control [`Tick`] and finished. It writes with
//! the `foxglove` crate over `mcap`, **non-seeking** (nothing is ever patched back into the file)
//! and flushes a chunk every [`FLUSH_TICKS`] ticks, so a run killed at any point leaves a file
//! that readers stream up to the last flush. Every message carries the simulated time; nothing
//! in a log depends on the wall clock, so the same command gives byte-identical logs.
//!
//! Topics (one message per tick unless said otherwise) of a cell of two arms:
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/robot_description` | `std_msgs/msg/String` (JSON) | the combined URDF, once at t = 0 |
//! | `/parameters` | `testbed.RunParameters` (JSON) | scenario and controller parameters, once |
//! | `/tf` | `foxglove.FrameTransforms` | one transform per URDF joint, `planar`, `object` |
//! | `/scene` | `foxglove.SceneUpdate` | the object (a beam: its segments) and the arms' force arrows (3 mm per N) |
//! | `/armN/joints`, one per arm (N from 1) | `testbed.ArmJoints.armN` (JSON) | per joint: q, q̇, τ, reference, error |
//! | `/armN/wrench`, one per arm | `testbed.SensorWrench` (JSON) | F/T in the sensor frame + saturation |
//! | `/object/wrench` | `testbed.ObjectWrenches` (JSON) | internal / external wrenches, frame named |
//! | `/errors` | `testbed.TrackingErrors` (JSON) | cooperative (absolute/relative) and joint errors (`joint_norm_armN`) |
//! | `/controller` | `testbed.ControllerOutputs` (JSON) | σ_min, σ̂, λ, saturations per arm (`armN`), manipulability |
//! | `/reference` | `testbed.Reference` (JSON) | the planar reference of the task |
//!
//! A cell of K = 3 or 4 arms has no common plane: its log has no `planar` frame and no
//! `/reference`, and two topics of their own schemas (the two-arm ones unchanged):
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | one transform per URDF joint, `object`: the centroid of the grasps, oriented by the geodesic mean of the grasp frames `R_k S_k` (`S_k = R_k(0)ᵀ R_1(0)`, the frames the spatial laws use) |
//! | `/scene` | `foxglove.SceneUpdate` | the object as one bar from each grasp to the centroid, one force arrow per arm |
//! | `/object/wrench` | `testbed.ObjectExcesses` (JSON) | in W about `object`: `external` (Σ W_k h_k) and every arm's excess `armN` (W_k h_k − h_ext/K; arms 2 … K's are the 6(K − 1) internal components, arm 1's minus their sum), true and as the controller measured them (`measured_…`) |
//! | `/errors` | `testbed.CooperativeErrors` (JSON) | `absolute`, `relative_armN` (N from 2: arm N against arm 1) in W, `joint_norm_armN` |
//!
//! `/armN/joints`, `/armN/wrench` and `/controller` are written for every arm as for two.
//!
//! A contact grasp (an object held by friction between pads, issue 29) draws its object as
//! itself and adds ([`contact`]; no other run has any of it):
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/scene` | `foxglove.SceneUpdate` | `object`: the box or cylinder at the plant's pose, of its dimensions; `pads` (cuboids, the table if any), `contact points` (spheres), `contact forces (1 cm per 10 N)` (each point's force on the object, from the point), `friction cones` (half-angle atan μ about each touching pad's normal, apex at its contact centre) |
//! | `/grasp/pads` | `testbed.GraspPads` (JSON) | the object's pose and velocity; `padN` (N from 1, the object's pad order): in contact, normal and tangential force, friction use ‖f_t‖/(μ f_n), slip, contact centre and normal |

pub mod contact;
pub mod live;
pub mod messages;
mod segments;
mod setup;
mod size;
pub mod urdf;
pub mod verify;

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use cooperative::Grasp;
use foxglove::schemas::{
    ArrowPrimitive, Color, CubePrimitive, FrameTransforms, KeyValuePair, Pose, Quaternion,
    SceneEntity, SceneUpdate, Timestamp, Vector3 as FgVector3,
};
use foxglove::{Channel, Context, McapWriterHandle, PartialMetadata, RawChannel};
use nalgebra::{Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3, Vector6};
use ports::ArmCommand;
use scenario::run::Tick;
use scenario::{Cell, RunKind, Variant};
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::messages::*;
use crate::urdf::{CombinedRobot, combined_robot};

pub use mcap;
pub use size::{FILL, LogSize, log_size};

/// A chunk is closed and flushed to the file every this many ticks (0.2 s simulated).
pub const FLUSH_TICKS: u64 = 100;

/// Length of a force arrow per newton, m: a 30 N squeeze draws 9 cm beside the 10 cm object.
pub const FORCE_ARROW_SCALE: f64 = 0.003;
/// Height of the force arrows above the end effectors, m (W's `z` is up).
pub const FORCE_ARROW_LIFT: f64 = 0.15;
/// The arrows' entity in `/scene`; its name says the scale.
pub const FORCE_ARROWS: &str = "forces (3 mm per N)";

/// The topics a log of `arms` arms writes once per tick, in the order their channels are made
/// (`/reference`, the planar reference, with two arms only).
pub fn tick_topics(arms: usize) -> Vec<String> {
    let per_arm = |what: &'static str| (1..=arms).map(move |k| format!("/arm{k}/{what}"));
    (["/tf", "/scene"].into_iter().map(String::from))
        .chain(per_arm("joints"))
        .chain(per_arm("wrench"))
        .chain(
            ["/object/wrench", "/errors", "/controller"]
                .into_iter()
                .chain((arms == 2).then_some("/reference"))
                .map(String::from),
        )
        .collect()
}

/// The most arms a log is written for (the controllers' telemetry holds as many).
pub const MAX_ARMS: usize = control::controller::MAX_ARMS;

/// The force arrows' colours, arm by arm: red and green (two arms' as they have always been),
/// then amber and violet, apart from the object's blue.
const ARROW_COLOURS: [(f64, f64, f64); MAX_ARMS] = [
    (0.9, 0.2, 0.2),
    (0.2, 0.8, 0.2),
    (0.95, 0.65, 0.1),
    (0.65, 0.3, 0.9),
];

/// Side of the square bars that draw the object of more than two arms, m.
pub const BAR_WIDTH: f64 = 0.04;

/// The topics written once, at the start.
pub const ONCE_TOPICS: &[&str] = &["/robot_description", "/parameters"];

/// `error` and every cause below it: the MCAP writer's message alone ("I/O error from
/// writing …") hides the operating system's reason (a full disk, say).
fn with_causes(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        let more = c.to_string();
        if !text.contains(&more) {
            text.push_str(": ");
            text.push_str(&more);
        }
        cause = c.source();
    }
    text
}

/// Why a log could not be written.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}: {}", with_causes(error))]
    Mcap {
        path: PathBuf,
        error: foxglove::FoxgloveError,
    },
    #[error("URDF: {0}")]
    Urdf(String),
    /// The beam object could not be laid out for `/scene` (the plant cannot build it either).
    #[error("beam object: {0}")]
    Beam(#[from] beam::BeamError),
    /// Asked of a [`VariantLog`] that an earlier error stopped: that error's message (the error
    /// itself stays for [`VariantLog::finish`]).
    #[error("{0}")]
    Stopped(String),
    /// A cell of two arms is logged in its plane (its frame, the planar wrenches): one without
    /// a planar set-up cannot be logged; nor one of more arms than [`MAX_ARMS`].
    #[error(transparent)]
    Cell(#[from] scenario::InputError),
}

/// What a log records about its run besides the ticks.
pub struct LogInfo<'a> {
    /// The scenario's name.
    pub scenario: &'a str,
    /// The compiled variant: its spec, its scenario and cell files (attached to the log), its
    /// cell.
    pub variant: &'a Variant,
    /// Scenario and controller parameters (object, gains…) as the summary writes them.
    pub parameters: serde_json::Value,
}

type Writer = McapWriterHandle<mcap::write::NoSeek<setup::Sink>>;

/// One open log.
pub struct Logbook {
    path: PathBuf,
    context: Arc<Context>,
    writer: Option<Writer>,
    cell: Arc<Cell>,
    /// The cell's plane (of its planar set-up): two arms. More have none.
    plane: Option<cooperative::planar::PlanarFrame>,
    /// More than two arms: `S_k = R_k(0)ᵀ R_1(0)` of the cell's start, which turn each end
    /// effector's orientation into the object's (the `object` frame is their mean).
    grasp_frames: Vec<UnitQuaternion<f64>>,
    /// The kind of run: which joints of the full models the plant arms move.
    kind: RunKind,
    robot: CombinedRobot,
    /// A beam object's segments as `/scene` draws them; empty for the other objects.
    beam: Vec<segments::SegmentShape>,
    /// A contact grasp's object and `/grasp/pads`; `None` for the other objects.
    contact: Option<contact::ContactLog>,
    tf: Channel<FrameTransforms>,
    scene: Channel<SceneUpdate>,
    /// `/armN/joints` and `/armN/wrench`, per arm.
    joints: Vec<Arc<RawChannel>>,
    wrench: Vec<Arc<RawChannel>>,
    object: Arc<RawChannel>,
    errors: Arc<RawChannel>,
    controller: Arc<RawChannel>,
    /// Two arms only.
    reference: Option<Arc<RawChannel>>,
    joint_names: Vec<Vec<String>>,
    sensor_frames: Vec<String>,
    // Scratch, reused every tick: nothing accumulates per tick.
    buf: Vec<u8>,
    tf_msg: FrameTransforms,
    scene_msg: SceneUpdate,
    q_full: Vec<Vec<f64>>,
    samples: Vec<Vec<JointSample>>,
    ticks: u64,
    /// The once-only messages (for late live subscribers) and the live view, if any.
    once: Vec<setup::OnceMessage>,
    live: Option<live::Live>,
}

/// Simulated seconds to log-time nanoseconds.
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn fg_vec(v: &Vector3<f64>) -> FgVector3 {
    FgVector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn fg_quat(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn fg_pose(iso: &Isometry3<f64>) -> Pose {
    Pose {
        position: Some(fg_vec(&iso.translation.vector)),
        orientation: Some(fg_quat(&iso.rotation)),
    }
}

/// The `/armN/joints` message, serialised as one object per joint in chain order.
struct JointsMessage<'a> {
    names: &'a [String],
    samples: &'a [JointSample],
}

impl Serialize for JointsMessage<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.names.len()))?;
        for (n, v) in self.names.iter().zip(self.samples) {
            map.serialize_entry(n, v)?;
        }
        map.end()
    }
}

impl Logbook {
    /// Creates `path` (replacing it), writes the robot description, the parameters (as
    /// metadata, attachments and on `/parameters`).
    pub fn create(path: &Path, info: &LogInfo) -> Result<Self, LogError> {
        Self::create_on(path, info, None)
    }

    /// [`Self::create`], or with `count` a log that writes nothing and counts its bytes
    /// uncompressed (`path` then only names it).
    fn create_on(
        path: &Path,
        info: &LogInfo,
        count: Option<Arc<std::sync::atomic::AtomicU64>>,
    ) -> Result<Self, LogError> {
        let variant = info.variant;
        let cell_file = &variant.cell_file;
        let cell = Arc::clone(&variant.cell);
        let arms = cell.arms.len();
        if !(2..=MAX_ARMS).contains(&arms) {
            return Err(scenario::InputError::new(
                cell_file,
                "arms",
                format!(
                    "the logs are written for two to {MAX_ARMS} arms; the cell has {arms}: \
                     run with --no-logs (summary.json and the table are written)"
                ),
            )
            .into());
        }
        // Two arms are logged in the cell's plane; more have none (their own messages).
        let plane = (arms == 2)
            .then(|| cell.planar())
            .transpose()?
            .map(|p| p.plane);
        let start = &cell.start_config.ee;
        let grasp_frames = match plane {
            Some(_) => Vec::new(),
            None => (start.iter())
                .map(|x| x.rotation.inverse() * start[0].rotation)
                .collect(),
        };
        let robot = combined_robot(&cell)?;
        let beam = match plane {
            Some(_) => segments::shapes(variant)?,
            None => Vec::new(),
        };
        let (context, writer) = setup::open_writer(path, count)?;
        let joint_names: Vec<Vec<String>> = (cell.arms.iter())
            .map(|a| a.model.joints.iter().map(|j| j.name.clone()).collect())
            .collect();
        let cell_json = cell_json(&cell, plane.as_ref());
        // The variant as read, every field with its value (defaults filled in).
        let spec_json =
            serde_json::to_value(&variant.spec).expect("plain numbers and strings serialise");
        let setup::Channels {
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
        } = setup::channels(
            &context,
            &joint_names,
            &messages::parameters_schema(&info.parameters, &cell_json, &spec_json),
            path,
        )?;
        let mut once = setup::log_once(
            description,
            parameters,
            &robot,
            info,
            &cell_json,
            &spec_json,
        );
        once.extend(setup::log_meshes(&context, &robot, path)?);
        // Made last: the other channels keep their ids (and the other objects' logs their bytes).
        let contact = contact::ContactLog::new(&context, variant, path)?;
        setup::write_metadata(&writer, info, &cell_json, &spec_json, path)?;
        setup::attach_files(&writer, &robot, info, cell_file, path)?;
        let tf_msg = setup::tf_message(&robot, verify::extra_frames(arms));
        let sensor_frames = (cell.arms.iter().enumerate())
            .map(|(k, a)| format!("{}{}", urdf::prefix(k), a.model.frames[a.ee_frame].name))
            .collect();
        let q_full = (cell.arms.iter())
            .map(|a| vec![0.0; a.model.dof()])
            .collect();
        let samples = (cell.arms.iter())
            .map(|a| vec![JointSample::default(); a.model.dof()])
            .collect();
        let mut log = Self {
            path: path.to_path_buf(),
            context,
            writer: Some(writer),
            cell,
            plane,
            grasp_frames,
            kind: variant.kind,
            robot,
            beam,
            contact,
            tf,
            scene,
            joints,
            wrench,
            object,
            errors,
            controller,
            reference,
            joint_names,
            sensor_frames,
            buf: Vec::with_capacity(4096),
            tf_msg,
            scene_msg: SceneUpdate::default(),
            q_full,
            samples,
            ticks: 0,
            once,
            live: None,
        };
        log.flush()?;
        Ok(log)
    }

    /// The foxglove context the log's channels live on (a live view adds its sink here).
    pub fn context(&self) -> &Arc<Context> {
        &self.context
    }

    /// Serves the log's topics on a Foxglove WebSocket at `host:port` (port 0: any free one)
    /// from now on, paced to real time or as fast as the run goes. Returns the bound port.
    pub fn serve_live(&mut self, host: &str, port: u16, realtime: bool) -> Result<u16, LogError> {
        let live = live::Live::start(&self.context, host, port, realtime, self.once.clone())
            .map_err(|error| LogError::Mcap {
                path: self.path.clone(),
                error,
            })?;
        let port = live.port;
        self.live = Some(live);
        Ok(port)
    }

    /// The combined robot of the cell.
    pub fn robot(&self) -> &CombinedRobot {
        &self.robot
    }

    /// Finishes the current chunk and flushes it to the file.
    pub fn flush(&mut self) -> Result<(), LogError> {
        if let Some(w) = &self.writer {
            w.flush().map_err(|error| LogError::Mcap {
                path: self.path.clone(),
                error,
            })?;
        }
        Ok(())
    }

    /// Logs one control tick.
    pub fn tick(&mut self, tick: &Tick) -> Result<(), LogError> {
        let ns = nanos(tick.time);
        self.fill_joints(tick);
        self.log_tf(tick, ns);
        self.log_scene(tick, ns);
        for k in 0..self.joints.len() {
            let msg = JointsMessage {
                names: &self.joint_names[k],
                samples: &self.samples[k],
            };
            log_json(&self.joints[k], &mut self.buf, &msg, ns);
        }
        self.log_wrenches(tick, ns);
        self.log_errors(tick, ns);
        if let (Some(c), Some(truth)) = (&self.contact, &tick.truth.contact) {
            c.log(truth, &mut self.buf, ns);
        }
        self.ticks += 1;
        if self.ticks.is_multiple_of(FLUSH_TICKS) {
            self.flush()?;
        }
        if let Some(live) = &mut self.live {
            live.after_tick(tick.time);
        }
        Ok(())
    }

    /// Ticks logged so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<(), LogError> {
        self.close()
    }

    fn close(&mut self) -> Result<(), LogError> {
        self.live = None;
        if let Some(w) = self.writer.take() {
            let mut inner = w
                .close()
                .map_err(|error| LogError::Mcap {
                    path: self.path.clone(),
                    error,
                })?
                .into_inner();
            std::io::Write::flush(&mut inner).map_err(|error| LogError::Io {
                path: self.path.clone(),
                error,
            })?;
        }
        Ok(())
    }

    /// The joints of arm `k`'s full model that its plant arm moves: all of them (kinematic
    /// control), all but the braked slides (the whole arms of a spatial run), or the unbraked
    /// ones (planar).
    fn free_joints(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        let arm = &self.cell.arms[k];
        let kind = self.kind;
        (0..arm.model.dof()).filter(move |&i| {
            let braked = arm.braked.iter().any(|b| b.0 == i);
            let slide = arm.model.joints[i].kind == robot::model::JointKind::Prismatic;
            match kind {
                RunKind::Kinematic => true,
                RunKind::SpatialRegulation => !(braked && slide),
                RunKind::PlanarRegulation => !braked,
            }
        })
    }

    fn fill_joints(&mut self, tick: &Tick) {
        for k in 0..self.samples.len() {
            let truth = tick.truth;
            let n = truth.q[k].len();
            let braked = &self.cell.arms[k].braked;
            for s in self.samples[k].iter_mut() {
                *s = JointSample::default();
            }
            for &(i, v) in braked {
                if n != self.q_full[k].len() {
                    self.q_full[k][i] = v;
                    self.samples[k][i] = JointSample {
                        position: v,
                        reference: v,
                        braked: true,
                        ..JointSample::default()
                    };
                }
            }
            let free: Vec<usize> = self.free_joints(k).collect();
            let tel = tick.telemetry;
            let has_error = tel.dofs[k] == free.len();
            let command = match &tick.command.arms[k] {
                ArmCommand::Torque(t) => Some(t),
                ArmCommand::Position { .. } => None,
            };
            for (f, &i) in free.iter().enumerate() {
                let q = truth.q[k][f];
                self.q_full[k][i] = q;
                let error = if has_error {
                    tel.joint_error[k][f]
                } else {
                    0.0
                };
                let reference = match &tick.command.arms[k] {
                    ArmCommand::Position { q: qr, .. } if qr.len() == free.len() => qr[f],
                    _ => q + error,
                };
                self.samples[k][i] = JointSample {
                    position: q,
                    velocity: truth.qd[k][f],
                    torque: truth.torque[k].get(f).copied().unwrap_or(0.0),
                    command: command.and_then(|t| t.get(f).copied()).unwrap_or(0.0),
                    reference,
                    error: reference - q,
                    braked: false,
                };
            }
        }
    }

    fn log_tf(&mut self, tick: &Tick, ns: u64) {
        let ts = stamp(ns);
        let n = self.robot.joints.len();
        let set = |t: &mut foxglove::schemas::FrameTransform, iso: Isometry3<f64>| {
            t.timestamp = Some(ts);
            t.translation = Some(fg_vec(&iso.translation.vector));
            t.rotation = Some(fg_quat(&iso.rotation));
        };
        for (j, t) in self.robot.joints.iter().zip(&mut self.tf_msg.transforms) {
            let q = j.source.map_or(0.0, |(k, i)| self.q_full[k][i]);
            set(t, j.transform(q));
        }
        let ee = &tick.truth.ee;
        if let Some(plane) = &self.plane {
            let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
                *plane.x_axis(),
                *plane.y_axis(),
                plane.normal(),
            ]));
            let planar = Isometry3::from_parts((*plane.origin()).into(), UnitQuaternion::from(r));
            let object = cooperative::absolute_pose::absolute_pose(&ee[0], &ee[1]);
            for (t, iso) in self.tf_msg.transforms[n..].iter_mut().zip([planar, object]) {
                set(t, iso);
            }
        } else {
            let object = self.object_frame(ee);
            set(&mut self.tf_msg.transforms[n], object);
        }
        self.tf.log_with_time(&self.tf_msg, ns);
    }

    /// The `object` frame of more than two arms: the centroid of the grasps, oriented by the
    /// geodesic mean of the grasp frames `R_k S_k` (all `R_1(0)` at the start; equal while the
    /// grasps hold the object rigidly), as the spatial laws' absolute frame.
    fn object_frame(&self, ee: &[Isometry3<f64>]) -> Isometry3<f64> {
        use cooperative::n_arms::mean_orientation;
        let r = |k: usize| ee[k].rotation * self.grasp_frames[k];
        let rotation = match ee.len() {
            3 => mean_orientation(&[r(0), r(1), r(2)]),
            _ => mean_orientation(&[r(0), r(1), r(2), r(3)]),
        };
        Isometry3::from_parts(centroid(ee).into(), rotation)
    }

    fn log_scene(&mut self, tick: &Tick, ns: u64) {
        let ts = stamp(ns);
        let ee = &tick.truth.ee;
        let entity = |id: &str| SceneEntity {
            timestamp: Some(ts),
            frame_id: "world".into(),
            id: id.into(),
            ..SceneEntity::default()
        };
        let mut object = entity("object");
        let object_blue = Some(Color {
            r: 0.2,
            g: 0.5,
            b: 0.9,
            a: 0.7,
        });
        // A box from `a` to `b` (its `z` along), `width` square.
        let bar = |a: Vector3<f64>, b: Vector3<f64>, width: f64| {
            let d = b - a;
            let along = UnitQuaternion::rotation_between(&Vector3::z(), &d)
                .unwrap_or_else(UnitQuaternion::identity);
            CubePrimitive {
                pose: Some(fg_pose(&Isometry3::from_parts(
                    (0.5 * (a + b)).into(),
                    along,
                ))),
                size: Some(FgVector3 {
                    x: width,
                    y: width,
                    z: d.norm(),
                }),
                color: object_blue,
            }
        };
        let centre = if let [x1, x2] = ee.as_slice() {
            let (p1, p2) = (x1.translation.vector, x2.translation.vector);
            // A beam run draws its segments where the plant has them, a contact grasp its object
            // as itself; any other object one box between the end effectors, as it always has
            // (the goldens hold those logs' bytes).
            if let (Some(c), Some(truth)) = (&self.contact, &tick.truth.contact) {
                c.draw_object(truth, &mut object);
            } else if !segments::draw(&self.beam, &tick.truth.object_segments, &mut object) {
                object.cubes.push(bar(p1, p2, 0.08));
            }
            0.5 * (p1 + p2)
        } else {
            // More arms: one bar from each grasp to their centroid (the `object` frame's origin),
            // whatever the object (a truss of springs between the grasps, or rigid).
            let c = centroid(ee);
            for x in ee {
                object.cubes.push(bar(x.translation.vector, c, BAR_WIDTH));
            }
            c
        };
        // Force arrows: what each end effector exerts on the object, at `FORCE_ARROW_SCALE`,
        // drawn `FORCE_ARROW_LIFT` above the end effector (the object, the sensors and the
        // wrists would hide them at its height): a push into the object ends above the end
        // effector, a pull starts there.
        let mut arrows = entity(FORCE_ARROWS);
        arrows.metadata.push(KeyValuePair {
            key: "scale".into(),
            value: format!("{} mm per N", 1000.0 * FORCE_ARROW_SCALE),
        });
        for (k, rgb) in ARROW_COLOURS.iter().enumerate().take(ee.len()) {
            let f = tick.truth.wrench[k].fixed_rows::<3>(0).into_owned();
            let len = FORCE_ARROW_SCALE * f.norm();
            let dir = UnitQuaternion::rotation_between(&Vector3::x(), &f)
                .unwrap_or_else(UnitQuaternion::identity);
            let at = tick.truth.ee[k].translation.vector;
            let into_object = f.dot(&(centre - at)) > 0.0;
            let ee = at + Vector3::z() * FORCE_ARROW_LIFT;
            let tail = if into_object && f.norm() > 0.0 {
                ee - f * (len / f.norm())
            } else {
                ee
            };
            arrows.arrows.push(ArrowPrimitive {
                pose: Some(fg_pose(&Isometry3::from_parts(tail.into(), dir))),
                shaft_length: 0.75 * len,
                shaft_diameter: 0.015,
                head_length: 0.25 * len,
                head_diameter: 0.04,
                color: Some(Color {
                    r: rgb.0,
                    g: rgb.1,
                    b: rgb.2,
                    a: 1.0,
                }),
            });
        }
        self.scene_msg.entities.clear();
        self.scene_msg.entities.push(object);
        self.scene_msg.entities.push(arrows);
        if let (Some(c), Some(truth)) = (&self.contact, &tick.truth.contact) {
            c.entities(truth, ee, ts, &mut self.scene_msg.entities);
        }
        self.scene.log_with_time(&self.scene_msg, ns);
    }

    fn log_wrenches(&mut self, tick: &Tick, ns: u64) {
        for k in 0..self.wrench.len() {
            let m = &tick.measurement.arms[k];
            let r = tick.truth.ee[k].rotation.inverse();
            let h = &tick.truth.wrench[k];
            let msg = SensorWrench {
                frame_id: self.sensor_frames[k].clone(),
                measured: Wrench::new(
                    m.wrench.fixed_rows::<3>(0).into_owned(),
                    m.wrench.fixed_rows::<3>(3).into_owned(),
                ),
                truth: Wrench::new(
                    r * h.fixed_rows::<3>(0).into_owned(),
                    r * h.fixed_rows::<3>(3).into_owned(),
                ),
                saturated: m.wrench_saturated,
            };
            log_json(&self.wrench[k], &mut self.buf, &msg, ns);
        }
        match self.plane {
            Some(_) => self.log_object_pair(tick, ns),
            None => self.log_object_excesses(tick, ns),
        }
    }

    /// Two arms' `/object/wrench`: the internal and external wrenches, in W and in the plane.
    fn log_object_pair(&mut self, tick: &Tick, ns: u64) {
        let Some(plane) = &self.plane else { return };
        let (p1, p2) = (
            tick.truth.ee[0].translation.vector,
            tick.truth.ee[1].translation.vector,
        );
        let grasp = Grasp::from_positions(&p1, &p2, &(0.5 * (p1 + p2)));
        let mut stacked = cooperative::Vector12::zeros();
        stacked
            .fixed_rows_mut::<6>(0)
            .copy_from(&tick.truth.wrench[0]);
        stacked
            .fixed_rows_mut::<6>(6)
            .copy_from(&tick.truth.wrench[1]);
        let ext = cooperative::grasp_matrix::external_wrench(&grasp, &stacked);
        let int = tick.internal_world.pair();
        let planar = |w: &[f64]| {
            let p = plane.wrench(
                &Vector3::from_column_slice(&w[..3]),
                &Vector3::from_column_slice(&w[3..6]),
            );
            PlanarWrench {
                f_x: p.x,
                f_y: p.y,
                mu_z: p.z,
            }
        };
        let tel = tick.telemetry;
        let measured = |w: &[f64]| {
            if tel.space == control::TelemetrySpace::Planar {
                PlanarWrench {
                    f_x: w[0],
                    f_y: w[1],
                    mu_z: w[2],
                }
            } else {
                planar(w)
            }
        };
        let msg = ObjectWrenches {
            frame_id: "world".into(),
            point: "object".into(),
            internal: Wrench::new(
                int.fixed_rows::<3>(0).into_owned(),
                int.fixed_rows::<3>(3).into_owned(),
            ),
            external: Wrench::new(
                ext.fixed_rows::<3>(0).into_owned(),
                ext.fixed_rows::<3>(3).into_owned(),
            ),
            planar_frame_id: "planar".into(),
            internal_planar: planar(int.as_slice()),
            measured_internal_planar: measured(&tel.internal_wrench),
            measured_external_planar: measured(&tel.external_wrench),
        };
        log_json(&self.object, &mut self.buf, &msg, ns);
    }

    /// More arms' `/object/wrench`: every arm's excess at the centroid of the grasps (W), true
    /// (the tick's internal components) and as the controller measured it, and the resultant.
    fn log_object_excesses(&mut self, tick: &Tick, ns: u64) {
        let truth = tick.truth;
        let c = centroid(&truth.ee);
        let external = (truth.ee.iter().zip(&truth.wrench)).fold(Vector6::zeros(), |s, (x, h)| {
            s + cooperative::virtual_stick::stick_wrench(&(x.translation.vector - c), h)
        });
        let wrench = |w: &Vector6<f64>| {
            Wrench::new(
                w.fixed_rows::<3>(0).into_owned(),
                w.fixed_rows::<3>(3).into_owned(),
            )
        };
        let arms = truth.ee.len();
        // Arms 1 … K's excesses of the internal components `int` (arm 2's six, then arm 3's, …).
        let excesses = |int: &[f64]| {
            let of = |k: usize| {
                (int.get(6 * (k - 2)..6 * (k - 1)))
                    .map_or_else(Vector6::zeros, Vector6::from_column_slice)
            };
            let first = -(2..=arms).map(of).sum::<Vector6<f64>>();
            (std::iter::once(first).chain((2..=arms).map(of)))
                .map(|w| wrench(&w))
                .collect()
        };
        let tel = tick.telemetry;
        let msg = ObjectExcesses {
            frame_id: "world".into(),
            point: "object".into(),
            external: wrench(&external),
            measured_external: wrench(&Vector6::from_column_slice(&tel.external_wrench)),
            excess: PerArm::new("", excesses(&tick.internal_world)),
            measured_excess: PerArm::new("measured_", excesses(&tel.internal_wrench)),
        };
        log_json(&self.object, &mut self.buf, &msg, ns);
    }

    fn log_errors(&mut self, tick: &Tick, ns: u64) {
        let tel = tick.telemetry;
        let e = &tel.task_error;
        let pose_error = |p: Vec3, o: Vec3| PoseError {
            position_norm: (p.x * p.x + p.y * p.y + p.z * p.z).sqrt(),
            orientation_norm: (o.x * o.x + o.y * o.y + o.z * o.z).sqrt(),
            position: p,
            orientation: o,
        };
        let (frame, absolute, relative) = if tel.space == control::TelemetrySpace::Spatial {
            (
                "world",
                pose_error(Vec3::from_slice(&e[0..3]), Vec3::from_slice(&e[3..6])),
                pose_error(Vec3::from_slice(&e[6..9]), Vec3::from_slice(&e[9..12])),
            )
        } else {
            let planar = |s: &[f64]| {
                pose_error(
                    Vec3 {
                        x: s[0],
                        y: s[1],
                        z: 0.0,
                    },
                    Vec3 {
                        x: 0.0,
                        y: 0.0,
                        z: s[2],
                    },
                )
            };
            ("planar", planar(&e[0..3]), planar(&e[3..6]))
        };
        let joint_norm = |k: usize| {
            tel.joint_error[k][..tel.dofs[k]]
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt()
        };
        let arms = tick.truth.q.len();
        let joint_norm = PerArm::new("joint_norm_", (0..arms).map(joint_norm).collect());
        if self.plane.is_some() {
            let msg = TrackingErrors {
                frame_id: frame.into(),
                absolute,
                relative,
                joint_norm,
            };
            log_json(&self.errors, &mut self.buf, &msg, ns);
        } else {
            // `[e_a, e_r,2, …, e_r,K]` of the spatial laws, W.
            let six = |k: usize| {
                pose_error(
                    Vec3::from_slice(&e[6 * k..6 * k + 3]),
                    Vec3::from_slice(&e[6 * k + 3..6 * k + 6]),
                )
            };
            let msg = CooperativeErrors {
                frame_id: "world".into(),
                absolute: six(0),
                relative: PerArm {
                    prefix: "relative_",
                    first: 2,
                    values: (1..arms).map(six).collect(),
                },
                joint_norm,
            };
            log_json(&self.errors, &mut self.buf, &msg, ns);
        }
        let arm = |k: usize| ArmController {
            sigma_min: tel.sigma_min[k],
            sigma_estimate_min: tel.sigma_estimate[k][0],
            sigma_estimate_next: tel.sigma_estimate[k][1],
            damping: tel.damping[k],
            torque_saturations: tick.truth.torque_saturations[k],
        };
        let msg = ControllerOutputs {
            arms: PerArm::new("", (0..arms).map(arm).collect()),
            manipulability: tel.manipulability,
        };
        log_json(&self.controller, &mut self.buf, &msg, ns);
        let (Some(r), Some(channel)) = (tick.reference, &self.reference) else {
            return;
        };
        let msg = Reference {
            frame_id: "planar".into(),
            absolute: PlanarVariables {
                x: r.p_a.x,
                y: r.p_a.y,
                theta: r.theta_a,
            },
            relative: PlanarVariables {
                x: r.p_r.x,
                y: r.p_r.y,
                theta: r.theta_r,
            },
        };
        log_json(channel, &mut self.buf, &msg, ns);
    }
}

/// The centroid of the end-effector origins (W).
fn centroid(ee: &[Isometry3<f64>]) -> Vector3<f64> {
    ee.iter()
        .map(|x| x.translation.vector)
        .sum::<Vector3<f64>>()
        / ee.len() as f64
}

impl Drop for Logbook {
    fn drop(&mut self) {
        // An unfinished log (an error elsewhere) is still closed properly.
        let _ = self.close();
    }
}

fn log_json<T: Serialize>(ch: &RawChannel, buf: &mut Vec<u8>, msg: &T, ns: u64) {
    buf.clear();
    serde_json::to_writer(&mut *buf, msg).expect("plain numbers and strings serialise");
    ch.log_with_meta(buf, PartialMetadata::with_log_time(ns));
}

fn cell_json(cell: &Cell, plane: Option<&cooperative::planar::PlanarFrame>) -> serde_json::Value {
    let arms: Vec<_> = cell
        .arms
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let (r, p, y) = a.base.rotation.euler_angles();
            let t = a.base.translation.vector;
            let braked: serde_json::Map<_, _> = a
                .braked
                .iter()
                .map(|&(i, v)| (a.model.joints[i].name.clone(), serde_json::json!(v)))
                .collect();
            serde_json::json!({
                "name": a.name,
                "prefix": urdf::prefix(k),
                "model": a.model.name,
                "urdf": a.urdf.file_name().map(|n| n.to_string_lossy().into_owned()),
                "base": { "xyz": [t.x, t.y, t.z], "rpy": [r, p, y] },
                "ee_frame": a.model.frames[a.ee_frame].name,
                "braked": braked,
            })
        })
        .collect();
    match plane {
        Some(p) => serde_json::json!({
            "arms": arms,
            "planar": {
                "origin": [p.origin().x, p.origin().y, p.origin().z],
                "x": [p.x_axis().x, p.x_axis().y, p.x_axis().z],
                "y": [p.y_axis().x, p.y_axis().y, p.y_axis().z],
            },
        }),
        None => serde_json::json!({ "arms": arms }),
    }
}

/// A variant's log as the command line drives it: opened before the run, fed from the tick
/// callback (which cannot fail), finished after. The first error stops the logging and is
/// reported by [`VariantLog::finish`].
pub struct VariantLog {
    path: PathBuf,
    log: Option<Logbook>,
    error: Option<LogError>,
}

impl VariantLog {
    /// The log of variant `info.variant` in `dir`: `<dir>/<variant>.mcap`.
    pub fn open(dir: &Path, info: &LogInfo) -> Self {
        let path = dir.join(Self::file_name(info.variant.name()));
        match Logbook::create(&path, info) {
            Ok(log) => Self {
                path,
                log: Some(log),
                error: None,
            },
            Err(e) => Self {
                path,
                log: None,
                error: Some(e),
            },
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file name of variant `variant`'s log: `<variant>.mcap`, a path separator in the name
    /// made `_`.
    pub fn file_name(variant: &str) -> String {
        let name: String = (variant.chars())
            .map(|c| if c == '/' || c == '\\' { '_' } else { c })
            .collect();
        format!("{name}.mcap")
    }

    /// Logs `tick`; `Break` once writing the log failed (it then takes no more ticks and
    /// [`Self::finish`] says why): a run observed through it stops there.
    pub fn tick_or_stop(&mut self, tick: &Tick) -> ControlFlow<()> {
        self.tick(tick);
        if self.error.is_some() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    /// The log, or why it could not be created (for a caller that refuses to run without it).
    pub fn opened(self) -> Result<Self, LogError> {
        match self.error {
            Some(e) if self.log.is_none() => Err(e),
            _ => Ok(self),
        }
    }

    /// The open log, if no error stopped it.
    pub fn logbook(&self) -> Option<&Logbook> {
        self.log.as_ref()
    }

    /// Starts a live view of this log on `127.0.0.1:port`; the bound port.
    pub fn serve_live(&mut self, port: u16, realtime: bool) -> Result<u16, LogError> {
        match &mut self.log {
            Some(log) => log.serve_live("127.0.0.1", port, realtime),
            None => Err(LogError::Stopped(
                self.error
                    .as_ref()
                    .map_or_else(String::new, ToString::to_string),
            )),
        }
    }

    pub fn tick(&mut self, tick: &Tick) {
        if let Some(log) = &mut self.log
            && let Err(e) = log.tick(tick)
        {
            self.error = Some(e);
            self.log = None;
        }
    }

    /// Closes the log; the path written, or the first error.
    pub fn finish(mut self) -> Result<PathBuf, LogError> {
        if let Some(log) = self.log.take()
            && let Err(e) = log.finish()
        {
            self.error.get_or_insert(e);
        }
        match self.error {
            None => Ok(self.path),
            Some(e) => Err(e),
        }
    }
}
