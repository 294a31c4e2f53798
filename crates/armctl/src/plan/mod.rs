//! Joint-space motion planning (the paper's chapter 5 and the replanning rules of chapter 6).
//!
//! Acceleration-limited ("second order") point-to-point motion of N joints that all arrive at the
//! same time, with user-chosen final velocities so calls chain into one smooth movement. This
//! module depends on nothing else in the crate; it allocates nothing and runs closed forms only.
//! Units: positions in rad (or m for a prismatic joint), velocities in rad/s, accelerations in
//! rad/s², times in s.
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
//!    ([`Shape`]) and with one of two synchronisation policies ([`Sync`]).
//!
//! # Synchronisation
//!
//! * [`Sync::Paper`] (default): time-to-go = the slowest joint's minimum time, always (ground
//!   rules 1–2). A joint that cannot use that much time without reversing gives up final
//!   velocity, not position (chapter 6: "sacrifice the final velocity to save the distance"):
//!   it brakes, waits at rest if it must, and accelerates to the highest final velocity w with
//!   |w| ≤ |vf| with which it still arrives at its position at exactly the common time
//!   ("permit underspeeding to waste time"). Slowing down and stopping are allowed; reversing is
//!   not, except for the brake and return that a start velocity pointing away from the target
//!   forces (that brake is done at full acceleration, first). The plan says which joints were
//!   [relaxed](Trajectory::relaxed) and the [final velocity](Trajectory::final_velocity) each
//!   really has. A joint too fast to stop short of its target overshoots and returns (that
//!   reversal is forced); it then arrives as asked if it can, else at rest, else with the
//!   reachable final velocity nearest the asked one, whatever its sign ("the system slips the
//!   velocity requirement such that the correct positions are always attained
//!   simultaneously"). One exception, flagged by [`Trajectory::extended`]: a joint that at the
//!   common time cannot be at its target with *any* final velocity (its start velocity carries
//!   it too far, e.g. v0 = 1, 0.1 to go, amax = 1, 0.5 s: it is at ≥ 0.375 then); the
//!   time-to-go is then the one `Sync::Exact` would choose and every joint arrives exactly.
//!   In Ruckig's random distribution this happens in about 0.06 % of 6-joint problems.
//! * [`Sync::Exact`]: final states exactly as asked; the common duration is the smallest one that
//!   is at least every joint's minimum and lies in no joint's blocked interval. This is Ruckig's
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
//!   parallelogram (more than X gives, less than Y gives, or V = 0 with any E ≠ 0, e.g.
//!   rest-to-rest), K leaves the line and both segments take one slope σ, up then down (or down
//!   then up): T²σ² − 4|E|σ − V² = 0, σ = (2|E| + √(4E² + T²V²))/T² — for rest-to-rest the
//!   paper's triangle. A plateau appears only where K would pass vmax (or, under `Sync::Paper`,
//!   zero); with plateau velocity u, 1/σ = 2|uT − D| / ((u − v0)² + (u − vf)²). Velocity changes
//!   are spread over the whole interval (ground rule 6).
//! * [`Shape::Trapezoid`]: full acceleration, coast at the one velocity that makes the time
//!   (the area is monotone in it), full acceleration to vf.
//!
//! Neither shape steps the velocity; the acceleration steps at the corners (ground rule 5). A
//! relaxed joint always takes the stop-and-wait (or slow-down) profile at full acceleration: it
//! is the only one that reaches the highest final velocity.
//!
//! # Legal and illegal calls
//!
//! Rejected with a [`PlanError`] naming joint, value and bound: non-finite numbers, non-positive
//! limits, no joints; targets out of reach (position outside its range, |vf| > vmax, or a motion
//! that leaves the range on its way, the overshoot a start velocity forces included); and
//! *illogical* calls — a target velocity against the displacement, or non-zero with zero
//! displacement (split the move into two calls). Setting [`PlanOptions::reject_illogical`] to
//! false plans those anyway (overshoot and come back), as Ruckig does.
//!
//! A joint asked to stay where it is (zero displacement, zero target velocity) while it is
//! moving brakes and returns, arriving at rest at the common time; this is legal.
//!
//! *Daring* calls (chapter 5: "a request for a fast motion whose feasibility isn't known until it
//! is tried") are planned and flagged: [`Trajectory::daring_joints`] marks the joints whose
//! synchronised plan drives them faster than `daring_fraction` of their velocity limit at any
//! instant (a start above it included). Acceleration is not counted: the slowest joint of every
//! minimum-time plan uses its full acceleration, so counting it would flag every plan. Speed is
//! where the paper's arm ran out of torque first (back-EMF and windage saturate it early), so
//! it is what tells a supervisor to expect trouble.

// NaN-aware comparisons (`!(x > 0.0)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Joint loops index several parallel arrays; an index reads best there.
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

mod dynamic;
mod error;
mod profile;
mod single;

pub use dynamic::{plan_dyn, plan_dyn_into, DynProblem, DynTrajectory};
pub use error::PlanError;
pub use profile::{JointState, Profile, Segment, MAX_SEGMENTS};

use profile::Select;
use single::{brake, step1, Brake};

/// How the joints are synchronised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sync {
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
    /// Synchronisation policy (default [`Sync::Paper`]).
    pub sync: Sync,
    /// Velocity shape of step two (default [`Shape::Spread`]).
    pub shape: Shape,
    /// A joint is flagged daring when its synchronised plan moves it faster than this fraction
    /// of its velocity limit (dimensionless, default 0.8: the margin of the paper's 20 %
    /// ease-off).
    pub daring_fraction: f64,
    /// Refuse illogical calls (default true). With false they are planned: the joint overshoots
    /// and comes back.
    pub reject_illogical: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            sync: Sync::Paper,
            shape: Shape::Spread,
            daring_fraction: 0.8,
            reject_illogical: true,
        }
    }
}

/// A planning problem for N joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem<const N: usize> {
    /// Start positions (rad).
    pub position: [f64; N],
    /// Start velocities (rad/s); may exceed `max_velocity` (it is braked first).
    pub velocity: [f64; N],
    /// Target positions (rad).
    pub target_position: [f64; N],
    /// Target velocities (rad/s).
    pub target_velocity: [f64; N],
    /// Velocity limits (rad/s), positive.
    pub max_velocity: [f64; N],
    /// Acceleration limits (rad/s²), positive.
    pub max_acceleration: [f64; N],
    /// Lower position bounds (rad); `-inf` = unbounded.
    pub min_position: [f64; N],
    /// Upper position bounds (rad); `+inf` = unbounded.
    pub max_position: [f64; N],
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
    /// Which joints gave up (part of) their final velocity (`Sync::Paper`).
    pub fn relaxed(&self) -> [bool; N] {
        self.relaxed
    }
    /// Whether any joint is daring (see [`Trajectory::daring_joints`]).
    pub fn daring(&self) -> bool {
        self.daring.iter().any(|&d| d)
    }
    /// Joints whose plan moves faster than `daring_fraction` of their velocity limit.
    pub fn daring_joints(&self) -> [bool; N] {
        self.daring
    }
    /// Whether `Sync::Paper` had to lengthen the time-to-go beyond the slowest minimum time
    /// (a joint could not be at its target then with any final velocity).
    pub fn extended(&self) -> bool {
        self.extended
    }
    /// Lowest and highest position of each joint during the motion (rad).
    pub fn position_extrema(&self) -> [(f64, f64); N] {
        core::array::from_fn(|i| self.profiles[i].position_extrema())
    }
    /// The state of every joint at time `t` (s). Before 0: the start state; after the end: the
    /// final velocity continues with zero acceleration. Bounded work, no allocation.
    pub fn at(&self, t: f64) -> [JointState; N] {
        core::array::from_fn(|i| self.profiles[i].at(t))
    }
    /// One joint's profile. Panics if `joint >= N`.
    pub fn profile(&self, joint: usize) -> &Profile {
        &self.profiles[joint]
    }
}

struct JointInput {
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    a: f64,
}

fn finite(joint: usize, quantity: &'static str, value: f64) -> Result<(), PlanError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PlanError::NotFinite {
            joint,
            quantity,
            value,
        })
    }
}

/// Largest magnitude of a position (rad, m), velocity (rad/s, m/s) or limit the planner takes:
/// with every input within it, the squares and products the closed forms use stay finite.
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest velocity limit (rad/s, m/s) or acceleration limit (rad/s², m/s²) the planner takes.
pub const MIN_LIMIT: f64 = 1e-100;
/// Longest plan (s): with inputs within [`MAX_MAGNITUDE`], every sample of a plan no longer than
/// this is a finite number (v·t ≤ 1e200, a·t² ≤ 1e300).
pub const MAX_DURATION: f64 = 1e100;

/// Whether `validate` accepts the joint: every one of its tests at once, without branches.
#[inline(always)]
fn is_valid(j: &JointInput, min: f64, max: f64, reject_illogical: bool) -> bool {
    // within the scale implies finite (NaN fails every comparison) and positive limits
    let in_scale = (j.p0.abs() <= MAX_MAGNITUDE)
        & (j.v0.abs() <= MAX_MAGNITUDE)
        & (j.pf.abs() <= MAX_MAGNITUDE)
        & (j.vf.abs() <= MAX_MAGNITUDE)
        & (j.vm <= MAX_MAGNITUDE)
        & (j.a <= MAX_MAGNITUDE)
        & (j.vm >= MIN_LIMIT)
        & (j.a >= MIN_LIMIT);
    // with every number finite and no bound NaN, these are the negations of the tests below
    let within = (min <= max) & (j.pf >= min) & (j.pf <= max) & (j.vf.abs() <= j.vm);
    in_scale & within & (!reject_illogical | is_logical(j))
}

/// The first test a joint fails, as an error (`Ok` when [`is_valid`] holds).
#[inline(always)]
fn validate(
    joint: usize,
    j: &JointInput,
    min: f64,
    max: f64,
    reject_illogical: bool,
) -> Result<(), PlanError> {
    if is_valid(j, min, max, reject_illogical) {
        Ok(())
    } else {
        invalid(joint, j, min, max, reject_illogical)
    }
}

#[cold]
#[inline(never)]
fn invalid(
    joint: usize,
    j: &JointInput,
    min: f64,
    max: f64,
    reject_illogical: bool,
) -> Result<(), PlanError> {
    finite(joint, "position", j.p0)?;
    finite(joint, "velocity", j.v0)?;
    finite(joint, "target_position", j.pf)?;
    finite(joint, "target_velocity", j.vf)?;
    finite(joint, "max_velocity", j.vm)?;
    finite(joint, "max_acceleration", j.a)?;
    if min.is_nan() {
        return Err(PlanError::NotFinite {
            joint,
            quantity: "min_position",
            value: min,
        });
    }
    if max.is_nan() {
        return Err(PlanError::NotFinite {
            joint,
            quantity: "max_position",
            value: max,
        });
    }
    if !(j.vm > 0.0) {
        return Err(PlanError::NonPositiveLimit {
            joint,
            quantity: "max_velocity",
            value: j.vm,
        });
    }
    if !(j.a > 0.0) {
        return Err(PlanError::NonPositiveLimit {
            joint,
            quantity: "max_acceleration",
            value: j.a,
        });
    }
    if min > max {
        return Err(PlanError::EmptyRange { joint, min, max });
    }
    for (quantity, value) in [
        ("position", j.p0),
        ("velocity", j.v0),
        ("target_position", j.pf),
        ("target_velocity", j.vf),
        ("max_velocity", j.vm),
        ("max_acceleration", j.a),
    ] {
        if value.abs() > MAX_MAGNITUDE {
            return Err(PlanError::OutOfScale { joint, quantity, value, bound: MAX_MAGNITUDE });
        }
    }
    for (quantity, value) in [("max_velocity", j.vm), ("max_acceleration", j.a)] {
        if value < MIN_LIMIT {
            return Err(PlanError::OutOfScale { joint, quantity, value, bound: MIN_LIMIT });
        }
    }
    if j.pf < min || j.pf > max {
        return Err(PlanError::TargetOutOfRange {
            joint,
            value: j.pf,
            min,
            max,
        });
    }
    if j.vf.abs() > j.vm {
        return Err(PlanError::TargetVelocityOutOfReach {
            joint,
            value: j.vf,
            bound: j.vm,
        });
    }
    let d = j.pf - j.p0;
    if reject_illogical && j.vf != 0.0 && (d == 0.0 || (d > 0.0) != (j.vf > 0.0)) {
        return Err(PlanError::Illogical {
            joint,
            displacement: d,
            target_velocity: j.vf,
        });
    }
    Ok(())
}

fn is_logical(j: &JointInput) -> bool {
    let d = j.pf - j.p0;
    j.vf == 0.0 || (d != 0.0 && (d > 0.0) == (j.vf > 0.0))
}

/// Step one of one validated joint: its brake, minimum time and blocked interval (absolute
/// times, brake included).
#[derive(Debug, Clone, Copy)]
struct JointStep1 {
    brake: Brake,
    t_min: f64,
    blocked: Option<(f64, f64)>,
    inner: single::Step1,
}

impl JointStep1 {
    const NONE: Self = Self {
        brake: Brake {
            dt: 0.0,
            a: 0.0,
            p: 0.0,
            v: 0.0,
        },
        t_min: 0.0,
        blocked: None,
        inner: single::Step1::NONE,
    };
}

#[inline(always)]
fn joint_step1(joint: usize, j: &JointInput) -> Result<JointStep1, PlanError> {
    let mut out = JointStep1::NONE;
    joint_step1_into(joint, j, &mut out)?;
    Ok(out)
}

/// [`joint_step1`] written into `out` (the planner's per-joint record; no copy of it).
#[inline(always)]
fn joint_step1_into(joint: usize, j: &JointInput, out: &mut JointStep1) -> Result<(), PlanError> {
    let b = brake(j.p0, j.v0, j.vm, j.a);
    let Some(s) = step1(j.pf - b.p, b.v, j.vf, j.vm, j.a) else {
        return Err(PlanError::InfeasibleDuration {
            joint,
            value: f64::NAN,
            bound: f64::NAN,
        });
    };
    out.brake = b;
    out.t_min = b.dt + s.t_min;
    out.blocked = s.blocked.map(|(lo, hi)| (b.dt + lo, b.dt + hi));
    out.inner = s;
    Ok(())
}

#[inline(always)]
fn with_brake(mut p: Profile, j: &JointInput, b: &Brake) -> Profile {
    p.prepend(j.p0, j.v0, b.dt, b.a);
    p
}

/// The minimum-time profile, for the joint that sets the time-to-go: used as it is rather than
/// re-solved at (its own minimum) time, which ill-conditioned joints would miss by rounding.
#[inline(always)]
fn min_time_joint(j: &JointInput, s: &JointStep1) -> Profile {
    let b = &s.brake;
    with_brake(single::min_time(b.p, b.v, j.pf, j.vf, &s.inner, j.a), j, b)
}

/// Whether the minimum-time profile obeys the paper's rule: no reversal beyond the one the
/// start velocity forces.
fn min_time_is_forward(j: &JointInput, s: &JointStep1, p: &Profile) -> bool {
    if !is_logical(j) {
        return true;
    }
    let d = j.pf - j.p0;
    let dir = if d != 0.0 { d.signum() } else { -j.v0.signum() };
    let b = &s.brake;
    let (u0, dn) = (dir * b.v, dir * (j.pf - b.p));
    if dn < 0.0 || u0 * u0 > 2.0 * j.a * dn {
        return true; // the overshoot is forced
    }
    let skip = usize::from(b.dt > 0.0);
    p.min_velocity_after(skip, dir) >= u0.fmin(0.0) - 1e-12 * j.vm
}

/// Exact arrival in `t` (s), written into `out`.
#[inline(always)]
fn exact_joint(j: &JointInput, s: &JointStep1, t: f64, shape: Shape, out: &mut Profile) -> bool {
    let b = &s.brake;
    if !single::fixed(b.p, b.v, j.pf, j.vf, j.vm, j.a, t - b.dt, shape, -j.vm, out) {
        return false;
    }
    out.prepend(j.p0, j.v0, b.dt, b.a);
    true
}

/// The paper's rule in `t` (s), written into `out`: exact if possible without reversing, else
/// relaxed final velocity. Returns whether it was relaxed, `None` when no plan exists.
fn paper_joint(
    j: &JointInput,
    s: &JointStep1,
    t: f64,
    shape: Shape,
    out: &mut Profile,
) -> Option<bool> {
    if !is_logical(j) {
        return exact_joint(j, s, t, shape, out).then_some(false);
    }
    let b = &s.brake;
    let d = j.pf - j.p0;
    let dir = if d != 0.0 {
        d.signum()
    } else if j.v0 != 0.0 {
        -j.v0.signum()
    } else {
        1.0
    };
    // normalised: moving forward
    let (mut q0, mut u0, qf, uf) = (dir * b.p, dir * b.v, dir * j.pf, dir * j.vf);
    let mut t_left = t - b.dt;
    let mut back = None;
    if u0 < 0.0 {
        // the brake and return a start velocity pointing away forces, at full acceleration
        let dt = -u0 / j.a;
        back = Some((q0, u0, dt));
        q0 -= 0.5 * u0 * u0 / j.a;
        u0 = 0.0;
        t_left -= dt;
        if t_left < -1e-12 * t.fmax(f64::MIN_POSITIVE) {
            return None;
        }
        t_left = t_left.fmax(0.0);
    }
    let vm = j.vm;
    let a = j.a;
    let relaxed = if qf < q0 || u0 * u0 > 2.0 * a * (qf - q0) {
        // too fast to stop short of the target: the overshoot and return are forced; it arrives
        // as asked if it can, else at rest, else as near the asked velocity as it can
        if single::fixed(q0, u0, qf, uf, vm, a, t_left, shape, -vm, out) {
            false
        } else if single::fixed(q0, u0, qf, 0.0, vm, a, t_left, shape, -vm, out) {
            uf != 0.0
        } else {
            last_resort(q0, u0, qf, uf, vm, a, t_left, out)?
        }
    } else {
        // mirroring leaves blocked intervals alone: reuse step one unless a brake was added.
        // From rest (u0 = 0, uf ≥ 0, d ≥ 0) only the down-up kind can have both roots, and only
        // where its q = −a·d + uf²/2 (the same bits step one computes) is not negative.
        let blocked = match back {
            None => s.inner.blocked,
            Some(_) if !(a * -(qf - q0) + 0.5 * (0.0 + uf * uf) >= 0.0) => None,
            Some(_) => step1(qf - q0, u0, uf, vm, a).and_then(|s| s.blocked),
        }
        .is_some_and(|(lo, _)| t_left > lo);
        let vtol = 1e-12 * vm;
        // the shape asked for, else the trapezoid, neither reversing; the trapezoid is not
        // built twice where the first try already fell back to it
        let forward = |out: &mut Profile| {
            let (ok, from) = single::fixed_from(q0, u0, qf, uf, vm, a, t_left, shape, 0.0, out);
            (ok && out.min_velocity_after(0, 1.0) >= -vtol)
                || (from == Shape::Spread
                    && single::fixed(q0, u0, qf, uf, vm, a, t_left, Shape::Trapezoid, 0.0, out)
                    && out.min_velocity_after(0, 1.0) >= -vtol)
        };
        if !blocked && forward(out) {
            false
        } else if let Some(w) = single::relaxed(q0, u0, qf, uf, a, t_left, out) {
            w != uf
        } else {
            last_resort(q0, u0, qf, uf, vm, a, t_left, out)?
        }
    };
    if let Some((q, u, dt)) = back {
        out.prepend(q, u, dt, a);
    }
    if dir < 0.0 {
        out.negate();
    }
    out.prepend(j.p0, j.v0, b.dt, b.a);
    Some(relaxed)
}

/// Arrive on time with the reachable final velocity nearest to the asked one, whatever its sign.
#[allow(clippy::too_many_arguments)]
fn last_resort(
    q0: f64,
    u0: f64,
    qf: f64,
    uf: f64,
    vm: f64,
    a: f64,
    t: f64,
    out: &mut Profile,
) -> Option<bool> {
    let w = single::nearest_final_velocity(qf - q0, u0, uf, vm, a, t)?;
    single::fixed(q0, u0, qf, w, vm, a, t, Shape::Trapezoid, -vm, out).then_some(w != uf)
}

fn joint_input<const N: usize>(problem: &Problem<N>, i: usize) -> JointInput {
    JointInput {
        p0: problem.position[i],
        v0: problem.velocity[i],
        pf: problem.target_position[i],
        vf: problem.target_velocity[i],
        vm: problem.max_velocity[i],
        a: problem.max_acceleration[i],
    }
}

/// The smallest duration ≥ `t` (s) that lies in no blocked interval.
fn unblocked_duration(
    mut t: f64,
    blocked: impl Iterator<Item = Option<(f64, f64)>> + Clone,
) -> f64 {
    // each interval can push t at most once (t only grows), so N + 1 passes suffice
    let n = blocked.clone().count();
    for _ in 0..=n {
        let mut moved = false;
        for (lo, hi) in blocked.clone().flatten() {
            if t > lo && t < hi {
                t = hi;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    t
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
    if N == 0 {
        return Err(PlanError::NoJoints { joint: 0 });
    }
    let mut steps = [JointStep1::NONE; N];
    let mut t_slow: f64 = 0.0;
    for (i, step) in steps.iter_mut().enumerate() {
        let j = joint_input(problem, i);
        validate(
            i,
            &j,
            problem.min_position[i],
            problem.max_position[i],
            options.reject_illogical,
        )?;
        joint_step1_into(i, &j, step)?;
        if !(step.t_min <= MAX_DURATION) {
            return Err(PlanError::DurationOverflow { joint: i, value: step.t_min, bound: MAX_DURATION });
        }
        t_slow = t_slow.fmax(step.t_min);
    }
    let tr = out;
    tr.duration = t_slow;
    for i in 0..N {
        tr.min_durations[i] = steps[i].t_min;
        tr.blocked[i] = steps[i].blocked;
    }
    tr.relaxed = [false; N];
    tr.daring = [false; N];
    tr.extended = false;
    let exact_t = || unblocked_duration(t_slow, steps.iter().map(|s| s.blocked));
    let mut duration = t_slow;
    let mut done = false;
    if options.sync == Sync::Paper {
        done = true;
        for i in 0..N {
            let j = joint_input(problem, i);
            if steps[i].t_min == t_slow {
                let p = min_time_joint(&j, &steps[i]);
                if min_time_is_forward(&j, &steps[i], &p) {
                    tr.profiles[i] = p;
                    continue;
                }
            }
            match paper_joint(&j, &steps[i], t_slow, options.shape, &mut tr.profiles[i]) {
                Some(r) => tr.relaxed[i] = r,
                None => {
                    done = false;
                    tr.extended = true;
                    break;
                }
            }
        }
    }
    if !done {
        duration = exact_t();
        if !(duration <= MAX_DURATION) {
            // Only a blocked interval's far end can pass the bound here; name its joint.
            let joint = (0..N).find(|&i| steps[i].blocked.is_some_and(|(_, hi)| !(hi <= MAX_DURATION))).unwrap_or(0);
            return Err(PlanError::DurationOverflow { joint, value: duration, bound: MAX_DURATION });
        }
        tr.relaxed = [false; N];
        for i in 0..N {
            let j = joint_input(problem, i);
            if steps[i].t_min == duration {
                tr.profiles[i] = min_time_joint(&j, &steps[i]);
                continue;
            }
            if !exact_joint(&j, &steps[i], duration, options.shape, &mut tr.profiles[i]) {
                return Err(PlanError::InfeasibleDuration {
                    joint: i,
                    value: duration,
                    bound: steps[i].t_min,
                });
            }
        }
    }
    for p in tr.profiles.iter_mut() {
        p.set_duration(duration);
    }
    for i in 0..N {
        let (min, max) = (problem.min_position[i], problem.max_position[i]);
        let (peak_speed, peak_acceleration) = if min == f64::NEG_INFINITY && max == f64::INFINITY {
            tr.profiles[i].peaks()
        } else {
            let (lo, hi, peak_speed, peak_acceleration) = tr.profiles[i].envelope();
            if lo < min {
                return Err(PlanError::PathOutOfRange {
                    joint: i,
                    value: lo,
                    bound: min,
                });
            }
            if hi > max {
                return Err(PlanError::PathOutOfRange {
                    joint: i,
                    value: hi,
                    bound: max,
                });
            }
            (peak_speed, peak_acceleration)
        };
        // The last word on every plan: its segments, integrated, end on the target, up to what
        // representing instants near the end costs (f64 time resolution at the duration, at the
        // joint's speed and acceleration limit). A move whose distance is lost in rounding
        // against its braking distance (v²/2a, at extreme ratios of scale) fails here rather
        // than being returned wrong.
        let pscale = problem.position[i].abs().fmax(problem.target_position[i].abs()) + peak_speed * duration;
        let vscale = problem.max_velocity[i].fmax(problem.velocity[i].abs());
        let apeak = peak_acceleration.fmax(problem.max_acceleration[i]);
        if !tr.profiles[i].lands(1e-8, pscale, vscale, peak_speed, apeak) {
            return Err(PlanError::PrecisionLoss {
                joint: i,
                value: tr.profiles[i].end_position(),
                bound: problem.target_position[i],
            });
        }
        tr.daring[i] = peak_speed > options.daring_fraction * problem.max_velocity[i];
    }
    tr.duration = duration;
    Ok(())
}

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
        single::min_time(s.brake.p, s.brake.v, pf, vf, &s.inner, amax),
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
    if exact_joint(&j, &s, duration.fmax(s.t_min), shape, &mut out) {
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
    let relaxed = paper_joint(&j, &s, duration.fmax(s.t_min), shape, &mut profile).ok_or(err)?;
    Ok(FixedTimeOutcome {
        final_velocity: profile.final_velocity(),
        profile,
        relaxed,
    })
}

#[cfg(test)]
mod tests;
