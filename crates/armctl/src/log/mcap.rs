//! The MCAP sink.

use super::file::PendingFile;
use super::json::{event_fields_json, event_joint, event_move_id, f64_json, str_json, u64_text};
use super::{Channel, LogError, LogHeader, RunSink, TickText, QUANTITIES};
use crate::arm::kinematics::link_poses;
use crate::arm::urdf_writer::{link_name, to_urdf, BASE_LINK, FLANGE_LINK};
use crate::arm::{ArmModel, JointKind};
use crate::control::Event;
use crate::experiment::Tick;
use crate::MAX_DOF;
use ::mcap::records::{MessageHeader, Metadata};
use ::mcap::{Attachment, WriteOptions, Writer};
use nalgebra::Isometry3;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The `/events` topic.
pub(crate) const EVENTS_TOPIC: &str = "/events";
/// The events' schema name.
pub(crate) const EVENT_SCHEMA: &str = "armctl.Event";
/// The link poses' topic.
pub const TRANSFORMS_TOPIC: &str = "/tf";
/// The link poses' schema name: Foxglove's.
pub const TRANSFORMS_SCHEMA: &str = "foxglove.FrameTransforms";
/// The arm description's topic.
pub const DESCRIPTION_TOPIC: &str = "/robot_description";
/// The arm description's schema name (a message with one string field `data`, as ROS's).
pub const DESCRIPTION_SCHEMA: &str = "std_msgs/String";
/// The name of the attachment holding the arm's URDF.
pub const DESCRIPTION_ATTACHMENT: &str = "robot_description.urdf";
/// The root frame of `/tf`: the base link sits at its origin.
pub const WORLD_FRAME: &str = "world";

/// Writes a run log as an MCAP file (see the [module doc](super)): schemas in the
/// `jsonschema` encoding, messages in `json`, one message per tick on each of
/// [`Channel::ALL`]'s topics and one per event on `/events`, log and publish time = the plant
/// time in ns, sequence = the tick's (or event's) number. A metadata record `armctl.run` holds
/// the arm, the joints, the period and the header's facts. Chunks are uncompressed, one per
/// flush; a finished file has the summary section (chunk indexes, statistics) readers seek
/// with.
///
/// A message of `/joint_state` reads
/// `{"tick":12,"t":0.012,"t_meas":0.012,"position":[…],"velocity":[…]}`; `/setpoint` adds
/// `"state":"moving","switched":false` to its `position`, `velocity`, `acceleration`;
/// `/tracking_error` has `position` (planned minus measured) and `integrated`; `/command` has
/// `effort` and `saturation`. Arrays hold one entry per joint; NaN is written as `null`.
///
/// With the header's [`model`](LogHeader::model), the file also carries the arm, for
/// Foxglove's 3-D panel: its URDF ([`description`]: the text it was read from,
/// [`ArmModel::urdf_source`], or else [`to_urdf`](crate::arm::urdf_writer::to_urdf)'s) as the
/// attachment `robot_description.urdf` (`application/xml`) and as one message on
/// `/robot_description` (schema `std_msgs/String`: `{"data":"<?xml …"}`, log time 0), and,
/// every [`transforms_every`](LogHeader::transforms_every) ticks from tick 0, one
/// `foxglove.FrameTransforms` message on `/tf` (log time and sequence those of the tick), each
/// frame in its parent at the tick's true link positions (or the measured ones where the true
/// ones are not finite): for an arm read from URDF one transform per URDF joint, parent link to
/// child link, and `world` → the root link (none where the root is called `world`); for another
/// arm `world` → `base` (identity), `base` → `link_0` → … → `link_{n-1}` → `flange`. Each has
/// the tick's time as its `timestamp`, its `translation` (m) and its `rotation` (quaternion x,
/// y, z, w). A tick with neither positions finite has no message.
pub struct McapSink {
    writer: Option<Writer<PendingFile>>,
    path: PathBuf,
    dof: usize,
    channels: [u16; 4],
    events_channel: u16,
    events_written: u32,
    buf: Vec<u8>,
    fields: Vec<u8>,
    text: Box<TickText>,
    frames: Option<Frames>,
}

/// What the `/tf` messages need: the frames (each fixed to the base or to a joint's moving
/// frame), the transforms between them with their frame names as JSON text (formatted once),
/// the channel.
struct Frames {
    model: ArmModel,
    every: u64,
    channel: u16,
    /// Per frame: the joint whose moving frame carries it (`None`: the base) and its placement
    /// there.
    nodes: Vec<(Option<usize>, Isometry3<f64>)>,
    /// Per transform: its parent's and child's index in `nodes`, and the text from
    /// `,"parent_frame_id"` to the translation's `"x":`.
    transforms: Vec<(usize, usize, Vec<u8>)>,
}

/// One frame of `/tf`: its name, the joint whose moving frame carries it (`None`: the base),
/// its placement there, its parent's index in the tree (`None`: the root).
type TreeFrame = (String, Option<usize>, Isometry3<f64>, Option<usize>);

/// The frames of `/tf` for `model`: the links of the URDF it was read from, in their names and
/// tree (under `world`, unless the root is called so), or else the generated description's
/// chain `world` → `base` → `link_0` → … → `flange`. Each frame: its name, its carrier and
/// placement (see [`Frames::nodes`]), its parent's index (`None`: the root).
fn frame_tree(model: &ArmModel) -> Vec<TreeFrame> {
    let n = model.dof();
    let at_base = Isometry3::identity();
    let mut out = vec![(WORLD_FRAME.to_string(), None, at_base, None)];
    match model.urdf_source() {
        Some(src) => {
            // the model checked that every name is one of its frames, each parent a link
            let index: std::collections::HashMap<&str, usize> = std::iter::once(src.root())
                .chain(src.parents().iter().map(|(c, _)| c.as_str()))
                .enumerate()
                .map(|(k, name)| (name, k))
                .collect();
            let first = if src.root() == WORLD_FRAME {
                out.clear();
                0
            } else {
                1
            };
            let mut push = |name: &str, parent: Option<usize>| {
                if let Some(f) = model.frame(name) {
                    out.push((name.to_string(), f.joint, f.placement, parent));
                }
            };
            push(src.root(), (first == 1).then_some(0));
            for (child, parent) in src.parents() {
                push(child, index.get(parent.as_str()).map(|k| k + first));
            }
        }
        None => {
            out.push((BASE_LINK.to_string(), None, at_base, Some(0)));
            out.extend((0..n).map(|j| (link_name(j), Some(j), at_base, Some(j + 1))));
            out.push((
                FLANGE_LINK.to_string(),
                Some(n - 1),
                *model.flange(),
                Some(n + 1),
            ));
        }
    }
    out
}

impl Frames {
    fn new(model: &ArmModel, every: u64, channel: u16) -> Self {
        let tree = frame_tree(model);
        let transforms = tree
            .iter()
            .enumerate()
            .filter_map(|(k, (name, _, _, parent))| parent.map(|p| (p, k, name)))
            .map(|(p, k, name)| {
                let mut t = b",\"parent_frame_id\":".to_vec();
                str_json(&mut t, &tree[p].0);
                t.extend_from_slice(b",\"child_frame_id\":");
                str_json(&mut t, name);
                t.extend_from_slice(b",\"translation\":{\"x\":");
                (p, k, t)
            })
            .collect();
        let nodes = tree.iter().map(|(_, j, p, _)| (*j, *p)).collect();
        Self {
            model: model.clone(),
            every,
            channel,
            nodes,
            transforms,
        }
    }

    /// The pose in the base frame of frame `k`, its carriers' poses `links`.
    fn pose(&self, k: usize, links: &[Isometry3<f64>]) -> Isometry3<f64> {
        match self.nodes[k] {
            (None, p) => p,
            (Some(j), p) => links[j] * p,
        }
    }

    /// Write tick `tick`'s message (at `time` ns) into `out`; false where it has no positions
    /// to write.
    fn message(&self, tick: &Tick, time: u64, out: &mut Vec<u8>) -> bool {
        let n = self.model.dof();
        let q = if tick.link_position[..n].iter().all(|v| v.is_finite()) {
            &tick.link_position[..n]
        } else if tick.measured_position[..n].iter().all(|v| v.is_finite()) {
            &tick.measured_position[..n]
        } else {
            return false;
        };
        out.clear();
        out.extend_from_slice(b"{\"transforms\":[");
        let mut links = [Isometry3::identity(); MAX_DOF];
        if link_poses(&self.model, q, &mut links).is_err() {
            return false;
        }
        for (k, (parent, child, names)) in self.transforms.iter().enumerate() {
            let p = self
                .pose(*parent, &links)
                .inv_mul(&self.pose(*child, &links));
            let (t, r) = (p.translation.vector, p.rotation);
            if k > 0 {
                out.push(b',');
            }
            out.extend_from_slice(b"{\"timestamp\":{\"sec\":");
            u64_text(out, time / 1_000_000_000);
            out.extend_from_slice(b",\"nsec\":");
            u64_text(out, time % 1_000_000_000);
            out.push(b'}');
            out.extend_from_slice(names);
            f64_json(out, t.x);
            out.extend_from_slice(b",\"y\":");
            f64_json(out, t.y);
            out.extend_from_slice(b",\"z\":");
            f64_json(out, t.z);
            out.extend_from_slice(b"},\"rotation\":{\"x\":");
            f64_json(out, r.i);
            out.extend_from_slice(b",\"y\":");
            f64_json(out, r.j);
            out.extend_from_slice(b",\"z\":");
            f64_json(out, r.k);
            out.extend_from_slice(b",\"w\":");
            f64_json(out, r.w);
            out.extend_from_slice(b"}}");
        }
        out.extend_from_slice(b"]}");
        true
    }
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink")
            .field("path", &self.path)
            .field("dof", &self.dof)
            .finish_non_exhaustive()
    }
}

fn unit_list(kinds: &[JointKind], q: &super::Quantity) -> String {
    kinds
        .iter()
        .map(|k| q.unit.symbol(*k))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The JSON schema of a tick channel's messages.
pub(crate) fn channel_schema(channel: Channel, kinds: &[JointKind]) -> serde_json::Value {
    let mut props = serde_json::Map::new();
    props.insert(
        "tick".into(),
        json!({"type": "integer", "description": "tick number from 0"}),
    );
    props.insert(
        "t".into(),
        json!({"type": "number", "description": "plant time of the command, s"}),
    );
    let mut required = vec!["tick", "t"];
    match channel {
        Channel::JointState => {
            props.insert(
                "t_meas".into(),
                json!({"type": "number", "description": "time the reading was taken, s"}),
            );
            required.push("t_meas");
        }
        Channel::Setpoint => {
            props.insert("state".into(), json!({"type": "string", "enum": ["idle", "moving", "hovering", "holding", "fault"], "description": "the controller's state after the tick"}));
            props.insert("switched".into(), json!({"type": "boolean", "description": "whether the tick replaced the reference"}));
            required.extend(["state", "switched"]);
        }
        _ => {}
    }
    for q in QUANTITIES.iter().filter(|q| q.channel == channel) {
        props.insert(
            q.field.into(),
            json!({
                "type": "array",
                // one type per field (what Foxglove's schema reader takes); NaN is written null
                "items": {"type": "number"},
                "minItems": kinds.len(),
                "maxItems": kinds.len(),
                "description": format!("{}, one per joint; units per joint: {} (null: not a number)", q.description, unit_list(kinds, q)),
            }),
        );
        required.push(q.field);
    }
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": channel.schema_name(),
        "description": channel.description(),
        "type": "object",
        "properties": props,
        "required": required,
    })
}

/// The JSON schema of `/tf`'s messages: Foxglove's `foxglove.FrameTransforms`, written from
/// its published field list.
pub(crate) fn transforms_schema() -> serde_json::Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": TRANSFORMS_SCHEMA,
        "description": "A list of transforms between frames: here the pose of each of the arm's links in the frame of the link before it, at one control tick.",
        "type": "object",
        "properties": {
            "transforms": {
                "type": "array",
                "description": "Transforms",
                "items": {
                    "title": "foxglove.FrameTransform",
                    "type": "object",
                    "description": "The pose of a child frame in its parent frame",
                    "properties": {
                        "timestamp": {
                            "type": "object",
                            "title": "time",
                            "description": "Time the transform holds at (the tick's plant time)",
                            "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}},
                            "required": ["sec", "nsec"],
                        },
                        "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
                        "child_frame_id": {"type": "string", "description": "Name of the child frame"},
                        "translation": {
                            "title": "foxglove.Vector3",
                            "type": "object",
                            "description": "Translation of the child frame's origin in the parent frame, m",
                            "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
                            "required": ["x", "y", "z"],
                        },
                        "rotation": {
                            "title": "foxglove.Quaternion",
                            "type": "object",
                            "description": "Rotation from the parent frame to the child frame, a unit quaternion",
                            "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}},
                            "required": ["x", "y", "z", "w"],
                        },
                    },
                    "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
                },
            },
        },
        "required": ["transforms"],
    })
}

/// The arm's description: the URDF it was read from, as given, or else one written from the
/// model.
pub fn description(model: &ArmModel) -> String {
    match model.urdf_source() {
        Some(src) => src.text().to_string(),
        None => to_urdf(model),
    }
}

/// The JSON schema of `/robot_description`'s message.
pub(crate) fn description_schema() -> serde_json::Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": DESCRIPTION_SCHEMA,
        "description": "The arm's description: its URDF text.",
        "type": "object",
        "properties": {"data": {"type": "string", "description": "URDF (XML) text"}},
        "required": ["data"],
    })
}

pub(crate) fn event_schema() -> serde_json::Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": EVENT_SCHEMA,
        "description": "An event of the controller: a move accepted or started, an alarm, a hover, a replan, an arrival, a stop, an abort, a fault.",
        "type": "object",
        "properties": {
            "tick": {"type": "integer", "description": "number of the tick it was raised in"},
            "t": {"type": "number", "description": "controller time, s"},
            "kind": {"type": "string", "enum": ["accepted", "started", "alarm", "hover", "replan", "arrival", "stopping", "aborted", "fault", "cleared"]},
            "move_id": {"type": "integer", "description": "the move it concerns (null: none)"},
            "joint": {"type": "integer", "description": "the joint it concerns (null: none)"},
            "fields": {"type": "object", "description": "the event's other fields, SI units (s, rad, rad/s, rad/s^2; m for prismatic joints)"},
        },
        "required": ["tick", "t", "kind", "move_id", "joint", "fields"],
    })
}

impl McapSink {
    /// Create (truncate) the file at `path` (its folder too) and write its header, schemas,
    /// channels and metadata, flushed at once.
    pub fn create(path: impl AsRef<Path>, header: &LogHeader) -> Result<Self, LogError> {
        let path = path.as_ref().to_path_buf();
        let dof = header.dof();
        if dof == 0 || dof > MAX_DOF {
            return Err(LogError::JointCount {
                got: dof,
                max: MAX_DOF,
            });
        }
        let file = PendingFile::create(&path, 1 << 18)?;
        let mcap_err = |source| LogError::Mcap {
            path: path.clone(),
            source,
        };
        let options = WriteOptions::new()
            .compression(None)
            .profile("")
            .library(concat!("armctl ", env!("CARGO_PKG_VERSION")))
            .use_chunks(true)
            .disable_seeking(true)
            .chunk_size(Some(1 << 20))
            // readers check each chunk's CRCs (what refuses a chunk a kill cut short); the CRC of
            // the whole data section, written only at the end, is one more pass over every byte
            .calculate_data_section_crc(false);
        let mut w = options.create(file).map_err(mcap_err)?;
        let model = match &header.model {
            Some(m) if m.dof() != dof => {
                return Err(LogError::ModelJoints {
                    header: dof,
                    model: m.dof(),
                })
            }
            m => m.as_ref(),
        };
        // the attachment first, outside any chunk: the schemas, channels and the description's
        // message then share the first chunk, as the schemas and channels alone would
        let urdf = model.map(description);
        if let Some(text) = &urdf {
            let attachment = Attachment {
                log_time: 0,
                create_time: 0,
                name: DESCRIPTION_ATTACHMENT.into(),
                media_type: "application/xml".into(),
                data: std::borrow::Cow::Borrowed(text.as_bytes()),
            };
            w.attach(&attachment).map_err(mcap_err)?;
        }
        let names = serde_json::to_string(&header.joint_names).unwrap_or_default();
        let kinds: Vec<&str> = header
            .joint_kinds
            .iter()
            .map(|k| {
                if *k == JointKind::Revolute {
                    "revolute"
                } else {
                    "prismatic"
                }
            })
            .collect();
        let kinds_json = serde_json::to_string(&kinds).unwrap_or_default();
        let mut channels = [0u16; 4];
        for (slot, ch) in channels.iter_mut().zip(Channel::ALL) {
            let schema =
                serde_json::to_vec(&channel_schema(ch, &header.joint_kinds)).unwrap_or_default();
            let sid = w
                .add_schema(ch.schema_name(), "jsonschema", &schema)
                .map_err(mcap_err)?;
            let mut meta = BTreeMap::new();
            meta.insert("joint_names".to_string(), names.clone());
            meta.insert("joint_kinds".to_string(), kinds_json.clone());
            *slot = w
                .add_channel(sid, ch.topic(), "json", &meta)
                .map_err(mcap_err)?;
        }
        let schema = serde_json::to_vec(&event_schema()).unwrap_or_default();
        let sid = w
            .add_schema(EVENT_SCHEMA, "jsonschema", &schema)
            .map_err(mcap_err)?;
        let events_channel = w
            .add_channel(sid, EVENTS_TOPIC, "json", &BTreeMap::new())
            .map_err(mcap_err)?;
        let frames = match model {
            Some(m) if header.transforms_every > 0 => {
                let schema = serde_json::to_vec(&transforms_schema()).unwrap_or_default();
                let sid = w
                    .add_schema(TRANSFORMS_SCHEMA, "jsonschema", &schema)
                    .map_err(mcap_err)?;
                let channel = w
                    .add_channel(sid, TRANSFORMS_TOPIC, "json", &BTreeMap::new())
                    .map_err(mcap_err)?;
                Some(Frames::new(m, header.transforms_every, channel))
            }
            _ => None,
        };
        if let Some(text) = &urdf {
            let schema = serde_json::to_vec(&description_schema()).unwrap_or_default();
            let sid = w
                .add_schema(DESCRIPTION_SCHEMA, "jsonschema", &schema)
                .map_err(mcap_err)?;
            let channel = w
                .add_channel(sid, DESCRIPTION_TOPIC, "json", &BTreeMap::new())
                .map_err(mcap_err)?;
            let mut data = b"{\"data\":".to_vec();
            str_json(&mut data, text);
            data.push(b'}');
            let header = MessageHeader {
                channel_id: channel,
                sequence: 0,
                log_time: 0,
                publish_time: 0,
            };
            w.write_to_known_channel(&header, &data).map_err(mcap_err)?;
        }
        let mut meta = BTreeMap::new();
        meta.insert("arm".to_string(), header.arm.clone());
        meta.insert("dof".to_string(), dof.to_string());
        meta.insert("dt".to_string(), format!("{} s", header.dt));
        meta.insert("joint_names".to_string(), names);
        meta.insert("joint_kinds".to_string(), kinds_json);
        for (k, v) in &header.metadata {
            meta.insert(k.clone(), v.clone());
        }
        w.write_metadata(&Metadata {
            name: "armctl.run".into(),
            metadata: meta,
        })
        .map_err(mcap_err)?;
        let mut sink = Self {
            writer: Some(w),
            path,
            dof,
            channels,
            events_channel,
            events_written: 0,
            buf: Vec::with_capacity(2048),
            fields: Vec::with_capacity(1024),
            text: Box::default(),
            frames,
        };
        sink.flush()?;
        Ok(sink)
    }

    fn mcap_error(&self, source: ::mcap::McapError) -> LogError {
        LogError::Mcap {
            path: self.path.clone(),
            source,
        }
    }
}

fn log_time(t: f64) -> u64 {
    if t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}

/// The channels' quantities as (index in QUANTITIES, field), channel by channel.
fn fields_of(ch: Channel) -> impl Iterator<Item = (usize, &'static str)> {
    QUANTITIES
        .iter()
        .enumerate()
        .filter(move |(_, q)| q.channel == ch)
        .map(|(i, q)| (i, q.field))
}

impl RunSink for McapSink {
    fn tick(&mut self, index: u64, tick: &Tick) -> Result<(), LogError> {
        let mut text = std::mem::take(&mut self.text);
        text.fill(tick, self.dof);
        let r = self.tick_text(index, tick, &text);
        self.text = text;
        r
    }

    fn text_joints(&self) -> usize {
        self.dof
    }

    fn tick_text(&mut self, index: u64, tick: &Tick, text: &TickText) -> Result<(), LogError> {
        let Some(w) = self.writer.as_mut() else {
            return Err(LogError::Finished);
        };
        let time = log_time(tick.time);
        for (k, ch) in Channel::ALL.into_iter().enumerate() {
            let out = &mut self.buf;
            out.clear();
            out.extend_from_slice(b"{\"tick\":");
            u64_text(out, index);
            out.extend_from_slice(b",\"t\":");
            text.time().json(out);
            match ch {
                Channel::JointState => {
                    out.extend_from_slice(b",\"t_meas\":");
                    text.measurement_time().json(out);
                }
                Channel::Setpoint => {
                    out.extend_from_slice(b",\"state\":\"");
                    out.extend_from_slice(tick.state.as_str().as_bytes());
                    out.extend_from_slice(if tick.switched {
                        b"\",\"switched\":true"
                    } else {
                        b"\",\"switched\":false"
                    });
                }
                _ => {}
            }
            for (q, field) in fields_of(ch) {
                // field names are plain ASCII identifiers: no escaping needed
                out.extend_from_slice(b",\"");
                out.extend_from_slice(field.as_bytes());
                out.extend_from_slice(b"\":[");
                for j in 0..self.dof {
                    if j > 0 {
                        out.push(b',');
                    }
                    text.cell(q, j).json(out);
                }
                out.push(b']');
            }
            out.push(b'}');
            let header = MessageHeader {
                channel_id: self.channels[k],
                sequence: index as u32,
                log_time: time,
                publish_time: time,
            };
            if let Err(e) = w.write_to_known_channel(&header, out) {
                return Err(LogError::Mcap {
                    path: self.path.clone(),
                    source: e,
                });
            }
        }
        if let Some(f) = self.frames.as_ref().filter(|f| index % f.every == 0) {
            if f.message(tick, time, &mut self.buf) {
                let header = MessageHeader {
                    channel_id: f.channel,
                    sequence: index as u32,
                    log_time: time,
                    publish_time: time,
                };
                if let Err(e) = w.write_to_known_channel(&header, &self.buf) {
                    return Err(LogError::Mcap {
                        path: self.path.clone(),
                        source: e,
                    });
                }
            }
        }
        Ok(())
    }

    fn event(&mut self, index: u64, event: &Event) -> Result<(), LogError> {
        let Some(w) = self.writer.as_mut() else {
            return Err(LogError::Finished);
        };
        self.fields.clear();
        event_fields_json(&event.kind, self.dof, &mut self.fields);
        let out = &mut self.buf;
        out.clear();
        out.extend_from_slice(b"{\"tick\":");
        u64_text(out, index);
        out.extend_from_slice(b",\"t\":");
        f64_json(out, event.time);
        out.extend_from_slice(b",\"kind\":");
        str_json(out, event.kind.name());
        out.extend_from_slice(b",\"move_id\":");
        match event_move_id(&event.kind) {
            Some(m) => u64_text(out, m as u64),
            None => out.extend_from_slice(b"null"),
        }
        out.extend_from_slice(b",\"joint\":");
        match event_joint(&event.kind) {
            Some(j) => u64_text(out, j as u64),
            None => out.extend_from_slice(b"null"),
        }
        out.extend_from_slice(b",\"fields\":");
        out.extend_from_slice(&self.fields);
        out.push(b'}');
        let time = log_time(event.time);
        let header = MessageHeader {
            channel_id: self.events_channel,
            sequence: self.events_written,
            log_time: time,
            publish_time: time,
        };
        self.events_written = self.events_written.wrapping_add(1);
        if let Err(e) = w.write_to_known_channel(&header, out) {
            return Err(LogError::Mcap {
                path: self.path.clone(),
                source: e,
            });
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), LogError> {
        let Some(w) = self.writer.as_mut() else {
            return Ok(());
        };
        // ends the chunk (written whole, with its message indexes) and writes the file out
        let r = w.flush();
        r.map_err(|e| self.mcap_error(e))
    }

    fn finish(&mut self) -> Result<(), LogError> {
        let Some(mut w) = self.writer.take() else {
            return Ok(());
        };
        w.finish().map_err(|e| self.mcap_error(e))?;
        let mut file = w.into_inner();
        file.close().map_err(|e| file.io_error(e))
    }
}
