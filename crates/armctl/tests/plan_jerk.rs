//! The third-order planner against Ruckig (rsruckig, a Rust port) and independent checks of
//! every plan it returns.

use armctl::plan::{
    plan_jerk, plan_jerk_any_dof, AnyDofJerkProblem, JerkOptions, JerkProblem, JerkTrajectory,
    PlanError, Synchronization,
};
use armctl_support::jerk_check;
use armctl_support::joint_case;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal, Uniform};

/// Ruckig's own third-order test distribution (its `random_3` tests): positions N(0, 4²),
/// velocities and accelerations N(0, 1) (zero with probability 0.1 and 0.3 at the start, 0.3
/// and 0.5 at the target), limits U(0.1, 12) plus the target's magnitude; per direction
/// optionally. Problems whose target Ruckig's validation refuses are drawn again.
fn ruckig3<const N: usize>(rng: &mut StdRng, per_direction: bool) -> JerkProblem<N> {
    let pos = Normal::new(0.0, 4.0).unwrap();
    let vel = Normal::new(0.0, 1.0).unwrap();
    let lim = Uniform::new(0.1, 12.0).unwrap();
    loop {
        let mut p =
            JerkProblem::<N>::rest_to_rest([0.0; N], [0.0; N], [1.0; N], [1.0; N], [1.0; N]);
        let (mut vmin, mut amin) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            p.position[i] = pos.sample(rng);
            p.target_position[i] = pos.sample(rng);
            p.velocity[i] = if rng.random_bool(0.9) {
                vel.sample(rng)
            } else {
                0.0
            };
            p.acceleration[i] = if rng.random_bool(0.7) {
                vel.sample(rng)
            } else {
                0.0
            };
            p.target_velocity[i] = if rng.random_bool(0.7) {
                vel.sample(rng)
            } else {
                0.0
            };
            p.target_acceleration[i] = if rng.random_bool(0.5) {
                vel.sample(rng)
            } else {
                0.0
            };
            p.max_velocity[i] = lim.sample(rng) + p.target_velocity[i].abs();
            p.max_acceleration[i] = lim.sample(rng) + p.target_acceleration[i].abs();
            p.max_jerk[i] = lim.sample(rng);
            vmin[i] = -(lim.sample(rng) + p.target_velocity[i].abs());
            amin[i] = -(lim.sample(rng) + p.target_acceleration[i].abs());
        }
        if per_direction {
            p.min_velocity = Some(vmin);
            p.min_acceleration = Some(amin);
        }
        let ok = (0..N).all(|i| {
            let (vf, af, j) = (
                p.target_velocity[i],
                p.target_acceleration[i],
                p.max_jerk[i],
            );
            let vmax = p.max_velocity[i];
            let vmin = p.min_velocity.map_or(-vmax, |m| m[i]);
            let before = vf - af * af.abs() / (2.0 * j);
            before <= vmax && before >= vmin
        });
        if ok {
            return p;
        }
    }
}

fn exact() -> JerkOptions {
    JerkOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        phase: false,
    }
}

/// rsruckig's duration for the same problem, `None` where it fails.
fn theirs<const N: usize>(p: &JerkProblem<N>) -> Option<f64> {
    use rsruckig::prelude::{
        DataArrayOrVec, IgnoreErrorHandler, InputParameter, Ruckig, Trajectory as RTrajectory,
    };
    let mut otg = Ruckig::<N, IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = RTrajectory::<N>::new(None);
    let mut inp = InputParameter::<N>::new(None);
    for i in 0..N {
        inp.current_position[i] = p.position[i];
        inp.current_velocity[i] = p.velocity[i];
        inp.current_acceleration[i] = p.acceleration[i];
        inp.target_position[i] = p.target_position[i];
        inp.target_velocity[i] = p.target_velocity[i];
        inp.target_acceleration[i] = p.target_acceleration[i];
        inp.max_velocity[i] = p.max_velocity[i];
        inp.max_acceleration[i] = p.max_acceleration[i];
        inp.max_jerk[i] = p.max_jerk[i];
    }
    if let (Some(vmin), Some(amin)) = (p.min_velocity, p.min_acceleration) {
        let (mut v, mut a) = (
            DataArrayOrVec::<f64, N>::new(None, 0.0),
            DataArrayOrVec::<f64, N>::new(None, 0.0),
        );
        for i in 0..N {
            v[i] = vmin[i];
            a[i] = amin[i];
        }
        inp.min_velocity = Some(v);
        inp.min_acceleration = Some(a);
    }
    otg.calculate(&inp, &mut traj)
        .ok()
        .map(|_| traj.get_duration())
}

/// Checks a plan without the planner's code (`armctl_support::jerk_check`, shared with the fuzz
/// target): joint by joint, and all profiles last the common duration.
fn check<const N: usize>(p: &JerkProblem<N>, tr: &JerkTrajectory<N>) -> Result<(), String> {
    for i in 0..N {
        let c = joint_case!(p, i);
        jerk_check::check_joint(i, &c, tr.profile(i), tr.relaxed()[i], tr.duration())?;
    }
    Ok(())
}

fn compare<const N: usize>(
    count: usize,
    seed: u64,
    per_direction: bool,
) -> (usize, usize, usize, usize, f64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut agree, mut theirs_failed, mut ours_failed, mut differ, mut worst) =
        (0, 0, 0, 0, 0.0f64);
    for _ in 0..count {
        let p = ruckig3::<N>(&mut rng, per_direction);
        let ours = plan_jerk(&p, &exact());
        let t = theirs(&p);
        match (&ours, t) {
            (Ok(tr), Some(d)) => {
                check(&p, tr).unwrap_or_else(|e| panic!("{e}: {p:?}"));
                let rel = (tr.duration() - d).abs() / d.max(1e-300);
                worst = worst.max(rel);
                if rel <= 1e-9 {
                    agree += 1;
                } else {
                    differ += 1;
                    if differ <= 3 {
                        eprintln!(
                            "differ: ours {} theirs {d}: {p:?} min {:?} blocked {:?}",
                            tr.duration(),
                            tr.min_durations(),
                            tr.blocked_intervals()
                        );
                    }
                }
            }
            (Ok(tr), None) => {
                check(&p, tr).unwrap_or_else(|e| panic!("{e}: {p:?}"));
                theirs_failed += 1
            }
            (Err(e), Some(d)) => {
                ours_failed += 1;
                if ours_failed <= 3 {
                    eprintln!("ours failed {e:?}, theirs {d}: {p:?}");
                }
            }
            (Err(_), None) => theirs_failed += 1,
        }
    }
    (agree, theirs_failed, ours_failed, differ, worst)
}

#[test]
fn exact_durations_agree_with_rsruckig_one_joint() {
    let r = compare::<1>(20_000, 31, false);
    eprintln!("1 joint: {r:?}");
    let r2 = compare::<1>(20_000, 32, true);
    eprintln!("1 joint per direction: {r2:?}");
}

#[test]
fn exact_durations_agree_with_rsruckig_many_joints() {
    for r in [
        compare::<3>(5_000, 33, false),
        compare::<6>(3_000, 36, false),
        compare::<7>(2_000, 37, true),
        compare::<6>(3_000, 38, true),
    ] {
        eprintln!("{r:?}");
    }
}

// ------------------------------------------------------------------------------------------
// closed forms

/// Rest to rest with neither the velocity nor the acceleration limit reached: four phases of
/// equal length τ (jerk +j, −j, −j, +j), distance 2jτ³, so T = 4·(d/2j)^(1/3). With the
/// acceleration limit reached (d large, vmax high): the velocity change to the peak takes
/// a/j + v/a, and T = 2(a/j + v/a)... checked through the peak velocity vp solving
/// d = vp·(vp/a + a/j). Catches a wrong shape formula or a step one that misses the optimum.
#[test]
fn rest_to_rest_closed_forms() {
    for (d, j) in [(0.3, 2.0), (0.01, 50.0), (1.5, 7.0)] {
        let p = JerkProblem::<1>::rest_to_rest([0.0], [d], [100.0], [100.0], [j]);
        let tr = plan_jerk(&p, &exact()).unwrap();
        let t = 4.0 * (d / (2.0 * j)).cbrt();
        assert!(
            (tr.duration() - t).abs() < 1e-12 * t,
            "{d} {j}: {} vs {t}",
            tr.duration()
        );
        check(&p, &tr).unwrap();
        // the jerk is right-continuous: +j from 0 on (not the held start's 0), 0 before it
        let pr = tr.profile(0);
        let (at0, before, inside) = (pr.at(0.0).jerk, pr.at(-1e-9).jerk, pr.at(t / 8.0).jerk);
        assert!(
            (at0 - j).abs() < 1e-12 * j && before == 0.0 && at0 == inside,
            "{at0} {before} {inside}"
        );
    }
    // acceleration limit a reached, velocity limit not: the move is a velocity change 0 → vp
    // (duration a/j + vp/a, distance vp·(a/j + vp/a)/2) and back: d = vp·(a/j + vp/a)
    let (a, j, d): (f64, f64, f64) = (1.0, 10.0, 4.0);
    let vp = (-(a / j) + ((a / j).powi(2) + 4.0 * d / a).sqrt()) / (2.0 / a);
    let t = 2.0 * (a / j + vp / a);
    let p = JerkProblem::<1>::rest_to_rest([0.0], [d], [100.0], [a], [j]);
    let tr = plan_jerk(&p, &exact()).unwrap();
    assert!(
        (tr.duration() - t).abs() < 1e-12 * t,
        "{} vs {t}",
        tr.duration()
    );
    // all three limits reached: ramps as above to vmax, then a cruise
    let vm = 1.5;
    let d = 10.0;
    let ramp = a / j + vm / a;
    let t = 2.0 * ramp + (d - vm * ramp) / vm;
    let p = JerkProblem::<1>::rest_to_rest([0.0], [d], [vm], [a], [j]);
    let tr = plan_jerk(&p, &exact()).unwrap();
    assert!(
        (tr.duration() - t).abs() < 1e-12 * t,
        "{} vs {t}",
        tr.duration()
    );
    check(&p, &tr).unwrap();
}

/// Ruckig's distribution, many joints: every plan checked and every duration equal.
/// (Counted in `exact_durations_agree_with_rsruckig_*`; here the counts are asserted.)
#[test]
fn none_failed_that_ruckig_plans() {
    let (agree, _, ours_failed, differ, _) = compare::<4>(3_000, 44, true);
    assert_eq!((ours_failed, differ), (0, 0));
    assert!(agree >= 2_990, "{agree}");
}

// ------------------------------------------------------------------------------------------
// synchronisation policies

/// A joint whose blocked interval holds the slowest joint's minimum time: Exact waits for the
/// interval's end, Paper keeps the slowest time and relaxes that joint's final velocity and
/// acceleration (to a factor s < 1 of them), arriving on its position. Catches a Paper policy
/// that lengthens the time, or relaxes a joint that could arrive, or misses the position.
#[test]
fn paper_relaxes_the_joint_whose_blocked_interval_holds_the_time() {
    // joint 1: fast toward a target it can stop short of, to arrive still moving; the first
    // distance of these for which it has a blocked interval
    let one = |d: f64| {
        let mut one = JerkProblem::<1>::rest_to_rest([0.0], [d], [3.0], [1.0], [5.0]);
        one.velocity = [1.5];
        one.target_velocity = [1.0];
        one.target_acceleration = [0.2];
        one
    };
    let (d1, (lo, hi)) = [1.5, 1.8, 2.1, 2.5, 3.0, 4.0]
        .into_iter()
        .find_map(|d| {
            plan_jerk(&one(d), &exact()).unwrap().blocked_intervals()[0][0].map(|b| (d, b))
        })
        .expect("a blocked interval");
    // joint 0 rest to rest with its minimum time inside it: d = 2j(T/4)³
    let t0 = 0.5 * (lo + hi);
    let j0 = 2.0;
    let d0 = 2.0 * j0 * (t0 / 4.0).powi(3);
    let mut p =
        JerkProblem::<2>::rest_to_rest([0.0, 0.0], [d0, d1], [100.0, 3.0], [100.0, 1.0], [j0, 5.0]);
    p.velocity[1] = 1.5;
    p.target_velocity[1] = 1.0;
    p.target_acceleration[1] = 0.2;
    let ex = plan_jerk(&p, &exact()).unwrap();
    assert!(
        (ex.duration() - hi).abs() < 1e-9 * hi,
        "exact waits for the blocked interval's end: {} vs {hi}",
        ex.duration()
    );
    check(&p, &ex).unwrap();
    let paper = plan_jerk(
        &p,
        &JerkOptions {
            synchronization: Synchronization::Paper,
            reject_illogical: true,
            phase: false,
        },
    )
    .unwrap();
    assert!(
        (paper.duration() - t0).abs() < 1e-9 * t0,
        "{} vs {t0}",
        paper.duration()
    );
    assert_eq!(paper.relaxed(), [false, true]);
    assert!(!paper.extended());
    let end = paper.final_state()[1];
    let s = end.velocity / 1.0;
    assert!(s < 1.0 && s >= 0.0, "{end:?}");
    assert!((end.acceleration - s * 0.2).abs() < 1e-12, "{end:?}");
    check(&p, &paper).unwrap();
    // and it is on its position at the common time, integrating its pieces (check above)
    assert!((paper.at(paper.duration())[1].position - d1).abs() < 1e-9);
}

// ------------------------------------------------------------------------------------------
// bad input

fn base() -> JerkProblem<2> {
    JerkProblem::<2>::rest_to_rest([0.0; 2], [1.0, -1.0], [1.0; 2], [1.0; 2], [1.0; 2])
}

/// Each illegal call gets its typed error naming the joint, the setting and the bound.
#[test]
fn bad_input_is_refused_by_name() {
    let o = JerkOptions::default();
    let mut p = base();
    p.max_jerk[1] = 0.0;
    assert_eq!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::NonPositiveLimit {
            joint: 1,
            quantity: "max_jerk",
            value: 0.0
        }
    );
    let mut p = base();
    p.max_jerk[0] = f64::INFINITY;
    assert!(matches!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::NotFinite {
            joint: 0,
            quantity: "max_jerk",
            ..
        }
    ));
    let mut p = base();
    p.acceleration[1] = f64::NAN;
    assert!(matches!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::NotFinite {
            joint: 1,
            quantity: "acceleration",
            ..
        }
    ));
    let mut p = base();
    p.min_acceleration = Some([-1.0, 0.5]);
    assert_eq!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::NonNegativeLimit {
            joint: 1,
            quantity: "min_acceleration",
            value: 0.5
        }
    );
    let mut p = base();
    p.target_acceleration[0] = 1.5;
    assert_eq!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::TargetStateOutOfReach {
            joint: 0,
            quantity: "target_acceleration",
            value: 1.5,
            bound: 1.0
        }
    );
    // vf = 0.8 reached with af = -1: it came from 0.8 + 1/2 = 1.3 > vmax
    let mut p = base();
    p.target_velocity[0] = 0.8;
    p.target_acceleration[0] = -1.0;
    assert_eq!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::TargetStateOutOfReach {
            joint: 0,
            quantity: "velocity before the target",
            value: 1.3,
            bound: 1.0
        }
    );
    // vf on the limit with af = -1e-9: it came from 1 + 1e-18/2j, beyond vmax by less than f64
    // shows (the fuzz target's find: step one had no profile and said so less clearly)
    let mut p = base();
    p.target_velocity[0] = p.max_velocity[0];
    p.target_acceleration[0] = -1e-9;
    assert_eq!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::TargetStateOutOfReach {
            joint: 0,
            quantity: "target_acceleration on the velocity limit",
            value: -1e-9,
            bound: 0.0
        }
    );
    let mut p = base();
    p.target_velocity[0] = p.max_velocity[0];
    p.target_acceleration[0] = 1e-9; // on the limit, still accelerating: reachable
    assert!(plan_jerk(&p, &exact()).is_ok());
    let mut p = base();
    p.target_velocity[1] = 0.5; // against the displacement -1
    assert!(matches!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::Illogical { joint: 1, .. }
    ));
    assert!(
        plan_jerk(&p, &exact()).is_ok(),
        "planned when illogical calls are allowed"
    );
    let mut p = base();
    p.max_position = [1.0, 1.0];
    p.velocity[0] = 1.0; // arrives at 1.0 only after passing it
    assert!(matches!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::PathOutOfRange { joint: 0, .. }
    ));
    let mut p = base();
    p.max_position = [0.5, 1.0];
    assert!(matches!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::TargetOutOfRange { joint: 0, .. }
    ));
    let mut p = base();
    p.max_velocity[1] = 1e9;
    assert!(matches!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::OutOfScale {
            joint: 1,
            quantity: "max_velocity",
            ..
        }
    ));
    let p = JerkProblem::<0>::rest_to_rest([], [], [], [], []);
    assert_eq!(
        plan_jerk(&p, &o).unwrap_err(),
        PlanError::NoJoints { joint: 0 }
    );
    let mut d = AnyDofJerkProblem::new(13);
    d.max_jerk = [1.0; armctl::MAX_DOF];
    assert!(matches!(
        plan_jerk_any_dof(&d, &o).unwrap_err(),
        PlanError::TooManyJoints { .. }
    ));
}

/// A start beyond every limit (acceleration above its limit, velocity below the lowest) is
/// braked, not refused, and the rest of the plan keeps the limits (the check starts once the
/// state is back inside).
#[test]
fn a_start_beyond_the_limits_is_braked() {
    let mut p =
        JerkProblem::<3>::rest_to_rest([0.0; 3], [1.0, -2.0, 0.5], [1.0; 3], [1.0; 3], [2.0; 3]);
    p.acceleration = [3.0, 0.0, -0.5];
    p.velocity = [0.5, -2.5, 0.95];
    for sync in [Synchronization::Exact, Synchronization::Paper] {
        let tr = plan_jerk(
            &p,
            &JerkOptions {
                synchronization: sync,
                reject_illogical: false,
                phase: false,
            },
        )
        .unwrap();
        check(&p, &tr).unwrap();
    }
}

/// The run-time joint count gives the same plan bit for bit.
#[test]
fn dyn_plans_equal_const_plans() {
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..300 {
        let p = ruckig3::<5>(&mut rng, true);
        let mut d = AnyDofJerkProblem::new(5);
        for i in 0..5 {
            d.position[i] = p.position[i];
            d.velocity[i] = p.velocity[i];
            d.acceleration[i] = p.acceleration[i];
            d.target_position[i] = p.target_position[i];
            d.target_velocity[i] = p.target_velocity[i];
            d.target_acceleration[i] = p.target_acceleration[i];
            d.max_velocity[i] = p.max_velocity[i];
            d.max_acceleration[i] = p.max_acceleration[i];
            d.max_jerk[i] = p.max_jerk[i];
        }
        let (mut mv, mut ma) = ([-1.0; armctl::MAX_DOF], [-1.0; armctl::MAX_DOF]);
        mv[..5].copy_from_slice(&p.min_velocity.unwrap());
        ma[..5].copy_from_slice(&p.min_acceleration.unwrap());
        d.min_velocity = Some(mv);
        d.min_acceleration = Some(ma);
        for o in [
            exact(),
            JerkOptions {
                synchronization: Synchronization::Paper,
                reject_illogical: false,
                phase: false,
            },
        ] {
            let a = plan_jerk(&p, &o).unwrap();
            let b = plan_jerk_any_dof(&d, &o).unwrap();
            assert_eq!(a.duration().to_bits(), b.duration().to_bits());
            for i in 0..5 {
                assert_eq!(a.profile(i), b.profile(i).unwrap());
            }
        }
    }
}

/// Wide random problems (magnitudes over six decades, starts beyond the limits, both
/// policies): never a panic; every plan returned passes the independent check; every refusal
/// is a typed error naming a joint.
#[test]
fn wide_random_problems_are_planned_or_refused_by_name() {
    let mut rng = StdRng::seed_from_u64(77);
    let (mut planned, mut refused) = (0, 0);
    for _ in 0..20_000 {
        let scale = 10f64.powf(rng.random_range(-3.0..3.0));
        let u = |rng: &mut StdRng, lo: f64, hi: f64| rng.random_range(lo..hi) * scale;
        let mut p =
            JerkProblem::<3>::rest_to_rest([0.0; 3], [0.0; 3], [1.0; 3], [1.0; 3], [1.0; 3]);
        for i in 0..3 {
            p.position[i] = u(&mut rng, -5.0, 5.0);
            p.target_position[i] = u(&mut rng, -5.0, 5.0);
            p.max_velocity[i] = u(&mut rng, 0.05, 4.0);
            p.max_acceleration[i] = u(&mut rng, 0.05, 4.0);
            p.max_jerk[i] = u(&mut rng, 0.05, 4.0);
            p.velocity[i] = u(&mut rng, -1.5, 1.5);
            p.acceleration[i] = u(&mut rng, -1.5, 1.5);
            p.target_velocity[i] =
                u(&mut rng, -1.0, 1.0).clamp(-p.max_velocity[i], p.max_velocity[i]);
            p.target_acceleration[i] = if rng.random_bool(0.5) {
                0.0
            } else {
                u(&mut rng, -1.0, 1.0).clamp(-p.max_acceleration[i], p.max_acceleration[i])
            };
        }
        let sync = if rng.random_bool(0.5) {
            Synchronization::Exact
        } else {
            Synchronization::Paper
        };
        match plan_jerk(
            &p,
            &JerkOptions {
                synchronization: sync,
                reject_illogical: rng.random_bool(0.5),
                phase: false,
            },
        ) {
            Ok(tr) => {
                check(&p, &tr).unwrap_or_else(|e| panic!("{e}: {p:?}"));
                planned += 1;
            }
            Err(e) => {
                assert!(e.joint().is_some(), "{e:?}");
                // a legal call the planner failed on would be one of these
                assert!(
                    !matches!(
                        e,
                        PlanError::NoMinimumTime { .. }
                            | PlanError::InfeasibleDuration { .. }
                            | PlanError::DurationOverflow { .. }
                    ),
                    "{e:?}: {p:?}"
                );
                refused += 1;
            }
        }
    }
    assert!(planned > 9_000, "{planned} planned, {refused} refused");
}

/// The independent check can fail: a good plan checked against a problem with another target,
/// another target velocity, a lower jerk, acceleration or velocity limit, or a narrower range is
/// refused, each for its reason (catches a check that passes anything).
#[test]
fn the_check_rejects_a_wrong_plan() {
    let mut p =
        JerkProblem::<2>::rest_to_rest([0.0, 0.5], [1.0, -0.5], [1.0, 1.0], [2.0, 2.0], [5.0, 5.0]);
    p.target_velocity = [0.3, 0.0];
    let tr = plan_jerk(&p, &exact()).unwrap();
    check(&p, &tr).unwrap();
    let cases: [(&str, fn(&mut JerkProblem<2>)); 6] = [
        ("ends at", |q| q.target_position[0] = 1.01),
        ("ends with", |q| q.target_velocity[0] = 0.2),
        ("jerk", |q| q.max_jerk[1] = 4.0),
        ("acceleration", |q| q.max_acceleration[0] = 0.5),
        ("velocity", |q| q.max_velocity[1] = 0.5),
        ("outside", |q| q.min_position[1] = -0.4),
    ];
    for (why, wrong) in cases {
        let mut q = p;
        wrong(&mut q);
        let e = check(&q, &tr).expect_err(why);
        assert!(e.contains(why), "{why}: {e}");
    }
}

/// Two of the 11 problems in 10⁶ of Ruckig's benchmark distribution (bench/planner_vs_ruckig_cpp.py,
/// seed 1) where step one missed a blocked interval of one joint (its root search converged on
/// a later crossing of the position's extreme), so that the common duration it gave was one no
/// profile of that joint takes: the plan was refused as `InfeasibleDuration`. Step one now
/// brackets the first crossing; the planner's fallback (the interval's end sought by search) is
/// tested in `plan::jerk::tests`. Catches either regression: a refusal, or a duration off
/// Ruckig's (rsruckig's, here).
#[test]
fn a_blocked_interval_step_one_missed_is_found() {
    let p6 = JerkProblem::<6> {
        position: [
            0.5700307659528867,
            -1.2060653148260725,
            -2.432661253800184,
            -1.0585829703310263,
            -6.5857238679021375,
            -8.657966289105822,
        ],
        velocity: [
            0.0,
            -0.6032307024876761,
            -0.2913980582575027,
            -0.5418612894314436,
            -0.3756529090211108,
            -1.4585377589828088,
        ],
        acceleration: [
            0.9623408180092083,
            -0.11255661726355436,
            1.4705436292506482,
            0.33984619597364346,
            -0.6143556014894166,
            1.2075894332127965,
        ],
        target_position: [
            -3.6472594318432034,
            2.427429986840766,
            -1.683920907531318,
            3.3500854060296543,
            1.586130914283252,
            -10.77677432932664,
        ],
        target_velocity: [
            0.0,
            0.0,
            -0.802614307521849,
            1.229979450945776,
            0.0,
            -0.8724307419820495,
        ],
        target_acceleration: [
            0.38248937870346683,
            -0.17911910507771134,
            -1.4647052304599932,
            -1.2165563702127473,
            1.154773762708955,
            0.0,
        ],
        max_velocity: [
            10.39118018203128,
            4.13581197277048,
            5.266891472039651,
            2.400578475190018,
            8.323823443686694,
            8.659273625517057,
        ],
        max_acceleration: [
            3.2106339873902376,
            3.5970353955031853,
            9.781452984845254,
            3.152005079570746,
            3.4666488561760653,
            3.4871237139539786,
        ],
        max_jerk: [
            3.807588687597623,
            4.55626938074348,
            1.1048906164705965,
            9.670796839623913,
            2.9288868661425287,
            2.9428665377007066,
        ],
        min_velocity: None,
        min_acceleration: None,
        min_position: [f64::NEG_INFINITY; 6],
        max_position: [f64::INFINITY; 6],
    };
    let p7 = JerkProblem::<7> {
        position: [
            3.347032918360227,
            2.5277923901065282,
            0.2696225520634095,
            -2.636539960267504,
            0.8898141892575856,
            7.43332490556744,
            2.4095870192246918,
        ],
        velocity: [
            -0.3082882536883582,
            0.315821797875461,
            -1.0457841137461457,
            -0.13796390174140336,
            1.0606554451475212,
            0.013154029939510148,
            0.9514100808211661,
        ],
        acceleration: [
            0.0,
            0.0,
            0.6722483295421603,
            -0.24345782247441689,
            2.286958091816841,
            -0.06035644370197483,
            -0.488911655505265,
        ],
        target_position: [
            1.5913391762636533,
            -1.4689521796509482,
            0.23013567341854155,
            7.092512975746349,
            11.515135407682365,
            5.273258414915892,
            0.4732495882129742,
        ],
        target_velocity: [
            0.3127790401667363,
            0.0,
            1.054730517950041,
            -0.2835989763366204,
            -0.4369421525646513,
            -0.16378332862603584,
            0.0,
        ],
        target_acceleration: [
            1.586222220009416,
            0.20269358695349712,
            0.9239329484691368,
            1.0499278955577946,
            0.0,
            -0.5723572579503255,
            0.0,
        ],
        max_velocity: [
            2.9111023644761778,
            3.6481146750233346,
            8.717611560059161,
            10.19220246134015,
            6.8007716096397335,
            5.752950633842352,
            10.929892560473567,
        ],
        max_acceleration: [
            5.37654565050667,
            3.3655853351942606,
            2.1626248595285387,
            12.682333734407683,
            7.933446998093336,
            8.313839142861857,
            1.22218542668686,
        ],
        max_jerk: [
            4.895783048921377,
            5.089138735051281,
            0.33283744879622534,
            8.695908595395073,
            9.681568637560227,
            5.371424169593721,
            5.293128414346815,
        ],
        min_velocity: Some([
            -10.432203758204832,
            -0.6767266500274427,
            -7.965818513859383,
            -8.924524050986694,
            -11.504585946978567,
            -2.486473395383891,
            -5.495665872366497,
        ]),
        min_acceleration: Some([
            -9.831611435348742,
            -1.2415038301445378,
            -7.3598165495346946,
            -9.90597825435644,
            -8.353529895386922,
            -2.6768826539680184,
            -6.770732415164297,
        ]),
        min_position: [f64::NEG_INFINITY; 7],
        max_position: [f64::INFINITY; 7],
    };
    let (t6, t7) = (
        plan_jerk(&p6, &exact()).unwrap(),
        plan_jerk(&p7, &exact()).unwrap(),
    );
    check(&p6, &t6).unwrap();
    check(&p7, &t7).unwrap();
    for (mine, theirs) in [
        (t6.duration(), theirs(&p6).unwrap()),
        (t7.duration(), theirs(&p7).unwrap()),
    ] {
        assert!((mine - theirs).abs() <= 1e-9 * theirs, "{mine} vs {theirs}");
    }
}

/// A start on the velocity limit with an outward acceleration of a few 1e-9 rad/s² (found by
/// the fuzz target: 3 of 653 849 moderate problems): the overshoot it would carry the velocity
/// to is below f64's resolution there, so no brake was planned and step one found no profile.
/// Every such acceleration from 1e-11 to 1e-6 must now plan, its duration continuous in the
/// acceleration (within 1e-6 of the one from rest acceleration). Catches the brake's test back
/// at a strict inequality.
#[test]
fn a_start_on_the_velocity_limit_pushing_out_is_braked() {
    let rest = {
        let mut p = JerkProblem::<1>::rest_to_rest(
            [1.3657587548638128],
            [2.4375829709315635],
            [24.65110680132108],
            [0.25391275619433973],
            [0.01099510444354508],
        );
        p.velocity = [-24.65110680132108];
        p.target_velocity = [19.770913627591934];
        p
    };
    let t0 = plan_jerk(&rest, &exact()).unwrap().duration();
    for k in 0..500 {
        let mut p = rest;
        p.acceleration = [-1e-11 * 10f64.powf(k as f64 / 100.0)];
        let tr =
            plan_jerk(&p, &exact()).unwrap_or_else(|e| panic!("a0 {}: {e}", p.acceleration[0]));
        check(&p, &tr).unwrap();
        assert!(
            (tr.duration() - t0).abs() <= 1e-6 * t0,
            "a0 {}: {} vs {t0}",
            p.acceleration[0],
            tr.duration()
        );
    }
}

/// rsruckig's phase-synchronised plan of `p`: its duration and whether it follows the straight
/// line (Ruckig falls back to time synchronisation where the line costs time).
fn theirs_phase<const N: usize>(p: &JerkProblem<N>) -> Option<(f64, bool)> {
    use rsruckig::prelude::{
        DataArrayOrVec, IgnoreErrorHandler, InputParameter, Ruckig, Synchronization as RSync,
        Trajectory as RTrajectory,
    };
    let mut otg = Ruckig::<N, IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = RTrajectory::<N>::new(None);
    let mut inp = InputParameter::<N>::new(None);
    for i in 0..N {
        inp.current_position[i] = p.position[i];
        inp.current_velocity[i] = p.velocity[i];
        inp.current_acceleration[i] = p.acceleration[i];
        inp.target_position[i] = p.target_position[i];
        inp.target_velocity[i] = p.target_velocity[i];
        inp.target_acceleration[i] = p.target_acceleration[i];
        inp.max_velocity[i] = p.max_velocity[i];
        inp.max_acceleration[i] = p.max_acceleration[i];
        inp.max_jerk[i] = p.max_jerk[i];
    }
    inp.synchronization = RSync::Phase;
    otg.calculate(&inp, &mut traj).ok()?;
    let d = traj.get_duration();
    let mut on = true;
    for k in 1..16 {
        let mut pos = DataArrayOrVec::<f64, N>::new(None, 0.0);
        traj.at_time(
            d * k as f64 / 16.0,
            &mut Some(&mut pos),
            &mut None,
            &mut None,
            &mut None,
            &mut None,
        );
        on &= off_line(p, |i| pos[i]) <= 1e-7;
    }
    Some((d, on))
}

/// How far the positions `at` (rad, per joint) are from the straight line from the start to
/// the target: the largest distance of a joint from where the longest-moving joint's fraction
/// of its own displacement puts it (rad).
fn off_line<const N: usize>(p: &JerkProblem<N>, at: impl Fn(usize) -> f64) -> f64 {
    let d = |i: usize| p.target_position[i] - p.position[i];
    let r = (0..N)
        .max_by(|&x, &y| d(x).abs().total_cmp(&d(y).abs()))
        .unwrap();
    let s = (at(r) - p.position[r]) / d(r);
    (0..N)
        .map(|i| (at(i) - (p.position[i] + s * d(i))).abs())
        .fold(0.0, f64::max)
}

/// Problems whose start and target states lie along the displacement (each joint's velocity
/// and acceleration the same multiple of its own displacement), limits as Ruckig's tests draw
/// them and large enough for the start (no brake) and the target state.
fn collinear3(rng: &mut StdRng) -> JerkProblem<3> {
    let pos = Normal::new(0.0, 4.0).unwrap();
    let ratio = Normal::new(0.0, 0.2).unwrap();
    let lim = Uniform::new(0.1, 12.0).unwrap();
    let mut p = JerkProblem::<3>::rest_to_rest([0.0; 3], [0.0; 3], [1.0; 3], [1.0; 3], [1.0; 3]);
    let moving = rng.random_bool(0.5);
    let (sv0, sa0, svf) = if moving {
        (
            ratio.sample(rng),
            ratio.sample(rng),
            f64::abs(ratio.sample(rng)),
        )
    } else {
        (0.0, 0.0, 0.0)
    };
    for i in 0..3 {
        p.position[i] = pos.sample(rng);
        p.target_position[i] = pos.sample(rng);
        let d = p.target_position[i] - p.position[i];
        p.velocity[i] = sv0 * d;
        p.acceleration[i] = sa0 * d;
        p.target_velocity[i] = svf * d;
        // limits that hold the start (no brake: phase synchronisation leaves a brake to each
        // joint) and the target
        p.max_jerk[i] = lim.sample(rng);
        p.max_acceleration[i] = lim.sample(rng) + p.acceleration[i].abs();
        let coast =
            p.velocity[i].abs() + p.acceleration[i] * p.acceleration[i] / (2.0 * p.max_jerk[i]);
        p.max_velocity[i] = lim.sample(rng) + p.target_velocity[i].abs().max(coast);
    }
    p
}

/// Phase synchronisation on 2000 problems along the line: every plan is phase-synchronised (but
/// where the line would have to brake: then the ordinary plan, counted), passes the independent checks, stays on the line at 31 instants, takes no less than the
/// time-synchronised plan (which is the least common duration), and where Ruckig's own phase
/// synchronisation finds the line (rsruckig) lasts as long as Ruckig's to 1e-9. Catches a line
/// limit taken from the wrong end for a joint moving backward (a joint past its limit: the
/// checks), a joint's copy of the parameter's profile scaled wrongly (off the line, or off its
/// target), and a line slower than it need be (longer than Ruckig's).
#[test]
fn phase_synchronised_plans_follow_the_line() {
    let mut rng = StdRng::seed_from_u64(15);
    let (mut matched, mut worst, mut fallbacks) = (0, 0.0f64, 0);
    let phase = JerkOptions {
        phase: true,
        ..exact()
    };
    for k in 0..2000 {
        let p = collinear3(&mut rng);
        let tr = plan_jerk(&p, &phase).unwrap_or_else(|e| panic!("#{k}: {e}\n{p:?}"));
        if !tr.phase_synchronized() {
            // the line itself would have to brake (its jerk, the slowest joint's, cannot
            // bring the start acceleration to zero before a joint passes its velocity limit):
            // the ordinary plan
            assert_eq!(tr, plan_jerk(&p, &exact()).unwrap(), "#{k}");
            fallbacks += 1;
            continue;
        }
        check(&p, &tr).unwrap_or_else(|e| panic!("#{k}: {e}\n{p:?}"));
        for q in 1..32 {
            let t = tr.duration() * q as f64 / 32.0;
            let s = tr.at(t);
            let off = off_line(&p, |i| s[i].position);
            assert!(
                off <= 1e-9
                    * (1.0
                        + p.position
                            .iter()
                            .chain(&p.target_position)
                            .fold(0.0f64, |m, x| m.max(x.abs()))),
                "#{k}: {off} rad off the line at {t}"
            );
        }
        let time = plan_jerk(&p, &exact()).unwrap();
        assert!(tr.duration() >= time.duration() * (1.0 - 1e-12), "#{k}: phase {} shorter than time synchronisation {} (Ruckig's: {:?}; minimum times {:?}, blocked {:?})\n{p:?}", tr.duration(), time.duration(), theirs(&p), time.min_durations(), time.blocked_intervals());
        if let Some((d, true)) = theirs_phase(&p) {
            matched += 1;
            worst = worst.max((tr.duration() - d).abs() / d.max(1.0));
        }
    }
    eprintln!("phase: {fallbacks} of 2000 not on the line (the line must brake); {matched} on Ruckig's line too; worst relative difference {worst:e}");
    assert!(fallbacks < 200, "{fallbacks} fallbacks");
    assert!(
        matched > 200,
        "Ruckig found the line in only {matched} problems"
    );
    assert!(
        worst <= 1e-9,
        "durations differ from Ruckig's phase synchronisation by {worst}"
    );
}

/// Off the line (one joint's start velocity not along its displacement) phase synchronisation
/// is not possible: the plan is the one the policy makes without it, bit for bit. Catches a
/// line check that lets such states through (a joint would then start at the line's velocity,
/// not its own) and a fallback that differs from the ordinary plan.
#[test]
fn phase_synchronisation_off_the_line_falls_back_to_the_policy() {
    let mut rng = StdRng::seed_from_u64(16);
    for k in 0..500 {
        let mut p = collinear3(&mut rng);
        p.velocity[1] += 0.05 * (1.0 + p.velocity[1].abs());
        for sync in [Synchronization::Exact, Synchronization::Paper] {
            let plain = JerkOptions {
                synchronization: sync,
                reject_illogical: false,
                phase: false,
            };
            let a = plan_jerk(
                &p,
                &JerkOptions {
                    phase: true,
                    ..plain
                },
            );
            let b = plan_jerk(&p, &plain);
            match (a, b) {
                (Ok(a), Ok(b)) => {
                    assert!(!a.phase_synchronized(), "#{k}");
                    assert_eq!(
                        a, b,
                        "#{k}: the fallback differs from the plan without phase"
                    );
                }
                (Err(a), Err(b)) => assert_eq!(a, b),
                (a, b) => panic!("#{k}: {a:?} against {b:?}"),
            }
        }
    }
}

/// Problem 63841 of the 3-joint per-direction cell of the Ruckig C++ benchmark
/// (`bench/planner_vs_ruckig_cpp.py`, seed 1): joint 0 moves at +1.53 rad/s with −0.63 rad/s²
/// toward a target it must reach at −1.07 rad/s, its jerk limit 0.10 rad/s³, so the highest
/// end position rises past the target just after the least time the target velocity takes
/// (7.49 s), falls back below it at 8.24 s and rises again at 19.64 s. Step one's root search
/// over the whole stretch found the last crossing (19.64 s); Ruckig's minimum is 7.49 s.
/// Catches a step one that misses a short window of durations right after the least.
#[test]
fn a_short_window_right_after_the_least_time_is_found() {
    let mut p = JerkProblem::<3>::rest_to_rest([0.0; 3], [0.0; 3], [1.0; 3], [1.0; 3], [1.0; 3]);
    p.position = [-2.5573509046745833, -1.3277985412667355, 2.823972778392529];
    p.velocity = [1.525978821124315, -0.6030734683460012, -0.09788168849771278];
    p.acceleration = [-0.6347960185474099, -0.4662602032005192, 1.127697828830778];
    p.target_position = [-3.6782455196092005, -4.64918672464749, 2.174727013652361];
    p.target_velocity = [-1.0685247162280926, 0.0, -0.1129067917156659];
    p.target_acceleration = [0.0, 0.0, -0.038277387322957185];
    p.max_velocity = [3.8734165309826354, 7.329031060191526, 5.449386248592353];
    p.min_velocity = Some([-1.238717911063723, -7.74228509165285, -6.1572207298858705]);
    p.max_acceleration = [4.607434423437648, 3.750787833098945, 9.256023085687316];
    p.min_acceleration = Some([-4.1734744246641915, -2.4307198256664906, -8.3022369643953]);
    p.max_jerk = [0.10261480048546917, 9.552973343230226, 0.7008603348691453];
    let tr = plan_jerk(&p, &exact()).unwrap();
    check(&p, &tr).unwrap();
    let want = theirs(&p).expect("Ruckig plans it");
    assert!(
        (tr.duration() - want).abs() <= 1e-9 * want,
        "{} against Ruckig's {want}",
        tr.duration()
    );
    assert!(
        (tr.min_durations()[0] - 7.488886522283795).abs() < 1e-9,
        "{:?}",
        tr.min_durations()
    );
    let (lo, hi) = tr.blocked_intervals()[0][0].expect("the blocked stretch after the window");
    assert!(
        lo > 8.0 && lo < 8.5 && (hi - 19.643).abs() < 1e-3,
        "blocked ({lo}, {hi})"
    );
}

/// A slow joint (jerk 0.23 rad/s³) whose lowest end position enters the feasible side at its
/// least time, leaves it at 4.71 s and enters again at 9.09 s, beside one whose least time
/// (4.11 s) falls in that first window: problem 61114 of the 7-joint cell of the Ruckig C++
/// benchmark (joints 4 and 6). The window's end was searched for from the least time itself,
/// where the end position lies within rounding of the target, and the bracket closed there: the
/// window had no width and the plan took 9.09 s for Ruckig's 4.11 s. Catches a root bracketed
/// from a point where f is zero to rounding rather than from the samples either side.
#[test]
fn a_window_that_starts_at_the_least_time_keeps_its_width() {
    let mut p = JerkProblem::<2>::rest_to_rest([0.0; 2], [0.0; 2], [1.0; 2], [1.0; 2], [1.0; 2]);
    p.position = [-3.4264324676051996, 5.125940178791954];
    p.velocity = [-1.2426839218765227, -1.5844777130683718];
    p.acceleration = [0.8027904692183205, 1.096310284248186];
    p.target_position = [-3.6078399776698338, -0.3068191755550642];
    p.target_velocity = [1.0104974110898952, 0.3922424058172984];
    p.target_acceleration = [0.49677881123602124, 0.0];
    p.max_velocity = [9.503842473264248, 8.250358163203918];
    p.max_acceleration = [11.79325234286321, 6.855750449640834];
    p.max_jerk = [0.22876419684920812, 2.2141044673825485];
    let tr = plan_jerk(&p, &exact()).unwrap();
    check(&p, &tr).unwrap();
    let want = theirs(&p).expect("Ruckig plans it");
    assert!(
        (tr.duration() - want).abs() <= 1e-9 * want,
        "{} against Ruckig's {want}",
        tr.duration()
    );
    assert!(
        (tr.duration() - 4.105926149925241).abs() < 1e-9,
        "{}",
        tr.duration()
    );
    let (lo, hi) = tr.blocked_intervals()[0][0].expect("the blocked stretch after the window");
    assert!(
        (lo - 4.70584).abs() < 1e-4 && (hi - 9.09147).abs() < 1e-4,
        "blocked ({lo}, {hi})"
    );
}
