//! `armctl plan`'s input and output: a synchronised plan from JSON, as JSON, for scripts. The
//! command (`armctl plan`) reads the text and prints what [`plan_text`] returns; tests and the
//! fuzz target call it here, without a process.
//!
//! In: `{"position": [..], "velocity": [..], "target_position": [..], "target_velocity": [..],
//! "max_velocity": [..], "max_acceleration": [..], "min_position": [..], "max_position": [..],
//! "min_velocity": [..], "min_acceleration": [..], "options": {..}}` (rad, rad/s, rad/s²;
//! `velocity`, `target_velocity` default to rest, the position bounds to none, `null` entries
//! to none; `min_velocity`, `min_acceleration` are the per-direction lower limits, negative,
//! and default to −`max_velocity` and −`max_acceleration`; options as
//! `armctl::plan::PlanOptions`).
//! Out (`"order": 2`): the duration, the flags, and per joint its minimum time, blocked
//! interval, relaxed / daring / overspeed flags, final state, extremes and segments (start
//! time, duration, start position and velocity, acceleration).
//!
//! Third order: with `"max_jerk": [..]` (rad/s³, positive, one per joint) the problem is planned
//! jerk-limited ([`armctl::plan::plan_jerk_any_dof`]), and `"acceleration"`, `"target_acceleration"`
//! (rad/s², default zeros) are read as the start and target accelerations. Without `max_jerk`
//! a nonzero acceleration is refused (exit 2, `invalid_value`, its `field` and `joint`), as are,
//! with it, the options third order has no use for (`shape` other than `"spread"`,
//! `daring_fraction` other than 0.8, `forbid_overspeed` true; `unsupported_option`, its
//! `field`); `"options": {"phase": true}` asks for phase synchronisation (every joint on the
//! straight line from start to target where the start and target states lie along it; refused
//! without `max_jerk`). Out (`"order": 3`): the duration, `extended`, `phase_synchronized`, and
//! per joint its minimum time,
//! blocked intervals (a list of up to two `[from, to]`), relaxed flag, final position, velocity
//! and acceleration, extremes, duration and segments: rows `[start_time, position, velocity,
//! acceleration, jerk]`, pieces of constant jerk from the start state, each lasting until the
//! next row's start time (the last until the joint's duration).
//!
//! Waypoints: with `"waypoints": [[..], ..]` (rad, up to 32, each a position per joint) and
//! optionally `"waypoint_velocities": [null | [..], ..]` (rad/s, one entry per waypoint; null:
//! chosen) and `"options": {"sweeps": 0..8}`, the movement through them is planned
//! ([`armctl::plan::plan_waypoints`], or [`armctl::plan::plan_waypoints_jerk`] with `max_jerk`).
//! Out: `order`, `duration`, `waypoint_times`, `waypoint_velocities` (and third order
//! `waypoint_accelerations`), `evaluations`, and `sections`: each the single-move JSON above
//! with its `start_time`. The sections are planned exactly with illogical calls allowed:
//! `synchronization: "paper"`, `reject_illogical: true` or `phase: true` with waypoints are
//! refused (`unsupported_option`), as are `waypoint_velocities` or `sweeps` without them.
//!
//! A refusal is `{"error": {...}}` with exit code 1 (the planner refused) or 2 (the input is
//! not a problem).

use armctl::plan::{
    plan_any_dof, plan_jerk_any_dof, plan_waypoints, plan_waypoints_jerk, AnyDofJerkProblem,
    AnyDofJerkTrajectory, AnyDofProblem, AnyDofTrajectory, JerkOptions, JerkWaypointProblem,
    JerkWaypointTrajectory, PlanError, PlanOptions, Shape, Synchronization, Waypoint,
    WaypointOptions, WaypointProblem, WaypointTrajectory,
};
use armctl::MAX_DOF;
use serde::Deserialize;
use serde_json::{json, Value};
use std::fmt;

/// A refused `armctl plan` input: the exit code (1: the planner refused the problem; 2: the
/// text is not a problem) and the JSON the command prints on stderr, `{"error": {...}}`.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    /// The command's exit code: 1 for the planner's refusal, 2 for input that is not a problem.
    pub code: u8,
    /// `{"error": {"source": "planner" | "input", "kind", "message", ...}}`.
    pub body: Value,
}

impl Refusal {
    /// The error's `message` (the Display text of the planner's error, or what is wrong with
    /// the input).
    pub fn message(&self) -> &str {
        self.body["error"]["message"].as_str().unwrap_or_default()
    }
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.body)
    }
}

impl std::error::Error for Refusal {}

/// A problem `armctl plan` reads: second order (no `max_jerk`) or third order.
// both are plain arrays of MAX_DOF entries, read once per command: no box
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Parsed {
    /// Without `max_jerk`: planned by [`armctl::plan::plan_any_dof`].
    Second(AnyDofProblem, PlanOptions),
    /// With `max_jerk`: planned by [`armctl::plan::plan_jerk_any_dof`].
    Third(AnyDofJerkProblem, JerkOptions),
    /// With `waypoints`, without `max_jerk`: [`armctl::plan::plan_waypoints`].
    SecondWaypoints(AnyDofProblem, WaypointOptions, Vec<Waypoint>),
    /// With `waypoints` and `max_jerk`: [`armctl::plan::plan_waypoints_jerk`].
    ThirdWaypoints(AnyDofJerkProblem, WaypointOptions, Vec<Waypoint>),
}

/// The problem `text` (the JSON of `armctl plan`) asks for, of either order, or why it is not
/// a problem (exit code 2; a joint count the planner cannot take: its own refusal, 1).
pub fn parse(text: &str) -> Result<Parsed, Refusal> {
    let inp: Input = serde_json::from_str(text).map_err(|e| {
        let kind = match e.classify() {
            serde_json::error::Category::Data => "invalid_problem",
            _ => "invalid_json",
        };
        input_error(
            kind,
            e.to_string(),
            json!({"line": e.line(), "column": e.column()}),
        )
    })?;
    problem_of(&inp)
}

/// The second-order problem and the planner options `text` asks for, or why it is not a
/// problem (as [`parse`]); a third-order text (with `max_jerk`) is refused here (exit code 2,
/// kind `third_order`): [`parse`] reads both.
pub fn parse_problem(text: &str) -> Result<(AnyDofProblem, PlanOptions), Refusal> {
    match parse(text)? {
        Parsed::Second(p, o) => Ok((p, o)),
        Parsed::Third(..) | Parsed::ThirdWaypoints(..) => Err(input_error(
            "third_order",
            "the problem has max_jerk: a third-order problem".to_string(),
            json!({"field": "max_jerk"}),
        )),
        Parsed::SecondWaypoints(..) => Err(input_error(
            "waypoints",
            "the problem has waypoints: a waypoint problem".to_string(),
            json!({"field": "waypoints"}),
        )),
    }
}

/// What `armctl plan` prints for `text`: the plan as JSON (of the order the text asks for), or
/// the refusal.
pub fn plan_text(text: &str) -> Result<Value, Refusal> {
    match parse(text)? {
        Parsed::Second(p, o) => plan_json(&p, &o),
        Parsed::Third(p, o) => plan_jerk_json(&p, &o),
        w => waypoints_json(&w),
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    position: Vec<f64>,
    velocity: Option<Vec<f64>>,
    target_position: Vec<f64>,
    target_velocity: Option<Vec<f64>>,
    max_velocity: Vec<f64>,
    max_acceleration: Vec<f64>,
    min_position: Option<Vec<Option<f64>>>,
    max_position: Option<Vec<Option<f64>>>,
    min_velocity: Option<Vec<f64>>,
    min_acceleration: Option<Vec<f64>>,
    acceleration: Option<Vec<f64>>,
    target_acceleration: Option<Vec<f64>>,
    max_jerk: Option<Vec<f64>>,
    waypoints: Option<Vec<Vec<f64>>>,
    waypoint_velocities: Option<Vec<Option<Vec<f64>>>>,
    #[serde(default)]
    options: OptionsInput,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OptionsInput {
    synchronization: Option<String>,
    shape: Option<String>,
    daring_fraction: Option<f64>,
    reject_illogical: Option<bool>,
    forbid_overspeed: Option<bool>,
    phase: Option<bool>,
    sweeps: Option<usize>,
}

/// An input refusal (exit code 2) of `kind` with `message` and the fields of `extra` (an object).
pub fn input_error(kind: &str, message: String, extra: Value) -> Refusal {
    let mut e = json!({"source": "input", "kind": kind, "message": message});
    if let (Some(o), Value::Object(x)) = (e.as_object_mut(), extra) {
        o.extend(x);
    }
    Refusal {
        code: 2,
        body: json!({ "error": e }),
    }
}

fn problem_of(inp: &Input) -> Result<Parsed, Refusal> {
    let single = single_of(inp)?;
    let o = &inp.options;
    let Some(points) = &inp.waypoints else {
        if inp.waypoint_velocities.is_some() || o.sweeps.is_some() {
            let field = if inp.waypoint_velocities.is_some() {
                "waypoint_velocities"
            } else {
                "options.sweeps"
            };
            return Err(input_error(
                "unsupported_option",
                format!("{field} is given without waypoints"),
                json!({"field": field}),
            ));
        }
        return Ok(single);
    };
    // the sections of a waypoint plan are exact and plan illogical calls (a joint may pass a
    // waypoint and come back): options saying otherwise are refused, not ignored
    let unsupported = |field: &str, why: &str| {
        input_error("unsupported_option", format!("{field}: {why} with waypoints (every section is planned exactly, illogical calls allowed)"), json!({"field": field}))
    };
    if o.synchronization.as_deref() == Some("paper") {
        return Err(unsupported(
            "options.synchronization",
            "\"paper\" is not taken",
        ));
    }
    if o.reject_illogical == Some(true) {
        return Err(unsupported("options.reject_illogical", "true is not taken"));
    }
    if o.phase == Some(true) {
        return Err(unsupported("options.phase", "true is not taken"));
    }
    let n = inp.position.len();
    if let Some(v) = &inp.waypoint_velocities {
        if v.len() != points.len() {
            return Err(input_error(
                "length",
                format!(
                    "waypoint_velocities has {} entries for {} waypoints",
                    v.len(),
                    points.len()
                ),
                json!({"field": "waypoint_velocities"}),
            ));
        }
    }
    let mut wps = Vec::with_capacity(points.len());
    for (i, pos) in points.iter().enumerate() {
        let vel = inp
            .waypoint_velocities
            .as_ref()
            .and_then(|v| v[i].as_deref());
        wps.push(Waypoint::from_slices(i, n, pos, vel).map_err(|e| plan_error(&e))?);
    }
    let d = WaypointOptions::default();
    Ok(match single {
        Parsed::Second(p, po) => Parsed::SecondWaypoints(
            p,
            WaypointOptions {
                shape: po.shape,
                daring_fraction: po.daring_fraction,
                forbid_overspeed: po.forbid_overspeed,
                sweeps: o.sweeps.unwrap_or(d.sweeps),
            },
            wps,
        ),
        Parsed::Third(p, _) => Parsed::ThirdWaypoints(
            p,
            WaypointOptions {
                sweeps: o.sweeps.unwrap_or(d.sweeps),
                ..d
            },
            wps,
        ),
        w => w,
    })
}

/// The single-move problem of `inp` (its waypoints aside).
fn single_of(inp: &Input) -> Result<Parsed, Refusal> {
    let n = inp.position.len();
    if n > MAX_DOF {
        // the planner's own refusal, with its joint
        return Err(plan_error(&PlanError::TooManyJoints {
            joint: MAX_DOF,
            got: n,
            max: MAX_DOF,
        }));
    }
    let mut p = AnyDofProblem::new(n);
    let fill = |name: &str, v: &[f64], out: &mut [f64; MAX_DOF]| {
        if v.len() != n {
            return Err(input_error(
                "length",
                format!("{name} has {} entries, position has {n}", v.len()),
                json!({"field": name}),
            ));
        }
        out[..n].copy_from_slice(v);
        Ok(())
    };
    fill("position", &inp.position, &mut p.position)?;
    if let Some(v) = &inp.velocity {
        fill("velocity", v, &mut p.velocity)?;
    }
    fill(
        "target_position",
        &inp.target_position,
        &mut p.target_position,
    )?;
    if let Some(v) = &inp.target_velocity {
        fill("target_velocity", v, &mut p.target_velocity)?;
    }
    fill("max_velocity", &inp.max_velocity, &mut p.max_velocity)?;
    fill(
        "max_acceleration",
        &inp.max_acceleration,
        &mut p.max_acceleration,
    )?;
    for (name, v, out, none) in [
        (
            "min_position",
            &inp.min_position,
            &mut p.min_position,
            f64::NEG_INFINITY,
        ),
        (
            "max_position",
            &inp.max_position,
            &mut p.max_position,
            f64::INFINITY,
        ),
    ] {
        if let Some(v) = v {
            let w: Vec<f64> = v.iter().map(|x| x.unwrap_or(none)).collect();
            fill(name, &w, out)?;
        }
    }
    if let Some(v) = &inp.min_velocity {
        let mut m = [0.0; MAX_DOF];
        fill("min_velocity", v, &mut m)?;
        p.min_velocity = Some(m);
    }
    if let Some(v) = &inp.min_acceleration {
        let mut m = [0.0; MAX_DOF];
        fill("min_acceleration", v, &mut m)?;
        p.min_acceleration = Some(m);
    }
    let (mut acceleration, mut target_acceleration) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    if let Some(v) = &inp.acceleration {
        fill("acceleration", v, &mut acceleration)?;
    }
    if let Some(v) = &inp.target_acceleration {
        fill("target_acceleration", v, &mut target_acceleration)?;
    }
    let mut max_jerk = [0.0; MAX_DOF];
    if let Some(v) = &inp.max_jerk {
        fill("max_jerk", v, &mut max_jerk)?;
    } else {
        // second order: the acceleration is not part of the state; a nonzero one would be dropped
        for (name, v) in [
            ("acceleration", &acceleration),
            ("target_acceleration", &target_acceleration),
        ] {
            if let Some(j) = v[..n].iter().position(|&x| x != 0.0) {
                return Err(input_error(
                    "invalid_value",
                    format!("joint {j}: {name} is {}; a nonzero acceleration needs max_jerk (a third-order problem)", v[j]),
                    json!({"field": name, "joint": j, "value": v[j]}),
                ));
            }
        }
    }
    let o = &inp.options;
    let d = PlanOptions::default();
    let choice =
        |name: &str, v: &Option<String>, names: &[&str]| -> Result<Option<usize>, Refusal> {
            match v {
                None => Ok(None),
                Some(s) => names.iter().position(|n| n == s).map(Some).ok_or_else(|| {
                    input_error(
                        "invalid_value",
                        format!("options.{name} is {s:?}; one of {names:?}"),
                        json!({"field": format!("options.{name}")}),
                    )
                }),
            }
        };
    let options = PlanOptions {
        synchronization: match choice("synchronization", &o.synchronization, &["paper", "exact"])? {
            None => d.synchronization,
            Some(0) => Synchronization::Paper,
            Some(_) => Synchronization::Exact,
        },
        shape: match choice("shape", &o.shape, &["spread", "trapezoid"])? {
            None => d.shape,
            Some(0) => Shape::Spread,
            Some(_) => Shape::Trapezoid,
        },
        daring_fraction: o.daring_fraction.unwrap_or(d.daring_fraction),
        reject_illogical: o.reject_illogical.unwrap_or(d.reject_illogical),
        forbid_overspeed: o.forbid_overspeed.unwrap_or(d.forbid_overspeed),
    };
    if inp.max_jerk.is_none() {
        if o.phase == Some(true) {
            return Err(input_error("unsupported_option", "options.phase is true: phase synchronisation is planned third order (give max_jerk)".to_string(), json!({"field": "options.phase"})));
        }
        return Ok(Parsed::Second(p, options));
    }
    // third order has no velocity shape, no daring flag and no overspeed rule: refused, not ignored
    let unsupported = |name: &str, value: String, why: &str| {
        input_error(
            "unsupported_option",
            format!("options.{name} is {value}: {why} in a third-order plan (max_jerk)"),
            json!({"field": format!("options.{name}")}),
        )
    };
    if options.shape != d.shape {
        return Err(unsupported(
            "shape",
            format!("{:?}", o.shape.as_deref().unwrap_or_default()),
            "there is no velocity shape to choose",
        ));
    }
    if options.daring_fraction != d.daring_fraction {
        return Err(unsupported(
            "daring_fraction",
            format!("{}", options.daring_fraction),
            "no joint is flagged daring",
        ));
    }
    if options.forbid_overspeed != d.forbid_overspeed {
        return Err(unsupported(
            "forbid_overspeed",
            format!("{}", options.forbid_overspeed),
            "the overspeed rule does not apply",
        ));
    }
    let q = AnyDofJerkProblem {
        dof: n,
        position: p.position,
        velocity: p.velocity,
        acceleration,
        target_position: p.target_position,
        target_velocity: p.target_velocity,
        target_acceleration,
        max_velocity: p.max_velocity,
        max_acceleration: p.max_acceleration,
        max_jerk,
        min_velocity: p.min_velocity,
        min_acceleration: p.min_acceleration,
        min_position: p.min_position,
        max_position: p.max_position,
    };
    Ok(Parsed::Third(
        q,
        JerkOptions {
            synchronization: options.synchronization,
            reject_illogical: options.reject_illogical,
            phase: o.phase.unwrap_or(false),
        },
    ))
}

fn num(v: f64) -> Value {
    // JSON has no infinity: an unbounded position bound is null
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// The planner's refusal as JSON (exit code 1): its class, its variant, the joint, the message and the
/// variant's numbers.
pub fn plan_error(e: &PlanError) -> Refusal {
    let (variant, fields) = match *e {
        PlanError::NoJoints { .. } => ("no_joints", json!({})),
        PlanError::TooManyJoints { got, max, .. } => {
            ("too_many_joints", json!({"got": got, "max": max}))
        }
        PlanError::NotFinite {
            quantity, value, ..
        } => (
            "not_finite",
            json!({"quantity": quantity, "value": num(value)}),
        ),
        PlanError::NonPositiveLimit {
            quantity, value, ..
        } => (
            "non_positive_limit",
            json!({"quantity": quantity, "value": num(value)}),
        ),
        PlanError::NonNegativeLimit {
            quantity, value, ..
        } => (
            "non_negative_limit",
            json!({"quantity": quantity, "value": num(value)}),
        ),
        PlanError::EmptyRange { min, max, .. } => {
            ("empty_range", json!({"min": num(min), "max": num(max)}))
        }
        PlanError::TargetOutOfRange {
            value, min, max, ..
        } => (
            "target_out_of_range",
            json!({"value": num(value), "min": num(min), "max": num(max)}),
        ),
        PlanError::TargetVelocityOutOfReach { value, bound, .. } => (
            "target_velocity_out_of_reach",
            json!({"value": num(value), "bound": num(bound)}),
        ),
        PlanError::TargetStateOutOfReach {
            quantity,
            value,
            bound,
            ..
        } => (
            "target_state_out_of_reach",
            json!({"quantity": quantity, "value": num(value), "bound": num(bound)}),
        ),
        PlanError::PathOutOfRange { value, bound, .. } => (
            "path_out_of_range",
            json!({"value": num(value), "bound": num(bound)}),
        ),
        PlanError::Illogical {
            displacement,
            target_velocity,
            ..
        } => (
            "illogical",
            json!({"displacement": num(displacement), "target_velocity": num(target_velocity)}),
        ),
        PlanError::InfeasibleDuration { value, bound, .. } => (
            "infeasible_duration",
            json!({"value": num(value), "bound": num(bound)}),
        ),
        PlanError::OutOfScale {
            quantity,
            value,
            bound,
            ..
        } => (
            "out_of_scale",
            json!({"quantity": quantity, "value": num(value), "bound": num(bound)}),
        ),
        PlanError::PrecisionLoss {
            quantity,
            value,
            bound,
            allowed,
            ..
        } => (
            "precision_loss",
            json!({"quantity": quantity, "value": num(value), "bound": num(bound), "allowed": num(allowed)}),
        ),
        PlanError::NoMinimumTime {
            displacement,
            velocity,
            target_velocity,
            ..
        } => (
            "no_minimum_time",
            json!({"displacement": num(displacement), "velocity": num(velocity), "target_velocity": num(target_velocity)}),
        ),
        PlanError::InvalidOption { name, value } => (
            "invalid_option",
            json!({"option": name, "value": num(value)}),
        ),
        PlanError::DurationOverflow { value, bound, .. } => (
            "duration_overflow",
            json!({"value": num(value), "bound": num(bound)}),
        ),
        PlanError::TooManyWaypoints { got, max, .. } => {
            ("too_many_waypoints", json!({"got": got, "max": max}))
        }
        PlanError::WaypointLength {
            waypoint,
            quantity,
            got,
            expected,
            ..
        } => (
            "waypoint_length",
            json!({"waypoint": waypoint, "quantity": quantity, "got": got, "expected": expected}),
        ),
        PlanError::WaypointNotFinite {
            waypoint,
            quantity,
            value,
            ..
        } => (
            "waypoint_not_finite",
            json!({"waypoint": waypoint, "quantity": quantity, "value": num(value)}),
        ),
        PlanError::WaypointOutOfRange {
            waypoint,
            quantity,
            value,
            bound,
            ..
        } => (
            "waypoint_out_of_range",
            json!({"waypoint": waypoint, "quantity": quantity, "value": num(value), "bound": num(bound)}),
        ),
    };
    let mut err = json!({"source": "planner", "kind": e.kind().as_str(), "variant": variant, "joint": e.joint(), "message": e.to_string()});
    if let (Some(o), Value::Object(x)) = (err.as_object_mut(), fields) {
        o.extend(x);
    }
    Refusal {
        code: 1,
        body: json!({ "error": err }),
    }
}

/// The plan of `p` with `options` as JSON, or the planner's refusal.
pub fn plan_json(p: &AnyDofProblem, options: &PlanOptions) -> Result<Value, Refusal> {
    let t = plan_any_dof(p, options).map_err(|e| plan_error(&e))?;
    Ok(second_value(&t))
}

/// A second-order plan as JSON (`"order": 2`).
fn second_value(t: &AnyDofTrajectory) -> Value {
    let joints: Vec<Value> = (0..t.dof())
        .map(|j| {
            let prof = t.profile(j).expect("j < dof");
            let segs = prof.segments();
            let segments: Vec<Value> = segs
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    let end = segs.get(k + 1).map_or(prof.duration(), |n| n.start_time);
                    json!({"start_time": s.start_time, "duration": end - s.start_time, "position": s.position, "velocity": s.velocity, "acceleration": s.acceleration})
                })
                .collect();
            let (lo, hi) = prof.position_extrema();
            json!({
                "joint": j,
                "min_duration": t.min_durations()[j],
                "blocked_interval": t.blocked_intervals()[j].map(|(a, b)| json!([a, b])),
                "relaxed": t.relaxed()[j],
                "daring": t.daring_joints()[j],
                "overspeed": t.overspeed_joints()[j],
                "final_position": prof.final_position(),
                "final_velocity": prof.final_velocity(),
                "position_extrema": [lo, hi],
                "duration": prof.duration(),
                "segments": segments,
            })
        })
        .collect();
    json!({
        "order": 2,
        "units": {"time": "s", "position": "rad (m for a prismatic joint)", "velocity": "rad/s", "acceleration": "rad/s^2"},
        "duration": t.duration(),
        "extended": t.extended(),
        "daring": t.daring(),
        "joints": joints,
    })
}

/// The third-order plan of `p` with `options` as JSON (`"order": 3`; see the module doc), or
/// the planner's refusal.
pub fn plan_jerk_json(p: &AnyDofJerkProblem, options: &JerkOptions) -> Result<Value, Refusal> {
    let t = plan_jerk_any_dof(p, options).map_err(|e| plan_error(&e))?;
    Ok(third_value(&t))
}

/// A third-order plan as JSON (`"order": 3`).
fn third_value(t: &AnyDofJerkTrajectory) -> Value {
    let joints: Vec<Value> = (0..t.dof())
        .map(|j| {
            let prof = t.profile(j).expect("j < dof");
            let segments: Vec<Value> = prof
                .segments()
                .iter()
                .map(|s| json!([s.start_time, s.position, s.velocity, s.acceleration, s.jerk]))
                .collect();
            let blocked: Vec<Value> = t.blocked_intervals()[j]
                .iter()
                .flatten()
                .map(|&(a, b)| json!([a, b]))
                .collect();
            let end = prof.final_state();
            let (lo, hi) = prof.position_extrema();
            json!({
                "joint": j,
                "min_duration": t.min_durations()[j],
                "blocked_intervals": blocked,
                "relaxed": t.relaxed()[j],
                "final_position": end.position,
                "final_velocity": end.velocity,
                "final_acceleration": end.acceleration,
                "position_extrema": [lo, hi],
                "duration": prof.duration(),
                "segments": segments,
            })
        })
        .collect();
    json!({
        "order": 3,
        "units": {"time": "s", "position": "rad (m for a prismatic joint)", "velocity": "rad/s", "acceleration": "rad/s^2", "jerk": "rad/s^3"},
        "segment_columns": ["start_time", "position", "velocity", "acceleration", "jerk"],
        "duration": t.duration(),
        "extended": t.extended(),
        "phase_synchronized": t.phase_synchronized(),
        "joints": joints,
    })
}

/// The waypoint plan of `problem` through `waypoints` as JSON: the order, the total duration,
/// when and with what velocity (and, third order, acceleration) each waypoint is passed, and
/// the sections, each its plan as the single-move JSON with its `start_time`.
pub fn waypoints_json(problem: &Parsed) -> Result<Value, Refusal> {
    let rows = |k: usize, f: &dyn Fn(usize) -> Option<Vec<f64>>| -> Vec<Value> {
        (0..k).map(|w| json!(f(w).unwrap_or_default())).collect()
    };
    match problem {
        Parsed::SecondWaypoints(p, o, wps) => {
            let mut out = Box::<WaypointTrajectory>::default();
            plan_waypoints(
                &WaypointProblem {
                    problem: *p,
                    waypoints: wps,
                },
                o,
                &mut out,
            )
            .map_err(|e| plan_error(&e))?;
            let k = out.waypoint_count();
            let sections: Vec<Value> = out
                .sections()
                .iter()
                .zip(out.section_start_times())
                .map(|(s, &t0)| with_start(second_value(s), t0))
                .collect();
            Ok(json!({
                "order": 2,
                "duration": out.duration(),
                "waypoint_times": out.section_start_times()[1..].to_vec(),
                "waypoint_velocities": rows(k, &|w| out.waypoint_velocity(w).map(<[f64]>::to_vec)),
                "evaluations": out.evaluations(),
                "sections": sections,
            }))
        }
        Parsed::ThirdWaypoints(p, o, wps) => {
            let mut out = Box::<JerkWaypointTrajectory>::default();
            plan_waypoints_jerk(
                &JerkWaypointProblem {
                    problem: *p,
                    waypoints: wps,
                },
                o,
                &mut out,
            )
            .map_err(|e| plan_error(&e))?;
            let k = out.waypoint_count();
            let sections: Vec<Value> = out
                .sections()
                .iter()
                .zip(out.section_start_times())
                .map(|(s, &t0)| with_start(third_value(s), t0))
                .collect();
            Ok(json!({
                "order": 3,
                "duration": out.duration(),
                "waypoint_times": out.section_start_times()[1..].to_vec(),
                "waypoint_velocities": rows(k, &|w| out.waypoint_velocity(w).map(<[f64]>::to_vec)),
                "waypoint_accelerations": rows(k, &|w| out.waypoint_acceleration(w).map(<[f64]>::to_vec)),
                "evaluations": out.evaluations(),
                "sections": sections,
            }))
        }
        _ => Err(input_error(
            "no_waypoints",
            "the problem has no waypoints".to_string(),
            json!({"field": "waypoints"}),
        )),
    }
}

/// `v` (an object) with `start_time` (s) added.
fn with_start(mut v: Value, t0: f64) -> Value {
    if let Value::Object(o) = &mut v {
        o.insert("start_time".into(), json!(t0));
    }
    v
}
