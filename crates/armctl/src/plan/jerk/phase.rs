//! Phase synchronisation: joints whose starts and targets lie on one line in state space move
//! as one profile scaled per joint.

use super::*;

/// The straight line through joint space from the start to the target, where the start and
/// target velocities and accelerations lie along it: the one-joint problem of its parameter s
/// (0 at the start, 1 at the target; velocity, acceleration and jerk limits the tightest of
/// the joints' along it; the range the joints' ranges allow) and each joint's displacement
/// (rad). `None` where the states are not on the line (to a relative 1e-12), nothing moves, or
/// a start is outside the limits, a joint's or the line's: a brake is a joint's own, at its
/// whole jerk (a copy of the line's would brake more slowly, and stay beyond the limit for
/// longer than a brake may).
pub(super) fn phase_line(xs: &[Joint3]) -> Option<(Joint3, [f64; MAX_DOF])> {
    if xs
        .iter()
        .any(|x| joint::brake(x.v0, x.a0, &x.lim).duration() > 0.0)
    {
        return None;
    }
    let mut delta = [0.0; MAX_DOF];
    let mut r = 0;
    for (i, x) in xs.iter().enumerate() {
        delta[i] = x.pf - x.p0;
        if delta[i].abs() > delta[r].abs() {
            r = i;
        }
    }
    let dr = delta[r];
    if !(dr != 0.0 && dr.is_finite()) {
        return None;
    }
    let xr = &xs[r];
    // the line's start and target state, per unit of displacement
    let (sv0, sa0, svf, saf) = (xr.v0 / dr, xr.a0 / dr, xr.vf / dr, xr.af / dr);
    let on = |value: f64, along: f64| (value - along).abs() <= 1e-12 * value.abs().max(along.abs());
    let mut lim = Lim3 {
        vmax: f64::INFINITY,
        vmin: f64::NEG_INFINITY,
        amax: f64::INFINITY,
        amin: f64::NEG_INFINITY,
        j: f64::INFINITY,
    };
    let (mut smin, mut smax) = (f64::NEG_INFINITY, f64::INFINITY);
    for (i, x) in xs.iter().enumerate() {
        let d = delta[i];
        if !(on(x.v0, sv0 * d) && on(x.a0, sa0 * d) && on(x.vf, svf * d) && on(x.af, saf * d)) {
            return None;
        }
        if d == 0.0 {
            continue;
        }
        // joint i's velocity is d·ṡ, so ṡ lies within [vmin, vmax]/d (the ends swapped where
        // d < 0); the same for the acceleration, jerk and position
        let (vhi, vlo, ahi, alo) = if d > 0.0 {
            (
                x.lim.vmax / d,
                x.lim.vmin / d,
                x.lim.amax / d,
                x.lim.amin / d,
            )
        } else {
            (
                x.lim.vmin / d,
                x.lim.vmax / d,
                x.lim.amin / d,
                x.lim.amax / d,
            )
        };
        lim.vmax = lim.vmax.min(vhi);
        lim.vmin = lim.vmin.max(vlo);
        lim.amax = lim.amax.min(ahi);
        lim.amin = lim.amin.max(alo);
        lim.j = lim.j.min(x.lim.j / d.abs());
        let (lo, hi) = ((x.pmin - x.p0) / d, (x.pmax - x.p0) / d);
        smin = smin.max(lo.min(hi));
        smax = smax.min(lo.max(hi));
    }
    let line = Joint3 {
        p0: 0.0,
        v0: sv0,
        a0: sa0,
        pf: 1.0,
        vf: svf,
        af: saf,
        lim,
        pmin: smin.min(0.0),
        pmax: smax.max(1.0),
    };
    // nor where the line itself must brake (a start acceleration its jerk, the slowest of the
    // joints', cannot bring to zero before a joint's velocity passes its limit)
    if joint::brake(line.v0, line.a0, &line.lim).duration() > 0.0 {
        return None;
    }
    Some((line, delta))
}

/// The phase-synchronised plan into `out`: the line's parameter planned as one joint
/// (time-optimal), each joint's pieces its displacement times the parameter's jerk, run from
/// its own start and checked as every joint's are ([`finish_joint`]). An error where the line
/// cannot be planned or a joint's copy fails its checks (`out` then holds no meaningful plan).
pub(super) fn phase_profiles(
    xs: &[Joint3],
    line: &Joint3,
    delta: &[f64; MAX_DOF],
    reject_illogical: bool,
    out: &mut JerkCoreOut<'_>,
) -> Result<(), PlanError> {
    let mut profile = [JerkProfile::default(); 1];
    let (mut min, mut blocked, mut relaxed) = ([0.0; 1], [[None; 2]; 1], [false; 1]);
    let (mut duration, mut extended, mut phase) = (0.0, false, false);
    let mut one = JerkCoreOut {
        profiles: &mut profile,
        min_durations: &mut min,
        blocked: &mut blocked,
        relaxed: &mut relaxed,
        duration: &mut duration,
        extended: &mut extended,
        phase: &mut phase,
    };
    let o = JerkOptions {
        synchronization: Synchronization::Exact,
        reject_illogical,
        phase: false,
    };
    plan_core(core::slice::from_ref(line), &o, &mut one)?;
    let segments = profile[0].segments();
    let total = profile[0].duration();
    let m = segments.len();
    let mut pieces = [(0.0, 0.0); MAX_JERK_SEGMENTS];
    for (k, sg) in segments.iter().enumerate() {
        let end = if k + 1 < m {
            segments[k + 1].start_time
        } else {
            total
        };
        pieces[k] = (end - sg.start_time, sg.jerk);
    }
    *out.duration = total;
    *out.extended = false;
    for (i, x) in xs.iter().enumerate() {
        let mut scaled = [(0.0, 0.0); MAX_JERK_SEGMENTS];
        for k in 0..m {
            scaled[k] = (pieces[k].0, delta[i] * pieces[k].1);
        }
        out.relaxed[i] = false;
        finish_joint(i, x, &scaled[..m], (x.vf, x.af), out)?;
    }
    *out.phase = true;
    Ok(())
}
