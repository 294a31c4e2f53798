//! An independent check of one joint of a third-order plan, shared by `tests/plan_jerk.rs` and
//! the fuzz case (`armctl_support::fuzz_cases`): nothing of the planner's code is used but the
//! profile's pieces (start time, jerk) and its `at`.
//!
//! Each piece's start state must be the previous piece's end (the first piece's, the problem's
//! start) integrated here; the jerk within its limit; the velocity and acceleration within theirs at
//! every piece end and at the velocity's turning points (from where a braked start is first
//! inside); the position within its range at every turning point (or no further out than the
//! start); the end on the target (and, unless relaxed, at the target velocity and
//! acceleration); the profile lasting the common duration; and the velocity that `at` gives
//! integrates (Simpson's rule, exact for a constant-jerk piece) to the position `at` gives.
#![allow(dead_code)]

use armctl::plan::JerkProfile;

/// One joint's problem: start, target, limits (rad, rad/s, rad/s², rad/s³; lower limits
/// negative), position range (rad).
#[derive(Debug, Clone, Copy)]
pub struct JointCase {
    pub p0: f64,
    pub v0: f64,
    pub a0: f64,
    pub pf: f64,
    pub vf: f64,
    pub af: f64,
    pub vmax: f64,
    pub vmin: f64,
    pub amax: f64,
    pub amin: f64,
    pub jmax: f64,
    pub pmin: f64,
    pub pmax: f64,
}

/// The `JointCase` of joint `$i` of a third-order problem `$p` (a `JerkProblem<N>` or a
/// `AnyDofJerkProblem`: the same field names); symmetric lower limits where none are given.
#[macro_export]
macro_rules! joint_case {
    ($p:expr, $i:expr) => {{
        let (p, i) = (&$p, $i);
        $crate::jerk_check::JointCase {
            p0: p.position[i],
            v0: p.velocity[i],
            a0: p.acceleration[i],
            pf: p.target_position[i],
            vf: p.target_velocity[i],
            af: p.target_acceleration[i],
            vmax: p.max_velocity[i],
            vmin: p.min_velocity.map_or(-p.max_velocity[i], |m| m[i]),
            amax: p.max_acceleration[i],
            amin: p.min_acceleration.map_or(-p.max_acceleration[i], |m| m[i]),
            jmax: p.max_jerk[i],
            pmin: p.min_position[i],
            pmax: p.max_position[i],
        }
    }};
}

/// The roots of `c0 + c1 t + c2 t²` in `(0, dt)`.
fn roots_in(c0: f64, c1: f64, c2: f64, dt: f64) -> [Option<f64>; 2] {
    let inside = |t: f64| (t > 0.0 && t < dt).then_some(t);
    if c2 == 0.0 {
        return [if c1 != 0.0 { inside(-c0 / c1) } else { None }, None];
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return [None, None];
    }
    let s = disc.sqrt();
    [
        inside((-c1 - s) / (2.0 * c2)),
        inside((-c1 + s) / (2.0 * c2)),
    ]
}

/// Checks joint `i`'s profile `pr` against `c`; `relaxed` is the plan's word that the joint
/// gave up its target velocity and acceleration; `t_end` (s) the plan's duration.
pub fn check_joint(
    i: usize,
    c: &JointCase,
    pr: &JerkProfile,
    relaxed: bool,
    t_end: f64,
) -> Result<(), String> {
    let JointCase {
        vmax,
        vmin,
        amax,
        amin,
        jmax: jm,
        ..
    } = *c;
    let (mut x, mut v, mut a) = (c.p0, c.v0, c.a0);
    let segs = pr.segments();
    if !(t_end.is_finite() && t_end >= 0.0) {
        return Err(format!("joint {i}: duration {t_end}"));
    }
    // a braked start may lie outside the limits: check from where it is inside (inside: within
    // the limits, and the velocity where the acceleration is brought to zero soonest too)
    let safe = |v: f64, a: f64| {
        let stop = v + a * a.abs() / (2.0 * jm);
        v <= vmax + 1e-9
            && v >= vmin - 1e-9
            && a <= amax + 1e-9
            && a >= amin - 1e-9
            && stop <= vmax + 1e-9
            && stop >= vmin - 1e-9
    };
    let mut inside = safe(v, a);
    // what solving the pieces' times to 1e-8 of the plan's duration costs (the planner allows
    // it: a profile stretched to thousands of times its minimum is solved to about that)
    let (psolve, vsolve, asolve) = (
        2e-8 * t_end * (vmax - vmin),
        2e-8 * t_end * (amax - amin),
        2e-8 * t_end * jm,
    );
    // the range, or no further out than the start
    let (lo_ok, hi_ok) = (c.pmin.min(c.p0), c.pmax.max(c.p0));
    let mut out_of_range = None;
    // each piece must start where the previous one (or the problem) ends, integrated here
    // within rounding of that piece's terms; the check then goes on from the piece's own start,
    // so that rounding is not compounded over long pieces
    // (and within what the resolution of its absolute start time costs: the previous piece's
    // length is read from two start times)
    let mut terms = 0.0f64;
    let mut resolution = [0.0f64; 3];
    // the velocity and acceleration magnitudes the pieces have passed through: the stored
    // states carry rounding relative to them
    let (mut v_scale, mut a_scale) = (c.v0.abs(), c.a0.abs());
    for (k, s) in segs.iter().enumerate() {
        let sc = 1e-9 * (1.0 + x.abs() + v.abs() + a.abs() + terms);
        let [rx, rv, ra] = resolution;
        if (s.position - x).abs() > sc + rx
            || (s.velocity - v).abs() > sc + rv
            || (s.acceleration - a).abs() > sc + ra
        {
            return Err(format!(
                "joint {i} piece {k}: starts at {s:?}, previous ends at {x} {v} {a}"
            ));
        }
        (x, v, a) = (s.position, s.velocity, s.acceleration);
        if !(s.jerk.abs() <= jm * (1.0 + 1e-9)) {
            return Err(format!("joint {i} piece {k}: jerk {} beyond {jm}", s.jerk));
        }
        let dt = if k + 1 < segs.len() {
            segs[k + 1].start_time
        } else {
            pr.duration()
        } - s.start_time;
        if !(dt >= 0.0) {
            return Err(format!("joint {i} piece {k}: lasts {dt} s"));
        }
        let (j, t) = (s.jerk, dt);
        // what rounding the piece's start time costs, too
        let tr = f64::EPSILON * (s.start_time.abs() + t);
        terms = v.abs() * (t + tr)
            + a.abs() * t * (t + tr)
            + j.abs() * t * t * (t + tr)
            + (a.abs() + j.abs() * t) * tr;
        let tl = t + tr;
        resolution = [
            4.0 * (v.abs() + a.abs() * tl + j.abs() * tl * tl) * tr,
            4.0 * (a.abs() + j.abs() * tl) * tr,
            4.0 * j.abs() * tr,
        ];
        v_scale += a.abs() * t + j.abs() * t * t;
        a_scale += j.abs() * t;
        let pos = |t: f64| x + v * t + a * t * t / 2.0 + j * t * t * t / 6.0;
        let (x1, v1, a1) = (pos(t), v + a * t + j * t * t / 2.0, a + j * t);
        if inside {
            // plus what the resolution of the piece's absolute time costs at its jerk
            let tv = 1e-8 * (1.0 + vmax.abs() + vmin.abs())
                + 1e-10 * v_scale
                + 4.0 * (a.abs() + j.abs() * t) * tr
                + vsolve;
            let ta = 1e-8 * (1.0 + amax.abs() + amin.abs())
                + 1e-10 * a_scale
                + 4.0 * j.abs() * tr
                + asolve;
            let mut vs = [v1, f64::NAN];
            if j != 0.0 && a * a1 < 0.0 {
                let tz = -a / j;
                vs[1] = v + a * tz + j * tz * tz / 2.0;
            }
            for vv in vs.into_iter().filter(|q| !q.is_nan()) {
                if vv > vmax + tv || vv < vmin - tv {
                    return Err(format!(
                        "joint {i} piece {k}: velocity {vv} beyond [{vmin}, {vmax}]"
                    ));
                }
            }
            if a1 > amax + ta || a1 < amin - ta {
                return Err(format!(
                    "joint {i} piece {k}: acceleration {a1} beyond [{amin}, {amax}]"
                ));
            }
        }
        // the position at the piece's end and where its velocity turns
        let ptol = 1e-7 * (1.0 + x.abs() + terms) + psolve;
        for tp in roots_in(v, a, j / 2.0, t).into_iter().flatten().chain([t]) {
            let xp = pos(tp);
            if out_of_range.is_none() && !(xp >= lo_ok - ptol && xp <= hi_ok + ptol) {
                out_of_range = Some(xp);
            }
        }
        (x, v, a) = (x1, v1, a1);
        inside = inside || safe(v, a);
    }
    if let Some(xp) = out_of_range {
        return Err(format!(
            "joint {i}: the path reaches {xp}, outside [{lo_ok}, {hi_ok}]"
        ));
    }
    // a synchronised plan's profiles all last the common duration
    if (pr.duration() - t_end).abs() > 1e-9 * (1.0 + t_end) {
        return Err(format!("joint {i}: lasts {} of {t_end}", pr.duration()));
    }
    let fs = pr.final_state();
    // (the last piece's length, too, is read from two absolute times)
    let [rx, rv, ra] = resolution;
    let sc = 1e-7 * (1.0 + c.pf.abs() + c.p0.abs() + t_end * (vmax - vmin) + terms);
    if !((x - c.pf).abs() <= sc + rx) {
        return Err(format!("joint {i}: ends at {x}, target {}", c.pf));
    }
    let (vtol, atol) = (
        1e-7 * (1.0 + vmax - vmin + c.v0.abs()) + 1e-10 * v_scale + rv + vsolve,
        1e-7 * (1.0 + amax - amin + c.a0.abs()) + 1e-10 * a_scale + ra + asolve,
    );
    if !relaxed && !((v - c.vf).abs() <= vtol && (a - c.af).abs() <= atol) {
        return Err(format!(
            "joint {i}: ends with {v}, {a}; target {} {}",
            c.vf, c.af
        ));
    }
    if relaxed && !(v <= vmax + vtol && v >= vmin - vtol && a <= amax + atol && a >= amin - atol) {
        return Err(format!(
            "joint {i}: relaxed to {v}, {a}, outside the limits"
        ));
    }
    if !((fs.velocity - v).abs() <= vtol) {
        return Err(format!(
            "joint {i}: final state {fs:?} but the pieces end at {v}"
        ));
    }
    // the position is the integral of the velocity: Simpson's rule over `at`'s velocity, piece
    // by piece
    let mut integral = 0.0;
    for (k, s) in segs.iter().enumerate() {
        let (t0, t1) = (
            s.start_time,
            if k + 1 < segs.len() {
                segs[k + 1].start_time
            } else {
                pr.duration()
            },
        );
        let v = |t: f64| pr.at(t).velocity;
        integral += (t1 - t0) / 6.0
            * (v(t0 + 1e-12 * (t1 - t0)) + 4.0 * v(0.5 * (t0 + t1)) + v(t1 - 1e-12 * (t1 - t0)));
    }
    let moved = pr.at(t_end).position - c.p0;
    let sc = 1e-6 * (1.0 + moved.abs() + t_end * (vmax - vmin) + terms);
    if !((integral - moved).abs() <= sc) {
        return Err(format!(
            "joint {i}: the velocity integrates to {integral}, the position moves {moved}"
        ));
    }
    Ok(())
}
