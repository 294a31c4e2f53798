//! The MCAP sink.

use super::file::PendingFile;
use super::json::{event_fields_json, event_joint, event_move_id, f64_json, str_json, u64_text};
use super::{Channel, LogError, LogHeader, RunSink, TickText, QUANTITIES};
use crate::arm::JointKind;
use crate::control::Event;
use crate::experiment::Tick;
use crate::MAX_DOF;
use ::mcap::records::{MessageHeader, Metadata};
use ::mcap::{WriteOptions, Writer};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The `/events` topic.
pub(crate) const EVENTS_TOPIC: &str = "/events";
/// The events' schema name.
pub(crate) const EVENT_SCHEMA: &str = "armctl.Event";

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
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink").field("path", &self.path).field("dof", &self.dof).finish_non_exhaustive()
    }
}

fn unit_list(kinds: &[JointKind], q: &super::Quantity) -> String {
    kinds.iter().map(|k| q.unit.symbol(*k)).collect::<Vec<_>>().join(", ")
}

/// The JSON schema of a tick channel's messages.
pub(crate) fn channel_schema(channel: Channel, kinds: &[JointKind]) -> serde_json::Value {
    let mut props = serde_json::Map::new();
    props.insert("tick".into(), json!({"type": "integer", "description": "tick number from 0"}));
    props.insert("t".into(), json!({"type": "number", "description": "plant time of the command, s"}));
    let mut required = vec!["tick", "t"];
    match channel {
        Channel::JointState => {
            props.insert("t_meas".into(), json!({"type": "number", "description": "time the reading was taken, s"}));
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
            return Err(LogError::JointCount { got: dof, max: MAX_DOF });
        }
        let file = PendingFile::create(&path, 1 << 18)?;
        let mcap_err = |source| LogError::Mcap { path: path.clone(), source };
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
        let names = serde_json::to_string(&header.joint_names).unwrap_or_default();
        let kinds: Vec<&str> = header.joint_kinds.iter().map(|k| if *k == JointKind::Revolute { "revolute" } else { "prismatic" }).collect();
        let kinds_json = serde_json::to_string(&kinds).unwrap_or_default();
        let mut channels = [0u16; 4];
        for (slot, ch) in channels.iter_mut().zip(Channel::ALL) {
            let schema = serde_json::to_vec(&channel_schema(ch, &header.joint_kinds)).unwrap_or_default();
            let sid = w.add_schema(ch.schema_name(), "jsonschema", &schema).map_err(mcap_err)?;
            let mut meta = BTreeMap::new();
            meta.insert("joint_names".to_string(), names.clone());
            meta.insert("joint_kinds".to_string(), kinds_json.clone());
            *slot = w.add_channel(sid, ch.topic(), "json", &meta).map_err(mcap_err)?;
        }
        let schema = serde_json::to_vec(&event_schema()).unwrap_or_default();
        let sid = w.add_schema(EVENT_SCHEMA, "jsonschema", &schema).map_err(mcap_err)?;
        let events_channel = w.add_channel(sid, EVENTS_TOPIC, "json", &BTreeMap::new()).map_err(mcap_err)?;
        let mut meta = BTreeMap::new();
        meta.insert("arm".to_string(), header.arm.clone());
        meta.insert("dof".to_string(), dof.to_string());
        meta.insert("dt".to_string(), format!("{} s", header.dt));
        meta.insert("joint_names".to_string(), names);
        meta.insert("joint_kinds".to_string(), kinds_json);
        for (k, v) in &header.metadata {
            meta.insert(k.clone(), v.clone());
        }
        w.write_metadata(&Metadata { name: "armctl.run".into(), metadata: meta }).map_err(mcap_err)?;
        let mut sink = Self { writer: Some(w), path, dof, channels, events_channel, events_written: 0, buf: Vec::with_capacity(2048), fields: Vec::with_capacity(1024), text: Box::default() };
        sink.flush()?;
        Ok(sink)
    }

    fn mcap_error(&self, source: ::mcap::McapError) -> LogError {
        LogError::Mcap { path: self.path.clone(), source }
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
    QUANTITIES.iter().enumerate().filter(move |(_, q)| q.channel == ch).map(|(i, q)| (i, q.field))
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
        let Some(w) = self.writer.as_mut() else { return Err(LogError::Finished) };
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
                    out.extend_from_slice(if tick.switched { b"\",\"switched\":true" } else { b"\",\"switched\":false" });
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
            let header = MessageHeader { channel_id: self.channels[k], sequence: index as u32, log_time: time, publish_time: time };
            if let Err(e) = w.write_to_known_channel(&header, out) {
                return Err(LogError::Mcap { path: self.path.clone(), source: e });
            }
        }
        Ok(())
    }

    fn event(&mut self, index: u64, event: &Event) -> Result<(), LogError> {
        let Some(w) = self.writer.as_mut() else { return Err(LogError::Finished) };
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
        let header = MessageHeader { channel_id: self.events_channel, sequence: self.events_written, log_time: time, publish_time: time };
        self.events_written = self.events_written.wrapping_add(1);
        if let Err(e) = w.write_to_known_channel(&header, out) {
            return Err(LogError::Mcap { path: self.path.clone(), source: e });
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), LogError> {
        let Some(w) = self.writer.as_mut() else { return Ok(()) };
        // ends the chunk (written whole, with its message indexes) and writes the file out
        let r = w.flush();
        r.map_err(|e| self.mcap_error(e))
    }

    fn finish(&mut self) -> Result<(), LogError> {
        let Some(mut w) = self.writer.take() else { return Ok(()) };
        w.finish().map_err(|e| self.mcap_error(e))?;
        let mut file = w.into_inner();
        file.close().map_err(|e| file.io_error(e))
    }
}
