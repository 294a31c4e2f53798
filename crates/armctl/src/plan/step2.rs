//! Step two for one joint: profiles that last exactly a given time — the paper's spread shape,
//! the trapezoid, the paper's relaxation of the final velocity, and the last resort that slips
//! the final velocity to the nearest reachable one.

use super::profile::{larger, Profile, Select};
use super::{Shape, TOL};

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
