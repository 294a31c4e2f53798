//! The controller: the user's calls, the motion queue, and the 1 kHz `update`.

use super::events::{ControlState, Estimate, Event, EventKind, EventRing, FaultReason};
use super::limits::{default_accelerations, paper_gains, tuned_gains, MarginError};
use super::observer::{check_options, Observer, ObserverOptions};
use super::payload::{regressor, PayloadEstimate, PayloadEstimator, PayloadEstimatorOptions, PAYLOAD_PARAMETERS};
use super::servo::{FeedForward, JointGains, Servo, ServoOptions, VelocitySource};
use super::supervisor::{Capability, History, SupervisorMode, SupervisorOptions, FEASIBILITY_PERIOD, FEASIBILITY_SAMPLES};
use super::ControlError;
use crate::arm::dynamics::{gravity, inverse_dynamics, mass_matrix};
use crate::arm::ik::{closed_form, dls, DlsOptions};
use crate::arm::ArmModel;
use crate::plan::{plan_dyn_into, DynProblem, DynTrajectory, JointState, PlanError, PlanOptions};
use crate::signals::{Measurement, Torques};
use crate::MAX_DOF;
use nalgebra::Isometry3;

/// How many alarm limits of error mean that a joint has lost its plan whatever its drive says
/// ([`SupervisorMode::Feasibility`]).
const LOST_TRACK: f64 = 10.0;
/// Time into a plan before its remaining torques are predicted, s: the observer's load
/// estimate settles first.
const SETTLE_TIME: f64 = 0.05;
/// Speed below which a held joint's load estimate is kept rather than followed, rad/s (m/s):
/// see [`Observer`].
const ADAPT_SPEED: f64 = 0.02;
/// Planned speed above which the observer's load estimate is added to the command in full
/// (below it, in proportion), rad/s (m/s).
const COMPENSATION_SPEED: f64 = 0.05;
/// Time constant of the first-order smoothing of the planned acceleration in the model's
/// feed-forward, s: a second-order plan's acceleration steps from +a to −a, and the feed-forward
/// through the mass matrix would step the torque by nearly twice what the drive has, shaking the
/// light links; 5 ms spreads the step over a few ticks at the cost of 5 ms of lag in that term.
const FEEDFORWARD_SMOOTHING: f64 = 0.005;
/// The largest time-scaling one replan takes.
const MAX_SCALE: f64 = 4.0;

/// Most moves waiting behind the one being followed.
pub const QUEUE_CAPACITY: usize = 64;

/// Largest change of a joint's encoder between consecutive readings beyond what its
/// tachometer says it moved (half that displacement is allowed on top), rad (m): a larger one
/// is a glitch ([`FaultReason::PositionJump`]).
pub const JUMP_TOLERANCE: f64 = 5e-3;
/// How far, in multiples of its alarm limit, a joint may be carried from where the controller
/// holds it in a fault before it asks for the brakes (a drive stuck at its limit, a load it
/// cannot hold): holding has failed.
pub const HOLD_LOST: f64 = 10.0;

/// How little a joint may move, rad (m), over `stall_ticks` ticks of a move while its command
/// is at the torque limit towards its error (on [`STALL_SATURATED`] of them) to be found
/// stalled ([`FaultReason::Stalled`]).
pub const STALL_MOTION: f64 = 5e-4;

/// Ticks of the stall window on which the command must have been at the torque limit towards
/// the error.
pub const STALL_SATURATED: usize = 10;
/// Readings over which the tachometer's integral is compared with the encoder's displacement
/// ([`FaultReason::TachometerDisagrees`]).
pub const TACHOMETER_WINDOW: usize = 50;
/// Disagreement allowed between the tachometer's integral and the encoder's displacement over
/// the window beyond 30 % of the larger, rad (m). Besides it, the window allows half a period
/// of timing between the two readings: a drive that reports its speed as the mean over the
/// last period (its encoder differentiated), and a simulator that integrates position with the
/// velocity at the end of the step (MuJoCo's semi-implicit Euler), give displacements that
/// differ from the trapezoid of the readings by `dt·(v_k − v_{k−1})/2` a reading; over the
/// window that sums to half a period times the change of speed: 5 mrad on the SO-101's shoulder
/// reversing from +7 to −3 rad/s within the window, against a net displacement near zero.
pub const TACHOMETER_TOLERANCE: f64 = 2e-3;

/// A full window's span (s) and its sums per joint: encoder, tachometer, timing allowance (rad).
type WindowSums<'a> = (f64, &'a [f64; MAX_DOF], &'a [f64; MAX_DOF], &'a [f64; MAX_DOF]);

/// The tachometer against the encoder: each joint's per-reading displacements over the last
/// [`TACHOMETER_WINDOW`] consecutive readings, both ways, and half a period times each
/// reading's change of speed (the timing allowance), in rings.
#[derive(Debug, Clone)]
struct SensorCheck {
    encoder: [[f64; TACHOMETER_WINDOW]; MAX_DOF],
    tachometer: [[f64; TACHOMETER_WINDOW]; MAX_DOF],
    skew: [[f64; TACHOMETER_WINDOW]; MAX_DOF],
    sum_encoder: [f64; MAX_DOF],
    sum_tachometer: [f64; MAX_DOF],
    sum_skew: [f64; MAX_DOF],
    span: [f64; TACHOMETER_WINDOW],
    sum_span: f64,
    head: usize,
    filled: usize,
}

impl SensorCheck {
    fn new() -> Self {
        Self {
            encoder: [[0.0; TACHOMETER_WINDOW]; MAX_DOF],
            tachometer: [[0.0; TACHOMETER_WINDOW]; MAX_DOF],
            skew: [[0.0; TACHOMETER_WINDOW]; MAX_DOF],
            sum_encoder: [0.0; MAX_DOF],
            sum_tachometer: [0.0; MAX_DOF],
            sum_skew: [0.0; MAX_DOF],
            span: [0.0; TACHOMETER_WINDOW],
            sum_span: 0.0,
            head: 0,
            filled: 0,
        }
    }
    fn clear(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.sum_encoder = [0.0; MAX_DOF];
        self.sum_tachometer = [0.0; MAX_DOF];
        self.sum_skew = [0.0; MAX_DOF];
        self.sum_span = 0.0;
    }
    /// One reading's displacements and timing allowance (rad) over `dt` (s); the window's span
    /// (s) and sums once it is full.
    fn push(&mut self, n: usize, dt: f64, encoder: &[f64], tachometer: &[f64], skew: &[f64]) -> Option<WindowSums<'_>> {
        let h = self.head;
        let full = self.filled == TACHOMETER_WINDOW;
        for i in 0..n {
            if full {
                self.sum_encoder[i] -= self.encoder[i][h];
                self.sum_tachometer[i] -= self.tachometer[i][h];
                self.sum_skew[i] -= self.skew[i][h];
            }
            self.encoder[i][h] = encoder[i];
            self.tachometer[i][h] = tachometer[i];
            self.skew[i][h] = skew[i];
            self.sum_encoder[i] += encoder[i];
            self.sum_tachometer[i] += tachometer[i];
            self.sum_skew[i] += skew[i];
        }
        if full {
            self.sum_span -= self.span[h];
        } else {
            self.filled += 1;
        }
        self.span[h] = dt;
        self.sum_span += dt;
        self.head = (h + 1) % TACHOMETER_WINDOW;
        if self.head == 0 {
            // recompute once per wrap so rounding cannot accumulate
            for i in 0..n {
                self.sum_encoder[i] = self.encoder[i].iter().sum();
                self.sum_tachometer[i] = self.tachometer[i].iter().sum();
                self.sum_skew[i] = self.skew[i].iter().sum();
            }
            self.sum_span = self.span.iter().sum();
        }
        (self.filled == TACHOMETER_WINDOW).then_some((self.sum_span, &self.sum_encoder, &self.sum_tachometer, &self.sum_skew))
    }
}

/// Which PID gains the servo uses.
#[derive(Debug, Clone, PartialEq)]
pub enum Gains {
    /// Pole placement on the nominal inertia (see [`limits`](super::limits)).
    Tuned,
    /// The paper's structure and ratios (5, 3/16, 8), scaled to the tuned derivative gain.
    Paper,
    /// Scaled to each drive's torque (see
    /// [`torque_scaled_gains`](super::limits::torque_scaled_gains)): the model-based scheme's.
    TorqueScaled,
    /// One set per joint.
    Custom(Vec<JointGains>),
}

/// Everything a [`Controller`] can be told, at 1 kHz with limits and gains from the arm model.
///
/// * [`Default`] is [`ControllerConfig::model`], the model-based scheme for any arm: the whole
///   nominal model as feed-forward ([`FeedForward::model`]), gains scaled to each drive's
///   torque ([`Gains::TorqueScaled`]) and scheduled with each joint's inertia at the pose, the
///   [observer](super::observer) (its velocity for the D term, its load-torque estimate) and the
///   supervisor deciding on feasibility ([`SupervisorMode::Feasibility`]).
/// * [`ControllerConfig::paper`] is the paper's scheme: a pure servo (no model, no observer),
///   gains from the nominal inertia alone, and the supervisor's integrated-error alarm with the
///   20 % easing. The demo and the paper's experiment run it.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerConfig {
    /// Control period, s.
    pub dt: f64,
    /// PID gains.
    pub gains: Gains,
    /// How the servo computes.
    pub servo: ServoOptions,
    /// How the supervisor decides.
    pub supervisor: SupervisorOptions,
    /// How moves are planned (synchronisation policy, shape, daring, illogical calls).
    pub plan: PlanOptions,
    /// Velocity limit per joint, rad/s; `None`: half each drive's no-load speed.
    pub max_velocity: Option<Vec<f64>>,
    /// Acceleration limit per joint, rad/s²; `None`: from the torque margin at the start pose.
    pub max_acceleration: Option<Vec<f64>>,
    /// Torque limit per joint, N·m; `None`: each drive's stall torque.
    pub max_torque: Option<Vec<f64>>,
    /// Integrated-error limit per joint that sounds the alarm, rad; `None`: 0.01 rad.
    pub alarm_error: Option<Vec<f64>>,
    /// Fraction of the torque margin the default accelerations may use (dimensionless).
    pub acceleration_margin: f64,
    /// Ticks a joint's command must stay clamped, with its error growing, to sound the alarm
    /// before the error reaches its limit; 0 turns this early alarm off.
    pub saturation_ticks: usize,
    /// Oldest a measurement may be when it is used, s.
    pub stale_after: f64,
    /// Ticks a joint may follow a move without moving [`STALL_MOTION`], its command at the
    /// torque limit towards its error on [`STALL_SATURATED`] of them, before it is found
    /// stalled (a fault); 0 turns the stall detector off. 100 (0.1 s at 1 kHz) by default: a
    /// joint that gains less than 0.5 mrad in 0.1 s from rest accelerates at under 0.1 rad/s².
    pub stall_ticks: usize,
    /// Torque-rate limit per joint, N·m/s (positive; ∞ for none on that joint): no command
    /// differs from the last one sent by more than `max_torque_rate·dt`, whatever the servo,
    /// a switch or a fault asks. `None`: no limit (the servo's command is sent as computed).
    pub max_torque_rate: Option<Vec<f64>>,
    /// The state observer; `None`: none (the servo reads the sensors as they are).
    pub observer: Option<ObserverOptions>,
    /// Online payload identification from the observer's load-torque estimate while the arm
    /// moves (see [`payload`](super::payload)); `None`: none. Needs the observer.
    pub payload: Option<PayloadEstimatorOptions>,
}

/// The alarm limit used when none is given, rad.
pub const DEFAULT_ALARM_ERROR: f64 = 0.01;

impl Default for ControllerConfig {
    /// The model-based scheme ([`ControllerConfig::model`]).
    fn default() -> Self {
        Self::model()
    }
}

impl ControllerConfig {
    /// The model-based scheme (see the type's doc) at 1 kHz.
    pub fn model() -> Self {
        Self::model_at(1e-3)
    }

    /// The model-based scheme at the control period `dt` (s): the observer's velocity bandwidth
    /// held within `0.2/dt` (its default, 200 rad/s, is for 1 kHz).
    pub fn model_at(dt: f64) -> Self {
        let paper = Self { dt, ..Self::paper() };
        let mut observer = ObserverOptions::default();
        if dt > 0.0 {
            observer.velocity_bandwidth = observer.velocity_bandwidth.min(0.2 / dt);
        }
        Self {
            gains: Gains::TorqueScaled,
            servo: ServoOptions { feedforward: FeedForward { model: true, ..FeedForward::default() }, gain_schedule: true, velocity: VelocitySource::Observer, ..paper.servo },
            supervisor: SupervisorOptions { mode: SupervisorMode::Feasibility, ..paper.supervisor },
            observer: Some(observer),
            payload: Some(PayloadEstimatorOptions { forgetting: 0.995, min_updates: 150, ..PayloadEstimatorOptions::default() }),
            ..paper
        }
    }

    /// The paper's scheme: tuned gains on a pure servo (no feed-forward, the tachometer for the
    /// D term, fixed gains), no observer, the paper's supervisor (alarm on the integrated
    /// error, 20 % easing).
    pub fn paper() -> Self {
        Self {
            dt: 1e-3,
            gains: Gains::Tuned,
            servo: ServoOptions::default(),
            supervisor: SupervisorOptions::default(),
            plan: PlanOptions::default(),
            max_velocity: None,
            max_acceleration: None,
            max_torque: None,
            alarm_error: None,
            acceleration_margin: 0.8,
            saturation_ticks: 12,
            stale_after: 0.005,
            stall_ticks: 100,
            max_torque_rate: None,
            observer: None,
            payload: None,
        }
    }
}

/// A move the planner accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceptedMove {
    /// Its number, from 0 in call order.
    pub id: u32,
    /// The plan as checked, from the state the queue will be in when it starts.
    pub trajectory: DynTrajectory,
}

#[derive(Debug, Clone, Copy)]
struct QueuedMove {
    id: u32,
    target: [f64; MAX_DOF],
    velocity: [f64; MAX_DOF],
    /// The final velocity the check planned (after any relaxation), rad/s.
    planned_velocity: [f64; MAX_DOF],
    /// An automatic stop after a move that ended moving.
    stop: bool,
}

#[derive(Debug, Clone, Copy)]
struct ActiveMove {
    id: u32,
    target: [f64; MAX_DOF],
    velocity: [f64; MAX_DOF],
    stop: bool,
    alarms: u32,
}

/// The fixed ring of queued moves.
#[derive(Debug, Clone)]
struct Queue {
    items: [QueuedMove; QUEUE_CAPACITY],
    start: usize,
    len: usize,
}

impl Queue {
    fn push(&mut self, m: QueuedMove) -> bool {
        if self.len == QUEUE_CAPACITY {
            return false;
        }
        self.items[(self.start + self.len) % QUEUE_CAPACITY] = m;
        self.len += 1;
        true
    }
    fn pop(&mut self) -> Option<QueuedMove> {
        if self.len == 0 {
            return None;
        }
        let m = self.items[self.start];
        self.start = (self.start + 1) % QUEUE_CAPACITY;
        self.len -= 1;
        Some(m)
    }
    fn back(&self) -> Option<&QueuedMove> {
        (self.len > 0).then(|| &self.items[(self.start + self.len - 1) % QUEUE_CAPACITY])
    }
    fn clear(&mut self) {
        self.len = 0;
    }
}

/// The paper's controller for one arm (see the [module doc](super)).
#[derive(Debug, Clone)]
pub struct Controller {
    model: ArmModel,
    n: usize,
    dt: f64,
    plan_options: PlanOptions,
    supervisor: SupervisorOptions,
    acceleration_margin: f64,
    saturation_ticks: usize,
    stale_after: f64,
    stall_ticks: usize,
    /// Per joint: ticks without moving [`STALL_MOTION`] from `stall_from` (rad) while a move
    /// is followed, and how many of them had the command at the limit towards the error.
    stall_count: [usize; MAX_DOF],
    stall_pushed: [usize; MAX_DOF],
    stall_from: [f64; MAX_DOF],
    amax_given: bool,
    base_vmax: [f64; MAX_DOF],
    base_amax: [f64; MAX_DOF],
    tmax: [f64; MAX_DOF],
    pmin: [f64; MAX_DOF],
    pmax: [f64; MAX_DOF],
    alarm_error: [f64; MAX_DOF],
    /// Plausible readings: positions within [lo, hi] (the range widened by a revolution),
    /// speeds up to `speed` (rad, rad/s).
    plausible_lo: [f64; MAX_DOF],
    plausible_hi: [f64; MAX_DOF],
    plausible_speed: [f64; MAX_DOF],
    vmax: [f64; MAX_DOF],
    amax: [f64; MAX_DOF],
    servo: Servo,
    ik: bool,
    state: ControlState,
    started: bool,
    t_last: f64,
    m_time_last: f64,
    position: [f64; MAX_DOF],
    velocity: [f64; MAX_DOF],
    hold: [f64; MAX_DOF],
    plan: Box<DynTrajectory>,
    plan_start: f64,
    pending: Box<DynTrajectory>,
    pending_start: f64,
    hover_p: [f64; MAX_DOF],
    hover_v: [f64; MAX_DOF],
    /// The hover's acceleration, rad/s²: zero (the velocity held) unless holding it would carry
    /// the joint past its target before the new plan takes over.
    hover_a: [f64; MAX_DOF],
    /// When (s into the hover) a braking hover comes to rest (∞: it does not brake).
    hover_stop: [f64; MAX_DOF],
    hover_t0: f64,
    current: Option<ActiveMove>,
    queue: Box<Queue>,
    history: Box<History>,
    events: EventRing,
    next_id: u32,
    sat_count: [usize; MAX_DOF],
    sat_gap: [usize; MAX_DOF],
    reference: [JointState; MAX_DOF],
    command: Torques,
    switched: bool,
    wants_brakes: bool,
    signal_lost: bool,
    /// Whether the last reading was used (so the next one can be compared with it).
    last_good: bool,
    /// Whether, in this fault, a joint was carried from the hold (the brakes asked until
    /// `clear_fault`).
    hold_lost: bool,
    sensor_check: Box<SensorCheck>,
    observer: Option<Observer>,
    /// Each joint's effective inertia (mass-matrix diagonal plus armature) at the pose the
    /// gains were made for, and at the last measured pose, kg·m².
    home_inertia: [f64; MAX_DOF],
    inertia: [f64; MAX_DOF],
    /// The nominal model's feed-forward of the last tick (without the load compensation), N·m.
    feedforward: [f64; MAX_DOF],
    /// The nominal mass matrix at the last measured pose with the armature on its diagonal
    /// (row-major, stride `n`), and whether it could be factored (its Cholesky factor), kg·m².
    mass: [f64; MAX_DOF * MAX_DOF],
    factor: [f64; MAX_DOF * MAX_DOF],
    factored: bool,
    /// The observer's load torques `−M·w` at the last tick, N·m.
    load: [f64; MAX_DOF],
    /// Ticks since the remaining plan's torques were last predicted.
    since_prediction: usize,
    /// The planned acceleration smoothed over [`FEEDFORWARD_SMOOTHING`], rad/s².
    smoothed_acceleration: [f64; MAX_DOF],
    /// The payload identification, and the regressor's rows passed through the observer's
    /// own lag (three first-order stages at its bandwidth), so that they meet the load estimate
    /// they are fitted to at the same delay.
    payload_id: Option<Box<PayloadEstimator>>,
    payload_rows: Box<[[[f64; PAYLOAD_PARAMETERS]; MAX_DOF]; 3]>,
    /// Whether this move has reported its first estimate.
    payload_reported: bool,
}

/// The controller's name of a payload-identification setting.
fn payload_setting(field: &'static str) -> &'static str {
    match field {
        "forgetting" => "payload.forgetting",
        "torque_noise" => "payload.torque_noise",
        "prior_mass_std" => "payload.prior_mass_std",
        "prior_first_moment_std" => "payload.prior_first_moment_std",
        "prior_second_moment_std" => "payload.prior_second_moment_std",
        "min_updates" => "payload.min_updates",
        _ => "payload",
    }
}

fn check_vec(what: &'static str, v: &[f64], n: usize) -> Result<(), ControlError> {
    if v.len() != n {
        return Err(ControlError::Length { what, expected: n, got: v.len() });
    }
    for (joint, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(ControlError::NotFinite { joint, quantity: what, value });
        }
    }
    Ok(())
}

fn positive(what: &'static str, v: &[f64]) -> Result<(), ControlError> {
    for (joint, &value) in v.iter().enumerate() {
        if !(value > 0.0) {
            return Err(ControlError::InvalidConfig { joint: Some(joint), quantity: what, value, reason: "must be positive" });
        }
    }
    Ok(())
}

fn arr(v: &[f64]) -> [f64; MAX_DOF] {
    let mut a = [0.0; MAX_DOF];
    a[..v.len()].copy_from_slice(v);
    a
}

impl Controller {
    /// A controller for `arm` (its nominal model: links, drives, ranges, and a payload only if
    /// it was told of one) configured by `config`. Every number is checked; limits and gains
    /// not given come from the model (see [`limits`](super::limits)).
    pub fn new(arm: ArmModel, config: ControllerConfig) -> Result<Self, ControlError> {
        arm.validate()?;
        let n = arm.dof();
        let c = &config;
        if !(c.dt.is_finite() && c.dt > 0.0) {
            return Err(ControlError::InvalidConfig { joint: None, quantity: "dt", value: c.dt, reason: "must be finite and positive" });
        }
        let scalar = |q: &'static str, v: f64, ok: bool, reason: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(ControlError::InvalidConfig { joint: None, quantity: q, value: v, reason })
            }
        };
        let s = &c.supervisor;
        scalar("supervisor.ease", s.ease, s.ease > 0.0 && s.ease < 1.0, "must lie in (0, 1)")?;
        scalar("supervisor.min_fraction", s.min_fraction, s.min_fraction > 0.0 && s.min_fraction < 1.0, "must lie in (0, 1)")?;
        scalar("supervisor.replan_latency", s.replan_latency, s.replan_latency >= 0.0 && s.replan_latency <= 1.0, "must lie in [0, 1] s")?;
        scalar("supervisor.min_samples", s.min_samples as f64, s.min_samples >= 3 && s.min_samples <= super::supervisor::HISTORY, "must lie in 3 ..= 256")?;
        scalar("supervisor.state_samples", s.state_samples as f64, s.state_samples >= 2 && s.state_samples <= super::supervisor::HISTORY, "must lie in 2 ..= 256")?;
        scalar("acceleration_margin", c.acceleration_margin, c.acceleration_margin > 0.0 && c.acceleration_margin <= 1.0, "must lie in (0, 1]")?;
        scalar("stale_after", c.stale_after, c.stale_after > 0.0 && c.stale_after.is_finite(), "must be finite and positive")?;
        scalar("saturation_ticks", c.saturation_ticks as f64, c.saturation_ticks <= super::supervisor::HISTORY, "must be at most 256")?;
        scalar("stall_ticks", c.stall_ticks as f64, c.stall_ticks <= 60_000, "must be at most 60000 (a minute at 1 kHz)")?;
        let so = &c.servo;
        scalar("servo.integral_deadband", so.integral_deadband, so.integral_deadband >= 0.0 && so.integral_deadband.is_finite(), "must be finite and non-negative")?;
        scalar("servo.bumpless_time_constant", so.bumpless_time_constant, so.bumpless_time_constant > 0.0 && so.bumpless_time_constant.is_finite(), "must be finite and positive")?;
        if let super::servo::IntegralMode::Averaged { horizon } = so.integral {
            let max = super::servo::MAX_WINDOW as f64 * c.dt;
            scalar("servo.integral.horizon", horizon, horizon >= c.dt && horizon <= max, "must lie between dt and 512 ticks")?;
        }
        match so.smoothing {
            super::servo::Smoothing::VelocityInput(a) | super::servo::Smoothing::CommandOutput(a) => {
                scalar("servo.smoothing", a as f64, a <= super::averager::MAX_MEMORY, "memory length must be at most 32")?;
            }
            super::servo::Smoothing::Off => {}
        }
        if let Some(o) = &c.observer {
            check_options(o, c.dt).map_err(|(quantity, value, reason)| ControlError::InvalidConfig { joint: None, quantity, value, reason })?;
        } else if so.velocity == VelocitySource::Observer {
            return Err(ControlError::InvalidConfig { joint: None, quantity: "servo.velocity", value: f64::NAN, reason: "the observer's velocity needs the observer: give observer options" });
        }
        if so.feedforward.payload && !(so.feedforward.model && c.payload.is_some()) {
            return Err(ControlError::InvalidConfig { joint: None, quantity: "servo.feedforward.payload", value: f64::NAN, reason: "the identified payload's feed-forward needs the model feed-forward and the payload identification on" });
        }
        let payload_id = match (&c.payload, &c.observer) {
            (None, _) => None,
            (Some(_), None) => return Err(ControlError::InvalidConfig { joint: None, quantity: "payload", value: f64::NAN, reason: "payload identification needs the observer's load estimate: give observer options" }),
            (Some(o), Some(_)) => Some(Box::new(PayloadEstimator::new(*o).map_err(|e| match e {
                super::payload::PayloadError::InvalidOption { quantity, value, reason } => ControlError::InvalidConfig { joint: None, quantity: payload_setting(quantity), value, reason },
                _ => ControlError::InvalidConfig { joint: None, quantity: "payload", value: f64::NAN, reason: "refused" },
            })?)),
        };
        let df = c.plan.daring_fraction;
        scalar("plan.daring_fraction", df, df > 0.0 && df.is_finite(), "must be finite and positive")?;

        let mut vmax = [0.0; MAX_DOF];
        let mut tmax = [0.0; MAX_DOF];
        let mut pmin = [0.0; MAX_DOF];
        let mut pmax = [0.0; MAX_DOF];
        for (i, j) in arm.joints().iter().enumerate() {
            vmax[i] = j.drive.default_speed_limit();
            tmax[i] = j.drive.max_torque();
            pmin[i] = j.min_position;
            pmax[i] = j.max_position;
        }
        if let Some(v) = &c.max_velocity {
            check_vec("max_velocity", v, n)?;
            positive("max_velocity", v)?;
            vmax = arr(v);
        } else if let Some(i) = (0..n).find(|&i| !vmax[i].is_finite()) {
            return Err(ControlError::InvalidConfig { joint: Some(i), quantity: "max_velocity", value: vmax[i], reason: "the drive has no no-load speed to take it from: give max_velocity" });
        }
        if let Some(v) = &c.max_torque {
            check_vec("max_torque", v, n)?;
            positive("max_torque", v)?;
            tmax = arr(v);
        } else if let Some(i) = (0..n).find(|&i| !tmax[i].is_finite()) {
            return Err(ControlError::InvalidConfig { joint: Some(i), quantity: "max_torque", value: tmax[i], reason: "the drive has no current limit to take it from: give max_torque" });
        }
        let mut amax = [0.0; MAX_DOF];
        let amax_given = if let Some(v) = &c.max_acceleration {
            check_vec("max_acceleration", v, n)?;
            positive("max_acceleration", v)?;
            amax = arr(v);
            true
        } else {
            false
        };
        let mut alarm = [DEFAULT_ALARM_ERROR; MAX_DOF];
        if let Some(v) = &c.alarm_error {
            check_vec("alarm_error", v, n)?;
            positive("alarm_error", v)?;
            alarm = arr(v);
        }
        // a joint the model gives no inertia (a URDF without inertial data) would get zero gains
        // and an infinite acceleration limit from it: refused unless the user gives both
        let home_inertia = super::limits::home_inertia(&arm)?;
        let custom_gains = matches!(c.gains, Gains::Custom(_));
        if let Some(joint) = (0..n).find(|&i| !(home_inertia[i] > 0.0)) {
            let missing = match (custom_gains, amax_given) {
                (false, false) => Some("gains and max_acceleration"),
                (false, true) => Some("gains"),
                (true, false) => Some("max_acceleration"),
                (true, true) => None,
            };
            if let Some(missing) = missing {
                return Err(ControlError::NoInertia { joint, missing });
            }
        }
        let mut tuned = [JointGains { proportional: 0.0, integral: 0.0, derivative: 0.0 }; MAX_DOF];
        tuned_gains(&arm, &mut tuned[..n])?;
        let gains: Vec<JointGains> = match &c.gains {
            Gains::Tuned => tuned[..n].to_vec(),
            Gains::Paper => tuned[..n].iter().map(|g| paper_gains(g, c.dt)).collect(),
            Gains::TorqueScaled => {
                let mut g = [JointGains { proportional: 0.0, integral: 0.0, derivative: 0.0 }; MAX_DOF];
                super::limits::torque_scaled_gains(&arm, &tmax[..n], c.dt, &mut g[..n])?;
                g[..n].to_vec()
            }
            Gains::Custom(g) => {
                if g.len() != n {
                    return Err(ControlError::Length { what: "gains", expected: n, got: g.len() });
                }
                for (i, gi) in g.iter().enumerate() {
                    for (q, v) in [("gains.proportional", gi.proportional), ("gains.integral", gi.integral), ("gains.derivative", gi.derivative)] {
                        if !(v.is_finite() && v >= 0.0) {
                            return Err(ControlError::InvalidConfig { joint: Some(i), quantity: q, value: v, reason: "must be finite and non-negative" });
                        }
                    }
                }
                g.clone()
            }
        };
        let w0: Vec<f64> = arm.joints().iter().map(|j| j.drive.no_load_speed).collect();
        // what a reading of this arm can be: a revolution beyond the range, ten times the
        // drive's no-load speed (a hundred times the velocity limit where the drive has none)
        let mut plausible_lo = [0.0; MAX_DOF];
        let mut plausible_hi = [0.0; MAX_DOF];
        let mut plausible_speed = [0.0; MAX_DOF];
        for i in 0..n {
            plausible_lo[i] = pmin[i] - core::f64::consts::TAU;
            plausible_hi[i] = pmax[i] + core::f64::consts::TAU;
            plausible_speed[i] = if w0[i].is_finite() && w0[i] > 0.0 { 10.0 * w0[i] } else { 100.0 * vmax[i] };
        }
        let mut rate = [f64::INFINITY; MAX_DOF];
        if let Some(v) = &c.max_torque_rate {
            if v.len() != n {
                return Err(ControlError::Length { what: "max_torque_rate", expected: n, got: v.len() });
            }
            for (joint, &value) in v.iter().enumerate() {
                if !(value > 0.0) {
                    return Err(ControlError::InvalidConfig { joint: Some(joint), quantity: "max_torque_rate", value, reason: "must be positive (N·m/s; inf for no limit)" });
                }
            }
            rate = arr(v);
        }
        let servo = Servo::new(c.dt, &gains, &tmax[..n], &w0, c.servo).with_torque_rate(&rate[..n]);
        let ik = crate::arm::SphericalWristIk::new(&arm).is_ok();
        let zero_state = JointState::default();
        Ok(Self {
            n,
            dt: c.dt,
            plan_options: c.plan,
            supervisor: c.supervisor,
            acceleration_margin: c.acceleration_margin,
            saturation_ticks: c.saturation_ticks,
            stale_after: c.stale_after,
            stall_ticks: c.stall_ticks,
            stall_count: [0; MAX_DOF],
            stall_pushed: [0; MAX_DOF],
            stall_from: [0.0; MAX_DOF],
            amax_given,
            base_vmax: vmax,
            base_amax: amax,
            tmax,
            pmin,
            pmax,
            alarm_error: alarm,
            plausible_lo,
            plausible_hi,
            plausible_speed,
            vmax,
            amax,
            servo,
            ik,
            state: ControlState::Idle,
            started: false,
            t_last: f64::NEG_INFINITY,
            m_time_last: f64::NEG_INFINITY,
            position: [0.0; MAX_DOF],
            velocity: [0.0; MAX_DOF],
            hold: [0.0; MAX_DOF],
            plan: Box::default(),
            plan_start: 0.0,
            pending: Box::default(),
            pending_start: 0.0,
            hover_p: [0.0; MAX_DOF],
            hover_v: [0.0; MAX_DOF],
            hover_a: [0.0; MAX_DOF],
            hover_stop: [f64::INFINITY; MAX_DOF],
            hover_t0: 0.0,
            current: None,
            queue: Box::new(Queue {
                items: [QueuedMove { id: 0, target: [0.0; MAX_DOF], velocity: [0.0; MAX_DOF], planned_velocity: [0.0; MAX_DOF], stop: false }; QUEUE_CAPACITY],
                start: 0,
                len: 0,
            }),
            history: Box::new(History::new()),
            events: EventRing::new(),
            next_id: 0,
            sat_count: [0; MAX_DOF],
            sat_gap: [0; MAX_DOF],
            reference: [zero_state; MAX_DOF],
            command: Torques::zeros(n).map_err(|_| ControlError::Length { what: "arm", expected: MAX_DOF, got: n })?,
            switched: false,
            wants_brakes: false,
            signal_lost: false,
            last_good: false,
            hold_lost: false,
            sensor_check: Box::new(SensorCheck::new()),
            observer: c.observer.map(|o| Observer::new(n, c.dt, o)),
            home_inertia,
            inertia: core::array::from_fn(|i| if home_inertia[i] > 0.0 { home_inertia[i] } else { 1.0 }),
            feedforward: [0.0; MAX_DOF],
            mass: [0.0; MAX_DOF * MAX_DOF],
            factor: [0.0; MAX_DOF * MAX_DOF],
            factored: false,
            load: [0.0; MAX_DOF],
            since_prediction: 0,
            smoothed_acceleration: [0.0; MAX_DOF],
            payload_id,
            payload_rows: Box::new([[[0.0; PAYLOAD_PARAMETERS]; MAX_DOF]; 3]),
            payload_reported: false,
            model: arm,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }
    /// Control period, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The nominal arm model.
    pub fn model(&self) -> &ArmModel {
        &self.model
    }
    /// The state now.
    pub fn state(&self) -> ControlState {
        self.state
    }
    /// Velocity limits each move starts with, rad/s.
    pub fn max_velocity(&self) -> &[f64] {
        &self.base_vmax[..self.n]
    }
    /// Acceleration limits each move starts with, rad/s² (zeros until the first measurement
    /// when they come from the model).
    pub fn max_acceleration(&self) -> &[f64] {
        &self.base_amax[..self.n]
    }
    /// Torque limits, N·m.
    pub fn max_torque(&self) -> &[f64] {
        &self.tmax[..self.n]
    }
    /// Torque-rate limit of `joint`, N·m/s (∞: none).
    pub fn max_torque_rate(&self, joint: usize) -> f64 {
        self.servo.max_step(joint) / self.dt
    }
    /// The limits in force for the move now followed (eased by alarms): velocity (rad/s) and
    /// acceleration (rad/s²).
    pub fn limits_in_force(&self) -> (&[f64], &[f64]) {
        (&self.vmax[..self.n], &self.amax[..self.n])
    }
    /// The alarm limits on the integrated error, rad.
    pub fn alarm_error(&self) -> &[f64] {
        &self.alarm_error[..self.n]
    }
    /// The reference (planned position rad, velocity rad/s, acceleration rad/s²) of the last
    /// tick.
    pub fn reference(&self) -> &[JointState] {
        &self.reference[..self.n]
    }
    /// The plan now followed (or the hold, as a stationary plan).
    pub fn trajectory(&self) -> &DynTrajectory {
        &self.plan
    }
    /// Each joint's integrated velocity error at the last tick, rad.
    pub fn integrated_error(&self) -> [f64; MAX_DOF] {
        core::array::from_fn(|i| if i < self.n { self.servo.integrated_error(i) } else { 0.0 })
    }
    /// Whether each joint's last command was clamped at what its drive can deliver: +1 at the
    /// upper limit, −1 at the lower, 0 inside.
    pub fn saturation(&self) -> [f64; MAX_DOF] {
        core::array::from_fn(|i| if i < self.n { self.servo.saturation(i) } else { 0.0 })
    }
    /// Each joint's double integral at the last tick (strict or averaged), rad·s.
    pub fn double_integral(&self) -> [f64; MAX_DOF] {
        core::array::from_fn(|i| if i < self.n { self.servo.double_integral(i) } else { 0.0 })
    }
    /// The last command, N·m.
    pub fn last_command(&self) -> &Torques {
        &self.command
    }
    /// Whether the last tick replaced the reference (a new move, replan, hover entry or exit,
    /// arrival, fault): the ticks the bumpless switching is judged on.
    pub fn switched(&self) -> bool {
        self.switched
    }
    /// Whether the controller asks for the brakes: it has lost its measurements and is
    /// fading its commands to zero, or in a fault a joint was carried more than [`HOLD_LOST`]
    /// alarm limits from where it is held (holding has failed; until `clear_fault`).
    pub fn wants_brakes(&self) -> bool {
        self.wants_brakes
    }
    /// Moves waiting behind the one followed.
    pub fn queued(&self) -> usize {
        self.queue.len
    }
    /// The events since the last [`Controller::take_events`], oldest first.
    pub fn events(&self) -> impl Iterator<Item = &Event> {
        self.events.iter()
    }
    /// Move the events out into `out` (appended), emptying the controller's ring.
    pub fn take_events(&mut self, out: &mut Vec<Event>) {
        self.events.drain_into(out);
    }
    /// Events overwritten because nobody took them in time.
    pub fn events_lost(&self) -> u64 {
        self.events.lost()
    }

    fn emit(&mut self, time: f64, kind: EventKind) {
        self.events.push(Event { time, kind });
    }

    /// The state the next queued move will start from: position (rad) and velocity (rad/s).
    fn queue_end(&self) -> Option<([f64; MAX_DOF], [f64; MAX_DOF])> {
        if let Some(b) = self.queue.back() {
            return Some((b.target, b.planned_velocity));
        }
        match self.state {
            ControlState::Idle | ControlState::Holding if self.started => Some((self.hold, [0.0; MAX_DOF])),
            ControlState::Moving | ControlState::Hovering => {
                let t = if self.state == ControlState::Hovering { &self.pending } else { &self.plan };
                let p = core::array::from_fn(|i| if i < self.n { t.final_position(i) } else { 0.0 });
                let v = core::array::from_fn(|i| if i < self.n { t.final_velocity(i) } else { 0.0 });
                Some((p, v))
            }
            _ => None,
        }
    }

    /// The planning problem from (p0, v0) to (target, vf) within the limits. A joint that starts
    /// outside its range (pressed into an end stop, carried off by a fault) may come back in:
    /// its range reaches out to where it is, never further.
    fn problem(&self, p0: &[f64; MAX_DOF], v0: &[f64; MAX_DOF], target: &[f64; MAX_DOF], vf: &[f64; MAX_DOF], vmax: &[f64; MAX_DOF], amax: &[f64; MAX_DOF]) -> DynProblem {
        let min_position = core::array::from_fn(|i| self.pmin[i].min(p0[i]));
        let max_position = core::array::from_fn(|i| self.pmax[i].max(p0[i]));
        DynProblem {
            dof: self.n,
            position: *p0,
            velocity: *v0,
            target_position: *target,
            target_velocity: *vf,
            max_velocity: *vmax,
            max_acceleration: *amax,
            min_position,
            max_position,
            min_velocity: None,
            min_acceleration: None,
        }
    }

    /// Queue a move to `position` (rad, one per joint) arriving with `velocity` (rad/s; `None`:
    /// at rest), chained after the moves already queued. The planner checks it at once, from
    /// the state the queue will end in; a refusal is returned and nothing is queued. Needs one
    /// [`Controller::update`] first (the controller must know where the arm is).
    pub fn move_to(&mut self, position: &[f64], velocity: Option<&[f64]>) -> Result<AcceptedMove, ControlError> {
        let n = self.n;
        check_vec("position", position, n)?;
        let vf = match velocity {
            Some(v) => {
                check_vec("velocity", v, n)?;
                arr(v)
            }
            None => [0.0; MAX_DOF],
        };
        if self.state == ControlState::Fault {
            return Err(ControlError::Faulted);
        }
        let (p0, v0) = self.queue_end().ok_or(ControlError::NotStarted)?;
        if self.queue.len == QUEUE_CAPACITY {
            return Err(ControlError::QueueFull { capacity: QUEUE_CAPACITY });
        }
        // the target within the joint's own range (the plan's range reaches out to a start
        // outside it, so the planner alone would take a target between the two)
        for (joint, &value) in position.iter().enumerate() {
            let (min, max) = (self.pmin[joint], self.pmax[joint]);
            if !(value >= min && value <= max) {
                return Err(ControlError::Plan(crate::plan::PlanError::TargetOutOfRange { joint, value, min, max }));
            }
        }
        let target = arr(position);
        let pr = self.problem(&p0, &v0, &target, &vf, &self.base_vmax, &self.base_amax);
        let mut traj = DynTrajectory::default();
        plan_dyn_into(&pr, &self.plan_options, &mut traj)?;
        let id = self.next_id;
        self.next_id += 1;
        let planned: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { traj.final_velocity(i) } else { 0.0 });
        self.queue.push(QueuedMove { id, target, velocity: vf, planned_velocity: planned, stop: false });
        let t = self.t_last;
        self.emit(t, EventKind::Accepted { move_id: id, time_to_go: traj.duration() });
        Ok(AcceptedMove { id, trajectory: traj })
    }

    /// Queue a move of the flange to `pose` (base frame, m and rad), arriving at rest, through
    /// inverse kinematics: the closed form where the arm has a spherical wrist (the solution
    /// nearest the configuration the queue ends in), else damped least squares from there.
    pub fn move_to_pose(&mut self, pose: &Isometry3<f64>) -> Result<AcceptedMove, ControlError> {
        if self.state == ControlState::Fault {
            return Err(ControlError::Faulted);
        }
        let (p0, _) = self.queue_end().ok_or(ControlError::NotStarted)?;
        let n = self.n;
        let near = &p0[..n];
        let mut q = [0.0; MAX_DOF];
        if self.ik {
            let sols = closed_form(&self.model, pose, Some(near))?;
            let best = sols.nearest(near).or_else(|| sols.iter().next()).ok_or(ControlError::Ik(crate::arm::IkError::NotApplicable("no solution")))?;
            q[..6].copy_from_slice(&best.q);
        } else {
            dls(&self.model, pose, near, &DlsOptions::default(), &mut q[..n])?;
        }
        self.move_to(&q[..n], None)
    }

    /// Queue a move that brings the named frame ([`ArmModel::frames`](crate::arm::ArmModel::frames),
    /// e.g. a URDF's `tool0`; `"flange"` is the flange) to `pose` (base frame, m and rad),
    /// arriving at rest, as [`move_to_pose`](Self::move_to_pose) does for the flange. The frame
    /// must be carried by the last joint: a frame on an earlier link does not fix the flange's
    /// pose, and is refused ([`ControlError::Frame`]).
    pub fn move_to_frame_pose(&mut self, pose: &Isometry3<f64>, frame: &str) -> Result<AcceptedMove, ControlError> {
        let last = self.n - 1;
        let placement = match self.model.frame(frame) {
            Some(f) if f.joint == Some(last) => f.placement,
            Some(f) => {
                let on = f.joint.map_or("the base".to_string(), |j| format!("joint {j}"));
                return Err(ControlError::Frame { frame: frame.into(), reason: format!("it is carried by {on}, not by the last joint ({last}): its pose does not fix the flange's") });
            }
            None if frame == "flange" => *self.model.flange(),
            None => {
                let mut known: Vec<&str> = self.model.frames().iter().map(|f| f.name.as_str()).collect();
                known.push("flange");
                return Err(ControlError::Frame { frame: frame.into(), reason: format!("the arm has no such frame (frames: {})", known.join(", ")) });
            }
        };
        // frame = carrier · placement and flange = carrier · F, so flange = frame · placement⁻¹ · F
        let flange = pose * placement.inverse() * self.model.flange();
        self.move_to_pose(&flange)
    }

    /// Leave a fault: forget the queue and hold where the arm was last measured. Does nothing
    /// outside a fault.
    pub fn clear_fault(&mut self) {
        if self.state != ControlState::Fault {
            return;
        }
        self.queue.clear();
        self.current = None;
        self.hold = self.position;
        self.set_stationary();
        self.state = if self.started { ControlState::Holding } else { ControlState::Idle };
        self.servo.realign();
        for i in 0..self.n {
            self.servo.freeze_integral(i, false);
        }
        self.wants_brakes = false;
        self.hold_lost = false;
        // the sensors are judged afresh: what was read in the fault is not held against them
        self.sensor_check.clear();
        let t = self.t_last;
        self.emit(t, EventKind::Cleared);
    }

    fn set_stationary(&mut self) {
        *self.plan = DynTrajectory::stationary(&self.hold[..self.n]);
        self.plan_start = self.t_last;
    }

    fn fault(&mut self, t: f64, reason: FaultReason) {
        if self.state != ControlState::Fault {
            self.emit(t, EventKind::Fault { reason });
        }
        self.state = ControlState::Fault;
        self.queue.clear();
        self.current = None;
        self.switched = true;
        self.servo.realign();
        self.servo.set_holding(true);
        self.hold = self.position;
        self.set_stationary();
    }

    /// One control tick at controller time `t` (s) with the latest `measurement`: the torque
    /// command (N·m) for the next period. Allocation-free, bounded work.
    ///
    /// A measurement of the wrong joint count, or a `t` that is not finite or does not advance,
    /// is refused (`Err`) and changes nothing. A measurement that is NaN, stale or out of
    /// order faults the controller (with an event), and it keeps returning finite torques:
    /// holding where the arm was last measured while the readings are good, fading its last
    /// command to zero (and asking for the brakes) while they are not.
    pub fn update(&mut self, t: f64, measurement: &Measurement) -> Result<Torques, ControlError> {
        let n = self.n;
        if measurement.dof() != n {
            return Err(ControlError::Length { what: "measurement", expected: n, got: measurement.dof() });
        }
        if !t.is_finite() {
            return Err(ControlError::NonFiniteTime { value: t });
        }
        if t <= self.t_last {
            return Err(ControlError::TimeNotAdvancing { time: t, last: self.t_last });
        }
        self.switched = false;
        // the reading itself
        let gap = t - self.t_last;
        self.t_last = t;
        let reason = self.check_measurement(t, measurement).or_else(|| self.check_consistency(measurement));
        if let Some(reason) = reason {
            self.signal_lost = true;
            self.last_good = false;
            self.sensor_check.clear();
            if self.state != ControlState::Fault {
                // keep the last good reading as the hold
                self.fault(t, reason);
            }
            return Ok(self.fade_out());
        }
        self.signal_lost = false;
        let last_good_before = core::mem::replace(&mut self.last_good, true);
        let elapsed = measurement.time - self.m_time_last;
        if let Some(o) = &mut self.observer {
            // a reading after a gap of more than a few periods starts the estimates afresh
            if !self.started || !last_good_before || elapsed > 8.0 * self.dt {
                o.reset(&measurement.position, &measurement.velocity);
            } else if elapsed > 0.0 {
                o.correct(elapsed, &measurement.position, &measurement.velocity);
            }
        }
        self.m_time_last = measurement.time;
        self.position[..n].copy_from_slice(&measurement.position);
        self.velocity[..n].copy_from_slice(&measurement.velocity);
        if !self.started {
            self.start(t);
        }
        // ticks missed while a move is followed: the arm ran on an old command
        let bound = self.dt + self.stale_after;
        if matches!(self.state, ControlState::Moving | ControlState::Hovering) && gap > bound {
            self.fault(t, FaultReason::MissedTicks { gap, bound });
        }
        if self.state == ControlState::Fault {
            // holding where it faulted; a joint carried away from the hold cannot be held
            self.hold_lost |= (0..n).any(|i| (self.position[i] - self.hold[i]).abs() > HOLD_LOST * self.alarm_error[i]);
            self.wants_brakes = self.hold_lost;
        }
        self.advance(t);
        // reference at t
        let mut reference = [JointState::default(); MAX_DOF];
        match self.state {
            ControlState::Hovering => {
                for i in 0..n {
                    let dt = t - self.hover_t0;
                    reference[i] = self.hover_state(i, dt);
                }
            }
            _ => self.plan.at_into(t - self.plan_start, &mut reference[..n]),
        }
        // the supervisor
        if self.state == ControlState::Moving && self.supervisor.enabled {
            self.supervise(t, &reference);
            if self.state == ControlState::Hovering {
                for i in 0..n {
                    reference[i] = self.hover_state(i, 0.0);
                }
            } else if self.switched {
                self.plan.at_into(t - self.plan_start, &mut reference[..n]);
            }
        }
        let clamp: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { self.servo.saturation(i) } else { 0.0 });
        self.history.push(measurement.time, &measurement.position, &reference[..n], &clamp[..n]);
        // the pose's inertia: the observer's model and the gain schedule
        let so = *self.servo.options();
        if so.gain_schedule || self.observer.is_some() {
            let m = &mut self.mass;
            if mass_matrix(&self.model, &self.position[..n], &mut m[..n * n]).is_ok() {
                for i in 0..n {
                    m[i * n + i] += self.model.joints()[i].drive.armature();
                    if m[i * n + i] > 0.0 {
                        self.inertia[i] = m[i * n + i];
                    }
                }
                self.factor = *m;
                self.factored = crate::linalg::cholesky(&mut self.factor, n, n).is_ok();
            } else {
                self.factored = false;
            }
            if so.gain_schedule {
                let scale: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n && self.home_inertia[i] > 0.0 { self.inertia[i] / self.home_inertia[i] } else { 1.0 });
                self.servo.schedule(&scale[..n]);
            }
        }
        // the planned acceleration the feed-forward takes, smoothed over FEEDFORWARD_SMOOTHING
        let k = self.dt / (FEEDFORWARD_SMOOTHING + self.dt);
        for i in 0..n {
            self.smoothed_acceleration[i] += k * (reference[i].acceleration - self.smoothed_acceleration[i]);
        }
        // feed-forward from the nominal model
        let holding = matches!(self.state, ControlState::Holding | ControlState::Idle | ControlState::Fault);
        let mut ff = [0.0; MAX_DOF];
        self.nominal_feedforward(&reference, &mut ff);
        self.feedforward = ff;
        let mut total = ff;
        self.payload_feedforward(&reference, &mut total);
        if let Some(o) = &mut self.observer {
            for i in 0..n {
                o.set_adapting(i, !holding || o.velocity(i).abs() > ADAPT_SPEED);
            }
            // τ_load = −M·w, through the whole mass matrix (the diagonal where it is not known)
            // added while the plan moves the joint, faded out as it slows to rest: at rest the
            // estimate would chase static friction and the unmodelled inertia's reaction
            let k = o.options().compensation;
            for r in 0..n {
                self.load[r] = if self.factored { -(0..n).map(|c| self.mass[r * n + c] * o.unexplained(c)).sum::<f64>() } else { -self.inertia[r] * o.unexplained(r) };
                let fade = (reference[r].velocity.abs() / COMPENSATION_SPEED).min(1.0);
                total[r] += k * fade * self.load[r];
            }
        }
        self.identify_payload(t);
        if self.switched {
            self.servo.realign();
        }
        self.servo.set_holding(holding);
        let mut out = [0.0; MAX_DOF];
        let velocity = match (&self.observer, so.velocity) {
            (Some(o), VelocitySource::Observer) => core::array::from_fn(|i| if i < n { o.velocity(i) } else { 0.0 }),
            _ => self.velocity,
        };
        self.servo.command(&reference[..n], &self.position[..n], &velocity[..n], &total[..n], &mut out[..n]);
        self.reference = reference;
        // never a NaN passed on: a command whose terms overflowed faults, and the last finite
        // command fades out
        if let Some(joint) = (0..n).find(|&i| !out[i].is_finite()) {
            self.fault(t, FaultReason::NonFiniteCommand { joint });
            self.reference = self.plan.at(0.0);
            self.servo.reset_last(&self.command[..n]);
            return Ok(self.fade_out());
        }
        self.command.copy_from_slice(&out[..n]);
        if let Some(o) = &mut self.observer {
            // the arm's acceleration the nominal model predicts: q̈_d + M⁻¹·(u − τ_ff)
            let mut a: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { out[i] - ff[i] } else { 0.0 });
            if self.factored {
                crate::linalg::cholesky_solve(&self.factor, n, n, &mut a[..n]);
            } else {
                for i in 0..n {
                    a[i] /= self.inertia[i];
                }
            }
            for i in 0..n {
                a[i] += self.reference[i].acceleration;
            }
            o.input(&a[..n]);
        }
        self.detect_stall(t, &out);
        Ok(self.command)
    }

    /// One tick of the payload identification: while a move is followed, the regressor at the
    /// observer's state, lagged as the load estimate is, against the load estimate; an event
    /// when the move's first estimate is ready.
    fn identify_payload(&mut self, t: f64) {
        let n = self.n;
        let (Some(id), Some(o)) = (&mut self.payload_id, &self.observer) else { return };
        let Some(cur) = self.current else { return };
        if self.state != ControlState::Moving || cur.stop {
            return;
        }
        let q: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { o.position(i) } else { 0.0 });
        let v: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { o.velocity(i) } else { 0.0 });
        let a: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { o.acceleration(i) } else { 0.0 });
        let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
        if regressor(&self.model, &q[..n], &v[..n], &a[..n], &mut y).is_err() {
            return;
        }
        let k = (o.options().bandwidth * self.dt).min(1.0);
        let rows = &mut *self.payload_rows;
        for i in 0..n {
            for p in 0..PAYLOAD_PARAMETERS {
                rows[0][i][p] += k * (y[i][p] - rows[0][i][p]);
                rows[1][i][p] += k * (rows[0][i][p] - rows[1][i][p]);
                rows[2][i][p] += k * (rows[1][i][p] - rows[2][i][p]);
            }
        }
        if id.update(&rows[2][..n], &self.load[..n]).is_err() || self.payload_reported {
            return;
        }
        if let Some(e) = id.estimate() {
            self.payload_reported = true;
            self.emit(t, EventKind::PayloadEstimate { move_id: cur.id, mass: e.mass, com: e.com, mass_std: e.mass_std });
        }
    }

    /// The payload identification's estimate: mass (kg), centre of mass (m, flange frame) and
    /// their standard deviations; `None` without identification, or before the data tell the
    /// mass (it needs motion: nothing is identified before the first move).
    pub fn payload_estimate(&self) -> Option<PayloadEstimate> {
        self.payload_id.as_ref().and_then(|id| id.estimate())
    }

    /// The identified payload's torque at the planned state (N·m) added into `total` where the
    /// servo's options feed it forward and the estimate is ready: `Y(q_d, q̇_d, q̈_d)·φ̂`. Kept
    /// apart from the nominal feed-forward, which the observer takes to produce the planned
    /// acceleration: the payload stays unexplained to the observer, so the identification keeps
    /// seeing the whole payload rather than what the feed-forward has not yet carried (fed
    /// back, it settled at half the mass).
    fn payload_feedforward(&self, reference: &[JointState; MAX_DOF], total: &mut [f64; MAX_DOF]) {
        let n = self.n;
        let (true, Some(id)) = (self.servo.options().feedforward.payload, &self.payload_id) else { return };
        if !id.ready() {
            return;
        }
        let q: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].position);
        let v: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].velocity);
        let phi = id.payload_parameters();
        let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
        if regressor(&self.model, &q[..n], &v[..n], &self.smoothed_acceleration[..n], &mut y).is_err() {
            return;
        }
        for i in 0..n {
            let tau: f64 = (0..PAYLOAD_PARAMETERS).map(|p| y[i][p] * phi[p]).sum();
            if tau.is_finite() {
                total[i] += tau;
            }
        }
    }

    /// The nominal model's torque for the reference (N·m) into `ff`: the whole model at the
    /// planned state, or the paper-era partial terms (gravity at the measured pose, the
    /// planned acceleration through the inertia), as the servo's options say. A pose the
    /// dynamics refuse gives no feed-forward.
    fn nominal_feedforward(&self, reference: &[JointState; MAX_DOF], ff: &mut [f64; MAX_DOF]) {
        let n = self.n;
        let fo = self.servo.options().feedforward;
        if fo.model {
            let q: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].position);
            let v: [f64; MAX_DOF] = core::array::from_fn(|i| reference[i].velocity);
            let a = self.smoothed_acceleration;
            if inverse_dynamics(&self.model, &q[..n], &v[..n], &a[..n], &mut ff[..n]).is_err() {
                *ff = [0.0; MAX_DOF];
                return;
            }
            for (i, j) in self.model.joints().iter().enumerate() {
                let d = &j.drive;
                let coulomb = if v[i] >= 0.0 { d.coulomb_link(true) } else { d.coulomb_link(false) };
                ff[i] += d.armature() * a[i] + d.viscous_link() * v[i] + coulomb * (v[i] / 0.01).tanh();
            }
            return;
        }
        if fo.gravity && gravity(&self.model, &self.position[..n], &mut ff[..n]).is_err() {
            *ff = [0.0; MAX_DOF];
        }
        if fo.acceleration {
            let mut m = [0.0; MAX_DOF * MAX_DOF];
            if mass_matrix(&self.model, &self.position[..n], &mut m[..n * n]).is_ok() {
                for r in 0..n {
                    let mut s = self.model.joints()[r].drive.armature() * reference[r].acceleration;
                    for c in 0..n {
                        s += m[r * n + c] * reference[c].acceleration;
                    }
                    ff[r] += s;
                }
            }
        }
    }

    /// The stall detector: while a move is followed, a joint that has moved less than
    /// [`STALL_MOTION`] for `stall_ticks` ticks, with its command at the torque limit towards
    /// its error on at least [`STALL_SATURATED`] of them, faults the controller, which then
    /// holds where the joint stopped. (The supervisor's alarms come sooner, but they ease the
    /// limits and replan; a joint that cannot move at all would be replanned to the floor.)
    fn detect_stall(&mut self, t: f64, out: &[f64; MAX_DOF]) {
        let following = matches!(self.state, ControlState::Moving | ControlState::Hovering);
        for i in 0..self.n {
            if !following || self.stall_ticks == 0 || (self.position[i] - self.stall_from[i]).abs() > STALL_MOTION {
                self.stall_from[i] = self.position[i];
                self.stall_count[i] = 0;
                self.stall_pushed[i] = 0;
                continue;
            }
            self.stall_count[i] += 1;
            let clamp = self.servo.saturation(i);
            if clamp != 0.0 && clamp * (self.reference[i].position - self.position[i]) > 0.0 {
                self.stall_pushed[i] += 1;
            }
            if self.stall_count[i] >= self.stall_ticks && self.stall_pushed[i] >= STALL_SATURATED.min(self.stall_ticks) {
                let reason = FaultReason::Stalled { joint: i, ticks: self.stall_count[i], pushed: self.stall_pushed[i], moved: self.position[i] - self.stall_from[i], command: out[i] };
                self.fault(t, reason);
                // held where it stopped, pushing no harder: what stops it may push it back,
                // and an integrator would wind up against that
                self.servo.freeze_integral(i, true);
                for j in 0..self.n {
                    self.stall_from[j] = self.position[j];
                    self.stall_count[j] = 0;
                    self.stall_pushed[j] = 0;
                }
                return;
            }
        }
    }

    /// Whether a reading can be used; the fault it causes if not.
    fn check_measurement(&self, t: f64, m: &Measurement) -> Option<FaultReason> {
        for i in 0..self.n {
            for (quantity, value) in [("position", m.position[i]), ("velocity", m.velocity[i])] {
                if !value.is_finite() {
                    return Some(FaultReason::NonFiniteMeasurement { joint: i, quantity, value });
                }
            }
            let p = m.position[i];
            if p < self.plausible_lo[i] || p > self.plausible_hi[i] {
                let bound = if p < self.plausible_lo[i] { self.plausible_lo[i] } else { self.plausible_hi[i] };
                return Some(FaultReason::ImplausibleMeasurement { joint: i, quantity: "position", value: p, bound });
            }
            let v = m.velocity[i];
            if v.abs() > self.plausible_speed[i] {
                return Some(FaultReason::ImplausibleMeasurement { joint: i, quantity: "velocity", value: v, bound: self.plausible_speed[i] });
            }
        }
        if !m.time.is_finite() || m.time < self.m_time_last {
            return Some(FaultReason::TimeNotAdvancing { time: m.time, last: self.m_time_last });
        }
        let age = t - m.time;
        if age > self.stale_after {
            return Some(FaultReason::StaleMeasurement { age, limit: self.stale_after });
        }
        None
    }

    /// The reading against the last one used: an encoder jump the tachometer does not explain,
    /// and (over the window) a tachometer that disagrees with the encoder. Consecutive readings
    /// only (at most two periods apart, the last one used): across a gap the arm may have moved
    /// as nothing recorded, and the window starts again.
    fn check_consistency(&mut self, m: &Measurement) -> Option<FaultReason> {
        let n = self.n;
        let dt_m = m.time - self.m_time_last;
        let consecutive = self.last_good && dt_m > 0.0 && dt_m <= 2.0 * self.dt;
        if !consecutive {
            self.sensor_check.clear();
            return None;
        }
        let mut encoder = [0.0; MAX_DOF];
        let mut tachometer = [0.0; MAX_DOF];
        let mut skew = [0.0; MAX_DOF];
        for i in 0..n {
            let jump = m.position[i] - self.position[i];
            let expected = 0.5 * (m.velocity[i] + self.velocity[i]) * dt_m;
            if (jump - expected).abs() > JUMP_TOLERANCE + 0.5 * expected.abs() {
                return Some(FaultReason::PositionJump { joint: i, jump, expected });
            }
            encoder[i] = jump;
            tachometer[i] = expected;
            skew[i] = 0.5 * (m.velocity[i] - self.velocity[i]) * dt_m;
        }
        let (window, enc, tach, skew) = self.sensor_check.push(n, dt_m, &encoder[..n], &tachometer[..n], &skew[..n])?;
        (0..n)
            .find(|&i| (enc[i] - tach[i]).abs() > 0.3 * enc[i].abs().max(tach[i].abs()) + TACHOMETER_TOLERANCE + skew[i].abs())
            .map(|joint| FaultReason::TachometerDisagrees { joint, window, tachometer: tach[joint], encoder: enc[joint] })
    }

    /// The command while readings are lost: the last one fading to zero (50 ms time constant,
    /// no faster than the torque-rate limit allows).
    fn fade_out(&mut self) -> Torques {
        self.wants_brakes = true;
        let k = (-self.dt / 0.05).exp();
        for (i, u) in self.command.iter_mut().enumerate() {
            let faded = *u * k;
            let step = self.servo.max_step(i);
            *u = if (*u - faded).abs() <= step { faded } else { *u - step.copysign(*u) };
        }
        // what was sent is where the servo continues from
        self.servo.set_last(&self.command[..self.n]);
        self.command
    }

    /// The first good measurement: hold there; make the default accelerations.
    fn start(&mut self, t: f64) {
        let n = self.n;
        self.started = true;
        self.hold = self.position;
        self.set_stationary();
        self.plan_start = t;
        if !self.amax_given {
            let mut a = [0.0; MAX_DOF];
            match default_accelerations(&self.model, &self.position[..n], &self.base_vmax[..n], &self.tmax[..n], self.acceleration_margin, &mut a[..n]) {
                Ok(()) => self.base_amax = a,
                Err(MarginError::NoMargin { joint, margin }) => {
                    self.fault(t, FaultReason::NoTorqueMargin { joint, margin });
                    return;
                }
                Err(MarginError::Dynamics(error)) => {
                    self.fault(t, FaultReason::NominalDynamics { error });
                    return;
                }
            }
        }
        self.vmax = self.base_vmax;
        self.amax = self.base_amax;
        self.servo.realign();
    }

    /// Moves on through the state machine: hover ending, moves ending and starting.
    fn advance(&mut self, t: f64) {
        if self.state == ControlState::Fault {
            return;
        }
        if self.state == ControlState::Hovering && t >= self.pending_start {
            core::mem::swap(&mut self.plan, &mut self.pending);
            self.plan_start = self.pending_start;
            self.state = ControlState::Moving;
            self.switched = true;
        }
        // a bounded number of moves may end in one tick (zero-length moves)
        for _ in 0..=QUEUE_CAPACITY + 1 {
            match self.state {
                ControlState::Idle | ControlState::Holding => {
                    if self.queue.len == 0 {
                        return;
                    }
                    let (p, v) = (self.hold, [0.0; MAX_DOF]);
                    if !self.start_next(t, t, p, v) {
                        return;
                    }
                }
                ControlState::Moving => {
                    let end = self.plan_start + self.plan.duration();
                    if t < end {
                        return;
                    }
                    self.finish_move(t);
                    let n = self.n;
                    let p = core::array::from_fn(|i| if i < n { self.plan.final_position(i) } else { 0.0 });
                    let v: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { self.plan.final_velocity(i) } else { 0.0 });
                    let stopped_move = self.current.map(|c| c.stop).unwrap_or(false);
                    let id = self.current.map(|c| c.id).unwrap_or(0);
                    self.current = None;
                    if self.queue.len == 0 {
                        if v[..n].iter().any(|&x| x != 0.0) && !stopped_move {
                            // brake to rest where the deceleration limits take it
                            let mut target = p;
                            for i in 0..n {
                                target[i] = (p[i] + v[i] * v[i].abs() / (2.0 * self.base_amax[i])).clamp(self.pmin[i], self.pmax[i]);
                            }
                            self.queue.push(QueuedMove { id, target, velocity: [0.0; MAX_DOF], planned_velocity: [0.0; MAX_DOF], stop: true });
                            self.emit(t, EventKind::Stopping { move_id: id });
                        } else {
                            self.hold = p;
                            self.set_stationary();
                            self.state = ControlState::Holding;
                            self.switched = true;
                            return;
                        }
                    }
                    if !self.start_next(t, end, p, v) {
                        return;
                    }
                }
                _ => return,
            }
        }
    }

    /// Report arrival of the move that ends now.
    fn finish_move(&mut self, t: f64) {
        let Some(c) = self.current else { return };
        if c.stop {
            return;
        }
        for j in 0..self.n {
            self.emit(t, EventKind::Arrival { move_id: c.id, joint: j, position_error: c.target[j] - self.position[j], velocity: self.velocity[j] });
        }
        if let Some(e) = self.payload_estimate() {
            self.emit(t, EventKind::PayloadEstimate { move_id: c.id, mass: e.mass, com: e.com, mass_std: e.mass_std });
        }
    }

    /// Start the next queued move at `start` (s) from the reference state (p, v); false (and a
    /// fault) when the planner refuses it there.
    fn start_next(&mut self, t: f64, start: f64, p: [f64; MAX_DOF], v: [f64; MAX_DOF]) -> bool {
        let Some(m) = self.queue.pop() else { return false };
        self.vmax = self.base_vmax;
        self.amax = self.base_amax;
        let pr = self.problem(&p, &v, &m.target, &m.velocity, &self.vmax, &self.amax);
        if let Err(error) = plan_dyn_into(&pr, &self.plan_options, &mut self.plan) {
            self.fault(t, FaultReason::MovePlanFailed { move_id: m.id, error });
            return false;
        }
        self.plan_start = start;
        self.state = ControlState::Moving;
        self.switched = true;
        self.current = Some(ActiveMove { id: m.id, target: m.target, velocity: m.velocity, stop: m.stop, alarms: 0 });
        self.payload_reported = false;
        self.sat_count = [0; MAX_DOF];
        let md: [f64; MAX_DOF] = core::array::from_fn(|i| if i < self.n { self.plan.min_durations()[i] } else { 0.0 });
        if !m.stop {
            self.emit(t, EventKind::Started { move_id: m.id, time_to_go: self.plan.duration(), min_durations: md });
        }
        true
    }

    /// Whether `joint`'s saturated run, fitted since its error was least, shows it reaching
    /// less than the planned acceleration `a_plan` (rad/s²), beyond doubt: short by more than
    /// two standard errors of the fit and by more than 8 %, the fit's standard error within a
    /// tenth of the plan's value.
    fn falls_short(&self, joint: usize, a_plan: f64) -> bool {
        if a_plan == 0.0 {
            return false;
        }
        let want = a_plan.abs();
        match self.history.capability(joint, self.supervisor.min_samples, self.plan_start, f64::INFINITY) {
            Some(Capability::Slope { achieved, error, saturated: true, .. }) => {
                error <= 0.1 * want && achieved < want - 2.0 * error && achieved < 0.92 * want
            }
            _ => false,
        }
    }

    /// Ticks the command of `joint` has been clamped towards its error `e1` (rad): a gap of
    /// up to [`SATURATION_GAP`](super::supervisor::SATURATION_GAP) ticks, where noise pulls it
    /// back inside, does not end the run.
    fn count_saturation(&mut self, i: usize, e1: f64) {
        let clamp = self.servo.saturation(i);
        if clamp != 0.0 && clamp * e1 > 0.0 {
            self.sat_count[i] += 1;
            self.sat_gap[i] = 0;
        } else if self.sat_count[i] > 0 {
            self.sat_gap[i] += 1;
            if self.sat_gap[i] > super::supervisor::SATURATION_GAP {
                self.sat_count[i] = 0;
            }
        }
    }

    /// The alarm check of one tick, and what follows an alarm.
    fn supervise(&mut self, t: f64, reference: &[JointState; MAX_DOF]) {
        if self.supervisor.mode == SupervisorMode::Feasibility {
            self.supervise_feasibility(t, reference);
            return;
        }
        let n = self.n;
        let Some(mut cur) = self.current else { return };
        if cur.stop {
            return;
        }
        let mut alarming = [false; MAX_DOF];
        let mut early = [false; MAX_DOF];
        let mut any = false;
        for i in 0..n {
            let e1 = reference[i].position - self.position[i];
            self.count_saturation(i, e1);
            // the early alarm: the command clamped for a while, and the joint shown (by a fit it
            // can trust, since its error was least) to fall short of the acceleration its plan
            // asks: the plan has become unreachable
            let early_now = self.saturation_ticks > 0
                && self.sat_count[i] >= self.saturation_ticks
                && e1.abs() > 0.3 * self.alarm_error[i]
                && self.falls_short(i, reference[i].acceleration);
            if e1.abs() > self.alarm_error[i] || early_now {
                alarming[i] = true;
                early[i] = e1.abs() <= self.alarm_error[i];
                any = true;
            }
        }
        if !any {
            return;
        }
        if !self.count_alarm(t, &mut cur, &alarming, reference) {
            return;
        }
        let ease = 1.0 - self.supervisor.ease;
        let floor = self.supervisor.min_fraction;
        for i in 0..n {
            if !alarming[i] {
                continue;
            }
            let e1 = reference[i].position - self.position[i];
            let cap = self.history.capability(i, self.supervisor.min_samples, self.plan_start.min(t), 0.1 * self.vmax[i]);
            let mut drive_saturated = false;
            let mut estimate_used = false;
            let (estimate, eased) = match cap {
                Some(Capability::Speed { achieved, .. }) => {
                    let lo = floor * self.base_vmax[i];
                    if self.vmax[i] <= lo * (1.0 + 1e-9) {
                        self.fault(t, FaultReason::AtFloor { joint: i, floor: lo });
                        return;
                    }
                    estimate_used = achieved < self.vmax[i];
                    let v = (ease * achieved).min(ease * self.vmax[i]).max(lo);
                    self.vmax[i] = v;
                    (Estimate::Speed(achieved), v)
                }
                other => {
                    let (achieved, base) = match other {
                        Some(Capability::Slope { achieved, error, saturated, .. }) => {
                            drive_saturated = saturated;
                            // a saturated drive shows what the joint can do, where the fit can be
                            // trusted (its standard error within a tenth); otherwise (too few
                            // ticks for so small a slope, a limb still recovering from a fall)
                            // the limit in force is eased, as where the drive had more to give
                            let trusted = saturated && achieved > 0.0 && error <= 0.1 * achieved;
                            estimate_used = trusted && achieved < self.amax[i];
                            (achieved, if trusted { achieved } else { self.amax[i] })
                        }
                        _ => (self.amax[i], self.amax[i]),
                    };
                    let lo = floor * self.base_amax[i];
                    if self.amax[i] <= lo * (1.0 + 1e-9) {
                        self.fault(t, FaultReason::AtFloor { joint: i, floor: lo });
                        return;
                    }
                    let mut a = (ease * base).min(ease * self.amax[i]).max(lo);
                    // never so low that stopping at the target from the present speed would need
                    // more (with a quarter to spare): a slope eased for speeding up would
                    // otherwise force an overshoot where braking is easy (drag, gravity helping)
                    if let Some(f) = self.history.recent_fit(i, self.supervisor.state_samples) {
                        let (v, d) = (f.velocity(t), cur.target[i] - f.position(t));
                        if v * d > 0.0 {
                            a = a.max((1.25 * v * v / (2.0 * d.abs())).min(self.amax[i]));
                        }
                    }
                    self.amax[i] = a;
                    (Estimate::Slope(achieved), a)
                }
            };
            self.emit(t, EventKind::Alarm { move_id: cur.id, joint: i, integrated_error: e1, limit: self.alarm_error[i], early: early[i], drive_saturated, estimate, estimate_used, eased });
        }
        self.replan(t, &cur);
    }

    /// An alarm of the move `cur` on the joints `alarming`: abort it (the abort-and-hold
    /// action), fault past the replan bound, or count it; true where a replan follows.
    fn count_alarm(&mut self, t: f64, cur: &mut ActiveMove, alarming: &[bool; MAX_DOF], reference: &[JointState; MAX_DOF]) -> bool {
        let first = (0..self.n).find(|&i| alarming[i]).unwrap_or(0);
        if self.supervisor.action == super::supervisor::AlarmAction::AbortAndHold {
            let path_error = reference[first].position - self.position[first];
            self.emit(t, EventKind::Aborted { move_id: cur.id, joint: first, path_error });
            self.queue.clear();
            self.current = None;
            self.hold = self.position;
            self.set_stationary();
            self.state = ControlState::Holding;
            self.switched = true;
            return false;
        }
        cur.alarms += 1;
        self.current = Some(*cur);
        if cur.alarms > self.supervisor.max_replans {
            self.fault(t, FaultReason::TooManyReplans { joint: first, alarms: cur.alarms, max: self.supervisor.max_replans });
            return false;
        }
        true
    }

    /// The hover's reference of joint `i` at `tau` s into the hover: the velocity held, or an
    /// even braking to rest at the target.
    fn hover_state(&self, i: usize, tau: f64) -> JointState {
        let (p, v, a) = (self.hover_p[i], self.hover_v[i], self.hover_a[i]);
        let t = tau.min(self.hover_stop[i]);
        JointState { position: p + v * t + 0.5 * a * t * t, velocity: v + a * t, acceleration: if tau < self.hover_stop[i] { a } else { 0.0 } }
    }

    /// Replan every joint of the move `cur` from the measured state within the limits in force,
    /// hovering for the replanning latency.
    fn replan(&mut self, t: f64, cur: &ActiveMove) {
        let n = self.n;
        // the state the new plan starts from: a fit of the last encoder readings
        let latency = self.supervisor.replan_latency;
        let mut p0 = [0.0; MAX_DOF];
        let mut v0 = [0.0; MAX_DOF];
        for i in 0..n {
            let (p, v) = match self.history.recent_fit(i, self.supervisor.state_samples) {
                Some(f) => (f.position(t), f.velocity(t)),
                None => (self.position[i], self.velocity[i]),
            };
            // the hover holds the velocity, unless that would carry the joint past its target
            // within the latency: then it brakes evenly to rest at the target
            let d = cur.target[i] - p;
            let (mut a, mut stop) = (0.0, f64::INFINITY);
            if latency > 0.0 && v * d > 0.0 && (v * latency).abs() > d.abs() {
                a = -v * v / (2.0 * d);
                stop = 2.0 * d / v;
            }
            self.hover_p[i] = p;
            self.hover_v[i] = v;
            self.hover_a[i] = a;
            self.hover_stop[i] = stop;
            let s = self.hover_state(i, latency);
            p0[i] = s.position;
            v0[i] = s.velocity;
        }
        let mut vf = cur.velocity;
        for i in 0..n {
            vf[i] = vf[i].clamp(-self.vmax[i], self.vmax[i]);
        }
        let mut options = self.plan_options;
        options.forbid_overspeed = self.supervisor.forbid_overspeed;
        // The move was checked logical when it was asked. From the measured state a joint that
        // has overshot, or lags short of where a chained move's final velocity was to carry it,
        // can have its distance against that velocity; that is the state's doing, not a caller's
        // mistake, and the planner's rules make the reversal it needs (a stop, the way back, a
        // run-up) where refusing it faulted the move mid-way (31 of 500 runs on the published
        // arms in MuJoCo).
        options.reject_illogical = false;
        self.since_prediction = 0;
        let old_ttg = (self.plan_start + self.plan.duration() - t).max(0.0);
        // A joint whose eased limits would carry it past its range while it brakes gets its
        // own limits back (braking within the range first; the eased slope is what the
        // supervisor guessed it achieves, the range is hard): at most one retry per joint.
        let mut restored = 0;
        loop {
            let pr = self.problem(&p0, &v0, &cur.target, &vf, &self.vmax, &self.amax);
            match plan_dyn_into(&pr, &options, &mut self.pending) {
                Ok(()) => break,
                Err(PlanError::PathOutOfRange { joint, .. }) if restored < n && self.amax[joint] < self.base_amax[joint] => {
                    self.amax[joint] = self.base_amax[joint];
                    self.vmax[joint] = self.base_vmax[joint];
                    vf[joint] = cur.velocity[joint].clamp(-self.vmax[joint], self.vmax[joint]);
                    restored += 1;
                }
                Err(error) => {
                    self.fault(t, FaultReason::ReplanFailed { move_id: cur.id, error });
                    return;
                }
            }
        }
        let new = &self.pending;
        let relaxed: [bool; MAX_DOF] = core::array::from_fn(|i| i < n && (new.relaxed()[i] || vf[i] != cur.velocity[i]));
        let fv: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { new.final_velocity(i) } else { 0.0 });
        let kind = EventKind::Replan {
            move_id: cur.id,
            old_time_to_go: old_ttg,
            new_time_to_go: new.duration() + latency,
            max_velocity: self.vmax,
            max_acceleration: self.amax,
            relaxed,
            final_velocity: fv,
        };
        self.emit(t, kind);
        self.sat_count = [0; MAX_DOF];
        self.switched = true;
        if latency > 0.0 {
            self.hover_t0 = t;
            self.pending_start = t + latency;
            self.state = ControlState::Hovering;
            self.emit(t, EventKind::Hover { duration: latency });
        } else {
            core::mem::swap(&mut self.plan, &mut self.pending);
            self.plan_start = t;
        }
    }

    /// The supervisor deciding on feasibility ([`SupervisorMode::Feasibility`]).
    fn supervise_feasibility(&mut self, t: f64, reference: &[JointState; MAX_DOF]) {
        let n = self.n;
        let Some(mut cur) = self.current else { return };
        if cur.stop {
            return;
        }
        let mut alarming = [false; MAX_DOF];
        let mut any = false;
        for i in 0..n {
            let e1 = reference[i].position - self.position[i];
            self.count_saturation(i, e1);
            let saturated = self.saturation_ticks > 0 && self.sat_count[i] >= self.saturation_ticks && e1.abs() > self.alarm_error[i];
            if saturated || e1.abs() > LOST_TRACK * self.alarm_error[i] {
                alarming[i] = true;
                any = true;
            }
        }
        // the rest of the plan against the drives, every FEASIBILITY_PERIOD ticks once the
        // observer's load estimate has had time to settle
        self.since_prediction += 1;
        let mut need = [1.0; MAX_DOF];
        let mut predicted = false;
        let settled = t - self.plan_start >= SETTLE_TIME || self.observer.is_none();
        if self.supervisor.predict && !any && settled && self.since_prediction >= FEASIBILITY_PERIOD {
            self.since_prediction = 0;
            self.required_scaling(t, 1.0, &mut need);
            for i in 0..n {
                if need[i] > 1.0 {
                    alarming[i] = true;
                    any = true;
                    predicted = true;
                }
            }
        }
        if !any {
            return;
        }
        if !self.count_alarm(t, &mut cur, &alarming, reference) {
            return;
        }
        // the scaling each joint needs to fit its limit with the margin, and at least the
        // paper's easing on a joint whose drive saturated though the model says it need not
        let margin = self.acceleration_margin;
        self.required_scaling(t, margin, &mut need);
        let least = 1.0 / (1.0 - self.supervisor.ease).sqrt();
        let floor = self.supervisor.min_fraction;
        for i in 0..n {
            let k = if alarming[i] { need[i].max(least) } else { need[i] };
            if k <= 1.0 {
                continue;
            }
            let lo = floor * self.base_amax[i];
            if self.amax[i] <= lo * (1.0 + 1e-9) {
                self.fault(t, FaultReason::AtFloor { joint: i, floor: lo });
                return;
            }
            let k = k.min(MAX_SCALE);
            self.vmax[i] = (self.vmax[i] / k).max(floor * self.base_vmax[i]);
            let mut a = (self.amax[i] / (k * k)).max(lo);
            // never so low that stopping at the target from the present speed would need more
            // (with a quarter to spare), as the paper's easing: the slowed plan must not carry
            // the joint past its target
            if let Some(f) = self.history.recent_fit(i, self.supervisor.state_samples) {
                let (v, d) = (f.velocity(t), cur.target[i] - f.position(t));
                if v * d > 0.0 {
                    a = a.max((1.25 * v * v / (2.0 * d.abs())).min(self.amax[i]));
                }
            }
            self.amax[i] = a;
            let e1 = reference[i].position - self.position[i];
            let drive_saturated = self.sat_count[i] >= self.saturation_ticks.max(1);
            self.emit(
                t,
                EventKind::Alarm {
                    move_id: cur.id,
                    joint: i,
                    integrated_error: e1,
                    limit: self.alarm_error[i],
                    early: predicted || e1.abs() <= self.alarm_error[i],
                    drive_saturated,
                    estimate: Estimate::TimeScale(k),
                    estimate_used: true,
                    eased: self.amax[i],
                },
            );
        }
        self.replan(t, &cur);
    }

    /// The time-scaling `k` (≥ 1; velocity ÷ k, acceleration ÷ k²) each joint's part of the
    /// rest of the plan needs for its torques to fit `fraction` of what its drive can give,
    /// into `need`: the nominal model at [`FEASIBILITY_SAMPLES`] instants of the remaining
    /// plan, plus the observer's present load estimate (taken as constant). The rigid-body
    /// terms that move with the plan (inertia, Coriolis, armature) shrink as 1/k²; gravity,
    /// friction and the load do not. A joint whose static torque alone passes its limit
    /// somewhere gets [`MAX_SCALE`]: no easing makes that reachable.
    fn required_scaling(&self, t: f64, fraction: f64, need: &mut [f64; MAX_DOF]) {
        let n = self.n;
        *need = [1.0; MAX_DOF];
        let elapsed = t - self.plan_start;
        let remaining = (self.plan.duration() - elapsed).max(0.0);
        if remaining <= 0.0 {
            return;
        }
        let mut st = [JointState::default(); MAX_DOF];
        let (mut full, mut g) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
        for s in 0..FEASIBILITY_SAMPLES {
            self.plan.at_into(elapsed + remaining * (s as f64 + 0.5) / FEASIBILITY_SAMPLES as f64, &mut st[..n]);
            let q: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].position);
            let v: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].velocity);
            let a: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].acceleration);
            if inverse_dynamics(&self.model, &q[..n], &v[..n], &a[..n], &mut full[..n]).is_err() || gravity(&self.model, &q[..n], &mut g[..n]).is_err() {
                return;
            }
            for (i, j) in self.model.joints().iter().enumerate() {
                let d = &j.drive;
                let moving = full[i] - g[i] + d.armature() * a[i];
                let coulomb = if v[i] >= 0.0 { d.coulomb_link(true) } else { -d.coulomb_link(false) };
                let load = if self.observer.is_some() { self.load[i] } else { 0.0 };
                let still = g[i] + d.viscous_link() * v[i] + coulomb * (v[i] / 0.01).tanh().abs() + load;
                let emf = if d.no_load_speed.is_finite() { (1.0 - v[i].abs() / d.no_load_speed).max(0.0) } else { 1.0 };
                let limit = fraction * self.tmax[i] * emf;
                let k2 = if still.abs() >= limit {
                    MAX_SCALE * MAX_SCALE
                } else if moving > 0.0 {
                    moving / (limit - still)
                } else {
                    -moving / (limit + still)
                };
                need[i] = need[i].max(k2.sqrt()).min(MAX_SCALE);
            }
        }
    }
}
