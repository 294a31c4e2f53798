//! Third-order waypoint plans checked from the outside: every section's profiles by the
//! independent third-order checker (`armctl_support::jerk_check`), the passage of every waypoint at
//! its section boundary, the continuity of position, velocity and acceleration across the
//! boundaries, the final state; against stopping at each waypoint and against passing with the
//! chosen velocities but no acceleration (each recomputed here with the single-move planner);
//! and bad input.
#![allow(
    clippy::needless_range_loop,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::nonminimal_bool
)]

use armctl::plan::{
    plan_jerk_any_dof, plan_waypoints_jerk, AnyDofJerkProblem, JerkOptions, JerkWaypointProblem,
    JerkWaypointTrajectory, PlanError, Synchronization, Waypoint, WaypointOptions,
};
use armctl::MAX_DOF;
use armctl_support::jerk_check;
use armctl_support::joint_case;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// A problem of `n` joints from rest to rest through `w` waypoints, positions N(0, 2²)-ish
/// (uniform in ±3 rad), limits uniform in [0.5, 5] rad/s, [0.5, 10] rad/s², [1, 50] rad/s³.
fn draw(rng: &mut StdRng, n: usize, w: usize) -> (AnyDofJerkProblem, Vec<Waypoint>) {
    let mut p = AnyDofJerkProblem::new(n);
    for j in 0..n {
        p.position[j] = rng.random_range(-3.0..3.0);
        p.target_position[j] = rng.random_range(-3.0..3.0);
        p.max_velocity[j] = rng.random_range(0.5..5.0);
        p.max_acceleration[j] = rng.random_range(0.5..10.0);
        p.max_jerk[j] = rng.random_range(1.0..50.0);
    }
    let wps = (0..w)
        .map(|_| {
            Waypoint::new(
                &(0..n)
                    .map(|_| rng.random_range(-3.0..3.0))
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    (p, wps)
}

fn plan(p: &AnyDofJerkProblem, wps: &[Waypoint]) -> Result<Box<JerkWaypointTrajectory>, PlanError> {
    let mut out = Box::<JerkWaypointTrajectory>::default();
    plan_waypoints_jerk(
        &JerkWaypointProblem {
            problem: *p,
            waypoints: wps,
        },
        &WaypointOptions::default(),
        &mut out,
    )?;
    Ok(out)
}

/// The chain's total time with the given pass-through velocities and accelerations, each
/// section planned on its own (exact, illogical calls planned); +inf where one is refused.
fn chain_time(
    p: &AnyDofJerkProblem,
    wps: &[Waypoint],
    vel: &[[f64; MAX_DOF]],
    acc: &[[f64; MAX_DOF]],
) -> f64 {
    let n = p.dof;
    let mut pts = vec![(p.position, p.velocity, p.acceleration)];
    for k in 0..wps.len() {
        pts.push((wps[k].position, vel[k], acc[k]));
    }
    pts.push((p.target_position, p.target_velocity, p.target_acceleration));
    let o = JerkOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        phase: false,
    };
    let mut total = 0.0;
    for k in 0..pts.len() - 1 {
        let mut s = *p;
        for j in 0..n {
            (s.position[j], s.velocity[j], s.acceleration[j]) =
                (pts[k].0[j], pts[k].1[j], pts[k].2[j]);
            (
                s.target_position[j],
                s.target_velocity[j],
                s.target_acceleration[j],
            ) = (pts[k + 1].0[j], pts[k + 1].1[j], pts[k + 1].2[j]);
        }
        total += plan_jerk_any_dof(&s, &o).map_or(f64::INFINITY, |t| t.duration());
    }
    total
}

/// 60 problems of 1–4 joints through 1–4 waypoints. Catches a section planned from another
/// state than the one the last ended in (an acceleration or velocity step at a boundary), a
/// waypoint passed off its position or not at the boundary, limits broken inside a section
/// (the checker), a total longer than stopping at each waypoint, and an acceleration search
/// that makes things worse than passing with none.
#[test]
fn third_order_waypoint_plans_pass_every_waypoint_smoothly_within_the_limits() {
    let mut rng = StdRng::seed_from_u64(44);
    let (mut saved, mut from_acc, mut count) = (Vec::new(), 0, 0);
    for case in 0..60 {
        let n = 1 + case % 4;
        let w = 1 + (case / 4) % 4;
        let (p, wps) = draw(&mut rng, n, w);
        let tr = plan(&p, &wps).unwrap_or_else(|e| panic!("#{case}: {e}"));
        assert_eq!(tr.waypoint_count(), w);
        let vel: Vec<[f64; MAX_DOF]> = (0..w)
            .map(|k| {
                let mut a = [0.0; MAX_DOF];
                a[..n].copy_from_slice(tr.waypoint_velocity(k).unwrap());
                a
            })
            .collect();
        let acc: Vec<[f64; MAX_DOF]> = (0..w)
            .map(|k| {
                let mut a = [0.0; MAX_DOF];
                a[..n].copy_from_slice(tr.waypoint_acceleration(k).unwrap());
                a
            })
            .collect();
        // each section by the independent checker, from the state the last one ended in
        for (k, sec) in tr.sections().iter().enumerate() {
            let mut s = p;
            let (from, to) = (
                if k == 0 {
                    p.position
                } else {
                    wps[k - 1].position
                },
                if k == w {
                    p.target_position
                } else {
                    wps[k].position
                },
            );
            for j in 0..n {
                s.position[j] = from[j];
                s.target_position[j] = to[j];
                (s.velocity[j], s.acceleration[j]) = if k == 0 {
                    (p.velocity[j], p.acceleration[j])
                } else {
                    (vel[k - 1][j], acc[k - 1][j])
                };
                (s.target_velocity[j], s.target_acceleration[j]) = if k == w {
                    (p.target_velocity[j], p.target_acceleration[j])
                } else {
                    (vel[k][j], acc[k][j])
                };
            }
            for j in 0..n {
                let c = joint_case!(s, j);
                jerk_check::check_joint(j, &c, sec.profile(j).unwrap(), false, sec.duration())
                    .unwrap_or_else(|e| panic!("#{case} section {k}: {e}"));
            }
        }
        // passage and continuity at every boundary, sampled across it
        for k in 0..w {
            let t = tr.waypoint_time(k).unwrap();
            let (mut before, mut at, mut after) = (
                [Default::default(); MAX_DOF],
                [Default::default(); MAX_DOF],
                [Default::default(); MAX_DOF],
            );
            tr.at_into(t - 1e-9, &mut before);
            tr.at_into(t, &mut at);
            tr.at_into(t + 1e-9, &mut after);
            for j in 0..n {
                let scale = 1.0 + p.max_velocity[j];
                assert!(
                    (at[j].position - wps[k].position[j]).abs()
                        < 1e-9 * (1.0 + wps[k].position[j].abs()),
                    "#{case} waypoint {k} joint {j}: at {}",
                    at[j].position
                );
                for (x, y) in [(before[j], at[j]), (at[j], after[j])] {
                    assert!(
                        (x.position - y.position).abs() < 1e-8 * scale,
                        "#{case} waypoint {k} joint {j}: position jumps"
                    );
                    assert!(
                        (x.velocity - y.velocity).abs() < 1e-6 * scale,
                        "#{case} waypoint {k} joint {j}: velocity jumps {} {}",
                        x.velocity,
                        y.velocity
                    );
                    assert!(
                        (x.acceleration - y.acceleration).abs()
                            < 1e-6 * (1.0 + p.max_acceleration[j]),
                        "#{case} waypoint {k} joint {j}: acceleration jumps {} {}",
                        x.acceleration,
                        y.acceleration
                    );
                }
            }
        }
        let mut end = [Default::default(); MAX_DOF];
        tr.at_into(tr.duration(), &mut end);
        for j in 0..n {
            assert!(
                (end[j].position - p.target_position[j]).abs()
                    < 1e-9 * (1.0 + p.target_position[j].abs())
            );
        }
        // against the chain recomputed here: the same total, no longer than stopping at each
        // waypoint, no longer than passing with these velocities and no acceleration
        let ours = chain_time(&p, &wps, &vel, &acc);
        assert!(
            (ours - tr.duration()).abs() <= 1e-9 * ours,
            "#{case}: {ours} recomputed, {} planned",
            tr.duration()
        );
        let zero = vec![[0.0; MAX_DOF]; w];
        let stop = chain_time(&p, &wps, &zero, &zero);
        let no_acc = chain_time(&p, &wps, &vel, &zero);
        assert!(
            tr.duration() <= stop * (1.0 + 1e-12),
            "#{case}: {} against stopping {stop}",
            tr.duration()
        );
        assert!(
            tr.duration() <= no_acc * (1.0 + 1e-12),
            "#{case}: {} against no acceleration {no_acc}",
            tr.duration()
        );
        saved.push(1.0 - tr.duration() / stop);
        from_acc += (tr.duration() < no_acc * (1.0 - 1e-6)) as usize;
        count += 1;
    }
    saved.sort_by(f64::total_cmp);
    eprintln!("third-order waypoints: {count} problems, median time saved against stopping {:.1} %, {from_acc} shortened by their pass-through accelerations", 100.0 * saved[count / 2]);
    assert!(
        saved[count / 2] > 0.05,
        "the median saving against stopping is only {}",
        saved[count / 2]
    );
    assert!(
        from_acc > 0,
        "no plan gained from a pass-through acceleration"
    );
}

/// A waypoint outside the position bounds, or with a NaN, is refused naming the waypoint and
/// the joint; nothing is planned (catches the third-order path skipping the checks).
#[test]
fn third_order_waypoints_refuse_bad_waypoints() {
    let mut rng = StdRng::seed_from_u64(45);
    let (mut p, mut wps) = draw(&mut rng, 2, 2);
    p.min_position[1] = -4.0;
    p.max_position[1] = 4.0;
    wps[1].position[1] = 5.0;
    assert!(matches!(
        plan(&p, &wps),
        Err(PlanError::WaypointOutOfRange {
            joint: 1,
            waypoint: 1,
            quantity: "position",
            ..
        })
    ));
    wps[1].position[1] = 0.0;
    wps[0].position[0] = f64::NAN;
    assert!(matches!(
        plan(&p, &wps),
        Err(PlanError::WaypointNotFinite {
            joint: 0,
            waypoint: 0,
            ..
        })
    ));
    p.max_jerk[0] = 0.0;
    wps[0].position[0] = 0.0;
    assert!(matches!(
        plan(&p, &wps),
        Err(PlanError::NonPositiveLimit {
            joint: 0,
            quantity: "max_jerk",
            ..
        })
    ));
}
