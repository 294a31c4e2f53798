//! 100,000 random 6-joint problems of Ruckig's benchmark distribution, both synchronisation
//! policies: every plan checked independently, no failures.
#![allow(clippy::needless_range_loop)]

#[path = "support/plan_check.rs"]
mod plan_check;
#[path = "support/ruckig_distribution.rs"]
mod ruckig_distribution;

use armctl::plan::{plan, PlanOptions, Problem, Synchronization};
use plan_check::{check_trajectory, reachable_in};
use ruckig_distribution::ruckig_problem;
use rand::rngs::StdRng;
use rand::SeedableRng;

const N: usize = 6;

/// Start state of the joint after the brake a start speed above the limit forces.
fn braked(pr: &Problem<N>, i: usize) -> (f64, f64, f64) {
    let (v0, vm, a) = (pr.velocity[i], pr.max_velocity[i], pr.max_acceleration[i]);
    if v0.abs() <= vm {
        return (pr.target_position[i] - pr.position[i], v0, 0.0);
    }
    let dt = (v0.abs() - vm) / a;
    let p = pr.position[i] + v0 * dt - 0.5 * v0.signum() * a * dt * dt;
    (pr.target_position[i] - p, v0.signum() * vm, dt)
}

/// Least distance (rad) coverable in `t` from v0 ≥ 0 to w ≥ 0 without reversing.
fn least_forward(v0: f64, w: f64, a: f64, t: f64) -> f64 {
    let vc = (0.5 * (v0 + w - a * t)).max(0.0);
    let t1 = (v0 - vc) / a;
    let t3 = (w - vc) / a;
    0.5 * (v0 + vc) * t1 + vc * (t - t1 - t3) + 0.5 * (vc + w) * t3
}

#[test]
fn hundred_thousand_ruckig_problems() {
    let mut rng = StdRng::seed_from_u64(7);
    let exact = PlanOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        ..Default::default()
    };
    let paper = PlanOptions {
        reject_illogical: false,
        ..Default::default()
    };
    let mut blocked_pushed = 0;
    let mut relaxed = 0;
    let mut extended = 0;
    let mut slipped = 0;
    let mut just_enough = 0;
    for k in 0..100_000 {
        let pr: Problem<N> = ruckig_problem(&mut rng);
        let te = plan(&pr, &exact).unwrap_or_else(|e| panic!("{k}: exact failed {e:?} {pr:?}"));
        check_trajectory(&te, &pr).unwrap_or_else(|e| panic!("{k}: exact {e} {pr:?}"));
        let tmins = te.min_durations();
        let slow = tmins.iter().cloned().fold(0.0, f64::max);
        let t = te.duration();
        assert!(te.relaxed().iter().all(|r| !r));
        for i in 0..N {
            let (d, v0, tb) = braked(&pr, i);
            let (vf, vm, a) = (
                pr.target_velocity[i],
                pr.max_velocity[i],
                pr.max_acceleration[i],
            );
            // the common duration is reachable by every joint (oracle)
            assert!(
                reachable_in(d, v0, vf, vm, a, t - tb, 1e-9),
                "{k}/{i}: {pr:?}"
            );
            // each minimum is minimal: a little less is out of reach
            let tm = tmins[i] - tb;
            if tm > 1e-9 {
                assert!(
                    !reachable_in(d, v0, vf, vm, a, tm * (1.0 - 1e-6), 1e-12),
                    "{k}/{i} min"
                );
            }
            if let Some((lo, hi)) = te.blocked_intervals()[i] {
                let (lo, hi) = (lo - tb, hi - tb);
                if hi - lo > 1e-6 * hi {
                    assert!(
                        !reachable_in(d, v0, vf, vm, a, 0.5 * (lo + hi), 1e-12),
                        "{k}/{i} blk"
                    );
                }
                assert!(reachable_in(d, v0, vf, vm, a, lo, 1e-9), "{k}/{i} lo");
                assert!(reachable_in(d, v0, vf, vm, a, hi, 1e-9), "{k}/{i} hi");
            }
        }
        // the duration is the slowest minimum or the end of a blocked interval
        if t > slow {
            blocked_pushed += 1;
            let hit = te
                .blocked_intervals()
                .iter()
                .flatten()
                .any(|&(_, hi)| hi == t);
            assert!(hit, "{k}: duration {t} neither minimum nor interval end");
        }
        assert!(t >= slow);
        let tp = plan(&pr, &paper).unwrap_or_else(|e| panic!("{k}: paper failed {e:?} {pr:?}"));
        check_trajectory(&tp, &pr).unwrap_or_else(|e| panic!("{k}: paper {e} {pr:?}"));
        if tp.extended() {
            extended += 1;
            // only when some joint cannot be at its target at the slowest minimum at all
            let impossible = (0..N).any(|i| {
                let (d, v0, tb) = braked(&pr, i);
                let (lo, hi) = plan_check::displacement_range(
                    v0,
                    pr.max_velocity[i],
                    pr.max_acceleration[i],
                    slow - tb,
                );
                let tol = 1e-9 * (d.abs() + hi.abs() + lo.abs());
                slow < tb || d < lo - tol || d > hi + tol
            });
            assert!(impossible, "{k}: extended without need {pr:?}");
        }
        if !tp.extended() {
            assert_eq!(tp.duration(), slow, "{k}: paper not the slowest minimum");
        } else {
            assert_eq!(tp.duration(), t);
        }
        relaxed += tp.relaxed().iter().filter(|&&r| r).count();
        let fv = tp.final_velocity();
        for i in 0..N {
            let vf = pr.target_velocity[i];
            if tp.relaxed()[i] && (fv[i] * vf < 0.0 || fv[i].abs() > vf.abs()) {
                // slipping past the asked velocity is only for a target unreachable with it
                let (d, v0, tb) = braked(&pr, i);
                let (vm, a) = (pr.max_velocity[i], pr.max_acceleration[i]);
                assert!(
                    !reachable_in(d, v0, vf, vm, a, tp.duration() - tb, 1e-12),
                    "{k}/{i}"
                );
                slipped += 1;
            } else if tp.relaxed()[i] {
                // relaxed just enough: at the edge of what is reachable without reversing
                let (d, v0, tb) = braked(&pr, i);
                let a = pr.max_acceleration[i];
                let (dn, u0, w) = (d.abs(), v0 * d.signum(), fv[i].abs());
                if d != 0.0 && u0 >= 0.0 && u0 * u0 <= 2.0 * a * dn {
                    let t = tp.duration() - tb;
                    let least = least_forward(u0, w, a, t);
                    assert!(
                        (least - dn).abs() <= 1e-9 * (dn + u0 * t),
                        "{k}/{i}: {least} vs {dn}"
                    );
                    let dw = 1e-7 * (u0 + w + a * t);
                    assert!(
                        least_forward(u0, w + dw, a, t) > dn,
                        "{k}/{i}: more would do"
                    );
                    just_enough += 1;
                }
            }
        }
    }
    // the distribution does exercise blocked intervals (~0.25 % of problems, per Ruckig's notes)
    assert!(blocked_pushed > 50, "{blocked_pushed}");
    assert!(relaxed > 50, "{relaxed}");
    eprintln!("exact lengthened by a blocked interval: {blocked_pushed}; paper relaxed joints: {relaxed}; paper extended: {extended}; slipped: {slipped}; checked just enough: {just_enough}");
    assert!(just_enough > 50);
}
