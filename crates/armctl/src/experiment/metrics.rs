//! How well a run went, judged on the plant's true state.
//!
//! A joint has **settled** at the first tick after which its drive shaft (the side its sensors
//! see: the rotor when they sit behind backlash) stays within `position` of its target and
//! below `velocity` in speed until the run ends; the run **completes** when every joint settles.
//! The link's own error is reported beside it: behind backlash it may rest anywhere in the gap.

use super::{Run, Tick};
use crate::control::EventKind;
use crate::sim::SensorSide;
use crate::MAX_DOF;

/// What counts as arrived.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Largest position error, rad.
    pub position: f64,
    /// Largest speed, rad/s.
    pub velocity: f64,
}

impl Default for Tolerance {
    /// 1 mrad and 0.01 rad/s: the controller's arrival tolerance
    /// ([`ARRIVAL_POSITION`](crate::control::ARRIVAL_POSITION),
    /// [`ARRIVAL_VELOCITY`](crate::control::ARRIVAL_VELOCITY)).
    fn default() -> Self {
        Self {
            position: crate::control::ARRIVAL_POSITION,
            velocity: crate::control::ARRIVAL_VELOCITY,
        }
    }
}

/// The outcome of one run towards one final target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Every joint settled.
    pub completed: bool,
    /// When each joint settled, s from the first tick (`None`: it did not).
    pub settle_time: [Option<f64>; MAX_DOF],
    /// When the last joint settled, s.
    pub completion_time: Option<f64>,
    /// Latest minus earliest settle time of the joints that move, s.
    pub arrival_spread: Option<f64>,
    /// Largest final error of a drive shaft (the sensed side), rad.
    pub final_error: f64,
    /// Largest final error of a link, rad.
    pub final_link_error: f64,
    /// Largest final speed of a drive shaft, rad/s.
    pub final_speed: f64,
    /// Largest integrated error the controller saw, rad.
    pub worst_tracking_error: f64,
    /// Largest excursion of a moving joint's shaft past its target, in its direction of travel,
    /// rad.
    pub overshoot: f64,
    /// Alarms and replans.
    pub alarms: usize,
    /// Replans.
    pub replans: usize,
    /// Largest per-tick change of a command at a tick that switched the reference and the tick
    /// after it, N·m.
    pub largest_switch_step: f64,
    /// Largest per-tick change of a command at any other tick, N·m.
    pub largest_ordinary_step: f64,
}

fn shaft(t: &Tick, side: SensorSide) -> (&[f64; MAX_DOF], &[f64; MAX_DOF]) {
    match side {
        SensorSide::Motor => (&t.motor_position, &t.motor_velocity),
        SensorSide::Link => (&t.link_position, &t.link_velocity),
    }
}

/// Judge `run` against `target` (rad), the final positions it should end at from `start`
/// (rad), with the sensors on `side`.
pub fn evaluate(
    run: &Run,
    start: &[f64],
    target: &[f64],
    side: SensorSide,
    tol: &Tolerance,
) -> Outcome {
    let n = run.dof;
    let t0 = run.ticks.first().map_or(0.0, |t| t.time);
    let mut settle = [None; MAX_DOF];
    for j in 0..n {
        let mut since = None;
        for t in run.ticks.iter().rev() {
            let (p, v) = shaft(t, side);
            if (p[j] - target[j]).abs() > tol.position || v[j].abs() > tol.velocity {
                break;
            }
            since = Some(t.time - t0);
        }
        settle[j] = since;
    }
    let completed = (0..n).all(|j| settle[j].is_some());
    let completion_time = if completed {
        (0..n).filter_map(|j| settle[j]).reduce(f64::max)
    } else {
        None
    };
    let moving: Vec<usize> = (0..n)
        .filter(|&j| (target[j] - start[j]).abs() > tol.position)
        .collect();
    let arrival_spread = if completed && !moving.is_empty() {
        let ts: Vec<f64> = moving.iter().filter_map(|&j| settle[j]).collect();
        Some(
            ts.iter().cloned().fold(f64::MIN, f64::max)
                - ts.iter().cloned().fold(f64::MAX, f64::min),
        )
    } else {
        None
    };
    let (mut final_error, mut final_link_error, mut final_speed) = (0.0f64, 0.0f64, 0.0f64);
    if let Some(last) = run.ticks.last() {
        let (p, v) = shaft(last, side);
        for j in 0..n {
            final_error = final_error.max((p[j] - target[j]).abs());
            final_link_error = final_link_error.max((last.link_position[j] - target[j]).abs());
            final_speed = final_speed.max(v[j].abs());
        }
    }
    let mut worst = 0.0f64;
    let mut overshoot = 0.0f64;
    for t in &run.ticks {
        let (p, _) = shaft(t, side);
        for j in 0..n {
            worst = worst.max(t.integrated_error[j].abs());
        }
        for &j in &moving {
            let dir = (target[j] - start[j]).signum();
            overshoot = overshoot.max(dir * (p[j] - target[j]));
        }
    }
    let (mut sw, mut ord) = (0.0f64, 0.0f64);
    for k in 1..run.ticks.len() {
        let (a, b) = (&run.ticks[k - 1], &run.ticks[k]);
        let switch = b.switched || a.switched;
        for j in 0..n {
            let d = (b.command[j] - a.command[j]).abs();
            if switch {
                sw = sw.max(d);
            } else {
                ord = ord.max(d);
            }
        }
    }
    let alarms = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Alarm { .. }))
        .count();
    let replans = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Replan { .. }))
        .count();
    Outcome {
        completed,
        settle_time: settle,
        completion_time,
        arrival_spread,
        final_error,
        final_link_error,
        final_speed,
        worst_tracking_error: worst,
        overshoot,
        alarms,
        replans,
        largest_switch_step: sw,
        largest_ordinary_step: ord,
    }
}
