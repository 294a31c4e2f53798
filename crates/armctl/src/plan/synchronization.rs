//! Synchronisation: the N joints' common time-to-go from their step-one results, each joint
//! replanned to it under the chosen [`Synchronization`] policy, and the checks every plan passes
//! before it is returned. One core over a run-time joint count serves both the const-generic
//! entry ([`plan_into`](super::plan_into)) and the run-time one
//! ([`plan_any_dof_into`](super::plan_any_dof_into)).

// NaN-aware comparisons (`!(x > 0.0)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Joint loops index several parallel slices; an index reads best there.
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use super::brake::Brake;
use super::error::PlanError;
use super::per_direction as pd;
use super::profile::{Profile, Select};
use super::step1::joint_step1_into;
use super::step1::{min_time, step1, JointStep1};
use super::step2;
use super::validation::{is_logical, validate, JointInput, MAX_DURATION};
use super::{PlanOptions, Shape, Synchronization};

/// The inputs of a plan of `n` joints, one slice of length `n` per quantity (units as
/// [`Problem`](super::Problem)).
pub(crate) struct Inputs<'a> {
    pub position: &'a [f64],
    pub velocity: &'a [f64],
    pub target_position: &'a [f64],
    pub target_velocity: &'a [f64],
    pub max_velocity: &'a [f64],
    pub max_acceleration: &'a [f64],
    pub min_position: &'a [f64],
    pub max_position: &'a [f64],
    /// Per-direction lower limits (rad/s, rad/s²; negative); `None`: −max.
    pub min_velocity: Option<&'a [f64]>,
    pub min_acceleration: Option<&'a [f64]>,
}

impl Inputs<'_> {
    #[inline(always)]
    fn joint(&self, i: usize) -> JointInput {
        JointInput {
            p0: self.position[i],
            v0: self.velocity[i],
            pf: self.target_position[i],
            vf: self.target_velocity[i],
            vm: self.max_velocity[i],
            a: self.max_acceleration[i],
            vmin: self.min_velocity.map_or(-self.max_velocity[i], |m| m[i]),
            amin: self
                .min_acceleration
                .map_or(-self.max_acceleration[i], |m| m[i]),
        }
    }
}

/// Where a plan of `n` joints is written: one slice of length `n` per per-joint result.
pub(crate) struct Outputs<'a> {
    pub profiles: &'a mut [Profile],
    pub min_durations: &'a mut [f64],
    pub blocked: &'a mut [Option<(f64, f64)>],
    pub relaxed: &'a mut [bool],
    pub daring: &'a mut [bool],
    pub overspeed: &'a mut [bool],
    pub duration: &'a mut f64,
    pub extended: &'a mut bool,
}

#[inline(always)]
pub(crate) fn with_brake(mut p: Profile, j: &JointInput, b: &Brake) -> Profile {
    p.prepend(j.p0, j.v0, b.dt, b.a);
    p
}

/// The minimum-time profile, for the joint that sets the time-to-go: used as it is rather than
/// re-solved at (its own minimum) time, which ill-conditioned joints would miss by rounding.
#[inline(always)]
pub(crate) fn min_time_joint(j: &JointInput, s: &JointStep1) -> Profile {
    let b = &s.brake;
    if j.symmetric() {
        with_brake(min_time(b.p, b.v, j.pf, j.vf, &s.inner, j.a), j, b)
    } else {
        with_brake(pd::min_time(b.p, b.v, j.pf, j.vf, &s.inner, j.lim()), j, b)
    }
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
    // the stopping slope and speed scale in the frame of travel
    let (stop, vm) = if j.symmetric() {
        (j.a, j.vm)
    } else {
        let f = j.lim().frame(dir);
        (f.dn, f.hi)
    };
    if dn < 0.0 || u0 * u0 > 2.0 * stop * dn {
        return true; // the overshoot is forced
    }
    let skip = usize::from(b.dt > 0.0);
    p.min_velocity_after(skip, dir) >= u0.fmin(0.0) - 1e-12 * vm
}

/// The direction of travel of a joint (±1) and the top of its no-overspeeding band in that
/// direction (rad/s): the higher of its start velocity (braked to its limit) and its final
/// velocity, measured in the direction of travel, within [0, `vm`]. With the band off, `vm`.
#[inline(always)]
pub(crate) fn band(j: &JointInput, s: &JointStep1) -> (f64, f64) {
    let dir = step2::direction(j.pf - j.p0, j.v0, j.vf);
    let vm = if j.symmetric() {
        j.vm
    } else {
        j.lim().frame(dir).hi
    };
    (dir, (dir * s.brake.v).fmax(dir * j.vf).fclamp(0.0, vm))
}

/// The speed of travel a joint's replan may use (rad/s): the top of its band where
/// `forbid_overspeed` is set, else its limit (with per-direction limits `f64::INFINITY`: the
/// limit of whichever direction it travels in).
#[inline(always)]
fn cap(j: &JointInput, s: &JointStep1, forbid_overspeed: bool) -> f64 {
    if forbid_overspeed {
        band(j, s).1
    } else if j.symmetric() {
        j.vm
    } else {
        f64::INFINITY
    }
}

/// Exact arrival in `t` (s), written into `out`, the speed of travel kept within `cap` (rad/s)
/// where the distance allows; where it does not, the trapezoid, which is the lowest peak speed
/// that covers the distance.
#[inline(always)]
pub(crate) fn exact_joint(
    j: &JointInput,
    s: &JointStep1,
    t: f64,
    shape: Shape,
    cap: f64,
    out: &mut Profile,
) -> bool {
    let b = &s.brake;
    let tb = t - b.dt;
    if !j.symmetric() {
        let l = j.lim();
        let top = l.frame(step2::direction(j.pf - b.p, b.v, j.vf)).hi;
        if !(pd::fixed(b.p, b.v, j.pf, j.vf, l, cap, tb, shape, out)
            || (cap < top
                && pd::fixed(
                    b.p,
                    b.v,
                    j.pf,
                    j.vf,
                    l,
                    f64::INFINITY,
                    tb,
                    Shape::Trapezoid,
                    out,
                )))
        {
            return false;
        }
        out.prepend(j.p0, j.v0, b.dt, b.a);
        return true;
    }
    if !(step2::fixed(b.p, b.v, j.pf, j.vf, j.vm, cap, j.a, tb, shape, out)
        || (cap < j.vm
            && step2::fixed(
                b.p,
                b.v,
                j.pf,
                j.vf,
                j.vm,
                j.vm,
                j.a,
                tb,
                Shape::Trapezoid,
                out,
            )))
    {
        return false;
    }
    out.prepend(j.p0, j.v0, b.dt, b.a);
    true
}

/// The paper's rule in `t` (s), written into `out`: exact if possible without reversing, else
/// relaxed final velocity. Returns whether it was relaxed, `None` when no plan exists. `cap`
/// (rad/s) bounds the speed of travel as in [`exact_joint`].
pub(crate) fn paper_joint(
    j: &JointInput,
    s: &JointStep1,
    t: f64,
    shape: Shape,
    cap: f64,
    out: &mut Profile,
) -> Option<bool> {
    if !is_logical(j) {
        return exact_joint(j, s, t, shape, cap, out).then_some(false);
    }
    if !j.symmetric() {
        return paper_joint_pd(j, s, t, shape, cap, out);
    }
    let b = &s.brake;
    let dir = step2::direction(j.pf - j.p0, j.v0, j.vf);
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
        // as asked if it can, else with the reachable final velocity nearest the asked one
        if step2::fixed(q0, u0, qf, uf, vm, vm, a, t_left, shape, out) {
            false
        } else {
            last_resort(q0, u0, qf, uf, vm, a, t_left, shape, out)?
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
        // the shape asked for within the band, else the lowest peak speed above it; never
        // moving backward
        let forward = |out: &mut Profile| {
            step2::fixed_forward(q0, u0, qf, uf, vm, cap, a, t_left, shape, out)
                || (cap < vm
                    && step2::fixed_forward(
                        q0,
                        u0,
                        qf,
                        uf,
                        vm,
                        vm,
                        a,
                        t_left,
                        Shape::Trapezoid,
                        out,
                    ))
        };
        if !blocked && forward(out) {
            false
        } else if let Some(w) = step2::relaxed(q0, u0, qf, uf, a, t_left, out) {
            w != uf
        } else {
            last_resort(q0, u0, qf, uf, vm, a, t_left, shape, out)?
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

/// [`paper_joint`] with per-direction limits: the same rule in the frame of travel, whose
/// limits are the joint's own or their mirror image.
fn paper_joint_pd(
    j: &JointInput,
    s: &JointStep1,
    t: f64,
    shape: Shape,
    cap: f64,
    out: &mut Profile,
) -> Option<bool> {
    let b = &s.brake;
    let dir = step2::direction(j.pf - j.p0, j.v0, j.vf);
    let f = j.lim().frame(dir);
    let (mut q0, mut u0, qf, uf) = (dir * b.p, dir * b.v, dir * j.pf, dir * j.vf);
    let mut t_left = t - b.dt;
    let mut back = None;
    if u0 < 0.0 {
        // the brake and return a start velocity pointing away forces, at full acceleration
        let dt = -u0 / f.up;
        back = Some((q0, u0, dt));
        q0 -= 0.5 * u0 * u0 / f.up;
        u0 = 0.0;
        t_left -= dt;
        if t_left < -1e-12 * t.fmax(f64::MIN_POSITIVE) {
            return None;
        }
        t_left = t_left.fmax(0.0);
    }
    let last = |out: &mut Profile| {
        let w = pd::nearest_final_velocity(qf - q0, u0, uf, f, t_left)?;
        pd::fixed(q0, u0, qf, w, f, f64::INFINITY, t_left, shape, out).then_some(w != uf)
    };
    let relaxed = if qf < q0 || u0 * u0 > 2.0 * f.dn * (qf - q0) {
        // too fast to stop short of the target: the overshoot and return are forced
        if pd::fixed(q0, u0, qf, uf, f, f64::INFINITY, t_left, shape, out) {
            false
        } else {
            last(out)?
        }
    } else {
        // a blocked interval is the same in the mirror frame with mirrored limits
        let blocked = match back {
            None => s.inner.blocked,
            Some(_) => pd::step1(qf - q0, u0, uf, f).and_then(|s| s.blocked),
        }
        .is_some_and(|(lo, _)| t_left > lo);
        let cap = cap.fmin(f.hi);
        let forward = |out: &mut Profile| {
            pd::fixed_forward(q0, u0, qf, uf, f, cap, t_left, shape, out)
                || (cap < f.hi
                    && pd::fixed_forward(q0, u0, qf, uf, f, f.hi, t_left, Shape::Trapezoid, out))
        };
        if !blocked && forward(out) {
            false
        } else if let Some(w) = pd::relaxed(q0, u0, qf, uf, f, t_left, out) {
            w != uf
        } else {
            last(out)?
        }
    };
    if let Some((q, u, dt)) = back {
        out.prepend(q, u, dt, f.up);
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
    shape: Shape,
    out: &mut Profile,
) -> Option<bool> {
    let w = step2::nearest_final_velocity(qf - q0, u0, uf, vm, a, t)?;
    step2::fixed(q0, u0, qf, w, vm, vm, a, t, shape, out).then_some(w != uf)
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

/// Plans `steps.len()` joints (every slice of `input` and `out` has that length; `steps` is
/// scratch for step one). Inlined into each entry, so the const-generic one keeps its constant
/// joint count.
#[inline(always)]
pub(crate) fn plan_core(
    input: &Inputs<'_>,
    options: &PlanOptions,
    steps: &mut [JointStep1],
    out: Outputs<'_>,
) -> Result<(), PlanError> {
    let n = steps.len();
    if n == 0 {
        return Err(PlanError::NoJoints { joint: 0 });
    }
    if !(options.daring_fraction > 0.0 && options.daring_fraction <= f64::MAX) {
        return Err(PlanError::InvalidOption {
            name: "daring_fraction",
            value: options.daring_fraction,
        });
    }
    let mut t_slow: f64 = 0.0;
    for (i, step) in steps.iter_mut().enumerate() {
        let j = input.joint(i);
        validate(
            i,
            &j,
            input.min_position[i],
            input.max_position[i],
            options.reject_illogical,
        )?;
        joint_step1_into(i, &j, step)?;
        if !(step.t_min <= MAX_DURATION) {
            return Err(PlanError::DurationOverflow {
                joint: i,
                value: step.t_min,
                bound: MAX_DURATION,
            });
        }
        t_slow = t_slow.fmax(step.t_min);
    }
    let tr = out;
    *tr.duration = t_slow;
    for i in 0..n {
        tr.min_durations[i] = steps[i].t_min;
        tr.blocked[i] = steps[i].blocked;
    }
    tr.relaxed.fill(false);
    tr.daring.fill(false);
    tr.overspeed.fill(false);
    *tr.extended = false;
    let exact_t = || unblocked_duration(t_slow, steps.iter().map(|s| s.blocked));
    let mut duration = t_slow;
    let mut done = false;
    if options.synchronization == Synchronization::Paper {
        done = true;
        for i in 0..n {
            let j = input.joint(i);
            if steps[i].t_min == t_slow {
                let p = min_time_joint(&j, &steps[i]);
                if min_time_is_forward(&j, &steps[i], &p) {
                    tr.profiles[i] = p;
                    continue;
                }
            }
            let cap = cap(&j, &steps[i], options.forbid_overspeed);
            match paper_joint(
                &j,
                &steps[i],
                t_slow,
                options.shape,
                cap,
                &mut tr.profiles[i],
            ) {
                Some(r) => tr.relaxed[i] = r,
                None => {
                    done = false;
                    *tr.extended = true;
                    break;
                }
            }
        }
    }
    if !done {
        duration = exact_t();
        if !(duration <= MAX_DURATION) {
            // Only a blocked interval's far end can pass the bound here; name its joint.
            let joint = (0..n)
                .find(|&i| {
                    steps[i]
                        .blocked
                        .is_some_and(|(_, hi)| !(hi <= MAX_DURATION))
                })
                .unwrap_or(0);
            return Err(PlanError::DurationOverflow {
                joint,
                value: duration,
                bound: MAX_DURATION,
            });
        }
        tr.relaxed.fill(false);
        for i in 0..n {
            let j = input.joint(i);
            if steps[i].t_min == duration {
                tr.profiles[i] = min_time_joint(&j, &steps[i]);
                continue;
            }
            let cap = cap(&j, &steps[i], options.forbid_overspeed);
            if !exact_joint(
                &j,
                &steps[i],
                duration,
                options.shape,
                cap,
                &mut tr.profiles[i],
            ) {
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
    for i in 0..n {
        let (min, max) = (input.min_position[i], input.max_position[i]);
        if min != f64::NEG_INFINITY || max != f64::INFINITY {
            let (lo, hi, _, _) = tr.profiles[i].envelope();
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
        }
        // The last word on every plan: its segments, integrated, end on the target (1e-9 of the
        // positions it passes through), up to what representing instants near the end costs
        // (f64 time resolution at the duration, at its peak speed and acceleration). A move
        // whose distance is lost in rounding against its braking distance (v²/2a, at extreme
        // ratios of scale) fails here rather than being returned wrong.
        let peak_speed = match tr.profiles[i].landing(1e-9) {
            Ok(v) => v,
            Err(m) => {
                return Err(PlanError::PrecisionLoss {
                    joint: i,
                    quantity: m.quantity,
                    value: m.value,
                    bound: m.target,
                    allowed: m.allowed,
                })
            }
        };
        let j = input.joint(i);
        if !j.symmetric() {
            if let Err(m) = tr.profiles[i].integrated_landing(1e-9) {
                return Err(PlanError::PrecisionLoss {
                    joint: i,
                    quantity: m.quantity,
                    value: m.value,
                    bound: m.target,
                    allowed: m.allowed,
                });
            }
        }
        tr.daring[i] = if j.symmetric() {
            peak_speed > options.daring_fraction * input.max_velocity[i]
        } else {
            // a fraction of the limit of the direction it moves in at each instant
            let (lo, hi) = tr.profiles[i].velocity_range();
            hi > options.daring_fraction * j.vm || lo < options.daring_fraction * j.vmin
        };
    }
    if options.forbid_overspeed {
        for i in 0..n {
            // faster than the band's top in the direction of travel, after the brake of a start
            // above the limit (which only slows)
            let j = input.joint(i);
            let (dir, top) = band(&j, &steps[i]);
            let skip = usize::from(steps[i].brake.dt > 0.0);
            let fastest = -tr.profiles[i].min_velocity_after(skip, -dir);
            let vm = if j.symmetric() {
                j.vm
            } else {
                j.lim().frame(dir).hi
            };
            tr.overspeed[i] = fastest > top + 1e-9 * vm;
        }
    }
    *tr.duration = duration;
    Ok(())
}
