//! Per-direction limits (`min_velocity`, `min_acceleration`): closed forms, plans integrated
//! independently against the per-direction bounds, mirror symmetry, agreement with the
//! symmetric planner where the limits are nearly symmetric and with a Rust port of Ruckig, and
//! the refusal of bad limits.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

use armctl_support::ruckig_distribution;

use armctl::plan::{
    fixed_time_profile_limits, fixed_time_profile_relaxed_limits, min_time_profile_limits, plan,
    plan_any_dof, AnyDofProblem, JointLimits, PlanError, PlanOptions, Problem, Profile, Shape,
    Synchronization, Trajectory,
};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::SeedableRng;
use ruckig_distribution::{ruckig_problem, ruckig_problem_per_direction};

fn options(sync: Synchronization, shape: Shape, forbid_overspeed: bool) -> PlanOptions {
    PlanOptions {
        synchronization: sync,
        shape,
        forbid_overspeed,
        reject_illogical: false,
        ..Default::default()
    }
}

fn all_options() -> Vec<PlanOptions> {
    let mut v = Vec::new();
    for sync in [Synchronization::Paper, Synchronization::Exact] {
        for shape in [Shape::Spread, Shape::Trapezoid] {
            for fo in [false, true] {
                v.push(options(sync, shape, fo));
            }
        }
    }
    v
}

/// Integrates a profile's segments from the given start state up to `t_end` (s), checking
/// continuity, the acceleration within [amin, amax] and the velocity within [vmin, vmax] (a
/// start outside only comes back towards them), and returns the end state. Independent of the
/// planner: it reads only the segments' start times and accelerations.
fn integrate(
    p: &Profile,
    t_end: f64,
    p0: f64,
    v0: f64,
    vmin: f64,
    vmax: f64,
    amin: f64,
    amax: f64,
) -> Result<(f64, f64), String> {
    let segs = p.segments();
    let (mut pos, mut vel, mut t) = (p0, v0, 0.0);
    let vscale = v0.abs().max(vmax).max(-vmin);
    let (mut lo, mut hi) = (v0.min(vmin), v0.max(vmax));
    for (i, s) in segs.iter().enumerate() {
        let e = |m: String| Err(format!("segment {i}: {m}: {s:?}"));
        if (s.start_time - t).abs() > 1e-12 * t_end.max(1e-300) {
            return e("time gap".into());
        }
        if (s.velocity - vel).abs() > 1e-9 * vscale {
            return e(format!("velocity step from {vel}"));
        }
        if !(s.acceleration <= amax * (1.0 + 1e-12) && s.acceleration >= amin * (1.0 + 1e-12)) {
            return e(format!("acceleration outside [{amin}, {amax}]"));
        }
        let end = segs.get(i + 1).map_or(t_end, |n| n.start_time);
        let dt = end - s.start_time;
        if !(dt >= 0.0) {
            return e("negative length".into());
        }
        pos += vel * dt + 0.5 * s.acceleration * dt * dt;
        vel += s.acceleration * dt;
        let slack = 1e-12 * vscale + 4.0 * f64::EPSILON * t_end * amax.max(-amin);
        if !(vel <= hi + slack && vel >= lo - slack) {
            return e(format!("velocity {vel} outside [{lo}, {hi}]"));
        }
        lo = lo.max(vel.min(vmin));
        hi = hi.min(vel.max(vmax));
        t = end;
    }
    Ok((pos, vel))
}

fn lims<const N: usize>(pr: &Problem<N>, i: usize) -> (f64, f64, f64, f64) {
    (
        pr.min_velocity.map_or(-pr.max_velocity[i], |m| m[i]),
        pr.max_velocity[i],
        pr.min_acceleration
            .map_or(-pr.max_acceleration[i], |m| m[i]),
        pr.max_acceleration[i],
    )
}

/// Every joint integrated to the common duration: on its target position, on the final
/// velocity it reports (the asked one unless relaxed; Exact never relaxes), within its
/// per-direction limits.
fn check<const N: usize>(
    tr: &Trajectory<N>,
    pr: &Problem<N>,
    o: &PlanOptions,
) -> Result<(), String> {
    let t = tr.duration();
    if !(t.is_finite() && t >= 0.0) {
        return Err(format!("duration {t}"));
    }
    let fv = tr.final_velocity();
    for i in 0..N {
        let (vmin, vmax, amin, amax) = lims(pr, i);
        let (pos, vel) = integrate(
            tr.profile(i),
            t,
            pr.position[i],
            pr.velocity[i],
            vmin,
            vmax,
            amin,
            amax,
        )
        .map_err(|e| format!("joint {i}: {e}"))?;
        let (elo, ehi) = tr.profile(i).position_extrema();
        let pscale = pr.position[i]
            .abs()
            .max(pr.target_position[i].abs())
            .max(elo.abs())
            .max(ehi.abs());
        let vpeak = tr
            .profile(i)
            .velocity_range()
            .0
            .abs()
            .max(tr.profile(i).velocity_range().1.abs());
        let ptol = 1e-9 * pscale.max(1e-300) + 4.0 * f64::EPSILON * t * vpeak;
        let vtol = 1e-9 * vmax.max(-vmin).max(pr.velocity[i].abs())
            + 4.0 * f64::EPSILON * t * amax.max(-amin);
        if !((pos - pr.target_position[i]).abs() <= ptol) {
            return Err(format!(
                "joint {i}: ends at {pos}, not {}",
                pr.target_position[i]
            ));
        }
        if !((vel - fv[i]).abs() <= vtol) {
            return Err(format!(
                "joint {i}: ends at velocity {vel}, reports {}",
                fv[i]
            ));
        }
        if !(fv[i] <= vmax && fv[i] >= vmin) {
            return Err(format!(
                "joint {i}: final velocity {} outside [{vmin}, {vmax}]",
                fv[i]
            ));
        }
        if (o.synchronization == Synchronization::Exact || !tr.relaxed()[i])
            && fv[i] != pr.target_velocity[i]
        {
            return Err(format!(
                "joint {i}: final velocity {} not the target {}",
                fv[i], pr.target_velocity[i]
            ));
        }
        if tr.profile(i).duration() > t * (1.0 + 1e-12) + 1e-300 {
            return Err(format!(
                "joint {i}: profile lasts {} past the common {t}",
                tr.profile(i).duration()
            ));
        }
        if tr.min_durations()[i] > t * (1.0 + 1e-12)
            && !(o.synchronization == Synchronization::Paper)
        {
            return Err(format!(
                "joint {i}: common duration {t} below its minimum {}",
                tr.min_durations()[i]
            ));
        }
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// (a) closed forms

/// Rest to rest over d > 0 with a+ ≠ a−: the triangle peaks at v_p = √(2d/(1/a+ + 1/|a−|)) after
/// v_p/a+ and stops v_p/|a−| later; where v_p passes vmax it coasts at vmax for
/// (d − vmax²(1/a+ + 1/|a−|)/2)/vmax. Backward (d < 0) the roles swap: it starts at a− and stops
/// at a+, coasting at vmin. Catches a planner that uses one acceleration for both ramps (the
/// symmetric formula with either limit gives another time), uses amax to brake a forward move,
/// or coasts at −vmax instead of vmin.
#[test]
fn rest_to_rest_closed_form() {
    let (vmin, vmax, amin, amax) = (-0.7, 2.0, -3.0, 1.25);
    let limits = JointLimits {
        min_velocity: vmin,
        max_velocity: vmax,
        min_acceleration: amin,
        max_acceleration: amax,
    };
    let time = |d: f64| {
        // independent of the planner: the textbook bang-(coast)-bang time
        let (v, up, down) = if d > 0.0 {
            (vmax, amax, -amin)
        } else {
            (-vmin, -amin, amax)
        };
        let d = d.abs();
        let k = 1.0 / up + 1.0 / down;
        let vp = (2.0 * d / k).sqrt();
        if vp <= v {
            vp * k
        } else {
            v * k + (d - 0.5 * v * v * k) / v
        }
    };
    for d in [0.05, 0.4, 1.0, 3.0, 10.0, -0.05, -0.1, -0.4, -3.0] {
        let want = time(d);
        let p = min_time_profile_limits(0.5, 0.0, 0.5 + d, 0.0, &limits).unwrap();
        assert!(
            (p.duration() - want).abs() <= 1e-12 * want,
            "d {d}: {} vs {want}",
            p.duration()
        );
        for o in all_options() {
            let mut pr = Problem::<1>::rest_to_rest([0.5], [0.5 + d], [vmax], [amax]);
            pr.min_velocity = Some([vmin]);
            pr.min_acceleration = Some([amin]);
            let tr = plan(&pr, &o).unwrap();
            assert!(
                (tr.duration() - want).abs() <= 1e-12 * want,
                "d {d} {o:?}: {} vs {want}",
                tr.duration()
            );
            check(&tr, &pr, &o).unwrap();
        }
    }
    // the triangle's first ramp: a+ forward, a− backward
    let p = min_time_profile_limits(0.0, 0.0, 0.05, 0.0, &limits).unwrap();
    assert_eq!(p.segments()[0].acceleration, amax);
    assert_eq!(p.segments()[1].acceleration, amin);
    let p = min_time_profile_limits(0.0, 0.0, -0.05, 0.0, &limits).unwrap();
    assert_eq!(p.segments()[0].acceleration, amin);
    assert_eq!(p.segments()[1].acceleration, amax);
}

/// A start velocity above vmax is braked at a− (the braking sign) down to vmax, one below vmin
/// at a+ up to vmin: (v0 − vmax)/|a−| and (vmin − v0)/a+ seconds, then the closed form above.
/// Catches a brake that uses max_acceleration for both signs or brakes to −vmax.
#[test]
fn brake_uses_the_limit_of_its_sign() {
    let limits = JointLimits {
        min_velocity: -0.5,
        max_velocity: 1.0,
        min_acceleration: -4.0,
        max_acceleration: 0.5,
    };
    let p = min_time_profile_limits(0.0, 3.0, 100.0, 0.0, &limits).unwrap();
    let s = p.segments()[0];
    assert_eq!(s.acceleration, -4.0);
    assert!(
        (p.segments()[1].start_time - 0.5).abs() < 1e-15,
        "{:?}",
        p.segments()
    );
    let p = min_time_profile_limits(0.0, -2.5, -100.0, 0.0, &limits).unwrap();
    assert_eq!(p.segments()[0].acceleration, 0.5);
    assert!(
        (p.segments()[1].start_time - 4.0).abs() < 1e-15,
        "{:?}",
        p.segments()
    );
    assert!((p.at(4.0).velocity + 0.5).abs() < 1e-12);
    // it then coasts at vmin and stops at a+: d = −100 from the brake's end
    let pb: f64 = -2.5 * 4.0 + 0.5 * 0.5 * 16.0;
    let rest = -100.0 - pb;
    let k = 1.0 / 0.5; // starts at vmin already, stops at a+
    let want = 4.0 + (rest.abs() - 0.5 * 0.25 * k) / 0.5 + 0.5 * k;
    assert!(
        (p.duration() - want).abs() < 1e-12 * want,
        "{} vs {want}",
        p.duration()
    );
}

/// A fixed duration with per-direction limits: a rest-to-rest trapezoid of duration T over d
/// has plateau v with d = vT − v²(1/a+ + 1/|a−|)/2, the smaller root (independent quadratic).
/// Catches a trapezoid whose plateau solves the symmetric quadratic.
#[test]
fn fixed_time_trapezoid_closed_form() {
    let limits = JointLimits {
        min_velocity: -5.0,
        max_velocity: 5.0,
        min_acceleration: -0.5,
        max_acceleration: 2.0,
    };
    let (d, t): (f64, f64) = (1.0, 4.0);
    let k = 1.0 / 2.0 + 1.0 / 0.5;
    let v = (t - (t * t - 2.0 * k * d).sqrt()) / k;
    let p = fixed_time_profile_limits(0.0, 0.0, d, 0.0, &limits, t, Shape::Trapezoid).unwrap();
    let plateau = p.segments()[1].velocity;
    assert!((plateau - v).abs() < 1e-12, "{plateau} vs {v}");
    assert!((p.duration() - t).abs() < 1e-12);
    let (pos, vel) = integrate(&p, t, 0.0, 0.0, -5.0, 5.0, -0.5, 2.0).unwrap();
    assert!((pos - d).abs() < 1e-12 && vel.abs() < 1e-12);
    // the relaxed entry: with all the time it needs, the asked final velocity
    let o = fixed_time_profile_relaxed_limits(0.0, 0.0, d, 0.0, &limits, t, Shape::Spread).unwrap();
    assert!(!o.relaxed);
    let (pos, _) = integrate(&o.profile, t, 0.0, 0.0, -5.0, 5.0, -0.5, 2.0).unwrap();
    assert!((pos - d).abs() < 1e-12);
}

// ------------------------------------------------------------------------------------------
// symmetric limits given explicitly, and near-symmetric ones

/// `Some(−max)` is the same problem as `None`: bit for bit the same plan. Catches a dispatch
/// that sends explicit symmetric limits down the per-direction path (rounding would differ).
#[test]
fn explicit_symmetric_limits_are_the_symmetric_plan() {
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..2000 {
        let pr: Problem<4> = ruckig_problem(&mut rng);
        let mut ex = pr;
        ex.min_velocity = Some(pr.max_velocity.map(|v| -v));
        ex.min_acceleration = Some(pr.max_acceleration.map(|a| -a));
        for o in all_options() {
            match (plan(&pr, &o), plan(&ex, &o)) {
                (Ok(a), Ok(b)) => assert_eq!(a, b),
                (Err(a), Err(b)) => assert_eq!(a, b),
                (a, b) => panic!("{a:?} vs {b:?}"),
            }
        }
    }
}

/// Limits asymmetric by one part in 10¹³ go through the per-direction stages, and must give
/// the symmetric planner's durations to 1e-9 (the two implementations are independent code
/// paths). Catches a per-direction stage that swaps the two limits somewhere, or whose closed
/// forms do not reduce to the symmetric ones.
#[test]
fn nearly_symmetric_limits_agree_with_the_symmetric_planner() {
    let mut rng = StdRng::seed_from_u64(12);
    let (mut compared, mut differ) = (0, 0);
    for k in 0..20_000 {
        let pr: Problem<3> = ruckig_problem(&mut rng);
        let mut nr = pr;
        let f = 1.0 - 1e-13;
        nr.min_velocity = Some(pr.max_velocity.map(|v| -v * f));
        nr.min_acceleration = Some(pr.max_acceleration.map(|a| -a * f));
        // the target velocity must stay within the narrowed lower limit
        if (0..3).any(|i| pr.target_velocity[i] < nr.min_velocity.unwrap()[i]) {
            continue;
        }
        for o in all_options() {
            let (a, b) = (plan(&pr, &o), plan(&nr, &o));
            let (Ok(a), Ok(b)) = (a, b) else {
                panic!("{k} {o:?}: {a:?} vs {b:?} for {pr:?}");
            };
            check(&b, &nr, &o).unwrap_or_else(|e| panic!("{k} {o:?}: {e} {nr:?}"));
            compared += 1;
            let rel = (a.duration() - b.duration()).abs() / a.duration().max(1e-300);
            if rel > 1e-9 {
                differ += 1;
                eprintln!("{k} {o:?}: {} vs {} ({rel:e})", a.duration(), b.duration());
            }
        }
    }
    assert_eq!(differ, 0, "{differ} of {compared} durations differ");
}

// ------------------------------------------------------------------------------------------
// (b) property tests

fn per_direction_problem<const N: usize>(seed: u64) -> Problem<N> {
    let mut rng = StdRng::seed_from_u64(seed);
    ruckig_problem_per_direction(&mut rng)
}

fn check_all<const N: usize>(pr: &Problem<N>) -> Result<(), TestCaseError> {
    let mut exact_t = None;
    for o in all_options() {
        let tr = plan(pr, &o).map_err(|e| TestCaseError::fail(format!("{o:?}: {e:?} {pr:?}")))?;
        check(&tr, pr, &o).map_err(|e| TestCaseError::fail(format!("{o:?}: {e} {pr:?}")))?;
        let slow = tr.min_durations().iter().cloned().fold(0.0, f64::max);
        if o.forbid_overspeed {
            // a joint not flagged keeps its speed of travel within the band: at most the higher
            // of its (braked) start and final velocities in its direction of travel
            for i in 0..N {
                if tr.overspeed_joints()[i] {
                    continue;
                }
                let (vmin, vmax, _, _) = lims(pr, i);
                let d = pr.target_position[i] - pr.position[i];
                let (v0, vf) = (pr.velocity[i], pr.target_velocity[i]);
                let dir = if d != 0.0 {
                    d.signum()
                } else if v0 != 0.0 {
                    -v0.signum()
                } else if vf != 0.0 {
                    -vf.signum()
                } else {
                    1.0
                };
                let top = (dir * v0.clamp(vmin, vmax)).max(dir * vf).max(0.0);
                // after any brake of a start outside the limits (which only slows)
                let p = tr.profile(i);
                let skip = usize::from(v0 > vmax || v0 < vmin);
                let fastest = p
                    .segments()
                    .iter()
                    .skip(skip)
                    .map(|s| dir * s.velocity)
                    .fold(dir * p.final_velocity(), f64::max);
                prop_assert!(
                    fastest <= top + 1e-9 * vmax.max(-vmin),
                    "{o:?} joint {i}: {fastest} above its band's top {top} {pr:?}"
                );
            }
        }
        match o.synchronization {
            Synchronization::Paper => {
                prop_assert!(
                    tr.extended() || tr.duration() == slow,
                    "paper: {} vs slowest {slow}",
                    tr.duration()
                );
            }
            Synchronization::Exact => {
                prop_assert!(tr.duration() >= slow);
                // the duration depends on neither the shape nor the overspeed option
                if let Some(t) = exact_t {
                    prop_assert_eq!(t, tr.duration());
                }
                exact_t = Some(tr.duration());
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    /// Per-direction Ruckig problems of 3 joints: every policy and shape, with and without
    /// forbid_overspeed, integrated independently (target reached, limits of both signs kept,
    /// one common duration). Catches any stage that breaks a bound of either sign or misses the
    /// target.
    #[test]
    fn per_direction_plans_reach_their_targets_within_their_limits(seed in any::<u64>()) {
        check_all(&per_direction_problem::<3>(seed))?;
    }

    /// The same with start velocities scaled up to 20× (braking from outside [vmin, vmax]) and
    /// strongly lopsided limits (ratios up to 100).
    #[test]
    fn per_direction_with_braking_and_lopsided_limits(seed in any::<u64>(), vscale in 1.0f64..20.0, ratio in 0.01f64..100.0) {
        let mut pr = per_direction_problem::<3>(seed);
        for i in 0..3 {
            pr.velocity[i] *= vscale;
        }
        let amin = pr.min_acceleration.unwrap().map(|a| a * ratio.sqrt());
        pr.min_acceleration = Some(amin);
        pr.max_acceleration = pr.max_acceleration.map(|a| a / ratio.sqrt());
        check_all(&pr)?;
    }

    /// (c) Mirror symmetry: negating positions and velocities and swapping the limits
    /// (vmin ↔ −vmax, amin ↔ −amax) mirrors the plan — the same duration and flags, the state
    /// negated at every instant. Catches a stage that takes the limit of the wrong sign in one
    /// direction only.
    #[test]
    fn mirrored_problem_gives_the_mirrored_plan(seed in any::<u64>()) {
        let pr = per_direction_problem::<3>(seed);
        let mut m = pr;
        m.position = pr.position.map(|x| -x);
        m.velocity = pr.velocity.map(|x| -x);
        m.target_position = pr.target_position.map(|x| -x);
        m.target_velocity = pr.target_velocity.map(|x| -x);
        m.max_velocity = pr.min_velocity.unwrap().map(|x| -x);
        m.min_velocity = Some(pr.max_velocity.map(|x| -x));
        m.max_acceleration = pr.min_acceleration.unwrap().map(|x| -x);
        m.min_acceleration = Some(pr.max_acceleration.map(|x| -x));
        for o in all_options() {
            let a = plan(&pr, &o).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
            let b = plan(&m, &o).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
            let t = a.duration();
            prop_assert!((t - b.duration()).abs() <= 1e-12 * t.max(1e-300), "{o:?}: {t} vs {}", b.duration());
            prop_assert_eq!(a.relaxed(), b.relaxed());
            prop_assert_eq!(a.daring_joints(), b.daring_joints());
            for k in 0..=64 {
                let tt = t * k as f64 / 64.0;
                let (sa, sb) = (a.at(tt), b.at(tt));
                for i in 0..3 {
                    let scale = 1e-9 * (1.0 + pr.position[i].abs() + pr.target_position[i].abs() + t * pr.max_velocity[i].max(m.max_velocity[i]));
                    prop_assert!((sa[i].position + sb[i].position).abs() <= scale, "{o:?} joint {i} at {tt}: {} vs {}", sa[i].position, sb[i].position);
                    prop_assert!((sa[i].velocity + sb[i].velocity).abs() <= scale, "{o:?} joint {i} at {tt}: {} vs {}", sa[i].velocity, sb[i].velocity);
                }
            }
        }
    }
}

// ------------------------------------------------------------------------------------------
// (d) agreement with a Rust port of Ruckig

/// Exact durations against rsruckig's (second order, `min_velocity`/`min_acceleration` set) on
/// per-direction problems of 1, 3 and 6 joints: within 1e-9 relative wherever it finds a plan.
/// Catches a wrong minimum time or blocked interval with asymmetric limits (the synchronised
/// duration is the smallest outside every blocked interval).
#[test]
fn exact_durations_agree_with_rsruckig() {
    fn run<const N: usize>(count: usize, seed: u64) -> (usize, usize) {
        use rsruckig::prelude::{
            DataArrayOrVec, IgnoreErrorHandler, InputParameter, Ruckig, Trajectory as RTrajectory,
        };
        let mut rng = StdRng::seed_from_u64(seed);
        let mut otg = Ruckig::<N, IgnoreErrorHandler>::new(None, 0.001);
        let mut traj = RTrajectory::<N>::new(None);
        let o = options(Synchronization::Exact, Shape::Trapezoid, false);
        let (mut agree, mut theirs_failed) = (0, 0);
        for _ in 0..count {
            let p: Problem<N> = ruckig_problem_per_direction(&mut rng);
            let mut inp = InputParameter::<N>::new(None);
            let (mut vmin, mut amin) = (
                DataArrayOrVec::<f64, N>::new(None, 0.0),
                DataArrayOrVec::<f64, N>::new(None, 0.0),
            );
            for i in 0..N {
                inp.current_position[i] = p.position[i];
                inp.current_velocity[i] = p.velocity[i];
                inp.current_acceleration[i] = 0.0;
                inp.target_position[i] = p.target_position[i];
                inp.target_velocity[i] = p.target_velocity[i];
                inp.target_acceleration[i] = 0.0;
                inp.max_velocity[i] = p.max_velocity[i];
                inp.max_acceleration[i] = p.max_acceleration[i];
                inp.max_jerk[i] = f64::INFINITY;
                vmin[i] = p.min_velocity.unwrap()[i];
                amin[i] = p.min_acceleration.unwrap()[i];
            }
            inp.min_velocity = Some(vmin);
            inp.min_acceleration = Some(amin);
            let t = plan(&p, &o)
                .unwrap_or_else(|e| panic!("{e:?} {p:?}"))
                .duration();
            match otg.calculate(&inp, &mut traj) {
                Ok(_) => {
                    let d = traj.get_duration();
                    assert!(
                        (d - t).abs() <= 1e-9 * t.max(1e-300),
                        "{t} vs rsruckig {d}: {p:?}"
                    );
                    agree += 1;
                }
                Err(_) => theirs_failed += 1,
            }
        }
        (agree, theirs_failed)
    }
    for (agree, failed) in [run::<1>(3000, 21), run::<3>(3000, 23), run::<6>(3000, 26)] {
        assert!(agree >= 2900, "{agree} agree, rsruckig failed {failed}");
    }
}

// ------------------------------------------------------------------------------------------
// bad input

fn one(vmin: f64, amin: f64) -> Problem<2> {
    let mut pr = Problem::<2>::rest_to_rest([0.0; 2], [1.0, -1.0], [1.0; 2], [1.0; 2]);
    pr.min_velocity = Some([-1.0, vmin]);
    pr.min_acceleration = Some([-1.0, amin]);
    pr
}

/// A lower limit that is not negative, not finite, or beyond the planner's scale is refused
/// with a typed error naming joint 1, the setting and the value; a target velocity below
/// min_velocity names that bound. Catches a validation that checks only the upper limits (the
/// planner would divide by zero or a negative slope and return NaN).
#[test]
fn bad_lower_limits_are_refused() {
    let o = PlanOptions::default();
    for (vmin, amin, quantity) in [
        (0.0, -1.0, "min_velocity"),
        (0.5, -1.0, "min_velocity"),
        (-1.0, 0.0, "min_acceleration"),
        (-1.0, 2.0, "min_acceleration"),
    ] {
        let e = plan(&one(vmin, amin), &o).unwrap_err();
        assert_eq!(
            e,
            PlanError::NonNegativeLimit {
                joint: 1,
                quantity,
                value: if quantity == "min_velocity" {
                    vmin
                } else {
                    amin
                }
            }
        );
        assert_eq!(e.joint(), Some(1));
    }
    for (vmin, amin, quantity) in [
        (f64::NAN, -1.0, "min_velocity"),
        (-1.0, f64::NEG_INFINITY, "min_acceleration"),
        (-1.0, f64::NAN, "min_acceleration"),
    ] {
        let e = plan(&one(vmin, amin), &o).unwrap_err();
        assert!(
            matches!(e, PlanError::NotFinite { joint: 1, quantity: q, .. } if q == quantity),
            "{e:?}"
        );
    }
    let e = plan(&one(-1e-200, -1.0), &o).unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::OutOfScale {
                joint: 1,
                quantity: "min_velocity",
                ..
            }
        ),
        "{e:?}"
    );
    let e = plan(&one(-1.0, -1e200), &o).unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::OutOfScale {
                joint: 1,
                quantity: "min_acceleration",
                ..
            }
        ),
        "{e:?}"
    );
    let mut pr = one(-0.3, -1.0);
    pr.target_velocity = [0.0, -0.5];
    assert_eq!(
        plan(&pr, &o).unwrap_err(),
        PlanError::TargetVelocityOutOfReach {
            joint: 1,
            value: -0.5,
            bound: -0.3
        }
    );
    // the run-time entry and the single-joint ones refuse the same
    let mut d = AnyDofProblem::new(2);
    d.max_velocity[..2].copy_from_slice(&[1.0; 2]);
    d.max_acceleration[..2].copy_from_slice(&[1.0; 2]);
    let mut mv = [-1.0; armctl::MAX_DOF];
    mv[1] = 0.0;
    d.min_velocity = Some(mv);
    assert!(matches!(
        plan_any_dof(&d, &o),
        Err(PlanError::NonNegativeLimit {
            joint: 1,
            quantity: "min_velocity",
            ..
        })
    ));
    let l = JointLimits {
        min_velocity: -1.0,
        max_velocity: 1.0,
        min_acceleration: 0.0,
        max_acceleration: 1.0,
    };
    assert!(matches!(
        min_time_profile_limits(0.0, 0.0, 1.0, 0.0, &l),
        Err(PlanError::NonNegativeLimit {
            joint: 0,
            quantity: "min_acceleration",
            ..
        })
    ));
}

/// Daring counts a fraction of the limit in the direction of motion: a joint moving backward
/// near its small |vmin| is daring though far below vmax, and one moving forward near vmax is
/// not judged by |vmin|. Catches a daring test against max_velocity alone.
#[test]
fn daring_is_judged_per_direction() {
    let mut pr = Problem::<1>::rest_to_rest([0.0], [-10.0], [5.0], [1.0]);
    pr.min_velocity = Some([-0.5]);
    pr.min_acceleration = Some([-1.0]);
    let tr = plan(&pr, &PlanOptions::default()).unwrap();
    assert!(
        tr.daring(),
        "coasting at vmin = −0.5 is its full backward speed"
    );
    let mut pr = Problem::<1>::rest_to_rest([0.0], [0.02], [5.0], [1.0]);
    pr.min_velocity = Some([-0.1]);
    pr.min_acceleration = Some([-1.0]);
    let tr = plan(&pr, &PlanOptions::default()).unwrap();
    // peak √(2·0.02/2) ≈ 0.14 rad/s: above 0.8·|vmin| but far below 0.8·vmax
    assert!(!tr.daring());
}

/// The blocked interval with a+ ≠ a−: for v0 = vf = v > 0 over d > 0 it is
/// t = (v ∓ √q)(1/a+ + 1/a−), q = (v²/a+ + v²/a− − 2d)·a+a−/(a+ + a−) (slow down at a− to ±√q,
/// back up at a+). A second joint whose minimum time falls inside it makes Exact take the far
/// end; a fixed duration inside it is refused. Catches a blocked interval computed with one
/// acceleration (either one gives other bounds).
#[test]
fn blocked_interval_closed_form() {
    let (v, d, up, dn) = (1.0f64, 0.3f64, 2.0f64, 1.0f64);
    let q = (v * v / up + v * v / dn - 2.0 * d) * up * dn / (up + dn);
    let k = 1.0 / up + 1.0 / dn;
    let (lo, hi) = ((v - q.sqrt()) * k, (v + q.sqrt()) * k);
    let mut pr = Problem::<2>::rest_to_rest([0.0, 0.0], [d, 0.25], [5.0, 1.0], [up, 1.0]);
    pr.velocity = [v, 0.0];
    pr.target_velocity = [v, 0.0];
    pr.min_velocity = Some([-5.0, -1.0]);
    pr.min_acceleration = Some([-dn, -1.0]);
    let o = options(Synchronization::Exact, Shape::Spread, false);
    let tr = plan(&pr, &o).unwrap();
    let (blo, bhi) = tr.blocked_intervals()[0].expect("a blocked interval");
    assert!(
        (blo - lo).abs() < 1e-12 && (bhi - hi).abs() < 1e-12,
        "({blo}, {bhi}) vs ({lo}, {hi})"
    );
    assert!(
        (tr.duration() - hi).abs() < 1e-12,
        "{} vs {hi}",
        tr.duration()
    );
    check(&tr, &pr, &o).unwrap();
    let l = JointLimits {
        min_velocity: -5.0,
        max_velocity: 5.0,
        min_acceleration: -dn,
        max_acceleration: up,
    };
    let mid = 0.5 * (lo + hi);
    assert!(matches!(
        fixed_time_profile_limits(0.0, v, d, v, &l, mid, Shape::Trapezoid),
        Err(PlanError::InfeasibleDuration { .. })
    ));
    for t in [lo, hi, hi + 1.0] {
        let p = fixed_time_profile_limits(0.0, v, d, v, &l, t, Shape::Spread).unwrap();
        let (pos, vel) = integrate(&p, t, 0.0, v, -5.0, 5.0, -dn, up).unwrap();
        assert!(
            (pos - d).abs() < 1e-12 && (vel - v).abs() < 1e-12,
            "{t}: {pos} {vel}"
        );
    }
    // the paper's rule in the blocked interval gives up final velocity instead, where the target
    // can be reached at all: braking at a− from v the joint is at t − t²/2 at best, so from
    // t = 1 + √0.4 on
    let late = 2.2;
    assert!(late > 1.0 + 0.4f64.sqrt() && late < hi);
    let r = fixed_time_profile_relaxed_limits(0.0, v, d, v, &l, late, Shape::Spread).unwrap();
    assert!(r.relaxed && r.final_velocity < v);
    let (pos, vel) = integrate(&r.profile, late, 0.0, v, -5.0, 5.0, -dn, up).unwrap();
    assert!((pos - d).abs() < 1e-12 && (vel - r.final_velocity).abs() < 1e-12);
}

/// The spread shape rest to rest with time to spare is the paper's triangle, its two slopes the
/// same fraction k of their limits: height H = 2d/T, rise T·a−/(a+ + a−), fall T·a+/(a+ + a−),
/// k = 2d(1/a+ + 1/a−)/T² (independent closed form). Backward the roles of the limits swap.
/// Catches a bump whose rise and fall shares are swapped or whose slopes are equal (they would
/// pass a limit and fall back to the trapezoid's three pieces), or a bump at the wrong limit.
#[test]
fn spread_triangle_closed_form() {
    let (up, dn) = (0.5f64, 3.0f64);
    let l = JointLimits {
        min_velocity: -4.0,
        max_velocity: 4.0,
        min_acceleration: -dn,
        max_acceleration: up,
    };
    for d in [0.3f64, -0.3] {
        let t = 4.0;
        // forward: up first at k·a+, down at k·a−; backward: down first at k·a−, up at k·a+
        let (a1, a2) = if d > 0.0 { (up, dn) } else { (dn, up) };
        let k = 2.0 * d.abs() * (1.0 / up + 1.0 / dn) / (t * t);
        assert!(k < 1.0);
        let p = fixed_time_profile_limits(0.0, 0.0, d, 0.0, &l, t, Shape::Spread).unwrap();
        let s = p.segments();
        assert_eq!(s.len(), 2, "{s:?}");
        let rise = t * a2 / (a1 + a2);
        assert!(
            (s[1].start_time - rise).abs() < 1e-12,
            "{d}: {s:?} rise {rise}"
        );
        assert!(
            (s[0].acceleration - d.signum() * k * a1).abs() < 1e-12,
            "{d}: {s:?}"
        );
        assert!(
            (s[1].acceleration + d.signum() * k * a2).abs() < 1e-12,
            "{d}: {s:?}"
        );
        assert!((s[1].velocity - 2.0 * d / t).abs() < 1e-12);
    }
}

/// The paper's relaxation with a+ ≠ a−, against independent closed forms. Too much time and a
/// short distance: stop at a−, wait, start at a+ to w = √(a+(2d − v0²/a−)). Less spare time:
/// slow down at a− to vc > 0 and straight back up at a+ to w, (v0 − vc)/a− + (w − vc)/a+ = T
/// and (v0² − vc²)/2a− + (w² − vc²)/2a+ = d, solved here by bisection on vc. Catches a
/// relaxation that stops or restarts at the other limit (the plan would then come from the
/// last resort, with another shape, or another final velocity).
#[test]
fn relaxation_closed_forms() {
    let (up, dn) = (2.0f64, 0.5f64);
    let l = JointLimits {
        min_velocity: -3.0,
        max_velocity: 3.0,
        min_acceleration: -dn,
        max_acceleration: up,
    };
    // (a) v0 = 0.4: stopping takes 0.8 s over 0.16 rad; d = 0.5, T = 5 s
    let (v0, d, vf, t) = (0.4f64, 0.5f64, 2.0f64, 5.0f64);
    let w = (up * (2.0 * d - v0 * v0 / dn)).sqrt();
    let r = fixed_time_profile_relaxed_limits(0.0, v0, d, vf, &l, t, Shape::Spread).unwrap();
    assert!(
        r.relaxed && (r.final_velocity - w).abs() < 1e-12,
        "{} vs {w}",
        r.final_velocity
    );
    let s = r.profile.segments();
    assert_eq!(s.len(), 3, "{s:?}");
    assert_eq!(
        (s[0].acceleration, s[1].acceleration, s[2].acceleration),
        (-dn, 0.0, up)
    );
    assert!(
        (s[1].start_time - v0 / dn).abs() < 1e-12 && (s[2].start_time - (t - w / up)).abs() < 1e-12,
        "{s:?}"
    );
    // (b) v0 = 1.5, d = 3, T = 2.5 s: no time to stop (3 s), slows to vc and back up
    let (v0, d, vf, t) = (1.5f64, 3.0f64, 2.9f64, 2.5f64);
    let w_of = |vc: f64| vc + up * (t - (v0 - vc) / dn);
    let dist =
        |vc: f64| (v0 * v0 - vc * vc) / (2.0 * dn) + (w_of(vc).powi(2) - vc * vc) / (2.0 * up);
    let (mut lo, mut hi) = (0.0f64, v0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if dist(mid) < d {
            lo = mid
        } else {
            hi = mid
        }
    }
    let (vc, w) = (lo, w_of(lo));
    assert!(vc > 0.0 && vc < v0 && w < vf, "vc {vc} w {w}");
    let r = fixed_time_profile_relaxed_limits(0.0, v0, d, vf, &l, t, Shape::Trapezoid).unwrap();
    assert!(
        r.relaxed && (r.final_velocity - w).abs() < 1e-9,
        "{} vs {w}",
        r.final_velocity
    );
    let s = r.profile.segments();
    assert_eq!(s.len(), 2, "{s:?}");
    assert_eq!((s[0].acceleration, s[1].acceleration), (-dn, up));
    assert!((s[1].velocity - vc).abs() < 1e-9, "{s:?} vc {vc}");
}

/// The spread shape from a start velocity pointing away from the target first brakes it to
/// rest at the full acceleration of that sign (a+ for a backward start of a forward move), then
/// moves forward only. Catches a brake at the other limit (the spread shape would miss and the
/// trapezoid, which does not stop first, would be returned).
#[test]
fn spread_brakes_a_backward_start_at_its_limit() {
    let (up, dn) = (0.8f64, 5.0f64);
    let l = JointLimits {
        min_velocity: -2.0,
        max_velocity: 2.0,
        min_acceleration: -dn,
        max_acceleration: up,
    };
    for (v0, d) in [(-0.5f64, 1.0f64), (0.5, -1.0)] {
        let p = fixed_time_profile_limits(0.0, v0, d, 0.0, &l, 6.0, Shape::Spread).unwrap();
        let s = p.segments();
        // forward move: brake at +a+; backward move (mirror): brake at −a−
        let (acc, stop) = if d > 0.0 {
            (up, 0.5 / up)
        } else {
            (-dn, 0.5 / dn)
        };
        assert_eq!(s[0].acceleration, acc, "{s:?}");
        assert!(
            (s[1].start_time - stop).abs() < 1e-12 && s[1].velocity.abs() < 1e-12,
            "{s:?}"
        );
        let (pos, vel) = integrate(&p, 6.0, 0.0, v0, -2.0, 2.0, -dn, up).unwrap();
        assert!((pos - d).abs() < 1e-12 && vel.abs() < 1e-12);
    }
}
