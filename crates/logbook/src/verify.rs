//! Reads a log back with the `mcap` crate and checks it: the tests' and `.ci`'s Rust half (the
//! independent half is `.ci/validate_logs.py`).
//!
//! [`scan`] streams the file as a reader of a growing or killed log would (it stops at the first
//! unreadable record), [`check`] lists what is wrong with a finished log.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use foxglove::Decode;
use foxglove::schemas::FrameTransforms;
use mcap::read::Options;
use mcap::records::Record;

use crate::{ONCE_TOPICS, tick_topics};

/// What one topic holds.
#[derive(Debug, Clone, Default)]
pub struct TopicScan {
    pub schema_name: String,
    pub schema_encoding: String,
    pub message_encoding: String,
    pub count: u64,
    pub first_time: u64,
    pub last_time: u64,
    /// Every log time greater than the previous one.
    pub strictly_increasing: bool,
    /// JSON messages that failed their schema (or did not parse), and the first reason.
    pub invalid: u64,
    pub first_invalid: Option<String>,
}

/// What a streaming read of a log found.
#[derive(Debug, Clone, Default)]
pub struct Scan {
    pub topics: BTreeMap<String, TopicScan>,
    pub messages: u64,
    /// The first record that could not be read (a truncated log ends with one).
    pub stream_error: Option<String>,
    /// The file's summary section: present and readable (a finished log).
    pub summary_messages: Option<u64>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub attachments: BTreeMap<String, Vec<u8>>,
    /// The first `/robot_description` message's `data`.
    pub robot_description: Option<String>,
    /// Child and parent frame ids of the first `/tf` message, and its number of transforms.
    pub tf_frames: BTreeSet<String>,
    pub tf_transforms: usize,
    /// `/tf` messages whose number of transforms differs from the first one's.
    pub tf_irregular: u64,
}

/// Streams `bytes` (a finished, growing or truncated log).
pub fn scan(bytes: &[u8]) -> Scan {
    let mut s = Scan::default();
    let mut validators: HashMap<String, Option<jsonschema::Validator>> = HashMap::new();
    match mcap::MessageStream::new_with_options(bytes, Options::IgnoreEndMagic.into()) {
        Err(e) => s.stream_error = Some(e.to_string()),
        Ok(stream) => {
            for m in stream {
                let m = match m {
                    Ok(m) => m,
                    Err(e) => {
                        s.stream_error = Some(e.to_string());
                        break;
                    }
                };
                s.messages += 1;
                let topic = m.channel.topic.clone();
                let t = s.topics.entry(topic.clone()).or_insert_with(|| TopicScan {
                    schema_name: m
                        .channel
                        .schema
                        .as_ref()
                        .map_or(String::new(), |x| x.name.clone()),
                    schema_encoding: m
                        .channel
                        .schema
                        .as_ref()
                        .map_or(String::new(), |x| x.encoding.clone()),
                    message_encoding: m.channel.message_encoding.clone(),
                    first_time: m.log_time,
                    strictly_increasing: true,
                    ..TopicScan::default()
                });
                if t.count > 0 && m.log_time <= t.last_time {
                    t.strictly_increasing = false;
                }
                t.count += 1;
                t.last_time = m.log_time;
                if t.message_encoding == "json" {
                    let validator = validators.entry(topic.clone()).or_insert_with(|| {
                        let schema = m.channel.schema.as_ref()?;
                        let v: serde_json::Value = serde_json::from_slice(&schema.data).ok()?;
                        jsonschema::validator_for(&v).ok()
                    });
                    let reason = match serde_json::from_slice::<serde_json::Value>(&m.data) {
                        Err(e) => Some(format!("not JSON: {e}")),
                        Ok(v) => match validator {
                            None => Some("the schema does not compile".to_string()),
                            Some(val) => val.validate(&v).err().map(|e| e.to_string()),
                        },
                    };
                    if let Some(r) = reason {
                        t.invalid += 1;
                        t.first_invalid.get_or_insert(r);
                    }
                    if topic == "/robot_description" && s.robot_description.is_none() {
                        s.robot_description = serde_json::from_slice::<serde_json::Value>(&m.data)
                            .ok()
                            .and_then(|v| v["data"].as_str().map(str::to_string));
                    }
                }
                if topic == "/tf" {
                    match FrameTransforms::decode(&m.data[..]) {
                        Ok(tf) if s.tf_frames.is_empty() => {
                            s.tf_transforms = tf.transforms.len();
                            for x in &tf.transforms {
                                s.tf_frames.insert(x.parent_frame_id.clone());
                                s.tf_frames.insert(x.child_frame_id.clone());
                            }
                        }
                        Ok(tf) => {
                            if tf.transforms.len() != s.tf_transforms {
                                s.tf_irregular += 1;
                            }
                        }
                        Err(_) => s.tf_irregular += 1,
                    }
                }
            }
        }
    }
    if let Ok(reader) =
        mcap::read::LinearReader::new_with_options(bytes, Options::IgnoreEndMagic.into())
    {
        for r in reader {
            match r {
                Ok(Record::Metadata(m)) => {
                    s.metadata.insert(m.name.clone(), m.metadata.clone());
                }
                Ok(Record::Attachment { header, data, .. }) => {
                    s.attachments.insert(header.name.clone(), data.into_owned());
                }
                Ok(_) => {}
                Err(_) => break,
            }
        }
    }
    if let Ok(Some(summary)) = mcap::Summary::read(bytes) {
        s.summary_messages = summary.stats.map(|st| st.message_count);
    }
    s
}

/// `N` of `/armN/{what}` (1 ≤ N ≤ `arms`), if `topic` is one.
fn arm_topic<'a>(topic: &'a str, what: &str, arms: usize) -> Option<&'a str> {
    topic
        .strip_prefix("/arm")?
        .strip_suffix(what)?
        .strip_suffix('/')
        .filter(|n| n.parse::<usize>().is_ok_and(|n| (1..=arms).contains(&n)))
}

/// Expected schema of each topic of a log of `arms` arms: (name, schema encoding, message
/// encoding). More than two arms have their own `/object/wrench` and `/errors` and no
/// `/reference`.
pub fn expected_schema(topic: &str, arms: usize) -> Option<(String, &'static str, &'static str)> {
    if let Some(arm) = arm_topic(topic, "joints", arms) {
        return Some((format!("testbed.ArmJoints.arm{arm}"), "jsonschema", "json"));
    }
    let two = arms == 2;
    let name = match topic {
        _ if arm_topic(topic, "wrench", arms).is_some() => "testbed.SensorWrench",
        "/robot_description" => "std_msgs/msg/String",
        "/parameters" => "testbed.RunParameters",
        "/object/wrench" if two => "testbed.ObjectWrenches",
        "/object/wrench" => "testbed.ObjectExcesses",
        "/errors" if two => "testbed.TrackingErrors",
        "/errors" => "testbed.CooperativeErrors",
        "/controller" => "testbed.ControllerOutputs",
        "/reference" if two => "testbed.Reference",
        crate::contact::GRASP_TOPIC => "testbed.GraspPads",
        "/tf" => return Some(("foxglove.FrameTransforms".into(), "protobuf", "protobuf")),
        "/scene" => return Some(("foxglove.SceneUpdate".into(), "protobuf", "protobuf")),
        _ => return None,
    };
    Some((name.into(), "jsonschema", "json"))
}

/// Frames on `/tf` that are not links of the robot, with two arms (in the order written).
pub const EXTRA_FRAMES: &[&str] = &["planar", "object"];

/// Frames on `/tf` that are not links of the robot of `arms` arms, in the order written: two
/// arms' [`EXTRA_FRAMES`], more arms' `object` alone (they have no plane).
pub fn extra_frames(arms: usize) -> &'static [&'static str] {
    if arms == 2 { EXTRA_FRAMES } else { &["object"] }
}

/// What is wrong with a finished log of `ticks` control ticks of a cell of `arms` arms
/// (empty: nothing). A log with `/grasp/pads` (a contact grasp's) must have it every tick.
pub fn check(s: &Scan, ticks: u64, arms: usize) -> Vec<String> {
    let mut bad = Vec::new();
    if let Some(e) = &s.stream_error {
        bad.push(format!("stream: {e}"));
    }
    let mut per_tick = tick_topics(arms);
    let grasp = crate::contact::GRASP_TOPIC;
    if s.topics.contains_key(grasp) {
        per_tick.push(grasp.to_string());
    }
    let once: Vec<String> = ONCE_TOPICS.iter().map(|t| t.to_string()).collect();
    for topic in per_tick.iter().chain(&once) {
        let want = if per_tick.contains(topic) { ticks } else { 1 };
        let Some(t) = s.topics.get(topic) else {
            bad.push(format!("{topic}: missing"));
            continue;
        };
        if t.count != want {
            bad.push(format!("{topic}: {} messages, expected {want}", t.count));
        }
        if !t.strictly_increasing {
            bad.push(format!("{topic}: log times not increasing"));
        }
        if let Some((name, enc, msg)) = expected_schema(topic, arms)
            && (
                t.schema_name.as_str(),
                t.schema_encoding.as_str(),
                t.message_encoding.as_str(),
            ) != (name.as_str(), enc, msg)
        {
            bad.push(format!(
                "{topic}: schema {} ({}, {}), expected {name} ({enc}, {msg})",
                t.schema_name, t.schema_encoding, t.message_encoding
            ));
        }
        if t.invalid > 0 {
            bad.push(format!(
                "{topic}: {} messages fail their JSON schema, first: {}",
                t.invalid,
                t.first_invalid.as_deref().unwrap_or("")
            ));
        }
    }
    for topic in s.topics.keys() {
        if expected_schema(topic, arms).is_none() {
            bad.push(format!("{topic}: unexpected topic"));
        }
    }
    if let Some(tf) = s.topics.get("/tf") {
        for (topic, t) in &s.topics {
            if per_tick.contains(topic)
                && (t.first_time, t.last_time) != (tf.first_time, tf.last_time)
            {
                bad.push(format!("{topic}: time range differs from /tf's"));
            }
        }
    }
    if s.tf_irregular > 0 {
        bad.push(format!(
            "/tf: {} messages differ in size from the first",
            s.tf_irregular
        ));
    }
    for f in &s.tf_frames {
        if f.starts_with('/') || f.is_empty() {
            bad.push(format!("/tf: frame id `{f}`"));
        }
    }
    match &s.robot_description {
        None => bad.push("/robot_description: no URDF".into()),
        Some(text) => match urdf_rs::read_from_string(text) {
            Err(e) => bad.push(format!("/robot_description: does not parse: {e}")),
            Ok(robot) => {
                let links: BTreeSet<String> = robot.links.iter().map(|l| l.name.clone()).collect();
                let frames: BTreeSet<String> = s
                    .tf_frames
                    .iter()
                    .filter(|f| !extra_frames(arms).contains(&f.as_str()))
                    .cloned()
                    .collect();
                if links != frames {
                    bad.push(format!(
                        "URDF links and /tf frames differ: links only {:?}, frames only {:?}",
                        links.difference(&frames).collect::<Vec<_>>(),
                        frames.difference(&links).collect::<Vec<_>>()
                    ));
                }
                if s.tf_transforms != robot.joints.len() + extra_frames(arms).len() {
                    bad.push(format!(
                        "/tf: {} transforms for {} URDF joints",
                        s.tf_transforms,
                        robot.joints.len()
                    ));
                }
                if s.attachments
                    .get("robot_description.urdf")
                    .map(Vec::as_slice)
                    != Some(text.as_bytes())
                {
                    bad.push("attachment robot_description.urdf missing or different".into());
                }
            }
        },
    }
    if !s.metadata.contains_key("run") {
        bad.push("metadata `run` missing".into());
    }
    match s.summary_messages {
        None => bad.push("no summary section (not finished?)".into()),
        Some(n) if n != s.messages => bad.push(format!(
            "summary counts {n} messages, the stream {}",
            s.messages
        )),
        _ => {}
    }
    bad
}
