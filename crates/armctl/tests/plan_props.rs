//! Property tests over random problems: Ruckig's distribution, extreme magnitudes (1e-6 to 1e6),
//! tiny velocities (1e-14) and zero distances. Every plan is checked independently by
//! integrating its segments (plan_check.rs).
#![allow(clippy::needless_range_loop)]

use armctl_support::plan_check;
use armctl_support::ruckig_distribution;

use armctl::plan::{plan, PlanError, PlanOptions, Problem, Shape, Synchronization};
use plan_check::{check_trajectory, displacement_range};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::SeedableRng;
use ruckig_distribution::ruckig_problem;

fn all_options() -> [PlanOptions; 4] {
    let base = PlanOptions {
        reject_illogical: false,
        ..Default::default()
    };
    [
        base,
        PlanOptions {
            synchronization: Synchronization::Exact,
            ..base
        },
        PlanOptions {
            shape: Shape::Trapezoid,
            ..base
        },
        PlanOptions {
            synchronization: Synchronization::Exact,
            shape: Shape::Trapezoid,
            ..base
        },
    ]
}

fn check_all<const N: usize>(pr: &Problem<N>) -> Result<(), TestCaseError> {
    let mut exact_t = None;
    for o in all_options() {
        let tr = match plan(pr, &o) {
            Ok(tr) => tr,
            Err(PlanError::PrecisionLoss { .. }) if beyond_time_resolution(pr) => continue,
            Err(e) => return Err(TestCaseError::fail(format!("{o:?}: {e:?} {pr:?}"))),
        };
        check_trajectory(&tr, pr).map_err(|e| TestCaseError::fail(format!("{o:?}: {e} {pr:?}")))?;
        let slow = tr.min_durations().iter().cloned().fold(0.0, f64::max);
        match o.synchronization {
            Synchronization::Paper => {
                if tr.extended() {
                    let impossible = (0..N).any(|i| {
                        let (d, v0, tb) = braked(pr, i);
                        if slow < tb {
                            return true;
                        }
                        let (lo, hi) = displacement_range(
                            v0,
                            pr.max_velocity[i],
                            pr.max_acceleration[i],
                            slow - tb,
                        );
                        let tol = 1e-9 * (d.abs() + lo.abs() + hi.abs());
                        d < lo - tol || d > hi + tol
                    });
                    prop_assert!(impossible, "extended without need {:?}", pr);
                } else {
                    prop_assert!(
                        tr.duration() <= slow,
                        "paper longer than the slowest minimum"
                    );
                }
            }
            Synchronization::Exact => {
                prop_assert!(tr.duration() >= slow);
                prop_assert!(tr.relaxed().iter().all(|r| !r));
                // the duration does not depend on the shape
                if let Some(t) = exact_t {
                    prop_assert_eq!(t, tr.duration());
                }
                exact_t = Some(tr.duration());
            }
        }
    }
    Ok(())
}

/// Whether the slowest joint's minimum time is so long (over 2^30 times some joint's shortest
/// ramp) that f64 time cannot resolve that joint's ramps at the end of the plan: there a plan
/// may be refused as `PrecisionLoss` rather than returned wrong. A joint's shortest ramp is its
/// full-speed one (vmax/amax), or, where its distance is shorter than that ramp covers, the
/// time to cover the distance from rest at full acceleration (√(2|d|/a)): a joint relaxed to
/// the final velocity its short distance allows ramps that long, at the end of the common time
/// (found by the random test: 3 µm to go beside a joint braking for 1.8e9 s).
fn beyond_time_resolution<const N: usize>(pr: &Problem<N>) -> bool {
    let Ok(tr) = plan(
        pr,
        &PlanOptions {
            synchronization: Synchronization::Exact,
            reject_illogical: false,
            ..Default::default()
        },
    ) else {
        return true;
    };
    let ramp = (0..N)
        .map(|i| {
            let (a, d) = (
                pr.max_acceleration[i],
                (pr.target_position[i] - pr.position[i]).abs(),
            );
            let full = pr.max_velocity[i] / a;
            if d > 0.0 {
                full.min((2.0 * d / a).sqrt())
            } else {
                full
            }
        })
        .fold(f64::INFINITY, f64::min);
    tr.duration() > ramp * (1u64 << 30) as f64
}

/// The case the random test found: joint 2 has 3.1 µm to go and is asked to arrive at
/// 704 420 rad/s, so the paper's policy relaxes it to the ≈0.026 rad/s its distance allows,
/// a ramp of 0.24 ms at the end of joint 0's 1.8e9 s brake — below what f64 time resolves
/// there ([`beyond_time_resolution`]). It was refused as `PrecisionLoss`; a ramp below the
/// resolution at the end now goes first (or is dropped within the margin its slope gives), so
/// it is planned, in both shapes, and the plan checked by integration.
#[test]
fn a_ramp_too_short_for_the_time_scale_is_planned() {
    let pr = Problem::<3> {
        position: [1.0, 1.0, 1.0],
        velocity: [32832.376861932, 1.0, 0.0],
        target_position: [2.0, 0.0, 1.0000030973547511],
        target_velocity: [7.520627193007929, 1.0, 704419.8479999505],
        max_velocity: [8.520627193007929, 546197.9882723817, 704420.8479999505],
        max_acceleration: [1.7905286886411832e-5, 1.0, 105.52729109402412],
        min_position: [f64::NEG_INFINITY; 3],
        max_position: [f64::INFINITY; 3],
        min_velocity: None,
        min_acceleration: None,
    };
    assert!(beyond_time_resolution(&pr));
    for shape in [Shape::Spread, Shape::Trapezoid] {
        let o = PlanOptions {
            synchronization: Synchronization::Paper,
            shape,
            reject_illogical: false,
            ..Default::default()
        };
        let tr = plan(&pr, &o).unwrap_or_else(|e| panic!("{shape:?}: {e}"));
        check_trajectory(&tr, &pr).unwrap_or_else(|e| panic!("{shape:?}: {e}"));
    }
}

fn braked<const N: usize>(pr: &Problem<N>, i: usize) -> (f64, f64, f64) {
    let (v0, vm, a) = (pr.velocity[i], pr.max_velocity[i], pr.max_acceleration[i]);
    if v0.abs() <= vm {
        return (pr.target_position[i] - pr.position[i], v0, 0.0);
    }
    let dt = (v0.abs() - vm) / a;
    let p = pr.position[i] + v0 * dt - 0.5 * v0.signum() * a * dt * dt;
    (pr.target_position[i] - p, v0.signum() * vm, dt)
}

/// One joint with magnitudes anywhere in 1e-6..1e6, tiny velocities and zero distances mixed in.
fn extreme_joint() -> impl Strategy<Value = (f64, f64, f64, f64, f64, f64)> {
    let mag = || (-6.0f64..6.0).prop_map(|e| 10f64.powf(e));
    let sgn = || prop_oneof![Just(1.0), Just(-1.0)];
    let vel = move || {
        prop_oneof![
            3 => (mag(), sgn()).prop_map(|(m, s)| m * s),
            1 => (0.0f64..10.0, sgn()).prop_map(|(m, s)| m * 1e-14 * s),
            1 => Just(0.0),
        ]
    };
    (
        (mag(), sgn()).prop_map(|(m, s)| m * s),
        prop_oneof![3 => (mag(), sgn()).prop_map(|(m, s)| m * s), 1 => Just(0.0)],
        vel(),
        vel(),
        mag(),
        mag(),
    )
}

fn extreme_problem<const N: usize>(j: Vec<(f64, f64, f64, f64, f64, f64)>) -> Problem<N> {
    let mut p = Problem::<N>::rest_to_rest([0.0; N], [0.0; N], [1.0; N], [1.0; N]);
    for i in 0..N {
        let (p0, d, v0, vf, vm, a) = j[i];
        p.position[i] = p0;
        p.target_position[i] = p0 + d;
        p.velocity[i] = v0;
        p.max_velocity[i] = vm + vf.abs();
        p.target_velocity[i] = vf;
        p.max_acceleration[i] = a;
    }
    p
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20000, ..ProptestConfig::default() })]

    #[test]
    fn ruckig_distribution(seed in any::<u64>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        check_all(&ruckig_problem::<1>(&mut rng))?;
        check_all(&ruckig_problem::<3>(&mut rng))?;
        check_all(&ruckig_problem::<7>(&mut rng))?;
    }

    #[test]
    fn extreme_magnitudes(j in proptest::collection::vec(extreme_joint(), 3)) {
        check_all(&extreme_problem::<3>(j))?;
    }

    #[test]
    fn same_scale_extremes(e in -6.0f64..6.0, seed in any::<u64>()) {
        // Ruckig's distribution scaled as a whole: positions and velocities by s, limits too
        let s = 10f64.powf(e);
        let mut rng = StdRng::seed_from_u64(seed);
        let mut p = ruckig_problem::<3>(&mut rng);
        for i in 0..3 {
            p.position[i] *= s;
            p.target_position[i] *= s;
            p.velocity[i] *= s;
            p.target_velocity[i] *= s;
            p.max_velocity[i] *= s;
            p.max_acceleration[i] *= s;
        }
        check_all(&p)?;
    }

    #[test]
    fn logical_calls_are_accepted_and_paper_is_never_longer(seed in any::<u64>()) {
        // with illogical targets rejected, every logical call plans
        let mut rng = StdRng::seed_from_u64(seed);
        let mut p = ruckig_problem::<4>(&mut rng);
        for i in 0..4 {
            let d = p.target_position[i] - p.position[i];
            if p.target_velocity[i] * d < 0.0 {
                p.target_velocity[i] = -p.target_velocity[i];
            }
        }
        let tr = plan(&p, &PlanOptions::default());
        prop_assert!(tr.is_ok(), "{:?}", tr);
        let tr = tr.unwrap();
        check_trajectory(&tr, &p).map_err(TestCaseError::fail)?;
        let slow = tr.min_durations().iter().cloned().fold(0.0, f64::max);
        prop_assert!(tr.extended() || tr.duration() <= slow);
    }
}
