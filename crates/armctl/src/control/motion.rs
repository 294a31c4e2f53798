//! The plan a controller follows: second order (the paper's, acceleration-limited) or third
//! order (jerk-limited, when the controller is given jerk limits or a torque-rate limit).
//!
//! Both are sampled the same way, as the servo's reference (position rad, velocity rad/s,
//! acceleration rad/s²); a third-order plan's acceleration is continuous, so the feed-forward it
//! gives changes no faster than the plan's jerk allows.

use crate::plan::{AnyDofJerkTrajectory, AnyDofTrajectory, JointState};
use crate::MAX_DOF;

/// A controller's plan: [`AnyDofTrajectory`] (second order) or [`AnyDofJerkTrajectory`] (third
/// order). Holds are stationary second-order plans.
// Both are fixed-size plans of MAX_DOF joints, kept by value so that planning allocates nothing
// (the controller boxes its own once).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionPlan {
    /// Acceleration-limited (the paper's planner).
    Second(AnyDofTrajectory),
    /// Jerk-limited.
    Third(AnyDofJerkTrajectory),
}

impl Default for MotionPlan {
    fn default() -> Self {
        MotionPlan::Second(AnyDofTrajectory::default())
    }
}

impl MotionPlan {
    /// Every joint resting at `position` (rad), zero duration (second order).
    pub fn stationary(position: &[f64]) -> Self {
        MotionPlan::Second(AnyDofTrajectory::stationary(position))
    }
    /// 2 or 3.
    pub fn order(&self) -> u8 {
        match self {
            MotionPlan::Second(_) => 2,
            MotionPlan::Third(_) => 3,
        }
    }
    /// The second-order plan, if it is one.
    pub fn second(&self) -> Option<&AnyDofTrajectory> {
        match self {
            MotionPlan::Second(t) => Some(t),
            MotionPlan::Third(_) => None,
        }
    }
    /// The third-order plan, if it is one.
    pub fn third(&self) -> Option<&AnyDofJerkTrajectory> {
        match self {
            MotionPlan::Third(t) => Some(t),
            MotionPlan::Second(_) => None,
        }
    }
    /// Number of joints.
    pub fn dof(&self) -> usize {
        match self {
            MotionPlan::Second(t) => t.dof(),
            MotionPlan::Third(t) => t.dof(),
        }
    }
    /// Common duration (s).
    pub fn duration(&self) -> f64 {
        match self {
            MotionPlan::Second(t) => t.duration(),
            MotionPlan::Third(t) => t.duration(),
        }
    }
    /// Each joint's own minimum time (s).
    pub fn min_durations(&self) -> &[f64] {
        match self {
            MotionPlan::Second(t) => t.min_durations(),
            MotionPlan::Third(t) => t.min_durations(),
        }
    }
    /// Which joints gave up (part of) their final velocity (and, third order, acceleration).
    pub fn relaxed(&self) -> &[bool] {
        match self {
            MotionPlan::Second(t) => t.relaxed(),
            MotionPlan::Third(t) => t.relaxed(),
        }
    }
    /// Final position of `joint` (rad); `NaN` past the last joint.
    pub fn final_position(&self, joint: usize) -> f64 {
        match self {
            MotionPlan::Second(t) => t.final_position(joint),
            MotionPlan::Third(t) => t
                .profile(joint)
                .map_or(f64::NAN, |p| p.final_state().position),
        }
    }
    /// Final velocity of `joint` (rad/s): what it really ends with; `NaN` past the last joint.
    pub fn final_velocity(&self, joint: usize) -> f64 {
        match self {
            MotionPlan::Second(t) => t.final_velocity(joint),
            MotionPlan::Third(t) => t
                .profile(joint)
                .map_or(f64::NAN, |p| p.final_state().velocity),
        }
    }
    /// Final acceleration of `joint` (rad/s²): 0 in second order; `NaN` past the last joint.
    pub fn final_acceleration(&self, joint: usize) -> f64 {
        match self {
            MotionPlan::Second(t) => t.profile(joint).map_or(f64::NAN, |_| 0.0),
            MotionPlan::Third(t) => t
                .profile(joint)
                .map_or(f64::NAN, |p| p.final_state().acceleration),
        }
    }
    /// The state of every joint at `t` (s) into `out` (its first `dof` entries). Before the
    /// start: the start state; after the end: the final velocity (and acceleration) held.
    /// Bounded work, no allocation.
    pub fn at_into(&self, t: f64, out: &mut [JointState]) {
        match self {
            MotionPlan::Second(tr) => tr.at_into(t, out),
            MotionPlan::Third(tr) => {
                for (i, o) in out.iter_mut().enumerate().take(tr.dof()) {
                    if let Some(p) = tr.profile(i) {
                        let s = p.at(t);
                        *o = JointState {
                            position: s.position,
                            velocity: s.velocity,
                            acceleration: s.acceleration,
                        };
                    }
                }
            }
        }
    }
    /// The state of every joint at `t` (s); entries past `dof` are at rest at 0.
    pub fn at(&self, t: f64) -> [JointState; MAX_DOF] {
        let mut out = [JointState::default(); MAX_DOF];
        self.at_into(t, &mut out);
        out
    }
}

impl From<AnyDofTrajectory> for MotionPlan {
    fn from(t: AnyDofTrajectory) -> Self {
        MotionPlan::Second(t)
    }
}

impl From<AnyDofJerkTrajectory> for MotionPlan {
    fn from(t: AnyDofJerkTrajectory) -> Self {
        MotionPlan::Third(t)
    }
}
