//! Logs of short runs read back with the `mcap` crate: topics, schemas, counts, times, JSON
//! schemas, the URDF against `/tf`, the transforms against the plant's poses, determinism and
//! streaming of cut files.

use std::path::{Path, PathBuf};

use foxglove::Decode;
use foxglove::schemas::{FrameTransforms, Pose, SceneEntity, SceneUpdate, Vector3 as FgVector3};
use logbook::verify::{check, scan};
use logbook::{LogInfo, Logbook};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use scenario::Scenario;
use scenario::run::Tick;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("logbook-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `variant` of compress-5mm for `duration` s into `path`; the number of ticks and the
/// end-effector poses at the last tick.
fn log_run(variant: &str, duration: f64, path: &Path) -> (u64, Vec<Isometry3<f64>>) {
    let mut ee = Vec::new();
    let ticks = log_scenario("compress-5mm", variant, duration, path, &mut |t| {
        ee.clone_from(&t.truth.ee);
    });
    (ticks, ee)
}

/// Runs `variant` of `scenario` for `duration` s into `path`, `on_tick` seeing every tick
/// after the log; the number of ticks.
fn log_scenario(
    scenario: &str,
    variant: &str,
    duration: f64,
    path: &Path,
    on_tick: &mut dyn FnMut(&Tick),
) -> u64 {
    log_scenario_with(scenario, variant, duration, &[], path, on_tick).0
}

/// [`log_scenario`] with the settings `sets` (`--set`'s) too; the ticks and the log's size bound
/// for them (`logbook::log_size`, what the runner checks the free space against).
fn log_scenario_with(
    scenario: &str,
    variant: &str,
    duration: f64,
    sets: &[&str],
    path: &Path,
    on_tick: &mut dyn FnMut(&Tick),
) -> (u64, u64) {
    let file = root().join(format!("scenarios/{scenario}.toml"));
    let sets: Vec<String> = [
        format!("duration={duration}"),
        format!("steady_state_window={duration}"),
    ]
    .into_iter()
    .chain(sets.iter().map(|s| s.to_string()))
    .collect();
    let scenario = Scenario::from_file(&file, &sets).unwrap();
    let spec = scenario.runs.iter().find(|r| r.name == variant).unwrap();
    let compiled = scenario::Variant::compile(spec, &file, &root().join("models")).unwrap();
    let info = LogInfo {
        scenario: &scenario.name,
        variant: &compiled,
        parameters: serde_json::json!({ "test": true }),
    };
    let mut log = Logbook::create(path, &info).unwrap();
    scenario::run::run_variant(&compiled, None, &mut |t| {
        log.tick(t).unwrap();
        on_tick(t);
    })
    .unwrap();
    let ticks = log.ticks();
    log.finish().unwrap();
    (ticks, logbook::log_size(&info).unwrap().bound(ticks))
}

#[test]
fn logs_read_back_complete_and_valid() {
    let dir = scratch("valid");
    for variant in ["joint-a05-loop", "operational-a1-rigid"] {
        let path = dir.join(format!("{variant}.mcap"));
        let (ticks, _) = log_run(variant, 0.3, &path);
        assert_eq!(ticks, 150);
        let s = scan(&std::fs::read(&path).unwrap());
        let problems = check(&s, ticks, 2);
        assert!(problems.is_empty(), "{variant}: {problems:#?}");
        // 2 + 8 + 9 URDF joints (world→bases, arm1's and arm2's) + planar + object.
        assert_eq!(s.tf_transforms, 21);
        assert!(s.tf_frames.contains("arm2_link7") && s.tf_frames.contains("world"));
        assert!(s.attachments.contains_key("compress-5mm.toml"));
        assert!(s.attachments.contains_key("cell.toml"));
        let run = &s.metadata["run"];
        assert_eq!(run["variant"], variant);
        assert_eq!(run["scenario"], "compress-5mm");
        // The variant as read, as JSON (not Rust's debug text).
        let spec: serde_json::Value = serde_json::from_str(&run["spec"]).unwrap();
        assert_eq!(spec["name"], variant);
        assert!(spec["controller"]["alpha"].is_number());
    }
}

/// Composes `/tf` from `world` to `frame` in one FrameTransforms message.
fn pose_in_world(tf: &FrameTransforms, frame: &str) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    let mut f = frame.to_string();
    while f != "world" {
        let t = tf
            .transforms
            .iter()
            .find(|t| t.child_frame_id == f)
            .unwrap_or_else(|| panic!("no parent of {f}"));
        let (p, q) = (t.translation.unwrap(), t.rotation.unwrap());
        let local = Isometry3::from_parts(
            Translation3::new(p.x, p.y, p.z),
            UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)),
        );
        pose = local * pose;
        f = t.parent_frame_id.clone();
    }
    pose
}

#[test]
fn tf_reproduces_the_plants_end_effector_poses() {
    let dir = scratch("tf");
    let path = dir.join("joint-a1.mcap");
    let (_, ee) = log_run("joint-a1", 0.2, &path);
    let bytes = std::fs::read(&path).unwrap();
    let last = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/tf")
        .last()
        .unwrap();
    let tf = FrameTransforms::decode(&last.data[..]).unwrap();
    for (k, want) in ee.iter().enumerate() {
        let got = pose_in_world(&tf, &format!("arm{}_ee", k + 1));
        let dp = (got.translation.vector - want.translation.vector).norm();
        let dr = got.rotation.angle_to(&want.rotation);
        assert!(dp < 1e-9 && dr < 1e-9, "arm{}: {dp:e} m, {dr:e} rad", k + 1);
    }
    // The object frame sits at the midpoint of the end effectors.
    let c = pose_in_world(&tf, "object").translation.vector;
    let mid = 0.5 * (ee[0].translation.vector + ee[1].translation.vector);
    assert!((c - mid).norm() < 1e-12);
}

/// A whole-arm run (`arms = "whole"`: six revolute joints each, arm 2's slide braked): `/tf`
/// puts both end effectors where the plant has them after the arms left the plane, and every
/// one of the twelve joints carries its law's error.
#[test]
fn tf_reproduces_the_whole_arms_end_effector_poses() {
    let dir = scratch("tf-whole");
    let path = dir.join("joint-a05-loop.mcap");
    let mut ee = Vec::new();
    let mut errors = [[0.0; 6]; 2];
    log_scenario("spatial-squeeze", "joint-a05-loop", 1.0, &path, &mut |t| {
        ee.clone_from(&t.truth.ee);
        for (e, t) in errors.iter_mut().zip(&t.telemetry.joint_error) {
            e.copy_from_slice(&t[..6]);
        }
    });
    let bytes = std::fs::read(&path).unwrap();
    let last = |topic: &str| {
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(Result::unwrap)
            .filter(|m| m.channel.topic == topic)
            .last()
            .unwrap()
    };
    let tf = FrameTransforms::decode(&last("/tf").data[..]).unwrap();
    for (k, want) in ee.iter().enumerate() {
        let got = pose_in_world(&tf, &format!("arm{}_ee", k + 1));
        let dp = (got.translation.vector - want.translation.vector).norm();
        let dr = got.rotation.angle_to(&want.rotation);
        assert!(dp < 1e-9 && dr < 1e-9, "arm{}: {dp:e} m, {dr:e} rad", k + 1);
    }
    // Arm 2's joints as logged (its slide first, braked) carry the law's six errors.
    let joints: serde_json::Value = serde_json::from_slice(&last("/arm2/joints").data).unwrap();
    let logged: Vec<(bool, f64)> = joints
        .as_object()
        .unwrap()
        .values()
        .filter_map(|j| Some((j.get("braked")?.as_bool()?, j.get("error")?.as_f64()?)))
        .collect();
    assert_eq!(logged.iter().filter(|j| j.0).count(), 1, "{logged:?}");
    let mut free: Vec<f64> = logged.iter().filter(|j| !j.0).map(|j| j.1).collect();
    let mut want = errors[1].to_vec();
    free.sort_by(f64::total_cmp);
    want.sort_by(f64::total_cmp);
    assert_eq!(free, want);
    assert!(want.iter().all(|e| *e != 0.0), "{want:?}");
}

/// The `/scene` messages of the log at `path`, in order.
fn scenes(path: &Path) -> Vec<SceneUpdate> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/scene")
        .map(|m| SceneUpdate::decode(&m.data[..]).unwrap())
        .collect()
}

/// The `object` entity of a `/scene` message.
fn object_entity(scene: &SceneUpdate) -> &SceneEntity {
    scene.entities.iter().find(|e| e.id == "object").unwrap()
}

fn isometry(p: &Pose) -> Isometry3<f64> {
    let (t, q) = (p.position.unwrap(), p.orientation.unwrap());
    Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

fn size(v: Option<FgVector3>) -> [f64; 3] {
    let v = v.unwrap();
    [v.x, v.y, v.z]
}

#[test]
fn a_beam_run_draws_each_segment_at_the_plants_segment_frame() {
    let dir = scratch("beam");
    let path = dir.join("joint-a1.mcap");
    let mut frames = Vec::new();
    let ticks = log_scenario("compress-5mm-beam", "joint-a1", 0.1, &path, &mut |t| {
        frames.push(t.truth.object_segments.clone());
    });
    // The beam as the plant built it: the run's design between the end effectors at the start.
    let file = root().join("scenarios/compress-5mm-beam.toml");
    let scenario = Scenario::from_file(&file, &[]).unwrap();
    let spec = scenario.runs.iter().find(|r| r.name == "joint-a1").unwrap();
    let compiled = scenario::Variant::compile(spec, &file, &root().join("models")).unwrap();
    let start = &compiled.cell.start_config;
    let beam = spec
        .object
        .beam_design()
        .unwrap()
        .build(&start.ee[0], &start.ee[1])
        .unwrap();
    let n = beam.segments.len();
    let scenes = scenes(&path);
    assert_eq!(scenes.len() as u64, ticks);
    assert_eq!(frames.len() as u64, ticks);
    let mut kinds = [0; 2];
    for (scene, frames) in scenes.iter().zip(&frames) {
        assert_eq!(frames.len(), n, "the plant reports every segment");
        let object = object_entity(scene);
        assert_eq!(object.cubes.len() + object.cylinders.len(), n);
        let (mut cubes, mut cylinders) = (object.cubes.iter(), object.cylinders.iter());
        for (i, frame) in frames.iter().enumerate() {
            let (a, b) = beam.segment_span(i);
            let mid = 0.5 * (a + b);
            // On the span's centre, in the segment's axes (x along the beam).
            let want = frame * Translation3::new(mid - beam.segments[i].com, 0.0, 0.0);
            let (pose, got_size, want_size, axis) = match beam.section_at(mid) {
                beam::Section::Rectangle { width, height } => {
                    kinds[0] += 1;
                    let c = cubes.next().unwrap();
                    (c.pose, c.size, [b - a, width, height], Vector3::x())
                }
                beam::Section::Circle { diameter } => {
                    kinds[1] += 1;
                    let c = cylinders.next().unwrap();
                    // A cylinder's axis is its z.
                    (c.pose, c.size, [diameter, diameter, b - a], Vector3::z())
                }
            };
            let got = isometry(&pose.unwrap());
            let dp = (got.translation.vector - want.translation.vector).norm();
            let da = (got.rotation * axis - want.rotation * Vector3::x()).norm();
            assert!(dp < 1e-12 && da < 1e-12, "segment {i}: {dp:e} m, {da:e}");
            if axis == Vector3::x() {
                assert!(got.rotation.angle_to(&want.rotation) < 1e-12, "segment {i}");
            }
            assert_eq!(size(got_size), want_size, "segment {i}");
        }
    }
    // The thesis' object: bars and clamp (boxes) between round flanges (cylinders).
    assert!(kinds[0] > 0 && kinds[1] > 0, "{kinds:?}");
}

#[test]
fn other_objects_keep_their_one_box_between_the_end_effectors() {
    let dir = scratch("box");
    let path = dir.join("joint-a1.mcap");
    let mut ees = Vec::new();
    log_scenario("compress-5mm", "joint-a1", 0.1, &path, &mut |t| {
        assert!(t.truth.object_segments.is_empty());
        ees.push(t.truth.ee.clone());
    });
    let scenes = scenes(&path);
    assert_eq!(scenes.len(), ees.len());
    // Nothing of a contact grasp's: no `/grasp/pads`, no pads, points or cones.
    let s = scan(&std::fs::read(&path).unwrap());
    assert!(!s.topics.contains_key(logbook::contact::GRASP_TOPIC));
    for (scene, ee) in scenes.iter().zip(&ees) {
        let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, ["object", logbook::FORCE_ARROWS]);
        let object = object_entity(scene);
        assert!(object.cylinders.is_empty() && object.cubes.len() == 1);
        let cube = &object.cubes[0];
        let (p1, p2) = (ee[0].translation.vector, ee[1].translation.vector);
        let got = isometry(&cube.pose.unwrap());
        assert!((got.translation.vector - 0.5 * (p1 + p2)).norm() < 1e-12);
        assert!((got.rotation * Vector3::z() - (p2 - p1).normalize()).norm() < 1e-12);
        assert_eq!(size(cube.size), [0.08, 0.08, (p2 - p1).norm()]);
        let c = cube.color.unwrap();
        assert_eq!([c.r, c.g, c.b, c.a], [0.2, 0.5, 0.9, 0.7]);
    }
}

#[test]
fn the_same_run_gives_byte_identical_logs() {
    let dir = scratch("same");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    log_run("operational-a05-loop", 0.2, &a);
    log_run("operational-a05-loop", 0.2, &b);
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
}

#[test]
fn a_cut_log_streams_up_to_the_cut() {
    let dir = scratch("cut");
    let path = dir.join("joint-a1.mcap");
    let (ticks, _) = log_run("joint-a1", 0.5, &path);
    let bytes = std::fs::read(&path).unwrap();
    let full = scan(&bytes).topics["/tf"].count;
    assert_eq!(full, ticks);
    let mut last = 0;
    for frac in [0.35, 0.5, 0.7, 0.9, 0.999] {
        let cut = &bytes[..(bytes.len() as f64 * frac) as usize];
        let s = scan(cut);
        let tf = s.topics.get("/tf").map_or(0, |t| t.count);
        assert!(tf > 0 && tf <= full, "{frac}: {tf}");
        assert!(tf >= last, "more of the file, no fewer messages");
        last = tf;
        // A cut inside a chunk still yields its first messages (the decoder streams), so the
        // last tick may be partial: every tick topic is within one message of /tf.
        for t in logbook::tick_topics(2) {
            let n = s.topics[&t].count;
            assert!(n + 1 >= tf && n <= tf, "{frac}: {t}: {n} vs {tf}");
        }
        assert!(s.robot_description.is_some());
        assert!(s.summary_messages.is_none());
    }
}

/// Every field a shipped layout plots is a number in a log of its cell, and every topic its 3D
/// panel shows is in that log: `foxglove/layout.json` on the thesis' cell (whose URDFs have no
/// meshes: `/robot_meshes`, which only cells with meshes write, is the one topic it may miss),
/// `foxglove/panda-layout.json` on the Pandas', `foxglove/mixed-layout.json` on the Panda and the
/// UR5, `foxglove/three-arm-layout.json` and `foxglove/four-arm-layout.json` on the cells of
/// three and four SMART-3 S (no meshes either), `foxglove/grasp-layout.json` on lift-box.
#[test]
fn the_shipped_layouts_plot_fields_that_their_logs_have() {
    let four = ["cell=\"four-arm-cell.toml\""];
    for (layout, scenario, variant, sets, optional) in [
        (
            "foxglove/layout.json",
            "compress-5mm",
            "joint-a1-loop",
            &[][..],
            &["/robot_meshes"][..],
        ),
        (
            "foxglove/panda-layout.json",
            "panda-squeeze",
            "joint-a05-loop",
            &[][..],
            &[][..],
        ),
        (
            "foxglove/mixed-layout.json",
            "mixed-squeeze",
            "joint-a05-loop",
            &[][..],
            &[][..],
        ),
        (
            "foxglove/three-arm-layout.json",
            "three-arm-squeeze",
            "joint-a05-loop",
            &[][..],
            &["/robot_meshes"][..],
        ),
        (
            "foxglove/four-arm-layout.json",
            "three-arm-squeeze",
            "joint-a05-loop",
            &four[..],
            &["/robot_meshes"][..],
        ),
        (
            "foxglove/grasp-layout.json",
            "lift-box",
            "a1-mu03",
            &[][..],
            &["/robot_meshes"][..],
        ),
    ] {
        let name = Path::new(layout).file_stem().unwrap().to_string_lossy();
        let layout: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(root().join(layout)).unwrap()).unwrap();
        let dir = scratch(&format!("layout-{name}"));
        let path = dir.join(format!("{variant}.mcap"));
        log_scenario_with(scenario, variant, 0.1, sets, &path, &mut |_| {});
        let bytes = std::fs::read(&path).unwrap();
        let mut first = std::collections::BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            first
                .entry(m.channel.topic.clone())
                .or_insert(m.data.into_owned());
        }
        let config = layout["configById"].as_object().unwrap();
        let mut plotted = 0;
        for (id, panel) in config {
            if id.starts_with("Plot!") {
                for p in panel["paths"].as_array().unwrap() {
                    let value = p["value"].as_str().unwrap();
                    let (topic, fields) = value.split_once('.').unwrap();
                    let msg: serde_json::Value = serde_json::from_slice(&first[topic]).unwrap();
                    let mut x = &msg;
                    for f in fields.split('.') {
                        x = &x[f];
                    }
                    assert!(x.is_number(), "{scenario} {id}: {value} is {x}");
                    plotted += 1;
                }
            }
            if id.starts_with("3D!") {
                for layer in panel["layers"].as_object().unwrap().values() {
                    if layer["layerId"] == "foxglove.Urdf" {
                        assert!(first.contains_key(layer["topic"].as_str().unwrap()));
                    }
                }
                for topic in panel["topics"].as_object().unwrap().keys() {
                    assert!(
                        first.contains_key(topic) || optional.contains(&topic.as_str()),
                        "{scenario} {id}: {topic}"
                    );
                }
            }
        }
        assert!(plotted >= 10);
        assert_eq!(
            first.contains_key("/robot_meshes"),
            optional.is_empty(),
            "{scenario}"
        );
    }
}

/// The messages of `topic` in the log `bytes`, in order, as JSON.
fn json_messages(bytes: &[u8], topic: &str) -> Vec<serde_json::Value> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == topic)
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect()
}

/// `[f; μ]` of a logged `Wrench`.
fn six(w: &serde_json::Value) -> [f64; 6] {
    let v = |part: &str, axis: &str| w[part][axis].as_f64().unwrap();
    [
        v("force", "x"),
        v("force", "y"),
        v("force", "z"),
        v("torque", "x"),
        v("torque", "y"),
        v("torque", "z"),
    ]
}

/// A short run of three arms, and of four (the three-arm scenario on the four-arm cell), writes
/// a complete, valid log: the topics of `tick_topics(K)` (no `/reference`: no plane) and the
/// once-only ones, every arm's joints and wrench, every arm's links on `/tf` with `object` at
/// the centroid of the grasps, one bar per grasp and one arrow per arm on `/scene`; the
/// `/object/wrench` excesses of arms 2 … K at every tick equal to the tick's internal
/// components, arm 1's minus their sum; and the size bound holds.
#[test]
fn logs_of_three_and_four_arms_hold_every_arm_and_every_internal_component() {
    let dir = scratch("n-arms");
    let four = ["cell=\"four-arm-cell.toml\""];
    for (arms, sets) in [(3, &[][..]), (4, &four[..])] {
        let path = dir.join(format!("arms{arms}.mcap"));
        let mut internal = Vec::new();
        let mut ee = Vec::new();
        let (ticks, bound) = log_scenario_with(
            "three-arm-squeeze",
            "joint-a05-loop",
            0.2,
            sets,
            &path,
            &mut |t| {
                internal.push(t.internal_world.to_vec());
                ee.clone_from(&t.truth.ee);
            },
        );
        assert_eq!(ticks, 100);
        let bytes = std::fs::read(&path).unwrap();
        assert!(
            bytes.len() as u64 <= bound,
            "{arms} arms: {} > {bound}",
            bytes.len()
        );
        let s = scan(&bytes);
        let problems = check(&s, ticks, arms);
        assert!(problems.is_empty(), "{arms} arms: {problems:#?}");
        let want: std::collections::BTreeSet<String> = (logbook::tick_topics(arms).into_iter())
            .chain(logbook::ONCE_TOPICS.iter().map(|t| t.to_string()))
            .collect();
        let got: std::collections::BTreeSet<String> = s.topics.keys().cloned().collect();
        assert_eq!(got, want, "{arms} arms");
        assert!(!got.contains("/reference"));
        assert_eq!(
            s.topics["/object/wrench"].schema_name,
            "testbed.ObjectExcesses"
        );
        assert_eq!(s.topics["/errors"].schema_name, "testbed.CooperativeErrors");
        // Every arm drawn (its links on /tf) and its six joints logged, every tick.
        for k in 1..=arms {
            assert!(s.tf_frames.contains(&format!("arm{k}_ee")), "arm{k}");
            assert_eq!(s.topics[&format!("/arm{k}/joints")].count, ticks);
            assert_eq!(s.topics[&format!("/arm{k}/wrench")].count, ticks);
            let joints = json_messages(&bytes, &format!("/arm{k}/joints"));
            let names: Vec<&String> = joints[0].as_object().unwrap().keys().collect();
            assert_eq!(names.len(), 6, "arm{k}: {names:?}");
        }
        assert!(!s.tf_frames.contains("planar"));
        // The excesses, tick by tick: arms 2 … K's are the internal components, arm 1's minus
        // their sum; every arm's errors and joint norms are there.
        let object = json_messages(&bytes, "/object/wrench");
        assert_eq!(object.len(), internal.len());
        let mut largest = 0.0_f64;
        for (msg, int) in object.iter().zip(&internal) {
            assert_eq!(int.len(), 6 * (arms - 1));
            assert_eq!(
                (&msg["frame_id"], &msg["point"]),
                (&"world".into(), &"object".into())
            );
            let mut sum = [0.0; 6];
            for k in 2..=arms {
                let got = six(&msg[format!("arm{k}")]);
                assert_eq!(got[..], int[6 * (k - 2)..6 * (k - 1)], "arm{k}");
                for (s, g) in sum.iter_mut().zip(got) {
                    *s += g;
                }
                six(&msg[format!("measured_arm{k}")]);
            }
            let first = six(&msg["arm1"]);
            for (f, s) in first.iter().zip(sum) {
                assert!(
                    (f + s).abs() <= 1e-12 * s.abs().max(1.0),
                    "arm1 {first:?}, sum {sum:?}"
                );
            }
            largest = largest.max(int.iter().fold(0.0, |m, x| m.max(x.abs())));
        }
        assert!(
            largest > 0.1,
            "{arms} arms: the squeeze loads the object ({largest} N)"
        );
        let errors = json_messages(&bytes, "/errors");
        let last = errors.last().unwrap();
        assert!(last["relative_arm1"].is_null());
        for k in 1..=arms {
            assert!(last[format!("joint_norm_arm{k}")].is_number(), "arm{k}");
            if k > 1 {
                assert!(last[format!("relative_arm{k}")]["position_norm"].is_number());
            }
        }
        // The object frame at the centroid of the last tick's grasps; one bar per grasp from it
        // and one arrow per arm on /scene.
        let last_tf = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(Result::unwrap)
            .filter(|m| m.channel.topic == "/tf")
            .last()
            .unwrap();
        let tf = FrameTransforms::decode(&last_tf.data[..]).unwrap();
        let c = pose_in_world(&tf, "object").translation.vector;
        let centroid = ee
            .iter()
            .map(|x| x.translation.vector)
            .sum::<Vector3<f64>>()
            / arms as f64;
        assert!((c - centroid).norm() < 1e-12);
        for (k, x) in ee.iter().enumerate() {
            let got = pose_in_world(&tf, &format!("arm{}_ee", k + 1));
            assert!((got.translation.vector - x.translation.vector).norm() < 1e-9);
        }
        let scene = scenes(&path).pop().unwrap();
        let bars = &object_entity(&scene).cubes;
        assert_eq!(bars.len(), arms);
        for (bar, x) in bars.iter().zip(&ee) {
            let p = x.translation.vector;
            let got = isometry(&bar.pose.unwrap());
            assert!((got.translation.vector - 0.5 * (p + centroid)).norm() < 1e-12);
            assert!((got.rotation * Vector3::z() - (centroid - p).normalize()).norm() < 1e-12);
            assert_eq!(size(bar.size)[2], (centroid - p).norm());
        }
        let arrows = scene
            .entities
            .iter()
            .find(|e| e.id == logbook::FORCE_ARROWS)
            .unwrap();
        assert_eq!(arrows.arrows.len(), arms);
    }
}

/// A contact grasp's log (lift-box, the box squeezed on its table): `/scene` draws the box of
/// its dimensions at the plant's pose, the pads where the plant has them, a sphere and an arrow
/// of 1 cm per 10 N per contact point, and a cone of half-angle atan μ at each touching pad's
/// centre about its normal; `/grasp/pads` holds the plant's pad readings every tick; the log is
/// valid and within its bound. A welded object's log has none of it (`other_objects_…` above
/// checks its one box).
#[test]
fn a_contact_grasp_draws_its_box_pads_points_forces_and_cones() {
    let dir = scratch("contact");
    let path = dir.join("a1-mu03.mcap");
    let mut truths = Vec::new();
    let mut ees = Vec::new();
    let (ticks, bound) = log_scenario_with("lift-box", "a1-mu03", 0.2, &[], &path, &mut |t| {
        truths.push(t.truth.contact.clone().unwrap());
        ees.push(t.truth.ee.clone());
    });
    let bytes = std::fs::read(&path).unwrap();
    assert!(
        (bytes.len() as u64) < bound,
        "{} ≥ bound {bound}",
        bytes.len()
    );
    let s = scan(&bytes);
    let problems = check(&s, ticks, 2);
    assert!(problems.is_empty(), "{problems:#?}");
    assert_eq!(s.topics["/grasp/pads"].schema_name, "testbed.GraspPads");
    // The object as the plants build it: pads 1 and 2 on the end effectors, 3 the table.
    let file = root().join("scenarios/lift-box.toml");
    let scenario = Scenario::from_file(&file, &[]).unwrap();
    let spec = scenario.runs.iter().find(|r| r.name == "a1-mu03").unwrap();
    let compiled = scenario::Variant::compile(spec, &file, &root().join("models")).unwrap();
    let object = (spec.object)
        .contact_object(&compiled.cell.start_config.ee)
        .unwrap()
        .unwrap();
    let sim::contact::ObjectShape::Box { half_extents } = object.shape else {
        panic!("lift-box holds a box")
    };
    let mu: Vec<f64> = object.pads.iter().map(|p| p.friction).collect();
    assert_eq!(mu, [0.3, 0.3, 0.5]);
    let pads = json_messages(&bytes, "/grasp/pads");
    let scenes = scenes(&path);
    assert_eq!((scenes.len(), pads.len()), (truths.len(), truths.len()));
    let mut cones_seen = 0;
    for ((scene, msg), (truth, ee)) in scenes.iter().zip(&pads).zip(truths.iter().zip(&ees)) {
        let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "object",
                logbook::FORCE_ARROWS,
                "pads",
                "contact points",
                logbook::contact::CONTACT_FORCES,
                "friction cones"
            ]
        );
        let entity = |id: &str| scene.entities.iter().find(|e| e.id == id).unwrap();
        let cube = &entity("object").cubes[0];
        assert!(isometry(&cube.pose.unwrap()).translation.vector == truth.pose.translation.vector);
        assert_eq!(size(cube.size), <[f64; 3]>::from(half_extents * 2.0));
        let cubes = &entity("pads").cubes;
        assert_eq!(cubes.len(), 3);
        for (i, c) in cubes.iter().enumerate() {
            let want = object.pad_pose(i, ee);
            assert!(
                (isometry(&c.pose.unwrap()).translation.vector - want.translation.vector).norm()
                    < 1e-12
            );
            assert_eq!(
                size(c.size),
                <[f64; 3]>::from(object.pads[i].half_extents * 2.0)
            );
        }
        let (spheres, arrows) = (
            &entity("contact points").spheres,
            &entity(logbook::contact::CONTACT_FORCES).arrows,
        );
        assert_eq!(
            (spheres.len(), arrows.len()),
            (truth.points.len(), truth.points.len())
        );
        for (a, c) in arrows.iter().zip(&truth.points) {
            let f = (c.normal * c.normal_force + c.tangential_force).norm();
            assert!((a.shaft_length + a.head_length - 0.001 * f).abs() < 1e-12);
            let tail = isometry(&a.pose.unwrap());
            assert!((tail.translation.vector - c.point).norm() < 1e-12);
            // Along the force on the object: into it, from the pad.
            assert!((tail.rotation * Vector3::x()).dot(&c.normal) > 0.0);
        }
        let cones = &entity("friction cones").cylinders;
        let touching: Vec<usize> = (0..3).filter(|&i| truth.pads[i].in_contact).collect();
        assert_eq!(cones.len(), touching.len());
        for (cone, &i) in cones.iter().zip(&touching) {
            let [d, _, h] = size(cone.size);
            assert!(
                ((0.5 * d / h).atan() - mu[i].atan()).abs() < 1e-12,
                "pad {i}"
            );
            assert_eq!((cone.bottom_scale, cone.top_scale), (0.0, 1.0));
            let axis = isometry(&cone.pose.unwrap()).rotation * Vector3::z();
            assert!((axis - truth.pads[i].normal).norm() < 1e-12);
            cones_seen += 1;
        }
        for (i, r) in truth.pads.iter().enumerate() {
            let p = &msg[format!("pad{}", i + 1)];
            assert_eq!(p["in_contact"], r.in_contact);
            assert_eq!(p["normal_force"].as_f64().unwrap(), r.normal_force);
            assert_eq!(p["tangential_force"].as_f64().unwrap(), r.tangential_force);
            assert_eq!(p["slip"].as_f64().unwrap(), r.slip);
        }
        assert_eq!(
            msg["object"]["position"]["z"].as_f64().unwrap(),
            truth.pose.translation.z
        );
    }
    // The squeeze (a quintic over 1 s) presses both pads on the box by 0.2 s.
    let last = truths.last().unwrap();
    assert!(last.pads[0].in_contact && last.pads[1].in_contact);
    assert!(
        last.pads[0].normal_force > 1.0,
        "{}",
        last.pads[0].normal_force
    );
    assert!(cones_seen > ticks as usize);
}
