//! What a controller can be told, and its construction: every number checked, limits and
//! gains not given taken from the model.

use super::mode::Mode;
use super::queue::{Queue, QueuedMove, QUEUE_CAPACITY};
use super::sensors::SensorCheck;
use super::Controller;
use crate::arm::dynamics::ChainConst;
use crate::arm::ArmModel;
use crate::control::events::EventRing;
use crate::control::limits::{paper_gains, tuned_gains};
use crate::control::observer::{check_options, Observer, ObserverOptions};
use crate::control::payload::{PayloadEstimator, PayloadEstimatorOptions, PAYLOAD_PARAMETERS};
use crate::control::servo::{FeedForward, JointGains, Servo, ServoOptions, VelocitySource};
use crate::control::supervisor::{History, SaturationRuns, SupervisorMode, SupervisorOptions};
use crate::control::ControlError;
use crate::plan::{JointState, PlanOptions};
use crate::signals::Torques;
use crate::MAX_DOF;

/// Which PID gains the servo uses.
#[derive(Debug, Clone, PartialEq)]
pub enum Gains {
    /// Pole placement on the nominal inertia (see [`limits`](crate::control::limits)).
    Tuned,
    /// The paper's structure and ratios (5, 3/16, 8), scaled to the tuned derivative gain.
    Paper,
    /// Scaled to each drive's torque (see
    /// [`torque_scaled_gains`](crate::control::limits::torque_scaled_gains)): the model-based scheme's.
    TorqueScaled,
    /// One set per joint.
    Custom(Vec<JointGains>),
}

/// Where a controller's acceleration limits come from when it is not given them
/// (`max_acceleration: None`); see [`limits`](crate::control::limits).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccelerationDefaults {
    /// The paper's: one limit per joint, the same both ways, from the torque margin over gravity
    /// at the start pose (the first measurement), for every move.
    StartPose,
    /// Per move and per direction: gravity hinders a joint one way and helps it the other, so
    /// each move gets, towards + and towards −, what the margin allows at its start, middle and
    /// target poses; a joint lowering a load may accelerate harder than one lifting it.
    PerMove,
}

/// The order of the controller's plans, and their jerk limits.
#[derive(Debug, Clone, PartialEq)]
pub enum JerkLimits {
    /// Third order where the controller is given a torque-rate limit (`max_torque_rate`), each
    /// joint's jerk limit derived from it through its effective inertia at the start pose (the
    /// first measurement): [`JERK_RATE_FRACTION`] of the rate over the mass matrix's diagonal
    /// plus the armature, at most the acceleration limit reached in one period. Second order
    /// (the paper's plans) where it is not. The default.
    FromTorqueRate,
    /// Second order always (acceleration steps), a torque-rate limit or not.
    SecondOrder,
    /// Third order with these jerk limits per joint, rad/s³ (finite, positive).
    Given(Vec<f64>),
}

/// The model scheme's [`ServoOptions::integral_closing_horizon`], s: chosen on five published
/// arms in MuJoCo with friction the controller is not told of, and checked on a second seed
/// (BENCHMARKS.md, "The hold's integral left alone while the joint closes its error").
pub const INTEGRAL_CLOSING_HORIZON: f64 = 0.3;

/// The fraction of a joint's torque-rate limit its derived jerk limit asks of the drive through
/// its own inertia ([`JerkLimits::FromTorqueRate`]): the rest is left to the coupling of the
/// other joints' jerks, to gravity's change along the move and to the servo's corrections.
pub const JERK_RATE_FRACTION: f64 = 0.5;

/// Everything a [`Controller`] can be told, at 1 kHz with limits and gains from the arm model.
///
/// * [`Default`] is [`ControllerConfig::model`], the model-based scheme for any arm: the whole
///   nominal model as feed-forward ([`FeedForward::model`]), gains scaled to each drive's
///   torque ([`Gains::TorqueScaled`]) and scheduled with each joint's inertia at the pose, the
///   [observer](crate::control::observer) (its velocity for the D term, its load-torque estimate) and the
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
    /// Where the acceleration limits come from when `max_acceleration` is `None`.
    pub acceleration_defaults: AccelerationDefaults,
    /// Ticks a joint's command must stay clamped, with its error growing, to sound the alarm
    /// before the error reaches its limit; 0 turns this early alarm off.
    pub saturation_ticks: usize,
    /// Oldest a measurement may be when it is used, s.
    pub stale_after: f64,
    /// Ticks a joint may follow a move without moving [`STALL_MOTION`](super::STALL_MOTION),
    /// its command at the torque limit towards its error on
    /// [`STALL_SATURATED`](super::STALL_SATURATED) of them, before it is found stalled (a
    /// fault); 0 turns the stall detector off. 100 (0.1 s at 1 kHz) by default: a joint that
    /// gains less than 0.5 mrad in 0.1 s from rest accelerates at under 0.1 rad/s².
    pub stall_ticks: usize,
    /// A joint has arrived at the end of a move the arm then holds when it is within
    /// `arrival_position` rad of its target and slower than `arrival_velocity` rad/s (the
    /// velocity the servo reads: the observer's where it has one); the defaults,
    /// [`ARRIVAL_POSITION`](crate::control::ARRIVAL_POSITION) and
    /// [`ARRIVAL_VELOCITY`](crate::control::ARRIVAL_VELOCITY), are the tolerance
    /// [`evaluate`](crate::experiment::evaluate) judges completion by.
    pub arrival_position: f64,
    /// See `arrival_position`; rad/s.
    pub arrival_velocity: f64,
    /// Torque-rate limit per joint, N·m/s (positive; ∞ for none on that joint): no command
    /// differs from the last one sent by more than `max_torque_rate·dt`, whatever the servo,
    /// a switch or a fault asks. `None`: no limit (the servo's command is sent as computed).
    pub max_torque_rate: Option<Vec<f64>>,
    /// The plans' order and jerk limits: third order (jerk-limited, the acceleration continuous,
    /// so the feed-forward's torque changes no faster than the jerk allows) where jerk limits
    /// are given or a torque-rate limit is; see [`JerkLimits`].
    pub jerk: JerkLimits,
    /// The state observer; `None`: none (the servo reads the sensors as they are).
    pub observer: Option<ObserverOptions>,
    /// Online payload identification from the observer's load-torque estimate while the arm
    /// moves (see [`payload`](crate::control::payload)); `None`: none. Needs the observer.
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
        let paper = Self {
            dt,
            ..Self::paper()
        };
        let mut observer = ObserverOptions::default();
        if dt > 0.0 {
            observer.velocity_bandwidth = observer.velocity_bandwidth.min(0.2 / dt);
        }
        Self {
            gains: Gains::TorqueScaled,
            servo: ServoOptions {
                feedforward: FeedForward {
                    model: true,
                    ..FeedForward::default()
                },
                gain_schedule: true,
                velocity: VelocitySource::Observer,
                integral_closing_horizon: INTEGRAL_CLOSING_HORIZON,
                ..paper.servo
            },
            supervisor: SupervisorOptions {
                mode: SupervisorMode::Feasibility,
                ..paper.supervisor
            },
            observer: Some(observer),
            payload: Some(PayloadEstimatorOptions {
                forgetting: 0.995,
                min_updates: 150,
                ..PayloadEstimatorOptions::default()
            }),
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
            acceleration_defaults: AccelerationDefaults::StartPose,
            saturation_ticks: 12,
            stale_after: 0.005,
            stall_ticks: 100,
            arrival_position: crate::control::ARRIVAL_POSITION,
            arrival_velocity: crate::control::ARRIVAL_VELOCITY,
            max_torque_rate: None,
            jerk: JerkLimits::FromTorqueRate,
            observer: None,
            payload: None,
        }
    }
}

/// What a controller was told and derived at its construction: options, limits, ranges and
/// what a reading can plausibly be. Fixed while it runs, apart from `base_amax` where it comes
/// from the model: set once, at the first measurement (the torque margin at that pose).
#[derive(Debug, Clone)]
pub(super) struct Settings {
    /// How moves are planned.
    pub(super) plan_options: PlanOptions,
    /// How the supervisor decides.
    pub(super) supervisor: SupervisorOptions,
    /// Fraction of the torque margin the default accelerations may use (dimensionless).
    pub(super) acceleration_margin: f64,
    /// Where the acceleration limits come from when none were given.
    pub(super) acceleration_defaults: AccelerationDefaults,
    /// Ticks of clamped command that sound the early alarm (0: off).
    pub(super) saturation_ticks: usize,
    /// Oldest a measurement may be when it is used, s.
    pub(super) stale_after: f64,
    /// Ticks of the stall window (0: off).
    pub(super) stall_ticks: usize,
    /// The arrival tolerance: position rad, velocity rad/s.
    pub(super) arrival_position: f64,
    pub(super) arrival_velocity: f64,
    /// Third-order plans: the jerk limits were given (`Some`), or come from the torque-rate
    /// limit at the first measurement (`None` with `third_order`); second order without.
    pub(super) jerk_given: Option<[f64; MAX_DOF]>,
    pub(super) third_order: bool,
    /// The torque-rate limits, N·m/s (∞: none).
    pub(super) torque_rate: [f64; MAX_DOF],
    /// The jerk limits each move is planned with (third order), rad/s³: given, or derived at
    /// the first measurement.
    pub(super) base_jerk: [f64; MAX_DOF],
    /// Whether the acceleration limits were given (else they come from the model).
    pub(super) amax_given: bool,
    /// The velocity limits each move starts with, rad/s.
    pub(super) base_vmax: [f64; MAX_DOF],
    /// The acceleration limits each move starts with, rad/s².
    pub(super) base_amax: [f64; MAX_DOF],
    /// Torque limits, N·m.
    pub(super) tmax: [f64; MAX_DOF],
    /// Lower ends of the joints' ranges, rad.
    pub(super) pmin: [f64; MAX_DOF],
    /// Upper ends of the joints' ranges, rad.
    pub(super) pmax: [f64; MAX_DOF],
    /// The alarm limits on the integrated error, rad.
    pub(super) alarm_error: [f64; MAX_DOF],
    /// Plausible readings: positions within [lo, hi] (the range widened by a revolution),
    /// speeds up to `speed` (rad, rad/s).
    pub(super) plausible_lo: [f64; MAX_DOF],
    pub(super) plausible_hi: [f64; MAX_DOF],
    pub(super) plausible_speed: [f64; MAX_DOF],
    /// Whether the arm has a closed-form inverse (a spherical wrist).
    pub(super) ik: bool,
    /// Each joint's effective inertia (mass-matrix diagonal plus armature) at the pose the
    /// gains were made for, kg·m².
    pub(super) home_inertia: [f64; MAX_DOF],
    /// The position-independent parts of the model's chain, for the dynamics of every tick.
    pub(super) chain: ChainConst,
}

/// The controller's name of a payload-identification setting.
pub(super) fn payload_setting(field: &'static str) -> &'static str {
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

pub(super) fn check_vec(what: &'static str, v: &[f64], n: usize) -> Result<(), ControlError> {
    if v.len() != n {
        return Err(ControlError::Length {
            what,
            expected: n,
            got: v.len(),
        });
    }
    for (joint, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(ControlError::NotFinite {
                joint,
                quantity: what,
                value,
            });
        }
    }
    Ok(())
}

pub(super) fn positive(what: &'static str, v: &[f64]) -> Result<(), ControlError> {
    for (joint, &value) in v.iter().enumerate() {
        if !(value > 0.0) {
            return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                joint: Some(joint),
                quantity: what,
                value,
                reason: "must be positive",
            }));
        }
    }
    Ok(())
}

pub(super) fn arr(v: &[f64]) -> [f64; MAX_DOF] {
    let mut a = [0.0; MAX_DOF];
    a[..v.len()].copy_from_slice(v);
    a
}

impl Controller {
    /// A controller for `arm` (its nominal model: links, drives, ranges, and a payload only if
    /// it was told of one) configured by `config`. Every number is checked; limits and gains
    /// not given come from the model (see [`limits`](crate::control::limits)).
    pub fn new(arm: ArmModel, config: ControllerConfig) -> Result<Self, ControlError> {
        arm.validate()?;
        let n = arm.dof();
        let c = &config;
        if !(c.dt.is_finite() && c.dt > 0.0) {
            return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                joint: None,
                quantity: "dt",
                value: c.dt,
                reason: "must be finite and positive",
            }));
        }
        let scalar = |q: &'static str, v: f64, ok: bool, reason: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(ControlError::InvalidConfig(crate::InvalidSetting {
                    joint: None,
                    quantity: q,
                    value: v,
                    reason,
                }))
            }
        };
        let s = &c.supervisor;
        scalar(
            "supervisor.ease",
            s.ease,
            s.ease > 0.0 && s.ease < 1.0,
            "must lie in (0, 1)",
        )?;
        scalar(
            "supervisor.min_fraction",
            s.min_fraction,
            s.min_fraction > 0.0 && s.min_fraction < 1.0,
            "must lie in (0, 1)",
        )?;
        scalar(
            "supervisor.replan_latency",
            s.replan_latency,
            s.replan_latency >= 0.0 && s.replan_latency <= 1.0,
            "must lie in [0, 1] s",
        )?;
        scalar(
            "supervisor.min_samples",
            s.min_samples as f64,
            s.min_samples >= 3 && s.min_samples <= crate::control::supervisor::HISTORY,
            "must lie in 3 ..= 256",
        )?;
        scalar(
            "supervisor.state_samples",
            s.state_samples as f64,
            s.state_samples >= 2 && s.state_samples <= crate::control::supervisor::HISTORY,
            "must lie in 2 ..= 256",
        )?;
        scalar(
            "acceleration_margin",
            c.acceleration_margin,
            c.acceleration_margin > 0.0 && c.acceleration_margin <= 1.0,
            "must lie in (0, 1]",
        )?;
        scalar(
            "stale_after",
            c.stale_after,
            c.stale_after > 0.0 && c.stale_after.is_finite(),
            "must be finite and positive",
        )?;
        scalar(
            "saturation_ticks",
            c.saturation_ticks as f64,
            c.saturation_ticks <= crate::control::supervisor::HISTORY,
            "must be at most 256",
        )?;
        scalar(
            "stall_ticks",
            c.stall_ticks as f64,
            c.stall_ticks <= 60_000,
            "must be at most 60000 (a minute at 1 kHz)",
        )?;
        scalar(
            "arrival_position",
            c.arrival_position,
            c.arrival_position > 0.0 && c.arrival_position.is_finite(),
            "must be finite and positive (rad)",
        )?;
        scalar(
            "arrival_velocity",
            c.arrival_velocity,
            c.arrival_velocity > 0.0 && c.arrival_velocity.is_finite(),
            "must be finite and positive (rad/s)",
        )?;
        let so = &c.servo;
        scalar(
            "servo.integral_deadband",
            so.integral_deadband,
            so.integral_deadband >= 0.0 && so.integral_deadband.is_finite(),
            "must be finite and non-negative",
        )?;
        scalar(
            "servo.coupled_rate_limit",
            so.coupled_rate_limit,
            so.coupled_rate_limit >= 0.0 && so.coupled_rate_limit.is_finite(),
            "must be finite and non-negative (a fraction of the control rate; 0: no limit)",
        )?;
        scalar(
            "servo.integral_closing_horizon",
            so.integral_closing_horizon,
            so.integral_closing_horizon >= 0.0 && so.integral_closing_horizon.is_finite(),
            "must be finite and non-negative (s)",
        )?;
        scalar(
            "servo.bumpless_time_constant",
            so.bumpless_time_constant,
            so.bumpless_time_constant > 0.0 && so.bumpless_time_constant.is_finite(),
            "must be finite and positive",
        )?;
        if let crate::control::servo::IntegralMode::Averaged { horizon } = so.integral {
            let max = crate::control::servo::MAX_WINDOW as f64 * c.dt;
            scalar(
                "servo.integral.horizon",
                horizon,
                horizon >= c.dt && horizon <= max,
                "must lie between dt and 512 ticks",
            )?;
        }
        match so.smoothing {
            crate::control::servo::Smoothing::VelocityInput(a)
            | crate::control::servo::Smoothing::CommandOutput(a) => {
                scalar(
                    "servo.smoothing",
                    a as f64,
                    a <= crate::control::averager::MAX_MEMORY,
                    "memory length must be at most 32",
                )?;
            }
            crate::control::servo::Smoothing::Off => {}
        }
        if let Some(o) = &c.observer {
            check_options(o, c.dt).map_err(|(quantity, value, reason)| {
                ControlError::InvalidConfig(crate::InvalidSetting {
                    joint: None,
                    quantity,
                    value,
                    reason,
                })
            })?;
        } else if so.velocity == VelocitySource::Observer {
            return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                joint: None,
                quantity: "servo.velocity",
                value: f64::NAN,
                reason: "the observer's velocity needs the observer: give observer options",
            }));
        }
        if so.feedforward.payload && !(so.feedforward.model && c.payload.is_some()) {
            return Err(ControlError::InvalidConfig(crate::InvalidSetting { joint: None, quantity: "servo.feedforward.payload", value: f64::NAN, reason: "the identified payload's feed-forward needs the model feed-forward and the payload identification on" }));
        }
        let payload_id = match (&c.payload, &c.observer) {
            (None, _) => None,
            (Some(_), None) => return Err(ControlError::InvalidConfig(crate::InvalidSetting { joint: None, quantity: "payload", value: f64::NAN, reason: "payload identification needs the observer's load estimate: give observer options" })),
            (Some(o), Some(_)) => Some(Box::new(PayloadEstimator::new(*o).map_err(|e| match e {
                crate::control::payload::PayloadError::InvalidOption { quantity, value, reason } => ControlError::InvalidConfig(crate::InvalidSetting { joint: None, quantity: payload_setting(quantity), value, reason }),
                _ => ControlError::InvalidConfig(crate::InvalidSetting { joint: None, quantity: "payload", value: f64::NAN, reason: "refused" }),
            })?)),
        };
        let df = c.plan.daring_fraction;
        scalar(
            "plan.daring_fraction",
            df,
            df > 0.0 && df.is_finite(),
            "must be finite and positive",
        )?;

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
            return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                joint: Some(i),
                quantity: "max_velocity",
                value: vmax[i],
                reason: "the drive has no no-load speed to take it from: give max_velocity",
            }));
        }
        if let Some(v) = &c.max_torque {
            check_vec("max_torque", v, n)?;
            positive("max_torque", v)?;
            tmax = arr(v);
        } else if let Some(i) = (0..n).find(|&i| !tmax[i].is_finite()) {
            return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                joint: Some(i),
                quantity: "max_torque",
                value: tmax[i],
                reason: "the drive has no current limit to take it from: give max_torque",
            }));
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
        let home_inertia = crate::control::limits::home_inertia(&arm)?;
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
        let mut tuned = [JointGains {
            proportional: 0.0,
            integral: 0.0,
            derivative: 0.0,
        }; MAX_DOF];
        tuned_gains(&arm, &mut tuned[..n])?;
        let gains: Vec<JointGains> = match &c.gains {
            Gains::Tuned => tuned[..n].to_vec(),
            Gains::Paper => tuned[..n].iter().map(|g| paper_gains(g, c.dt)).collect(),
            Gains::TorqueScaled => {
                let mut g = [JointGains {
                    proportional: 0.0,
                    integral: 0.0,
                    derivative: 0.0,
                }; MAX_DOF];
                crate::control::limits::torque_scaled_gains(&arm, &tmax[..n], c.dt, &mut g[..n])?;
                g[..n].to_vec()
            }
            Gains::Custom(g) => {
                if g.len() != n {
                    return Err(ControlError::Length {
                        what: "gains",
                        expected: n,
                        got: g.len(),
                    });
                }
                for (i, gi) in g.iter().enumerate() {
                    for (q, v) in [
                        ("gains.proportional", gi.proportional),
                        ("gains.integral", gi.integral),
                        ("gains.derivative", gi.derivative),
                    ] {
                        if !(v.is_finite() && v >= 0.0) {
                            return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                                joint: Some(i),
                                quantity: q,
                                value: v,
                                reason: "must be finite and non-negative",
                            }));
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
            plausible_speed[i] = if w0[i].is_finite() && w0[i] > 0.0 {
                10.0 * w0[i]
            } else {
                100.0 * vmax[i]
            };
        }
        let mut rate = [f64::INFINITY; MAX_DOF];
        if let Some(v) = &c.max_torque_rate {
            if v.len() != n {
                return Err(ControlError::Length {
                    what: "max_torque_rate",
                    expected: n,
                    got: v.len(),
                });
            }
            for (joint, &value) in v.iter().enumerate() {
                if !(value > 0.0) {
                    return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                        joint: Some(joint),
                        quantity: "max_torque_rate",
                        value,
                        reason: "must be positive (N·m/s; inf for no limit)",
                    }));
                }
            }
            rate = arr(v);
        }
        let (jerk_given, third_order) = match &c.jerk {
            JerkLimits::SecondOrder => (None, false),
            JerkLimits::FromTorqueRate => (None, rate[..n].iter().any(|r| r.is_finite())),
            JerkLimits::Given(v) => {
                check_vec("max_jerk", v, n)?;
                for (joint, &value) in v.iter().enumerate() {
                    if !(crate::plan::MIN_LIMIT_3..=crate::plan::MAX_MAGNITUDE_3).contains(&value) {
                        return Err(ControlError::InvalidConfig(crate::InvalidSetting {
                            joint: Some(joint),
                            quantity: "max_jerk",
                            value,
                            reason: "must lie in [1e-8, 1e8] rad/s³",
                        }));
                    }
                }
                (Some(arr(v)), true)
            }
        };
        let servo = Servo::new(c.dt, &gains, &tmax[..n], &w0, c.servo).with_torque_rate(&rate[..n]);
        let ik = crate::arm::SphericalWristIk::new(&arm).is_ok();
        let zero_state = JointState::default();
        Ok(Self {
            n,
            dt: c.dt,
            settings: Settings {
                plan_options: c.plan,
                supervisor: c.supervisor,
                acceleration_margin: c.acceleration_margin,
                acceleration_defaults: c.acceleration_defaults,
                saturation_ticks: c.saturation_ticks,
                stale_after: c.stale_after,
                stall_ticks: c.stall_ticks,
                arrival_position: c.arrival_position,
                arrival_velocity: c.arrival_velocity,
                jerk_given,
                third_order,
                torque_rate: rate,
                base_jerk: jerk_given.unwrap_or([0.0; MAX_DOF]),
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
                ik,
                home_inertia,
                chain: ChainConst::new(&arm),
            },
            stall_count: [0; MAX_DOF],
            stall_pushed: [0; MAX_DOF],
            stall_from: [0.0; MAX_DOF],
            vmax,
            amax,
            adown: amax,
            move_amax: amax,
            move_adown: amax,
            servo,
            mode: Mode::Idle {
                hold: [0.0; MAX_DOF],
            },
            started: false,
            t_last: f64::NEG_INFINITY,
            m_time_last: f64::NEG_INFINITY,
            position: [0.0; MAX_DOF],
            velocity: [0.0; MAX_DOF],
            plan: Box::default(),
            plan_start: 0.0,
            pending: Box::default(),
            queue: Box::new(Queue {
                items: [QueuedMove {
                    id: 0,
                    target: [0.0; MAX_DOF],
                    velocity: [0.0; MAX_DOF],
                    planned_velocity: [0.0; MAX_DOF],
                    stop: false,
                }; QUEUE_CAPACITY],
                start: 0,
                len: 0,
            }),
            history: Box::new(History::new()),
            events: EventRing::new(),
            next_id: 0,
            saturation_runs: SaturationRuns::default(),
            reference: [zero_state; MAX_DOF],
            command: Torques::zeros(n).map_err(|_| ControlError::Length {
                what: "arm",
                expected: MAX_DOF,
                got: n,
            })?,
            switched: false,
            wants_brakes: false,
            signal_lost: false,
            last_good: false,
            sensor_check: Box::new(SensorCheck::new()),
            observer: c.observer.map(|o| Observer::new(n, c.dt, o)),
            inertia: core::array::from_fn(|i| {
                if home_inertia[i] > 0.0 {
                    home_inertia[i]
                } else {
                    1.0
                }
            }),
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
            coupled_mode: [[0.0; MAX_DOF]; 2],
            coupled_rate: 0.0,
            model: arm,
        })
    }
}
