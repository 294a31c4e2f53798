//! The controller's events as Python objects.

use super::*;

pub(super) fn set_opt(d: &Bound<'_, PyDict>, key: &str, v: Option<usize>) -> PyResult<()> {
    if let Some(j) = v {
        d.set_item(key, j)?;
    }
    Ok(())
}

pub(super) fn fault_fields(d: &Bound<'_, PyDict>, r: &FaultReason) -> PyResult<()> {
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
pub(super) fn event_dict<'py>(
    py: Python<'py>,
    e: &Event,
    n: usize,
) -> PyResult<Bound<'py, PyDict>> {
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
pub(super) fn event_object<'py>(
    py: Python<'py>,
    e: &Event,
    n: usize,
) -> PyResult<Bound<'py, PyAny>> {
    results::record(py, "Event", event_dict(py, e, n)?)
}

pub(super) fn event_list<'py>(
    py: Python<'py>,
    events: &[Event],
    n: usize,
) -> PyResult<Bound<'py, PyList>> {
    let l = PyList::empty(py);
    for e in events {
        l.append(event_object(py, e, n)?)?;
    }
    Ok(l)
}
