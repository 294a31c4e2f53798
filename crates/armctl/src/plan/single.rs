//! The one-joint entries: a joint's minimum-time profile, and its profile of a given duration
//! (exact, or under the paper's rule).

use super::error::PlanError;
use super::profile::{Profile, Select};
use super::step1::{joint_step1, min_time, JointStep1};
use super::synchronization::{exact_joint, paper_joint, with_brake};
use super::validation::{finite, validate, JointInput};
use super::{FixedTimeOutcome, Shape};

fn single_input(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vmax: f64,
    amax: f64,
) -> Result<(JointInput, JointStep1), PlanError> {
    let j = JointInput {
        p0,
        v0,
        pf,
        vf,
        vm: vmax,
        a: amax,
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
    let (j, s) = single_input(p0, v0, pf, vf, vmax, amax)?;
    Ok(with_brake(
        min_time(s.brake.p, s.brake.v, pf, vf, &s.inner, amax),
        &j,
        &s.brake,
    ))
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
    finite(0, "duration", duration)?;
    let (j, s) = single_input(p0, v0, pf, vf, vmax, amax)?;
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
    if exact_joint(&j, &s, duration.fmax(s.t_min), shape, vmax, &mut out) {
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
    finite(0, "duration", duration)?;
    let (j, s) = single_input(p0, v0, pf, vf, vmax, amax)?;
    let err = PlanError::InfeasibleDuration {
        joint: 0,
        value: duration,
        bound: s.t_min,
    };
    if duration < s.t_min * (1.0 - 1e-12) {
        return Err(err);
    }
    let mut profile = Profile::default();
    let relaxed = paper_joint(&j, &s, duration.fmax(s.t_min), shape, vmax, &mut profile).ok_or(err)?;
    Ok(FixedTimeOutcome {
        final_velocity: profile.final_velocity(),
        profile,
        relaxed,
    })
}
