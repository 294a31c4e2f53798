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
// The file's shape. Every table refuses keys it does not know; everything but the arm and the
// moves has a default.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Option<String>,
    description: Option<String>,
    arm: ArmSection,
    payload: Option<PayloadSpec>,
    medium: Option<TankSpec>,
    #[serde(default)]
    plant: PlantSection,
    #[serde(default)]
    controller: ControllerSection,
    #[serde(default)]
    run: RunSection,
    moves: Vec<MoveSpec>,
    #[serde(default)]
    changes: Vec<ChangeSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmSection {
    model: Option<String>,
    urdf: Option<String>,
    tip_link: Option<String>,
    start: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct PayloadSpec {
    mass: f64,
    #[serde(default)]
    com: [f64; 3],
    #[serde(default)]
    inertia: [f64; 6],
}

impl PayloadSpec {
    fn payload(&self) -> Payload {
        Payload::from_components(self.mass, self.com, self.inertia)
    }
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct TankSpec {
    min: [f64; 3],
    max: [f64; 3],
    #[serde(default)]
    linear_drag: f64,
    #[serde(default)]
    quadratic_drag: f64,
}

impl TankSpec {
    /// Each corner's coordinates finite, at its own key (`medium.min[2]`): the plant's check
    /// names only "the tank corner".
    fn check(&self, cx: &Ctx, key: &str) -> Result<(), ScenarioError> {
        for (corner, v) in [("min", &self.min), ("max", &self.max)] {
            if let Some(k) = (0..3).find(|&k| !v[k].is_finite()) {
                return Err(cx.invalid(
                    &format!("{key}.{corner}[{k}]"),
                    format!("{} is not a finite number", v[k]),
                ));
            }
        }
        if let Some(k) = (0..3).find(|&k| self.min[k] > self.max[k]) {
            return Err(cx.invalid(
                &format!("{key}.min[{k}]"),
                format!(
                    "{} is above max[{k}] = {}: the lower corner must not exceed the upper one",
                    self.min[k], self.max[k]
                ),
            ));
        }
        Ok(())
    }

    fn tank(&self) -> WaterTank {
        WaterTank {
            min: self.min,
            max: self.max,
            linear_drag: self.linear_drag,
            quadratic_drag: self.quadratic_drag,
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlantSection {
    dt: Option<f64>,
    seed: Option<u64>,
    substeps: Option<u32>,
    backlash_substeps: Option<u32>,
    current_limit: Option<bool>,
    back_emf: Option<bool>,
    armature: Option<bool>,
    viscous: Option<bool>,
    coulomb: Option<bool>,
    stiction: Option<bool>,
    backlash: Option<bool>,
    backlash_frequency: Option<f64>,
    backlash_damping_ratio: Option<f64>,
    end_stops: Option<bool>,
    end_stop_frequency: Option<f64>,
    end_stop_damping_ratio: Option<f64>,
    #[serde(default)]
    sensors: SensorSection,
    #[serde(default)]
    brakes: BrakeSection,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Side {
    Motor,
    Link,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorSection {
    side: Option<Side>,
    encoder_counts: Option<u32>,
    velocity_noise: Option<f64>,
    velocity_noise_floor: Option<f64>,
    delay_ticks: Option<usize>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct BrakeSection {
    enabled: Option<bool>,
    engaged_at_start: Option<bool>,
    release_on_command: Option<bool>,
    release_threshold: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum SchemeChoice {
    Model,
    Paper,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum AccelerationDefaultsChoice {
    StartPose,
    PerMove,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum SupervisorModeChoice {
    Feasibility,
    Paper,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObserverSection {
    enabled: Option<bool>,
    bandwidth: Option<f64>,
    velocity_bandwidth: Option<f64>,
    tachometer_gain: Option<f64>,
    compensation: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum GainsChoice {
    Tuned,
    Paper,
    TorqueScaled,
    Custom,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerSection {
    scheme: Option<SchemeChoice>,
    gains: Option<GainsChoice>,
    custom_gains: Option<Vec<JointGainsSpec>>,
    max_velocity: Option<Vec<f64>>,
    max_acceleration: Option<Vec<f64>>,
    max_torque: Option<Vec<f64>>,
    alarm_error: Option<Vec<f64>>,
    acceleration_margin: Option<f64>,
    acceleration_defaults: Option<AccelerationDefaultsChoice>,
    saturation_ticks: Option<usize>,
    stale_after: Option<f64>,
    max_torque_rate: Option<Vec<f64>>,
    max_jerk: Option<Vec<f64>>,
    stall_ticks: Option<usize>,
    arrival_position: Option<f64>,
    arrival_velocity: Option<f64>,
    #[serde(default)]
    servo: ServoSection,
    #[serde(default)]
    supervisor: SupervisorSection,
    #[serde(default)]
    plan: PlanSection,
    observer: Option<ObserverSection>,
    identify_payload: Option<bool>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointGainsSpec {
    proportional: f64,
    integral: f64,
    derivative: f64,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum IntegralChoice {
    Strict,
    Averaged,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum SmoothingChoice {
    Off,
    VelocityInput,
    CommandOutput,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum VelocityChoice {
    Tachometer,
    EncoderDifference,
    Observer,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ServoSection {
    integral: Option<IntegralChoice>,
    integral_horizon: Option<f64>,
    strict_integral_when_holding: Option<bool>,
    smoothing: Option<SmoothingChoice>,
    smoothing_memory: Option<usize>,
    velocity: Option<VelocityChoice>,
    feedforward_acceleration: Option<bool>,
    feedforward_gravity: Option<bool>,
    bumpless_time_constant: Option<f64>,
    integral_deadband: Option<f64>,
    integral_closing_horizon: Option<f64>,
    model_feedforward: Option<bool>,
    payload_feedforward: Option<bool>,
    gain_schedule: Option<bool>,
    coupled_feedback: Option<bool>,
    coupled_rate_limit: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ActionChoice {
    Replan,
    AbortAndHold,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SupervisorSection {
    enabled: Option<bool>,
    mode: Option<SupervisorModeChoice>,
    predict: Option<bool>,
    action: Option<ActionChoice>,
    ease: Option<f64>,
    min_fraction: Option<f64>,
    max_replans: Option<u32>,
    replan_latency: Option<f64>,
    forbid_overspeed: Option<bool>,
    min_samples: Option<usize>,
    state_samples: Option<usize>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum SyncChoice {
    Paper,
    Exact,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ShapeChoice {
    Spread,
    Trapezoid,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanSection {
    synchronization: Option<SyncChoice>,
    shape: Option<ShapeChoice>,
    daring_fraction: Option<f64>,
    reject_illogical: Option<bool>,
    forbid_overspeed: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunSection {
    max_duration: Option<f64>,
    stop_when_settled: Option<bool>,
    settle: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MoveSpec {
    at: Option<f64>,
    target: Option<Vec<f64>>,
    pose: Option<PoseSpec>,
    velocity: Option<Vec<f64>>,
    label: Option<String>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseSpec {
    position: [f64; 3],
    rpy: Option<[f64; 3]>,
    quaternion: Option<[f64; 4]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChangeSpec {
    at: f64,
    payload: Option<PayloadSpec>,
    drop_payload: Option<bool>,
    medium: Option<TankSpec>,
    leave_medium: Option<bool>,
    brakes: Option<bool>,
}

// ---------------------------------------------------------------------------------------------
// Where keys are in the file.

/// Every key and array element of the document with its path, the span of its key (for an
/// element: of itself) and of its value.
struct Spans {
    src: String,
    entries: Vec<(String, Range<usize>, Range<usize>)>,
}

impl Spans {
    fn new(src: &str) -> Self {
        let mut entries = Vec::new();
        if let Ok(root) = DeTable::parse(src) {
            walk_table(root.get_ref(), "", &mut entries);
        }
        Self {
            src: src.to_string(),
            entries,
        }
    }

    /// The value span of `path`, else its key's, else that of the nearest enclosing path that is
    /// in the file.
    fn locate(&self, path: &str) -> Option<Range<usize>> {
        let mut p = path.to_string();
        loop {
            if let Some((_, k, v)) = self.entries.iter().find(|(q, _, _)| *q == p) {
                return Some(if v.start < v.end {
                    v.clone()
                } else {
                    k.clone()
                });
            }
            let cut = p.rfind(['.', '['])?;
            p.truncate(cut);
        }
    }

    /// The path of the innermost key or element whose key or value holds `span`: the value a
    /// type error points at, the key an unknown-field error points at, the table a
    /// missing-field error points at (none for the document itself).
    fn path_at(&self, span: &Range<usize>) -> Option<String> {
        if span.is_empty() {
            return None; // the document as a whole
        }
        let inside =
            |r: &Range<usize>| r.start <= span.start && span.end <= r.end && r.start < r.end;
        self.entries
            .iter()
            .filter(|(_, k, v)| inside(k) || inside(v))
            .min_by_key(|(_, k, v)| if inside(k) { 0 } else { v.len() + 1 })
            .map(|(p, _, _)| p.clone())
    }

    fn line_col(&self, offset: usize) -> (usize, usize) {
        // bytes, not chars: an offset inside a character cannot panic here
        let before = &self.src.as_bytes()[..offset.min(self.src.len())];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let col = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(before.len(), |i| before.len() - i - 1)
            + 1;
        (line, col)
    }
}

fn walk_table(t: &DeTable<'_>, prefix: &str, out: &mut Vec<(String, Range<usize>, Range<usize>)>) {
    for (k, v) in t.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        out.push((path.clone(), k.span(), v.span()));
        walk_value(v, &path, out);
    }
}

fn walk_value(
    v: &Spanned<DeValue<'_>>,
    path: &str,
    out: &mut Vec<(String, Range<usize>, Range<usize>)>,
) {
    match v.get_ref() {
        DeValue::Table(t) => walk_table(t, path, out),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push((p.clone(), e.span(), e.span()));
                walk_value(e, &p, out);
            }
        }
        _ => {}
    }
}

/// Builds errors that point into one file.
struct Ctx<'a> {
    file: &'a Path,
    spans: Spans,
}

impl Ctx<'_> {
    fn at(&self, kind: ErrorKind, key: &str, reason: impl Into<String>) -> ScenarioError {
        let (line, column) = self
            .spans
            .locate(key)
            .map_or((0, 0), |s| self.spans.line_col(s.start));
        ScenarioError {
            kind,
            file: self.file.to_path_buf(),
            line,
            column,
            key: key.to_string(),
            reason: reason.into(),
        }
    }

    fn invalid(&self, key: &str, reason: impl Into<String>) -> ScenarioError {
        self.at(ErrorKind::InvalidValue, key, reason)
    }

    /// A serde error of the file's shape, classified and placed.
    fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        let msg = e.message().trim().to_string();
        let kind = if msg.starts_with("unknown field") {
            ErrorKind::UnknownKey
        } else if msg.starts_with("invalid type") || msg.starts_with("invalid length") {
            ErrorKind::WrongType
        } else if msg.starts_with("missing field") {
            ErrorKind::MissingKey
        } else if msg.starts_with("unknown variant") || msg.starts_with("invalid value") {
            ErrorKind::InvalidValue
        } else {
            ErrorKind::Syntax
        };
        let span = e.span();
        let (line, column) = span
            .as_ref()
            .map_or((0, 0), |s| self.spans.line_col(s.start));
        let mut key = span
            .and_then(|s| self.spans.path_at(&s))
            .unwrap_or_default();
        match kind {
            ErrorKind::UnknownKey => {
                // the span is the unknown key's own: name it, and say where it sits
                if let Some(name) = between(&msg, "unknown field `", "`") {
                    if !key.ends_with(name) {
                        key = if key.is_empty() {
                            name.to_string()
                        } else {
                            format!("{key}.{name}")
                        };
                    }
                }
            }
            ErrorKind::MissingKey => {
                if let Some(name) = between(&msg, "missing field `", "`") {
                    key = if key.is_empty() {
                        name.to_string()
                    } else {
                        format!("{key}.{name}")
                    };
                }
            }
            _ => {}
        }
        ScenarioError {
            kind,
            file: self.file.to_path_buf(),
            line,
            column,
            key,
            reason: msg,
        }
    }
}

fn between<'a>(s: &'a str, open: &str, close: &str) -> Option<&'a str> {
    let start = s.find(open)? + open.len();
    let len = s[start..].find(close)?;
    Some(&s[start..start + len])
}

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

fn builtin(name: &str) -> Option<ArmModel> {
    match name {
        "vicarm" => Some(ArmModel::vicarm()),
        "puma560" => Some(ArmModel::puma560()),
        "stanford" => Some(ArmModel::stanford()),
        _ => None,
    }
}

fn check_len(cx: &Ctx, key: &str, v: &[f64], n: usize, what: &str) -> Result<(), ScenarioError> {
    if v.len() != n {
        return Err(cx.at(
            ErrorKind::WrongType,
            key,
            format!("{what} has {} entries; the arm has {n} joints", v.len()),
        ));
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(cx.invalid(
                &format!("{key}[{i}]"),
                format!("{x} is not a finite number"),
            ));
        }
    }
    Ok(())
}

/// The scenario key of a quantity the controller names in its refusal.
fn controller_key(quantity: &str, joint: Option<usize>) -> String {
    let base = match quantity {
        "dt" => "plant.dt".to_string(),
        "servo.integral.horizon" => "controller.servo.integral_horizon".to_string(),
        "servo.smoothing" => "controller.servo.smoothing_memory".to_string(),
        "servo.feedforward.payload" => "controller.servo.payload_feedforward".to_string(),
        q if q.starts_with("gains.") => {
            return format!(
                "controller.custom_gains[{}].{}",
                joint.unwrap_or(0),
                &q["gains.".len()..]
            );
        }
        q => format!("controller.{q}"),
    };
    match joint {
        Some(j)
            if [
                "controller.max_velocity",
                "controller.max_acceleration",
                "controller.max_torque",
                "controller.alarm_error",
                "controller.max_torque_rate",
                "controller.max_jerk",
            ]
            .contains(&base.as_str()) =>
        {
            format!("{base}[{j}]")
        }
        _ => base,
    }
}

fn controller_error(cx: &Ctx, e: &ControlError) -> ScenarioError {
    match e {
        ControlError::InvalidConfig(armctl::InvalidSetting {
            joint,
            quantity,
            value,
            reason,
        }) => {
            let j = joint.map(|j| format!("joint {j}: ")).unwrap_or_default();
            cx.invalid(
                &controller_key(quantity, *joint),
                format!("{j}{value} {reason}"),
            )
        }
        ControlError::Length {
            what,
            expected,
            got,
        } => cx.at(
            ErrorKind::WrongType,
            &controller_key(what, None),
            format!("{got} entries; the arm has {expected} joints"),
        ),
        ControlError::NotFinite {
            joint,
            quantity,
            value,
        } => cx.invalid(
            &controller_key(quantity, Some(*joint)),
            format!("{value} is not a finite number"),
        ),
        other => cx.invalid("controller", other.to_string()),
    }
}

fn plant_key(quantity: &str) -> &'static str {
    match quantity {
        "dt" => "plant.dt",
        "substeps" => "plant.substeps",
        "backlash_substeps" => "plant.backlash_substeps",
        "backlash_frequency" => "plant.backlash_frequency",
        "backlash_damping_ratio" => "plant.backlash_damping_ratio",
        "end_stop_frequency" => "plant.end_stop_frequency",
        "end_stop_damping_ratio" => "plant.end_stop_damping_ratio",
        "brake_release_threshold" => "plant.brakes.release_threshold",
        "velocity_noise" => "plant.sensors.velocity_noise",
        "velocity_noise_floor" => "plant.sensors.velocity_noise_floor",
        "encoder_counts" => "plant.sensors.encoder_counts",
        "delay_ticks" => "plant.sensors.delay_ticks",
        "back_emf" => "plant.back_emf",
        "rotor_inertia" => "plant.armature",
        "tank corner" => "medium",
        "linear_drag" => "medium.linear_drag",
        "quadratic_drag" => "medium.quadratic_drag",
        _ => "plant",
    }
}

fn plant_error(cx: &Ctx, e: &SimError, medium_key: &str) -> ScenarioError {
    match e {
        SimError::InvalidConfig(armctl::InvalidSetting {
            joint,
            quantity,
            value,
            reason,
        }) => {
            let mut key = plant_key(quantity).to_string();
            if key.starts_with("medium") {
                key = key.replacen("medium", medium_key, 1);
            }
            let j = joint.map(|j| format!("joint {j}: ")).unwrap_or_default();
            cx.invalid(&key, format!("{j}{quantity} = {value}: {reason}"))
        }
        SimError::DragTooStiff { .. } => cx.invalid(medium_key, e.to_string()),
        other => cx.invalid("plant", other.to_string()),
    }
}

fn payload_error(cx: &Ctx, key: &str, e: &SimError) -> ScenarioError {
    match e {
        SimError::Model(ModelError::InvalidArmParameter {
            quantity,
            value,
            reason,
            ..
        }) => {
            let field = match *quantity {
                "mass" => "mass",
                "centre of mass" => "com",
                _ => "inertia",
            };
            cx.invalid(
                &format!("{key}.{field}"),
                format!("{quantity} = {value}: {reason}"),
            )
        }
        other => cx.invalid(key, other.to_string()),
    }
}

fn pose_of(cx: &Ctx, key: &str, p: &PoseSpec) -> Result<Isometry3<f64>, ScenarioError> {
    for (i, x) in p.position.iter().enumerate() {
        if !x.is_finite() {
            return Err(cx.invalid(
                &format!("{key}.position[{i}]"),
                format!("{x} is not a finite number"),
            ));
        }
    }
    let rotation = match (p.rpy, p.quaternion) {
        (Some(_), Some(_)) => return Err(cx.invalid(key, "give rpy or quaternion, not both")),
        (None, None) => return Err(cx.at(ErrorKind::MissingKey, &format!("{key}.rpy"), "a pose needs its orientation: rpy = [roll, pitch, yaw] (rad) or quaternion = [w, x, y, z]")),
        (Some([r, pi, y]), None) => {
            if ![r, pi, y].iter().all(|v| v.is_finite()) {
                return Err(cx.invalid(&format!("{key}.rpy"), "must be finite"));
            }
            UnitQuaternion::from_euler_angles(r, pi, y)
        }
        (None, Some([w, x, y, z])) => {
            let q = Quaternion::new(w, x, y, z);
            let norm = q.norm();
            if !(norm.is_finite() && (norm - 1.0).abs() < 1e-6) {
                return Err(cx.invalid(&format!("{key}.quaternion"), format!("norm {norm}: a rotation's quaternion has norm 1")));
            }
            UnitQuaternion::from_quaternion(q)
        }
    };
    Ok(Isometry3::from_parts(
        Translation3::new(p.position[0], p.position[1], p.position[2]),
        rotation,
    ))
}

fn plan_reason(e: &PlanError) -> String {
    format!("the planner refuses it ({}): {e}", e.kind())
}

fn build(cx: &Ctx, f: File) -> Result<Scenario, ScenarioError> {
    // the arm
    let arm = match (&f.arm.model, &f.arm.urdf) {
        (Some(_), Some(_)) => return Err(cx.invalid("arm.urdf", "give model or urdf, not both")),
        (None, None) => return Err(cx.at(ErrorKind::MissingKey, "arm.model", "the arm: model = \"vicarm\", \"puma560\" or \"stanford\", or urdf = \"path/to/arm.urdf\"")),
        (Some(name), None) => {
            if f.arm.tip_link.is_some() {
                return Err(cx.invalid("arm.tip_link", "tip_link goes with urdf"));
            }
            builtin(name).ok_or_else(|| cx.invalid("arm.model", format!("unknown arm `{name}`: the built-in arms are vicarm, puma560, stanford")))?
        }
        (None, Some(rel)) => {
            let p = cx.file.parent().unwrap_or(Path::new(".")).join(rel);
            if !p.is_file() {
                return Err(cx.at(ErrorKind::Io, "arm.urdf", format!("{}: no such file", p.display())));
            }
            ArmModel::from_urdf_file_with_tip(&p, f.arm.tip_link.as_deref()).map_err(|e| cx.invalid("arm.urdf", format!("{}: {e}", p.display())))?
        }
    };
    let n = arm.dof();
    let start = match &f.arm.start {
        Some(s) => {
            check_len(cx, "arm.start", s, n, "the start")?;
            s.clone()
        }
        None => arm
            .joints()
            .iter()
            .map(|j| 0.0f64.clamp(j.min_position, j.max_position))
            .collect(),
    };
    for (i, (q, j)) in start.iter().zip(arm.joints()).enumerate() {
        if *q < j.min_position || *q > j.max_position {
            return Err(cx.invalid(
                &format!("arm.start[{i}]"),
                format!(
                    "joint {i} ({}): {q} is outside its range [{}, {}]",
                    j.name, j.min_position, j.max_position
                ),
            ));
        }
    }

    // the plant
    let p = &f.plant;
    let d = PlantConfig::default();
    let s = &p.sensors;
    let b = &p.brakes;
    let encoder_counts = match s.encoder_counts {
        None => d.sensors.encoder_counts,
        Some(0) => None,
        Some(c) => Some(c),
    };
    let plant_config = PlantConfig {
        dt: p.dt.unwrap_or(d.dt),
        substeps: p.substeps.unwrap_or(d.substeps),
        backlash_substeps: p.backlash_substeps.unwrap_or(d.backlash_substeps),
        current_limit: p.current_limit.unwrap_or(d.current_limit),
        back_emf: p.back_emf.unwrap_or(d.back_emf),
        armature: p.armature.unwrap_or(d.armature),
        viscous: p.viscous.unwrap_or(d.viscous),
        coulomb: p.coulomb.unwrap_or(d.coulomb),
        stiction: p.stiction.unwrap_or(d.stiction),
        backlash: p.backlash.unwrap_or(d.backlash),
        backlash_frequency: p.backlash_frequency.unwrap_or(d.backlash_frequency),
        backlash_damping_ratio: p.backlash_damping_ratio.unwrap_or(d.backlash_damping_ratio),
        end_stops: p.end_stops.unwrap_or(d.end_stops),
        end_stop_frequency: p.end_stop_frequency.unwrap_or(d.end_stop_frequency),
        end_stop_damping_ratio: p.end_stop_damping_ratio.unwrap_or(d.end_stop_damping_ratio),
        brakes: b.enabled.unwrap_or(d.brakes),
        brakes_engaged_at_start: b.engaged_at_start.unwrap_or(d.brakes_engaged_at_start),
        brake_release_threshold: if b.release_on_command.unwrap_or(true) {
            b.release_threshold.or(d.brake_release_threshold)
        } else {
            None
        },
        medium: f.medium.map(|m| m.tank()),
        sensors: armctl::sim::SensorConfig {
            side: match s.side {
                None => d.sensors.side,
                Some(Side::Motor) => SensorSide::Motor,
                Some(Side::Link) => SensorSide::Link,
            },
            encoder_counts,
            velocity_noise: s.velocity_noise.unwrap_or(d.sensors.velocity_noise),
            velocity_noise_floor: s
                .velocity_noise_floor
                .unwrap_or(d.sensors.velocity_noise_floor),
            delay_ticks: s.delay_ticks.unwrap_or(d.sensors.delay_ticks),
        },
    };
    if b.release_on_command == Some(false) && b.release_threshold.is_some() {
        return Err(cx.invalid(
            "plant.brakes.release_threshold",
            "a threshold with release_on_command = false is never used: drop one",
        ));
    }
    if let Some(m) = &f.medium {
        m.check(cx, "medium")?;
    }
    let seed = p.seed.unwrap_or(1);
    let payload = f.payload.map(|p| p.payload());
    let mut plant =
        Plant::new(arm.clone(), plant_config, seed).map_err(|e| plant_error(cx, &e, "medium"))?;
    plant
        .reset(&start, &vec![0.0; n])
        .map_err(|e| cx.invalid("arm.start", e.to_string()))?;
    if let Some(pl) = payload {
        plant
            .set_payload(pl)
            .map_err(|e| payload_error(cx, "payload", &e))?;
    }

    // the controller
    let c = &f.controller;
    let dc = match c.scheme {
        None | Some(SchemeChoice::Model) => ControllerConfig::model_at(plant_config.dt),
        Some(SchemeChoice::Paper) => ControllerConfig::paper(),
    };
    let gains = match (c.gains, &c.custom_gains) {
        (None | Some(GainsChoice::Custom), Some(g)) => {
            if g.len() != n {
                return Err(cx.at(
                    ErrorKind::WrongType,
                    "controller.custom_gains",
                    format!("{} entries; the arm has {n} joints", g.len()),
                ));
            }
            Gains::Custom(
                g.iter()
                    .map(|g| JointGains {
                        proportional: g.proportional,
                        integral: g.integral,
                        derivative: g.derivative,
                    })
                    .collect(),
            )
        }
        (Some(GainsChoice::Custom), None) => {
            return Err(cx.at(
                ErrorKind::MissingKey,
                "controller.custom_gains",
                "gains = \"custom\" needs custom_gains, one table per joint",
            ))
        }
        (Some(_), Some(_)) => {
            return Err(cx.invalid(
                "controller.custom_gains",
                "custom_gains go with gains = \"custom\" (or no gains key)",
            ))
        }
        (None, None) => dc.gains.clone(),
        (Some(GainsChoice::Tuned), None) => Gains::Tuned,
        (Some(GainsChoice::Paper), None) => Gains::Paper,
        (Some(GainsChoice::TorqueScaled), None) => Gains::TorqueScaled,
    };
    let sv = &c.servo;
    let ds = dc.servo;
    let integral = match sv.integral {
        None | Some(IntegralChoice::Strict) => {
            if sv.integral_horizon.is_some() {
                return Err(cx.invalid(
                    "controller.servo.integral_horizon",
                    "a horizon goes with integral = \"averaged\"",
                ));
            }
            if sv.integral.is_none() {
                ds.integral
            } else {
                IntegralMode::Strict
            }
        }
        Some(IntegralChoice::Averaged) => IntegralMode::Averaged {
            horizon: sv.integral_horizon.ok_or_else(|| {
                cx.at(
                    ErrorKind::MissingKey,
                    "controller.servo.integral_horizon",
                    "integral = \"averaged\" needs its horizon, s",
                )
            })?,
        },
    };
    let memory = sv.smoothing_memory;
    let smoothing = match sv.smoothing {
        None => {
            if memory.is_some() {
                return Err(cx.invalid(
                    "controller.servo.smoothing_memory",
                    "a memory goes with smoothing = \"velocity_input\" or \"command_output\"",
                ));
            }
            ds.smoothing
        }
        Some(SmoothingChoice::Off) => Smoothing::Off,
        Some(SmoothingChoice::VelocityInput) => Smoothing::VelocityInput(memory.unwrap_or(2)),
        Some(SmoothingChoice::CommandOutput) => Smoothing::CommandOutput(memory.unwrap_or(2)),
    };
    let servo = armctl::control::ServoOptions {
        integral,
        strict_integral_when_holding: sv
            .strict_integral_when_holding
            .unwrap_or(ds.strict_integral_when_holding),
        smoothing,
        velocity: match sv.velocity {
            None => ds.velocity,
            Some(VelocityChoice::Tachometer) => VelocitySource::Tachometer,
            Some(VelocityChoice::EncoderDifference) => VelocitySource::EncoderDifference,
            Some(VelocityChoice::Observer) => VelocitySource::Observer,
        },
        feedforward: FeedForward {
            acceleration: sv
                .feedforward_acceleration
                .unwrap_or(ds.feedforward.acceleration),
            gravity: sv.feedforward_gravity.unwrap_or(ds.feedforward.gravity),
            model: sv.model_feedforward.unwrap_or(ds.feedforward.model),
            payload: sv.payload_feedforward.unwrap_or(ds.feedforward.payload),
        },
        gain_schedule: sv.gain_schedule.unwrap_or(ds.gain_schedule),
        coupled_feedback: sv.coupled_feedback.unwrap_or(ds.coupled_feedback),
        coupled_rate_limit: sv.coupled_rate_limit.unwrap_or(ds.coupled_rate_limit),
        bumpless_time_constant: sv
            .bumpless_time_constant
            .unwrap_or(ds.bumpless_time_constant),
        integral_deadband: sv.integral_deadband.unwrap_or(ds.integral_deadband),
        integral_closing_horizon: sv
            .integral_closing_horizon
            .unwrap_or(ds.integral_closing_horizon),
    };
    if !(servo.integral_deadband.is_finite() && servo.integral_deadband >= 0.0) {
        return Err(cx.invalid(
            "controller.servo.integral_deadband",
            format!(
                "{} must be finite and non-negative",
                servo.integral_deadband
            ),
        ));
    }
    let su = &c.supervisor;
    let dsu = dc.supervisor;
    let supervisor = armctl::control::SupervisorOptions {
        enabled: su.enabled.unwrap_or(dsu.enabled),
        mode: match su.mode {
            None => dsu.mode,
            Some(SupervisorModeChoice::Feasibility) => armctl::control::SupervisorMode::Feasibility,
            Some(SupervisorModeChoice::Paper) => armctl::control::SupervisorMode::Paper,
        },
        predict: su.predict.unwrap_or(dsu.predict),
        action: match su.action {
            None => dsu.action,
            Some(ActionChoice::Replan) => AlarmAction::Replan,
            Some(ActionChoice::AbortAndHold) => AlarmAction::AbortAndHold,
        },
        ease: su.ease.unwrap_or(dsu.ease),
        min_fraction: su.min_fraction.unwrap_or(dsu.min_fraction),
        max_replans: su.max_replans.unwrap_or(dsu.max_replans),
        replan_latency: su.replan_latency.unwrap_or(dsu.replan_latency),
        forbid_overspeed: su.forbid_overspeed.unwrap_or(dsu.forbid_overspeed),
        min_samples: su.min_samples.unwrap_or(dsu.min_samples),
        state_samples: su.state_samples.unwrap_or(dsu.state_samples),
    };
    let pl = &c.plan;
    let dp = dc.plan;
    let plan = armctl::plan::PlanOptions {
        synchronization: match pl.synchronization {
            None => dp.synchronization,
            Some(SyncChoice::Paper) => Synchronization::Paper,
            Some(SyncChoice::Exact) => Synchronization::Exact,
        },
        shape: match pl.shape {
            None => dp.shape,
            Some(ShapeChoice::Spread) => Shape::Spread,
            Some(ShapeChoice::Trapezoid) => Shape::Trapezoid,
        },
        daring_fraction: pl.daring_fraction.unwrap_or(dp.daring_fraction),
        reject_illogical: pl.reject_illogical.unwrap_or(dp.reject_illogical),
        forbid_overspeed: pl.forbid_overspeed.unwrap_or(dp.forbid_overspeed),
    };
    for (key, v) in [
        ("controller.max_velocity", &c.max_velocity),
        ("controller.max_acceleration", &c.max_acceleration),
        ("controller.max_torque", &c.max_torque),
        ("controller.alarm_error", &c.alarm_error),
        ("controller.max_torque_rate", &c.max_torque_rate),
        ("controller.max_jerk", &c.max_jerk),
    ] {
        if let Some(v) = v {
            check_len(cx, key, v, n, key.trim_start_matches("controller."))?;
        }
    }
    let observer_off = matches!(&c.observer, Some(o) if o.enabled == Some(false));
    let mut servo = servo;
    if observer_off && sv.velocity.is_none() && servo.velocity == VelocitySource::Observer {
        // the scheme's velocity source is the observer's: without it, the tachometer
        servo.velocity = VelocitySource::Tachometer;
    }
    let controller = ControllerConfig {
        dt: plant_config.dt,
        gains,
        servo,
        supervisor,
        plan,
        max_velocity: c.max_velocity.clone(),
        max_acceleration: c.max_acceleration.clone(),
        max_torque: c.max_torque.clone(),
        alarm_error: c.alarm_error.clone(),
        acceleration_margin: c.acceleration_margin.unwrap_or(dc.acceleration_margin),
        acceleration_defaults: match c.acceleration_defaults {
            None => dc.acceleration_defaults,
            Some(AccelerationDefaultsChoice::StartPose) => {
                armctl::control::AccelerationDefaults::StartPose
            }
            Some(AccelerationDefaultsChoice::PerMove) => {
                armctl::control::AccelerationDefaults::PerMove
            }
        },
        saturation_ticks: c.saturation_ticks.unwrap_or(dc.saturation_ticks),
        stale_after: c.stale_after.unwrap_or(dc.stale_after),
        max_torque_rate: c.max_torque_rate.clone(),
        jerk: match &c.max_jerk {
            None => dc.jerk.clone(),
            Some(v) => armctl::control::JerkLimits::Given(v.clone()),
        },
        stall_ticks: c.stall_ticks.unwrap_or(dc.stall_ticks),
        arrival_position: c.arrival_position.unwrap_or(dc.arrival_position),
        arrival_velocity: c.arrival_velocity.unwrap_or(dc.arrival_velocity),
        observer: match &c.observer {
            None => dc.observer,
            Some(o) if o.enabled == Some(false) => {
                if o.bandwidth.is_some()
                    || o.velocity_bandwidth.is_some()
                    || o.tachometer_gain.is_some()
                    || o.compensation.is_some()
                {
                    return Err(cx.invalid(
                        "controller.observer.enabled",
                        "settings of an observer that is off are never used: drop one",
                    ));
                }
                None
            }
            Some(o) => {
                let d = dc.observer.unwrap_or_default();
                Some(armctl::control::ObserverOptions {
                    bandwidth: o.bandwidth.unwrap_or(d.bandwidth),
                    velocity_bandwidth: o.velocity_bandwidth.unwrap_or(d.velocity_bandwidth),
                    tachometer_gain: o.tachometer_gain.unwrap_or(d.tachometer_gain),
                    compensation: o.compensation.unwrap_or(d.compensation),
                })
            }
        },
        payload: match c.identify_payload {
            Some(false) => None,
            // identification reads the observer's load estimate: none without it
            None if observer_off => None,
            None => dc.payload,
            Some(true) => Some(
                dc.payload
                    .unwrap_or_else(|| ControllerConfig::model().payload.unwrap_or_default()),
            ),
        },
    };
    let mut checker =
        Controller::new(arm.clone(), controller.clone()).map_err(|e| controller_error(cx, &e))?;

    // when the run stops
    let r = &f.run;
    let max_duration = r.max_duration.unwrap_or(30.0);
    if !(max_duration.is_finite() && max_duration > 0.0 && max_duration <= 3600.0) {
        return Err(cx.invalid(
            "run.max_duration",
            format!("{max_duration} s must lie in (0, 3600] s"),
        ));
    }
    let settle = r.settle.unwrap_or(0.3);
    if !(settle.is_finite() && settle >= 0.0) {
        return Err(cx.invalid(
            "run.settle",
            format!("{settle} s must be finite and non-negative"),
        ));
    }
    if r.stop_when_settled == Some(false) && r.settle.is_some() {
        return Err(cx.invalid(
            "run.settle",
            "a settle time with stop_when_settled = false is never used: drop one",
        ));
    }
    let options = RunOptions {
        max_duration,
        settle: if r.stop_when_settled.unwrap_or(true) {
            Some(settle)
        } else {
            None
        },
    };

    // plant changes
    let mut changes = Vec::new();
    for (i, ch) in f.changes.iter().enumerate() {
        let key = format!("changes[{i}]");
        if !(ch.at.is_finite() && ch.at >= 0.0) {
            return Err(cx.invalid(
                &format!("{key}.at"),
                format!("{} s must be finite and non-negative", ch.at),
            ));
        }
        if ch.at > max_duration {
            return Err(cx.invalid(
                &format!("{key}.at"),
                format!(
                    "{} s is after the run's end, run.max_duration = {max_duration} s",
                    ch.at
                ),
            ));
        }
        let mut kinds = Vec::new();
        if let Some(p) = ch.payload {
            let mut probe = plant.clone();
            probe
                .set_payload(p.payload())
                .map_err(|e| payload_error(cx, &format!("{key}.payload"), &e))?;
            kinds.push(PlantChangeKind::SetPayload(p.payload()));
        }
        match ch.drop_payload {
            Some(true) => kinds.push(PlantChangeKind::DropPayload),
            Some(false) => {
                return Err(cx.invalid(
                    &format!("{key}.drop_payload"),
                    "only drop_payload = true means something",
                ))
            }
            None => {}
        }
        if let Some(m) = ch.medium {
            m.check(cx, &format!("{key}.medium"))?;
            let mut probe = plant.clone();
            probe
                .set_medium(Some(m.tank()))
                .map_err(|e| plant_error(cx, &e, &format!("{key}.medium")))?;
            kinds.push(PlantChangeKind::SetMedium(Some(m.tank())));
        }
        match ch.leave_medium {
            Some(true) => kinds.push(PlantChangeKind::SetMedium(None)),
            Some(false) => {
                return Err(cx.invalid(
                    &format!("{key}.leave_medium"),
                    "only leave_medium = true means something",
                ))
            }
            None => {}
        }
        if let Some(on) = ch.brakes {
            kinds.push(PlantChangeKind::SetBrakes(on));
        }
        match kinds.as_slice() {
            [k] => changes.push(PlantChange { at: ch.at, kind: *k }),
            [] => return Err(cx.at(ErrorKind::MissingKey, &key, "a change needs one of payload, drop_payload, medium, leave_medium, brakes")),
            _ => return Err(cx.invalid(&key, "one change per [[changes]] entry: give one of payload, drop_payload, medium, leave_medium, brakes")),
        }
    }
    changes.sort_by(|a, b| a.at.total_cmp(&b.at));

    // the moves, checked in the order the run asks them, from the state the queue will end in
    if f.moves.is_empty() {
        return Err(cx.at(
            ErrorKind::MissingKey,
            "moves",
            "a scenario needs at least one [[moves]] entry",
        ));
    }
    let m0 = plant.measure();
    checker
        .update(0.0, &m0)
        .map_err(|e| controller_error(cx, &e))?;
    let mut sink = Vec::new();
    checker.take_events(&mut sink);
    if let Some(armctl::control::Event {
        kind: armctl::control::EventKind::Fault { reason },
        ..
    }) = sink
        .iter()
        .find(|e| matches!(e.kind, armctl::control::EventKind::Fault { .. }))
    {
        return Err(cx.invalid(
            "controller",
            format!("the controller faults at the start pose: {reason}"),
        ));
    }
    let mut order: Vec<usize> = (0..f.moves.len()).collect();
    let at = |m: &MoveSpec| m.at.unwrap_or(0.0);
    for (i, m) in f.moves.iter().enumerate() {
        if !(at(m).is_finite() && at(m) >= 0.0) {
            return Err(cx.invalid(
                &format!("moves[{i}].at"),
                format!("{} s must be finite and non-negative", at(m)),
            ));
        }
        if at(m) >= max_duration {
            return Err(cx.invalid(
                &format!("moves[{i}].at"),
                format!(
                    "{} s is not before the run's end, run.max_duration = {max_duration} s",
                    at(m)
                ),
            ));
        }
    }
    order.sort_by(|&a, &b| at(&f.moves[a]).total_cmp(&at(&f.moves[b])));
    let mut moves = Vec::new();
    for i in order {
        let m = &f.moves[i];
        let key = format!("moves[{i}]");
        let line = cx
            .spans
            .locate(&key)
            .map_or(0, |s| cx.spans.line_col(s.start).0);
        if let Some(v) = &m.velocity {
            check_len(cx, &format!("{key}.velocity"), v, n, "velocity")?;
        }
        let (target, from_pose, ttg) = match (&m.target, &m.pose) {
            (Some(_), Some(_)) => {
                return Err(cx.invalid(&key, "give target (joints) or pose (Cartesian), not both"))
            }
            (None, None) => {
                return Err(cx.at(
                    ErrorKind::MissingKey,
                    &format!("{key}.target"),
                    "a move needs target = [joint positions] (rad) or a pose",
                ))
            }
            (Some(t), None) => {
                check_len(cx, &format!("{key}.target"), t, n, "target")?;
                let acc = checker
                    .move_to(t, m.velocity.as_deref())
                    .map_err(|e| move_error(cx, &key, "target", &e))?;
                (t.clone(), false, acc.trajectory.duration())
            }
            (None, Some(p)) => {
                let pose = pose_of(cx, &format!("{key}.pose"), p)?;
                // the joint solution the controller would choose (nearest the queue's end)
                let mut probe = checker.clone();
                let acc = probe
                    .move_to_pose(&pose)
                    .map_err(|e| move_error(cx, &key, "pose", &e))?;
                let q: Vec<f64> = (0..n).map(|j| acc.trajectory.final_position(j)).collect();
                let acc = checker
                    .move_to(&q, m.velocity.as_deref())
                    .map_err(|e| move_error(cx, &key, "pose", &e))?;
                (q, true, acc.trajectory.duration())
            }
        };
        let motion = Move {
            at: at(m),
            position: target,
            velocity: m.velocity.clone(),
        };
        moves.push(ScenarioMove {
            motion,
            label: m.label.clone().unwrap_or_else(|| format!("move {i}")),
            line,
            from_pose,
            planned_time_to_go: ttg,
        });
    }
    let name = f.name.clone().unwrap_or_else(|| {
        cx.file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    Ok(Scenario {
        file: cx.file.to_path_buf(),
        name,
        description: f.description,
        arm,
        plant_config,
        seed,
        start,
        payload,
        controller,
        options,
        moves,
        changes,
    })
}

fn move_error(cx: &Ctx, key: &str, field: &str, e: &ControlError) -> ScenarioError {
    match e {
        ControlError::Plan(p) => {
            let k = match (p, p.joint()) {
                (PlanError::TargetVelocityOutOfReach { joint, .. }, _) => {
                    format!("{key}.velocity[{joint}]")
                }
                (PlanError::Illogical { joint, .. }, _) if field == "target" => {
                    format!("{key}.velocity[{joint}]")
                }
                (_, Some(j)) if field == "target" => format!("{key}.target[{j}]"),
                _ => format!("{key}.{field}"),
            };
            cx.at(ErrorKind::IllegalMove, &k, plan_reason(p))
        }
        ControlError::Ik(ik) => cx.at(
            ErrorKind::IllegalMove,
            &format!("{key}.pose"),
            format!("no joint solution reaches the pose: {ik}"),
        ),
        ControlError::Length {
            what,
            expected,
            got,
        } => cx.at(
            ErrorKind::WrongType,
            &format!("{key}.{what}"),
            format!("{got} entries; the arm has {expected} joints"),
        ),
        ControlError::NotFinite {
            joint,
            quantity,
            value,
        } => cx.invalid(
            &format!("{key}.{quantity}[{joint}]"),
            format!("{value} is not a finite number"),
        ),
        ControlError::QueueFull { capacity } => cx.at(
            ErrorKind::IllegalMove,
            key,
            format!("more than {capacity} moves queued at once"),
        ),
        other => cx.at(ErrorKind::IllegalMove, key, other.to_string()),
    }
}
