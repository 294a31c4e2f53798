//! Step two for one joint: profiles that last exactly a given time — the paper's spread shape,
//! the trapezoid, the paper's relaxation of the final velocity, and the last resort that slips
//! the final velocity to the nearest reachable one.

use super::profile::{larger, Builder, Profile, Select};
use super::{Shape, TOL};

/// Bang-coast-bang in exactly `t`: full acceleration, coast at the velocity that makes the
/// time, full acceleration to `vf`. The area is monotone in the coast velocity, so the solution
/// is unique where one exists; it is also the lowest peak speed that covers the distance. The
/// coast velocity is kept within [`vmin`, `vmax`] (rad/s; `vmin` ≤ min(v0, vf) and `vmax` ≥
/// max(v0, vf)). `false` when `t` is not a feasible duration.
///
/// Its position never leaves the interval between start and target by more than the end
/// velocities force: the velocity changes sign only in a full-acceleration ramp from `v0` (the
/// stop from `v0`) or into `vf` (the start that reaches `vf`), or coasts at rest.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn trapezoid(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vmin: f64,
    vmax: f64,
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
    let vscale = larger(larger(larger(vmax, -vmin), v0.abs()), vf.abs());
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
        if vc > vmax + TOL * vscale || 0.25 * b * b - c < -TOL * b * b {
            return false;
        }
        vc.fmin(vmax).fmax(hi)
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
        if vc < vmin - TOL * vscale || 0.25 * b * b - c < -TOL * b * b {
            return false;
        }
        vc.fmax(vmin).fmin(lo)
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
fn ramp_coast_ramp(
    p0: f64,
    v0: f64,
    vc: f64,
    pf: f64,
    vf: f64,
    slope: f64,
    t: f64,
    slack: f64,
    out: &mut Profile,
) -> bool {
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

/// A bump of area `e` (> 0) over an interval of `w` s on top of a constant velocity, at most
/// `h` high (rad/s), with equal slopes σ ≤ `a` up and down: a triangle, or a trapezoid where
/// the triangle would pass `h` (its plateau at the height `h`). `sign` = −1 makes it a dip.
/// `false` when it would need more than `a`.
#[inline(always)]
fn bump(e: f64, w: f64, h: f64, a: f64, sign: f64, out: &mut Builder<'_>) -> bool {
    if !(e > 0.0) {
        out.push(w, 0.0);
        return true;
    }
    if !(w > 0.0) {
        return false;
    }
    let amax = a * (1.0 + 1e-13);
    if 2.0 * e <= h * w {
        // triangle of height 2e/w
        let sigma = 4.0 * e / (w * w);
        if !(sigma <= amax) {
            return false;
        }
        let sigma = sigma.fmin(a);
        out.push(0.5 * w, sign * sigma);
        out.push(0.5 * w, -sign * sigma);
        return true;
    }
    // trapezoid of height h: area h·w − h²/σ
    let room = h * w - e;
    if !(room > 0.0) {
        return false;
    }
    let sigma = h * h / room;
    if !(sigma <= amax) {
        return false;
    }
    let sigma = sigma.fmin(a);
    let rise = h / sigma;
    out.push(rise, sign * sigma);
    out.push((w - 2.0 * rise).fmax(0.0), 0.0);
    out.push(rise, -sign * sigma);
    true
}

/// The paper's spread construction for a joint moving forward: from velocity `u0` to `uf`
/// (both in [0, `cap`]) covering `d` (rad) in exactly `t` (s), the velocity kept in [0, `cap`]
/// (rad/s) and every slope within `a` (rad/s²). See the module documentation for the
/// geometry: inside the parallelogram of Figure 5.1 the turning point K lies on the dividing
/// line; beyond it the edge profile (a full-slope change between `u0` and `uf`, and a hold at
/// the higher or lower of them) carries a bump above the hold (or a dip below it), so that the
/// profile meets the parallelogram's edge continuously. `false` when no such profile exists.
#[inline(always)]
fn spread_forward(
    d: f64,
    u0: f64,
    uf: f64,
    cap: f64,
    a: f64,
    t: f64,
    out: &mut Builder<'_>,
) -> bool {
    let big_v = uf - u0;
    let b = big_v.abs() / a;
    if t < b * (1.0 - TOL) || !(t > 0.0) {
        return false;
    }
    let w = (t - b).fmax(0.0);
    // excess area over the straight line from u0 to uf
    let e = d - 0.5 * (u0 + uf) * t;
    if w <= TOL * t {
        // no time to spare: one straight ramp, whatever the rounding left of e
        out.push(t, (big_v / t).fclamp(-a, a));
        return true;
    }
    let half_width = 0.5 * big_v.abs() * w;
    if big_v != 0.0 && e.abs() <= half_width {
        // the paper's dividing line from X = (B, vf) to Y = (T − B, v0): s is the fraction of
        // the way from X to Y, K = s·(T − 2B) the printed formula's abscissa offset from X
        let s = (0.5 - e / (big_v * w)).fclamp(0.0, 1.0);
        let tk = b + s * (t - 2.0 * b);
        let vk = u0 + big_v * (1.0 - s);
        out.push(tk, ((vk - u0) / tk).fclamp(-a, a));
        out.push(t - tk, ((uf - vk) / (t - tk)).fclamp(-a, a));
        return true;
    }
    // the full-slope change of velocity, first when it leads to the hold level, last otherwise;
    // but first whenever it is shorter than the time resolution at `t`: placed last it would
    // start where f64 cannot tell its start from the end, be dropped, and the plan would end at
    // the wrong velocity. First, the hold is at `uf` and the bump (or dip) takes the half width
    // the hold no longer gives (a velocity change of rounding size, so the bump barely changes).
    let ramp = if big_v > 0.0 { a } else { -a };
    let unresolved = b < 8.0 * f64::EPSILON * t;
    if e > 0.0 {
        // bump above the higher end velocity, under the cap
        let first = big_v > 0.0 || unresolved;
        let (h, area) = if big_v > 0.0 || !unresolved {
            (cap - u0.fmax(uf), e - half_width)
        } else {
            (cap - uf, e + half_width)
        };
        if first {
            out.push(b, ramp);
        }
        if !bump(area, w, h, a, 1.0, out) {
            return false;
        }
        if !first {
            out.push(b, ramp);
        }
    } else {
        // dip below the lower end velocity, down to rest at most
        let first = big_v < 0.0 || unresolved;
        let (h, area) = if big_v < 0.0 || !unresolved {
            (u0.fmin(uf), -e - half_width)
        } else {
            (uf, -e + half_width)
        };
        if first {
            out.push(b, ramp);
        }
        if !bump(area, w, h, a, -1.0, out) {
            return false;
        }
        if !first {
            out.push(b, ramp);
        }
    }
    true
}

/// The spread shape for exact arrival in `t` (s), keeping to the rule that a plan leaves the
/// interval between its start and its target only by what its end velocities force: in the
/// frame of its direction of travel, a start velocity pointing backward is first braked to rest
/// at full acceleration, a final velocity pointing backward is reached from rest at full
/// acceleration at the end, and in between the joint moves forward only, by
/// [`spread_forward`]. Where no forward plan exists (the joint is too fast to stop short of its
/// target, or has more time than it can spend without reversing) and `reverse` is set, the same
/// is built in the other direction, which makes the reversal the end velocities force: a
/// full stop, a rest-to-rest move back, a full start. `cap` (rad/s, ≤ `vm`) bounds the speed of
/// travel in the first direction (the band of [`PlanOptions::forbid_overspeed`](super::PlanOptions));
/// the reverse direction may use `vm`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn spread(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    cap: f64,
    a: f64,
    t: f64,
    reverse: bool,
    out: &mut Profile,
) -> bool {
    let d = pf - p0;
    let dir = direction(d, v0, vf);
    spread_in(dir, p0, v0, pf, vf, vm, cap, a, t, out)
        || (reverse && spread_in(-dir, p0, v0, pf, vf, vm, vm, a, t, out))
}

/// [`spread`] in one direction of travel `dir` (±1), the speed in it kept within `cap`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn spread_in(
    dir: f64,
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    cap: f64,
    a: f64,
    t: f64,
    out: &mut Profile,
) -> bool {
    let d = pf - p0;
    let (u0, uf) = (dir * v0, dir * vf);
    let mut dn = dir * d;
    let mut tm = t;
    let head = if u0 < 0.0 {
        dn += 0.5 * u0 * u0 / a;
        tm -= -u0 / a;
        -u0 / a
    } else {
        0.0
    };
    // A backward final velocity so small that reaching it takes less than the time resolution
    // at `t` is not a reversal f64 can place at the end (the tail would be dropped and the plan
    // end at rest): the forward profile is asked to end at it instead, its full-slope change
    // then placed first (see `spread_forward`).
    let resolved_tail = uf < 0.0 && -uf / a >= 8.0 * f64::EPSILON * t;
    let tail = if resolved_tail {
        dn += 0.5 * uf * uf / a;
        tm -= -uf / a;
        -uf / a
    } else {
        0.0
    };
    if (dn < 0.0 && dn < -TOL * (d.abs() + vm * t)) || (tm < 0.0 && tm < -TOL * t) {
        return false;
    }
    let (m0, mf) = (u0.fmax(0.0), if resolved_tail { 0.0 } else { uf });
    let mut b = Builder::new(out, dir, p0, v0);
    b.push(head, a);
    let ok = if tm > 0.0 {
        spread_forward(dn.fmax(0.0), m0, mf, cap.fmax(m0).fmax(mf), a, tm, &mut b)
    } else {
        dn <= 0.0 && m0 == mf
    };
    if !ok {
        return false;
    }
    b.push(tail, -a);
    b.finish(pf, vf)
}

/// The direction of travel (±1) of a move by `d` (rad) from velocity `v0` to `vf` (rad/s): that
/// of the displacement, else against a start velocity (the joint comes back), else against a
/// final velocity (it takes a run-up), else forward.
#[inline(always)]
pub(crate) fn direction(d: f64, v0: f64, vf: f64) -> f64 {
    if d > 0.0 {
        1.0
    } else if d < 0.0 {
        -1.0
    } else if v0 != 0.0 {
        -v0.signum()
    } else if vf != 0.0 {
        -vf.signum()
    } else {
        1.0
    }
}

/// A fixed-time profile of the given shape, falling back to the trapezoid where the spread
/// construction fails (at the edges of feasibility, by rounding; there the two coincide).
/// `cap` (rad/s) bounds the speed in the direction of travel, as in [`spread`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn fixed(
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    cap: f64,
    a: f64,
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
    // a closed form that lost its accuracy at an edge is refused rather than passed on (speeds
    // stay within the limit, the start speed and the final one)
    // (landing judged at the profile's own scale, not its limit's: a joint with a distance far
    // below its limit's reach may otherwise be accepted standing still)
    if shape == Shape::Spread
        && spread(p0, v0, pf, vf, vm, cap, a, t, true, out)
        && out.lands(1e-11)
    {
        return true;
    }
    let dir = direction(pf - p0, v0, vf);
    let (lo, hi) = if dir > 0.0 { (-vm, cap) } else { (-cap, vm) };
    trapezoid(p0, v0, pf, vf, lo, hi, a, t, out) && out.lands(1e-11)
}

/// The forward part of [`fixed`] for the paper's rule, in the frame of travel (`d` ≥ 0,
/// `u0`, `uf` ≥ 0): the shape asked for, else the trapezoid, neither ever moving backward.
/// `cap` (rad/s) bounds the speed.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn fixed_forward(
    q0: f64,
    u0: f64,
    qf: f64,
    uf: f64,
    vm: f64,
    cap: f64,
    a: f64,
    t: f64,
    shape: Shape,
    out: &mut Profile,
) -> bool {
    if shape == Shape::Spread && t > 0.0 {
        let mut b = Builder::new(out, 1.0, q0, u0);
        if spread_forward(qf - q0, u0, uf, cap.fmax(u0).fmax(uf), a, t, &mut b)
            && b.finish(qf, uf)
            && out.lands(1e-11)
        {
            return true;
        }
    }
    trapezoid(q0, u0, qf, uf, 0.0, cap.fmax(u0).fmax(uf), a, t, out)
        && out.lands(1e-11)
        && out.min_velocity_after(0, 1.0) >= -1e-12 * vm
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
    let (p, w) = relaxed_inner(p0, v0, pf, vf, a, t, d)?;
    *out = p;
    out.lands(1e-10).then_some(w)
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
