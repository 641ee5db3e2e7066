#!/usr/bin/env python3
"""Validates run-scenario's MCAP logs with readers independent of the Rust code.

Usage: validate_logs.py TICKS FILE_OR_DIR...
       validate_logs.py --cut FILE...


Reads every log with the `mcap` package (indexed reader: the summary must be there), decodes the
protobuf topics with `mcap-protobuf-support`, validates every JSON message against its channel's
JSON schema with `jsonschema` (and checks that Foxglove Studio 1.48 can read the schema), and checks: the expected topics and schema names, TICKS messages on
every per-tick topic and one on /robot_description and /parameters, increasing log times, the
URDF (parsed with xml.etree) naming the same links as the /tf frames, the attachment and the
metadata record. With URDF_OUT set, writes the combined URDF there (for check_urdf). Exits 1 on the first log with a problem, listing every problem of that log.

With --cut, a log whose writing stopped (a full disk, a killed run) is read as a stream up to its
last whole record: every message there is checked as above, the once-only topics are there, and
every per-tick topic has as many messages as /tf, or one fewer (the last tick may be partial).
"""

import json
import os
import struct
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory



def tick_topics(arms: int) -> dict:
    """The per-tick topics of a log of `arms` arms and their schema names: two arms' in their
    plane (with /reference), more arms' with their own /object/wrench and /errors."""
    topics = {"/tf": "foxglove.FrameTransforms", "/scene": "foxglove.SceneUpdate"}
    topics.update({f"/arm{k}/joints": f"testbed.ArmJoints.arm{k}" for k in range(1, arms + 1)})
    topics.update({f"/arm{k}/wrench": "testbed.SensorWrench" for k in range(1, arms + 1)})
    two = arms == 2
    topics["/object/wrench"] = "testbed.ObjectWrenches" if two else "testbed.ObjectExcesses"
    topics["/errors"] = "testbed.TrackingErrors" if two else "testbed.CooperativeErrors"
    topics["/controller"] = "testbed.ControllerOutputs"
    if two:
        topics["/reference"] = "testbed.Reference"
    return topics


TICK_TOPICS = tick_topics(2)
# A contact grasp's logs (an object held by friction between pads) have one more per-tick topic
# and more entities on /scene.
GRASP_TOPIC = "/grasp/pads"
OPTIONAL_TICK_TOPICS = {GRASP_TOPIC: "testbed.GraspPads"}
GRASP_ENTITIES = ["pads", "contact points", "contact forces (1 cm per 10 N)", "friction cones"]
ONCE_TOPICS = {
    "/robot_description": "std_msgs/msg/String",
    "/parameters": "testbed.RunParameters",
}
# Once-only topics of some cells: the arms' visual meshes, when their URDFs have any.
MESH_TOPIC = "/robot_meshes"
OPTIONAL_ONCE_TOPICS = {MESH_TOPIC: "foxglove.SceneUpdate"}
MESH_TYPES = {"model/stl", "model/vnd.collada+xml", "model/obj", "model/gltf-binary",
              "model/gltf+json"}
EXTRA_FRAMES = {"planar", "object"}


def extra_frames(arms: int) -> set:
    """The /tf frames that are no link: two arms' plane and object, more arms' object alone."""
    return EXTRA_FRAMES if arms == 2 else {"object"}
FORCE_ARROWS = "forces (3 mm per N)"


def foxglove_readable(schema: dict, at: str) -> list[str]:
    """What Foxglove Studio 1.48's parseJsonSchema refuses: an object without `properties`, an
    array without typed `items` (booleans, numbers, strings, objects), a `null` type."""
    bad = []
    if schema.get("type") != "object" or not isinstance(schema.get("properties"), dict):
        return [f"{at}: an object without properties"]
    for name, field in schema["properties"].items():
        kind = field.get("type")
        if kind == "object":
            bad += foxglove_readable(field, f"{at}.{name}")
        elif kind == "array":
            items = field.get("items") or {}
            if items.get("type") == "object":
                bad += foxglove_readable(items, f"{at}.{name}[]")
            elif items.get("type") not in ("boolean", "number", "integer", "string"):
                bad.append(f"{at}.{name}: array items of type {items.get('type')}")
        elif kind not in ("boolean", "number", "integer", "string") and "oneOf" not in field:
            bad.append(f"{at}.{name}: type {kind}")
    return bad


def stl_ok(data: bytes) -> bool:
    """A binary STL: an 80-byte header, a triangle count, 50 bytes per triangle."""
    return len(data) >= 84 and len(data) == 84 + 50 * struct.unpack_from("<I", data, 80)[0]


def parameters_problems(doc: dict, arms: int) -> list[str]:
    """/parameters holds the compiled variant as JSON: the spec as read (its name the
    variant's), the resolved controller's gains and, on the whole arms, every joint's."""
    bad = []
    spec = doc.get("spec")
    if not isinstance(spec, dict) or spec.get("name") != doc.get("variant"):
        bad.append(f"/parameters: spec is not the variant's as JSON: {str(spec)[:80]}")
        return bad
    gains = doc.get("parameters", {}).get("gains", {})
    if spec.get("arms") == "whole":
        if [len(a.get("k_d", [])) for a in gains.get("whole_arms", {}).get("arms", [])] != [6] * arms:
            bad.append(f"/parameters: a whole-arm run without the gains of its {6 * arms} joints")
    return bad


def validate(path: Path, ticks: int) -> list[str]:
    bad = []
    counts, last_time, validators = {}, {}, {}
    tf_frames, urdf, mesh_frames = None, None, set()
    decoders = DecoderFactory()
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None or summary.statistics is None:
            return [f"{path}: no summary section"]
        # The cell's arms, from the `run` metadata record: they set the topics.
        run = {m.name: m.metadata for m in reader.iter_metadata()}.get("run", {})
        arms = len(json.loads(run.get("cell", "{}")).get("arms", [])) or 2
        per_tick = tick_topics(arms)
        contact = any(c.topic == GRASP_TOPIC for c in summary.channels.values())
        if contact:
            per_tick.update(OPTIONAL_TICK_TOPICS)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            topic = channel.topic
            want = (per_tick.get(topic) or ONCE_TOPICS.get(topic)
                    or OPTIONAL_ONCE_TOPICS.get(topic))
            if want is None:
                bad.append(f"{topic}: unexpected topic")
                continue
            if topic not in counts:
                if schema is None or schema.name != want:
                    bad.append(f"{topic}: schema {schema and schema.name}, expected {want}")
                counts[topic] = 0
            counts[topic] += 1
            if topic in last_time and message.log_time <= last_time[topic]:
                bad.append(f"{topic}: log time {message.log_time} after {last_time[topic]}")
            last_time[topic] = message.log_time
            if channel.message_encoding == "json":
                if topic not in validators:
                    s = json.loads(schema.data)
                    jsonschema.Draft7Validator.check_schema(s)
                    bad += foxglove_readable(s, f"{topic} schema")
                    validators[topic] = jsonschema.Draft7Validator(s)
                doc = json.loads(message.data)
                errors = list(validators[topic].iter_errors(doc))
                if errors:
                    bad.append(f"{topic} at {message.log_time}: {errors[0].message}")
                if topic == "/robot_description":
                    urdf = doc["data"]
                if topic == "/parameters":
                    bad += parameters_problems(doc, arms)
            elif channel.message_encoding == "protobuf":
                decode = decoders.decoder_for(channel.message_encoding, schema)
                msg = decode(message.data)
                if topic == "/tf" and tf_frames is None:
                    tf_frames = set()
                    for t in msg.transforms:
                        tf_frames.update([t.parent_frame_id, t.child_frame_id])
                if topic == MESH_TOPIC:
                    mesh_frames = {e.frame_id for e in msg.entities}
                    for e in msg.entities:
                        for m in e.models:
                            if not (e.frame_locked and m.data and m.media_type in MESH_TYPES):
                                bad.append(f"{MESH_TOPIC}: {e.id}: not a frame-locked embedded mesh")
                            elif m.media_type == "model/stl" and not stl_ok(m.data):
                                bad.append(f"{MESH_TOPIC}: {e.id}: not a binary STL")
                if topic == "/scene" and counts[topic] == 1:
                    ids = sorted(e.id for e in msg.entities)
                    if ids != sorted([FORCE_ARROWS, "object"] + (GRASP_ENTITIES if contact else [])):
                        bad.append(f"/scene: entities {ids}")
            else:
                bad.append(f"{topic}: message encoding {channel.message_encoding}")
        total = sum(counts.values())
        if summary.statistics.message_count != total:
            bad.append(f"summary counts {summary.statistics.message_count}, read {total}")
        names = [m.name for m in reader.iter_metadata()]
        if "run" not in names:
            bad.append(f"metadata: {names}, no `run`")
        attachments = {a.name: a.data for a in reader.iter_attachments()}
    for topic in per_tick:
        if counts.get(topic, 0) != ticks:
            bad.append(f"{topic}: {counts.get(topic, 0)} messages, expected {ticks}")
    for topic in ONCE_TOPICS:
        if counts.get(topic, 0) != 1:
            bad.append(f"{topic}: {counts.get(topic, 0)} messages, expected 1")
    if counts.get(MESH_TOPIC, 1) != 1:
        bad.append(f"{MESH_TOPIC}: {counts[MESH_TOPIC]} messages, expected 1")
    if urdf is None:
        bad.append("no URDF on /robot_description")
    else:
        robot = ET.fromstring(urdf)
        links = {l.get("name") for l in robot.findall("link")}
        frames = (tf_frames or set()) - extra_frames(arms)
        if links != frames:
            bad.append(f"URDF links only {links - frames}, /tf frames only {frames - links}")
        if mesh_frames - links:
            bad.append(f"{MESH_TOPIC}: frames that are no link: {sorted(mesh_frames - links)}")
        if "<mesh" in urdf:
            bad.append("/robot_description names mesh files a viewer cannot resolve")
        if any(f.startswith("/") for f in tf_frames or ()):
            bad.append("/tf frame ids with a leading /")
        if attachments.get("robot_description.urdf") != urdf.encode():
            bad.append("attachment robot_description.urdf missing or different")
        if os.environ.get("URDF_OUT"):
            Path(os.environ["URDF_OUT"]).write_text(urdf)
    return [f"{path}: {b}" for b in bad]


def records_up_to_the_cut(f):
    """The records of a stream up to the last whole one (a cut record ends the stream)."""
    records = iter(StreamReader(f).records)
    while True:
        try:
            yield next(records)
        except StopIteration:
            return
        except (McapError, struct.error, EOFError):
            return


def validate_cut(path: Path) -> list[str]:
    bad = []
    schemas, channels, counts, last_time, validators = {}, {}, {}, {}, {}
    with path.open("rb") as f:
        for r in records_up_to_the_cut(f):
            if isinstance(r, Schema):
                schemas[r.id] = r
            elif isinstance(r, Channel):
                channels[r.id] = r
            elif isinstance(r, Message):
                channel = channels[r.channel_id]
                topic, schema = channel.topic, schemas.get(channel.schema_id)
                want = (TICK_TOPICS.get(topic) or ONCE_TOPICS.get(topic)
                        or OPTIONAL_TICK_TOPICS.get(topic))
                if want is None or schema is None or schema.name != want:
                    bad.append(f"{topic}: schema {schema and schema.name}, expected {want}")
                    continue
                counts[topic] = counts.get(topic, 0) + 1
                if topic in last_time and r.log_time <= last_time[topic]:
                    bad.append(f"{topic}: log time {r.log_time} after {last_time[topic]}")
                last_time[topic] = r.log_time
                if channel.message_encoding == "json":
                    if topic not in validators:
                        validators[topic] = jsonschema.Draft7Validator(json.loads(schema.data))
                    errors = list(validators[topic].iter_errors(json.loads(r.data)))
                    if errors:
                        bad.append(f"{topic} at {r.log_time}: {errors[0].message}")
    tf = counts.get("/tf", 0)
    if tf == 0:
        bad.append("no tick before the cut")
    for topic in list(TICK_TOPICS) + [t for t in OPTIONAL_TICK_TOPICS if t in counts]:
        n = counts.get(topic, 0)
        if not tf - 1 <= n <= tf:
            bad.append(f"{topic}: {n} messages for {tf} on /tf")
    for topic in ONCE_TOPICS:
        if counts.get(topic, 0) != 1:
            bad.append(f"{topic}: {counts.get(topic, 0)} messages, expected 1")
    return [f"{path}: {b}" for b in bad]


def main() -> int:
    if sys.argv[1] == "--cut":
        for arg in sys.argv[2:]:
            bad = validate_cut(Path(arg))
            if bad:
                print("\n".join(bad), file=sys.stderr)
                return 1
            print(f"{arg}: readable up to its cut")
        return 0
    ticks = int(sys.argv[1])
    files = []
    for arg in sys.argv[2:]:
        p = Path(arg)
        files += sorted(p.rglob("*.mcap")) if p.is_dir() else [p]
    if not files:
        print("validate_logs: no .mcap files found", file=sys.stderr)
        return 1
    for path in files:
        bad = validate(path, ticks)
        if bad:
            print("\n".join(bad), file=sys.stderr)
            return 1
        print(f"{path}: ok ({ticks} ticks, {path.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
