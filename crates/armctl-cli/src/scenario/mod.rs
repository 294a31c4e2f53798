//! Scenario files for `armctl run`: an arm, its payload, medium, plant and controller
//! settings, timed plant changes and a list of moves, in TOML, checked whole before anything
//! runs.
//!
//! Every mistake is refused with the file, line, column, the key (`controller.supervisor.ease`,
//! `moves[2].target[1]`) and the reason: an unknown key, a wrong type, a missing key, a value
//! out of range (the core's own checks: `Plant::new`, `Controller::new`, the payload and tank
//! validation, with their reasons), and an illegal move (the planner's refusal, from the state
//! the queue will be in: the moves are queued on a copy of the controller at the start state,
//! in the order of their times, as the run will queue them). A move asked while earlier ones
//! are still running starts from their end, as checked; one asked after a move that ended
//! moving and was braked to rest starts from where the brake stopped, which only the run can
//! know: the run reports a refusal there as an error at that time.
//!
//! Units: SI throughout (rad, rad/s, rad/s², m, kg, kg·m², N·m, s). The controller runs at the
//! plant's period (`plant.dt`).

use armctl::arm::{ArmModel, ModelError, Payload};
use armctl::control::{
    AlarmAction, ControlError, Controller, ControllerConfig, FeedForward, Gains, IntegralMode,
    JointGains, Smoothing, VelocitySource,
};
use armctl::experiment::{Move, PlantChange, PlantChangeKind, RunOptions};
use armctl::log::{CsvSink, LogError, LogHeader, McapSink};
use armctl::nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use armctl::plan::{PlanError, Shape, Synchronization};
use armctl::sim::{Plant, PlantConfig, SensorSide, SimError, WaterTank};
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// What kind of mistake a scenario has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The file could not be read (or a file it names, a URDF).
    Io,
    /// Not TOML.
    Syntax,
    /// A key the format does not have.
    UnknownKey,
    /// A value of the wrong type (a string for a number, a scalar for an array, …).
    WrongType,
    /// A key that must be there is not.
    MissingKey,
    /// A value of the right type outside its range, or a choice that is not one of the names.
    InvalidValue,
    /// A move the planner or the controller refuses.
    IllegalMove,
}

impl ErrorKind {
    fn as_str(self) -> &'static str {
        match self {
            ErrorKind::Io => "cannot read",
            ErrorKind::Syntax => "not TOML",
            ErrorKind::UnknownKey => "unknown key",
            ErrorKind::WrongType => "wrong type",
            ErrorKind::MissingKey => "missing key",
            ErrorKind::InvalidValue => "invalid value",
            ErrorKind::IllegalMove => "illegal move",
        }
    }
}

/// A refused scenario: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// What kind of mistake.
    pub kind: ErrorKind,
    /// The scenario file.
    pub file: PathBuf,
    /// Line (from 1) and column (from 1) of the offending key or value; 0 when it has none.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
    /// The key, as a path (`plant.sensors.velocity_noise`, `moves[1].target[2]`); empty when
    /// the mistake is not in a key.
    pub key: String,
    /// Why it is refused.
    pub reason: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // a mistake with no place in the file (it cannot be read) names the file alone
        if self.line == 0 {
            write!(f, "{}: {}", self.file.display(), self.kind.as_str())?;
        } else {
            write!(
                f,
                "{}:{}:{}: {}",
                self.file.display(),
                self.line,
                self.column,
                self.kind.as_str()
            )?;
        }
        if !self.key.is_empty() {
            write!(f, ": {}", self.key)?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for ScenarioError {}

// ---------------------------------------------------------------------------------------------
// The checked scenario.

/// One move as the run will ask it.
#[derive(Debug, Clone)]
pub struct ScenarioMove {
    /// The move for the loop (joint targets; a pose resolved by inverse kinematics).
    pub motion: Move,
    /// Its label, or `move N`.
    pub label: String,
    /// Line of its table in the file.
    pub line: usize,
    /// Whether it was given as a pose.
    pub from_pose: bool,
    /// Time-to-go the check planned, s.
    pub planned_time_to_go: f64,
}

/// A checked scenario, ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file.
    pub file: PathBuf,
    /// Its name (or the file stem).
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// The arm (nominal: what the controller is told; the plant adds the payload).
    pub arm: ArmModel,
    /// How the plant simulates.
    pub plant_config: PlantConfig,
    /// Noise seed.
    pub seed: u64,
    /// Start positions, rad (m).
    pub start: Vec<f64>,
    /// The payload at the start, if any.
    pub payload: Option<Payload>,
    /// The controller's settings.
    pub controller: ControllerConfig,
    /// When the run stops.
    pub options: RunOptions,
    /// The moves, in the order the run asks them.
    pub moves: Vec<ScenarioMove>,
    /// The plant changes, in time order.
    pub changes: Vec<PlantChange>,
}

impl Scenario {
    /// Read and check the scenario at `path`.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let src = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            kind: ErrorKind::Io,
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            key: String::new(),
            reason: e.to_string(),
        })?;
        Self::parse(&src, path)
    }

    /// Check the scenario text `src`, read from `path` (a URDF it names is found beside it).
    pub fn parse(src: &str, path: &Path) -> Result<Self, ScenarioError> {
        let cx = Ctx {
            file: path,
            spans: Spans::new(src),
        };
        let f: File = toml::from_str(src).map_err(|e| cx.toml_error(&e))?;
        build(&cx, f)
    }

    /// A fresh plant: the arm with the start payload, at the start state.
    pub fn plant(&self) -> Result<Plant, SimError> {
        let mut plant = Plant::new(self.arm.clone(), self.plant_config, self.seed)?;
        plant.reset(&self.start, &vec![0.0; self.start.len()])?;
        if let Some(p) = self.payload {
            plant.set_payload(p)?;
        }
        Ok(plant)
    }

    /// A fresh controller for the nominal arm.
    pub fn controller(&self) -> Result<Controller, ControlError> {
        Controller::new(self.arm.clone(), self.controller.clone())
    }

    /// The moves for the loop.
    pub fn loop_moves(&self) -> Vec<Move> {
        self.moves.iter().map(|m| m.motion.clone()).collect()
    }

    /// The header of the run's log: the nominal arm, the period, and the facts `scenario`
    /// (its name), `scenario_file` (the path as given) and `seed`.
    pub fn log_header(&self) -> LogHeader {
        LogHeader::new(&self.arm, self.plant_config.dt)
            .with("scenario", &self.name)
            .with("scenario_file", &self.file.display().to_string())
            .with("seed", &self.seed.to_string())
    }

    /// The sinks of the run's log in the folder `out` (created if missing): [`TICKS_FILE`] and
    /// [`EVENTS_FILE`] (CSV), [`MCAP_FILE`], with [`Scenario::log_header`].
    pub fn log_sinks(&self, out: &Path) -> Result<(CsvSink, McapSink), LogError> {
        let header = self.log_header();
        Ok((
            CsvSink::create(out.join(TICKS_FILE), out.join(EVENTS_FILE), &header)?,
            McapSink::create(out.join(MCAP_FILE), &header)?,
        ))
    }
}

/// The file of a run's ticks (CSV) in its log folder.
pub const TICKS_FILE: &str = "ticks.csv";
/// The file of a run's events (CSV) in its log folder.
pub const EVENTS_FILE: &str = "events.csv";
/// The run's MCAP file in its log folder.
pub const MCAP_FILE: &str = "run.mcap";

mod build;
mod keys;
mod schema;
mod spans;

use build::*;
use keys::*;
use schema::*;
use spans::*;
