//! Python bindings of `armctl::control` (the `Controller`) and `armctl::experiment` (`simulate`,
//! the `Log` it returns, `evaluate`, and the oracle's `oracle_time_scale` and
//! `critical_payload`).
//!
//! The core keeps its events in a fixed ring that the caller drains; the binding drains it after
//! every call that can produce events (`update`, `move_to`, `move_to_pose`, `clear_fault`,
//! `simulate`) into a Python-side list, so `Controller.events` holds every event since
//! construction.

use crate::arm::Arm;
use crate::convert::{self, Expect};
use crate::errors::{self, catch, guard, Domain};
use crate::plan::{parse_shape, parse_sync, PyTrajectory};
use crate::results;
use crate::sim::Plant;
use armctl::arm::Payload;
use armctl::control::{
    AccelerationDefaults, AlarmAction, ControlState, Controller, ControllerConfig, Estimate, Event,
    EventKind, FaultReason, Gains, IntegralMode, JerkLimits, JointGains, MotionPlan, Smoothing,
    SupervisorMode, VelocitySource,
};
use armctl::experiment::metrics::{evaluate as core_evaluate, Tolerance};
use armctl::experiment::{self, oracle, ExperimentError, Move, Run, RunOptions};
use armctl::log::LogHeader;
use armctl::signals::Measurement;
use armctl::sim::SensorSide;
use armctl::MAX_DOF;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString, PyTuple};

/// The controller's states, in the order of the codes `Log.state` holds.
pub const STATE_NAMES: [&str; 5] = ["idle", "moving", "hovering", "holding", "fault"];

fn state_code(s: ControlState) -> u8 {
    match s {
        ControlState::Idle => 0,
        ControlState::Moving => 1,
        ControlState::Hovering => 2,
        ControlState::Holding => 3,
        ControlState::Fault => 4,
    }
}

// ---------------------------------------------------------------------------------------------
// configuration

/// Every keyword `Controller(...)` takes besides `arm`, `dt` and the three limits.
const SETTINGS: [&str; 44] = [
    "scheme",
    "identify_payload",
    "predict",
    "observer",
    "model_feedforward",
    "payload_feedforward",
    "gain_schedule",
    "coupled_feedback",
    "coupled_rate_limit",
    "supervisor_mode",
    "gains",
    "integral",
    "strict_integral_when_holding",
    "smoothing",
    "velocity_source",
    "gravity_feedforward",
    "acceleration_feedforward",
    "bumpless_time_constant",
    "integral_deadband",
    "integral_closing_horizon",
    "supervisor",
    "alarm_action",
    "ease",
    "min_fraction",
    "max_replans",
    "replan_latency",
    "forbid_overspeed",
    "min_samples",
    "state_samples",
    "sync",
    "shape",
    "daring_fraction",
    "reject_illogical",
    "plan_forbid_overspeed",
    "alarm_error",
    "acceleration_margin",
    "acceleration_defaults",
    "saturation_ticks",
    "stale_after",
    "max_torque_rate",
    "max_jerk",
    "stall_ticks",
    "arrival_position",
    "arrival_velocity",
];

fn bad(py: Python<'_>, setting: &str, msg: impl Into<String>) -> PyErr {
    Domain::Control.setting(py, setting, None, msg)
}

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `e` with `.setting` set, if it is one of ours.
fn with_setting(py: Python<'_>, e: PyErr, setting: &str) -> PyErr {
    if e.is_instance_of::<errors::Error>(py) {
        let _ = e.value(py).setattr("setting", setting);
    }
    e
}

fn flag(py: Python<'_>, v: &Bound<'_, PyAny>, setting: &str) -> PyResult<bool> {
    v.extract::<bool>().map_err(|_| {
        bad(
            py,
            setting,
            format!("{setting} must be True or False, not {}", repr(v)),
        )
    })
}

fn real(py: Python<'_>, v: &Bound<'_, PyAny>, setting: &str) -> PyResult<f64> {
    if v.is_instance_of::<PyBool>() || v.is_instance_of::<PyString>() {
        return Err(bad(
            py,
            setting,
            format!("{setting} must be a number, not {}", repr(v)),
        ));
    }
    v.extract::<f64>().map_err(|_| {
        bad(
            py,
            setting,
            format!("{setting} must be a number, not {}", repr(v)),
        )
    })
}

fn count(py: Python<'_>, v: &Bound<'_, PyAny>, setting: &str) -> PyResult<u64> {
    if v.is_instance_of::<PyBool>() {
        return Err(bad(
            py,
            setting,
            format!("{setting} must be a non-negative integer, not {}", repr(v)),
        ));
    }
    v.extract::<u64>().map_err(|_| {
        bad(
            py,
            setting,
            format!("{setting} must be a non-negative integer, not {}", repr(v)),
        )
    })
}

fn word(py: Python<'_>, v: &Bound<'_, PyAny>, setting: &str, choices: &str) -> PyResult<String> {
    v.extract::<String>().map_err(|_| {
        bad(
            py,
            setting,
            format!("{setting} must be {choices}, not {}", repr(v)),
        )
    })
}

/// A `(name, value)` pair, as `("averaged", 0.05)` or `("velocity", 3)`.
fn tagged<'py>(v: &Bound<'py, PyAny>) -> Option<(String, Bound<'py, PyAny>)> {
    if !(v.is_instance_of::<PyTuple>() || v.is_instance_of::<PyList>()) || !matches!(v.len(), Ok(2))
    {
        return None;
    }
    let tag = v.get_item(0).ok()?.extract::<String>().ok()?;
    Some((tag, v.get_item(1).ok()?))
}

fn limit_vector(
    py: Python<'_>,
    v: Option<&Bound<'_, PyAny>>,
    setting: &str,
    n: usize,
) -> PyResult<Option<Vec<f64>>> {
    convert::optional_vector(v, setting, Expect::Arm(n), Domain::Control)
        .map(|o| o.map(|v| v.as_slice().to_vec()))
        .map_err(|e| with_setting(py, e, setting))
}

fn parse_config(
    py: Python<'_>,
    n: usize,
    dt: f64,
    max_velocity: Option<&Bound<'_, PyAny>>,
    max_acceleration: Option<&Bound<'_, PyAny>>,
    max_torque: Option<&Bound<'_, PyAny>>,
    config: Option<&Bound<'_, PyDict>>,
) -> PyResult<ControllerConfig> {
    let mut c = ControllerConfig::model_at(dt);
    c.max_velocity = limit_vector(py, max_velocity, "max_velocity", n)?;
    c.max_acceleration = limit_vector(py, max_acceleration, "max_acceleration", n)?;
    c.max_torque = limit_vector(py, max_torque, "max_torque", n)?;
    let Some(config) = config else { return Ok(c) };
    // the scheme first: every other setting changes the scheme's configuration
    if let Some(v) = config.get_item("scheme")? {
        let paper = match word(py, &v, "scheme", "\"model\" or \"paper\"")?.as_str() {
            "model" => false,
            "paper" => true,
            w => return Err(bad(py, "scheme", format!("scheme must be \"model\" (the default: model feed-forward, observer, feasibility supervisor) or \"paper\" (the paper's pure servo and supervisor), not {w:?}"))),
        };
        if paper {
            let base = ControllerConfig::paper();
            c = ControllerConfig {
                dt,
                max_velocity: c.max_velocity,
                max_acceleration: c.max_acceleration,
                max_torque: c.max_torque,
                ..base
            };
        }
    }
    for (k, v) in config.iter() {
        let key: String = k.extract()?;
        let s = key.as_str();
        let v = &v;
        match s {
            "scheme" => {}
            "observer" => {
                c.observer = if v.is_none() || v.extract::<bool>().is_ok_and(|b| !b) {
                    if c.servo.velocity == VelocitySource::Observer {
                        c.servo.velocity = VelocitySource::Tachometer;
                    }
                    None
                } else if v.extract::<bool>().is_ok() {
                    Some(c.observer.unwrap_or_default())
                } else if let Ok(d) = v.cast::<PyDict>() {
                    let mut o = c.observer.unwrap_or_default();
                    for (k2, v2) in d.iter() {
                        let key2: String = k2.extract()?;
                        let name = format!("observer.{key2}");
                        match key2.as_str() {
                            "bandwidth" => o.bandwidth = real(py, &v2, &name)?,
                            "velocity_bandwidth" => o.velocity_bandwidth = real(py, &v2, &name)?,
                            "tachometer_gain" => o.tachometer_gain = real(py, &v2, &name)?,
                            "compensation" => o.compensation = real(py, &v2, &name)?,
                            _ => return Err(bad(py, "observer", format!("observer has no setting {key2:?} (bandwidth rad/s, velocity_bandwidth rad/s, tachometer_gain 1/s, compensation 0..1)"))),
                        }
                    }
                    Some(o)
                } else {
                    return Err(bad(py, s, format!("observer must be True, False/None or a dict of bandwidth, velocity_bandwidth, tachometer_gain, compensation, not {}", repr(v))));
                };
            }
            "model_feedforward" => c.servo.feedforward.model = flag(py, v, s)?,
            "payload_feedforward" => c.servo.feedforward.payload = flag(py, v, s)?,
            "predict" => c.supervisor.predict = flag(py, v, s)?,
            "identify_payload" => {
                c.payload = if flag(py, v, s)? { Some(c.payload.unwrap_or(ControllerConfig::model().payload.unwrap_or_default())) } else { None };
            }
            "gain_schedule" => c.servo.gain_schedule = flag(py, v, s)?,
            "coupled_feedback" => c.servo.coupled_feedback = flag(py, v, s)?,
            "coupled_rate_limit" => c.servo.coupled_rate_limit = real(py, v, s)?,
            "supervisor_mode" => {
                c.supervisor.mode = match word(py, v, s, "\"feasibility\" or \"paper\"")?.as_str() {
                    "feasibility" => SupervisorMode::Feasibility,
                    "paper" => SupervisorMode::Paper,
                    w => return Err(bad(py, s, format!("supervisor_mode must be \"feasibility\" or \"paper\", not {w:?}"))),
                }
            }
            "gains" => {
                c.gains = if let Ok(w) = v.extract::<String>() {
                    match w.as_str() {
                        "tuned" => Gains::Tuned,
                        "paper" => Gains::Paper,
                        "torque" => Gains::TorqueScaled,
                        _ => return Err(bad(py, s, format!("gains must be \"tuned\", \"paper\", \"torque\" or one (kp, ki, kd) per joint, not {w:?}"))),
                    }
                } else {
                    let (m, rows) = convert::matrix(v, "gains", None, 3, Domain::Control).map_err(|e| with_setting(py, e, s))?;
                    if rows != n {
                        return Err(Domain::Control.setting(py, s, Some(rows.min(n)), format!("gains has {rows} rows (kp, ki, kd), the arm has {n} joints")));
                    }
                    Gains::Custom(m.chunks(3).map(|g| JointGains { proportional: g[0], integral: g[1], derivative: g[2] }).collect())
                }
            }
            "integral" => {
                c.servo.integral = match tagged(v) {
                    Some((t, h)) if t == "averaged" => IntegralMode::Averaged { horizon: real(py, &h, s)? },
                    _ if v.extract::<String>().is_ok_and(|w| w == "strict") => IntegralMode::Strict,
                    _ => return Err(bad(py, s, format!("integral must be \"strict\" or (\"averaged\", horizon_s), not {}", repr(v)))),
                }
            }
            "strict_integral_when_holding" => c.servo.strict_integral_when_holding = flag(py, v, s)?,
            "smoothing" => {
                let memory = |a: &Bound<'_, PyAny>| count(py, a, s).map(|a| a as usize);
                c.servo.smoothing = match tagged(v) {
                    Some((t, a)) if t == "velocity" => Smoothing::VelocityInput(memory(&a)?),
                    Some((t, a)) if t == "command" => Smoothing::CommandOutput(memory(&a)?),
                    _ if v.is_none() || v.extract::<String>().is_ok_and(|w| w == "off") => Smoothing::Off,
                    _ => {
                        return Err(bad(py, s, format!("smoothing must be None, (\"velocity\", a) or (\"command\", a) with a memory length a, not {}", repr(v))))
                    }
                }
            }
            "velocity_source" => {
                c.servo.velocity = match word(py, v, s, "\"tachometer\", \"encoder\" or \"observer\"")?.as_str() {
                    "tachometer" => VelocitySource::Tachometer,
                    "encoder" => VelocitySource::EncoderDifference,
                    "observer" => VelocitySource::Observer,
                    w => return Err(bad(py, s, format!("velocity_source must be \"tachometer\", \"encoder\" or \"observer\", not {w:?}"))),
                }
            }
            "gravity_feedforward" => c.servo.feedforward.gravity = flag(py, v, s)?,
            "acceleration_feedforward" => c.servo.feedforward.acceleration = flag(py, v, s)?,
            "bumpless_time_constant" => c.servo.bumpless_time_constant = real(py, v, s)?,
            "integral_deadband" => {
                let d = real(py, v, s)?;
                // the core does not check this one: refuse NaN, infinity and negatives here
                if !(d.is_finite() && d >= 0.0) {
                    return Err(bad(py, s, format!("integral_deadband = {d} is invalid: must be finite and non-negative (rad)")));
                }
                c.servo.integral_deadband = d;
            }
            "integral_closing_horizon" => c.servo.integral_closing_horizon = real(py, v, s)?,
            "supervisor" => c.supervisor.enabled = flag(py, v, s)?,
            "alarm_action" => {
                c.supervisor.action = match word(py, v, s, "\"replan\" or \"abort\"")?.as_str() {
                    "replan" => AlarmAction::Replan,
                    "abort" => AlarmAction::AbortAndHold,
                    w => return Err(bad(py, s, format!("alarm_action must be \"replan\" or \"abort\", not {w:?}"))),
                }
            }
            "ease" => c.supervisor.ease = real(py, v, s)?,
            "min_fraction" => c.supervisor.min_fraction = real(py, v, s)?,
            "max_replans" => {
                let m = count(py, v, s)?;
                c.supervisor.max_replans = u32::try_from(m).map_err(|_| bad(py, s, format!("max_replans = {m} is too large")))?;
            }
            "replan_latency" => c.supervisor.replan_latency = real(py, v, s)?,
            "forbid_overspeed" => c.supervisor.forbid_overspeed = flag(py, v, s)?,
            "min_samples" => c.supervisor.min_samples = count(py, v, s)? as usize,
            "state_samples" => c.supervisor.state_samples = count(py, v, s)? as usize,
            "sync" => c.plan.synchronization = parse_sync(py, &word(py, v, s, "\"paper\" or \"exact\"")?, Domain::Control)?,
            "shape" => c.plan.shape = parse_shape(py, &word(py, v, s, "\"spread\" or \"trapezoid\"")?, Domain::Control)?,
            "daring_fraction" => c.plan.daring_fraction = real(py, v, s)?,
            "reject_illogical" => c.plan.reject_illogical = flag(py, v, s)?,
            "plan_forbid_overspeed" => c.plan.forbid_overspeed = flag(py, v, s)?,
            "alarm_error" => c.alarm_error = limit_vector(py, Some(v), s, n)?,
            "acceleration_margin" => c.acceleration_margin = real(py, v, s)?,
            "acceleration_defaults" => {
                c.acceleration_defaults = match word(py, v, s, "\"start_pose\" or \"per_move\"")?.as_str() {
                    "start_pose" => AccelerationDefaults::StartPose,
                    "per_move" => AccelerationDefaults::PerMove,
                    w => return Err(bad(py, s, format!("acceleration_defaults must be \"start_pose\" or \"per_move\", not {w:?}"))),
                }
            }
            "saturation_ticks" => c.saturation_ticks = count(py, v, s)? as usize,
            "stale_after" => c.stale_after = real(py, v, s)?,
            "max_torque_rate" => c.max_torque_rate = limit_vector(py, Some(v), s, n)?,
            "max_jerk" => {
                c.jerk = if v.is_none() {
                    JerkLimits::FromTorqueRate
                } else if let Ok(w) = v.extract::<String>() {
                    match w.as_str() {
                        "second_order" => JerkLimits::SecondOrder,
                        w => return Err(bad(py, s, format!("max_jerk must be None, one limit per joint (rad/s³) or \"second_order\", not {w:?}"))),
                    }
                } else {
                    limit_vector(py, Some(v), s, n)?.map_or(JerkLimits::FromTorqueRate, JerkLimits::Given)
                }
            }
            "stall_ticks" => c.stall_ticks = count(py, v, s)? as usize,
            "arrival_position" => c.arrival_position = real(py, v, s)?,
            "arrival_velocity" => c.arrival_velocity = real(py, v, s)?,
            other => {
                debug_assert!(!SETTINGS.contains(&other));
                return Err(PyTypeError::new_err(format!(
                    "Controller() got an unexpected keyword argument '{other}' (the settings are: {})",
                    SETTINGS.join(", ")
                )));
            }
        }
    }
    Ok(c)
}

// ---------------------------------------------------------------------------------------------
// events

fn set_opt(d: &Bound<'_, PyDict>, key: &str, v: Option<usize>) -> PyResult<()> {
    if let Some(j) = v {
        d.set_item(key, j)?;
    }
    Ok(())
}

fn fault_fields(d: &Bound<'_, PyDict>, r: &FaultReason) -> PyResult<()> {
    d.set_item("reason", r.to_string())?;
    set_opt(d, "joint", errors::fault_joint(r))?;
    match r {
        FaultReason::NonFiniteMeasurement {
            quantity, value, ..
        } => {
            d.set_item("quantity", *quantity)?;
            d.set_item("value", *value)?;
        }
        FaultReason::ImplausibleMeasurement {
            quantity,
            value,
            bound,
            ..
        } => {
            d.set_item("quantity", *quantity)?;
            d.set_item("value", *value)?;
            d.set_item("bound", *bound)?;
        }
        FaultReason::NonFiniteCommand { .. } => {}
        FaultReason::PositionJump { jump, expected, .. } => {
            d.set_item("jump", *jump)?;
            d.set_item("expected", *expected)?;
        }
        FaultReason::TachometerDisagrees {
            window,
            tachometer,
            encoder,
            ..
        } => {
            d.set_item("window", *window)?;
            d.set_item("tachometer", *tachometer)?;
            d.set_item("encoder", *encoder)?;
        }
        FaultReason::MissedTicks { gap, bound } => {
            d.set_item("gap", *gap)?;
            d.set_item("bound", *bound)?;
        }
        FaultReason::Stalled {
            ticks,
            pushed,
            moved,
            command,
            ..
        } => {
            d.set_item("ticks", *ticks)?;
            d.set_item("pushed", *pushed)?;
            d.set_item("moved", *moved)?;
            d.set_item("command", *command)?;
        }
        FaultReason::NominalDynamics { .. } => {}
        FaultReason::StaleMeasurement { age, limit } => {
            d.set_item("age", *age)?;
            d.set_item("limit", *limit)?;
        }
        FaultReason::TimeNotAdvancing { time, last } => {
            d.set_item("time", *time)?;
            d.set_item("last", *last)?;
        }
        FaultReason::MovePlanFailed { move_id, error } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("plan_error_kind", error.kind().as_str())?;
        }
        FaultReason::ReplanFailed { move_id, error } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("plan_error_kind", error.kind().as_str())?;
        }
        FaultReason::TooManyReplans { alarms, max, .. } => {
            d.set_item("alarms", *alarms)?;
            d.set_item("max", *max)?;
        }
        FaultReason::AtFloor { floor, .. } => {
            d.set_item("floor", *floor)?;
        }
        FaultReason::NoTorqueMargin { margin, .. } => {
            d.set_item("margin", *margin)?;
        }
    }
    d.set_item("cause", r.name())
}

/// One event as a dict: `t` (s), `kind`, `joint` where the event has one, and the kind's own
/// fields (see `Controller.events`).
fn event_dict<'py>(py: Python<'py>, e: &Event, n: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", e.time)?;
    d.set_item("kind", e.kind.name())?;
    let arr = |v: &[f64; MAX_DOF]| PyArray1::from_slice(py, &v[..n]);
    match &e.kind {
        EventKind::Accepted {
            move_id,
            time_to_go,
        } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("time_to_go", *time_to_go)?;
        }
        EventKind::Started {
            move_id,
            time_to_go,
            min_durations,
        } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("time_to_go", *time_to_go)?;
            d.set_item("min_durations", arr(min_durations))?;
        }
        EventKind::Alarm {
            move_id,
            joint,
            integrated_error,
            limit,
            early,
            drive_saturated,
            estimate,
            estimate_used,
            eased,
        } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("joint", *joint)?;
            d.set_item("integrated_error", *integrated_error)?;
            d.set_item("limit", *limit)?;
            d.set_item("early", *early)?;
            d.set_item("drive_saturated", *drive_saturated)?;
            let (what, value) = match estimate {
                Estimate::Slope(a) => ("slope", *a),
                Estimate::Speed(v) => ("speed", *v),
                Estimate::TimeScale(k) => ("time_scale", *k),
            };
            d.set_item("estimate_kind", what)?;
            d.set_item("estimate", value)?;
            d.set_item("estimate_used", *estimate_used)?;
            d.set_item("eased", *eased)?;
        }
        EventKind::Hover { duration } => d.set_item("duration", *duration)?,
        EventKind::Replan {
            move_id,
            old_time_to_go,
            new_time_to_go,
            max_velocity,
            max_acceleration,
            relaxed,
            final_velocity,
        } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("old_time_to_go", *old_time_to_go)?;
            d.set_item("new_time_to_go", *new_time_to_go)?;
            d.set_item("max_velocity", arr(max_velocity))?;
            d.set_item("max_acceleration", arr(max_acceleration))?;
            d.set_item("relaxed", PyArray1::from_slice(py, &relaxed[..n]))?;
            d.set_item("final_velocity", arr(final_velocity))?;
        }
        EventKind::Arrival {
            move_id,
            joint,
            position_error,
            velocity,
        } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("joint", *joint)?;
            d.set_item("position_error", *position_error)?;
            d.set_item("velocity", *velocity)?;
        }
        EventKind::Stopping { move_id } => d.set_item("move_id", *move_id)?,
        EventKind::Aborted {
            move_id,
            joint,
            path_error,
        } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("joint", *joint)?;
            d.set_item("path_error", *path_error)?;
        }
        EventKind::Fault { reason } => fault_fields(&d, reason)?,
        EventKind::Cleared => {}
        EventKind::PayloadEstimate {
            move_id,
            mass,
            com,
            mass_std,
        } => {
            d.set_item("move_id", *move_id)?;
            d.set_item("mass", *mass)?;
            d.set_item("com", PyArray1::from_slice(py, com))?;
            d.set_item("mass_std", *mass_std)?;
        }
    }
    Ok(d)
}

/// One event as an `armctl.Event` (holding the dict `event_dict` makes, for `to_dict`).
fn event_object<'py>(py: Python<'py>, e: &Event, n: usize) -> PyResult<Bound<'py, PyAny>> {
    results::record(py, "Event", event_dict(py, e, n)?)
}

fn event_list<'py>(py: Python<'py>, events: &[Event], n: usize) -> PyResult<Bound<'py, PyList>> {
    let l = PyList::empty(py);
    for e in events {
        l.append(event_object(py, e, n)?)?;
    }
    Ok(l)
}

// ---------------------------------------------------------------------------------------------
// the controller

/// What the controller's payload identification makes of the load at the flange
/// (`Controller.payload_estimate`): `mass` (kg), `com` (the centre of mass, (3,) m, in the
/// flange frame), `inertia` (about the centre of mass, (6,) kg·m² as `(Ixx, Iyy, Izz, Ixy, Iyz,
/// Ixz)`, or None where only mass and centre are identified), `mass_std` (kg) and `com_std`
/// ((3,) m), standard deviations from the estimator's covariance, and `updates` (ticks of data
/// taken).
#[pyclass(module = "armctl", name = "PayloadEstimate", frozen)]
pub struct PyPayloadEstimate {
    inner: armctl::control::PayloadEstimate,
}

#[pymethods]
impl PyPayloadEstimate {
    /// Mass, kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass
    }
    /// Centre of mass in the flange frame, (3,) m.
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.com)
    }
    /// Inertia about the centre of mass, (6,) kg·m² (Ixx, Iyy, Izz, Ixy, Iyz, Ixz), or None.
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.inertia.map(|i| PyArray1::from_slice(py, &i))
    }
    /// Standard deviation of the mass, kg.
    #[getter]
    fn mass_std(&self) -> f64 {
        self.inner.mass_std
    }
    /// Standard deviations of the centre of mass, (3,) m.
    #[getter]
    fn com_std<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.com_std)
    }
    /// Ticks of data the estimate was made from (a count, dimensionless; at 1 kHz each is
    /// 1e-3 s of motion).
    #[getter]
    fn updates(&self) -> usize {
        self.inner.updates
    }
    fn __repr__(&self) -> String {
        let c = self.inner.com;
        format!(
            "PayloadEstimate(mass={:.4} kg ± {:.4}, com=[{:.4}, {:.4}, {:.4}] m, updates={})",
            self.inner.mass, self.inner.mass_std, c[0], c[1], c[2], self.inner.updates
        )
    }
}

/// The paper's controller for one arm: the servo, the tracking supervisor and the motion
/// queue (the core's `armctl::control::Controller`). SI units: rad (m), rad/s, rad/s², N·m (N),
/// s.
///
/// `Controller(arm, dt=0.001, max_velocity=None, max_acceleration=None, max_torque=None,
/// **config)`: `arm` is the controller's *nominal* model (its links and drives; a payload only
/// if it was told of one). `dt` is the control period (s). The limits are per joint (rad/s,
/// rad/s², N·m); None takes them from the arm: half each drive's no-load speed, the torque
/// margin over gravity at the first measured pose (times `acceleration_margin`), each drive's
/// stall torque.
///
/// `**config`, every field of the core's `ControllerConfig`, with plain values:
///
/// * `scheme` = "model" (default: the nominal model's inverse dynamics at the planned state as
///   feed-forward, torque-scaled gains scheduled with the pose, the observer, online payload
///   identification, the supervisor deciding on feasibility) | "paper" (the paper's pure
///   servo and supervisor); every other setting changes the scheme's configuration;
/// * model scheme: `observer` = True | False/None | dict(bandwidth=20.0 rad/s,
///   velocity_bandwidth=200.0 rad/s, tachometer_gain=15.0 1/s, compensation=0.0);
///   `model_feedforward` = True; `payload_feedforward` = False (the identified payload added to
///   the feed-forward, N·m, once its estimate is ready; needs `identify_payload`; it hurts
///   where the drives have dynamics the model lacks, see BENCHMARKS.md); `gain_schedule` = True; `coupled_feedback` = False (the PID terms, over each
///   joint's inertia, mapped to torques by the whole nominal mass matrix); `coupled_rate_limit`
///   = 0.0 (no limit) | the fastest rate the derivative loop's coupled modes may have, a
///   fraction of the control rate (2.5: the nominal model's `M⁻¹·K_d` held to 2.5/dt, the
///   gains of a faster mode's joints lowered; the Panda's chatter between its first and third
///   joints); `supervisor_mode` = "feasibility" |
///   "paper"; `predict` = False; `identify_payload` = True (the estimate in
///   `payload_estimate` and as `payload_estimate` events);
/// * servo: `gains` = "torque" (the model scheme's) | "tuned" (the paper scheme's) | "paper" |
///   one `(kp N·m/rad, ki N·m/(rad·s), kd N·m·s/rad)` per joint; `integral` = "strict" (default) | ("averaged", horizon_s);
///   `strict_integral_when_holding` = True; `smoothing` = None | ("velocity", a) | ("command",
///   a) (the paper's running averager, memory length a ≤ 32); `velocity_source` =
///   "observer" (the model scheme's) | "tachometer" | "encoder"; `gravity_feedforward` = False; `acceleration_feedforward` =
///   False; `bumpless_time_constant` = 0.02 (s); `integral_deadband` = 5e-4 (rad, while
///   holding); `integral_closing_horizon` = 0.3 (s; the paper scheme's 0: while holding, an
///   error the joint would close within this time at its speed is not integrated);
/// * supervisor: `supervisor` = True (on); `alarm_action` = "replan" | "abort"; `ease` = 0.2;
///   `min_fraction` = 0.02; `max_replans` = 8; `replan_latency` = 0.0 (s, the hover);
///   `forbid_overspeed` = False (for the replans); `min_samples` = 8; `state_samples` = 8;
///   `alarm_error` = None (0.01 rad per joint) | one limit per joint (rad);
///   `saturation_ticks` = 12; `stall_ticks` = 100 (ticks at the torque limit without moving
///   0.5 mrad before a `stalled` fault; 0: off); `arrival_position` = 0.001 (rad) and
///   `arrival_velocity` = 0.01 (rad/s): a joint's `arrival` event comes when it is that close
///   to its target and that slow (the velocity the servo reads), the tolerance `evaluate`
///   judges by;
/// * planner: `sync` = "paper" | "exact"; `shape` = "spread" | "trapezoid"; `daring_fraction`
///   = 0.8; `reject_illogical` = True; `plan_forbid_overspeed` = False (for every move's first
///   plan);
/// * `acceleration_margin` = 0.8 (fraction of the torque margin the default accelerations
///   use); `acceleration_defaults` = "start_pose" (one limit per joint, both ways, from the
///   first measured pose) | "per_move" (per move and direction, what the margin allows at the
///   move's start, middle and target poses: gravity helps one way and hinders the other);
///   `stale_after` = 0.005 (s, oldest usable measurement); `max_torque_rate` = None (no
///   limit) | one limit per joint (N·m/s: no command differs from the last by more than
///   `max_torque_rate·dt`); `max_jerk` = None (third order where `max_torque_rate` is given,
///   each joint's jerk limit half its rate over its effective inertia at the first measured
///   pose; second order otherwise) | one limit per joint (rad/s³: every move and replan
///   planned third order, jerk-limited, the acceleration continuous) | "second_order" (the
///   paper's plans whatever the torque-rate limit). Third-order plans are `JerkTrajectory`s.
///
/// An unknown keyword raises `TypeError` naming it; a bad value raises `ControlError` (a
/// `PlanError` for none) with `.setting` naming the keyword and `.joint` where it is one joint's.
#[pyclass(module = "armctl", name = "Controller")]
pub struct PyController {
    inner: Controller,
    /// Every event since construction, as the `armctl.Event`s `events` and `events_since` hand
    /// out (each converted once, when drained; the getters copy slices of this list).
    events: Py<PyList>,
    /// The core's ring is drained into this buffer (kept, so draining allocates only when it
    /// grows).
    pending: Vec<Event>,
}

impl PyController {
    /// Move the core's events into the Python-side list.
    fn drain(&mut self, py: Python<'_>) -> PyResult<()> {
        self.inner.take_events(&mut self.pending);
        self.append(py, &[])
    }
    /// Append the pending events, then `more`, to the Python-side list.
    fn append(&mut self, py: Python<'_>, more: &[Event]) -> PyResult<()> {
        let n = self.n();
        let list = self.events.bind(py);
        for e in self.pending.drain(..).chain(more.iter().copied()) {
            list.append(event_object(py, &e, n)?)?;
        }
        Ok(())
    }
    fn n(&self) -> usize {
        self.inner.dof()
    }
    /// A plan of this controller as Python sees it: a `Trajectory` (second order) or a
    /// `JerkTrajectory` (third).
    fn motion(&self, py: Python<'_>, plan: MotionPlan) -> PyResult<Py<PyAny>> {
        Ok(match plan {
            MotionPlan::Second(t) => Bound::new(py, PyTrajectory::new(t))?.into_any().unbind(),
            MotionPlan::Third(t) => Bound::new(
                py,
                crate::plan_jerk::PyJerkTrajectory::new(
                    t,
                    self.inner.plan_options().synchronization,
                ),
            )?
            .into_any()
            .unbind(),
        })
    }
}

fn joint_array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

type Triple<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (arm, dt=0.001, max_velocity=None, max_acceleration=None, max_torque=None, **config))]
    fn new(
        py: Python<'_>,
        arm: PyRef<'_, Arm>,
        dt: f64,
        max_velocity: Option<&Bound<'_, PyAny>>,
        max_acceleration: Option<&Bound<'_, PyAny>>,
        max_torque: Option<&Bound<'_, PyAny>>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let n = arm.model.dof();
        let cfg = parse_config(
            py,
            n,
            dt,
            max_velocity,
            max_acceleration,
            max_torque,
            config,
        )?;
        let model = arm.model.clone();
        let inner = guard(|| Controller::new(model, cfg).map_err(|e| errors::control(py, e)))?;
        let mut c = Self {
            inner,
            events: PyList::empty(py).unbind(),
            pending: Vec::new(),
        };
        c.drain(py)?;
        Ok(c)
    }

    /// Queue a move to `position` (rad, one per joint) arriving with `velocity` (rad/s; None:
    /// at rest), chained after the moves already queued (one smooth motion through their final
    /// velocities). The planner checks it at once, from the state the queue will end in, and
    /// an `armctl.Move` is returned: its `id` (the `move_id` of its events), the plan it made as
    /// `trajectory` (a `Trajectory`, or a `JerkTrajectory` where the controller plans third
    /// order), its `duration` (s) and `target` (rad). The move itself starts at the next
    /// `update` once the moves before it are done. A refusal raises at once and queues
    /// nothing: `PlanError` (target outside the joint ranges, unreachable final velocity, …)
    /// or `ControlError` (NaN or wrong length naming the joint, no `update` yet, in fault,
    /// queue full).
    #[pyo3(signature = (position, velocity=None))]
    fn move_to<'py>(
        &mut self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let p = convert::vector(position, "position", Expect::Arm(n), Domain::Control)?;
        let v = convert::optional_vector(velocity, "velocity", Expect::Arm(n), Domain::Control)?;
        let r = guard(|| {
            self.inner
                .move_to(&p, v.as_ref().map(|v| v.as_slice()))
                .map_err(|e| errors::control(py, e))
        });
        self.drain(py)?;
        let r = r?;
        let trajectory = self.motion(py, r.trajectory)?;
        results::new_move(
            py,
            r.id,
            trajectory,
            joint_array(py, p.as_slice()).into_any(),
        )
    }

    /// Queue a move of the flange to `pose` (base frame: a 4×4 homogeneous matrix, translation
    /// in m, or `(position (3,) m, quaternion (w, x, y, z))`), arriving at rest, through inverse
    /// kinematics: the closed form where the arm has a spherical wrist (the solution nearest the
    /// configuration the queue ends in), else damped least squares from there. Returns the
    /// `armctl.Move` (as `move_to`; its `target` the solution, rad); raises `KinematicsError`
    /// for a bad pose, `IkError` when there is no solution, and as `move_to` otherwise. With
    /// `frame` (a name of `Arm.frames` carried by the last joint, e.g. a URDF's `tool0`) that
    /// frame is brought to `pose`; another frame raises `ControlError` with `.setting ==
    /// "frame"`.
    #[pyo3(signature = (pose, frame=None))]
    fn move_to_pose<'py>(
        &mut self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let pose = convert::pose(pose, "pose", Domain::Kinematics)?;
        let r = guard(|| {
            match frame {
                None => self.inner.move_to_pose(&pose),
                Some(f) => self.inner.move_to_frame_pose(&pose, f),
            }
            .map_err(|e| errors::control(py, e))
        });
        self.drain(py)?;
        let r = r?;
        let trajectory = self.motion(py, r.trajectory)?;
        let target = trajectory.bind(py).getattr("final_position")?;
        results::new_move(py, r.id, trajectory, target)
    }

    /// One control tick at controller time `t` (s) with the measured joint `position` (rad) and
    /// `velocity` (rad/s), one per joint, taken at `measurement_time` (s; default `t`): the
    /// torque command (N·m), a float array, for the next period. May be called before any
    /// `move_to`: the controller then holds where the arm is.
    ///
    /// A wrong length, or a `t` that is not finite or does not advance, raises `ControlError`
    /// and changes nothing. A NaN or infinite measurement (or a stale or out-of-order one) is
    /// not an error: it puts the controller in "fault" (with a "fault" event naming the joint),
    /// and the commands stay finite: holding where the arm was last measured while readings are
    /// good, fading the last command to zero while they are not.
    #[pyo3(signature = (t, position, velocity, measurement_time=None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        position: &Bound<'py, PyAny>,
        velocity: &Bound<'py, PyAny>,
        measurement_time: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n();
        if !t.is_finite() {
            return Err(Domain::Control.err(
                py,
                None,
                format!("update time t = {t} s is not a finite number"),
            ));
        }
        let p = convert::vector(position, "position", Expect::Arm(n), Domain::Control)?;
        let v = convert::vector(velocity, "velocity", Expect::Arm(n), Domain::Control)?;
        let m = Measurement::new(measurement_time.unwrap_or(t), &p, &v)
            .map_err(|e| Domain::Control.err(py, None, e.to_string()))?;
        let r = guard(|| self.inner.update(t, &m).map_err(|e| errors::control(py, e)));
        self.drain(py)?;
        Ok(joint_array(py, &r?))
    }

    /// Leave a fault: forget the queue and hold where the arm was last measured (a "cleared"
    /// event). Does nothing outside a fault.
    fn clear_fault(&mut self, py: Python<'_>) -> PyResult<()> {
        guard(|| {
            self.inner.clear_fault();
            Ok(())
        })?;
        self.drain(py)
    }

    /// The state after the last call, an `armctl.ControlState` (a `str` enum: it equals its
    /// name, `c.state == "holding"`): IDLE "idle" (no move yet: holding where the arm is),
    /// MOVING "moving", HOVERING "hovering" (holding each joint at its last measured velocity,
    /// rad/s, while a new plan is made), HOLDING "holding" (the last target, rad), or FAULT
    /// "fault". Its `code` is the value `Log.state` records.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        results::control_state(py, self.inner.state().as_str())
    }

    /// The events after the first `k` (a count, dimensionless), oldest first: `events[k:]`,
    /// without copying the events before (each event is converted once, when drained). Poll
    /// with `new = c.events_since(seen); seen += len(new)`. A `k` beyond the count gives an
    /// empty list; a negative `k` raises `ControlError`.
    fn events_since<'py>(&self, py: Python<'py>, k: i64) -> PyResult<Bound<'py, PyList>> {
        if k < 0 {
            return Err(Domain::Control.setting(
                py,
                "k",
                None,
                format!("events_since(k): k = {k} is negative (a count of events)"),
            ));
        }
        let l = self.events.bind(py);
        let n = l.len();
        let k = usize::try_from(k).unwrap_or(usize::MAX).min(n);
        Ok(l.get_slice(k, n))
    }

    /// The PID gains the servo applied to `joint` (from 0) at the last tick, an
    /// `armctl.JointGains`: `kp` (N·m/rad), `ki` (N·m/(rad·s)), `kd` (N·m·s/rad): the configured
    /// gains with their schedule (the pose's inertia, the coupled-rate limit). None where
    /// `joint` is not below `dof`; a negative `joint` raises `ControlError`.
    fn gains_in_force<'py>(
        &self,
        py: Python<'py>,
        joint: i64,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        if joint < 0 {
            return Err(Domain::Control.setting(
                py,
                "joint",
                None,
                format!("gains_in_force(joint): joint = {joint} is negative (joints count from 0)"),
            ));
        }
        match usize::try_from(joint)
            .ok()
            .and_then(|j| self.inner.gains_in_force(j))
        {
            Some(g) => results::joint_gains(py, &g).map(Some),
            None => Ok(None),
        }
    }

    /// Every event since construction, oldest first: a new list of `armctl.Event`s, each with
    /// `t` (controller time, s), `kind`, `joint` and `move_id` where the event is about one
    /// joint or move (None elsewhere), and the kind's own fields as attributes (`to_dict()`
    /// gives the earlier dict):
    ///
    /// * "accepted" (a `move_to` queued): `move_id`, `time_to_go` (s);
    /// * "started" (a move became the one followed): `move_id`, `time_to_go` (s),
    ///   `min_durations` (s, array);
    /// * "alarm": `move_id`, `joint`, `integrated_error` (rad), `limit` (rad), `early`,
    ///   `drive_saturated`, `estimate_kind` ("slope" rad/s² or "speed" rad/s), `estimate`,
    ///   `eased` (the new limit, same unit);
    /// * "hover": `duration` (s);
    /// * "replan": `move_id`, `old_time_to_go`, `new_time_to_go` (s), `max_velocity` (rad/s),
    ///   `max_acceleration` (rad/s²), `relaxed` (bool), `final_velocity` (rad/s) (arrays);
    /// * "arrival" (one per joint): `move_id`, `joint`, `position_error` (target − measured,
    ///   rad), `velocity` (rad/s); when the joint is within `arrival_position` of its target
    ///   and slower than `arrival_velocity` after a move the arm then holds (none for a joint
    ///   that has not arrived when the next move starts or a fault comes), at the plan's end
    ///   for a move followed at once by another;
    /// * "stopping": `move_id`; "aborted": `move_id`, `joint`, `path_error` (rad);
    /// * "fault": `message` (text; `to_dict()`'s `"reason"`, and the deprecated `reason`),
    ///   `cause` (one of `armctl.FAULT_CAUSES`: "too_many_replans", "stale_measurement", …; the
    ///   run log's fault `cause` is the same name), `joint` where there is one, and the cause's
    ///   values;
    /// * "cleared".
    ///
    /// The binding drains the core's fixed ring after every call that can produce events
    /// (`update`, `move_to`, `move_to_pose`, `clear_fault`, `simulate`), so none is lost; the
    /// list grows with the events (a few per move). Each access returns a new list (a shallow
    /// copy: the events are made once, when drained, and shared between copies); to poll, use
    /// `events_since`.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = self.events.bind(py);
        Ok(l.get_slice(0, l.len()))
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.n()
    }

    /// Control period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// Velocity limits each move starts with, rad/s (a float array).
    #[getter]
    fn max_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.max_velocity())
    }

    /// Acceleration limits each move starts with, rad/s² (a float array; zeros until the first
    /// `update` when they come from the arm model).
    #[getter]
    fn max_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.max_acceleration())
    }

    /// Torque limits, N·m (a float array).
    #[getter]
    fn max_torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.max_torque())
    }

    /// The limits in force for the move now followed (eased by alarms): `(velocity rad/s,
    /// acceleration rad/s²)` float arrays.
    #[getter]
    fn limits_in_force<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (v, a) = self.inner.limits_in_force();
        (joint_array(py, v), joint_array(py, a))
    }

    /// The acceleration limits in force towards + and towards − (rad/s², both positive float
    /// arrays; the same with `acceleration_defaults="start_pose"` or limits given): the first is
    /// `limits_in_force`'s.
    #[getter]
    fn acceleration_limits_in_force<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (up, down) = self.inner.acceleration_limits_in_force();
        (joint_array(py, up), joint_array(py, down))
    }

    /// The alarm limits on the integrated error, rad (a float array).
    #[getter]
    fn alarm_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.alarm_error())
    }

    /// The reference of the last tick: `(position rad, velocity rad/s, acceleration rad/s²)`
    /// float arrays (zeros before the first `update`).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> Triple<'py> {
        let r = self.inner.reference();
        let p: Vec<f64> = r.iter().map(|s| s.position).collect();
        let v: Vec<f64> = r.iter().map(|s| s.velocity).collect();
        let a: Vec<f64> = r.iter().map(|s| s.acceleration).collect();
        (
            joint_array(py, &p),
            joint_array(py, &v),
            joint_array(py, &a),
        )
    }

    /// Each joint's integrated velocity error (planned minus measured position) at the last
    /// tick, rad (a float array).
    #[getter]
    fn integrated_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, &self.inner.integrated_error()[..self.n()])
    }

    /// Each joint's double integral of the velocity error at the last tick (strict or
    /// averaged), rad·s (a float array).
    #[getter]
    fn double_integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, &self.inner.double_integral()[..self.n()])
    }

    /// Whether each joint's last command was clamped at what its drive can deliver: +1 at the
    /// upper limit, −1 at the lower, 0 inside (a float array).
    #[getter]
    fn saturation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, &self.inner.saturation()[..self.n()])
    }

    /// The last torque command, N·m (a float array).
    #[getter]
    fn last_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.last_command())
    }

    /// Whether the last tick replaced the reference (a new move, replan, hover entry or exit,
    /// arrival, fault).
    #[getter]
    fn switched(&self) -> bool {
        self.inner.switched()
    }

    /// Whether the controller asks for the brakes: it has lost its measurements and is fading
    /// its commands to zero.
    #[getter]
    fn wants_brakes(&self) -> bool {
        self.inner.wants_brakes()
    }

    /// Moves waiting behind the one followed.
    #[getter]
    fn queued(&self) -> usize {
        self.inner.queued()
    }

    /// The payload identification's estimate, an `armctl.PayloadEstimate` (`mass` kg, `com`
    /// (3,) m in the flange frame, `inertia` (6,) kg·m² or None, `mass_std` kg, `com_std` (3,)
    /// m, `updates`), or None: no identification (`identify_payload=False`, or the paper's
    /// scheme), or the data do not yet tell the mass (nothing is identified before the first
    /// move; it needs motion).
    #[getter]
    fn payload_estimate(&self) -> Option<PyPayloadEstimate> {
        self.inner
            .payload_estimate()
            .map(|e| PyPayloadEstimate { inner: e })
    }

    /// The plan now followed (a hold is a stationary plan), as a `Trajectory` (its time 0 is
    /// when it started).
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.motion(py, *self.inner.trajectory())
    }

    /// Whether the controller plans third order (jerk-limited, rad/s³ bounded): `max_jerk`
    /// given, or a `max_torque_rate` in N·m/s (the jerk limits then derived from it).
    #[getter]
    fn third_order(&self) -> bool {
        self.inner.third_order()
    }

    /// The jerk limits moves are planned with, rad/s³ (one per joint; zeros when the plans are
    /// second order, and before the first `update` where they come from the torque-rate limit).
    #[getter]
    fn max_jerk<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.max_jerk())
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Controller(dof={}, dt={}, state={:?}, events={})",
            self.n(),
            self.inner.dt(),
            self.inner.state().as_str(),
            self.events.bind(py).len()
        )
    }
}

// ---------------------------------------------------------------------------------------------
// the experiment loop

/// What `simulate` recorded, one row per tick. Every field is a numpy array: `time` and
/// `measurement_time` (s), `state` (uint8 codes into `state_names`) and `switched` (bool) have
/// shape `(ticks,)`; the rest `(ticks, dof)`:
///
/// * `measured_position` (rad), `measured_velocity` (rad/s): what the controller read;
/// * `planned_position` (rad), `planned_velocity` (rad/s), `planned_acceleration` (rad/s²):
///   the controller's reference;
/// * `integrated_error` (rad), `command` (N·m), `saturation` (+1, −1, 0);
/// * the plant's true state at the command: `link_position` (rad), `link_velocity` (rad/s),
///   `motor_position` (rad), `motor_velocity` (rad/s) (the rotors, in joint units: what
///   motor-side sensors see, unquantised), `drive_torque` (N·m).
///
/// `events` is the run's events (`armctl.Event`s, as `Controller.events`); `sensor_side` is the plant's
/// ("motor" or "link"). `write_csv` and `write_mcap` write it as `armctl run` writes its log.
#[pyclass(module = "armctl", name = "Log", frozen)]
pub struct Log {
    pub(crate) run: Run,
    side: SensorSide,
    /// What the log files say about the run: the arm, its joints, the period, other facts.
    pub(crate) header: LogHeader,
    /// The tick (index into `run.ticks`) each event of `run.events` was raised in.
    pub(crate) event_ticks: Vec<u64>,
    /// Plant time at which each command was computed, s: `(ticks,)`.
    #[pyo3(get)]
    time: Py<PyArray1<f64>>,
    /// Time of the reading the controller used, s: `(ticks,)`.
    #[pyo3(get)]
    measurement_time: Py<PyArray1<f64>>,
    /// Measured joint positions the controller read, rad: `(ticks, dof)`.
    #[pyo3(get)]
    measured_position: Py<PyArray2<f64>>,
    /// Measured joint velocities the controller read, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    measured_velocity: Py<PyArray2<f64>>,
    /// The controller's reference position, rad: `(ticks, dof)`.
    #[pyo3(get)]
    planned_position: Py<PyArray2<f64>>,
    /// The controller's reference velocity, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    planned_velocity: Py<PyArray2<f64>>,
    /// The controller's reference acceleration, rad/s²: `(ticks, dof)`.
    #[pyo3(get)]
    planned_acceleration: Py<PyArray2<f64>>,
    /// Integrated velocity error (planned minus measured position), rad: `(ticks, dof)`.
    #[pyo3(get)]
    integrated_error: Py<PyArray2<f64>>,
    /// Torque commands, N·m: `(ticks, dof)`.
    #[pyo3(get)]
    command: Py<PyArray2<f64>>,
    /// Whether each command was clamped at what the drive can deliver (+1 upper, −1 lower, 0 inside; the limit in N·m): `(ticks, dof)`.
    #[pyo3(get)]
    saturation: Py<PyArray2<f64>>,
    /// The controller's state after each tick as codes (dimensionless, uint8: `(ticks,)`): the
    /// `code`s of `armctl.ControlState` (0 IDLE, 1 MOVING, 2 HOVERING, 3 HOLDING, 4 FAULT), the
    /// indices into `state_names`; `ControlState.from_code(c)` is a code's member.
    #[pyo3(get)]
    state: Py<PyArray1<u8>>,
    /// Whether each tick replaced the reference (bool): `(ticks,)`.
    #[pyo3(get)]
    switched: Py<PyArray1<bool>>,
    /// True link positions at the command, rad: `(ticks, dof)`.
    #[pyo3(get)]
    link_position: Py<PyArray2<f64>>,
    /// True link velocities at the command, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    link_velocity: Py<PyArray2<f64>>,
    /// True rotor positions in joint units (what motor-side sensors see, unquantised), rad: `(ticks, dof)`.
    #[pyo3(get)]
    motor_position: Py<PyArray2<f64>>,
    /// True rotor velocities in joint units, rad/s: `(ticks, dof)`.
    #[pyo3(get)]
    motor_velocity: Py<PyArray2<f64>>,
    /// Torque the drives delivered over each period's last sub-step, N·m: `(ticks, dof)`.
    #[pyo3(get)]
    drive_torque: Py<PyArray2<f64>>,
    /// The run's events, as `Controller.events` (`armctl.Event`s with `t` in s, `kind`, …).
    #[pyo3(get)]
    events: Py<PyList>,
}

fn side_name(s: SensorSide) -> &'static str {
    match s {
        SensorSide::Motor => "motor",
        SensorSide::Link => "link",
    }
}

/// The tick each event was raised in, from the times alone: the first tick at or after the
/// event's time (an event carries the time of the controller update of its tick), the last
/// tick for any later one.
fn event_ticks_by_time(run: &Run) -> Vec<u64> {
    let mut k = 0;
    run.events
        .iter()
        .map(|e| {
            while k + 1 < run.ticks.len() && run.ticks[k].time < e.time {
                k += 1;
            }
            k as u64
        })
        .collect()
}

impl Log {
    /// The log of `run`, written with `header`; `event_ticks` the tick each event was raised
    /// in (None: found from the times).
    pub(crate) fn new(
        py: Python<'_>,
        run: Run,
        side: SensorSide,
        header: LogHeader,
        event_ticks: Option<Vec<u64>>,
    ) -> PyResult<Self> {
        let event_ticks = event_ticks.unwrap_or_else(|| event_ticks_by_time(&run));
        debug_assert_eq!(event_ticks.len(), run.events.len());
        let n = run.dof;
        let k = run.ticks.len();
        let col = |f: &dyn Fn(&experiment::Tick) -> f64| -> Py<PyArray1<f64>> {
            PyArray1::from_vec(py, run.ticks.iter().map(f).collect()).unbind()
        };
        let mat = |f: &dyn Fn(&experiment::Tick, usize) -> f64| -> PyResult<Py<PyArray2<f64>>> {
            let mut v = Vec::with_capacity(k * n);
            for t in &run.ticks {
                for j in 0..n {
                    v.push(f(t, j));
                }
            }
            Ok(convert::array2(py, v, k, n)?.unbind())
        };
        Ok(Self {
            time: col(&|t| t.time),
            measurement_time: col(&|t| t.measurement_time),
            measured_position: mat(&|t, j| t.measured_position[j])?,
            measured_velocity: mat(&|t, j| t.measured_velocity[j])?,
            planned_position: mat(&|t, j| t.reference[j].position)?,
            planned_velocity: mat(&|t, j| t.reference[j].velocity)?,
            planned_acceleration: mat(&|t, j| t.reference[j].acceleration)?,
            integrated_error: mat(&|t, j| t.integrated_error[j])?,
            command: mat(&|t, j| t.command[j])?,
            saturation: mat(&|t, j| t.saturation[j])?,
            state: PyArray1::from_vec(py, run.ticks.iter().map(|t| state_code(t.state)).collect())
                .unbind(),
            switched: PyArray1::from_vec(py, run.ticks.iter().map(|t| t.switched).collect())
                .unbind(),
            link_position: mat(&|t, j| t.link_position[j])?,
            link_velocity: mat(&|t, j| t.link_velocity[j])?,
            motor_position: mat(&|t, j| t.motor_position[j])?,
            motor_velocity: mat(&|t, j| t.motor_velocity[j])?,
            drive_torque: mat(&|t, j| t.drive_torque[j])?,
            events: event_list(py, &run.events, n)?.unbind(),
            run,
            side,
            header,
            event_ticks,
        })
    }
}

#[pymethods]
impl Log {
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.run.dof
    }
    /// The names of the codes in `state`: ("idle", "moving", "hovering", "holding", "fault").
    #[getter]
    fn state_names(&self) -> [&'static str; 5] {
        STATE_NAMES
    }
    /// The state of each tick as a list of `armctl.ControlState` members (each equal to its
    /// name: "idle", "moving", …; one per tick of `time`, s).
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let members = STATE_NAMES
            .iter()
            .map(|s| results::control_state(py, s))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(
            py,
            self.run
                .ticks
                .iter()
                .map(|t| &members[state_code(t.state) as usize]),
        )
    }
    /// The side the plant's sensors are on: "motor" or "link".
    #[getter]
    fn sensor_side(&self) -> &'static str {
        side_name(self.side)
    }
    fn __len__(&self) -> usize {
        self.run.ticks.len()
    }
    fn __repr__(&self) -> String {
        let dur = match (self.run.ticks.first(), self.run.ticks.last()) {
            (Some(a), Some(b)) => b.time - a.time,
            _ => 0.0,
        };
        format!(
            "Log(ticks={}, dof={}, duration={dur} s, events={})",
            self.run.ticks.len(),
            self.run.dof,
            self.run.events.len()
        )
    }
}

fn move_from(py: Python<'_>, item: &Bound<'_, PyAny>, index: usize, n: usize) -> PyResult<Move> {
    let name = |what: &str| format!("moves[{index}].{what}");
    let shape_err = || {
        PyTypeError::new_err(format!(
            "moves[{index}]: a move is a dict {{\"position\": [...], \"velocity\": [...] or None, \"at\": s}} or a tuple (position, velocity, at), not {}",
            repr(item)
        ))
    };
    let (p, v, at) = if let Ok(d) = item.cast::<PyDict>() {
        for k in d.keys() {
            let k: String = k.extract().map_err(|_| shape_err())?;
            if !matches!(k.as_str(), "position" | "velocity" | "at") {
                return Err(PyTypeError::new_err(format!("moves[{index}]: unknown key {k:?} (a move has \"position\", \"velocity\" and \"at\")")));
            }
        }
        let p = d.get_item("position")?.ok_or_else(|| {
            Domain::Control.err(py, None, format!("moves[{index}] has no \"position\""))
        })?;
        (p, d.get_item("velocity")?, d.get_item("at")?)
    } else if item.is_instance_of::<PyTuple>() || item.is_instance_of::<PyList>() {
        let len = item.len()?;
        let first = if len >= 1 {
            Some(item.get_item(0)?)
        } else {
            None
        };
        // a bare position given as the move is a mistake this form would misread
        match first {
            Some(f)
                if (1..=3).contains(&len)
                    && (f.is_instance_of::<PyTuple>()
                        || f.is_instance_of::<PyList>()
                        || f.cast::<numpy::PyUntypedArray>().is_ok()) =>
            {
                let v = if len >= 2 {
                    Some(item.get_item(1)?)
                } else {
                    None
                };
                let at = if len >= 3 {
                    Some(item.get_item(2)?)
                } else {
                    None
                };
                (f, v, at)
            }
            _ => return Err(shape_err()),
        }
    } else {
        return Err(shape_err());
    };
    let position = convert::vector(&p, &name("position"), Expect::Arm(n), Domain::Control)?
        .as_slice()
        .to_vec();
    let velocity = convert::optional_vector(
        v.as_ref(),
        &name("velocity"),
        Expect::Arm(n),
        Domain::Control,
    )?
    .map(|v| v.as_slice().to_vec());
    let at = match at.filter(|a| !a.is_none()) {
        Some(a) => {
            let t = real(py, &a, "at").map_err(|_| {
                Domain::Control.err(
                    py,
                    None,
                    format!("{}: must be a time in s, not {}", name("at"), repr(&a)),
                )
            })?;
            if !(t.is_finite() && t >= 0.0) {
                return Err(Domain::Control.err(
                    py,
                    None,
                    format!(
                        "{} = {t} s is invalid: must be finite and non-negative",
                        name("at")
                    ),
                ));
            }
            t
        }
        None => 0.0,
    };
    Ok(Move {
        at,
        position,
        velocity,
    })
}

pub(crate) fn experiment_err(py: Python<'_>, e: ExperimentError) -> PyErr {
    match e {
        ExperimentError::Sim(s) => errors::sim(py, s),
        ExperimentError::Control(c) => errors::control(py, c),
        ExperimentError::Move { index, reason } => {
            Domain::Control.err(py, None, format!("moves[{index}]: {reason}"))
        }
        ExperimentError::Model(m) => errors::model(py, m),
        e @ (ExperimentError::Mismatch { .. }
        | ExperimentError::Change { .. }
        | ExperimentError::Sink { .. }) => Domain::Control.err(py, None, e.to_string()),
        ExperimentError::Dynamics(d) => errors::dynamics(py, d),
    }
}

/// Run `controller` against `plant`, tick by tick, through the core's experiment loop
/// (`armctl::experiment::run`): each tick the plant's sensors are read, the controller turns the
/// reading into torques, the plant advances one period under them. Returns a `Log`.
///
/// `moves`: a list of moves, each a dict `{"position": [...] rad, "velocity": [...] rad/s or
/// None (at rest), "at": s (plant time it is asked at; default 0)}` or a tuple `(position,
/// velocity, at)` (the last two optional), given to `controller.move_to` at their times (after
/// its first update). `duration`: None stops 0.3 s after the last move is held (or the
/// controller faults), at most 30 s (the core's `RunOptions::default()`); a number runs exactly
/// that long (s).
///
/// The plant and the controller must have the same joints and period. The controller's events
/// of the run are added to `controller.events` as well. A move the planner refuses at its time
/// raises `PlanError` and ends the run (the plant and controller keep the state they reached,
/// and the partial log is lost); bad arguments raise `ControlError` / `SimError`.
#[pyfunction]
#[pyo3(signature = (plant, controller, moves, duration=None))]
fn simulate(
    py: Python<'_>,
    mut plant: PyRefMut<'_, Plant>,
    mut controller: PyRefMut<'_, PyController>,
    moves: &Bound<'_, PyAny>,
    duration: Option<f64>,
) -> PyResult<Log> {
    let n = controller.n();
    if plant.inner.dof() != n {
        return Err(Domain::Control.err(
            py,
            None,
            format!(
                "the plant has {} joints, the controller {n}",
                plant.inner.dof()
            ),
        ));
    }
    let (pdt, cdt) = (plant.inner.config().dt, controller.inner.dt());
    if pdt != cdt {
        return Err(Domain::Control.setting(
            py,
            "dt",
            None,
            format!("the controller's period {cdt} s differs from the plant's {pdt} s"),
        ));
    }
    let list = parse_moves(py, moves, n)?;
    let options = run_options(py, duration)?;
    let side = plant.inner.config().sensors.side;
    let header = LogHeader::new(controller.inner.model(), cdt);
    let p = &mut plant.inner;
    let c = &mut controller.inner;
    // `experiment::run`'s loop (run_scheduled with no plant changes, bit for bit), keeping the
    // tick each event was raised in, for the log files
    let mut ticks = Vec::with_capacity((options.max_duration / pdt).min(1e6) as usize);
    let mut event_ticks = Vec::new();
    let result = py.detach(|| {
        catch(|| {
            experiment::run_scheduled(p, c, &list, &[], &options, |tick, events| {
                event_ticks.extend(std::iter::repeat_n(ticks.len() as u64, events.len()));
                ticks.push(*tick);
                Ok(())
            })
        })
    });
    controller.drain(py)?;
    let events = result?.map_err(|e| experiment_err(py, e))?;
    let run = Run {
        dof: n,
        ticks,
        events,
    };
    controller.append(py, &run.events)?;
    Log::new(py, run, side, header, Some(event_ticks))
}

/// The experiment loop for a plant armctl does not simulate (MuJoCo, hardware), recorded as
/// `simulate` records a run (the core's `armctl::experiment::ExternalRun`): the caller reads its
/// plant and steps it; each `tick` does the rest of what `simulate` does each period.
///
/// `ExternalRun(controller, moves, duration=None, sensor_side="link")`: `controller` is the
/// `Controller` to run; `moves` and `duration` as `simulate` takes them (the moves' `at` in s of
/// the plant's time; None: stop 0.3 s after the last move is held, at most 30 s); `sensor_side`
/// ("link" or "motor") is where the plant's sensors sit, for the `Log` and `evaluate`.
///
/// Each period, at plant time `t` (s): `command = run.tick(t, position, velocity,
/// link_position, link_velocity, drive_torque)`, apply `command` (N·m) for one controller
/// period, and stop once `run.finished`; `run.log()` is the `Log`. Give moves through `moves`,
/// not `controller.move_to`, for them to be in the log's events.
#[pyclass(module = "armctl", name = "ExternalRun")]
pub struct PyExternalRun {
    inner: experiment::ExternalRun,
    controller: Py<PyController>,
    side: SensorSide,
}

fn parse_moves(py: Python<'_>, moves: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<Move>> {
    let mut list = Vec::new();
    let items = moves.try_iter().map_err(|_| {
        PyTypeError::new_err(format!(
            "moves must be a list of moves, not {}",
            repr(moves)
        ))
    })?;
    for (i, item) in items.enumerate() {
        list.push(move_from(py, &item?, i, n)?);
    }
    Ok(list)
}

fn run_options(py: Python<'_>, duration: Option<f64>) -> PyResult<RunOptions> {
    match duration {
        None => Ok(RunOptions::default()),
        Some(d) if d.is_finite() && d > 0.0 => Ok(RunOptions {
            max_duration: d,
            settle: None,
        }),
        Some(d) => Err(Domain::Sim.setting(
            py,
            "duration",
            None,
            format!("duration = {d} s is invalid: must be finite and positive"),
        )),
    }
}

fn parse_side(py: Python<'_>, side: &str) -> PyResult<SensorSide> {
    match side {
        "motor" => Ok(SensorSide::Motor),
        "link" => Ok(SensorSide::Link),
        o => Err(Domain::Sim.setting(
            py,
            "sensor_side",
            None,
            format!("sensor_side must be \"motor\" or \"link\", not {o:?}"),
        )),
    }
}

#[pymethods]
impl PyExternalRun {
    #[new]
    #[pyo3(signature = (controller, moves, duration=None, sensor_side="link"))]
    fn new(
        py: Python<'_>,
        controller: Bound<'_, PyController>,
        moves: &Bound<'_, PyAny>,
        duration: Option<f64>,
        sensor_side: &str,
    ) -> PyResult<Self> {
        let side = parse_side(py, sensor_side)?;
        let options = run_options(py, duration)?;
        let c = controller.borrow();
        let list = parse_moves(py, moves, c.n())?;
        let inner = guard(|| {
            experiment::ExternalRun::new(&c.inner, &list, &options)
                .map_err(|e| experiment_err(py, e))
        })?;
        drop(c);
        Ok(Self {
            inner,
            controller: controller.unbind(),
            side,
        })
    }

    /// One period at plant time `t` (s): the controller updates on the reading — `position`
    /// (rad) and `velocity` (rad/s) taken at `measurement_time` (s; default `t`) — the moves due
    /// are given to it, the tick is recorded with the plant's true state (`link_position` rad,
    /// `link_velocity` rad/s, `drive_torque` N·m delivered over the last step, and the drive
    /// shafts' `motor_position`, `motor_velocity` in joint units, by default the links'), and
    /// the torque command (N·m, a float array) for the next period is returned. A NaN reading
    /// faults the controller (as `Controller.update`); a wrong length raises `ControlError`, a
    /// move the planner refuses `PlanError` (the ticks before stay in the log).
    #[pyo3(signature = (t, position, velocity, link_position, link_velocity, drive_torque, *, motor_position=None, motor_velocity=None, measurement_time=None))]
    #[allow(clippy::too_many_arguments)]
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        position: &Bound<'py, PyAny>,
        velocity: &Bound<'py, PyAny>,
        link_position: &Bound<'py, PyAny>,
        link_velocity: &Bound<'py, PyAny>,
        drive_torque: &Bound<'py, PyAny>,
        motor_position: Option<&Bound<'py, PyAny>>,
        motor_velocity: Option<&Bound<'py, PyAny>>,
        measurement_time: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.run().dof;
        if !t.is_finite() {
            return Err(Domain::Control.err(
                py,
                None,
                format!("tick time t = {t} s is not a finite number"),
            ));
        }
        let v = |o: &Bound<'py, PyAny>, what: &str| {
            convert::vector(o, what, Expect::Arm(n), Domain::Control)
        };
        let (p, qd) = (v(position, "position")?, v(velocity, "velocity")?);
        let (lp, lv, dtq) = (
            v(link_position, "link_position")?,
            v(link_velocity, "link_velocity")?,
            v(drive_torque, "drive_torque")?,
        );
        let mp = convert::optional_vector(
            motor_position,
            "motor_position",
            Expect::Arm(n),
            Domain::Control,
        )?
        .unwrap_or(lp);
        let mv = convert::optional_vector(
            motor_velocity,
            "motor_velocity",
            Expect::Arm(n),
            Domain::Control,
        )?
        .unwrap_or(lv);
        let truth = experiment::TrueState {
            link_position: *lp.as_array(),
            link_velocity: *lv.as_array(),
            motor_position: *mp.as_array(),
            motor_velocity: *mv.as_array(),
            drive_torque: *dtq.as_array(),
        };
        let m = Measurement::new(measurement_time.unwrap_or(t), &p, &qd)
            .map_err(|e| Domain::Control.err(py, None, e.to_string()))?;
        let mut c = self.controller.bind(py).borrow_mut();
        let before = self.inner.run().events.len();
        let r = guard(|| {
            self.inner
                .tick(&mut c.inner, t, &m, &truth)
                .map_err(|e| experiment_err(py, e))
        });
        c.append(py, &self.inner.run().events[before..])?;
        Ok(joint_array(py, &r?))
    }

    /// Whether the run has ended: every move given and held (or the controller idle or in
    /// fault) for 0.3 s, or `duration` reached.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    /// The control period, s (the controller's).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// The run recorded so far, as `simulate` returns it: a `Log` (times in s, positions in
    /// rad, velocities in rad/s, torques in N·m).
    fn log(&self, py: Python<'_>) -> PyResult<Log> {
        let header = LogHeader::new(self.controller.borrow(py).inner.model(), self.inner.dt());
        Log::new(py, self.inner.run().clone(), self.side, header, None)
    }

    fn __len__(&self) -> usize {
        self.inner.run().ticks.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "ExternalRun(ticks={}, dt={}, finished={})",
            self.inner.run().ticks.len(),
            self.inner.dt(),
            self.inner.finished()
        )
    }
}

/// Judge a `Log` on the plant's true state (the core's `experiment::metrics::evaluate`): a joint
/// has settled at the first tick after which its drive shaft (the sensed side: the rotor when
/// the sensors sit behind backlash) stays within `position_tolerance` (rad) of `target` (rad)
/// and below `velocity_tolerance` (rad/s) until the end; the run completes when every joint
/// settles. `start` (rad; default: the shaft positions of the first tick) tells which joints
/// move; `sensor_side` ("motor" or "link"; default the log's).
///
/// Returns an `armctl.Evaluation` (`to_dict()` the earlier dict): `completed` (bool), `settle_time` (s from the first tick, per joint, None
/// where it did not), `completion_time` and `arrival_spread` (s or None), `final_error`,
/// `final_link_error` (rad), `final_speed` (rad/s), `worst_tracking_error`, `overshoot` (rad),
/// `alarms`, `replans`, `largest_switch_step`, `largest_ordinary_step` (N·m per tick).
#[pyfunction]
#[pyo3(signature = (log, target, start=None, sensor_side=None, position_tolerance=1e-3, velocity_tolerance=0.01))]
fn evaluate<'py>(
    py: Python<'py>,
    log: PyRef<'py, Log>,
    target: &Bound<'py, PyAny>,
    start: Option<&Bound<'py, PyAny>>,
    sensor_side: Option<&str>,
    position_tolerance: f64,
    velocity_tolerance: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let n = log.run.dof;
    let side = match sensor_side {
        None => log.side,
        Some("motor") => SensorSide::Motor,
        Some("link") => SensorSide::Link,
        Some(o) => {
            return Err(Domain::Sim.setting(
                py,
                "sensor_side",
                None,
                format!("sensor_side must be \"motor\" or \"link\", not {o:?}"),
            ))
        }
    };
    for (name, v) in [
        ("position_tolerance", position_tolerance),
        ("velocity_tolerance", velocity_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Domain::Sim.setting(
                py,
                name,
                None,
                format!("{name} = {v} is invalid: must be finite and positive"),
            ));
        }
    }
    let target = convert::vector(target, "target", Expect::Arm(n), Domain::Sim)?;
    if let Some(j) = target.iter().position(|v| !v.is_finite()) {
        return Err(Domain::Sim.err(
            py,
            Some(j),
            format!("joint {j}: target = {} is not finite", target[j]),
        ));
    }
    let start = match convert::optional_vector(start, "start", Expect::Arm(n), Domain::Sim)? {
        Some(s) => *s.as_array(),
        None => match log.run.ticks.first() {
            Some(t) if side == SensorSide::Motor => t.motor_position,
            Some(t) => t.link_position,
            None => [0.0; MAX_DOF],
        },
    };
    let tol = Tolerance {
        position: position_tolerance,
        velocity: velocity_tolerance,
    };
    let o = guard(|| Ok(core_evaluate(&log.run, &start[..n], &target, side, &tol)))?;
    let d = PyDict::new(py);
    d.set_item("completed", o.completed)?;
    d.set_item("settle_time", o.settle_time[..n].to_vec())?;
    d.set_item("completion_time", o.completion_time)?;
    d.set_item("arrival_spread", o.arrival_spread)?;
    d.set_item("final_error", o.final_error)?;
    d.set_item("final_link_error", o.final_link_error)?;
    d.set_item("final_speed", o.final_speed)?;
    d.set_item("worst_tracking_error", o.worst_tracking_error)?;
    d.set_item("overshoot", o.overshoot)?;
    d.set_item("alarms", o.alarms)?;
    d.set_item("replans", o.replans)?;
    d.set_item("largest_switch_step", o.largest_switch_step)?;
    d.set_item("largest_ordinary_step", o.largest_ordinary_step)?;
    results::record(py, "Evaluation", d)
}

fn same_joints(py: Python<'_>, plant: &Plant, traj: &PyTrajectory) -> PyResult<()> {
    if plant.inner.dof() != traj.inner.dof() {
        return Err(Domain::Sim.err(
            py,
            None,
            format!(
                "the trajectory has {} joints, the plant {}",
                traj.inner.dof(),
                plant.inner.dof()
            ),
        ));
    }
    Ok(())
}

/// The oracle time of a plan (the core's `experiment::oracle::oracle_time_scale`): the smallest
/// uniform slow-down `k ≥ 1` (dimensionless, to a relative 1e-4) along which the plant's true
/// arm (payload, friction, drives, water included) can follow `trajectory` within its drives'
/// torque and back-EMF limits, checked every plant period; the oracle time is `k ·
/// trajectory.duration` (s). None when not even k = 1000 does.
#[pyfunction]
fn oracle_time_scale(
    py: Python<'_>,
    plant: PyRef<'_, Plant>,
    trajectory: PyRef<'_, PyTrajectory>,
) -> PyResult<Option<f64>> {
    same_joints(py, &plant, &trajectory)?;
    let (m, c) = (plant.inner.model(), plant.inner.config());
    guard(|| Ok(oracle::oracle_time_scale(m, c, &trajectory.inner, c.dt)))
}

/// `m_crit` (the core's `experiment::oracle::critical_payload`): the smallest payload mass (kg,
/// to a relative 1e-4) at the flange, with centre of mass `com` (3-vector, m, flange frame) and
/// inertia per kg of mass `inertia` (six components or 3×3, kg·m²/kg; default zero), that makes
/// `trajectory` infeasible for the plant's true arm (its own payload replaced by the candidate).
/// None when even `max_mass` (kg) leaves it feasible; 0.0 when it is infeasible already.
#[pyfunction]
#[pyo3(signature = (plant, trajectory, com=None, inertia=None, max_mass=100.0))]
fn critical_payload(
    py: Python<'_>,
    plant: PyRef<'_, Plant>,
    trajectory: PyRef<'_, PyTrajectory>,
    com: Option<&Bound<'_, PyAny>>,
    inertia: Option<&Bound<'_, PyAny>>,
    max_mass: f64,
) -> PyResult<Option<f64>> {
    same_joints(py, &plant, &trajectory)?;
    if !(max_mass.is_finite() && max_mass > 0.0) {
        return Err(Domain::Model.setting(
            py,
            "max_mass",
            None,
            format!("max_mass = {max_mass} kg is invalid: must be finite and positive"),
        ));
    }
    let com = match com.filter(|c| !c.is_none()) {
        Some(c) => convert::fixed::<3>(c, "com", Domain::Model)?,
        None => [0.0; 3],
    };
    let i = match inertia.filter(|i| !i.is_none()) {
        Some(i) => convert::inertia(i, "inertia", Domain::Model)?,
        None => [0.0; 6],
    };
    if com.iter().chain(i.iter()).any(|v| !v.is_finite()) {
        return Err(Domain::Model.err(
            py,
            None,
            format!("com {com:?} m and inertia {i:?} kg·m²/kg must be finite"),
        ));
    }
    let shape = Payload::from_components(1.0, com, i);
    let (m, c) = (plant.inner.model(), plant.inner.config());
    guard(|| {
        Ok(oracle::critical_payload(
            m,
            c,
            &trajectory.inner,
            &shape,
            max_mass,
            c.dt,
        ))
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyPayloadEstimate>()?;
    m.add_class::<Log>()?;
    m.add_class::<PyExternalRun>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(oracle_time_scale, m)?)?;
    m.add_function(wrap_pyfunction!(critical_payload, m)?)?;
    m.add("CONTROL_STATES", STATE_NAMES)?;
    m.add("FAULT_CAUSES", FaultReason::NAMES)?;
    Ok(())
}
