//! One joint: minimum time, blocked interval, and fixed-time profiles (closed forms only).
//!
//! All routines here work on a joint whose start speed is within its limit (a faster start is
//! braked first by the caller, see [`brake`]); `d` is the displacement `pf - p0`.

use super::profile::{Profile, Select};
use super::Shape;

/// Relative tolerance used for feasibility tests on times and velocities.
const TOL: f64 = 1e-10;

/// `x - y` computed without cancellation where `x` and `y` share a sign, from `sq = x² - y²`
/// given in a form that has none.
#[inline]
fn diff(x: f64, y: f64, sq: f64) -> f64 {
    let s = x + y;
    if ((x >= 0.0) == (y >= 0.0)) && s != 0.0 {
        sq / s
    } else {
        x - y
    }
}

/// The larger of two numbers that are neither NaN nor −0: there `f64::max` gives the same, and
/// this needs no NaN handling (one `maxsd`).
#[inline(always)]
fn larger(x: f64, y: f64) -> f64 {
    if x > y {
        x
    } else {
        y
    }
}

/// The brake that brings a start speed above the limit down to it at full acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Brake {
    /// Duration of the brake (s), 0 when none is needed.
    pub dt: f64,
    /// Its acceleration (rad/s²).
    pub a: f64,
    /// Position (rad) and velocity (rad/s) at its end.
    pub p: f64,
    pub v: f64,
}

pub(crate) fn brake(p0: f64, v0: f64, vm: f64, a: f64) -> Brake {
    if v0.abs() <= vm {
        return Brake {
            dt: 0.0,
            a: 0.0,
            p: p0,
            v: v0,
        };
    }
    let s = v0.signum();
    let dt = (v0.abs() - vm) / a;
    let acc = -s * a;
    Brake {
        dt,
        a: acc,
        p: p0 + dt * (v0 + 0.5 * acc * dt),
        v: s * vm,
    }
}

/// A bang-(coast)-bang candidate: first ramp to `vp` at `s1·a`, coast `tc`, ramp to `vf`.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    t: f64,
    t1: f64,
    tc: f64,
    t3: f64,
    s: f64,
}

/// At most two candidates of one kind, each with whether it exists.
#[derive(Debug, Clone, Copy)]
struct Pair {
    c: [Candidate; 2],
    ok: [bool; 2],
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
    const ZERO: Self = Self {
        t: 0.0,
        t1: 0.0,
        tc: 0.0,
        t3: 0.0,
        s: 0.0,
    };
}

impl Step1 {
    /// A placeholder, all bits zero (an array of them is cleared, not copied element by element).
    pub(crate) const NONE: Self = Self {
        t_min: 0.0,
        blocked: None,
        best: Candidate::ZERO,
    };
}

#[inline(always)]
pub(crate) fn step1(d: f64, v0: f64, vf: f64, vm: f64, a: f64) -> Option<Step1> {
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

/// Bang-coast-bang in exactly `t`: full acceleration, coast at the velocity that makes the
/// time, full acceleration to `vf`. The area is monotone in the coast velocity, so the solution
/// is unique where one exists. `None` when `t` is not a feasible duration.
#[inline(always)]
pub(crate) fn trapezoid(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    a: f64,
    t: f64,
    out: &mut Profile,
) -> bool {
    let d = pf - p0;
    let big_v = vf - v0;
    let tr = big_v.abs() / a;
    if t < tr * (1.0 - TOL) - f64::MIN_POSITIVE {
        return false;
    }
    let (lo, hi) = (v0.fmin(vf), v0.fmax(vf));
    let area = |vc: f64| {
        let t1 = (vc - v0).abs() / a;
        let t3 = (vf - vc).abs() / a;
        0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3) + 0.5 * (vc + vf) * t3
    };
    let vscale = larger(larger(vm, v0.abs()), vf.abs());
    let vc = if d > area(hi) {
        // over the higher end velocity: vc² − b·vc + c = 0, the smaller root
        let b = v0 + vf + a * t;
        let c = 0.5 * (v0 * v0 + vf * vf) + a * d;
        let disc = (0.25 * b * b - c).fmax(0.0);
        let big = 0.5 * b + disc.sqrt();
        let vc = if b > 0.0 && big > 0.0 {
            c / big
        } else {
            0.5 * b - disc.sqrt()
        };
        if vc > vm * (1.0 + TOL) || 0.25 * b * b - c < -TOL * b * b {
            return false;
        }
        vc.fmin(vm).fmax(hi)
    } else if d < area(lo) {
        let b = v0 + vf - a * t;
        let c = 0.5 * (v0 * v0 + vf * vf) - a * d;
        let disc = (0.25 * b * b - c).fmax(0.0);
        let big = 0.5 * b - disc.sqrt();
        let vc = if b < 0.0 && big < 0.0 {
            c / big
        } else {
            0.5 * b + disc.sqrt()
        };
        if vc < -vm * (1.0 + TOL) || 0.25 * b * b - c < -TOL * b * b {
            return false;
        }
        vc.fmax(-vm).fmin(lo)
    } else {
        let den = t - tr;
        if den > TOL * t {
            ((d - 0.5 * (v0 + vf) * big_v.abs() / a) / den).fclamp(lo, hi)
        } else {
            vf
        }
    };
    ramp_coast_ramp(p0, v0, vc, pf, vf, a, t, TOL * t.fmax(vscale / a), out)
}

/// Velocity from v0 to `vc` at `slope`, a coast at `vc`, and from `vc` to vf at `slope`, lasting
/// `t` (s) in all; `false` when the two ramps alone take longer than `t` by more than `slack` (s).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn ramp_coast_ramp(p0: f64, v0: f64, vc: f64, pf: f64, vf: f64, slope: f64, t: f64, slack: f64, out: &mut Profile) -> bool {
    let t1 = (vc - v0).abs() / slope;
    let t3 = (vf - vc).abs() / slope;
    let tc = t - t1 - t3;
    if tc < -slack {
        return false;
    }
    let pieces = [
        (t1, (vc - v0).signum() * slope),
        (tc.fmax(0.0), 0.0),
        (t3, (vf - vc).signum() * slope),
    ];
    out.set_pieces(p0, v0, &pieces, pf, vf);
    true
}

/// The paper's spread profile in exactly `t` (see the module documentation for the geometry):
/// two straight velocity segments v0 → K → vf, with a plateau only where K would pass
/// `ceiling` (above) or `floor` (below). `None` when it would need more than `a`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn spread(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    a: f64,
    t: f64,
    floor: f64,
    ceiling: f64,
    out: &mut Profile,
) -> bool {
    let d = pf - p0;
    let big_v = vf - v0;
    let b = big_v.abs() / a;
    if t < b * (1.0 - TOL) || !(t > 0.0) {
        return false;
    }
    // excess area over the straight line from v0 to vf
    let e = d - 0.5 * (v0 + vf) * t;
    if big_v == 0.0 && e == 0.0 {
        out.set_pieces(p0, v0, &[(t, 0.0)], pf, vf);
        return true;
    }
    let half_width = 0.5 * big_v.abs() * (t - b);
    if big_v != 0.0 && e.abs() <= half_width && t - b > TOL * t {
        // the paper's dividing line from X = (B, vf) to Y = (T − B, v0): s is the fraction of
        // the way from X to Y, K = s·(T − 2B) the printed formula's abscissa offset from X
        let s = (0.5 - e / (big_v * (t - b))).fclamp(0.0, 1.0);
        let tk = b + s * (t - 2.0 * b);
        let vk = v0 + big_v * (1.0 - s);
        let pieces = [
            (tk, ((vk - v0) / tk).fclamp(-a, a)),
            (t - tk, ((vf - vk) / (t - tk)).fclamp(-a, a)),
        ];
        out.set_pieces(p0, v0, &pieces, pf, vf);
        return true;
    }
    // beyond the dividing line: both segments with the same slope σ, over (e > 0) or under
    let up = e > 0.0;
    let sigma = (2.0 * e.abs() + (4.0 * e * e + t * t * big_v * big_v).sqrt()) / (t * t);
    let (tk, vk) = if up {
        let tk = 0.5 * (t + big_v / sigma);
        (tk, v0 + sigma * tk)
    } else {
        let tk = 0.5 * (t - big_v / sigma);
        (tk, v0 - sigma * tk)
    };
    if vk <= ceiling && vk >= floor {
        if sigma > a * (1.0 + 1e-13) {
            return false;
        }
        let sigma = sigma.fmin(a);
        let sg = if up { sigma } else { -sigma };
        let pieces = [(tk, sg), (t - tk, -sg)];
        out.set_pieces(p0, v0, &pieces, pf, vf);
        return true;
    }
    // plateau at the bound K would pass, equal slopes into and out of it
    let vp = if up { ceiling } else { floor };
    let den = (vp - v0) * (vp - v0) + (vp - vf) * (vp - vf);
    let num = 2.0 * (vp * t - d).abs();
    if !(den > 0.0) {
        return false;
    }
    let sigma = den / num;
    if !(sigma <= a * (1.0 + 1e-13)) {
        return false;
    }
    let sigma = sigma.fmin(a);
    ramp_coast_ramp(p0, v0, vp, pf, vf, sigma, t, TOL * t, out)
}

/// A fixed-time profile of the given shape, falling back to the trapezoid where the spread
/// construction would need more than the acceleration limit (at the edges of feasibility the
/// two coincide).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn fixed(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    a: f64,
    t: f64,
    shape: Shape,
    floor: f64,
    out: &mut Profile,
) -> bool {
    fixed_from(p0, v0, pf, vf, vm, a, t, shape, floor, out).0
}

/// [`fixed`], and the shape its result (or failure) is that of: `Shape::Spread` only where the
/// spread construction was taken. Where it says `Shape::Trapezoid`, asking for the trapezoid
/// would give the same again.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn fixed_from(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    a: f64,
    t: f64,
    shape: Shape,
    floor: f64,
    out: &mut Profile,
) -> (bool, Shape) {
    if t <= 0.0 {
        let scale = p0.abs().fmax(pf.abs()).fmax(f64::MIN_POSITIVE);
        if (pf - p0).abs() <= 1e-14 * scale && v0 == vf {
            out.set_pieces(p0, v0, &[], pf, vf);
            return (true, Shape::Trapezoid);
        }
        return (false, Shape::Trapezoid);
    }
    // a closed form that lost its accuracy at an edge is refused rather than passed on
    let pscale = p0.abs().fmax(pf.abs()).fmax(f64::MIN_POSITIVE);
    // the limit and the magnitudes of finite start and end velocities
    let vscale = larger(larger(vm, v0.abs()), vf.abs());
    if shape == Shape::Spread
        && spread(p0, v0, pf, vf, a, t, floor, vm, out)
        && out.lands(1e-11, pscale, vscale, vscale, a)
    {
        return (true, Shape::Spread);
    }
    let ok =
        trapezoid(p0, v0, pf, vf, vm, a, t, out) && out.lands(1e-11, pscale, vscale, vscale, a);
    (ok, Shape::Trapezoid)
}

/// The paper's relaxation, for a joint moving forward (d ≥ 0, 0 ≤ v0, 0 ≤ vf) that has too much
/// time: brake, wait at rest if need be, and accelerate to the highest final velocity w ≤ vf
/// with which it still arrives at `pf` at exactly `t`. Returns the profile and w.
pub(crate) fn relaxed(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    a: f64,
    t: f64,
    out: &mut Profile,
) -> Option<f64> {
    let d = pf - p0;
    if !(d >= 0.0 && v0 >= 0.0 && vf >= 0.0) {
        return None;
    }
    let pscale = p0.abs().fmax(pf.abs()).fmax(f64::MIN_POSITIVE);
    let vscale = vf.fmax(v0).fmax(f64::MIN_POSITIVE);
    let (p, w) = relaxed_inner(p0, v0, pf, vf, a, t, d)?;
    *out = p;
    out.lands(1e-10, pscale, vscale, vscale, a).then_some(w)
}

fn relaxed_inner(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    a: f64,
    t: f64,
    d: f64,
) -> Option<(Profile, f64)> {
    let scale = vf.fmax(v0).fmax((a * d.abs()).sqrt());
    // (a) stop, wait, accelerate: v0²/2a + w²/2a = d
    let w2 = 2.0 * a * d - v0 * v0;
    if w2 >= -TOL * scale * scale {
        let w = w2.fmax(0.0).sqrt();
        let wait = t - (v0 + w) / a;
        if w <= vf * (1.0 + TOL) + TOL * scale && wait >= 0.0 {
            let w = w.fmin(vf);
            let pieces = [(v0 / a, -a), (wait, 0.0), (w / a, a)];
            return Some((Profile::from_pieces(p0, v0, &pieces, pf, w), w));
        }
    }
    // (b) slow down to vc > 0 and accelerate straight away: w = c + √(2c² − 2v0² + 4ad)
    let c = v0 - a * t;
    let disc = 2.0 * c * c - 2.0 * v0 * v0 + 4.0 * a * d;
    if !(disc >= 0.0) {
        return None;
    }
    let w = c + disc.sqrt();
    let vc = 0.5 * (w + c);
    if w < -TOL * scale || w > vf * (1.0 + TOL) + TOL * scale || vc < -TOL * scale {
        return None;
    }
    let w = w.fclamp(0.0, vf);
    let vc = vc.fclamp(0.0, v0.fmin(w));
    let pieces = [((v0 - vc) / a, -a), ((w - vc) / a, a)];
    Some((Profile::from_pieces(p0, v0, &pieces, pf, w), w))
}

/// Least and most distance (rad) coverable in exactly `t` from v0 to w (|v0|, |w| ≤ vm, and
/// t ≥ |w − v0|/a): the two bang-coast-bang extremes.
fn area_extremes(v0: f64, w: f64, vm: f64, a: f64, t: f64) -> (f64, f64) {
    let area = |vc: f64| {
        let t1 = (vc - v0).abs() / a;
        let t3 = (w - vc).abs() / a;
        0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3).fmax(0.0) + 0.5 * (vc + w) * t3
    };
    (
        area((0.5 * (v0 + w - a * t)).fmax(-vm)),
        area((0.5 * (v0 + w + a * t)).fmin(vm)),
    )
}

/// The final velocity nearest to `vf` (rad/s) with which a joint at (0, v0) can be at `d` (rad)
/// after exactly `t` (s), of either sign: the paper's last resort, "slip the velocity
/// requirement such that the correct positions are always attained". The reachable final
/// velocities form an interval (the reachable set of a double integrator with convex limits is
/// convex); both least and most distance grow with the final velocity, so each end is found by
/// a bisection of fixed length. `None` when `d` cannot be reached in `t` at all.
pub(crate) fn nearest_final_velocity(
    d: f64,
    v0: f64,
    vf: f64,
    vm: f64,
    a: f64,
    t: f64,
) -> Option<f64> {
    let wlo = (v0 - a * t).fmax(-vm);
    let whi = (v0 + a * t).fmin(vm);
    if !(wlo <= whi) {
        return None;
    }
    let tol = 1e-12 * (d.abs() + (v0.abs() + vm) * t + f64::MIN_POSITIVE);
    let lo_at = |w: f64| area_extremes(v0, w, vm, a, t).0;
    let hi_at = |w: f64| area_extremes(v0, w, vm, a, t).1;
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
