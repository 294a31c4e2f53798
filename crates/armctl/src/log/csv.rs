//! The CSV sink: `ticks.csv` and `events.csv`.

use super::file::PendingFile;
use super::json::{event_fields_json, event_joint, event_move_id, f64_csv, u64_text};
use super::{state_code, LogError, LogHeader, RunSink, TickText, QUANTITIES};
use crate::arm::JointKind;
use crate::control::Event;
use crate::experiment::Tick;
use crate::MAX_DOF;
use std::path::Path;

/// The header of `ticks.csv` before the per-joint columns.
const TICK_COLUMNS: &str =
    "tick,t [s],t_meas [s],state [0=idle 1=moving 2=hovering 3=holding 4=fault],switched [0/1]";
/// The header of `events.csv`.
const EVENT_COLUMNS: &str = "t [s],tick,kind,move_id,joint,fields [JSON; SI units]";

/// Writes a run log as two CSV files (see the [module doc](super)): the ticks, one row each,
/// with the columns `tick`, `t [s]`, `t_meas [s]`, `state`, `switched` and then, for each
/// [`Quantity`](super::Quantity) in turn, one column per joint (`q_meas_0 [rad]`, …,
/// `q_meas_5 [rad]`, `qd_meas_0 [rad/s]`, …); and the events, one row each: time (s), tick,
/// kind, move, joint (empty where the event names none) and the other fields as a quoted JSON
/// object ([`event_fields_json`](super::event_fields_json)). Numbers are written in the
/// shortest form that reads back to the same `f64`; NaN as `nan`.
#[derive(Debug)]
pub struct CsvSink {
    ticks: Option<PendingFile>,
    events: Option<PendingFile>,
    dof: usize,
    json: Vec<u8>,
    text: Box<TickText>,
}

/// The `ticks.csv` header line (without its newline) for joints of these kinds.
pub(crate) fn tick_header(kinds: &[JointKind]) -> String {
    let mut h = String::from(TICK_COLUMNS);
    for q in &QUANTITIES {
        for (j, k) in kinds.iter().enumerate() {
            h.push_str(&format!(",{}_{j} [{}]", q.column, q.unit.symbol(*k)));
        }
    }
    h
}

impl CsvSink {
    /// Create (truncate) `ticks` and `events` (their folders too) and write their headers.
    pub fn create(
        ticks: impl AsRef<Path>,
        events: impl AsRef<Path>,
        header: &LogHeader,
    ) -> Result<Self, LogError> {
        let dof = header.dof();
        if dof == 0 || dof > MAX_DOF {
            return Err(LogError::JointCount {
                got: dof,
                max: MAX_DOF,
            });
        }
        let mut t = PendingFile::create(ticks.as_ref(), 1 << 16)?;
        let mut e = PendingFile::create(events.as_ref(), 1 << 12)?;
        t.buffer()
            .extend_from_slice(tick_header(&header.joint_kinds).as_bytes());
        t.buffer().push(b'\n');
        e.buffer().extend_from_slice(EVENT_COLUMNS.as_bytes());
        e.buffer().push(b'\n');
        let mut sink = Self {
            ticks: Some(t),
            events: Some(e),
            dof,
            json: Vec::with_capacity(1024),
            text: Box::default(),
        };
        sink.flush()?;
        Ok(sink)
    }
}

impl RunSink for CsvSink {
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
        debug_assert!(text.joints() >= self.dof);
        let f = self.ticks.as_mut().ok_or(LogError::Finished)?;
        let out = f.buffer();
        u64_text(out, index);
        out.push(b',');
        text.time().csv(out);
        out.push(b',');
        text.measurement_time().csv(out);
        out.push(b',');
        out.push(b'0' + state_code(tick.state));
        out.push(b',');
        out.push(if tick.switched { b'1' } else { b'0' });
        for q in 0..QUANTITIES.len() {
            for j in 0..self.dof {
                out.push(b',');
                text.cell(q, j).csv(out);
            }
        }
        out.push(b'\n');
        Ok(())
    }

    fn event(&mut self, index: u64, event: &Event) -> Result<(), LogError> {
        let f = self.events.as_mut().ok_or(LogError::Finished)?;
        self.json.clear();
        event_fields_json(&event.kind, self.dof, &mut self.json);
        let out = f.buffer();
        f64_csv(out, event.time);
        out.push(b',');
        u64_text(out, index);
        out.push(b',');
        out.extend_from_slice(event.kind.name().as_bytes());
        out.push(b',');
        if let Some(m) = event_move_id(&event.kind) {
            u64_text(out, m as u64);
        }
        out.push(b',');
        if let Some(j) = event_joint(&event.kind) {
            u64_text(out, j as u64);
        }
        out.push(b',');
        // a quoted cell: quotes doubled (JSON escapes newlines, so none is raw)
        out.push(b'"');
        for &b in &self.json {
            if b == b'"' {
                out.push(b'"');
            }
            out.push(b);
        }
        out.push(b'"');
        out.push(b'\n');
        Ok(())
    }

    fn flush(&mut self) -> Result<(), LogError> {
        for f in [&mut self.ticks, &mut self.events].into_iter().flatten() {
            f.write_out().map_err(|e| f.io_error(e))?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), LogError> {
        for slot in [&mut self.ticks, &mut self.events] {
            if let Some(mut f) = slot.take() {
                f.close().map_err(|e| f.io_error(e))?;
            }
        }
        Ok(())
    }
}
