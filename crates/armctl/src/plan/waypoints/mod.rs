//! Waypoints: one movement from a start state through a sequence of intermediate positions to a
//! target state, each waypoint passed exactly: in second order (acceleration-limited,
//! [`plan_waypoints`]) and in third (jerk-limited, [`plan_waypoints_jerk`]: the sections are
//! exact third-order plans, the acceleration continuous across the waypoints, and the
//! pass-through accelerations are chosen too — after each joint's velocity at a waypoint, its
//! acceleration there by the same one-variable search over its acceleration range).
//!
//! The movement is cut at the waypoints into *sections*, each an [`Exact`](super::Synchronization::Exact)
//! plan of the run-time joint count ([`plan_any_dof`]) from one waypoint to the next, the end
//! velocity of one section the start velocity of the next. So the trajectory is continuous in
//! position and velocity (the acceleration steps, as at every corner of a second-order plan),
//! every joint is at every waypoint at the same instant — the section boundary — and the final
//! state is the target exactly. Sections are planned with illogical calls allowed (a joint
//! may overshoot a waypoint and come back) and the problem's position bounds kept.
//!
//! # Choosing the pass-through velocities
//!
//! A waypoint with [`Waypoint::velocity`] set is passed with that velocity. Elsewhere the planner
//! chooses each joint's velocity (rad/s, within [`min_velocity`, `max_velocity`]) for the least
//! total time. The total is the sum of the sections' durations and a waypoint's velocities enter
//! only the two sections beside it, so one joint's velocity at one waypoint is a search of one
//! variable over two planner calls an evaluation:
//!
//! 1. Three guesses, the shortest kept: every joint at rest at every waypoint (always
//!    plannable where the waypoints are inside the bounds: stopping at each); the largest speed
//!    from which a joint that keeps its direction on both sides can still accelerate from rest
//!    within the section before and stop within the section after (√(2·a·d), its velocity limit
//!    at most; 0 where it reverses or stands); that speed capped at the sum of the mean speeds
//!    of the two neighbouring sections of the at-rest plan (what suits a joint that another one
//!    governs).
//! 2. Coordinate descent: for each waypoint and joint in turn, a grid of [`GRID`] + 1
//!    velocities over the joint's velocity range — cut to ±√(v² + 2·a·d) with v a neighbour's
//!    velocity and d the distance to it (a the larger acceleration limit): beyond it a section
//!    must add motion to build up the speed — and rest, then [`GOLDEN_STEPS`] golden-section
//!    steps in the bracket around the best grid point; after the joints of a waypoint, the same
//!    search over one factor (0 to 4, within the limits) scaling all its velocities together.
//!    A change is kept only if it shortens the total. Up to [`WaypointOptions::sweeps`] sweeps
//!    (at most [`MAX_SWEEPS`]), stopping early when a sweep gains nothing.
//! 3. [`RANDOM_STEPS`] random steps per free waypoint of all its velocities at once (from a
//!    fixed pseudo-random sequence, step width adapted to success), kept where they shorten
//!    the total — a section governed by several joints is shortened only by moving them
//!    together — then step 2 again if they gained anything.
//!
//! A velocity whose section the planner refuses (a bound it would leave, say) counts as
//! infinitely slow, so the result is always a plan that was actually made, never slower than
//! stopping at each waypoint, and the work is bounded: at most about
//! `2 · waypoints · (2 · sweeps · (joints + 1) · (GRID + 4 + GOLDEN_STEPS) + RANDOM_STEPS)`
//! planner calls (each about a microsecond; BENCHMARKS.md gives the measured times). It is a
//! local search: section durations are maxima over joints with blocked intervals, so the total
//! is neither smooth nor convex in the velocities and nothing proves the optimum global;
//! BENCHMARKS.md reports the gap to an independent random-restart search. The same input gives
//! the same plan bit for bit. Only the exact policy is offered: the paper's policy may relax a
//! section's final velocity, which would break the chain at the next waypoint.
//!
//! # Storage
//!
//! [`WaypointTrajectory`] holds up to [`MAX_WAYPOINTS`] waypoints (so [`MAX_SECTIONS`]
//! sections) in fixed arrays: [`plan_waypoints`] allocates nothing and can run in a control
//! loop's thread (a Vec of sections would be smaller for short chains, but would allocate on
//! every replan). The price is size (about 105 KB: 33 sections of 12 joints): keep one and
//! plan into it, or box it.

// NaN-aware comparisons (`!(x >= lo)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::any_dof::{plan_any_dof_into, AnyDofProblem, AnyDofTrajectory};
use super::jerk::JerkProfile;
use super::jerk::{
    plan_jerk_any_dof_into, AnyDofJerkProblem, AnyDofJerkTrajectory, JerkOptions, JerkState,
};
use super::profile::JointState;
use super::{PlanError, PlanOptions, Shape, Synchronization};
use crate::MAX_DOF;

/// The most intermediate waypoints one plan takes.
pub const MAX_WAYPOINTS: usize = 32;
/// The most sections a waypoint plan has (one more than its waypoints).
pub const MAX_SECTIONS: usize = MAX_WAYPOINTS + 1;
/// The most coordinate-descent sweeps [`plan_waypoints`] makes, whatever
/// [`WaypointOptions::sweeps`] asks.
pub const MAX_SWEEPS: usize = 8;
/// Intervals of the coarse grid over a joint's velocity range in each one-variable search.
pub const GRID: usize = 8;
/// Golden-section steps refining each one-variable search.
pub const GOLDEN_STEPS: usize = 16;
/// Random whole-waypoint steps per free waypoint after the first descent.
pub const RANDOM_STEPS: usize = 64;

/// One intermediate waypoint: positions (rad) of the first `dof` joints, and optionally the
/// velocities (rad/s) to pass them with (`None`: chosen by the planner).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Positions (rad); entries past the problem's `dof` are ignored.
    pub position: [f64; MAX_DOF],
    /// Fixed pass-through velocities (rad/s), within [`min_velocity`, `max_velocity`]; `None`:
    /// chosen for the least total time.
    pub velocity: Option<[f64; MAX_DOF]>,
}

impl Waypoint {
    /// A waypoint at `position` (rad; up to [`MAX_DOF`] entries, missing ones 0) whose
    /// velocities the planner chooses.
    pub fn new(position: &[f64]) -> Self {
        let mut p = [0.0; MAX_DOF];
        for (d, s) in p.iter_mut().zip(position) {
            *d = *s;
        }
        Self {
            position: p,
            velocity: None,
        }
    }

    /// Waypoint number `index` of a `dof`-joint problem from slices (what a binding gets): each
    /// must have exactly `dof` entries, else [`PlanError::WaypointLength`] naming the waypoint,
    /// the quantity and the first missing or extra joint.
    pub fn from_slices(
        index: usize,
        dof: usize,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<Self, PlanError> {
        let check = |quantity, got: usize| {
            if got == dof && dof <= MAX_DOF {
                Ok(())
            } else {
                Err(PlanError::WaypointLength {
                    joint: got.min(dof),
                    waypoint: index,
                    quantity,
                    got,
                    expected: dof,
                })
            }
        };
        check("position", position.len())?;
        let mut w = Self::new(position);
        if let Some(v) = velocity {
            check("velocity", v.len())?;
            let mut a = [0.0; MAX_DOF];
            a[..dof].copy_from_slice(v);
            w.velocity = Some(a);
        }
        Ok(w)
    }
}

/// A waypoint problem: `problem` holds the start state (`position`, `velocity`), the final
/// target (`target_position`, `target_velocity`), the limits (per direction where set) and the
/// position bounds, for `problem.dof` joints; `waypoints` are passed in order between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaypointProblem<'a> {
    /// Start, target, limits and bounds (units as [`AnyDofProblem`]: rad, rad/s, rad/s²).
    pub problem: AnyDofProblem,
    /// Intermediate waypoints, at most [`MAX_WAYPOINTS`] (none: a single exact plan).
    pub waypoints: &'a [Waypoint],
}

/// Options of [`plan_waypoints`]. The sections are always planned with
/// [`Synchronization::Exact`] and illogical calls allowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaypointOptions {
    /// Velocity shape of every section (default [`Shape::Spread`]); it changes no duration.
    pub shape: Shape,
    /// As [`PlanOptions::daring_fraction`] (dimensionless, default 0.8).
    pub daring_fraction: f64,
    /// As [`PlanOptions::forbid_overspeed`] (default false); it changes no duration.
    pub forbid_overspeed: bool,
    /// Coordinate-descent sweeps over the free pass-through velocities (default 4, at most
    /// [`MAX_SWEEPS`]; 0 keeps the best of the starting guesses).
    pub sweeps: usize,
}

impl Default for WaypointOptions {
    fn default() -> Self {
        Self {
            shape: Shape::Spread,
            daring_fraction: 0.8,
            forbid_overspeed: false,
            sweeps: 4,
        }
    }
}

impl WaypointOptions {
    /// The options every section is planned with.
    pub fn section_options(&self) -> PlanOptions {
        PlanOptions {
            synchronization: Synchronization::Exact,
            shape: self.shape,
            daring_fraction: self.daring_fraction,
            reject_illogical: false,
            forbid_overspeed: self.forbid_overspeed,
        }
    }
}

/// A movement through waypoints: its sections (each a [`AnyDofTrajectory`]) with their start
/// times, and the pass-through velocities. Sample it with [`WaypointTrajectory::at`].
#[derive(Debug, Clone, Copy)]
pub struct WaypointTrajectory {
    dof: usize,
    sections: usize,
    plans: [AnyDofTrajectory; MAX_SECTIONS],
    /// start time of each section and, last, the total duration (s)
    starts: [f64; MAX_SECTIONS + 1],
    velocities: [[f64; MAX_DOF]; MAX_WAYPOINTS],
    evaluations: usize,
}

impl Default for WaypointTrajectory {
    /// One joint at rest at 0 rad, one empty section: a slot for [`plan_waypoints`].
    fn default() -> Self {
        Self {
            dof: 1,
            sections: 1,
            plans: [AnyDofTrajectory::default(); MAX_SECTIONS],
            starts: [0.0; MAX_SECTIONS + 1],
            velocities: [[0.0; MAX_DOF]; MAX_WAYPOINTS],
            evaluations: 0,
        }
    }
}

impl PartialEq for WaypointTrajectory {
    fn eq(&self, o: &Self) -> bool {
        let (n, s) = (self.dof, self.sections);
        n == o.dof
            && s == o.sections
            && self.plans[..s] == o.plans[..s]
            && self.starts[..=s] == o.starts[..=s]
            && (0..s - 1).all(|k| self.velocities[k][..n] == o.velocities[k][..n])
    }
}

impl WaypointTrajectory {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.starts[self.sections]
    }
    /// The sections, in order: section k runs from waypoint k − 1 (the start for k = 0) to
    /// waypoint k (the target for the last), its own time from 0.
    pub fn sections(&self) -> &[AnyDofTrajectory] {
        &self.plans[..self.sections]
    }
    /// When each section starts (s from the start of the movement).
    pub fn section_start_times(&self) -> &[f64] {
        &self.starts[..self.sections]
    }
    /// Number of intermediate waypoints.
    pub fn waypoint_count(&self) -> usize {
        self.sections - 1
    }
    /// When waypoint `k` is passed (s); `None` past the last waypoint.
    pub fn waypoint_time(&self, k: usize) -> Option<f64> {
        (k + 1 < self.sections).then(|| self.starts[k + 1])
    }
    /// The velocities (rad/s, one per joint) waypoint `k` is passed with: given or chosen.
    /// `None` past the last waypoint.
    pub fn waypoint_velocity(&self, k: usize) -> Option<&[f64]> {
        (k + 1 < self.sections).then(|| &self.velocities[k][..self.dof])
    }
    /// Planner calls the choice of the pass-through velocities made (a measure of its work).
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
    /// The section running at `t` (s): the last that starts at or before `t`; 0 before the
    /// start or for a NaN time.
    pub fn section_at(&self, t: f64) -> usize {
        // sections() start times are non-decreasing: binary search for the last start ≤ t
        let starts = &self.starts[..self.sections];
        if !(t >= 0.0) {
            return 0;
        }
        starts.partition_point(|&s| s <= t).saturating_sub(1)
    }
    /// The state of every joint at `t` (s) into `out` (its first `dof` entries). Before 0: the
    /// start state; after the end: the final velocity continued with zero acceleration; a NaN
    /// time gives the start state (as [`AnyDofTrajectory::at_into`]). Bounded work, no allocation.
    pub fn at_into(&self, t: f64, out: &mut [JointState]) {
        let k = self.section_at(t);
        self.plans[k].at_into(t - self.starts[k], out);
    }
    /// The state of every joint at `t` (s); entries past `dof` are at rest at 0.
    pub fn at(&self, t: f64) -> [JointState; MAX_DOF] {
        let mut out = [JointState::default(); MAX_DOF];
        self.at_into(t, &mut out);
        out
    }
}

/// How a chain's sections are planned: second order, or third (the jerk limits in `problem`,
/// whose start and target accelerations are the chain's ends). Kept by value: planning through
/// waypoints allocates nothing.
#[allow(clippy::large_enum_variant)]
enum Sections {
    Second {
        options: PlanOptions,
        scratch: AnyDofTrajectory,
    },
    Third {
        problem: AnyDofJerkProblem,
        options: JerkOptions,
        scratch: AnyDofJerkTrajectory,
    },
}

/// A third-order waypoint problem: `problem` holds the start state (position, velocity,
/// acceleration), the final target (position, velocity, acceleration), the velocity,
/// acceleration and jerk limits (per direction where set) and the position bounds; `waypoints`
/// are passed in order between them (a fixed [`Waypoint::velocity`] is kept, the
/// pass-through accelerations are always chosen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkWaypointProblem<'a> {
    /// Start, target, limits and bounds (units as [`AnyDofJerkProblem`]: rad, rad/s, rad/s², rad/s³).
    pub problem: AnyDofJerkProblem,
    /// Intermediate waypoints, at most [`MAX_WAYPOINTS`].
    pub waypoints: &'a [Waypoint],
}

/// A third-order movement through waypoints: its sections (each a [`AnyDofJerkTrajectory`],
/// exactly synchronised), their start times, and the pass-through velocities and
/// accelerations. The acceleration is continuous across every waypoint (each section starts
/// with the acceleration the one before ends with). About 330 KB: box it, or keep one.
#[derive(Debug, Clone, Copy)]
pub struct JerkWaypointTrajectory {
    dof: usize,
    sections: usize,
    plans: [AnyDofJerkTrajectory; MAX_SECTIONS],
    starts: [f64; MAX_SECTIONS + 1],
    velocities: [[f64; MAX_DOF]; MAX_WAYPOINTS],
    accelerations: [[f64; MAX_DOF]; MAX_WAYPOINTS],
    evaluations: usize,
}

impl Default for JerkWaypointTrajectory {
    /// One joint at rest at 0 rad, one empty section: a slot for [`plan_waypoints_jerk`].
    fn default() -> Self {
        Self {
            dof: 1,
            sections: 1,
            plans: [AnyDofJerkTrajectory::default(); MAX_SECTIONS],
            starts: [0.0; MAX_SECTIONS + 1],
            velocities: [[0.0; MAX_DOF]; MAX_WAYPOINTS],
            accelerations: [[0.0; MAX_DOF]; MAX_WAYPOINTS],
            evaluations: 0,
        }
    }
}

impl JerkWaypointTrajectory {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.starts[self.sections]
    }
    /// The sections in order (section k from waypoint k − 1, the start for k = 0, to waypoint
    /// k, the target for the last), each in its own time from 0.
    pub fn sections(&self) -> &[AnyDofJerkTrajectory] {
        &self.plans[..self.sections]
    }
    /// When each section starts (s from the start of the movement).
    pub fn section_start_times(&self) -> &[f64] {
        &self.starts[..self.sections]
    }
    /// Number of intermediate waypoints.
    pub fn waypoint_count(&self) -> usize {
        self.sections - 1
    }
    /// When waypoint `k` is passed (s); `None` past the last waypoint.
    pub fn waypoint_time(&self, k: usize) -> Option<f64> {
        (k + 1 < self.sections).then(|| self.starts[k + 1])
    }
    /// The velocities (rad/s) waypoint `k` is passed with; `None` past the last waypoint.
    pub fn waypoint_velocity(&self, k: usize) -> Option<&[f64]> {
        (k + 1 < self.sections).then(|| &self.velocities[k][..self.dof])
    }
    /// The accelerations (rad/s²) waypoint `k` is passed with; `None` past the last waypoint.
    pub fn waypoint_acceleration(&self, k: usize) -> Option<&[f64]> {
        (k + 1 < self.sections).then(|| &self.accelerations[k][..self.dof])
    }
    /// Planner calls the choice of the pass-through states made.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
    /// The section running at `t` (s): the last that starts at or before `t`; 0 before the
    /// start or for a NaN time.
    pub fn section_at(&self, t: f64) -> usize {
        if !(t >= 0.0) {
            return 0;
        }
        self.starts[..self.sections]
            .partition_point(|&s| s <= t)
            .saturating_sub(1)
    }
    /// Joint `joint`'s profile in section `k`; `None` past either.
    pub fn profile(&self, k: usize, joint: usize) -> Option<&JerkProfile> {
        self.sections().get(k).and_then(|s| s.profile(joint))
    }
    /// The state of every joint at `t` (s) into `out` (its first `dof` entries: position rad,
    /// velocity rad/s, acceleration rad/s², jerk rad/s³). Bounded work, no allocation.
    pub fn at_into(&self, t: f64, out: &mut [JerkState]) {
        let k = self.section_at(t);
        let tau = t - self.starts[k];
        for (j, o) in out.iter_mut().enumerate().take(self.dof) {
            if let Some(p) = self.plans[k].profile(j) {
                *o = p.at(tau);
            }
        }
    }
}

/// Plans a movement through `problem.waypoints` into `out` (see the module documentation).
///
/// Refused with a [`PlanError`]: more than [`MAX_WAYPOINTS`] waypoints
/// ([`PlanError::TooManyWaypoints`]); a waypoint position or fixed velocity that is not finite
/// ([`PlanError::WaypointNotFinite`]) or outside the position bounds or velocity limits
/// ([`PlanError::WaypointOutOfRange`]), each naming the joint, the waypoint and the bound; and
/// otherwise what [`plan_any_dof`](super::plan_any_dof) refuses for a section (bad limits or start or
/// target, a path out of the bounds) where no choice of the free velocities helps. Never
/// panics; allocates nothing; bounded work. On error `out` holds no meaningful plan.
pub fn plan_waypoints(
    problem: &WaypointProblem<'_>,
    options: &WaypointOptions,
    out: &mut WaypointTrajectory,
) -> Result<(), PlanError> {
    let base = &problem.problem;
    let wps = problem.waypoints;
    check_waypoints(base, wps)?;
    let sections = wps.len() + 1;
    let planner = Sections::Second {
        options: options.section_options(),
        scratch: AnyDofTrajectory::default(),
    };
    let mut c = Chain::new(base, planner, wps);
    if !choose(&mut c, wps, options) {
        // nothing plannable: report the at-rest chain's first refusal
        for k in 0..sections {
            let p = c.section_problem(k, &c.vel[k], &c.vel[k + 1]);
            plan_any_dof_into(&p, &options.section_options(), &mut out.plans[k])?;
        }
    }
    // the plan itself, section by section
    let o = options.section_options();
    out.dof = base.dof;
    out.sections = sections;
    out.starts[0] = 0.0;
    for k in 0..sections {
        let p = c.section_problem(k, &c.vel[k], &c.vel[k + 1]);
        plan_any_dof_into(&p, &o, &mut out.plans[k])?;
        out.starts[k + 1] = out.starts[k] + out.plans[k].duration();
    }
    for k in 1..sections {
        out.velocities[k - 1] = c.vel[k];
    }
    out.evaluations = c.evaluations;
    Ok(())
}

/// The checks of a waypoint problem common to both orders: the joint and waypoint counts, each
/// waypoint's position finite and within the bounds, a fixed velocity finite and within the
/// limits.
fn check_waypoints(base: &AnyDofProblem, wps: &[Waypoint]) -> Result<(), PlanError> {
    let n = base.dof;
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
    if wps.len() > MAX_WAYPOINTS {
        return Err(PlanError::TooManyWaypoints {
            joint: 0,
            got: wps.len(),
            max: MAX_WAYPOINTS,
        });
    }
    for (w, wp) in wps.iter().enumerate() {
        for j in 0..n {
            let p = wp.position[j];
            if !p.is_finite() {
                return Err(PlanError::WaypointNotFinite {
                    joint: j,
                    waypoint: w,
                    quantity: "position",
                    value: p,
                });
            }
            let (lo, hi) = (base.min_position[j], base.max_position[j]);
            if p < lo || p > hi {
                let bound = if p < lo { lo } else { hi };
                return Err(PlanError::WaypointOutOfRange {
                    joint: j,
                    waypoint: w,
                    quantity: "position",
                    value: p,
                    bound,
                });
            }
            if let Some(v) = wp.velocity {
                let v = v[j];
                if !v.is_finite() {
                    return Err(PlanError::WaypointNotFinite {
                        joint: j,
                        waypoint: w,
                        quantity: "velocity",
                        value: v,
                    });
                }
                let (lo, hi) = (lower_velocity(base, j), base.max_velocity[j]);
                if v < lo || v > hi {
                    let bound = if v < lo { lo } else { hi };
                    return Err(PlanError::WaypointOutOfRange {
                        joint: j,
                        waypoint: w,
                        quantity: "velocity",
                        value: v,
                        bound,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Plans a third-order movement through `problem.waypoints` into `out`: as [`plan_waypoints`]
/// (the same guesses, descent and random steps over the pass-through velocities), each section
/// an exact third-order plan ([`plan_jerk_any_dof_into`]), and after each joint's velocity at a
/// waypoint its acceleration there searched over its acceleration range the same way (zero to
/// begin with), so that a joint need not pass a waypoint without accelerating.
///
/// Refused with a [`PlanError`] as [`plan_waypoints`] is, and for what
/// [`plan_jerk_any_dof`](super::plan_jerk_any_dof) refuses for a section where no choice helps. Never
/// panics; allocates nothing; bounded work (each evaluation a third-order plan: tens of µs).
pub fn plan_waypoints_jerk(
    problem: &JerkWaypointProblem<'_>,
    options: &WaypointOptions,
    out: &mut JerkWaypointTrajectory,
) -> Result<(), PlanError> {
    let jp = &problem.problem;
    let wps = problem.waypoints;
    // the second-order view of the problem: what the checks and the guesses read
    let base = AnyDofProblem {
        dof: jp.dof,
        position: jp.position,
        velocity: jp.velocity,
        target_position: jp.target_position,
        target_velocity: jp.target_velocity,
        max_velocity: jp.max_velocity,
        max_acceleration: jp.max_acceleration,
        min_position: jp.min_position,
        max_position: jp.max_position,
        min_velocity: jp.min_velocity,
        min_acceleration: jp.min_acceleration,
    };
    check_waypoints(&base, wps)?;
    let sections = wps.len() + 1;
    let jo = JerkOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        phase: false,
    };
    let planner = Sections::Third {
        problem: *jp,
        options: jo,
        scratch: AnyDofJerkTrajectory::default(),
    };
    let mut c = Chain::new(&base, planner, wps);
    choose(&mut c, wps, options);
    out.dof = jp.dof;
    out.sections = sections;
    out.starts[0] = 0.0;
    for k in 0..sections {
        let p = Chain::jerk_section(
            jp,
            &c.points,
            k,
            (&c.vel[k], &c.acc[k]),
            (&c.vel[k + 1], &c.acc[k + 1]),
        );
        plan_jerk_any_dof_into(&p, &jo, &mut out.plans[k])?;
        out.starts[k + 1] = out.starts[k] + out.plans[k].duration();
    }
    for k in 1..sections {
        out.velocities[k - 1] = c.vel[k];
        out.accelerations[k - 1] = c.acc[k];
    }
    out.evaluations = c.evaluations;
    Ok(())
}

mod search;

use search::*;
