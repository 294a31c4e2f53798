//! Run logs: one model of what a run records, and sinks that write it to files users' tools
//! open, as the run goes (the paper's Appendix A, kept).
//!
//! # The model
//!
//! Each tick (one control period) the log keeps, from an [`experiment::Tick`](crate::experiment::Tick):
//! its index from 0 (`tick`), the plant time of the command (`t`, s), the time of the reading
//! the controller used (`t_meas`, s), the controller's state ([`state_code`]) and whether the
//! tick replaced the reference (`switched`), and, per joint, every [`Quantity`] of
//! [`QUANTITIES`]: measured position and velocity, planned position, velocity and
//! acceleration, the tracking errors (planned minus measured position; the integrated velocity
//! error the supervisor watches), the torque command and whether it was clamped. Units are SI:
//! rad, rad/s, rad/s², N·m for a revolute joint, m, m/s, m/s², N for a prismatic one
//! ([`Unit::symbol`]); every file says them. What only a simulation knows (the true link and
//! rotor states) is not logged: a log from hardware holds the same columns. (The one use of
//! the truth: the MCAP file's link poses on `/tf` are those at the true link positions, where
//! they are finite, so that the arm drawn is where the arm was.)
//!
//! Each [`Event`] of the controller is kept with the tick it was raised in: its time (s), its
//! kind ([`EventKind::name`](crate::control::EventKind::name)), the move and joint it names,
//! and its other fields as a JSON object ([`event_fields_json`]), in the units the
//! [`EventKind`](crate::control::EventKind) documentation gives.
//!
//! # Sinks
//!
//! * [`CsvSink`]: `ticks.csv`, one row per tick and one column per joint and quantity, units
//!   in the header (`q_meas_0 [rad]`); `events.csv`, one row per event (time, tick, kind, move,
//!   joint, fields as JSON). `numpy.loadtxt(path, delimiter=",", skiprows=1)` reads the ticks.
//! * [`McapSink`]: an MCAP file with JSON-schema channels `/joint_state`, `/setpoint`,
//!   `/tracking_error`, `/command` (one message per tick on each, log time = `t` in ns) and
//!   `/events`: it opens in Foxglove and PlotJuggler, and in the `mcap` Python and Rust readers.
//!   With the header's [`LogHeader::model`] (what [`LogHeader::new`] sets) it also holds the arm
//!   for Foxglove's 3-D panel: its URDF (the one it was read from, or else one written by
//!   [`to_urdf`](crate::arm::urdf_writer::to_urdf)), as the attachment
//!   `robot_description.urdf` and one message on `/robot_description`, and its link poses as `foxglove.FrameTransforms` on `/tf`, every [`LogHeader::transforms_every`]
//!   ticks (10 by default).
//!
//! Both implement [`RunSink`]; a pair of sinks is one sink; a [`Recorder`] drives one from the
//! experiment loop and decides when it flushes (a [`BackgroundRecorder`] does the same from a
//! thread of its own, the loop only queueing each tick). [`run_scheduled`](crate::experiment::run_scheduled)
//! hands each tick's events to it with the tick (the closure of
//! [`run_with`](crate::experiment::run_with) gets the ticks only: record them with no events
//! there, and the events it returns are then not in the files):
//!
//! ```no_run
//! use armctl::arm::ArmModel;
//! use armctl::control::{Controller, ControllerConfig};
//! use armctl::experiment::{run_scheduled, Move, RunOptions};
//! use armctl::log::{CsvSink, FlushPolicy, LogHeader, McapSink, Recorder};
//! use armctl::sim::{Plant, PlantConfig};
//!
//! let arm = ArmModel::vicarm();
//! let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 1)?;
//! let mut controller = Controller::new(arm.clone(), ControllerConfig::paper())?;
//! let header = LogHeader::new(&arm, plant.config().dt);
//! let sinks = (CsvSink::create("out/ticks.csv", "out/events.csv", &header)?, McapSink::create("out/run.mcap", &header)?);
//! let mut recorder = Recorder::new(sinks, FlushPolicy::default());
//! let moves = [Move::to(&[0.2, 0.3, -0.2, 0.0, 0.0, 0.0])];
//! run_scheduled(&mut plant, &mut controller, &moves, &[], &RunOptions::default(), |tick, events| {
//!     recorder.record(tick, events).map(|_| ()).map_err(|e| e.to_string())
//! })?;
//! recorder.finish()?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Written as the run goes: what a killed run leaves
//!
//! Between two flushes a sink writes nothing to its files: rows and messages are formatted into
//! memory. A flush hands everything since the last one to the operating system in one write
//! per file, ending on a whole record: a CSV row with its newline, a whole MCAP chunk (with its
//! CRC) and its message indexes. So a run killed at any instant, `SIGKILL` included, leaves
//! files that hold every tick up to the last flush, and nothing after it but, at worst, the
//! beginning of the next flush's write: a CSV line without its newline, an MCAP chunk cut short
//! (readers drop the first, the `mcap` reader's CRC check refuses the second). An MCAP file
//! that was not finished has no summary section and no footer: read it linearly (Python:
//! `mcap.reader.NonSeekingReader(f, validate_crcs=True)`, stopping at the first error). The
//! data reaches the kernel, not the disk: a kill of the process loses nothing flushed, a power
//! cut may.
//!
//! The [`Recorder`] flushes every [`FlushPolicy::ticks`] ticks (default 100: 0.1 s of
//! simulated time at 1 kHz), and at the end; optionally also whenever [`FlushPolicy::wall`] of
//! wall time has passed since the last flush (off by default: a flush cuts an MCAP chunk, so a
//! wall-time flush would make the file's bytes depend on the machine's speed, where the default
//! keeps every byte of a log a function of the run alone).
//!
//! # Cost
//!
//! A sink allocates nothing per tick beyond its buffers, which reach their size within the
//! first flushes and are then reused (the MCAP writer keeps its own per-chunk message
//! indexes: some 65 allocations per chunk of 100 ticks). A [`Recorder`] formats each tick's
//! numbers once ([`TickText`]) for all its sinks. On the paper's closed loop (2.1 µs a tick
//! without a log), a `Recorder` in the loop adds 1.4 µs a tick for the CSV (1.7×), 2.6 µs for
//! the MCAP file (2.3×), 3.0 µs for both (2.5×). A [`BackgroundRecorder`] moves that work to a
//! thread of its own: the loop then pays 0.04 µs a tick (1.02×), and a simulation that runs as
//! fast as it can finishes both files in 1.6–2.0× the time of a run with no log (the writer,
//! at 2.9 µs a tick, sets the pace): `benches/log.rs`, BENCHMARKS.md.

mod background;
mod csv;
mod file;
mod json;
mod mcap;

pub use self::background::{BackgroundRecorder, DEFAULT_QUEUE};
pub use self::csv::CsvSink;
pub use self::json::event_fields_json;
pub use self::mcap::{
    McapSink, DESCRIPTION_ATTACHMENT, DESCRIPTION_SCHEMA, DESCRIPTION_TOPIC, TRANSFORMS_SCHEMA,
    TRANSFORMS_TOPIC, WORLD_FRAME,
};

use crate::arm::{ArmModel, JointKind};
use crate::control::{ControlState, Event};
use crate::experiment::Tick;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The physical dimension of a logged quantity; its unit depends on the joint's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    /// rad (revolute) or m (prismatic).
    Position,
    /// rad/s or m/s.
    Velocity,
    /// rad/s² or m/s².
    Acceleration,
    /// N·m or N.
    Effort,
    /// Dimensionless (1).
    Ratio,
}

impl Unit {
    /// The unit's symbol for a joint of `kind`, in ASCII: "rad", "rad/s", "rad/s^2", "N*m";
    /// "m", "m/s", "m/s^2", "N"; "1".
    pub fn symbol(self, kind: JointKind) -> &'static str {
        let revolute = kind == JointKind::Revolute;
        match self {
            Unit::Position => {
                if revolute {
                    "rad"
                } else {
                    "m"
                }
            }
            Unit::Velocity => {
                if revolute {
                    "rad/s"
                } else {
                    "m/s"
                }
            }
            Unit::Acceleration => {
                if revolute {
                    "rad/s^2"
                } else {
                    "m/s^2"
                }
            }
            Unit::Effort => {
                if revolute {
                    "N*m"
                } else {
                    "N"
                }
            }
            Unit::Ratio => "1",
        }
    }
}

/// The MCAP channels a tick is written to (events go to `/events`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `/joint_state`: what the sensors read.
    JointState,
    /// `/setpoint`: the controller's reference, its state.
    Setpoint,
    /// `/tracking_error`: planned minus measured.
    TrackingError,
    /// `/command`: the torque command and its saturation.
    Command,
}

impl Channel {
    /// Every tick channel, in the order messages are written.
    pub const ALL: [Channel; 4] = [
        Channel::JointState,
        Channel::Setpoint,
        Channel::TrackingError,
        Channel::Command,
    ];

    /// The MCAP topic.
    pub fn topic(self) -> &'static str {
        match self {
            Channel::JointState => "/joint_state",
            Channel::Setpoint => "/setpoint",
            Channel::TrackingError => "/tracking_error",
            Channel::Command => "/command",
        }
    }

    /// The name of the channel's JSON schema.
    pub fn schema_name(self) -> &'static str {
        match self {
            Channel::JointState => "armctl.JointState",
            Channel::Setpoint => "armctl.Setpoint",
            Channel::TrackingError => "armctl.TrackingError",
            Channel::Command => "armctl.Command",
        }
    }

    /// What a message of the channel holds.
    pub fn description(self) -> &'static str {
        match self {
            Channel::JointState => "Measured joint positions and velocities, one per joint, at one control tick.",
            Channel::Setpoint => "The controller's reference (planned position, velocity, acceleration per joint) and its state, at one control tick.",
            Channel::TrackingError => "Planned minus measured position, and the integrated velocity error the supervisor watches, per joint, at one control tick.",
            Channel::Command => "The torque command per joint and whether the drive limit clamped it, at one control tick.",
        }
    }
}

/// One per-joint quantity of the log: its CSV column stem, the MCAP channel and field that
/// carry it, its unit and how it is read from a tick.
#[derive(Debug, Clone, Copy)]
pub struct Quantity {
    /// CSV column stem: the columns are `{column}_{joint} [{unit}]`.
    pub column: &'static str,
    /// The MCAP channel it is written to.
    pub channel: Channel,
    /// The field of that channel's message (an array, one entry per joint).
    pub field: &'static str,
    /// Its dimension.
    pub unit: Unit,
    /// What it is.
    pub description: &'static str,
    value: fn(&Tick, usize) -> f64,
}

impl Quantity {
    /// Its value for `joint` at `tick`, in the unit [`Quantity::unit`] says.
    #[inline]
    pub fn value(&self, tick: &Tick, joint: usize) -> f64 {
        (self.value)(tick, joint)
    }
}

/// Every per-joint quantity of the log, in the order of the CSV columns and of the fields of
/// each MCAP message.
pub const QUANTITIES: [Quantity; 9] = [
    Quantity {
        column: "q_meas",
        channel: Channel::JointState,
        field: "position",
        unit: Unit::Position,
        description: "measured position",
        value: |t, j| t.measured_position[j],
    },
    Quantity {
        column: "qd_meas",
        channel: Channel::JointState,
        field: "velocity",
        unit: Unit::Velocity,
        description: "measured velocity",
        value: |t, j| t.measured_velocity[j],
    },
    Quantity {
        column: "q_plan",
        channel: Channel::Setpoint,
        field: "position",
        unit: Unit::Position,
        description: "planned position",
        value: |t, j| t.reference[j].position,
    },
    Quantity {
        column: "qd_plan",
        channel: Channel::Setpoint,
        field: "velocity",
        unit: Unit::Velocity,
        description: "planned velocity",
        value: |t, j| t.reference[j].velocity,
    },
    Quantity {
        column: "qdd_plan",
        channel: Channel::Setpoint,
        field: "acceleration",
        unit: Unit::Acceleration,
        description: "planned acceleration",
        value: |t, j| t.reference[j].acceleration,
    },
    Quantity {
        column: "e_pos",
        channel: Channel::TrackingError,
        field: "position",
        unit: Unit::Position,
        description: "planned minus measured position",
        value: |t, j| t.reference[j].position - t.measured_position[j],
    },
    Quantity {
        column: "e_int",
        channel: Channel::TrackingError,
        field: "integrated",
        unit: Unit::Position,
        description: "integrated velocity error (the supervisor's E1)",
        value: |t, j| t.integrated_error[j],
    },
    Quantity {
        column: "tau_cmd",
        channel: Channel::Command,
        field: "effort",
        unit: Unit::Effort,
        description: "torque (force) command",
        value: |t, j| t.command[j],
    },
    Quantity {
        column: "sat",
        channel: Channel::Command,
        field: "saturation",
        unit: Unit::Ratio,
        description: "+1 clamped at the drive's upper limit, -1 at the lower, 0 inside",
        value: |t, j| t.saturation[j],
    },
];

/// The controller's state as a number, for the CSV: 0 idle, 1 moving, 2 hovering, 3 holding,
/// 4 fault.
pub fn state_code(state: ControlState) -> u8 {
    match state {
        ControlState::Idle => 0,
        ControlState::Moving => 1,
        ControlState::Hovering => 2,
        ControlState::Holding => 3,
        ControlState::Fault => 4,
    }
}

/// What a log says about the run as a whole: the arm, its joints, the period, and any other
/// facts (scenario, seed) as key–value pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct LogHeader {
    /// The arm's name.
    pub arm: String,
    /// Each joint's name.
    pub joint_names: Vec<String>,
    /// Each joint's kind (it sets the units).
    pub joint_kinds: Vec<JointKind>,
    /// Control period, s.
    pub dt: f64,
    /// Other facts, written into the MCAP metadata record.
    pub metadata: Vec<(String, String)>,
    /// The arm's model (its [`joints`](ArmModel::joints) those of the header): with it, the
    /// MCAP file carries the arm's description (URDF) and its link poses on `/tf`, what
    /// Foxglove's 3-D panel draws the arm from. `None`: neither is written.
    pub model: Option<ArmModel>,
    /// Ticks between two `/tf` messages of the MCAP file: one message every this many ticks
    /// from tick 0 (default [`DEFAULT_TRANSFORMS_EVERY`]: 100 Hz at 1 kHz); 0 writes no `/tf`.
    pub transforms_every: u64,
}

/// Default [`LogHeader::transforms_every`]: the link poses every 10th tick (100 Hz at 1 kHz,
/// more than a viewer redraws).
pub const DEFAULT_TRANSFORMS_EVERY: u64 = 10;

impl LogHeader {
    /// The header of a run of `model` at period `dt` (s).
    pub fn new(model: &ArmModel, dt: f64) -> Self {
        Self {
            arm: model.name.clone(),
            joint_names: model.joints().iter().map(|j| j.name.clone()).collect(),
            joint_kinds: model.joints().iter().map(|j| j.kind).collect(),
            dt,
            metadata: Vec::new(),
            model: Some(model.clone()),
            transforms_every: DEFAULT_TRANSFORMS_EVERY,
        }
    }

    /// This header with one more fact.
    pub fn with(mut self, key: &str, value: &str) -> Self {
        self.metadata.push((key.to_string(), value.to_string()));
        self
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joint_kinds.len()
    }
}

/// Why a log could not be written.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be created or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The MCAP writer refused.
    #[error("{}: MCAP: {source}", path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What the writer said.
        source: ::mcap::McapError,
    },
    /// The header is unusable: no joints, or more than [`MAX_DOF`](crate::MAX_DOF).
    #[error("a log needs between 1 and {max} joints, the header has {got}")]
    JointCount {
        /// Joints in the header.
        got: usize,
        /// The most a log holds.
        max: usize,
    },
    /// The header's [`LogHeader::model`] has another number of joints than the header.
    #[error("the log header has {header} joints, its arm model {model}")]
    ModelJoints {
        /// Joints in the header.
        header: usize,
        /// Joints in the model.
        model: usize,
    },
    /// Something was given to a sink after [`RunSink::finish`].
    #[error("the log is already finished")]
    Finished,
    /// A [`BackgroundRecorder`]'s writer thread could not start or stopped without an error
    /// of its own.
    #[error("log writer: {reason}")]
    Writer {
        /// What happened.
        reason: String,
    },
}

/// A tick's numbers as text (the shortest form that reads back to the same bits), formatted
/// once per tick by a [`Recorder`] for all its sinks: the CSV and the MCAP file then copy the
/// same text instead of each formatting some sixty numbers a tick.
#[derive(Clone)]
pub struct TickText {
    joints: usize,
    time: json::Slot,
    measurement_time: json::Slot,
    cells: [[json::Slot; crate::MAX_DOF]; QUANTITIES.len()],
}

impl std::fmt::Debug for TickText {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TickText")
            .field("joints", &self.joints)
            .finish_non_exhaustive()
    }
}

impl Default for TickText {
    fn default() -> Self {
        Self {
            joints: 0,
            time: json::Slot::EMPTY,
            measurement_time: json::Slot::EMPTY,
            cells: [[json::Slot::EMPTY; crate::MAX_DOF]; QUANTITIES.len()],
        }
    }
}

impl TickText {
    /// Format `tick`'s times and every [`Quantity`] of its first `joints` joints (at most
    /// [`MAX_DOF`](crate::MAX_DOF)).
    pub fn fill(&mut self, tick: &Tick, joints: usize) {
        let n = joints.min(crate::MAX_DOF);
        self.joints = n;
        self.time.set(tick.time);
        self.measurement_time.set(tick.measurement_time);
        for (row, q) in self.cells.iter_mut().zip(&QUANTITIES) {
            for (j, cell) in row.iter_mut().enumerate().take(n) {
                cell.set(q.value(tick, j));
            }
        }
    }

    /// Joints formatted by the last [`TickText::fill`].
    pub fn joints(&self) -> usize {
        self.joints
    }

    pub(crate) fn time(&self) -> &json::Slot {
        &self.time
    }

    pub(crate) fn measurement_time(&self) -> &json::Slot {
        &self.measurement_time
    }

    /// The text of quantity `q` (its index in [`QUANTITIES`]) for `joint`.
    pub(crate) fn cell(&self, q: usize, joint: usize) -> &json::Slot {
        &self.cells[q][joint]
    }
}

/// Where a run log goes. The [`Recorder`] calls it once per tick, once per event (after the
/// tick it was raised in), and flushes it as its [`FlushPolicy`] says.
pub trait RunSink {
    /// Take tick number `index` (from 0, consecutive).
    fn tick(&mut self, index: u64, tick: &Tick) -> Result<(), LogError>;
    /// How many joints' numbers this sink takes as [`TickText`] (0: it takes none, and
    /// [`RunSink::tick_text`] is not called).
    fn text_joints(&self) -> usize {
        0
    }
    /// Take tick number `index` with its numbers already formatted (for
    /// [`RunSink::text_joints`] joints); by default the text is ignored.
    fn tick_text(&mut self, index: u64, tick: &Tick, text: &TickText) -> Result<(), LogError> {
        let _ = text;
        self.tick(index, tick)
    }
    /// Take an event raised during tick `index`.
    fn event(&mut self, index: u64, event: &Event) -> Result<(), LogError>;
    /// Hand everything taken so far to the operating system, ending on a whole record, so the
    /// files read back to here even if the process dies next.
    fn flush(&mut self) -> Result<(), LogError>;
    /// Flush and close (the MCAP summary and footer); nothing may be taken after.
    fn finish(&mut self) -> Result<(), LogError>;
}

impl<A: RunSink, B: RunSink> RunSink for (A, B) {
    fn tick(&mut self, index: u64, tick: &Tick) -> Result<(), LogError> {
        self.0.tick(index, tick)?;
        self.1.tick(index, tick)
    }
    fn text_joints(&self) -> usize {
        self.0.text_joints().max(self.1.text_joints())
    }
    fn tick_text(&mut self, index: u64, tick: &Tick, text: &TickText) -> Result<(), LogError> {
        let wants = [self.0.text_joints(), self.1.text_joints()];
        for (sink, wants) in [
            (&mut self.0 as &mut dyn RunSink, wants[0]),
            (&mut self.1 as &mut dyn RunSink, wants[1]),
        ] {
            if wants > 0 {
                sink.tick_text(index, tick, text)?;
            } else {
                sink.tick(index, tick)?;
            }
        }
        Ok(())
    }
    fn event(&mut self, index: u64, event: &Event) -> Result<(), LogError> {
        self.0.event(index, event)?;
        self.1.event(index, event)
    }
    fn flush(&mut self) -> Result<(), LogError> {
        self.0.flush()?;
        self.1.flush()
    }
    fn finish(&mut self) -> Result<(), LogError> {
        let a = self.0.finish();
        let b = self.1.finish();
        a.and(b)
    }
}

impl<S: RunSink + ?Sized> RunSink for Box<S> {
    fn tick(&mut self, index: u64, tick: &Tick) -> Result<(), LogError> {
        (**self).tick(index, tick)
    }
    fn text_joints(&self) -> usize {
        (**self).text_joints()
    }
    fn tick_text(&mut self, index: u64, tick: &Tick, text: &TickText) -> Result<(), LogError> {
        (**self).tick_text(index, tick, text)
    }
    fn event(&mut self, index: u64, event: &Event) -> Result<(), LogError> {
        (**self).event(index, event)
    }
    fn flush(&mut self) -> Result<(), LogError> {
        (**self).flush()
    }
    fn finish(&mut self) -> Result<(), LogError> {
        (**self).finish()
    }
}

/// When a [`Recorder`] flushes its sink: every `ticks` ticks, and whenever `wall` has passed
/// since the last flush, whichever comes first (`Duration::MAX`: never by wall time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlushPolicy {
    /// Ticks between flushes (at least 1).
    pub ticks: u64,
    /// Longest wall time between flushes.
    pub wall: Duration,
}

impl Default for FlushPolicy {
    /// Every 100 ticks (0.1 s of simulated time at 1 kHz), never by wall time: the same run
    /// writes the same bytes on any machine, loaded or not.
    fn default() -> Self {
        Self {
            ticks: 100,
            wall: Duration::MAX,
        }
    }
}

/// Drives a [`RunSink`] from the experiment loop: numbers the ticks, hands on the events and
/// flushes as its [`FlushPolicy`] says.
#[derive(Debug)]
pub struct Recorder<S: RunSink> {
    sink: S,
    text: Box<TickText>,
    policy: FlushPolicy,
    ticks: u64,
    flushed_ticks: u64,
    last_flush: Instant,
}

impl<S: RunSink> Recorder<S> {
    /// A recorder writing into `sink`.
    pub fn new(sink: S, policy: FlushPolicy) -> Self {
        Self {
            sink,
            text: Box::default(),
            policy: FlushPolicy {
                ticks: policy.ticks.max(1),
                ..policy
            },
            ticks: 0,
            flushed_ticks: 0,
            last_flush: Instant::now(),
        }
    }

    /// Take one tick and the events raised during it; `Ok(true)` when this call flushed.
    pub fn record(&mut self, tick: &Tick, events: &[Event]) -> Result<bool, LogError> {
        let index = self.ticks;
        let joints = self.sink.text_joints();
        if joints > 0 {
            self.text.fill(tick, joints);
            self.sink.tick_text(index, tick, &self.text)?;
        } else {
            self.sink.tick(index, tick)?;
        }
        for e in events {
            self.sink.event(index, e)?;
        }
        self.ticks += 1;
        if self.ticks - self.flushed_ticks >= self.policy.ticks || self.wall_flush_due() {
            self.flush()?;
            return Ok(true);
        }
        Ok(false)
    }

    /// Whether the policy's wall time has passed since the last flush.
    fn wall_flush_due(&self) -> bool {
        self.last_flush.elapsed() >= self.policy.wall
    }

    /// Flush now.
    pub fn flush(&mut self) -> Result<(), LogError> {
        self.sink.flush()?;
        self.flushed_ticks = self.ticks;
        self.last_flush = Instant::now();
        Ok(())
    }

    /// Ticks taken so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Ticks written out by the last flush: a killed run's files hold at least these.
    pub fn flushed_ticks(&self) -> u64 {
        self.flushed_ticks
    }

    /// The sink.
    pub fn sink(&self) -> &S {
        &self.sink
    }

    /// Finish the sink (flush, close) and hand it back.
    pub fn finish(mut self) -> Result<S, LogError> {
        self.sink.finish()?;
        self.flushed_ticks = self.ticks;
        Ok(self.sink)
    }
}

#[cfg(test)]
mod tests;
