//! Third-order ("jerk-limited") planning: each joint from any position, velocity and
//! acceleration to any target position, velocity and acceleration with its velocity,
//! acceleration and jerk limits, all joints arriving together.
//!
//! The second-order planner ([`plan`](super::plan)) steps the acceleration at its corners, so a
//! drive must step its torque; a real drive limits how fast torque can change. Here the
//! acceleration is continuous and its slope (the jerk) bounded by `max_jerk`.
//!
//! # Method
//!
//! The triple integrator is linear and its limits are boxes, so at a fixed duration τ the end
//! positions a joint can reach with the target velocity and acceleration form an interval
//! [P₋(τ), P₊(τ)] (the reachable set is convex). Its ends are reached by bang-bang profiles
//! (Pontryagin: jerk +, −, + for the highest end, with plateaus at the acceleration limits and
//! a cruise at the velocity limit inserted), computed in closed form; any position in between
//! by a blend of the two (their jerks weighted; every limit holds for the blend because it holds
//! for both). So:
//!
//! * **Step one** — a joint can take duration τ when its target lies in [P₋(τ), P₊(τ)]. The
//!   least such τ is its minimum time (at it, the target is an end of the interval and the
//!   profile is time-optimal); beyond it at most two *blocked intervals* of durations it
//!   cannot take (a fast start toward a near target: it can arrive by slowing down only up to
//!   some time, and by passing the target and coming back only from a later one).
//! * **Synchronisation** — [`Synchronization::Exact`]: the smallest duration at least every
//!   joint's minimum and in no joint's blocked interval, every joint arriving exactly (Ruckig's
//!   time synchronisation). [`Synchronization::Paper`]: the slowest joint's minimum time; a
//!   joint that cannot take it gives up final velocity and acceleration — both scaled by the
//!   largest factor in [0, 1] with which it can (chapter 6: "sacrifice the final velocity to
//!   save the distance"); where even arriving at rest is impossible the Exact duration is used
//!   ([`JerkTrajectory::extended`]).
//! * **Step two** — each joint's profile of the common duration: the blend of its two extremes
//!   that ends on its target (the slowest joint's is its time-optimal profile).
//!
//! A start outside the limits (an acceleration beyond them, or a velocity that is or will be
//! beyond them however fast the acceleration is brought back) is first braked: jerk toward the
//! inside, holding the far acceleration limit where it is reached, until the state is one from
//! which the limits can be kept.
//!
//! Work is bounded: closed forms, a golden-section search of [`JERK_GOLDEN_STEPS`] steps and
//! bisections of [`JERK_BISECTION_STEPS`] steps per joint; no allocation. Units: rad (or m), rad/s,
//! rad/s², rad/s³, s.

// Joint loops index several parallel arrays; an index reads best there.
#![allow(clippy::needless_range_loop)]

mod any_dof;
mod joint;
mod phase;
mod profile;
#[cfg(test)]
mod tests;
mod validate;

pub use any_dof::{
    plan_jerk_any_dof, plan_jerk_any_dof_into, AnyDofJerkProblem, AnyDofJerkTrajectory,
};
pub use profile::{JerkProfile, JerkSegment, JerkState, MAX_JERK_SEGMENTS};

use super::validation::finite;
use super::{PlanError, Synchronization};
use crate::MAX_DOF;
use joint::{Durations, Lim3};
use phase::*;
use validate::*;

/// Steps of each joint's golden-section search for the turning point of an extreme end position.
pub const JERK_GOLDEN_STEPS: usize = 90;
/// Steps of each bisection (each joint runs at most four in step one).
pub const JERK_BISECTION_STEPS: usize = 110;
/// Largest magnitude of a position (rad, m), velocity, acceleration or limit the third-order
/// planner takes (its closed forms cube times).
pub const MAX_MAGNITUDE_3: f64 = 1e8;
/// Smallest velocity, acceleration or jerk limit the third-order planner takes.
pub const MIN_LIMIT_3: f64 = 1e-8;

/// A third-order planning problem for N joints. Units: rad (or m), rad/s, rad/s², rad/s³.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkProblem<const N: usize> {
    /// Start positions (rad).
    pub position: [f64; N],
    /// Start velocities (rad/s); may lie outside the velocity limits (braked first).
    pub velocity: [f64; N],
    /// Start accelerations (rad/s²); may lie outside the acceleration limits (braked first).
    pub acceleration: [f64; N],
    /// Target positions (rad).
    pub target_position: [f64; N],
    /// Target velocities (rad/s), within the velocity limits.
    pub target_velocity: [f64; N],
    /// Target accelerations (rad/s²), within the acceleration limits.
    pub target_acceleration: [f64; N],
    /// Velocity limits (rad/s), positive.
    pub max_velocity: [f64; N],
    /// Acceleration limits (rad/s²), positive.
    pub max_acceleration: [f64; N],
    /// Jerk limits (rad/s³), positive.
    pub max_jerk: [f64; N],
    /// Lower velocity limits (rad/s), negative; `None`: −`max_velocity`.
    pub min_velocity: Option<[f64; N]>,
    /// Lower acceleration limits (rad/s²), negative; `None`: −`max_acceleration`.
    pub min_acceleration: Option<[f64; N]>,
    /// Lower position bounds (rad); `-inf` = unbounded.
    pub min_position: [f64; N],
    /// Upper position bounds (rad); `+inf` = unbounded.
    pub max_position: [f64; N],
}

impl<const N: usize> JerkProblem<N> {
    /// Rest to rest (zero start and target velocity and acceleration), unbounded positions:
    /// from `position` to `target_position` (rad) within `max_velocity` (rad/s),
    /// `max_acceleration` (rad/s²) and `max_jerk` (rad/s³).
    pub fn rest_to_rest(
        position: [f64; N],
        target_position: [f64; N],
        max_velocity: [f64; N],
        max_acceleration: [f64; N],
        max_jerk: [f64; N],
    ) -> Self {
        Self {
            position,
            velocity: [0.0; N],
            acceleration: [0.0; N],
            target_position,
            target_velocity: [0.0; N],
            target_acceleration: [0.0; N],
            max_velocity,
            max_acceleration,
            max_jerk,
            min_velocity: None,
            min_acceleration: None,
            min_position: [f64::NEG_INFINITY; N],
            max_position: [f64::INFINITY; N],
        }
    }
}

/// Options of [`plan_jerk`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkOptions {
    /// Synchronisation policy (default [`Synchronization::Paper`]; see the module
    /// documentation).
    pub synchronization: Synchronization,
    /// Refuse illogical calls (default true): a target velocity against the displacement, or
    /// non-zero with zero displacement. With false they are planned (overshoot and return).
    pub reject_illogical: bool,
    /// Phase synchronisation (default false): where the start and target velocities and
    /// accelerations all lie along the displacement (each joint's the same multiple of its own
    /// displacement: a move from rest to rest is the common case), every joint follows the
    /// straight line from start to target in joint space, at the time-optimal pace the
    /// tightest joint's limits allow along it ([`JerkTrajectory::phase_synchronized`]). Where
    /// they do not, the plan is synchronised as `synchronization` says.
    pub phase: bool,
}

impl Default for JerkOptions {
    fn default() -> Self {
        Self {
            synchronization: Synchronization::Paper,
            reject_illogical: true,
            phase: false,
        }
    }
}

/// A synchronised third-order plan for N joints; sample it with [`JerkTrajectory::at`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkTrajectory<const N: usize> {
    profiles: [JerkProfile; N],
    duration: f64,
    min_durations: [f64; N],
    blocked: [[Option<(f64, f64)>; 2]; N],
    relaxed: [bool; N],
    extended: bool,
    phase: bool,
}

impl<const N: usize> Default for JerkTrajectory<N> {
    fn default() -> Self {
        Self {
            profiles: [JerkProfile::default(); N],
            duration: 0.0,
            min_durations: [0.0; N],
            blocked: [[None; 2]; N],
            relaxed: [false; N],
            extended: false,
            phase: false,
        }
    }
}

impl<const N: usize> JerkTrajectory<N> {
    /// Common duration (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Each joint's own minimum time (s), its brake included.
    pub fn min_durations(&self) -> [f64; N] {
        self.min_durations
    }
    /// Each joint's blocked intervals (s, s): durations after its minimum it cannot take.
    pub fn blocked_intervals(&self) -> [[Option<(f64, f64)>; 2]; N] {
        self.blocked
    }
    /// Which joints gave up part of their final velocity and acceleration
    /// (`Synchronization::Paper`).
    pub fn relaxed(&self) -> [bool; N] {
        self.relaxed
    }
    /// Whether `Synchronization::Paper` had to take a duration beyond the slowest minimum time.
    pub fn extended(&self) -> bool {
        self.extended
    }
    /// Whether the plan is phase-synchronised ([`JerkOptions::phase`]): every joint on the
    /// straight line from its start to its target, `p_i(t) = p0_i + (pf_i − p0_i)·s(t)`.
    pub fn phase_synchronized(&self) -> bool {
        self.phase
    }
    /// The final state of every joint (rad, rad/s, rad/s²): what each really ends with.
    pub fn final_state(&self) -> [JerkState; N] {
        core::array::from_fn(|i| self.profiles[i].final_state())
    }
    /// Lowest and highest position of each joint during the motion (rad).
    pub fn position_extrema(&self) -> [(f64, f64); N] {
        core::array::from_fn(|i| self.profiles[i].position_extrema())
    }
    /// The state of every joint at time `t` (s); see [`JerkProfile::at`].
    pub fn at(&self, t: f64) -> [JerkState; N] {
        core::array::from_fn(|i| self.profiles[i].at(t))
    }
    /// One joint's profile. Panics if `joint >= N`.
    pub fn profile(&self, joint: usize) -> &JerkProfile {
        &self.profiles[joint]
    }
}

/// One joint's inputs.
#[derive(Debug, Clone, Copy)]
struct Joint3 {
    p0: f64,
    v0: f64,
    a0: f64,
    pf: f64,
    vf: f64,
    af: f64,
    lim: Lim3,
    pmin: f64,
    pmax: f64,
}

impl Joint3 {
    /// A slot for a joint past the joint count (never planned).
    const PLACEHOLDER: Self = Self {
        p0: 0.0,
        v0: 0.0,
        a0: 0.0,
        pf: 0.0,
        vf: 0.0,
        af: 0.0,
        lim: Lim3 {
            vmax: 1.0,
            vmin: -1.0,
            amax: 1.0,
            amin: -1.0,
            j: 1.0,
        },
        pmin: 0.0,
        pmax: 0.0,
    };
}

/// A joint after its brake: the brake's pieces and the state it leaves.
#[derive(Debug, Clone, Copy)]
struct Braked {
    pieces: joint::Phases,
    t: f64,
    p: f64,
    v: f64,
    a: f64,
}

fn braked(x: &Joint3) -> Braked {
    let ph = joint::brake(x.v0, x.a0, &x.lim);
    let (mut p, mut v, mut a) = (x.p0, x.v0, x.a0);
    for k in 0..ph.n {
        (p, v, a) = joint::advance(p, v, a, ph.j[k], ph.t[k]);
    }
    Braked {
        pieces: ph,
        t: ph.duration(),
        p,
        v,
        a,
    }
}

/// The core over the first `n` entries of `inputs`; writes `out`'s first `n` joints.
fn plan_core(
    xs: &[Joint3],
    options: &JerkOptions,
    out: &mut JerkCoreOut<'_>,
) -> Result<(), PlanError> {
    let n = xs.len();
    if n == 0 {
        return Err(PlanError::NoJoints { joint: 0 });
    }
    for (i, x) in xs.iter().enumerate() {
        validate(i, x, options.reject_illogical)?;
    }
    let mut bs = [Braked {
        pieces: joint::Phases::EMPTY,
        t: 0.0,
        p: 0.0,
        v: 0.0,
        a: 0.0,
    }; MAX_DOF];
    let mut ds = [Durations {
        min: 0.0,
        blocked: [None; 2],
    }; MAX_DOF];
    let mut slowest = 0.0f64;
    for (i, x) in xs.iter().enumerate() {
        let b = braked(x);
        let d = joint::durations(b.v, b.a, x.pf - b.p, x.vf, x.af, &x.lim).ok_or(
            PlanError::NoMinimumTime {
                joint: i,
                displacement: x.pf - b.p,
                velocity: b.v,
                target_velocity: x.vf,
            },
        )?;
        // in the joint's own time: brake first
        let shift = |iv: Option<(f64, f64)>| iv.map(|(lo, hi)| (lo + b.t, hi + b.t));
        let d = Durations {
            min: d.min + b.t,
            blocked: [shift(d.blocked[0]), shift(d.blocked[1])],
        };
        if d.min > super::MAX_DURATION {
            return Err(PlanError::DurationOverflow {
                joint: i,
                value: d.min,
                bound: super::MAX_DURATION,
            });
        }
        out.min_durations[i] = d.min;
        out.blocked[i] = d.blocked;
        bs[i] = b;
        ds[i] = d;
        slowest = slowest.max(d.min);
    }
    let common = |ds: &[Durations], mut t: f64| {
        for _ in 0..2 * n + 1 {
            let mut moved = false;
            for d in &ds[..n] {
                let t2 = d.next(t);
                if t2 != t {
                    t = t2;
                    moved = true;
                }
            }
            if !moved {
                break;
            }
        }
        t
    };
    *out.phase = false;
    if options.phase {
        if let Some((line, delta)) = phase_line(xs) {
            // where the line cannot be planned (its limits beyond the planner's scale: joints
            // that barely move) or a joint's copy of it misses its target by more than the
            // margin, the joints are synchronised as the policy says instead
            if phase_profiles(xs, &line, &delta, options.reject_illogical, out).is_ok() {
                return Ok(());
            }
            *out.phase = false;
        }
    }
    let mut exact = common(&ds, slowest);
    let mut tau = exact;
    let mut scales = [1.0; MAX_DOF];
    *out.extended = false;
    if options.synchronization == Synchronization::Paper && exact > slowest {
        // keep the slowest time; relax who cannot take it, if every such joint can
        let mut ok = true;
        for i in 0..n {
            if ds[i].allows(slowest) && takes(&xs[i], &bs[i], slowest) {
                continue;
            }
            match relax(&xs[i], &bs[i], slowest) {
                Some(s) => scales[i] = s,
                None => {
                    ok = false;
                    break;
                }
            }
        }
        if ok {
            tau = slowest;
        } else {
            scales = [1.0; MAX_DOF];
            *out.extended = true;
        }
    }
    // every joint's pieces at the common duration. A duration step one allows but no profile
    // takes lies in a blocked interval step one missed (11 of 10⁶ of Ruckig's problems did,
    // before step one looked for a dip after the crossing; none known now): where every joint
    // arrives on its target, its end is found
    // (the least duration past it the joint takes), kept with the joint's blocked intervals,
    // and the common duration sought again. Bounded: at most 4 such rounds, each at most
    // `FIND_STEPS` profile solves.
    let mut sol = [[(0.0, 0.0); joint::BLEND]; MAX_DOF];
    let mut ks = [0usize; MAX_DOF];
    let mut rounds = 0;
    let mut i = 0;
    while i < n {
        let (x, b) = (&xs[i], &bs[i]);
        let s = scales[i];
        if let Some(k) = joint::fixed_duration(
            b.v,
            b.a,
            x.pf - b.p,
            s * x.vf,
            s * x.af,
            &x.lim,
            tau - b.t,
            &mut sol[i],
        ) {
            ks[i] = k;
            i += 1;
            continue;
        }
        let found = if tau == exact && scales[..n].iter().all(|&s| s == 1.0) && rounds < 4 {
            blocked_end(x, b, tau)
        } else {
            None
        };
        let Some(hi) = found else {
            return Err(PlanError::InfeasibleDuration {
                joint: i,
                value: tau,
                bound: ds[i].min,
            });
        };
        let iv = Some((tau, hi));
        let slot = ds[i].blocked.iter().position(Option::is_none).unwrap_or(1);
        ds[i].blocked[slot] = iv;
        out.blocked[i][slot] = iv;
        exact = common(&ds, hi);
        tau = exact;
        rounds += 1;
        i = 0;
    }
    *out.duration = tau;
    for i in 0..n {
        let (x, b) = (&xs[i], &bs[i]);
        let s = scales[i];
        let (vf, af) = (s * x.vf, s * x.af);
        out.relaxed[i] = s != 1.0;
        let (pieces, k) = (&sol[i], ks[i]);
        let mut all = [(0.0, 0.0); MAX_JERK_SEGMENTS];
        let mut m = 0;
        for q in 0..b.pieces.n {
            all[m] = (b.pieces.t[q], b.pieces.j[q]);
            m += 1;
        }
        for &pc in &pieces[..k] {
            if m < MAX_JERK_SEGMENTS {
                all[m] = pc;
                m += 1;
            }
        }
        finish_joint(i, x, &all[..m], (vf, af), out)?;
    }
    Ok(())
}

/// Joint `i`'s profile from its (duration, jerk) `pieces` into `out`, ending with (vf, af):
/// the pieces must integrate to the target (where f64 cannot resolve the move, a typed
/// `PrecisionLoss` with the margin) and the path stay within the joint's range.
fn finish_joint(
    i: usize,
    x: &Joint3,
    pieces: &[(f64, f64)],
    (vf, af): (f64, f64),
    out: &mut JerkCoreOut<'_>,
) -> Result<(), PlanError> {
    let ((pe, ve, ae), (sp, sv)) = out.profiles[i].set(
        x.p0,
        x.v0,
        x.a0,
        pieces,
        (x.pf, vf, af),
        [x.lim.amax, x.lim.amin],
    );
    // the pieces must integrate to the target: where f64 cannot resolve the move (a ramp
    // lost against the time resolution of a very long plan), refused, with the margin. The
    // margin: rounding of the terms integrated, and the pieces' times solved to 1e-8 of the
    // plan's duration at the joint's velocity range (or acceleration range): a profile
    // stretched to a plan thousands of times its own minimum is solved to about that
    let t_all = out.profiles[i].duration();
    let allowed_p = 1e-9 * (1.0 + x.pf.abs() + sp) + 1e-8 * t_all * (x.lim.vmax - x.lim.vmin);
    let allowed_v = 1e-9 * (1.0 + vf.abs() + sv) + 1e-8 * t_all * (x.lim.amax - x.lim.amin);
    if !((pe - x.pf).abs() <= allowed_p) {
        return Err(PlanError::PrecisionLoss {
            joint: i,
            quantity: "position",
            value: pe,
            bound: x.pf,
            allowed: allowed_p,
        });
    }
    if !((ve - vf).abs() <= allowed_v) {
        return Err(PlanError::PrecisionLoss {
            joint: i,
            quantity: "velocity",
            value: ve,
            bound: vf,
            allowed: allowed_v,
        });
    }
    let allowed_a =
        1e-9 * (1.0 + af.abs() + x.a0.abs() + x.lim.amax - x.lim.amin) + 1e-8 * t_all * x.lim.j;
    if !((ae - af).abs() <= allowed_a) {
        return Err(PlanError::PrecisionLoss {
            joint: i,
            quantity: "acceleration",
            value: ae,
            bound: af,
            allowed: allowed_a,
        });
    }
    let (lo, hi) = out.profiles[i].position_extrema();
    if lo < x.pmin {
        return Err(PlanError::PathOutOfRange {
            joint: i,
            value: lo,
            bound: x.pmin,
        });
    }
    if hi > x.pmax {
        return Err(PlanError::PathOutOfRange {
            joint: i,
            value: hi,
            bound: x.pmax,
        });
    }
    Ok(())
}

/// Whether joint `x` (braked first: `b`) has a profile that ends on its target at `tau` (s).
fn takes(x: &Joint3, b: &Braked, tau: f64) -> bool {
    let mut buf = [(0.0, 0.0); joint::BLEND];
    joint::fixed_duration(
        b.v,
        b.a,
        x.pf - b.p,
        x.vf,
        x.af,
        &x.lim,
        tau - b.t,
        &mut buf,
    )
    .is_some()
}

/// Profile solves at most in [`blocked_end`].
const FIND_STEPS: usize = 24 + 64;

/// The end (s) of the blocked interval that holds `tau` for joint `x`, to 1e-15 of it: durations
/// past `tau` tried at steps growing 4× from 1e-12·τ until one is taken (24 steps: up to 3e2·τ),
/// then bisection between the last refused and the first taken. `None` where none is taken.
fn blocked_end(x: &Joint3, b: &Braked, tau: f64) -> Option<f64> {
    let (mut lo, mut hi) = (tau, f64::NAN);
    let mut step = 1e-12 * tau;
    for _ in 0..24 {
        let t = tau + step;
        if takes(x, b, t) {
            hi = t;
            break;
        }
        lo = t;
        step *= 4.0;
    }
    if hi.is_nan() {
        return None;
    }
    for _ in 0..FIND_STEPS - 24 {
        let m = 0.5 * (lo + hi);
        if !(m > lo && m < hi) || hi - lo <= 1e-15 * hi {
            break;
        }
        if takes(x, b, m) {
            hi = m;
        } else {
            lo = m;
        }
    }
    Some(hi)
}

/// The largest factor s in [0, 1] (bisection) with which joint `x` can end at its target with
/// s·vf and s·af at time `tau` (s); `None` where not even s = 0 works.
fn relax(x: &Joint3, b: &Braked, tau: f64) -> Option<f64> {
    let mut buf = [(0.0, 0.0); joint::BLEND];
    let mut works = |s: f64| {
        joint::fixed_duration(
            b.v,
            b.a,
            x.pf - b.p,
            s * x.vf,
            s * x.af,
            &x.lim,
            tau - b.t,
            &mut buf,
        )
        .is_some()
    };
    if !works(0.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if works(m) {
            lo = m;
        } else {
            hi = m;
        }
    }
    Some(lo)
}

/// Where the core writes.
struct JerkCoreOut<'a> {
    profiles: &'a mut [JerkProfile],
    min_durations: &'a mut [f64],
    blocked: &'a mut [[Option<(f64, f64)>; 2]],
    relaxed: &'a mut [bool],
    duration: &'a mut f64,
    extended: &'a mut bool,
    phase: &'a mut bool,
}

/// Plans a synchronised third-order motion of N joints (N ≤ [`MAX_DOF`]; see the module
/// documentation). Returns a [`PlanError`] for an illegal call; never panics, allocates
/// nothing.
pub fn plan_jerk<const N: usize>(
    problem: &JerkProblem<N>,
    options: &JerkOptions,
) -> Result<JerkTrajectory<N>, PlanError> {
    let mut out = Ok(JerkTrajectory::default());
    if let Ok(tr) = &mut out {
        if let Err(e) = plan_jerk_into(problem, options, tr) {
            out = Err(e);
        }
    }
    out
}

/// [`plan_jerk`] into an existing trajectory (no copy of the result: what a 1 kHz loop that
/// replans wants). On error `out` holds no meaningful plan.
pub fn plan_jerk_into<const N: usize>(
    problem: &JerkProblem<N>,
    options: &JerkOptions,
    out: &mut JerkTrajectory<N>,
) -> Result<(), PlanError> {
    if N > MAX_DOF {
        return Err(PlanError::TooManyJoints {
            joint: MAX_DOF,
            max: MAX_DOF,
            got: N,
        });
    }
    let p = problem;
    let mut xs = [Joint3::PLACEHOLDER; MAX_DOF];
    for i in 0..N {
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
    let tr = out;
    let mut out = JerkCoreOut {
        profiles: &mut tr.profiles,
        min_durations: &mut tr.min_durations,
        blocked: &mut tr.blocked,
        relaxed: &mut tr.relaxed,
        duration: &mut tr.duration,
        extended: &mut tr.extended,
        phase: &mut tr.phase,
    };
    plan_core(&xs[..N], options, &mut out)
}
