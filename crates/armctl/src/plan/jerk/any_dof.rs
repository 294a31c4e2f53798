//! The third-order planner with the joint count chosen at run time (up to [`MAX_DOF`]): what
//! the Python binding and the command line use. The same core as [`plan_jerk`](super::plan_jerk)
//! over the first `dof` entries, so the same joints give the same plan bit for bit.

use super::joint::Lim3;
use super::{plan_core, JerkCoreOut, JerkOptions, JerkProfile, JerkState, JerkTrajectory, Joint3};
use crate::plan::PlanError;
use crate::MAX_DOF;

/// A third-order problem for `dof` joints (1 ..= [`MAX_DOF`]); entries past `dof` are ignored.
/// Units as [`JerkProblem`](super::JerkProblem): rad, rad/s, rad/s², rad/s³.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnyDofJerkProblem {
    /// Number of joints.
    pub dof: usize,
    /// Start positions (rad).
    pub position: [f64; MAX_DOF],
    /// Start velocities (rad/s).
    pub velocity: [f64; MAX_DOF],
    /// Start accelerations (rad/s²).
    pub acceleration: [f64; MAX_DOF],
    /// Target positions (rad).
    pub target_position: [f64; MAX_DOF],
    /// Target velocities (rad/s).
    pub target_velocity: [f64; MAX_DOF],
    /// Target accelerations (rad/s²).
    pub target_acceleration: [f64; MAX_DOF],
    /// Velocity limits (rad/s), positive.
    pub max_velocity: [f64; MAX_DOF],
    /// Acceleration limits (rad/s²), positive.
    pub max_acceleration: [f64; MAX_DOF],
    /// Jerk limits (rad/s³), positive.
    pub max_jerk: [f64; MAX_DOF],
    /// Lower velocity limits (rad/s), negative; `None`: −`max_velocity`.
    pub min_velocity: Option<[f64; MAX_DOF]>,
    /// Lower acceleration limits (rad/s²), negative; `None`: −`max_acceleration`.
    pub min_acceleration: Option<[f64; MAX_DOF]>,
    /// Lower position bounds (rad); `-inf` = unbounded.
    pub min_position: [f64; MAX_DOF],
    /// Upper position bounds (rad); `+inf` = unbounded.
    pub max_position: [f64; MAX_DOF],
}

impl AnyDofJerkProblem {
    /// `dof` joints at rest at 0 rad with target 0 rad, unbounded positions and zero limits
    /// (which [`plan_jerk_any_dof`] refuses until they are set).
    pub fn new(dof: usize) -> Self {
        let z = [0.0; MAX_DOF];
        Self {
            dof,
            position: z,
            velocity: z,
            acceleration: z,
            target_position: z,
            target_velocity: z,
            target_acceleration: z,
            max_velocity: z,
            max_acceleration: z,
            max_jerk: z,
            min_velocity: None,
            min_acceleration: None,
            min_position: [f64::NEG_INFINITY; MAX_DOF],
            max_position: [f64::INFINITY; MAX_DOF],
        }
    }
}

/// A third-order plan for a run-time number of joints. Accessors return one entry per joint.
#[derive(Debug, Clone, Copy, Default)]
pub struct AnyDofJerkTrajectory {
    dof: usize,
    inner: JerkTrajectory<MAX_DOF>,
}

/// Two plans are equal when their joint counts and their joints' results are (what lies past
/// `dof` is not part of the plan).
impl PartialEq for AnyDofJerkTrajectory {
    fn eq(&self, other: &Self) -> bool {
        let n = self.dof();
        n == other.dof()
            && self.duration() == other.duration()
            && self.extended() == other.extended()
            && self.phase_synchronized() == other.phase_synchronized()
            && self.min_durations() == other.min_durations()
            && self.relaxed() == other.relaxed()
            && self.blocked_intervals() == other.blocked_intervals()
            && (0..n).all(|i| self.profile(i) == other.profile(i))
    }
}

impl AnyDofJerkTrajectory {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Common duration (s).
    pub fn duration(&self) -> f64 {
        self.inner.duration
    }
    /// Each joint's own minimum time (s).
    pub fn min_durations(&self) -> &[f64] {
        &self.inner.min_durations[..self.dof]
    }
    /// Each joint's blocked intervals (s, s).
    pub fn blocked_intervals(&self) -> &[[Option<(f64, f64)>; 2]] {
        &self.inner.blocked[..self.dof]
    }
    /// Which joints gave up part of their final velocity and acceleration.
    pub fn relaxed(&self) -> &[bool] {
        &self.inner.relaxed[..self.dof]
    }
    /// Whether the paper's policy took a duration beyond the slowest minimum time.
    pub fn extended(&self) -> bool {
        self.inner.extended
    }
    /// Whether the plan is phase-synchronised (every joint on the straight line from its start
    /// to its target; see [`JerkOptions::phase`]).
    pub fn phase_synchronized(&self) -> bool {
        self.inner.phase
    }
    /// One joint's profile; `None` past `dof`.
    pub fn profile(&self, joint: usize) -> Option<&JerkProfile> {
        self.inner.profiles[..self.dof].get(joint)
    }
    /// The state of every joint at time `t` (s) into `out` (its first `dof` entries); see
    /// [`JerkProfile::at`]. A NaN time is refused with [`PlanError::NotFinite`].
    pub fn try_at_into(&self, t: f64, out: &mut [JerkState]) -> Result<(), PlanError> {
        if t.is_nan() {
            return Err(PlanError::NotFinite {
                joint: 0,
                quantity: "time",
                value: t,
            });
        }
        for (o, p) in out.iter_mut().zip(&self.inner.profiles[..self.dof]) {
            *o = p.at(t);
        }
        Ok(())
    }
}

/// [`plan_jerk`](super::plan_jerk) for `problem.dof` joints into `out`. Allocates nothing.
pub fn plan_jerk_any_dof_into(
    problem: &AnyDofJerkProblem,
    options: &JerkOptions,
    out: &mut AnyDofJerkTrajectory,
) -> Result<(), PlanError> {
    let p = problem;
    if p.dof > MAX_DOF {
        return Err(PlanError::TooManyJoints {
            joint: MAX_DOF,
            max: MAX_DOF,
            got: p.dof,
        });
    }
    let mut xs = [Joint3::PLACEHOLDER; MAX_DOF];
    for i in 0..p.dof {
        xs[i] = Joint3 {
            p0: p.position[i],
            v0: p.velocity[i],
            a0: p.acceleration[i],
            pf: p.target_position[i],
            vf: p.target_velocity[i],
            af: p.target_acceleration[i],
            lim: Lim3 {
                vmax: p.max_velocity[i],
                vmin: p.min_velocity.map_or(-p.max_velocity[i], |m| m[i]),
                amax: p.max_acceleration[i],
                amin: p.min_acceleration.map_or(-p.max_acceleration[i], |m| m[i]),
                j: p.max_jerk[i],
            },
            pmin: p.min_position[i],
            pmax: p.max_position[i],
        };
    }
    out.dof = p.dof;
    let tr = &mut out.inner;
    let mut o = JerkCoreOut {
        profiles: &mut tr.profiles,
        min_durations: &mut tr.min_durations,
        blocked: &mut tr.blocked,
        relaxed: &mut tr.relaxed,
        duration: &mut tr.duration,
        extended: &mut tr.extended,
        phase: &mut tr.phase,
    };
    plan_core(&xs[..p.dof], options, &mut o)
}

/// [`plan_jerk_any_dof_into`], the trajectory returned.
pub fn plan_jerk_any_dof(
    problem: &AnyDofJerkProblem,
    options: &JerkOptions,
) -> Result<AnyDofJerkTrajectory, PlanError> {
    let mut out = AnyDofJerkTrajectory::default();
    plan_jerk_any_dof_into(problem, options, &mut out)?;
    Ok(out)
}
