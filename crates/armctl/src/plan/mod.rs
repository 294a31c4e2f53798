//! Joint-space motion planning (the paper's chapter 5 and the replanning rules of chapter 6).
//!
//! Acceleration-limited ("second order") point-to-point motion of N joints that all arrive at the
//! same time, with user-chosen final velocities so calls chain into one smooth movement. This
//! module depends on nothing else in the crate but its joint bound [`MAX_DOF`](crate::MAX_DOF);
//! it allocates nothing and does bounded work: closed forms throughout, and one search of fixed
//! length (two bisections of 80 steps) in the paper's last resort, which finds the reachable
//! final velocity nearest the asked one. Units: positions in rad (or m for a prismatic joint),
//! velocities in rad/s, accelerations in rad/s², times in s.
//!
//! The stages live one to a file, as Ruckig splits its second-order position interface:
//! `validation` (legal calls), `brake` (a start above the velocity limit), `step1` (minimum time
//! and blocked interval), `step2` (one joint's profile of a given duration, both shapes, the
//! relaxation), `synchronization` (the common time-to-go, the policies, the final checks), and
//! `any_dof` (the run-time joint-count entry, [`plan_any_dof`], which runs the same core), and
//! `waypoints` (a movement through intermediate positions, [`plan_waypoints`]: exact sections
//! chained with the pass-through velocities chosen for the least total time).
//!
//! # The two steps
//!
//! 1. **Step one** — each joint's minimum time from (p0, v0) to (pf, vf) with |v| ≤ vmax and
//!    |a| ≤ amax: full acceleration, a coast at ±vmax where it is reached, full deceleration. A
//!    start speed above vmax (a replan from a noisy measurement) is first braked at amax down to
//!    vmax, never refused. Step one also finds the joint's *blocked interval*: when v0 and vf
//!    have the same sign, there is a band of durations (t_lo, t_hi) in which the joint can
//!    arrive exactly neither by slowing down (that works up to t_lo) nor by passing through zero
//!    velocity and coming back (that works from t_hi). For distance d, v0 = vf = v, a = amax:
//!    t_lo,hi = 2(v ∓ √(v² − a·d))/a.
//! 2. **Step two** — every joint replanned to the common time-to-go, in one of two shapes
//!    ([`Shape`]) and with one of two synchronisation policies ([`Synchronization`]).
//!
//! # Synchronisation
//!
//! * [`Synchronization::Paper`] (default): time-to-go = the slowest joint's minimum time, always
//!   (ground rules 1–2). A joint that cannot use that much time without reversing gives up final
//!   velocity, not position (chapter 6: "sacrifice the final velocity to save the distance"):
//!   it brakes, waits at rest if it must, and accelerates to the highest final velocity w with
//!   |w| ≤ |vf| with which it still arrives at its position at exactly the common time
//!   ("permit underspeeding to waste time"). Slowing down and stopping are allowed; reversing is
//!   not, except for the brake and return that a start velocity pointing away from the target
//!   forces (that brake is done at full acceleration, first). The plan says which joints were
//!   [relaxed](Trajectory::relaxed) and the [final velocity](Trajectory::final_velocity) each
//!   really has. A joint too fast to stop short of its target overshoots and returns (that
//!   reversal is forced); it then arrives as asked if it can, else with the reachable final
//!   velocity nearest the asked one, whatever its sign ("the system slips the velocity
//!   requirement such that the correct positions are always attained simultaneously"). One exception, flagged by [`Trajectory::extended`]: a joint that at the
//!   common time cannot be at its target with *any* final velocity (its start velocity carries
//!   it too far, e.g. v0 = 1, 0.1 to go, amax = 1, 0.5 s: it is at ≥ 0.375 then); the
//!   time-to-go is then the one `Synchronization::Exact` would choose and every joint arrives
//!   exactly.
//!   In Ruckig's random distribution this happens in about 0.06 % of 6-joint problems.
//! * [`Synchronization::Exact`]: final states exactly as asked; the common duration is the
//!   smallest one that is at least every joint's minimum and lies in no joint's blocked interval. This is Ruckig's
//!   `Time` synchronisation for second-order motion and gives the same durations.
//!
//! # Shapes and the geometry of the paper's Figure 5.1
//!
//! Draw velocity against time over the interval [0, T], from (0, v0) to (T, vf), V = vf − v0,
//! B = |V|/amax (the time a full-slope change of V takes — the paper calls it the "braking
//! distance", but it is a time). With no velocity over- or undershoot, the velocity curves that
//! obey the slope limit fill a parallelogram: its corners are (0, v0); **X** = (B, vf), reached
//! by changing velocity at once and holding vf (the largest distance); (T, vf); and
//! **Y** = (T − B, v0), reached by holding v0 and changing at the end (the smallest). The
//! *dividing line* runs from X to Y. A turning point K on it, with straight lines v0 → K → vf,
//! keeps both slopes within amax (at X the first slope is amax, at Y the second), and as K
//! slides from X to Y the area under the curve falls linearly from V(2T − B)/2 to VB/2 above
//! v0·T. With s the fraction of the way from X to Y and E = D − (v0 + vf)T/2 the distance in
//! excess of the straight line from v0 to vf,
//!
//! ```text
//! s = 1/2 − E / (V (T − B)),      t_K = B + s (T − 2B),      v_K = v0 + V (1 − s).
//! ```
//!
//! The paper prints `K = (T − 2B)(2T − B − 2(D − T·VI)/V) / (2(T − B))`. It is right, but only
//! read this way: K is the *time* from X to the turning point (t_K − B = s(T − 2B)), not a
//! distance along the line; B must be |V|/amax (with a signed B = V/amax it is wrong for
//! decelerations); and it holds only inside the parallelogram (|E| ≤ |V|(T − B)/2, V ≠ 0). The
//! unit tests check it there.
//!
//! * [`Shape::Spread`] (default): the construction above. Where the distance is beyond the
//!   parallelogram, the profile at the edge it crossed is kept and the rest added to it: the
//!   edge profile changes velocity at full slope (B seconds) and holds the higher end velocity
//!   (at X for V > 0, at Y for V < 0) for W = T − B; more distance puts a bump of equal slopes σ
//!   on that hold, a triangle of area E' = E − |V|W/2 (σ = 4E'/W²), or a trapezoid where the
//!   triangle would pass vmax (height h = vmax − the hold, σ = h²/(hW − E')). Less distance than
//!   the parallelogram holds puts a dip of the same kind under the hold of the lower end
//!   velocity, down to rest at most. The branches meet: at the parallelogram's edge the bump is
//!   empty, so at a fixed duration the profile depends continuously on D, v0 and vf (a
//!   controller that replans from measured state crosses these edges without a jolt). For V = 0
//!   (rest-to-rest, say) the hold is the whole interval and the bump the paper's triangle. At
//!   σ = amax the bump or dip is the trapezoid's extreme, so the spread shape reaches every
//!   distance the trapezoid does. Velocity changes are spread over the whole interval (ground
//!   rule 6).
//! * [`Shape::Trapezoid`]: full acceleration, coast at the one velocity that makes the time
//!   (the area is monotone in it), full acceleration to vf. It is also the lowest peak speed
//!   that covers the distance in the time.
//!
//! Both shapes keep to one rule on positions: **a plan leaves the interval between its start
//! and its target only by what its end velocities force** — the stop from a start velocity
//! that points away from the target or is too fast to stop short of it (v0|v0|/2amax beyond the
//! start), and the run-up a final velocity needs where the joint must come from behind the
//! target (vf|vf|/2amax before it). In the frame of travel the spread shape brakes a backward
//! start velocity at full acceleration first, reaches a backward final velocity from rest at
//! full acceleration last, and in between only moves forward (it dips at most to rest); only
//! where no forward plan of the duration exists (the joint is too fast to stop short, or has
//! more time than it can spend without reversing: a blocked interval's far side) does it
//! reverse, as a full stop, a rest-to-rest move back and a full start, whose extremes are then
//! forced. The trapezoid keeps the rule by construction (its velocity changes sign only in a
//! full-acceleration ramp from v0 or into vf). So position limits refuse a call only when no
//! plan of that duration fits inside them. (So the paper's construction is used as printed
//! only where neither end velocity points against the direction of travel: where one does, a
//! gentle slope through zero would overshoot the stop or the run-up, and the full-acceleration
//! brake or start is taken instead.)
//!
//! # Not overspeeding
//!
//! The paper's last replanning rule reads "Do not permit overspeeding (ie require vi < v < vf or
//! vi > v > vf). Permit underspeeding to waste time waiting for another joint." Read here: in a
//! joint's direction of travel its speed should not exceed the higher of its start and final
//! velocities (the top of the band between them); going slower than both — down to rest, or
//! backward where a reversal is forced — is underspeeding and allowed. Within the
//! parallelogram and below it both shapes already keep the band; above it the distance cannot
//! be covered within the band in the time, and without the option the spread shape bumps over
//! it. With [`PlanOptions::forbid_overspeed`] such a joint instead goes no faster than its
//! distance needs (the trapezoid: full acceleration to the lowest plateau that covers it) and
//! is flagged in [`Trajectory::overspeed_joints`]; so is a joint whose minimum-time profile, set
//! by the time-to-go, passes the band (a rest-to-rest joint always does: its band is [0, 0]).
//! The option never refuses a call and never changes a duration: a supervisor replanning from
//! measured state with it on gets a plan wherever it would get one without it.
//!
//! Neither shape steps the velocity; the acceleration steps at the corners (ground rule 5). A
//! relaxed joint always takes the stop-and-wait (or slow-down) profile at full acceleration: it
//! is the only one that reaches the highest final velocity.
//!
//! # Per-direction limits
//!
//! Gravity helps a joint one way and hinders it the other, so what it can do differs by
//! direction. [`Problem::min_velocity`] and [`Problem::min_acceleration`] (negative; `None`:
//! minus the maximum) make the limits per direction: the velocity stays in [`min_velocity`,
//! `max_velocity`] and the acceleration in [`min_acceleration`, `max_acceleration`], as
//! Ruckig's `min_velocity`/`min_acceleration`. Everything above holds with "amax" read as the
//! limit of the slope's sign (a velocity that rises uses `max_acceleration`, one that falls
//! `min_acceleration`) and "vmax" as the limit of the direction of travel: a start velocity
//! outside the range is braked at the acceleration of the braking sign; step one's
//! candidates ramp up at one limit and down at the other; the trapezoid's ramps and the
//! spread shape's bumps and dips take the slope of their sign (a bump's two slopes are the same
//! fraction of their limits, so at that fraction 1 it is the trapezoid's extreme); the paper's
//! relaxation brakes at `min_acceleration` and starts at `max_acceleration` in the frame of
//! travel; a joint is daring when its velocity passes `daring_fraction` of the limit of the
//! direction it moves in at that instant. The blocked interval's closed form becomes, for
//! v0 = vf = v > 0 and distance d > 0, with a₊ = `max_acceleration` and
//! a₋ = −`min_acceleration`: t_lo,hi = (v ∓ √q)(1/a₊ + 1/a₋), q = (v²/a₊ + v²/a₋ − 2d)·a₊a₋/(a₊ + a₋)
//! (slow down at a₋ to ±√q, back up at a₊). In the mirror frame (positions and
//! velocities negated) the limits swap and change sign, so mirrored problems give mirrored
//! plans. Joints whose limits are symmetric (`None`, or exactly minus the maximum) take the
//! symmetric stages and get, bit for bit, the plans they always got. The single-joint entries
//! have per-direction variants taking [`JointLimits`]: [`min_time_profile_limits`],
//! [`fixed_time_profile_limits`], [`fixed_time_profile_relaxed_limits`].
//!
//! # Sampling
//!
//! [`Trajectory::at`] is total: before 0 it gives the start state, after the end the final
//! velocity continued with zero acceleration (the final position itself when that velocity is
//! zero, `t = +∞` included), and a NaN time is read as no time elapsed (the start state, never
//! NaN). [`Trajectory::try_at`] refuses a NaN time with [`PlanError::NotFinite`] instead, for a
//! caller whose clock must not fail silently.
//!
//! # Legal and illegal calls
//!
//! Rejected with a [`PlanError`] naming joint, value and bound: non-finite numbers, non-positive
//! upper limits and non-negative lower ones ([`PlanError::NonNegativeLimit`]), no joints;
//! targets out of reach (position outside its range, vf outside [vmin, vmax], or a motion
//! that leaves the range on its way, the overshoot a start velocity forces included); more
//! joints than [`MAX_DOF`](crate::MAX_DOF) in the run-time entry; and
//! *illogical* calls — a target velocity against the displacement, or non-zero with zero
//! displacement (split the move into two calls). Setting [`PlanOptions::reject_illogical`] to
//! false plans those anyway (overshoot and come back), as Ruckig does.
//!
//! A joint asked to stay where it is (zero displacement, zero target velocity) while it is
//! moving brakes and returns, arriving at rest at the common time; this is legal.
//!
//! *Daring* calls (chapter 5: "a request for a fast motion whose feasibility isn't known until it
//! is tried") are planned and flagged: [`Trajectory::daring_joints`] marks the joints whose
//! synchronised plan drives them faster than `daring_fraction` (a finite number above 0, else
//! [`PlanError::InvalidOption`]) of their velocity limit at any instant (a start above it
//! included). Acceleration is not counted: the slowest joint of every
//! minimum-time plan uses its full acceleration, so counting it would flag every plan. Speed is
//! where the paper's arm ran out of torque first (back-EMF and windage saturate it early), so
//! it is what tells a supervisor to expect trouble.

// NaN-aware comparisons (`!(x > 0.0)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Joint loops index several parallel arrays; an index reads best there.
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

mod any_dof;
mod brake;
mod error;
mod jerk;
mod per_direction;
mod profile;
mod single;
mod step1;
mod step2;
mod synchronization;
mod validation;
mod waypoints;

pub use any_dof::{plan_any_dof, plan_any_dof_into, AnyDofProblem, AnyDofTrajectory};
pub use error::{PlanError, PlanErrorKind};
pub use jerk::{
    plan_jerk, plan_jerk_any_dof, plan_jerk_any_dof_into, plan_jerk_into, AnyDofJerkProblem,
    AnyDofJerkTrajectory, JerkOptions, JerkProblem, JerkProfile, JerkSegment, JerkState,
    JerkTrajectory, JERK_BISECTION_STEPS, JERK_GOLDEN_STEPS, MAX_JERK_SEGMENTS, MAX_MAGNITUDE_3,
    MIN_LIMIT_3,
};
pub use profile::{JointState, Profile, Segment, MAX_SEGMENTS};
pub use single::{
    fixed_time_profile, fixed_time_profile_limits, fixed_time_profile_relaxed,
    fixed_time_profile_relaxed_limits, min_time_profile, min_time_profile_limits, JointLimits,
};
pub use validation::{MAX_DURATION, MAX_MAGNITUDE, MIN_LIMIT};
pub use waypoints::{
    plan_waypoints, plan_waypoints_jerk, JerkWaypointProblem, JerkWaypointTrajectory, Waypoint,
    WaypointOptions, WaypointProblem, WaypointTrajectory, GOLDEN_STEPS, GRID, MAX_SECTIONS,
    MAX_SWEEPS, MAX_WAYPOINTS, RANDOM_STEPS,
};

/// The run-time joint-count entry's old names (`Dyn` read as dynamics beside
/// [`crate::arm::dynamics`]); kept for one release.
#[deprecated(note = "renamed `AnyDofProblem`")]
pub type DynProblem = AnyDofProblem;
/// See [`DynProblem`].
#[deprecated(note = "renamed `AnyDofTrajectory`")]
pub type DynTrajectory = AnyDofTrajectory;
/// See [`DynProblem`].
#[deprecated(note = "renamed `AnyDofJerkProblem`")]
pub type DynJerkProblem = AnyDofJerkProblem;
/// See [`DynProblem`].
#[deprecated(note = "renamed `AnyDofJerkTrajectory`")]
pub type DynJerkTrajectory = AnyDofJerkTrajectory;

/// See [`DynProblem`]: [`plan_any_dof`].
#[deprecated(note = "renamed `plan_any_dof`")]
pub fn plan_dyn(
    problem: &AnyDofProblem,
    options: &PlanOptions,
) -> Result<AnyDofTrajectory, PlanError> {
    plan_any_dof(problem, options)
}

/// See [`DynProblem`]: [`plan_any_dof_into`].
#[deprecated(note = "renamed `plan_any_dof_into`")]
pub fn plan_dyn_into(
    problem: &AnyDofProblem,
    options: &PlanOptions,
    out: &mut AnyDofTrajectory,
) -> Result<(), PlanError> {
    plan_any_dof_into(problem, options, out)
}

/// See [`DynProblem`]: [`plan_jerk_any_dof`].
#[deprecated(note = "renamed `plan_jerk_any_dof`")]
pub fn plan_jerk_dyn(
    problem: &AnyDofJerkProblem,
    options: &JerkOptions,
) -> Result<AnyDofJerkTrajectory, PlanError> {
    plan_jerk_any_dof(problem, options)
}

/// See [`DynProblem`]: [`plan_jerk_any_dof_into`].
#[deprecated(note = "renamed `plan_jerk_any_dof_into`")]
pub fn plan_jerk_dyn_into(
    problem: &AnyDofJerkProblem,
    options: &JerkOptions,
    out: &mut AnyDofJerkTrajectory,
) -> Result<(), PlanError> {
    plan_jerk_any_dof_into(problem, options, out)
}

use step1::JointStep1;
use synchronization::{plan_core, Inputs, Outputs};

/// Relative tolerance used for feasibility tests on times and velocities.
pub(crate) const TOL: f64 = 1e-10;

/// How the joints are synchronised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Synchronization {
    /// Time-to-go = the slowest joint's minimum time; joints that cannot use it without
    /// reversing give up final velocity (chapter 6).
    #[default]
    Paper,
    /// Final states exactly as asked; the shortest duration outside every blocked interval
    /// (Ruckig's `Time` synchronisation).
    Exact,
}

/// The velocity shape of step two.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shape {
    /// The paper's construction: velocity changes spread over the whole interval.
    #[default]
    Spread,
    /// Full acceleration, coast, full deceleration.
    Trapezoid,
}

/// Options of [`plan`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// Synchronisation policy (default [`Synchronization::Paper`]).
    pub synchronization: Synchronization,
    /// Velocity shape of step two (default [`Shape::Spread`]).
    pub shape: Shape,
    /// A joint is flagged daring when its synchronised plan moves it faster than this fraction
    /// of its velocity limit — with per-direction limits, of the limit of the direction it
    /// moves in at that instant (dimensionless, default 0.8: the margin of the paper's 20 %
    /// ease-off).
    pub daring_fraction: f64,
    /// Refuse illogical calls (default true). With false they are planned: the joint overshoots
    /// and comes back.
    pub reject_illogical: bool,
    /// The paper's last replanning rule, "do not permit overspeeding … permit underspeeding"
    /// (default false; see the module documentation): each joint replanned to the common time
    /// keeps its speed of travel at or below the higher of its start and final velocities
    /// where its distance allows, and otherwise goes no faster than its distance needs. Where
    /// the band could not be kept the plan is made all the same and
    /// [`Trajectory::overspeed_joints`] says so; the option never refuses a call.
    pub forbid_overspeed: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            synchronization: Synchronization::Paper,
            shape: Shape::Spread,
            daring_fraction: 0.8,
            reject_illogical: true,
            forbid_overspeed: false,
        }
    }
}

/// A planning problem for N joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem<const N: usize> {
    /// Start positions (rad).
    pub position: [f64; N],
    /// Start velocities (rad/s); may lie outside [`min_velocity`, `max_velocity`] (it is
    /// braked first).
    pub velocity: [f64; N],
    /// Target positions (rad).
    pub target_position: [f64; N],
    /// Target velocities (rad/s), within [`min_velocity`, `max_velocity`].
    pub target_velocity: [f64; N],
    /// Velocity limits (rad/s), positive: the highest velocity (and, unless `min_velocity` is
    /// set, minus the lowest).
    pub max_velocity: [f64; N],
    /// Acceleration limits (rad/s²), positive: the highest acceleration (and, unless
    /// `min_acceleration` is set, minus the lowest).
    pub max_acceleration: [f64; N],
    /// Lower position bounds (rad); `-inf` = unbounded.
    pub min_position: [f64; N],
    /// Upper position bounds (rad); `+inf` = unbounded.
    pub max_position: [f64; N],
    /// Per-direction lower velocity limits (rad/s), negative: the velocity stays at or above
    /// them. `None`: −`max_velocity` (symmetric limits).
    pub min_velocity: Option<[f64; N]>,
    /// Per-direction lower acceleration limits (rad/s²), negative: the acceleration stays at or
    /// above them (a joint that gravity helps one way brakes or accelerates the other way
    /// harder). `None`: −`max_acceleration` (symmetric limits).
    pub min_acceleration: Option<[f64; N]>,
}

impl<const N: usize> Problem<N> {
    /// A rest-to-rest problem with unbounded positions: from `position` to `target_position`
    /// (rad) with limits `max_velocity` (rad/s) and `max_acceleration` (rad/s²).
    pub fn rest_to_rest(
        position: [f64; N],
        target_position: [f64; N],
        max_velocity: [f64; N],
        max_acceleration: [f64; N],
    ) -> Self {
        Self {
            position,
            velocity: [0.0; N],
            target_position,
            target_velocity: [0.0; N],
            max_velocity,
            max_acceleration,
            min_position: [f64::NEG_INFINITY; N],
            max_position: [f64::INFINITY; N],
            min_velocity: None,
            min_acceleration: None,
        }
    }
}

/// The outcome of a fixed-time single-joint plan that may relax the final velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedTimeOutcome {
    /// The profile.
    pub profile: Profile,
    /// The final velocity actually reached (rad/s).
    pub final_velocity: f64,
    /// Whether the final velocity was relaxed.
    pub relaxed: bool,
}

/// A synchronised plan for N joints: sample it with [`Trajectory::at`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectory<const N: usize> {
    profiles: [Profile; N],
    duration: f64,
    min_durations: [f64; N],
    blocked: [Option<(f64, f64)>; N],
    relaxed: [bool; N],
    daring: [bool; N],
    overspeed: [bool; N],
    extended: bool,
}

impl<const N: usize> Default for Trajectory<N> {
    /// Every joint at rest at 0 rad, zero duration: a slot for [`plan_into`].
    fn default() -> Self {
        Self {
            profiles: [Profile::default(); N],
            duration: 0.0,
            min_durations: [0.0; N],
            blocked: [None; N],
            relaxed: [false; N],
            daring: [false; N],
            overspeed: [false; N],
            extended: false,
        }
    }
}

impl<const N: usize> Trajectory<N> {
    /// Common duration (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Each joint's own minimum time (s), step one.
    pub fn min_durations(&self) -> [f64; N] {
        self.min_durations
    }
    /// Each joint's blocked interval (s, s) of step one, if it has one: durations in which it
    /// cannot arrive with its target velocity.
    pub fn blocked_intervals(&self) -> [Option<(f64, f64)>; N] {
        self.blocked
    }
    /// Final positions (rad).
    pub fn final_position(&self) -> [f64; N] {
        core::array::from_fn(|i| self.profiles[i].final_position())
    }
    /// Final velocities (rad/s): what each joint really ends with.
    pub fn final_velocity(&self) -> [f64; N] {
        core::array::from_fn(|i| self.profiles[i].final_velocity())
    }
    /// Which joints gave up (part of) their final velocity (`Synchronization::Paper`).
    pub fn relaxed(&self) -> [bool; N] {
        self.relaxed
    }
    /// Whether any joint is daring (see [`Trajectory::daring_joints`]).
    pub fn daring(&self) -> bool {
        self.daring.iter().any(|&d| d)
    }
    /// Joints whose plan moves faster than `daring_fraction` of their velocity limit (of
    /// `min_velocity` when moving backward, where it is set).
    pub fn daring_joints(&self) -> [bool; N] {
        self.daring
    }
    /// Joints whose plan is faster in their direction of travel than both their start and
    /// final velocities: where [`PlanOptions::forbid_overspeed`] could not keep the band (all
    /// false when that option is off).
    pub fn overspeed_joints(&self) -> [bool; N] {
        self.overspeed
    }
    /// Whether `Synchronization::Paper` had to lengthen the time-to-go beyond the slowest minimum time
    /// (a joint could not be at its target then with any final velocity).
    pub fn extended(&self) -> bool {
        self.extended
    }
    /// Lowest and highest position of each joint during the motion (rad).
    pub fn position_extrema(&self) -> [(f64, f64); N] {
        core::array::from_fn(|i| self.profiles[i].position_extrema())
    }
    /// The state of every joint at time `t` (s). Before 0: the start state; after the end: the
    /// final velocity continues with zero acceleration. A NaN time gives the start state (see
    /// [`Profile::at`]; [`Trajectory::try_at`] refuses it instead). Bounded work, no allocation.
    pub fn at(&self, t: f64) -> [JointState; N] {
        core::array::from_fn(|i| self.profiles[i].at(t))
    }
    /// [`Trajectory::at`] for a time that must be a number: a NaN `t` (s) is refused with
    /// [`PlanError::NotFinite`] (quantity "time") rather than read as the start.
    pub fn try_at(&self, t: f64) -> Result<[JointState; N], PlanError> {
        if t.is_nan() {
            return Err(PlanError::NotFinite {
                joint: 0,
                quantity: "time",
                value: t,
            });
        }
        Ok(self.at(t))
    }
    /// One joint's profile. Panics if `joint >= N`.
    pub fn profile(&self, joint: usize) -> &Profile {
        &self.profiles[joint]
    }
}

impl<const N: usize> Problem<N> {
    /// The problem as the core reads it.
    #[inline(always)]
    fn inputs(&self) -> Inputs<'_> {
        Inputs {
            position: &self.position,
            velocity: &self.velocity,
            target_position: &self.target_position,
            target_velocity: &self.target_velocity,
            max_velocity: &self.max_velocity,
            max_acceleration: &self.max_acceleration,
            min_position: &self.min_position,
            max_position: &self.max_position,
            min_velocity: self.min_velocity.as_ref().map(|m| &m[..]),
            min_acceleration: self.min_acceleration.as_ref().map(|m| &m[..]),
        }
    }
}

impl<const N: usize> Trajectory<N> {
    /// Where the core writes the plan.
    #[inline(always)]
    fn outputs(&mut self) -> Outputs<'_> {
        Outputs {
            profiles: &mut self.profiles,
            min_durations: &mut self.min_durations,
            blocked: &mut self.blocked,
            relaxed: &mut self.relaxed,
            daring: &mut self.daring,
            overspeed: &mut self.overspeed,
            duration: &mut self.duration,
            extended: &mut self.extended,
        }
    }
}

/// Plans a synchronised motion of N joints (see the module documentation).
///
/// Returns a [`PlanError`] for an illegal call; never panics, allocates nothing.
pub fn plan<const N: usize>(
    problem: &Problem<N>,
    options: &PlanOptions,
) -> Result<Trajectory<N>, PlanError> {
    // built where it is returned: a trajectory of several joints is kilobytes to copy
    let mut out = Ok(Trajectory::default());
    if let Ok(tr) = &mut out {
        if let Err(e) = plan_into(problem, options, tr) {
            out = Err(e);
        }
    }
    out
}

/// [`plan`] into an existing trajectory (no copy of the result; what a 1 kHz loop that replans
/// wants). On error `out` holds no meaningful plan.
pub fn plan_into<const N: usize>(
    problem: &Problem<N>,
    options: &PlanOptions,
    out: &mut Trajectory<N>,
) -> Result<(), PlanError> {
    let mut steps = [JointStep1::NONE; N];
    plan_core(&problem.inputs(), options, &mut steps, out.outputs())
}

#[cfg(test)]
mod tests;
