//! The rules of step two, as properties over random problems (Ruckig's distribution, plus
//! problems drawn onto the edges of the paper's parallelogram), for both shapes and both
//! policies, each checked against oracles written independently of the planner:
//!
//! * a plan leaves the interval between its start and its target only by what its end
//!   velocities force (issue 6, item 1), and position limits refuse a call only when no plan of
//!   that duration fits inside them;
//! * at a fixed duration the profile depends continuously on the distance and the end
//!   velocities (item 2);
//! * with `forbid_overspeed` a joint stays within the band of its end velocities where its
//!   distance allows, is flagged only where it cannot, goes no faster than its distance needs,
//!   and no call that plans without the option fails with it (item 4);
//! * the run-time joint-count entry gives the const-generic entry's plan bit for bit (item 8).
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use armctl_support::plan_check;
use armctl_support::ruckig_distribution;

use armctl::plan::{
    fixed_time_profile, fixed_time_profile_relaxed, min_time_profile, plan, plan_any_dof,
    AnyDofProblem, PlanError, PlanOptions, Problem, Profile, Shape, Synchronization,
};
use plan_check::{check_trajectory, least_forward, most_forward};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use ruckig_distribution::ruckig_problem;

fn options() -> [PlanOptions; 4] {
    let base = PlanOptions {
        reject_illogical: false,
        ..Default::default()
    };
    let mut out = [base; 4];
    let mut k = 0;
    for synchronization in [Synchronization::Paper, Synchronization::Exact] {
        for shape in [Shape::Spread, Shape::Trapezoid] {
            out[k] = PlanOptions {
                synchronization,
                shape,
                ..base
            };
            k += 1;
        }
    }
    out
}

/// The start after the brake a start speed above the limit forces: (position rad, velocity
/// rad/s, its duration s).
fn braked(p0: f64, v0: f64, vm: f64, a: f64) -> (f64, f64, f64) {
    if v0.abs() <= vm {
        return (p0, v0, 0.0);
    }
    let dt = (v0.abs() - vm) / a;
    (
        p0 + v0 * dt - 0.5 * v0.signum() * a * dt * dt,
        v0.signum() * vm,
        dt,
    )
}

/// The direction of travel (±1): of the displacement; for none, against the start velocity,
/// else against the final one.
fn travel(d: f64, v0: f64, w: f64) -> f64 {
    if d != 0.0 {
        d.signum()
    } else if v0 != 0.0 {
        -v0.signum()
    } else if w != 0.0 {
        -w.signum()
    } else {
        1.0
    }
}

/// The interval (rad) a plan of one joint from (p0, v0) to (pf, w) lasting `t` (s) cannot
/// avoid, and so the one it may use: [start, target], widened by the stop from a start velocity
/// that points away from the target, and, where no plan that only moves forward (after that
/// stop) exists in `t`, by the stop from v0 and the run-up to w (the overshoot the end
/// velocities force). With `margin`, a forward plan counts only if it exists with that much
/// room in distance (relative); with `margin` < 0, also if it is that close to existing.
fn forced_interval(
    p0: f64,
    v0: f64,
    pf: f64,
    w: f64,
    vm: f64,
    a: f64,
    t: f64,
    margin: f64,
) -> (f64, f64) {
    let q_stop = p0 + v0 * v0.abs() / (2.0 * a);
    let q_start = pf - w * w.abs() / (2.0 * a);
    let (pb, vb, tb) = braked(p0, v0, vm, a);
    let dir = travel(pf - pb, vb, w);
    let (mut dn, mut u0, mut tf) = (dir * (pf - pb), dir * vb, t - tb);
    let (mut lo, mut hi) = (p0.min(pf), p0.max(pf));
    if u0 < 0.0 {
        dn += 0.5 * u0 * u0 / a;
        tf -= -u0 / a;
        u0 = 0.0;
        lo = lo.min(q_stop);
        hi = hi.max(q_stop);
    }
    let uw = dir * w;
    let room = margin * (dn.abs() + (u0 + uw.abs()) * tf.abs() + vm * tf.abs());
    let forward = uw >= 0.0
        && tf >= 0.0
        && least_forward(u0, uw, a, tf) <= dn - room
        && most_forward(u0, uw, vm, a, tf).is_some_and(|m| m >= dn + room);
    if !forward {
        lo = lo.min(q_stop).min(q_start);
        hi = hi.max(q_stop).max(q_start);
    }
    (lo, hi)
}

fn excursion_and_limits<const N: usize>(pr: &Problem<N>) -> Result<(), TestCaseError> {
    for o in options() {
        let Ok(tr) = plan(pr, &o) else { continue };
        check_trajectory(&tr, pr).map_err(|e| TestCaseError::fail(format!("{o:?}: {e} {pr:?}")))?;
        let t = tr.duration();
        let w = tr.final_velocity();
        let mut limited = *pr;
        for i in 0..N {
            let (p0, v0, pf, vm, a) = (
                pr.position[i],
                pr.velocity[i],
                pr.target_position[i],
                pr.max_velocity[i],
                pr.max_acceleration[i],
            );
            // allowed: where a forward plan only barely exists, the wider interval
            let (lo, hi) = forced_interval(p0, v0, pf, w[i], vm, a, t, 1e-7);
            let scale = p0.abs().max(pf.abs()).max(lo.abs()).max(hi.abs()) + vm * 1e-3;
            let tol = 1e-9 * scale;
            let (plo, phi) = tr.position_extrema()[i];
            prop_assert!(
                plo >= lo - tol && phi <= hi + tol,
                "{:?}: joint {} runs over [{}, {}], beyond [{}, {}] that its end velocities force; {:?}",
                o, i, plo, phi, lo, hi, pr
            );
            // forced: where a forward plan barely fails, the narrower interval
            let (flo, fhi) = forced_interval(p0, v0, pf, w[i], vm, a, t, -1e-7);
            limited.min_position[i] = flo - tol;
            limited.max_position[i] = fhi + tol;
        }
        // limits that hold exactly what is forced refuse nothing that planned without them
        match plan(&limited, &o) {
            Ok(tl) => prop_assert_eq!(tl.duration(), t),
            Err(e) => prop_assert!(
                false,
                "{:?}: refused within the forced interval: {:?} {:?}",
                o,
                e,
                limited
            ),
        }
    }
    Ok(())
}

/// The example: joint 0 from (0, 1 rad/s) to (2, 1 rad/s), vmax = amax = 1, a second
/// joint forcing 20 s. The trapezoid coasts forward; the spread shape must not reverse either,
/// and the position limits (0, 2) must not refuse the call.
#[test]
fn exact_spread_does_not_reverse_a_forward_joint() {
    // second joint: rest to rest over 100 rad at 10 rad/s, 10 rad/s²: 1 + 9 + 1 = 11 s. Make it
    // 20 s: 190 rad.
    let mut p = Problem::<2>::rest_to_rest([0.0; 2], [2.0, 190.0], [1.0, 10.0], [1.0, 10.0]);
    p.velocity[0] = 1.0;
    p.target_velocity[0] = 1.0;
    for shape in [Shape::Spread, Shape::Trapezoid] {
        for synchronization in [Synchronization::Exact, Synchronization::Paper] {
            let o = PlanOptions {
                synchronization,
                shape,
                ..Default::default()
            };
            let tr = plan(&p, &o).unwrap();
            assert!((tr.duration() - 20.0).abs() < 1e-12, "{}", tr.duration());
            let (lo, hi) = tr.position_extrema()[0];
            assert!(lo >= -1e-12 && hi <= 2.0 + 1e-12, "{o:?}: [{lo}, {hi}]");
            assert!(
                tr.profile(0)
                    .segments()
                    .iter()
                    .all(|s| s.velocity >= -1e-12),
                "{o:?}"
            );
            let mut bounded = p;
            bounded.min_position[0] = 0.0;
            bounded.max_position[0] = 2.0;
            assert!(plan(&bounded, &o).is_ok(), "{o:?}");
        }
    }
}

/// The example of a jump: v0 = 0, vf = 1, a = 1, T = 2 on both sides of D = 1.5, the
/// corner X of the parallelogram.
#[test]
fn spread_meets_the_parallelogram_edge() {
    let at = |d: f64| fixed_time_profile(0.0, 0.0, d, 1.0, 5.0, 1.0, 2.0, Shape::Spread).unwrap();
    let (below, above) = (at(1.5 - 1e-9), at(1.5 + 1e-9));
    for k in 0..=200 {
        let t = 2.0 * k as f64 / 200.0;
        let dv = (below.at(t).velocity - above.at(t).velocity).abs();
        assert!(dv < 1e-8, "t {t}: {dv}");
    }
}

/// Samples of the velocity of a profile at 65 instants over [0, t] (rad/s).
fn velocities(p: &Profile, t: f64) -> [f64; 65] {
    core::array::from_fn(|k| p.at(t * k as f64 / 64.0).velocity)
}

/// One joint at a fixed duration, and the same with D, v0, vf perturbed by 1e-9 (relative):
/// the sampled velocities move by at most 1e-6·vmax, for both shapes, exact and relaxed.
fn continuous_at(d: f64, v0: f64, vf: f64, vm: f64, a: f64, t: f64) -> Result<(), TestCaseError> {
    let e = 1e-9;
    let perturbed = [
        (d * (1.0 + e), v0, vf),
        (d * (1.0 - e), v0, vf),
        (d, v0 * (1.0 + e), vf),
        (d, v0, vf * (1.0 - e)),
        (d * (1.0 - e), v0 * (1.0 + e), vf * (1.0 + e)),
    ];
    for shape in [Shape::Spread, Shape::Trapezoid] {
        let exact =
            |d: f64, v0: f64, vf: f64| fixed_time_profile(0.0, v0, d, vf, vm, a, t, shape).ok();
        let relaxed = |d: f64, v0: f64, vf: f64| {
            fixed_time_profile_relaxed(0.0, v0, d, vf, vm, a, t, shape)
                .ok()
                .map(|o| o.profile)
        };
        for (name, f) in [
            ("exact", &exact as &dyn Fn(f64, f64, f64) -> Option<Profile>),
            ("relaxed", &relaxed),
        ] {
            let Some(base) = f(d, v0, vf) else { continue };
            let vb = velocities(&base, t);
            for &(d2, v02, vf2) in &perturbed {
                let Some(p) = f(d2, v02, vf2) else { continue };
                let vp = velocities(&p, t);
                for k in 0..65 {
                    prop_assert!(
                        (vb[k] - vp[k]).abs() <= 1e-6 * vm,
                        "{} {:?}: d {} v0 {} vf {} vm {} a {} t {}: at {}/64 {} vs {} ({}, {}, {})",
                        name,
                        shape,
                        d,
                        v0,
                        vf,
                        vm,
                        a,
                        t,
                        k,
                        vb[k],
                        vp[k],
                        d2,
                        v02,
                        vf2
                    );
                }
            }
        }
    }
    Ok(())
}

/// A random joint and duration: Ruckig's distribution for the velocities and limits, the
/// duration between the minimum and four times it (or ten seconds when that is zero), and the
/// distance either Ruckig's or put on an edge or a corner of the parallelogram for that duration.
fn joint_at_a_duration(seed: u64) -> (f64, f64, f64, f64, f64, f64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let p: Problem<1> = ruckig_problem(&mut rng);
    let (v0, vf, vm, a) = (
        p.velocity[0],
        p.target_velocity[0],
        p.max_velocity[0],
        p.max_acceleration[0],
    );
    let mut d = p.target_position[0] - p.position[0];
    let t_min = min_time_profile(0.0, v0, d, vf, vm, a).map_or(1.0, |p| p.duration());
    let mut t = if t_min > 0.0 {
        t_min * rng.random_range(1.0..4.0)
    } else {
        10.0
    };
    match rng.random_range(0..4) {
        0 => {}
        k => {
            // an edge of the parallelogram: the full-slope change then (or after) a hold
            let b = (vf - v0).abs() / a;
            t = t.max(b * rng.random_range(1.0..3.0));
            let half = 0.5 * (vf - v0).abs() * (t - b);
            let mid = 0.5 * (v0 + vf) * t;
            d = match k {
                1 => mid + half,
                2 => mid - half,
                _ => mid,
            };
        }
    }
    (d, v0, vf, vm, a, t)
}

/// The band of a joint in its direction of travel: (direction ±1, top rad/s), and the fastest
/// it travels in that direction after the brake of a start above its limit (rad/s), read from
/// its segments and final velocity.
fn band_and_fastest(p: &Profile, pr: (f64, f64, f64, f64, f64, f64)) -> (f64, f64, f64) {
    let (p0, v0, pf, vf, vm, a) = pr;
    let (pb, vb, tb) = braked(p0, v0, vm, a);
    let dir = travel(pf - p0, v0, vf);
    let top = (dir * vb).max(dir * vf).clamp(0.0, vm);
    let mut fastest = dir * p.final_velocity();
    for s in p.segments() {
        if tb > 0.0 && s.start_time == 0.0 {
            continue; // the brake from above the limit only slows
        }
        fastest = fastest.max(dir * s.velocity);
    }
    let _ = pb;
    (dir, top, fastest)
}

fn overspeed_rule<const N: usize>(pr: &Problem<N>) -> Result<(), TestCaseError> {
    for base in options() {
        let Ok(free) = plan(pr, &base) else { continue };
        let o = PlanOptions {
            forbid_overspeed: true,
            ..base
        };
        let tr = match plan(pr, &o) {
            Ok(tr) => tr,
            Err(e) => {
                return Err(TestCaseError::fail(format!(
                    "{o:?}: the option refused {e:?} {pr:?}"
                )))
            }
        };
        prop_assert_eq!(
            tr.duration(),
            free.duration(),
            "the option changed the duration {:?}",
            pr
        );
        prop_assert!(
            free.overspeed_joints().iter().all(|&f| !f),
            "flags with the option off"
        );
        check_trajectory(&tr, pr).map_err(|e| TestCaseError::fail(format!("{o:?}: {e} {pr:?}")))?;
        let t = tr.duration();
        for i in 0..N {
            let j = (
                pr.position[i],
                pr.velocity[i],
                pr.target_position[i],
                pr.target_velocity[i],
                pr.max_velocity[i],
                pr.max_acceleration[i],
            );
            let (p0, v0, pf, _, vm, a) = j;
            let (dir, top, fastest) = band_and_fastest(tr.profile(i), j);
            let tol = 1e-9 * vm;
            if !tr.overspeed_joints()[i] {
                prop_assert!(
                    fastest <= top + tol,
                    "{:?}: joint {} at {} above its band {} unflagged {:?}",
                    o,
                    i,
                    fastest,
                    top,
                    pr
                );
                continue;
            }
            prop_assert!(
                fastest > top,
                "{:?}: joint {} flagged at {} within its band {}",
                o,
                i,
                fastest,
                top
            );
            // flagged: no forward plan within the band covers the distance in the time, and the
            // joint goes no faster than the least speed that does (the lowest plateau)
            let (pb, vb, tb) = braked(p0, v0, vm, a);
            let w = tr.final_velocity()[i];
            let (mut dn, mut u0, mut tf) = (dir * (pf - pb), dir * vb, t - tb);
            if u0 < 0.0 {
                dn += 0.5 * u0 * u0 / a;
                tf -= -u0 / a;
                u0 = 0.0;
            }
            let uw = dir * w;
            let reach = |cap: f64| most_forward(u0, uw, cap, a, tf).unwrap_or(f64::NEG_INFINITY);
            let room = 1e-9 * (dn.abs() + vm * tf);
            prop_assert!(
                reach(top) < dn + room,
                "{:?}: joint {} flagged but the band reaches {} of {} {:?}",
                o,
                i,
                reach(top),
                dn,
                pr
            );
            let (mut lo, mut hi) = (top, vm);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if reach(mid) >= dn {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            prop_assert!(
                fastest <= hi + 1e-7 * vm,
                "{:?}: joint {} at {}, faster than the {} its distance needs {:?}",
                o,
                i,
                fastest,
                hi,
                pr
            );
        }
    }
    Ok(())
}

/// A replan in mid-flight (the supervisor's case): moving at 1 rad/s, to arrive at 0.5 rad/s
/// with 2 s to go, amax 2 rad/s². The band [0.5, 1] rad/s covers from 1.0625 rad (slow to 0.5
/// at once and hold) to 1.9375 rad (hold 1, slow at the end): asked for 1.2 rad the joint stays
/// within it and is not flagged. Asked for 2.5 rad it cannot: it is flagged and goes no faster
/// than the lowest plateau that covers the distance, where the spread shape without the option
/// bumps to 1.64 rad/s. The other joint, rest to rest, cannot keep its band [0, 0] at all.
#[test]
fn forbid_overspeed_keeps_the_band_where_the_distance_allows() {
    let mut p = Problem::<2>::rest_to_rest([0.0; 2], [1.2, 2.0], [3.0, 2.0], [2.0, 2.0]);
    p.velocity[0] = 1.0;
    p.target_velocity[0] = 0.5;
    let peak = |p: &Profile| {
        p.segments()
            .iter()
            .map(|s| s.velocity)
            .fold(p.final_velocity(), f64::max)
    };
    for shape in [Shape::Spread, Shape::Trapezoid] {
        let o = PlanOptions {
            forbid_overspeed: true,
            shape,
            ..Default::default()
        };
        let tr = plan(&p, &o).unwrap();
        assert!((tr.duration() - 2.0).abs() < 1e-12, "{}", tr.duration());
        assert_eq!(tr.overspeed_joints(), [false, true], "{shape:?}");
        assert!(
            peak(tr.profile(0)) <= 1.0 + 1e-12,
            "{shape:?}: {}",
            peak(tr.profile(0))
        );
        let mut far = p;
        far.target_position[0] = 2.5;
        let tr = plan(&far, &o).unwrap();
        assert_eq!(tr.overspeed_joints(), [true, true], "{shape:?}");
        // the lowest plateau u: (u² − 1)/4 + (u² − 0.25)/4 + u·(2 − (u − 1)/2 − (u − 0.5)/2) = 2.5
        let f = |u: f64| {
            (u * u - 1.0) / 4.0
                + (u * u - 0.25) / 4.0
                + u * (2.0 - (u - 1.0) / 2.0 - (u - 0.5) / 2.0)
                - 2.5
        };
        let (mut lo, mut hi) = (1.0, 3.0);
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if f(m) > 0.0 {
                hi = m
            } else {
                lo = m
            }
        }
        assert!(
            (peak(tr.profile(0)) - lo).abs() < 1e-9,
            "{shape:?}: {} vs {lo}",
            peak(tr.profile(0))
        );
        let free = plan(
            &far,
            &PlanOptions {
                shape,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            free.overspeed_joints(),
            [false, false],
            "no flags with the option off"
        );
        if shape == Shape::Spread {
            assert!(
                peak(free.profile(0)) > lo + 0.2,
                "{}",
                peak(free.profile(0))
            );
        }
    }
}

macro_rules! dyn_equals_const {
    ($rng:expr, $($n:literal),*) => {$({
        let pr: Problem<$n> = ruckig_problem($rng);
        let mut d = AnyDofProblem::new($n);
        d.position[..$n].copy_from_slice(&pr.position);
        d.velocity[..$n].copy_from_slice(&pr.velocity);
        d.target_position[..$n].copy_from_slice(&pr.target_position);
        d.target_velocity[..$n].copy_from_slice(&pr.target_velocity);
        d.max_velocity[..$n].copy_from_slice(&pr.max_velocity);
        d.max_acceleration[..$n].copy_from_slice(&pr.max_acceleration);
        for o in options() {
            for o in [o, PlanOptions { forbid_overspeed: true, reject_illogical: true, ..o }] {
                match (plan(&pr, &o), plan_any_dof(&d, &o)) {
                    (Ok(a), Ok(b)) => {
                        prop_assert_eq!(a.duration().to_bits(), b.duration().to_bits());
                        prop_assert_eq!(a.extended(), b.extended());
                        prop_assert_eq!(&a.min_durations()[..], b.min_durations());
                        prop_assert_eq!(&a.blocked_intervals()[..], b.blocked_intervals());
                        prop_assert_eq!(&a.relaxed()[..], b.relaxed());
                        prop_assert_eq!(&a.daring_joints()[..], b.daring_joints());
                        prop_assert_eq!(&a.overspeed_joints()[..], b.overspeed_joints());
                        for j in 0..$n {
                            prop_assert_eq!(a.profile(j), b.profile(j).unwrap());
                        }
                    }
                    (Err(a), Err(b)) => prop_assert_eq!(a, b),
                    (a, b) => prop_assert!(false, "{:?} vs {:?}", a.map(|t| t.duration()), b.map(|t| t.duration())),
                }
            }
        }
    })*};
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn a_plan_leaves_start_and_target_only_by_what_its_end_velocities_force(seed in any::<u64>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        excursion_and_limits(&ruckig_problem::<1>(&mut rng))?;
        excursion_and_limits(&ruckig_problem::<3>(&mut rng))?;
        // stay put while moving, and a start speed above the limit
        let mut p = ruckig_problem::<3>(&mut rng);
        p.target_position[0] = p.position[0];
        p.target_velocity[0] = 0.0;
        p.velocity[1] *= 8.0;
        excursion_and_limits(&p)?;
    }

    #[test]
    fn at_a_fixed_duration_the_profile_is_continuous(seed in any::<u64>()) {
        let (d, v0, vf, vm, a, t) = joint_at_a_duration(seed);
        continuous_at(d, v0, vf, vm, a, t)?;
    }

    #[test]
    fn forbid_overspeed_keeps_the_band_or_says_so(seed in any::<u64>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        overspeed_rule(&ruckig_problem::<3>(&mut rng))?;
    }

    #[test]
    fn the_dynamic_entry_gives_the_const_generic_plan(seed in any::<u64>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        dyn_equals_const!(&mut rng, 1, 6, 12);
    }
}

/// Options out of range are refused, naming the option and no joint.
#[test]
fn daring_fraction_is_validated() {
    let p = Problem::<1>::rest_to_rest([0.0], [1.0], [1.0], [1.0]);
    for bad in [f64::NAN, -0.5, 0.0, f64::INFINITY] {
        let o = PlanOptions {
            daring_fraction: bad,
            ..Default::default()
        };
        let e = plan(&p, &o).unwrap_err();
        assert!(
            matches!(
                e,
                PlanError::InvalidOption {
                    name: "daring_fraction",
                    ..
                }
            ),
            "{bad}: {e:?}"
        );
        assert_eq!(e.joint(), None);
        let d = AnyDofProblem {
            max_velocity: [1.0; 12],
            max_acceleration: [1.0; 12],
            ..AnyDofProblem::new(1)
        };
        assert!(matches!(
            plan_any_dof(&d, &o),
            Err(PlanError::InvalidOption { .. })
        ));
    }
    let o = PlanOptions {
        daring_fraction: 2.0,
        ..Default::default()
    };
    assert!(plan(&p, &o).is_ok());
}

/// Sampling at the far ends of time: never NaN for a number, and a NaN time refused by `try_at`.
#[test]
fn sampling_at_infinity_and_nan() {
    let mut p = Problem::<2>::rest_to_rest([0.0; 2], [1.0, 2.0], [1.0; 2], [1.0; 2]);
    p.target_velocity[1] = 0.5;
    let tr = plan(&p, &PlanOptions::default()).unwrap();
    let s = tr.at(f64::INFINITY);
    assert_eq!(
        (s[0].position, s[0].velocity, s[0].acceleration),
        (1.0, 0.0, 0.0)
    );
    assert_eq!((s[1].position, s[1].velocity), (f64::INFINITY, 0.5));
    let s = tr.at(f64::NEG_INFINITY);
    assert_eq!((s[1].position, s[1].velocity), (0.0, 0.0));
    let s = tr.at(f64::NAN);
    assert!(
        s.iter().all(|j| j.position == 0.0 && j.velocity == 0.0),
        "{s:?}"
    );
    assert!(matches!(
        tr.try_at(f64::NAN),
        Err(PlanError::NotFinite {
            quantity: "time",
            ..
        })
    ));
    assert_eq!(tr.try_at(0.3).unwrap(), tr.at(0.3));
    assert!(tr.profile(0).try_at(f64::NAN).is_err());
}
