//! 100,000 random 6-joint problems of Ruckig's benchmark distribution, both synchronisation
//! policies: every plan checked independently, no failures.
#![allow(clippy::needless_range_loop)]

use armctl_support::plan_check;
use armctl_support::ruckig_distribution;

use armctl::plan::{plan, PlanOptions, Problem, Synchronization};
use plan_check::{check_trajectory, least_forward, reachable_in};
use rand::rngs::StdRng;
use rand::SeedableRng;
use ruckig_distribution::ruckig_problem;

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
    let mut nearest = 0;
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
            if !tp.relaxed()[i] {
                continue;
            }
            // every relaxed joint gave up just enough (oracles independent of the planner)
            let vf = pr.target_velocity[i];
            let (d, v0, tb) = braked(&pr, i);
            let (vm, a) = (pr.max_velocity[i], pr.max_acceleration[i]);
            let t = tp.duration() - tb;
            // in the frame of travel, after the brake a start velocity pointing away forces
            let dir = if d != 0.0 { d.signum() } else { -v0.signum() };
            let (mut dn, mut u0, mut tf) = (dir * d, dir * v0, t);
            if u0 < 0.0 {
                dn += 0.5 * u0 * u0 / a;
                tf -= -u0 / a;
                u0 = 0.0;
            }
            let (uf, w) = (dir * vf, dir * fv[i]);
            if dn >= 0.0 && u0 * u0 <= 2.0 * a * dn {
                // it can stop short of its target: the highest final velocity up to the asked one
                // with which it arrives without reversing, at the edge of the forward reach
                let least = least_forward(u0, w, a, tf);
                assert!(
                    (0.0..=uf).contains(&w) && (least - dn).abs() <= 1e-9 * (dn + u0 * tf),
                    "{k}/{i}: w {w}, least {least} vs {dn}"
                );
                let dw = 1e-7 * (u0 + w + a * tf);
                assert!(
                    least_forward(u0, w + dw, a, tf) > dn,
                    "{k}/{i}: more would do"
                );
                just_enough += 1;
            } else {
                // the overshoot is forced: the reachable final velocity nearest the asked one,
                // whatever its sign (any profile, reversals included)
                assert!(
                    reachable_in(d, v0, fv[i], vm, a, t, 1e-9),
                    "{k}/{i}: {} not reachable",
                    fv[i]
                );
                let toward = (vf - fv[i]).signum();
                let nearer = fv[i] + toward * 1e-6 * (vm + a * t);
                assert!(
                    (nearer - fv[i]).abs() > (vf - fv[i]).abs()
                        || !reachable_in(d, v0, nearer, vm, a, t, 1e-12),
                    "{k}/{i}: {nearer} nearer {vf} is reachable, planned {}",
                    fv[i]
                );
                nearest += 1;
            }
        }
    }
    // the distribution does exercise blocked intervals (~0.25 % of problems, per Ruckig's notes)
    assert!(blocked_pushed > 50, "{blocked_pushed}");
    assert!(relaxed > 50, "{relaxed}");
    eprintln!("exact lengthened by a blocked interval: {blocked_pushed}; paper relaxed joints: {relaxed}; paper extended: {extended}; relaxed within reach: {just_enough}; forced overshoot, nearest reachable: {nearest}");
    assert_eq!(
        just_enough + nearest,
        relaxed,
        "every relaxed joint is checked"
    );
    assert!(just_enough > 50 && nearest > 5);
}
