//! `Controller(...)`'s keywords read into the core's configuration.

use super::*;

/// Every keyword `Controller(...)` takes besides `arm`, `dt` and the three limits.
pub(super) const SETTINGS: [&str; 44] = [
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

pub(super) fn bad(py: Python<'_>, setting: &str, msg: impl Into<String>) -> PyErr {
    Domain::Control.setting(py, setting, None, msg)
}

pub(super) fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `e` with `.setting` set, if it is one of ours.
pub(super) fn with_setting(py: Python<'_>, e: PyErr, setting: &str) -> PyErr {
    if e.is_instance_of::<errors::Error>(py) {
        let _ = e.value(py).setattr("setting", setting);
    }
    e
}

pub(super) fn flag(py: Python<'_>, v: &Bound<'_, PyAny>, setting: &str) -> PyResult<bool> {
    v.extract::<bool>().map_err(|_| {
        bad(
            py,
            setting,
            format!("{setting} must be True or False, not {}", repr(v)),
        )
    })
}

pub(super) fn real(py: Python<'_>, v: &Bound<'_, PyAny>, setting: &str) -> PyResult<f64> {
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

pub(super) fn count(py: Python<'_>, v: &Bound<'_, PyAny>, setting: &str) -> PyResult<u64> {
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

pub(super) fn word(
    py: Python<'_>,
    v: &Bound<'_, PyAny>,
    setting: &str,
    choices: &str,
) -> PyResult<String> {
    v.extract::<String>().map_err(|_| {
        bad(
            py,
            setting,
            format!("{setting} must be {choices}, not {}", repr(v)),
        )
    })
}

/// A `(name, value)` pair, as `("averaged", 0.05)` or `("velocity", 3)`.
pub(super) fn tagged<'py>(v: &Bound<'py, PyAny>) -> Option<(String, Bound<'py, PyAny>)> {
    if !(v.is_instance_of::<PyTuple>() || v.is_instance_of::<PyList>()) || !matches!(v.len(), Ok(2))
    {
        return None;
    }
    let tag = v.get_item(0).ok()?.extract::<String>().ok()?;
    Some((tag, v.get_item(1).ok()?))
}

pub(super) fn limit_vector(
    py: Python<'_>,
    v: Option<&Bound<'_, PyAny>>,
    setting: &str,
    n: usize,
) -> PyResult<Option<Vec<f64>>> {
    convert::optional_vector(v, setting, Expect::Arm(n), Domain::Control)
        .map(|o| o.map(|v| v.as_slice().to_vec()))
        .map_err(|e| with_setting(py, e, setting))
}

pub(super) fn parse_config(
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
