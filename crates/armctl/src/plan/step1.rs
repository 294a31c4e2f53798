//! Step one: each joint's minimum time on its own and, where one exists, its *blocked
//! interval* — the durations in which it cannot arrive exactly. Closed forms: every candidate
//! is a bang-(coast)-bang profile whose peak velocity solves a quadratic.
//!
//! The routines here work on a joint whose start speed is within its limit (a faster start is
//! braked first, see [`brake`](super::brake)); `d` is the displacement `pf - p0`.

use super::brake::{brake, Brake};
use super::error::PlanError;
use super::per_direction;
use super::profile::{larger, Profile, Select};
use super::validation::JointInput;
use super::TOL;

/// `x - y` computed without cancellation where `x` and `y` share a sign, from `sq = x² - y²`
/// given in a form that has none.
#[inline]
pub(crate) fn diff(x: f64, y: f64, sq: f64) -> f64 {
    let s = x + y;
    if ((x >= 0.0) == (y >= 0.0)) && s != 0.0 {
        sq / s
    } else {
        x - y
    }
}

/// A bang-(coast)-bang candidate: first ramp to `vp` at `s1·a`, coast `tc`, ramp to `vf`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    pub t: f64,
    pub t1: f64,
    pub tc: f64,
    pub t3: f64,
    pub s: f64,
}

/// At most two candidates of one kind, each with whether it exists.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pair {
    pub c: [Candidate; 2],
    pub ok: [bool; 2],
}

/// Up-then-down candidates (first ramp at +a): at most two, for the two roots of the peak.
/// The down-then-up ones are the mirror image (negate d, v0, vf).
#[inline(always)]
fn up_down(d: f64, v0: f64, vf: f64, vm: f64, a: f64, s: f64) -> Pair {
    let mut out = Pair {
        c: [Candidate::ZERO; 2],
        ok: [false; 2],
    };
    let ad = a * d;
    let half_vf2_v02 = 0.5 * (vf - v0) * (vf + v0);
    let q = ad + 0.5 * (v0 * v0 + vf * vf);
    if !(q >= 0.0) {
        return out;
    }
    let root = q.sqrt();
    // finite velocities' magnitudes and the root of a q ≥ 0 (never −0)
    let vscale = larger(larger(v0.abs(), vf.abs()), root);
    for (k, vp) in [root, -root].into_iter().enumerate() {
        if k == 1 && root == 0.0 {
            break;
        }
        // cheap test first: the peak must be at least both end velocities
        if vp < v0.fmax(vf) - TOL * vscale {
            continue;
        }
        let dv1 = diff(vp, v0, ad + half_vf2_v02);
        let dv2 = diff(vp, vf, ad - half_vf2_v02);
        if dv1 < -TOL * vscale || dv2 < -TOL * vscale {
            continue;
        }
        let (dv1, dv2) = (dv1.fmax(0.0), dv2.fmax(0.0));
        out.c[k] = if vp <= vm {
            Candidate {
                t: (dv1 + dv2) / a,
                t1: dv1 / a,
                tc: 0.0,
                t3: dv2 / a,
                s,
            }
        } else {
            let t1 = (vm - v0) / a;
            let t3 = (vm - vf) / a;
            let ramps = 0.5 * ((vm - v0) * (vm + v0) + (vm - vf) * (vm + vf)) / a;
            let tc = ((d - ramps) / vm).fmax(0.0);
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

/// Step one for a joint whose start speed is within its limit: its minimum time and, where one
/// exists, its blocked interval (durations in which it cannot arrive exactly), with the profile
/// that reaches the minimum.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step1 {
    pub t_min: f64,
    pub blocked: Option<(f64, f64)>,
    best: Candidate,
}

impl Candidate {
    /// All bits zero.
    pub(crate) const ZERO: Self = Self {
        t: 0.0,
        t1: 0.0,
        tc: 0.0,
        t3: 0.0,
        s: 0.0,
    };
}

impl Step1 {
    /// The result whose minimum is reached by `best`, with its blocked interval.
    pub(crate) fn from_best(best: Candidate, blocked: Option<(f64, f64)>) -> Self {
        Self {
            t_min: best.t,
            blocked,
            best,
        }
    }
    /// The profile that reaches the minimum.
    pub(crate) fn best(&self) -> Candidate {
        self.best
    }
    /// Every time multiplied by `k` (the exact power of two a tiny problem was scaled by).
    pub(crate) fn scale_times(&mut self, k: f64) {
        let c = &mut self.best;
        (c.t, c.t1, c.tc, c.t3) = (c.t * k, c.t1 * k, c.tc * k, c.t3 * k);
        self.t_min *= k;
        self.blocked = self.blocked.map(|(lo, hi)| (lo * k, hi * k));
    }
    /// A placeholder, all bits zero (an array of them is cleared, not copied element by element).
    pub(crate) const NONE: Self = Self {
        t_min: 0.0,
        blocked: None,
        best: Candidate::ZERO,
    };
}

/// Velocities (rad/s) below which the squares in the closed forms would fall into f64's
/// subnormal range and lose their digits (1e-140² = 1e-280: a few hundred normal exponents to
/// spare).
pub(crate) const TINY_SPEED: f64 = 1e-140;

/// 2⁵⁰⁰: the exact power of two a tiny problem is scaled by (velocities by it, distances by its
/// square, so that times scale by it too and the acceleration is unchanged).
pub(crate) const SCALE: f64 = 3.273390607896142e150;

#[inline(always)]
pub(crate) fn step1(d: f64, v0: f64, vf: f64, vm: f64, a: f64) -> Option<Step1> {
    // speeds below TINY_SPEED, the distance's reach √(a·|d|) too (compared squared: no root)
    let ad = (a * d).abs();
    if larger(v0.abs(), vf.abs()) < TINY_SPEED
        && ad < TINY_SPEED * TINY_SPEED
        && (ad > 0.0 || v0 != 0.0 || vf != 0.0)
    {
        if let Some(s) = step1_scaled(d, v0, vf, vm, a) {
            return s;
        }
    }
    step1_unscaled(d, v0, vf, vm, a)
}

/// A move of rounding size at speeds whose squares underflow, solved at scale (exactly: powers
/// of two) and its times scaled back; `None` where the scaled distance overflows (then the
/// unscaled forms are used). The speed limit may overflow to infinity, where it never binds
/// (it was above 1e158 rad/s at speeds below 1e-140).
#[cold]
fn step1_scaled(d: f64, v0: f64, vf: f64, vm: f64, a: f64) -> Option<Option<Step1>> {
    let (ds, v0s, vfs) = (d * SCALE * SCALE, v0 * SCALE, vf * SCALE);
    if !ds.is_finite() {
        return None;
    }
    let Some(mut s) = step1_unscaled(ds, v0s, vfs, vm * SCALE, a) else {
        return Some(None);
    };
    let c = &mut s.best;
    (c.t, c.t1, c.tc, c.t3) = (c.t / SCALE, c.t1 / SCALE, c.tc / SCALE, c.t3 / SCALE);
    s.t_min /= SCALE;
    s.blocked = s.blocked.map(|(lo, hi)| (lo / SCALE, hi / SCALE));
    Some(Some(s))
}

#[inline(always)]
fn step1_unscaled(d: f64, v0: f64, vf: f64, vm: f64, a: f64) -> Option<Step1> {
    if d == 0.0 && v0 == 0.0 && vf == 0.0 {
        let c = Candidate {
            t: 0.0,
            t1: 0.0,
            tc: 0.0,
            t3: 0.0,
            s: 1.0,
        };
        return Some(Step1 {
            t_min: 0.0,
            blocked: None,
            best: c,
        });
    }
    let ud = up_down(d, v0, vf, vm, a, 1.0);
    let du = up_down(-d, -v0, -vf, vm, a, -1.0);
    // the first of the shortest, in the order up-down, down-up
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
    // Two roots of one kind: the first slows down toward zero, the second passes through it;
    // between them the joint can arrive neither way.
    let pair = |p: &Pair| {
        (p.ok[0] && p.ok[1]).then(|| {
            let (x, y) = (p.c[0], p.c[1]);
            (x.t.fmin(y.t), x.t.fmax(y.t))
        })
    };
    let blocked = pair(&ud)
        .or_else(|| pair(&du))
        .filter(|&(lo, hi)| lo >= best.t && hi > lo);
    Some(Step1 {
        t_min: best.t,
        blocked,
        best,
    })
}

/// The minimum-time profile of step one.
#[inline(always)]
pub(crate) fn min_time(p0: f64, v0: f64, pf: f64, vf: f64, s1: &Step1, a: f64) -> Profile {
    let c = s1.best;
    let pieces = [(c.t1, c.s * a), (c.tc, 0.0), (c.t3, -c.s * a)];
    Profile::from_pieces(p0, v0, &pieces, pf, vf)
}

/// Step one of one validated joint: its brake, minimum time and blocked interval (absolute
/// times, brake included).
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointStep1 {
    pub brake: Brake,
    pub t_min: f64,
    pub blocked: Option<(f64, f64)>,
    pub inner: Step1,
}

impl JointStep1 {
    /// A placeholder, all bits zero.
    pub(crate) const NONE: Self = Self {
        brake: Brake::NONE,
        t_min: 0.0,
        blocked: None,
        inner: Step1::NONE,
    };
}

/// Step one of joint `joint` as a value.
#[inline(always)]
pub(crate) fn joint_step1(joint: usize, j: &JointInput) -> Result<JointStep1, PlanError> {
    let mut out = JointStep1::NONE;
    joint_step1_into(joint, j, &mut out)?;
    Ok(out)
}

/// [`joint_step1`] written into `out` (the planner's per-joint record; no copy of it).
#[inline(always)]
pub(crate) fn joint_step1_into(
    joint: usize,
    j: &JointInput,
    out: &mut JointStep1,
) -> Result<(), PlanError> {
    let (b, s) = if j.symmetric() {
        let b = brake(j.p0, j.v0, j.vm, j.a);
        (b, step1(j.pf - b.p, b.v, j.vf, j.vm, j.a))
    } else {
        let l = j.lim();
        let b = per_direction::brake(j.p0, j.v0, l);
        (b, per_direction::step1(j.pf - b.p, b.v, j.vf, l))
    };
    let Some(s) = s else {
        return Err(PlanError::NoMinimumTime {
            joint,
            displacement: j.pf - b.p,
            velocity: b.v,
            target_velocity: j.vf,
        });
    };
    out.brake = b;
    out.t_min = b.dt + s.t_min;
    out.blocked = s.blocked.map(|(lo, hi)| (b.dt + lo, b.dt + hi));
    out.inner = s;
    Ok(())
}
