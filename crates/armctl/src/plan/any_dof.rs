//! The planner with the joint count chosen at run time (up to [`MAX_DOF`]): what an arm loaded
//! from a URDF, the controller and the Python binding use. The same core as the const-generic
//! [`plan`](super::plan), run over the first `dof` entries only, so the same joints give the
//! same plan bit for bit; allocation-free.

use super::profile::JointState;
use super::step1::JointStep1;
use super::synchronization::{plan_core, Inputs, Outputs};
use super::{PlanError, PlanOptions, Profile, Trajectory};
use crate::MAX_DOF;

/// A planning problem for `dof` joints (1 ..= [`MAX_DOF`]); entries past `dof` are ignored.
/// Units as [`Problem`](super::Problem): rad, rad/s, rad/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnyDofProblem {
    /// Number of joints.
    pub dof: usize,
    /// Start positions (rad).
    pub position: [f64; MAX_DOF],
    /// Start velocities (rad/s); may exceed `max_velocity` (it is braked first).
    pub velocity: [f64; MAX_DOF],
    /// Target positions (rad).
    pub target_position: [f64; MAX_DOF],
    /// Target velocities (rad/s).
    pub target_velocity: [f64; MAX_DOF],
    /// Velocity limits (rad/s), positive.
    pub max_velocity: [f64; MAX_DOF],
    /// Acceleration limits (rad/s²), positive.
    pub max_acceleration: [f64; MAX_DOF],
    /// Lower position bounds (rad); `-inf` = unbounded.
    pub min_position: [f64; MAX_DOF],
    /// Upper position bounds (rad); `+inf` = unbounded.
    pub max_position: [f64; MAX_DOF],
    /// Per-direction lower velocity limits (rad/s), negative; `None`: −`max_velocity`
    /// (symmetric). See [`Problem::min_velocity`](super::Problem::min_velocity).
    pub min_velocity: Option<[f64; MAX_DOF]>,
    /// Per-direction lower acceleration limits (rad/s²), negative; `None`:
    /// −`max_acceleration` (symmetric). See
    /// [`Problem::min_acceleration`](super::Problem::min_acceleration).
    pub min_acceleration: Option<[f64; MAX_DOF]>,
}

impl AnyDofProblem {
    /// `dof` joints at rest at 0 rad with target 0 rad, unbounded positions and zero limits
    /// (which [`plan_any_dof`] refuses until they are set).
    pub fn new(dof: usize) -> Self {
        let z = [0.0; MAX_DOF];
        Self {
            dof,
            position: z,
            velocity: z,
            target_position: z,
            target_velocity: z,
            max_velocity: z,
            max_acceleration: z,
            min_position: [f64::NEG_INFINITY; MAX_DOF],
            max_position: [f64::INFINITY; MAX_DOF],
            min_velocity: None,
            min_acceleration: None,
        }
    }
}

/// A synchronised plan for a run-time number of joints; sample it with
/// [`AnyDofTrajectory::at`]. Accessors return one entry per joint. Two plans are equal when their
/// joint counts and their joints' results are (what lies past `dof` is not part of the plan).
#[derive(Debug, Clone, Copy)]
pub struct AnyDofTrajectory {
    dof: usize,
    inner: Trajectory<MAX_DOF>,
}

impl PartialEq for AnyDofTrajectory {
    fn eq(&self, other: &Self) -> bool {
        let n = self.dof;
        let (a, b) = (&self.inner, &other.inner);
        n == other.dof
            && a.duration == b.duration
            && a.extended == b.extended
            && a.profiles[..n] == b.profiles[..n]
            && a.min_durations[..n] == b.min_durations[..n]
            && a.blocked[..n] == b.blocked[..n]
            && a.relaxed[..n] == b.relaxed[..n]
            && a.daring[..n] == b.daring[..n]
            && a.overspeed[..n] == b.overspeed[..n]
    }
}

impl Default for AnyDofTrajectory {
    /// One joint at rest at 0 rad, zero duration: a slot for [`plan_any_dof_into`].
    fn default() -> Self {
        Self {
            dof: 1,
            inner: Trajectory::default(),
        }
    }
}

impl AnyDofTrajectory {
    /// Every joint of `dof` resting at `position` (rad), zero duration: what a controller holds
    /// before its first move. `dof` is clamped into 1 ..= [`MAX_DOF`]; extra positions are
    /// ignored, missing ones are 0.
    pub fn stationary(position: &[f64]) -> Self {
        let dof = position.len().clamp(1, MAX_DOF);
        let mut t = Self {
            dof,
            inner: Trajectory::default(),
        };
        for (i, p) in position.iter().take(dof).enumerate() {
            t.inner.profiles[i] = Profile::stationary(*p);
        }
        t
    }
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Common duration (s).
    pub fn duration(&self) -> f64 {
        self.inner.duration
    }
    /// Each joint's own minimum time (s), step one.
    pub fn min_durations(&self) -> &[f64] {
        &self.inner.min_durations[..self.dof]
    }
    /// Each joint's blocked interval (s, s), if it has one.
    pub fn blocked_intervals(&self) -> &[Option<(f64, f64)>] {
        &self.inner.blocked[..self.dof]
    }
    /// Which joints gave up (part of) their final velocity.
    pub fn relaxed(&self) -> &[bool] {
        &self.inner.relaxed[..self.dof]
    }
    /// Joints whose plan moves faster than `daring_fraction` of their velocity limit.
    pub fn daring_joints(&self) -> &[bool] {
        &self.inner.daring[..self.dof]
    }
    /// Joints faster than both their start and final velocities where
    /// [`PlanOptions::forbid_overspeed`] could not keep the band (all false with it off).
    pub fn overspeed_joints(&self) -> &[bool] {
        &self.inner.overspeed[..self.dof]
    }
    /// Whether any joint is daring.
    pub fn daring(&self) -> bool {
        self.daring_joints().iter().any(|&d| d)
    }
    /// Whether the time-to-go had to be lengthened beyond the slowest minimum time.
    pub fn extended(&self) -> bool {
        self.inner.extended
    }
    /// One joint's profile, `None` past the last joint.
    pub fn profile(&self, joint: usize) -> Option<&Profile> {
        (joint < self.dof).then(|| &self.inner.profiles[joint])
    }
    /// The joints' profiles.
    pub fn profiles(&self) -> &[Profile] {
        &self.inner.profiles[..self.dof]
    }
    /// Final position of `joint` (rad); `NaN` past the last joint.
    pub fn final_position(&self, joint: usize) -> f64 {
        self.profile(joint)
            .map_or(f64::NAN, Profile::final_position)
    }
    /// Final velocity of `joint` (rad/s): what it really ends with; `NaN` past the last joint.
    pub fn final_velocity(&self, joint: usize) -> f64 {
        self.profile(joint)
            .map_or(f64::NAN, Profile::final_velocity)
    }
    /// The state of every joint at `t` (s) into `out` (its first `dof` entries; a shorter `out`
    /// gets as many as it holds). Bounded work, no allocation.
    pub fn at_into(&self, t: f64, out: &mut [JointState]) {
        for (o, p) in out.iter_mut().zip(self.profiles()) {
            *o = p.at(t);
        }
    }
    /// The state of every joint at `t` (s); entries past `dof` are at rest at 0.
    pub fn at(&self, t: f64) -> [JointState; MAX_DOF] {
        let mut out = [JointState::default(); MAX_DOF];
        self.at_into(t, &mut out);
        out
    }
    /// [`AnyDofTrajectory::at_into`] for a time that must be a number: a NaN `t` (s) is refused
    /// with [`PlanError::NotFinite`] (quantity "time") and `out` is left alone.
    pub fn try_at_into(&self, t: f64, out: &mut [JointState]) -> Result<(), PlanError> {
        if t.is_nan() {
            return Err(PlanError::NotFinite {
                joint: 0,
                quantity: "time",
                value: t,
            });
        }
        self.at_into(t, out);
        Ok(())
    }
}

/// [`plan`](super::plan) for a run-time number of joints.
pub fn plan_any_dof(
    problem: &AnyDofProblem,
    options: &PlanOptions,
) -> Result<AnyDofTrajectory, PlanError> {
    let mut out = AnyDofTrajectory::default();
    plan_any_dof_into(problem, options, &mut out)?;
    Ok(out)
}

/// [`plan_any_dof`] into an existing trajectory (no copy). On error `out` holds no meaningful plan.
pub fn plan_any_dof_into(
    problem: &AnyDofProblem,
    options: &PlanOptions,
    out: &mut AnyDofTrajectory,
) -> Result<(), PlanError> {
    let n = problem.dof;
    if n == 0 {
        return Err(PlanError::NoJoints { joint: 0 });
    }
    if n > MAX_DOF {
        return Err(PlanError::TooManyJoints {
            joint: MAX_DOF,
            got: n,
            max: MAX_DOF,
        });
    }
    let input = Inputs {
        position: &problem.position[..n],
        velocity: &problem.velocity[..n],
        target_position: &problem.target_position[..n],
        target_velocity: &problem.target_velocity[..n],
        max_velocity: &problem.max_velocity[..n],
        max_acceleration: &problem.max_acceleration[..n],
        min_position: &problem.min_position[..n],
        max_position: &problem.max_position[..n],
        min_velocity: problem.min_velocity.as_ref().map(|m| &m[..n]),
        min_acceleration: problem.min_acceleration.as_ref().map(|m| &m[..n]),
    };
    let mut steps = [JointStep1::NONE; MAX_DOF];
    out.dof = n;
    let t = &mut out.inner;
    let outputs = Outputs {
        profiles: &mut t.profiles[..n],
        min_durations: &mut t.min_durations[..n],
        blocked: &mut t.blocked[..n],
        relaxed: &mut t.relaxed[..n],
        daring: &mut t.daring[..n],
        overspeed: &mut t.overspeed[..n],
        duration: &mut t.duration,
        extended: &mut t.extended,
    };
    plan_core(&input, options, &mut steps[..n], outputs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{plan, Problem};

    /// The run-time entry gives the const-generic planner's plan, bit for bit, and refuses joint
    /// counts outside 1 ..= MAX_DOF (catches a padding that leaks into the duration or a joint
    /// count that is not checked).
    #[test]
    fn same_plan_as_the_const_generic_entry() {
        let mut pr = Problem::<3>::rest_to_rest(
            [0.0, 0.1, -0.2],
            [0.5, -0.3, 0.4],
            [1.0, 0.8, 1.2],
            [2.0, 1.0, 3.0],
        );
        pr.velocity = [0.3, 0.0, -0.4];
        pr.target_velocity = [0.2, 0.0, 0.1];
        let want = plan(&pr, &PlanOptions::default()).unwrap();
        let mut d = AnyDofProblem::new(3);
        d.position[..3].copy_from_slice(&pr.position);
        d.velocity[..3].copy_from_slice(&pr.velocity);
        d.target_position[..3].copy_from_slice(&pr.target_position);
        d.target_velocity[..3].copy_from_slice(&pr.target_velocity);
        d.max_velocity[..3].copy_from_slice(&pr.max_velocity);
        d.max_acceleration[..3].copy_from_slice(&pr.max_acceleration);
        let got = plan_any_dof(&d, &PlanOptions::default()).unwrap();
        assert_eq!(got.dof(), 3);
        assert_eq!(got.duration().to_bits(), want.duration().to_bits());
        for j in 0..3 {
            assert_eq!(got.profile(j).unwrap(), want.profile(j));
            assert_eq!(got.relaxed()[j], want.relaxed()[j]);
        }
        assert!(got.profile(3).is_none());
        d.dof = 0;
        assert!(matches!(
            plan_any_dof(&d, &PlanOptions::default()),
            Err(PlanError::NoJoints { .. })
        ));
        d.dof = MAX_DOF + 1;
        assert!(matches!(
            plan_any_dof(&d, &PlanOptions::default()),
            Err(PlanError::TooManyJoints { .. })
        ));
        d.dof = 3;
        d.max_velocity[1] = 0.0;
        assert!(matches!(
            plan_any_dof(&d, &PlanOptions::default()),
            Err(PlanError::NonPositiveLimit { joint: 1, .. })
        ));
    }
}
