//! Independent checks of plans, shared by the plan integration tests.
#![allow(
    dead_code,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::needless_range_loop
)]

use armctl::plan::{Problem, Profile, Trajectory};

/// Checks a profile by integrating its segments from the problem's start state up to `t_end`
/// (s, the common duration: not read from the profile): no time gaps, no velocity steps, the end
/// state (1e-9 relative to the problem's scale), |a| ≤ amax and |v| ≤ vmax (1e-12 relative; a
/// start above vmax only falls), no segment starting after `t_end`.
#[allow(clippy::too_many_arguments)]
pub fn check_profile(
    p: &Profile,
    t_end: f64,
    p0: f64,
    v0: f64,
    pf: f64,
    vf: f64,
    vm: f64,
    a: f64,
) -> Result<(), String> {
    let segs = p.segments();
    let (lo, hi) = p.position_extrema();
    let pscale = p0
        .abs()
        .max(pf.abs())
        .max(lo.abs())
        .max(hi.abs())
        .max(1e-300);
    let vscale = v0.abs().max(vf.abs()).max(vm);
    // plus what representing instants near t = duration in f64 costs at the peak speed: a
    // sampled position cannot be better than |v|·ε·t
    let ptol = 1e-9 * pscale + 4.0 * f64::EPSILON * t_end * p.peaks().0;
    let vtol = 1e-9 * vscale + 4.0 * f64::EPSILON * t_end * a;
    let (mut pos, mut vel, mut t) = (p0, v0, 0.0);
    let mut vcap = v0.abs().max(vm);
    for (i, s) in segs.iter().enumerate() {
        let e = |m: &str| Err(format!("segment {i}: {m}: {s:?}"));
        if (s.start_time - t).abs() > 1e-12 * t_end.max(1e-300) {
            return e("time gap");
        }
        if (s.position - pos).abs() > ptol {
            return e(&format!("position jump from {pos}"));
        }
        if (s.velocity - vel).abs() > vtol {
            return e(&format!("velocity step from {vel}"));
        }
        if !(s.acceleration.abs() <= a * (1.0 + 1e-12)) {
            return e("acceleration above limit");
        }
        let end = segs.get(i + 1).map_or(t_end, |n| n.start_time);
        let dt = end - s.start_time;
        if !(dt >= 0.0) {
            return e("negative length");
        }
        pos = s.position + s.velocity * dt + 0.5 * s.acceleration * dt * dt;
        vel = s.velocity + s.acceleration * dt;
        if !(vel.abs() <= vcap * (1.0 + 1e-12) + 4.0 * f64::EPSILON * t_end * a) {
            return e(&format!("speed {vel} above {vcap}"));
        }
        vcap = vcap.min(vel.abs().max(vm));
        t = end;
    }
    if !((pos - pf).abs() <= ptol) {
        return Err(format!("end position {pos} vs {pf} (scale {pscale})"));
    }
    if !((vel - vf).abs() <= vtol) {
        return Err(format!("end velocity {vel} vs {vf}"));
    }
    if p.final_position() != pf || p.final_velocity() != vf {
        return Err("reported final state differs".into());
    }
    // sampling agrees with the segments at a few instants, continuously
    let d = t_end;
    for k in 0..=8 {
        let tt = d * k as f64 / 8.0;
        let s = p.at(tt);
        if !(s.position.is_finite() && s.velocity.is_finite()) {
            return Err(format!("at({tt}) not finite"));
        }
        let eps = d * 1e-9 + 1e-300;
        let s2 = p.at(tt + eps);
        if (s2.velocity - s.velocity).abs() > 1e-6 * vscale + a * eps * 2.0 {
            return Err(format!("velocity discontinuous at {tt}"));
        }
    }
    Ok(())
}

/// Checks every joint of a trajectory against its problem, each integrated up to the
/// trajectory's common duration, with `final_velocity` the velocity the trajectory says it
/// ends with.
pub fn check_trajectory<const N: usize>(tr: &Trajectory<N>, pr: &Problem<N>) -> Result<(), String> {
    if !(tr.duration().is_finite() && tr.duration() >= 0.0) {
        return Err(format!("duration {}", tr.duration()));
    }
    let fv = tr.final_velocity();
    for i in 0..N {
        let p = tr.profile(i);
        if !tr.relaxed()[i] && fv[i] != pr.target_velocity[i] {
            return Err(format!(
                "joint {i}: final velocity changed without relaxing"
            ));
        }
        if fv[i].abs() > pr.max_velocity[i] {
            return Err(format!("joint {i}: relaxed velocity {} above limit", fv[i]));
        }
        check_profile(
            p,
            tr.duration(),
            pr.position[i],
            pr.velocity[i],
            pr.target_position[i],
            fv[i],
            pr.max_velocity[i],
            pr.max_acceleration[i],
        )
        .map_err(|e| format!("joint {i}: {e}"))?;
    }
    Ok(())
}

/// Independent oracle for one joint (start speed within the limit): can it go from (0, v0) to
/// (d, vf) in exactly `t`? True when d lies between the least and the most distance coverable in
/// `t`, both bang-coast-bang profiles.
pub fn reachable_in(d: f64, v0: f64, vf: f64, vm: f64, a: f64, t: f64, rel: f64) -> bool {
    if t < (vf - v0).abs() / a * (1.0 - rel) {
        return false;
    }
    let area = |vc: f64| {
        let t1 = (vc - v0).abs() / a;
        let t3 = (vf - vc).abs() / a;
        0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3).max(0.0) + 0.5 * (vc + vf) * t3
    };
    let hi = area(((v0 + vf + a * t) / 2.0).min(vm));
    let lo = area(((v0 + vf - a * t) / 2.0).max(-vm));
    let scale = (hi - lo).abs() + d.abs() + (v0.abs() + vf.abs()) * t + 1e-300;
    d <= hi + rel * scale && d >= lo - rel * scale
}

/// Lowest and highest displacement (rad) reachable after exactly `t` from velocity v0 (any final
/// velocity): full deceleration or full acceleration, capped at ∓vm / ±vm.
pub fn displacement_range(v0: f64, vm: f64, a: f64, t: f64) -> (f64, f64) {
    let go = |s: f64| {
        let vcap = s * vm;
        let tr = ((vcap - v0) / (s * a)).clamp(0.0, t);
        v0 * tr + 0.5 * s * a * tr * tr + (v0 + s * a * tr) * (t - tr)
    };
    (go(-1.0), go(1.0))
}

/// The state (rad, rad/s) a profile reaches at `t` (s) when its segments are integrated from
/// (`p0`, `v0`) using only their accelerations and start times: independent of the positions,
/// velocities and final state the profile stores (which `Profile::at` returns after the end).
pub fn integrate(p: &Profile, p0: f64, v0: f64, t: f64) -> (f64, f64) {
    let segs = p.segments();
    let (mut pos, mut vel) = (p0, v0);
    for (i, s) in segs.iter().enumerate() {
        let end = segs.get(i + 1).map_or(t, |n| n.start_time).min(t);
        let dt = (end - s.start_time).max(0.0);
        pos += dt * (vel + 0.5 * s.acceleration * dt);
        vel += s.acceleration * dt;
    }
    (pos, vel)
}

/// Least distance (rad) coverable in `t` (s) from v0 ≥ 0 to w ≥ 0 (rad/s) without reversing,
/// with acceleration limit `a` (rad/s²): slow down at full acceleration, stop if need be, speed
/// up at full acceleration.
pub fn least_forward(v0: f64, w: f64, a: f64, t: f64) -> f64 {
    let vc = (0.5 * (v0 + w - a * t)).max(0.0);
    let t1 = (v0 - vc) / a;
    let t3 = (w - vc) / a;
    0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3) + 0.5 * (vc + w) * t3
}

/// Most distance (rad) coverable in `t` (s) from v0 to w (rad/s) with speed at most `cap`
/// (rad/s) and acceleration limit `a` (rad/s²): speed up at full acceleration, coast at the
/// cap if it is reached, slow down at full acceleration. `None` when `t` is too short to change
/// from v0 to w.
pub fn most_forward(v0: f64, w: f64, cap: f64, a: f64, t: f64) -> Option<f64> {
    if t < (w - v0).abs() / a * (1.0 - 1e-12) {
        return None;
    }
    let vc = (0.5 * (v0 + w + a * t)).min(cap).max(v0.max(w));
    let t1 = (vc - v0) / a;
    let t3 = (vc - w) / a;
    Some(0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3).max(0.0) + 0.5 * (vc + w) * t3)
}
