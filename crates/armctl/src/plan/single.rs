//! The one-joint entries: a joint's minimum-time profile, and its profile of a given duration
//! (exact, or under the paper's rule).

use super::error::PlanError;
use super::profile::{Profile, Select};
use super::step1::{joint_step1, min_time, JointStep1};
use super::synchronization::{exact_joint, min_time_joint, paper_joint, with_brake};
use super::validation::{finite, validate, JointInput};
use super::{FixedTimeOutcome, Shape};

/// One joint's velocity and acceleration limits, per direction: the velocity stays in
/// [`min_velocity`, `max_velocity`] (rad/s) and the acceleration in [`min_acceleration`,
/// `max_acceleration`] (rad/s²); each minimum negative, each maximum positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest velocity (rad/s), negative.
    pub min_velocity: f64,
    /// Highest velocity (rad/s), positive.
    pub max_velocity: f64,
    /// Lowest acceleration (rad/s²), negative.
    pub min_acceleration: f64,
    /// Highest acceleration (rad/s²), positive.
    pub max_acceleration: f64,
}

impl JointLimits {
    /// The same limits both ways: |v| ≤ `max_velocity` (rad/s), |a| ≤ `max_acceleration`
    /// (rad/s²).
    pub fn symmetric(max_velocity: f64, max_acceleration: f64) -> Self {
        Self {
            min_velocity: -max_velocity,
            max_velocity,
            min_acceleration: -max_acceleration,
            max_acceleration,
        }
    }
}

fn single_input(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    l: &JointLimits,
) -> Result<(JointInput, JointStep1), PlanError> {
    let j = JointInput {
        p0,
        v0,
        pf,
        vf,
        vm: l.max_velocity,
        a: l.max_acceleration,
        vmin: l.min_velocity,
        amin: l.min_acceleration,
    };
    validate(0, &j, f64::NEG_INFINITY, f64::INFINITY, false)?;
    let s = joint_step1(0, &j)?;
    Ok((j, s))
}

/// Minimum-time profile of one joint from (`p0` rad, `v0` rad/s) to (`pf` rad, `vf` rad/s) with
/// |v| ≤ `vmax` (rad/s) and |a| ≤ `amax` (rad/s²). A start speed above `vmax` is braked first.
/// Errors name joint 0.
pub fn min_time_profile(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vmax: f64,
    amax: f64,
) -> Result<Profile, PlanError> {
    let (j, s) = single_input(p0, v0, pf, vf, &JointLimits::symmetric(vmax, amax))?;
    Ok(with_brake(
        min_time(s.brake.p, s.brake.v, pf, vf, &s.inner, amax),
        &j,
        &s.brake,
    ))
}

/// [`min_time_profile`] with per-direction limits (a start velocity outside
/// [`min_velocity`, `max_velocity`] is braked first, at the acceleration limit of the braking
/// sign). Positions rad, velocities rad/s. Errors name joint 0.
pub fn min_time_profile_limits(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    limits: &JointLimits,
) -> Result<Profile, PlanError> {
    let (j, s) = single_input(p0, v0, pf, vf, limits)?;
    Ok(min_time_joint(&j, &s))
}

/// Profile of one joint that arrives exactly at (`pf` rad, `vf` rad/s) after `duration` s, in
/// the given shape. Errors with [`PlanError::InfeasibleDuration`] when the duration is shorter
/// than the minimum or inside the blocked interval.
#[allow(clippy::too_many_arguments)]
pub fn fixed_time_profile(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vmax: f64,
    amax: f64,
    duration: f64,
    shape: Shape,
) -> Result<Profile, PlanError> {
    fixed_time_profile_limits(
        p0,
        v0,
        pf,
        vf,
        &JointLimits::symmetric(vmax, amax),
        duration,
        shape,
    )
}

/// [`fixed_time_profile`] with per-direction limits: arrives exactly at (`pf` rad, `vf` rad/s)
/// after `duration` s.
pub fn fixed_time_profile_limits(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    limits: &JointLimits,
    duration: f64,
    shape: Shape,
) -> Result<Profile, PlanError> {
    finite(0, "duration", duration)?;
    let (j, s) = single_input(p0, v0, pf, vf, limits)?;
    let cap = if j.symmetric() { j.vm } else { f64::INFINITY };
    let err = PlanError::InfeasibleDuration {
        joint: 0,
        value: duration,
        bound: s.t_min,
    };
    let tol = 1e-12 * s.t_min;
    if duration < s.t_min - tol
        || s.blocked
            .is_some_and(|(lo, hi)| duration > lo + tol && duration < hi - tol)
    {
        return Err(err);
    }
    let mut out = Profile::default();
    if exact_joint(&j, &s, duration.fmax(s.t_min), shape, cap, &mut out) {
        Ok(out)
    } else {
        Err(err)
    }
}

/// Profile of one joint that arrives at `pf` (rad) after `duration` s under the paper's rule:
/// with `vf` (rad/s) if it can without reversing, else with the highest final speed that lets it
/// arrive on time. Errors when `duration` is below the minimum or the joint cannot be at `pf`
/// then with any final velocity.
#[allow(clippy::too_many_arguments)]
pub fn fixed_time_profile_relaxed(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vmax: f64,
    amax: f64,
    duration: f64,
    shape: Shape,
) -> Result<FixedTimeOutcome, PlanError> {
    fixed_time_profile_relaxed_limits(
        p0,
        v0,
        pf,
        vf,
        &JointLimits::symmetric(vmax, amax),
        duration,
        shape,
    )
}

/// [`fixed_time_profile_relaxed`] with per-direction limits: arrives at `pf` (rad) after
/// `duration` s under the paper's rule.
pub fn fixed_time_profile_relaxed_limits(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    limits: &JointLimits,
    duration: f64,
    shape: Shape,
) -> Result<FixedTimeOutcome, PlanError> {
    finite(0, "duration", duration)?;
    let (j, s) = single_input(p0, v0, pf, vf, limits)?;
    let cap = if j.symmetric() { j.vm } else { f64::INFINITY };
    let err = PlanError::InfeasibleDuration {
        joint: 0,
        value: duration,
        bound: s.t_min,
    };
    if duration < s.t_min * (1.0 - 1e-12) {
        return Err(err);
    }
    let mut profile = Profile::default();
    let relaxed =
        paper_joint(&j, &s, duration.fmax(s.t_min), shape, cap, &mut profile).ok_or(err)?;
    Ok(FixedTimeOutcome {
        final_velocity: profile.final_velocity(),
        profile,
        relaxed,
    })
}
