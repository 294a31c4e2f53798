//! The durations one joint can take (step one: the least and the blocked intervals, by
//! bounded root and golden-section searches) and its profile of a chosen duration (step two:
//! the blend of the two extremes).

// NaN-aware comparisons (`!(x > 0.0)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::*;
use crate::plan::jerk::{JERK_BISECTION_STEPS as BISECT, JERK_GOLDEN_STEPS as GOLDEN};

/// Up to two intervals: where f ≥ 0 on [a, b], for an f that is [a, b] less at most one open
/// interval there. Where f(a) < 0 ≤ f(b), a root search, then on from the root as below; where
/// f(a) ≥ 0 > f(b), the first crossing bracketed by samples, then a root search, and a window
/// after it looked for among the samples. Where both are
/// ≥ 0: f at [`SAMPLES`] points inside; a sample below zero splits the search in two roots; where
/// none is and they rise throughout, nothing is blocked; otherwise a golden-section search
/// around the lowest sample for a point below zero (stopping at the first found).
pub(super) fn nonnegative(
    f: &mut dyn FnMut(f64) -> f64,
    a: f64,
    b: f64,
) -> [Option<(f64, f64)>; 2] {
    let (fa, fb) = (f(a), f(b));
    match (fa >= 0.0, fb >= 0.0) {
        (false, false) => [None, None],
        (false, true) => entered(f, a, fa, b, fb),
        (true, false) => left(f, a, fa, b, fb),
        (true, true) => both_ends(f, a, fa, b, fb),
    }
}

/// [`nonnegative`] where f(a) ≥ 0 > f(b): the first of [`SAMPLES`] points below zero brackets
/// the first crossing (as in [`entered`]); a later sample at or above zero, a window where f is
/// ≥ 0 again before b (its ends by root search).
pub(super) fn left(
    f: &mut dyn FnMut(f64) -> f64,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
) -> [Option<(f64, f64)>; 2] {
    let at = |k: usize| a + (k as f64 / (SAMPLES + 1) as f64) * (b - a);
    let (mut xp, mut fp) = (a, fa);
    for k in 1..=SAMPLES + 1 {
        let (x, fx) = if k <= SAMPLES {
            let x = at(k);
            (x, f(x))
        } else {
            (b, fb)
        };
        if fx < 0.0 {
            let first = Some((a, root(f, xp, fp, x, fx, true)));
            // a window after it
            let (mut xn, mut fneg) = (x, fx);
            for q in k + 1..=SAMPLES {
                let y = at(q);
                let fy = f(y);
                if fy >= 0.0 {
                    let start = root(f, xn, fneg, y, fy, false);
                    let end = root(f, y, fy, b, fb, true);
                    return [first, Some((start, end))];
                }
                (xn, fneg) = (y, fy);
            }
            return [first, None];
        }
        (xp, fp) = (x, fx);
    }
    [Some((a, root(f, xp, fp, b, fb, true))), None]
}

/// [`nonnegative`] where f(a) < 0 ≤ f(b): where f first enters [0, ∞), then on from there as
/// where both ends are ≥ 0 (a dip after it: a blocked interval). f may enter, leave and enter
/// again (a fast start braked at a small jerk: a short window of durations soon after the
/// least, then a blocked stretch), so the first entry is bracketed by samples, dense near a
/// where such a window lies ([`ENTRY_SAMPLES`]), before the root search; a root search over
/// the whole of [a, b] would find any of the crossings (1 of 10⁶ of Ruckig's problems found the
/// last, 19.64 s for 7.49 s).
pub(super) fn entered(
    f: &mut dyn FnMut(f64) -> f64,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
) -> [Option<(f64, f64)>; 2] {
    let (mut xp, mut fp) = (a, fa);
    let (mut x, mut fx) = (b, fb);
    for &u in &ENTRY_SAMPLES {
        let y = a + u * (b - a);
        let fy = f(y);
        if fy >= 0.0 {
            (x, fx) = (y, fy);
            break;
        }
        (xp, fp) = (y, fy);
    }
    let r = root(f, xp, fp, x, fx, false);
    let fr = f(r);
    if !(fr >= 0.0) || !(r < b) {
        return [Some((r, b)), None];
    }
    both_ends(f, r, fr, b, fb)
}

/// Where [`entered`] looks for the first point at or above zero, as fractions of the interval:
/// dense near its start.
pub(super) const ENTRY_SAMPLES: [f64; 6] = [1e-3, 0.01, 0.03, 0.08, 0.2, 0.45];

/// [`nonnegative`] where f(a) ≥ 0 and f(b) ≥ 0.
pub(super) fn both_ends(
    f: &mut dyn FnMut(f64) -> f64,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
) -> [Option<(f64, f64)>; 2] {
    // f < 0 at tm, ≥ 0 at l and r on either side: the roots bracketed by them, not by a and b
    // (f may lie within rounding of zero at a, the end of an earlier root search, and a bracket
    // from there can close on the wrong side of it; and f may cross again between r and b)
    let split = |f: &mut dyn FnMut(f64) -> f64,
                 (l, fl): (f64, f64),
                 (tm, fm): (f64, f64),
                 (r, fr): (f64, f64)| {
        [
            Some((a, root(f, l, fl, tm, fm, true))),
            Some((root(f, tm, fm, r, fr, false), b)),
        ]
    };
    // samples, the first very near a (a dip right at the start)
    let mut xs = [0.0; SAMPLES + 2];
    let mut fs = [0.0; SAMPLES + 2];
    xs[0] = a;
    fs[0] = fa;
    xs[SAMPLES + 1] = b;
    fs[SAMPLES + 1] = fb;
    let mut rising = true;
    let mut k_min = 0;
    for k in 1..=SAMPLES {
        let u = if k == 1 {
            1e-9
        } else {
            (k - 1) as f64 / SAMPLES as f64
        };
        xs[k] = a + u * (b - a);
        fs[k] = f(xs[k]);
        if fs[k] < 0.0 {
            return split(
                f,
                (xs[k - 1], fs[k - 1]),
                (xs[k], fs[k]),
                (xs[SAMPLES + 1], fs[SAMPLES + 1]),
            );
        }
        if fs[k] <= fs[k - 1] {
            rising = false;
        }
        if fs[k] < fs[k_min] {
            k_min = k;
        }
    }
    if rising && fb > fs[SAMPLES] {
        return [Some((a, b)), None];
    }
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (kl, kr) = (k_min.saturating_sub(1), (k_min + 1).min(SAMPLES + 1));
    let (mut lo, mut hi) = (xs[kl], xs[kr]);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..GOLDEN {
        if f1 < 0.0 || f2 < 0.0 || !(hi - lo > 1e-13 * hi.abs()) {
            break;
        }
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    let (tm, fm) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
    if fm >= 0.0 {
        return [Some((a, b)), None];
    }
    split(f, (xs[kl], fs[kl]), (tm, fm), (xs[kr], fs[kr]))
}

/// Points at which [`nonnegative`] first looks for a dip.
pub(super) const SAMPLES: usize = 8;

/// The largest velocity change (rad/s) in `tau` seconds from acceleration a0 to af within
/// `amax` at jerk ±j, position and velocity limits aside: jerk up to a peak (held at amax where
/// it reaches it) and down to af. `None` where af cannot be reached in `tau`.
#[inline]
pub(super) fn most_velocity_gain(a0: f64, af: f64, amax: f64, j: f64, tau: f64) -> Option<f64> {
    let d = af - a0;
    let mut t1 = 0.5 * (tau + d / j);
    let mut t3 = tau - t1;
    if t1 < 0.0 || t3 < 0.0 {
        return None;
    }
    let mut ap = a0 + j * t1;
    let mut t2 = 0.0;
    if ap > amax {
        ap = amax;
        t1 = (amax - a0) / j;
        t3 = (amax - af) / j;
        t2 = (tau - t1 - t3).max(0.0);
    }
    Some(t1 * (a0 + ap) * 0.5 + ap * t2 + t3 * (ap + af) * 0.5)
}

/// The point in [a, b] where f changes sign (f(a) = fa and f(b) = fb of opposite signs: ≥ 0 at
/// a where `falling`, at b otherwise): the last τ with f ≥ 0 (`falling`) or the first, to a few
/// units in the last place. Regula falsi with the Illinois modification (superlinear where f is
/// smooth), a bisection every third step that does not halve the bracket; at most
/// [`BISECT`] steps.
pub(super) fn root(
    f: &mut dyn FnMut(f64) -> f64,
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    falling: bool,
) -> f64 {
    // the sign of the feasible side: f ≥ 0 there
    let good = |v: f64| v >= 0.0;
    let mut last = 0i8;
    let mut width = b - a;
    for it in 0..BISECT {
        if !(b - a > 2.0 * f64::EPSILON * a.abs().max(b.abs())) {
            break;
        }
        let mut c = if fb != fa {
            (a * fb - b * fa) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        if it % 3 == 2 {
            if b - a > 0.5 * width {
                c = 0.5 * (a + b);
            }
            width = b - a;
        }
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
            if !(c > a && c < b) {
                break;
            }
        }
        let fc = f(c);
        if good(fc) == good(fa) {
            a = c;
            fa = fc;
            if last == -1 {
                fb *= 0.5;
            }
            last = -1;
        } else {
            b = c;
            fb = fc;
            if last == 1 {
                fa *= 0.5;
            }
            last = 1;
        }
    }
    if falling {
        a
    } else {
        b
    }
}

/// Step one for one joint from (0, v0, a0) (after its brake) to (dp, vf, af): the least duration
/// (s) and the blocked intervals. `None` where no duration works (outside the limits'
/// reach: the caller refuses such input first, so `None` is a numerical failure).
///
/// First the durations in which (vf, af) can be reached at all, position aside (between the
/// least and the most velocity change: at most two pieces, a start that must shed a large
/// acceleration being able to keep its velocity only briefly or after long); then on each piece
/// where the target lies between the extreme end positions.
pub(crate) fn durations(
    v0: f64,
    a0: f64,
    dp: f64,
    vf: f64,
    af: f64,
    lim: &Lim3,
) -> Option<Durations> {
    let (t_reach, ph) = velocity_min_time(v0, a0, vf, af, lim)?;
    let p_reach = distance(v0, a0, &ph);
    // from hi on, a cruise at the velocity limit keeps each extreme beyond the target
    let lin = |l: &Lim3, sign: f64| -> f64 {
        let up = to_rest_acceleration(sign * v0, sign * a0, l.vmax, l);
        let down = from_rest_acceleration(l.vmax, sign * vf, sign * af, l);
        let mut ph = up;
        ph.append(&down);
        let d = distance(sign * v0, sign * a0, &ph);
        ph.duration() + ((sign * dp - d) / l.vmax).max(0.0)
    };
    let hi = lin(lim, 1.0).max(lin(&lim.mirror(), -1.0)).max(t_reach) * (1.0 + 1e-9) + 1e-12;
    let lo = t_reach;
    // where (vf, af) can be reached, position aside
    let dv = vf - v0;
    let vscale = dv.abs().max(lim.amax * hi).max(1e-300);
    let mut v_high =
        |tau: f64| most_velocity_gain(a0, af, lim.amax, lim.j, tau).map_or(-vscale, |g| g - dv);
    let vh = nonnegative(&mut v_high, lo, hi);
    let mut v_low =
        |tau: f64| most_velocity_gain(-a0, -af, -lim.amin, lim.j, tau).map_or(-vscale, |g| g + dv);
    let vl = nonnegative(&mut v_low, lo, hi);
    let mut domain = [(f64::NAN, f64::NAN); 4];
    let nd = intersect(&vh, &vl, &mut domain);
    let scale = dp.abs().max(p_reach.abs()).max(1e-300);
    let mut parts = [(f64::NAN, f64::NAN); 8];
    let mut n = 0;
    for &(a, b) in &domain[..nd] {
        // both extremes meet where the piece starts at t_reach
        let at_reach = a <= lo;
        let mut high = |tau: f64| -> f64 {
            if at_reach && tau <= lo {
                return p_reach - dp;
            }
            extreme_high(v0, a0, vf, af, lim, tau).map_or(-scale, |(d, _)| d - dp)
        };
        let h = nonnegative(&mut high, a, b);
        let mut low = |tau: f64| -> f64 {
            if at_reach && tau <= lo {
                return dp - p_reach;
            }
            extreme_low(v0, a0, vf, af, lim, tau).map_or(-scale, |(d, _)| dp - d)
        };
        let l = nonnegative(&mut low, a, b);
        let mut both = [(f64::NAN, f64::NAN); 4];
        let m = intersect(&h, &l, &mut both);
        for &iv in &both[..m] {
            if n < parts.len() {
                parts[n] = iv;
                n += 1;
            }
        }
    }
    if n == 0 {
        return None;
    }
    parts[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
    // the last reaches hi, from where every duration works
    if parts[n - 1].1 >= hi {
        parts[n - 1].1 = f64::INFINITY;
    }
    let mut blocked = [None; 2];
    let mut nb = 0;
    for k in 1..n {
        if parts[k].0 > parts[k - 1].1 && nb < 2 {
            blocked[nb] = Some((parts[k - 1].1, parts[k].0));
            nb += 1;
        }
    }
    Some(Durations {
        min: parts[0].0,
        blocked,
    })
}

/// The pairwise intersections of two sets of intervals, into `out`; returns how many.
pub(super) fn intersect(
    x: &[Option<(f64, f64)>; 2],
    y: &[Option<(f64, f64)>; 2],
    out: &mut [(f64, f64); 4],
) -> usize {
    let mut n = 0;
    for a in x.iter().flatten() {
        for b in y.iter().flatten() {
            let (s, e) = (a.0.max(b.0), a.1.min(b.1));
            if s <= e {
                out[n] = (s, e);
                n += 1;
            }
        }
    }
    n
}

/// End position (rad) of `ph` run from (0, v0, a0), unchecked.
#[inline]
pub(crate) fn distance(v0: f64, a0: f64, ph: &Phases) -> f64 {
    let (mut p, mut v, mut a) = (0.0, v0, a0);
    for k in 0..ph.n {
        (p, v, a) = advance(p, v, a, ph.j[k], ph.t[k]);
    }
    p
}

/// Most pieces of a blend of two extremes.
pub(crate) const BLEND: usize = 2 * PHASES + 2;

/// Step two for one joint: the profile of duration `tau` (s) from (0, v0, a0) to
/// (dp, vf, af), as (duration, jerk) pieces: the blend of the two extremes that ends at dp.
/// `None` where `tau` is not possible.
pub(crate) fn fixed_duration(
    v0: f64,
    a0: f64,
    dp: f64,
    vf: f64,
    af: f64,
    lim: &Lim3,
    tau: f64,
    out: &mut [(f64, f64); BLEND],
) -> Option<usize> {
    let (hi, lo) = if let Some((t_reach, ph)) =
        velocity_min_time(v0, a0, vf, af, lim).filter(|(t, _)| tau <= *t * (1.0 + 1e-12))
    {
        let _ = t_reach;
        let d = distance(v0, a0, &ph);
        ((d, ph), (d, ph))
    } else {
        (
            extreme_high(v0, a0, vf, af, lim, tau)?,
            extreme_low(v0, a0, vf, af, lim, tau)?,
        )
    };
    let scale = dp.abs().max(hi.0.abs()).max(lo.0.abs()).max(1e-300);
    let tol = 1e-9 * scale;
    if dp > hi.0 + tol || dp < lo.0 - tol {
        return None;
    }
    let width = hi.0 - lo.0;
    let w = if width > 0.0 {
        ((dp - lo.0) / width).clamp(0.0, 1.0)
    } else {
        1.0
    };
    Some(blend(&hi.1, w, &lo.1, out))
}

/// The pieces of w·A + (1 − w)·B: the jerks weighted between the merged switching times
/// (times closer than 1e-14 of the duration taken as one, so no sliver pieces).
pub(super) fn blend(a: &Phases, w: f64, b: &Phases, out: &mut [(f64, f64); BLEND]) -> usize {
    if w == 1.0 || w == 0.0 {
        let src = if w == 1.0 { a } else { b };
        for k in 0..src.n {
            out[k] = (src.t[k], src.j[k]);
        }
        return src.n;
    }
    let total = a.duration().max(b.duration());
    let eps = 1e-14 * total;
    // switching times of each, cumulative
    let cum = |ph: &Phases| {
        let mut c = [f64::INFINITY; PHASES];
        let mut t = 0.0;
        for k in 0..ph.n {
            t += ph.t[k];
            c[k] = t;
        }
        c
    };
    let (ca, cb) = (cum(a), cum(b));
    let jerk_at = |ph: &Phases, c: &[f64; PHASES], t: f64| -> f64 {
        for k in 0..ph.n {
            if t < c[k] {
                return ph.j[k];
            }
        }
        0.0
    };
    let (mut i, mut k, mut t, mut n) = (0, 0, 0.0f64, 0);
    while n < BLEND {
        // the next switching time of either beyond t (+eps)
        while i < a.n && ca[i] <= t + eps {
            i += 1;
        }
        while k < b.n && cb[k] <= t + eps {
            k += 1;
        }
        let next = if i < a.n { ca[i] } else { f64::INFINITY }.min(if k < b.n {
            cb[k]
        } else {
            f64::INFINITY
        });
        if !next.is_finite() {
            break;
        }
        let next = if next > total - eps { total } else { next };
        let mid = 0.5 * (t + next);
        out[n] = (
            next - t,
            w * jerk_at(a, &ca, mid) + (1.0 - w) * jerk_at(b, &cb, mid),
        );
        n += 1;
        t = next;
        if t >= total {
            break;
        }
    }
    n
}
