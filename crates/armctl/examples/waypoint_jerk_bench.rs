#![allow(clippy::needless_range_loop)]
//! Measures third-order waypoint plans (`plan_waypoints_jerk`) on random problems: Ruckig's
//! benchmark distribution for the start and target positions and the velocity and acceleration
//! limits (crates/armctl-support/src/ruckig_distribution.rs; from rest to rest), jerk limits uniform in
//! [1, 50] rad/s³, 2–4 waypoints with positions N(0, 4) rad, for 1, 3 and 6 joints. For each
//! joint count it prints the median planning time, the median time saved against stopping at
//! every waypoint, and the gap to an independent search over the pass-through velocities and
//! accelerations (a (1+1) evolution strategy from random starts, each chain scored with the
//! single-move third-order planner; gap = (ours − search) / search: negative where ours is
//! shorter).
//!
//! Usage: `cargo run --release -p armctl --example waypoint_jerk_bench [problems per joint count]`
//! (default 20).

use armctl::plan::{
    plan_jerk_any_dof, plan_waypoints_jerk, AnyDofJerkProblem, JerkOptions, JerkWaypointProblem,
    JerkWaypointTrajectory, Problem, Synchronization, Waypoint, WaypointOptions,
};
use armctl::MAX_DOF;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::time::Instant;

use armctl_support::ruckig_distribution;
use armctl_support::stats;
use ruckig_distribution::ruckig_problem;
use stats::median;

type State = [f64; MAX_DOF];

/// The total time of the chain through `wps` with these pass-through velocities and
/// accelerations, each section planned on its own; +inf where one is refused.
fn chain_time(p: &AnyDofJerkProblem, wps: &[Waypoint], vel: &[State], acc: &[State]) -> f64 {
    let o = JerkOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        phase: false,
    };
    let mut pts = vec![(p.position, p.velocity, p.acceleration)];
    for k in 0..wps.len() {
        pts.push((wps[k].position, vel[k], acc[k]));
    }
    pts.push((p.target_position, p.target_velocity, p.target_acceleration));
    let mut total = 0.0;
    for k in 0..pts.len() - 1 {
        let mut s = *p;
        (s.position, s.velocity, s.acceleration) = pts[k];
        (s.target_position, s.target_velocity, s.target_acceleration) = pts[k + 1];
        total += plan_jerk_any_dof(&s, &o).map_or(f64::INFINITY, |t| t.duration());
    }
    total
}

/// Random restarts of a (1+1) evolution strategy over every pass-through velocity and
/// acceleration.
fn search(
    p: &AnyDofJerkProblem,
    wps: &[Waypoint],
    rng: &mut StdRng,
    restarts: usize,
    steps: usize,
) -> f64 {
    let n = p.dof;
    let gauss = Normal::new(0.0, 1.0).unwrap();
    let mut best = f64::INFINITY;
    for r in 0..restarts {
        let (mut vel, mut acc) = (
            vec![[0.0; MAX_DOF]; wps.len()],
            vec![[0.0; MAX_DOF]; wps.len()],
        );
        if r > 0 {
            for k in 0..wps.len() {
                for j in 0..n {
                    vel[k][j] = rng.random_range(-p.max_velocity[j]..p.max_velocity[j]);
                }
            }
        }
        let mut t = chain_time(p, wps, &vel, &acc);
        let mut sigma = 0.3;
        for _ in 0..steps {
            let (mut cv, mut ca) = (vel.clone(), acc.clone());
            let all = rng.random_bool(0.3);
            let (w0, j0) = (rng.random_range(0..wps.len()), rng.random_range(0..n));
            for k in 0..wps.len() {
                for j in 0..n {
                    if all || (k == w0 && j == j0) {
                        let (vm, am) = (p.max_velocity[j], p.max_acceleration[j]);
                        cv[k][j] = (cv[k][j] + sigma * vm * gauss.sample(rng)).clamp(-vm, vm);
                        ca[k][j] = (ca[k][j] + sigma * am * gauss.sample(rng)).clamp(-am, am);
                    }
                }
            }
            let tc = chain_time(p, wps, &cv, &ca);
            if tc < t {
                (vel, acc, t) = (cv, ca, tc);
                sigma = (sigma * 1.5).min(1.0);
            } else {
                sigma = (sigma * 0.92).max(1e-6);
            }
        }
        best = best.min(t);
    }
    best
}

fn main() {
    let count: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    println!("| joints | problems | median plan time | median evaluations | median saved vs stopping | gap to search: median | worst | search shorter by > 0.1 % |");
    println!("|---|---|---|---|---|---|---|---|");
    for n in [1usize, 3, 6] {
        let mut rng = StdRng::seed_from_u64(2026 + n as u64);
        let pos = Normal::new(0.0, 4.0).unwrap();
        let (mut times, mut evals, mut saved, mut gaps) = (vec![], vec![], vec![], vec![]);
        let mut out = Box::<JerkWaypointTrajectory>::default();
        let mut worse = 0;
        for _ in 0..count {
            let r: Problem<7> = ruckig_problem(&mut rng);
            let mut p = AnyDofJerkProblem::new(n);
            p.position[..n].copy_from_slice(&r.position[..n]);
            p.target_position[..n].copy_from_slice(&r.target_position[..n]);
            p.max_velocity[..n].copy_from_slice(&r.max_velocity[..n]);
            p.max_acceleration[..n].copy_from_slice(&r.max_acceleration[..n]);
            for j in 0..n {
                p.max_jerk[j] = rng.random_range(1.0..50.0);
            }
            let k = rng.random_range(2..=4usize);
            let wps: Vec<Waypoint> = (0..k)
                .map(|_| Waypoint::new(&(0..n).map(|_| pos.sample(&mut rng)).collect::<Vec<_>>()))
                .collect();
            let wp = JerkWaypointProblem {
                problem: p,
                waypoints: &wps,
            };
            let t0 = Instant::now();
            plan_waypoints_jerk(&wp, &WaypointOptions::default(), &mut out).expect("plannable");
            times.push(t0.elapsed().as_secs_f64());
            evals.push(out.evaluations() as f64);
            let ours = out.duration();
            let zero = vec![[0.0; MAX_DOF]; k];
            saved.push(1.0 - ours / chain_time(&p, &wps, &zero, &zero));
            let found = search(&p, &wps, &mut rng, 3, 600);
            let gap = (ours - found) / found;
            worse += (gap > 1e-3) as usize;
            gaps.push(gap);
        }
        let worst = gaps.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "| {n} | {count} | {:.1} ms | {:.0} | {:.1} % | {:+.2} % | {:+.2} % | {worse} |",
            median(&mut times) * 1e3,
            median(&mut evals),
            median(&mut saved) * 100.0,
            median(&mut gaps) * 100.0,
            worst * 100.0
        );
    }
}
