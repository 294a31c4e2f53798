//! One joint in third order: the brake, the extremal profiles of a given duration, the set of
//! durations a joint can take (step one) and its profile of a chosen duration (step two).
//!
//! Everything here rests on one fact: the dynamics are linear (jerk integrates to acceleration,
//! velocity, position) and the limits are boxes, so the states a joint can be in at a time τ
//! form a convex set. Hence at a fixed τ the positions at which it can end with the target
//! velocity and acceleration form an interval [P₋(τ), P₊(τ)], and any point of it is reached by
//! blending the two extreme profiles (their jerks, weighted λ and 1 − λ: every limit holds for
//! the blend because it holds for both). The extremes are time-optimal in the sense of
//! Pontryagin's principle: maximising the end position, the jerk's switching function is a
//! convex parabola, so the jerk runs +, −, + (each phase possibly empty) with arcs on the
//! limits inserted — a plateau at the highest acceleration in the first, at the lowest in the
//! last, and a cruise at the highest velocity where the acceleration passes zero. Five closed
//! forms cover those shapes ([`extreme_high`]); the lowest end position is the same problem
//! mirrored.
//!
//! A duration is possible when the target position lies in the interval. P₊ first falls (while
//! a velocity pointing backward is braked) then rises, P₋ the other way, so the possible
//! durations are the minimum onward less at most two blocked intervals, found by a
//! golden-section search and bisections of fixed length (bounded work, no allocation).

// NaN-aware comparisons (`!(x > 0.0)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// One joint's limits in third order: velocity in [`vmin`, `vmax`] (rad/s), acceleration in
/// [`amin`, `amax`] (rad/s²), |jerk| ≤ `j` (rad/s³).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lim3 {
    pub vmax: f64,
    pub vmin: f64,
    pub amax: f64,
    pub amin: f64,
    pub j: f64,
}

impl Lim3 {
    /// The limits seen with positions, velocities and accelerations negated.
    #[inline]
    pub(crate) fn mirror(&self) -> Self {
        Self {
            vmax: -self.vmin,
            vmin: -self.vmax,
            amax: -self.amin,
            amin: -self.amax,
            j: self.j,
        }
    }
    /// Seen backward in time (velocity the same, acceleration negated).
    #[inline]
    fn reversed(&self) -> Self {
        Self {
            vmax: self.vmax,
            vmin: self.vmin,
            amax: -self.amin,
            amin: -self.amax,
            j: self.j,
        }
    }
}

/// Most phases of one extreme profile.
pub(crate) const PHASES: usize = 7;

/// Constant-jerk phases: durations (s) and jerks (rad/s³).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Phases {
    pub t: [f64; PHASES],
    pub j: [f64; PHASES],
    pub n: usize,
}

impl Phases {
    pub(crate) const EMPTY: Self = Self {
        t: [0.0; PHASES],
        j: [0.0; PHASES],
        n: 0,
    };

    #[inline]
    fn push(&mut self, t: f64, j: f64) {
        if self.n < PHASES {
            self.t[self.n] = t;
            self.j[self.n] = j;
            self.n += 1;
        }
    }
    #[inline]
    fn append(&mut self, other: &Phases) {
        for k in 0..other.n {
            self.push(other.t[k], other.j[k]);
        }
    }
    /// Total duration (s).
    #[inline]
    pub(crate) fn duration(&self) -> f64 {
        self.t[..self.n].iter().sum()
    }
    #[inline]
    fn mirrored(mut self) -> Self {
        for k in 0..self.n {
            self.j[k] = -self.j[k];
        }
        self
    }
    #[inline]
    fn reversed(mut self) -> Self {
        self.t[..self.n].reverse();
        self.j[..self.n].reverse();
        self
    }
}

/// The state after `t` seconds of constant jerk `j` from (p, v, a).
#[inline(always)]
pub(crate) fn advance(p: f64, v: f64, a: f64, j: f64, t: f64) -> (f64, f64, f64) {
    (
        p + t * (v + t * (0.5 * a + t * j / 6.0)),
        v + t * (a + 0.5 * t * j),
        a + t * j,
    )
}

/// The time-optimal change from (v, a) to (vt, 0) within [amin, amax] at jerk ±j: up to three
/// phases (jerk, hold, jerk).
#[inline]
fn to_rest_acceleration(v: f64, a: f64, vt: f64, lim: &Lim3) -> Phases {
    let j = lim.j;
    let stop = v + a * a.abs() / (2.0 * j);
    if vt >= stop {
        rise(v, a, vt, lim.amax, j)
    } else {
        rise(-v, -a, -vt, -lim.amin, j).mirrored()
    }
}

/// [`to_rest_acceleration`] for a rise (vt at or above the velocity where the acceleration
/// reaches zero soonest).
#[inline]
fn rise(v: f64, a: f64, vt: f64, amax: f64, j: f64) -> Phases {
    let mut ap = (j * (vt - v) + 0.5 * a * a).max(0.0).sqrt();
    let mut hold = 0.0;
    if ap > amax {
        ap = amax;
        hold = ((vt - v) - (2.0 * amax * amax - a * a) / (2.0 * j)) / amax;
    }
    let mut ph = Phases::EMPTY;
    ph.push(((ap - a) / j).max(0.0), j);
    ph.push(hold.max(0.0), 0.0);
    ph.push(ap / j, -j);
    ph
}

/// The time-optimal change from (vm, 0) to (vf, af): [`to_rest_acceleration`] backward in time.
#[inline]
fn from_rest_acceleration(vm: f64, vf: f64, af: f64, lim: &Lim3) -> Phases {
    to_rest_acceleration(vf, -af, vm, &lim.reversed()).reversed()
}

/// Integrates `ph` from (0, v0, a0) and checks it: every acceleration within the limits, every
/// velocity (phase ends and where the acceleration passes zero) within them, the end at
/// (vf, af). Returns the end position, or `None` where a check fails.
#[inline]
fn checked_distance(v0: f64, a0: f64, ph: &Phases, vf: f64, af: f64, lim: &Lim3) -> Option<f64> {
    let vs = lim
        .vmax
        .abs()
        .max(lim.vmin.abs())
        .max(v0.abs())
        .max(vf.abs());
    let as_ = lim
        .amax
        .abs()
        .max(lim.amin.abs())
        .max(a0.abs())
        .max(af.abs());
    let tv = 1e-9 * vs;
    let ta = 1e-9 * as_;
    // a start a brake left just outside the velocity limits (moving back in) bounds that side
    // until the velocity is back inside, no higher (lower) than it already was
    let (mut vhi, mut vlo) = (lim.vmax.max(v0) + tv, lim.vmin.min(v0) - tv);
    let (mut p, mut v, mut a) = (0.0, v0, a0);
    for k in 0..ph.n {
        let (t, j) = (ph.t[k], ph.j[k]);
        if !(t >= 0.0) {
            return None;
        }
        if t == 0.0 {
            continue;
        }
        let (p1, v1, a1) = advance(p, v, a, j, t);
        if j != 0.0 && a * a1 < 0.0 {
            let tz = -a / j;
            let vz = v + tz * (a + 0.5 * tz * j);
            if vz > vhi || vz < vlo {
                return None;
            }
        }
        if a1 > lim.amax + ta || a1 < lim.amin - ta || v1 > vhi || v1 < vlo {
            return None;
        }
        vhi = lim.vmax.max(v1) + tv;
        vlo = lim.vmin.min(v1) - tv;
        (p, v, a) = (p1, v1, a1);
    }
    if (v - vf).abs() > 1e-8 * vs.max(as_ * ph.duration()) || (a - af).abs() > 1e-8 * as_ {
        return None;
    }
    Some(p)
}

/// Clamps durations a rounding below zero to zero; `None` where one is clearly negative.
#[inline]
fn tidy(mut ph: Phases, scale: f64) -> Option<Phases> {
    let tol = 1e-12 * scale.max(1e-300);
    for k in 0..ph.n {
        if ph.t[k] < 0.0 {
            if ph.t[k] < -tol {
                return None;
            }
            ph.t[k] = 0.0;
        }
        if !ph.t[k].is_finite() {
            return None;
        }
    }
    Some(ph)
}

/// The profile of duration `tau` (s) from (0, v0, a0) to (vf, af) that ends farthest forward,
/// and that end position (rad): the best of the five shapes the module documentation lists.
/// `None` where (vf, af) cannot be reached in `tau` at all.
pub(crate) fn extreme_high(
    v0: f64,
    a0: f64,
    vf: f64,
    af: f64,
    lim: &Lim3,
    tau: f64,
) -> Option<(f64, Phases)> {
    let j = lim.j;
    let (amax, amin) = (lim.amax, lim.amin);
    let dv = vf - v0;
    let mut best: Option<(f64, Phases)> = None;
    let mut consider = |ph: Phases| {
        if let Some(ph) = tidy(ph, tau) {
            if let Some(d) = checked_distance(v0, a0, &ph, vf, af, lim) {
                if best.is_none_or(|(b, _)| d > b) {
                    best = Some((d, ph));
                }
            }
        }
    };
    // a cruise at the velocity limit between the two changes of velocity
    {
        let up = to_rest_acceleration(v0, a0, lim.vmax, lim);
        let down = from_rest_acceleration(lim.vmax, vf, af, lim);
        let cruise = tau - up.duration() - down.duration();
        let mut ph = up;
        ph.push(cruise, 0.0);
        ph.append(&down);
        consider(ph);
    }
    // +j, −j, +j with no plateau
    let c = 0.5 * (af - a0 - j * tau);
    if c != 0.0 {
        let a1 = (af * af - a0 * a0 - 2.0 * c * c - 2.0 * j * dv) / (4.0 * c);
        let a5 = a1 + c;
        let mut ph = Phases::EMPTY;
        ph.push((a1 - a0) / j, j);
        ph.push((a1 - a5) / j, -j);
        ph.push((af - a5) / j, j);
        consider(ph);
    }
    // a plateau at the highest acceleration
    {
        let k = -2.0 * amax * amax - a0 * a0 + af * af + 2.0 * amax * j * tau + 2.0 * amax * a0
            - 2.0 * amax * af
            - 2.0 * j * dv;
        let disc = amax * amax + 0.5 * k;
        if disc >= 0.0 {
            let a5 = amax - disc.sqrt();
            let mut ph = Phases::EMPTY;
            ph.push((amax - a0) / j, j);
            ph.push(tau - (2.0 * amax - a0 + af - 2.0 * a5) / j, 0.0);
            ph.push((amax - a5) / j, -j);
            ph.push((af - a5) / j, j);
            consider(ph);
        }
    }
    // a plateau at the lowest acceleration
    {
        let l = -a0 * a0 + af * af + 2.0 * amin * amin + 2.0 * amin * j * tau + 2.0 * amin * a0
            - 2.0 * amin * af;
        let disc = amin * amin - 0.5 * (l - 2.0 * j * dv);
        if disc >= 0.0 {
            let a1 = amin + disc.sqrt();
            let mut ph = Phases::EMPTY;
            ph.push((a1 - a0) / j, j);
            ph.push((a1 - amin) / j, -j);
            ph.push(tau - (2.0 * a1 - a0 + af - 2.0 * amin) / j, 0.0);
            ph.push((af - amin) / j, j);
            consider(ph);
        }
    }
    // plateaus at both
    {
        let t1 = (amax - a0) / j;
        let tm = (amax - amin) / j;
        let t7 = (af - amin) / j;
        let r = tau - t1 - tm - t7;
        let m =
            (2.0 * j * dv - 2.0 * amax * amax + a0 * a0 + 2.0 * amin * amin - af * af) / (2.0 * j);
        let t2 = (m - amin * r) / (amax - amin);
        let mut ph = Phases::EMPTY;
        ph.push(t1, j);
        ph.push(t2, 0.0);
        ph.push(tm, -j);
        ph.push(r - t2, 0.0);
        ph.push(t7, j);
        consider(ph);
    }
    best
}

/// The profile of duration `tau` that ends farthest back, and that end position: the mirror
/// of [`extreme_high`].
pub(crate) fn extreme_low(
    v0: f64,
    a0: f64,
    vf: f64,
    af: f64,
    lim: &Lim3,
    tau: f64,
) -> Option<(f64, Phases)> {
    extreme_high(-v0, -a0, -vf, -af, &lim.mirror(), tau).map(|(d, ph)| (-d, ph.mirrored()))
}

/// The least time (s) in which (vf, af) can be reached from (v0, a0) at all, position aside:
/// one rise or fall of the acceleration to a peak (held at its limit where it reaches it) and
/// back. Also returns that profile.
pub(crate) fn velocity_min_time(
    v0: f64,
    a0: f64,
    vf: f64,
    af: f64,
    lim: &Lim3,
) -> Option<(f64, Phases)> {
    fn up(v0: f64, a0: f64, vf: f64, af: f64, amax: f64, j: f64) -> Option<Phases> {
        let dv = vf - v0;
        let sq = j * dv + 0.5 * (a0 * a0 + af * af);
        if !(sq >= 0.0) {
            return None;
        }
        let mut ap = sq.sqrt();
        let mut hold = 0.0;
        if ap > amax {
            ap = amax;
            hold = (dv - (2.0 * amax * amax - a0 * a0 - af * af) / (2.0 * j)) / amax;
        }
        let mut ph = Phases::EMPTY;
        ph.push((ap - a0) / j, j);
        ph.push(hold, 0.0);
        ph.push((ap - af) / j, -j);
        Some(ph)
    }
    let scale = (a0.abs() + af.abs()) / lim.j + (vf - v0).abs() / lim.amax.min(-lim.amin);
    let mut best: Option<(f64, Phases)> = None;
    for ph in [
        up(v0, a0, vf, af, lim.amax, lim.j),
        up(-v0, -a0, -vf, -af, -lim.amin, lim.j).map(Phases::mirrored),
    ]
    .into_iter()
    .flatten()
    {
        if let Some(ph) = tidy(ph, scale) {
            let ok = ph.t[..ph.n].iter().all(|&t| t >= 0.0);
            let d = ph.duration();
            if ok && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, ph));
            }
        }
    }
    best
}

/// The brake a start state outside the limits needs: a start acceleration beyond its limit, or
/// a velocity that is or will be (the acceleration brought to zero as fast as the jerk allows)
/// beyond its limit. Jerk toward the limits' inside until the state is back where every later
/// phase can keep them, holding the far acceleration limit where it is reached. Up to two
/// phases; none where the start is already inside.
pub(crate) fn brake(v0: f64, a0: f64, lim: &Lim3) -> Phases {
    let j = lim.j;
    let mut ph = Phases::EMPTY;
    let stop_up = v0 + a0 * a0 / (2.0 * j); // velocity where a > 0 reaches zero soonest
    let stop_dn = v0 - a0 * a0 / (2.0 * j);
    // (a stop on the limit itself brakes too: at the limit with an outward acceleration too
    // small for the overshoot to show in f64, step one has no profile)
    if a0 > lim.amax {
        acceleration_brake(v0, a0, lim.vmax, lim.vmin, lim.amax, lim.amin, j, &mut ph);
    } else if a0 < lim.amin {
        acceleration_brake(v0, a0, lim.vmin, lim.vmax, lim.amin, lim.amax, -j, &mut ph);
    } else if (v0 > lim.vmax && stop_dn > lim.vmin) || (a0 > 0.0 && stop_up >= lim.vmax) {
        velocity_brake(v0, a0, lim.vmax, lim.vmin, lim.amin, j, &mut ph);
    } else if (v0 < lim.vmin && stop_up < lim.vmax) || (a0 < 0.0 && stop_dn <= lim.vmin) {
        velocity_brake(v0, a0, lim.vmin, lim.vmax, lim.amax, -j, &mut ph);
    }
    ph
}

/// The start acceleration beyond `amax` (the limit of the side it is on; `j` carries the side's
/// sign): jerk back to `amax`, then on as [`velocity_brake`] where the velocity would still
/// pass its limit.
fn acceleration_brake(
    v0: f64,
    a0: f64,
    vmax: f64,
    vmin: f64,
    amax: f64,
    amin: f64,
    j: f64,
    ph: &mut Phases,
) {
    let t_amax = (a0 - amax) / j;
    let t_azero = a0 / j;
    let v_at = |t: f64| v0 + t * (a0 - 0.5 * j * t);
    let v_amax = v_at(t_amax);
    if (v_at(t_azero) > vmax && j > 0.0) || (v_at(t_azero) < vmax && j < 0.0) {
        velocity_brake(v0, a0, vmax, vmin, amin, j, ph);
    } else if (v_amax < vmin && j > 0.0) || (v_amax > vmin && j < 0.0) {
        let t_vmin = -(v_amax - vmin) / amax;
        let t_vmax = -amax / (2.0 * j) - (v_amax - vmax) / amax;
        ph.push(t_amax, -j);
        ph.push(t_vmin.min(t_vmax).max(0.0), 0.0);
    } else {
        ph.push(t_amax, -j);
    }
}

/// A velocity beyond (or bound to pass) `vmax`: jerk toward `amin` until the velocity is back
/// at its limit (or would not pass the far one), holding `amin` where it is reached.
fn velocity_brake(v0: f64, a0: f64, vmax: f64, vmin: f64, amin: f64, j: f64, ph: &mut Phases) {
    let t_amin = (a0 - amin) / j;
    let t_vmax = a0 / j + (a0 * a0 + 2.0 * j * (v0 - vmax)).max(0.0).sqrt() / j.abs();
    let t_vmin = a0 / j + (0.5 * a0 * a0 + j * (v0 - vmin)).max(0.0).sqrt() / j.abs();
    let t_first = t_vmax.min(t_vmin);
    if t_amin < t_first {
        let v_amin = v0 + t_amin * (a0 - 0.5 * j * t_amin);
        let hold_vmax = -(v_amin - vmax) / amin;
        let hold_vmin = amin / (2.0 * j) - (v_amin - vmin) / amin;
        ph.push(t_amin.max(0.0), -j);
        ph.push(hold_vmax.min(hold_vmin).max(0.0), 0.0);
    } else {
        ph.push(t_first.max(0.0), -j);
    }
}

/// The durations one joint can take, from the state after its brake: the least, and up to
/// two blocked open intervals (s, s) after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Durations {
    pub min: f64,
    pub blocked: [Option<(f64, f64)>; 2],
}

impl Durations {
    /// Whether `tau` (s) is possible.
    #[inline]
    pub(crate) fn allows(&self, tau: f64) -> bool {
        tau >= self.min
            && self
                .blocked
                .iter()
                .flatten()
                .all(|&(lo, hi)| !(tau > lo && tau < hi))
    }
    /// The least possible duration at or after `tau` (s).
    #[inline]
    pub(crate) fn next(&self, mut tau: f64) -> f64 {
        tau = tau.max(self.min);
        for _ in 0..2 {
            for &(lo, hi) in self.blocked.iter().flatten() {
                if tau > lo && tau < hi {
                    tau = hi;
                }
            }
        }
        tau
    }
}

mod timing;

pub(crate) use timing::*;
