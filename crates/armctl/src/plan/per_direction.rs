//! Per-direction limits: a joint whose velocity must stay in [`min_velocity`, `max_velocity`]
//! and whose acceleration in [`min_acceleration`, `max_acceleration`] with the two ends of
//! different sizes (gravity helps a joint one way and hinders it the other). The stages of the
//! symmetric planner, each with the slope of its own sign: a velocity that rises uses the
//! upper acceleration limit, one that falls the lower one. Joints whose limits are symmetric
//! never come here (their plans stay bit for bit what the symmetric stages give).
//!
//! Everything here works in a *frame*: the real one, or its mirror image (positions and
//! velocities negated), in which the velocity limits swap and change sign, and so do the
//! acceleration limits ([`Lim::flip`]).

// NaN-aware comparisons (`!(x > 0.0)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![allow(clippy::too_many_arguments)]

use super::brake::Brake;
use super::profile::{larger, Builder, Profile, Select};
use super::step1::{diff, Candidate, Pair, Step1, SCALE, TINY_SPEED};
use super::step2::direction;
use super::{Shape, TOL};

/// A joint's limits in one frame: velocity in [`lo`, `hi`] (rad/s, `lo` < 0 < `hi`),
/// acceleration in [−`dn`, `up`] (rad/s², both positive magnitudes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lim {
    /// Lowest velocity (rad/s), negative.
    pub lo: f64,
    /// Highest velocity (rad/s), positive.
    pub hi: f64,
    /// Largest deceleration (rad/s²), positive: the acceleration stays ≥ −`dn`.
    pub dn: f64,
    /// Largest acceleration (rad/s²), positive.
    pub up: f64,
}

impl Lim {
    /// The limits in the mirror frame (positions and velocities negated).
    #[inline(always)]
    pub(crate) fn flip(self) -> Self {
        Self {
            lo: -self.hi,
            hi: -self.lo,
            dn: self.up,
            up: self.dn,
        }
    }
    /// The limits in the frame whose positive direction is `dir` (±1).
    #[inline(always)]
    pub(crate) fn frame(self, dir: f64) -> Self {
        if dir < 0.0 {
            self.flip()
        } else {
            self
        }
    }
    /// The slope magnitude (rad/s²) of a full-acceleration change of velocity by `dv` (rad/s).
    #[inline(always)]
    fn slope(self, dv: f64) -> f64 {
        if dv > 0.0 {
            self.up
        } else {
            self.dn
        }
    }
    /// The signed full acceleration (rad/s²) that changes velocity by `dv` (rad/s).
    #[inline(always)]
    fn signed(self, dv: f64) -> f64 {
        if dv > 0.0 {
            self.up
        } else {
            -self.dn
        }
    }
    /// Time (s) of a full-acceleration change of velocity from `v0` to `v1` (rad/s).
    #[inline(always)]
    fn ramp_time(self, v0: f64, v1: f64) -> f64 {
        (v1 - v0).abs() / self.slope(v1 - v0)
    }
}

// ---------------------------------------------------------------------------------------------
// Brake

/// The brake that brings a start velocity outside [`lo`, `hi`] back to the nearer limit, at the
/// full acceleration of the braking sign.
#[inline(always)]
pub(crate) fn brake(p0: f64, v0: f64, l: Lim) -> Brake {
    let (dt, acc, v) = if v0 > l.hi {
        ((v0 - l.hi) / l.dn, -l.dn, l.hi)
    } else if v0 < l.lo {
        ((l.lo - v0) / l.up, l.up, l.lo)
    } else {
        return Brake {
            dt: 0.0,
            a: 0.0,
            p: p0,
            v: v0,
        };
    };
    Brake {
        dt,
        a: acc,
        p: p0 + dt * (v0 + 0.5 * acc * dt),
        v,
    }
}

// ---------------------------------------------------------------------------------------------
// Step one

/// Up-then-down candidates in frame `l` (first ramp at +`up`, the second at −`dn`): the peak
/// v_p solves (v_p² − v0²)/2up + (v_p² − vf²)/2dn = d; coast at `hi` where it passes it.
#[inline(always)]
fn up_down(d: f64, v0: f64, vf: f64, l: Lim, s: f64) -> Pair {
    let mut out = Pair {
        c: [Candidate::ZERO; 2],
        ok: [false; 2],
    };
    let (u, w) = (l.up, l.dn);
    // the harmonic half of the two slopes: u·w/(u + w) (a/2 when they are equal)
    let hm = u * w / (u + w);
    let sq1 = hm * (2.0 * d + (vf - v0) * (vf + v0) / w); // v_p² − v0²
    let sq2 = hm * (2.0 * d + (v0 - vf) * (v0 + vf) / u); // v_p² − vf²
    let q = hm * (2.0 * d + v0 * v0 / u + vf * vf / w);
    if !(q >= 0.0) {
        return out;
    }
    let root = q.sqrt();
    let vscale = larger(larger(v0.abs(), vf.abs()), root);
    for (k, vp) in [root, -root].into_iter().enumerate() {
        if k == 1 && root == 0.0 {
            break;
        }
        if vp < v0.fmax(vf) - TOL * vscale {
            continue;
        }
        let dv1 = diff(vp, v0, sq1);
        let dv2 = diff(vp, vf, sq2);
        if dv1 < -TOL * vscale || dv2 < -TOL * vscale {
            continue;
        }
        let (dv1, dv2) = (dv1.fmax(0.0), dv2.fmax(0.0));
        let hi = l.hi;
        out.c[k] = if vp <= hi {
            Candidate {
                t: dv1 / u + dv2 / w,
                t1: dv1 / u,
                tc: 0.0,
                t3: dv2 / w,
                s,
            }
        } else {
            let t1 = (hi - v0) / u;
            let t3 = (hi - vf) / w;
            let ramps = 0.5 * ((hi - v0) * (hi + v0) / u + (hi - vf) * (hi + vf) / w);
            let tc = ((d - ramps) / hi).fmax(0.0);
            Candidate {
                t: t1 + tc + t3,
                t1,
                tc,
                t3,
                s,
            }
        };
        out.ok[k] = true;
    }
    out
}

/// Step one with per-direction limits `l` (real frame), for a start velocity within them.
#[inline(always)]
pub(crate) fn step1(d: f64, v0: f64, vf: f64, l: Lim) -> Option<Step1> {
    let ad = (l.up.fmin(l.dn) * d).abs();
    if larger(v0.abs(), vf.abs()) < TINY_SPEED
        && ad < TINY_SPEED * TINY_SPEED
        && (ad > 0.0 || v0 != 0.0 || vf != 0.0)
    {
        let (ds, v0s, vfs) = (d * SCALE * SCALE, v0 * SCALE, vf * SCALE);
        if ds.is_finite() {
            let ls = Lim {
                lo: l.lo * SCALE,
                hi: l.hi * SCALE,
                ..l
            };
            let mut s = step1_unscaled(ds, v0s, vfs, ls)?;
            s.scale_times(1.0 / SCALE);
            return Some(s);
        }
    }
    step1_unscaled(d, v0, vf, l)
}

#[inline(always)]
fn step1_unscaled(d: f64, v0: f64, vf: f64, l: Lim) -> Option<Step1> {
    if d == 0.0 && v0 == 0.0 && vf == 0.0 {
        return Some(Step1::from_best(
            Candidate {
                t: 0.0,
                t1: 0.0,
                tc: 0.0,
                t3: 0.0,
                s: 1.0,
            },
            None,
        ));
    }
    let ud = up_down(d, v0, vf, l, 1.0);
    let du = up_down(-d, -v0, -vf, l.flip(), -1.0);
    let mut best = Candidate::ZERO;
    let mut found = false;
    for p in [&ud, &du] {
        for k in 0..2 {
            if p.ok[k] && (!found || p.c[k].t < best.t) {
                best = p.c[k];
                found = true;
            }
        }
    }
    if !found {
        return None;
    }
    let pair = |p: &Pair| {
        (p.ok[0] && p.ok[1]).then(|| {
            let (x, y) = (p.c[0], p.c[1]);
            (x.t.fmin(y.t), x.t.fmax(y.t))
        })
    };
    let blocked = pair(&ud)
        .or_else(|| pair(&du))
        .filter(|&(lo, hi)| lo >= best.t && hi > lo);
    Some(Step1::from_best(best, blocked))
}

/// The minimum-time profile of step one, limits `l` (real frame).
#[inline(always)]
pub(crate) fn min_time(p0: f64, v0: f64, pf: f64, vf: f64, s1: &Step1, l: Lim) -> Profile {
    let c = s1.best();
    // up-down: +up then −dn; down-up (the mirror): −dn then +up
    let (a1, a3) = if c.s > 0.0 {
        (l.up, -l.dn)
    } else {
        (-l.dn, l.up)
    };
    let pieces = [(c.t1, a1), (c.tc, 0.0), (c.t3, a3)];
    Profile::from_pieces(p0, v0, &pieces, pf, vf)
}

// ---------------------------------------------------------------------------------------------
// Step two: the trapezoid

/// Whether a fixed-time profile lands on its end state both as stored and integrated from its
/// start with its segments' start times alone: a ramp at one limit can be far shorter than one
/// at the other, and one shorter than the time resolution where it lies would keep its
/// velocity change but lose part of its length (the spread shape then falls back to the
/// trapezoid, whose ramps lie at the ends).
#[inline(always)]
fn lands(out: &Profile) -> bool {
    out.lands(1e-11) && out.integrated_landing(1e-11).is_ok()
}

/// The coast velocity v_c ≥ max(v0, vf) of a ramp up at `u`, a coast and a ramp down at `w`
/// that covers `d` in `t`: (k/2)v_c² − B·v_c + C = 0 with k = 1/u + 1/w, the smaller root;
/// `None` where the discriminant is negative beyond rounding.
#[inline(always)]
fn coast_above(d: f64, v0: f64, vf: f64, t: f64, u: f64, w: f64) -> Option<f64> {
    let k = 1.0 / u + 1.0 / w;
    let b = t + v0 / u + vf / w;
    let c = d + 0.5 * (v0 * v0 / u + vf * vf / w);
    let disc = b * b - 2.0 * k * c;
    if disc < -4.0 * TOL * b * b {
        return None;
    }
    let r = disc.fmax(0.0).sqrt();
    Some(if b > 0.0 && b + r > 0.0 {
        2.0 * c / (b + r)
    } else {
        (b - r) / k
    })
}

/// Bang-coast-bang in exactly `t` (s) with limits `l` (real frame), the coast velocity kept in
/// [`vmin`, `vmax`] (rad/s). As the symmetric trapezoid: the area is monotone in the coast
/// velocity, so the solution is unique where one exists.
#[inline(always)]
pub(crate) fn trapezoid(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vmin: f64,
    vmax: f64,
    l: Lim,
    t: f64,
    out: &mut Profile,
) -> bool {
    let d = pf - p0;
    let big_v = vf - v0;
    let tr = l.ramp_time(v0, vf);
    if t < tr * (1.0 - TOL) - f64::MIN_POSITIVE {
        return false;
    }
    let (lo, hi) = (v0.fmin(vf), v0.fmax(vf));
    let area = |vc: f64| {
        let t1 = l.ramp_time(v0, vc);
        let t3 = l.ramp_time(vc, vf);
        0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3) + 0.5 * (vc + vf) * t3
    };
    let vscale = larger(larger(larger(vmax, -vmin), v0.abs()), vf.abs());
    let vc = if d > area(hi) {
        let Some(vc) = coast_above(d, v0, vf, t, l.up, l.dn) else {
            return false;
        };
        if vc > vmax + TOL * vscale {
            return false;
        }
        vc.fmin(vmax).fmax(hi)
    } else if d < area(lo) {
        // the mirror image: a coast below both, reached at −dn, left at +up
        let Some(m) = coast_above(-d, -v0, -vf, t, l.dn, l.up) else {
            return false;
        };
        let vc = -m;
        if vc < vmin - TOL * vscale {
            return false;
        }
        vc.fmax(vmin).fmin(lo)
    } else {
        let den = t - tr;
        if den > TOL * t {
            ((d - 0.5 * (v0 + vf) * tr) / den).fclamp(lo, hi)
        } else {
            vf
        }
    };
    let _ = big_v;
    let slack = TOL * t.fmax(vscale / l.up.fmin(l.dn));
    let t1 = l.ramp_time(v0, vc);
    let t3 = l.ramp_time(vc, vf);
    let tc = t - t1 - t3;
    if tc < -slack {
        return false;
    }
    let pieces = [
        (t1, l.signed(vc - v0)),
        (tc.fmax(0.0), 0.0),
        (t3, l.signed(vf - vc)),
    ];
    out.set_pieces(p0, v0, &pieces, pf, vf);
    true
}

// ---------------------------------------------------------------------------------------------
// Step two: the spread shape

/// A bump of area `e` (> 0) over `w` s on a constant velocity, at most `h` high (rad/s): its
/// first slope at most `a1`, its second at most `a2` (rad/s², magnitudes), both the same
/// fraction of their limit — a triangle, or a trapezoid where the triangle would pass `h`.
/// `sign` = −1 makes it a dip. `false` when it would need more than the limits.
#[inline(always)]
fn bump(e: f64, w: f64, h: f64, a1: f64, a2: f64, sign: f64, out: &mut Builder<'_>) -> bool {
    if !(e > 0.0) {
        out.push(w, 0.0);
        return true;
    }
    if !(w > 0.0) {
        return false;
    }
    let grace = 1.0 + 1e-13;
    if 2.0 * e <= h * w {
        // triangle of height 2e/w; the rise takes the share a2/(a1 + a2) of the width
        let height = 2.0 * e / w;
        let rise = w * a2 / (a1 + a2);
        let fall = w - rise;
        let (s1, s2) = (height / rise, height / fall);
        if !(s1 <= a1 * grace && s2 <= a2 * grace) {
            return false;
        }
        out.push(rise, sign * s1.fmin(a1));
        out.push(fall, -sign * s2.fmin(a2));
        return true;
    }
    // trapezoid of height h: area h·w − (h²/2k)(1/a1 + 1/a2), slopes k·a1 and k·a2
    let room = h * w - e;
    if !(room > 0.0) {
        return false;
    }
    let k = h * h * (1.0 / a1 + 1.0 / a2) / (2.0 * room);
    if !(k <= grace) {
        return false;
    }
    let k = k.fmin(1.0);
    let (rise, fall) = (h / (k * a1), h / (k * a2));
    out.push(rise, sign * k * a1);
    out.push((w - rise - fall).fmax(0.0), 0.0);
    out.push(fall, -sign * k * a2);
    true
}

/// The spread construction moving forward in frame `f`: from `u0` to `uf` (both in
/// [0, `cap`]) covering `d` in exactly `t`, as the symmetric one with the slope of each sign.
#[inline(always)]
fn spread_forward(
    d: f64,
    u0: f64,
    uf: f64,
    cap: f64,
    f: Lim,
    t: f64,
    out: &mut Builder<'_>,
) -> bool {
    let big_v = uf - u0;
    let b = f.ramp_time(u0, uf);
    if t < b * (1.0 - TOL) || !(t > 0.0) {
        return false;
    }
    let w = (t - b).fmax(0.0);
    let e = d - 0.5 * (u0 + uf) * t;
    if w <= TOL * t {
        out.push(t, (big_v / t).fclamp(-f.dn, f.up));
        return true;
    }
    let half_width = 0.5 * big_v.abs() * w;
    if big_v != 0.0 && e.abs() <= half_width {
        let s = (0.5 - e / (big_v * w)).fclamp(0.0, 1.0);
        let tk = b + s * (t - 2.0 * b);
        let vk = u0 + big_v * (1.0 - s);
        out.push(tk, ((vk - u0) / tk).fclamp(-f.dn, f.up));
        out.push(t - tk, ((uf - vk) / (t - tk)).fclamp(-f.dn, f.up));
        return true;
    }
    let ramp = f.signed(big_v);
    let unresolved = b < 8.0 * f64::EPSILON * t;
    if e > 0.0 {
        let first = big_v > 0.0 || unresolved;
        let (h, area) = if big_v > 0.0 || !unresolved {
            (cap - u0.fmax(uf), e - half_width)
        } else {
            (cap - uf, e + half_width)
        };
        if first {
            out.push(b, ramp);
        }
        if !bump(area, w, h, f.up, f.dn, 1.0, out) {
            return false;
        }
        if !first {
            out.push(b, ramp);
        }
    } else {
        let first = big_v < 0.0 || unresolved;
        let (h, area) = if big_v < 0.0 || !unresolved {
            (u0.fmin(uf), -e - half_width)
        } else {
            (uf, -e + half_width)
        };
        if first {
            out.push(b, ramp);
        }
        if !bump(area, w, h, f.dn, f.up, -1.0, out) {
            return false;
        }
        if !first {
            out.push(b, ramp);
        }
    }
    true
}

/// The spread shape for exact arrival in `t` (s), limits `l` (real frame): as the symmetric
/// one, in the frame of travel first, then (with `reverse`) in the other. `cap` (rad/s) bounds
/// the speed of travel in the first direction (`f64::INFINITY`: the limit).
#[inline(always)]
pub(crate) fn spread(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    l: Lim,
    cap: f64,
    t: f64,
    reverse: bool,
    out: &mut Profile,
) -> bool {
    let dir = direction(pf - p0, v0, vf);
    spread_in(dir, p0, v0, pf, vf, l, cap, t, out)
        || (reverse && spread_in(-dir, p0, v0, pf, vf, l, f64::INFINITY, t, out))
}

#[inline(always)]
fn spread_in(
    dir: f64,
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    l: Lim,
    cap: f64,
    t: f64,
    out: &mut Profile,
) -> bool {
    let f = l.frame(dir);
    let cap = cap.fmin(f.hi);
    let d = pf - p0;
    let (u0, uf) = (dir * v0, dir * vf);
    let mut dn = dir * d;
    let mut tm = t;
    let head = if u0 < 0.0 {
        dn += 0.5 * u0 * u0 / f.up;
        tm -= -u0 / f.up;
        -u0 / f.up
    } else {
        0.0
    };
    let resolved_tail = uf < 0.0 && -uf / f.dn >= 8.0 * f64::EPSILON * t;
    let tail = if resolved_tail {
        dn += 0.5 * uf * uf / f.dn;
        tm -= -uf / f.dn;
        -uf / f.dn
    } else {
        0.0
    };
    if (dn < 0.0 && dn < -TOL * (d.abs() + f.hi * t)) || (tm < 0.0 && tm < -TOL * t) {
        return false;
    }
    let (m0, mf) = (u0.fmax(0.0), if resolved_tail { 0.0 } else { uf });
    let mut b = Builder::new(out, dir, p0, v0);
    b.push(head, f.up);
    let ok = if tm > 0.0 {
        spread_forward(dn.fmax(0.0), m0, mf, cap.fmax(m0).fmax(mf), f, tm, &mut b)
    } else {
        dn <= 0.0 && m0 == mf
    };
    if !ok {
        return false;
    }
    b.push(tail, -f.dn);
    b.finish(pf, vf)
}

/// A fixed-time profile of the given shape with limits `l` (real frame), falling back to the
/// trapezoid where the spread construction fails. `cap` (rad/s) bounds the speed in the
/// direction of travel (`f64::INFINITY`: the limit of that direction).
#[inline(always)]
pub(crate) fn fixed(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    l: Lim,
    cap: f64,
    t: f64,
    shape: Shape,
    out: &mut Profile,
) -> bool {
    if t <= 0.0 {
        let scale = p0.abs().fmax(pf.abs()).fmax(f64::MIN_POSITIVE);
        if (pf - p0).abs() <= 1e-14 * scale && v0 == vf {
            out.set_pieces(p0, v0, &[], pf, vf);
            return true;
        }
        return false;
    }
    if shape == Shape::Spread && spread(p0, v0, pf, vf, l, cap, t, true, out) && lands(out) {
        return true;
    }
    let dir = direction(pf - p0, v0, vf);
    let (lo, hi) = if dir > 0.0 {
        (l.lo, cap.fmin(l.hi))
    } else {
        (-(cap.fmin(-l.lo)), l.hi)
    };
    trapezoid(p0, v0, pf, vf, lo, hi, l, t, out) && lands(out)
}

/// The forward part of [`fixed`] for the paper's rule in frame `f` (`d` ≥ 0, `u0`, `uf` ≥ 0):
/// the shape asked for, else the trapezoid, neither moving backward. `cap` (rad/s) bounds the
/// speed.
#[inline(always)]
pub(crate) fn fixed_forward(
    q0: f64,
    u0: f64,
    qf: f64,
    uf: f64,
    f: Lim,
    cap: f64,
    t: f64,
    shape: Shape,
    out: &mut Profile,
) -> bool {
    let cap = cap.fmin(f.hi);
    if shape == Shape::Spread && t > 0.0 {
        let mut b = Builder::new(out, 1.0, q0, u0);
        if spread_forward(qf - q0, u0, uf, cap.fmax(u0).fmax(uf), f, t, &mut b)
            && b.finish(qf, uf)
            && lands(out)
        {
            return true;
        }
    }
    trapezoid(q0, u0, qf, uf, 0.0, cap.fmax(u0).fmax(uf), f, t, out)
        && lands(out)
        && out.min_velocity_after(0, 1.0) >= -1e-12 * f.hi
}

// ---------------------------------------------------------------------------------------------
// Step two: the paper's relaxation and its last resort

/// The paper's relaxation in frame `f` for a joint moving forward (d ≥ 0, v0 ≥ 0, vf ≥ 0) that
/// has too much time: brake at −`dn`, wait at rest if need be, accelerate at +`up` to the
/// highest final velocity w ≤ vf that still arrives at `pf` at exactly `t`.
pub(crate) fn relaxed(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    f: Lim,
    t: f64,
    out: &mut Profile,
) -> Option<f64> {
    let d = pf - p0;
    if !(d >= 0.0 && v0 >= 0.0 && vf >= 0.0) {
        return None;
    }
    let (p, w) = relaxed_inner(p0, v0, pf, vf, f, t, d)?;
    *out = p;
    out.lands(1e-10).then_some(w)
}

fn relaxed_inner(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    f: Lim,
    t: f64,
    d: f64,
) -> Option<(Profile, f64)> {
    let (u, n) = (f.up, f.dn);
    let scale = vf.fmax(v0).fmax((u.fmin(n) * d.abs()).sqrt());
    // (a) stop, wait, accelerate: v0²/2dn + w²/2up = d
    let w2 = u * (2.0 * d - v0 * v0 / n);
    if w2 >= -TOL * scale * scale {
        let w = w2.fmax(0.0).sqrt();
        let wait = t - v0 / n - w / u;
        if w <= vf * (1.0 + TOL) + TOL * scale && wait >= 0.0 {
            let w = w.fmin(vf);
            let pieces = [(v0 / n, -n), (wait, 0.0), (w / u, u)];
            return Some((Profile::from_pieces(p0, v0, &pieces, pf, w), w));
        }
    }
    // (b) slow down to vc > 0 at −dn and accelerate straight away at +up to w = r·vc + c0,
    // r = 1 + up/dn, c0 = up(t − v0/dn); the distance gives (r/dn)vc² + (2r·c0/up)vc + C = 0
    let r = 1.0 + u / n;
    let c0 = u * (t - v0 / n);
    let qa = r / n;
    let qb = 2.0 * r * c0 / u;
    let qc = v0 * v0 / n + c0 * c0 / u - 2.0 * d;
    let disc = qb * qb - 4.0 * qa * qc;
    if !(disc >= 0.0) {
        return None;
    }
    let vc = (-qb + disc.sqrt()) / (2.0 * qa);
    let w = r * vc + c0;
    if w < -TOL * scale || w > vf * (1.0 + TOL) + TOL * scale || vc < -TOL * scale {
        return None;
    }
    let w = w.fclamp(0.0, vf);
    let vc = vc.fclamp(0.0, v0.fmin(w));
    let pieces = [((v0 - vc) / n, -n), ((w - vc) / u, u)];
    Some((Profile::from_pieces(p0, v0, &pieces, pf, w), w))
}

/// Least and most distance (rad) coverable in exactly `t` from v0 to w with limits `l`.
fn area_extremes(v0: f64, w: f64, l: Lim, t: f64) -> (f64, f64) {
    let area = |vc: f64| {
        let t1 = l.ramp_time(v0, vc);
        let t3 = l.ramp_time(vc, w);
        0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3).fmax(0.0) + 0.5 * (vc + w) * t3
    };
    let k = 1.0 / l.up + 1.0 / l.dn;
    (
        area(((v0 / l.dn + w / l.up - t) / k).fmax(l.lo)),
        area(((t + v0 / l.up + w / l.dn) / k).fmin(l.hi)),
    )
}

/// The final velocity nearest to `vf` with which a joint at (0, v0) can be at `d` after exactly
/// `t`, limits `l` (the reachable set is an interval, found by two bisections of fixed length).
pub(crate) fn nearest_final_velocity(d: f64, v0: f64, vf: f64, l: Lim, t: f64) -> Option<f64> {
    let wlo = (v0 - l.dn * t).fmax(l.lo);
    let whi = (v0 + l.up * t).fmin(l.hi);
    if !(wlo <= whi) {
        return None;
    }
    let vm = l.hi.fmax(-l.lo);
    let tol = 1e-12 * (d.abs() + (v0.abs() + vm) * t + f64::MIN_POSITIVE);
    let lo_at = |w: f64| area_extremes(v0, w, l, t).0;
    let hi_at = |w: f64| area_extremes(v0, w, l, t).1;
    if lo_at(wlo) > d + tol || hi_at(whi) < d - tol {
        return None;
    }
    let bisect = |f: &dyn Fn(f64) -> bool, mut ok: f64, mut bad: f64| {
        for _ in 0..80 {
            let mid = 0.5 * (ok + bad);
            if f(mid) {
                ok = mid;
            } else {
                bad = mid;
            }
        }
        ok
    };
    let w1 = if lo_at(whi) <= d {
        whi
    } else {
        bisect(&|w| lo_at(w) <= d, wlo, whi)
    };
    let w2 = if hi_at(wlo) >= d {
        wlo
    } else {
        bisect(&|w| hi_at(w) >= d, whi, wlo)
    };
    if w2 > w1 + 1e-12 * vm {
        return None;
    }
    Some(vf.fclamp(w2.fmin(w1), w1))
}
