//! Measures waypoint plans on random problems: Ruckig's benchmark distribution for the start,
//! target and limits (crates/armctl-support/src/ruckig_distribution.rs), 2–5 waypoints with positions
//! N(0, 4) rad, for 1, 3, 6 and 7 joints. For each joint count it prints the median planning
//! time per call, the fraction of the total time saved against stopping at every waypoint
//! (median), and the gap to an independent random-restart search over the pass-through
//! velocities (a (1+1) evolution strategy from random starts, scored with the single-move
//! planner; gap = (ours − search) / search: negative where ours is shorter).
//!
//! Usage: `cargo run --release -p armctl --example waypoint_bench [problems per joint count]`
//! (default 200); with `WAYPOINT_DEBUG` set it prints each problem where the search beat the
//! planner by more than 0.1 %.
#![allow(clippy::needless_range_loop)]

use armctl::plan::{
    plan_any_dof, plan_waypoints, AnyDofProblem, PlanOptions, Problem, Synchronization, Waypoint,
    WaypointOptions, WaypointProblem, WaypointTrajectory,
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

fn section_time(
    p: &AnyDofProblem,
    from: &[f64; MAX_DOF],
    v_in: &[f64; MAX_DOF],
    to: &[f64; MAX_DOF],
    v_out: &[f64; MAX_DOF],
) -> f64 {
    let mut s = *p;
    s.position = *from;
    s.velocity = *v_in;
    s.target_position = *to;
    s.target_velocity = *v_out;
    let o = PlanOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        ..Default::default()
    };
    plan_any_dof(&s, &o).map_or(f64::INFINITY, |t| t.duration())
}

fn chain_time(p: &AnyDofProblem, wps: &[Waypoint], vel: &[[f64; MAX_DOF]]) -> f64 {
    let mut pts = vec![p.position];
    let mut vs = vec![p.velocity];
    for (w, v) in wps.iter().zip(vel) {
        pts.push(w.position);
        vs.push(*v);
    }
    pts.push(p.target_position);
    vs.push(p.target_velocity);
    (0..pts.len() - 1)
        .map(|k| section_time(p, &pts[k], &vs[k], &pts[k + 1], &vs[k + 1]))
        .sum()
}

/// Random restarts of a (1+1) evolution strategy over all pass-through velocities.
fn search(
    p: &AnyDofProblem,
    wps: &[Waypoint],
    rng: &mut StdRng,
    restarts: usize,
    steps: usize,
) -> (f64, Vec<[f64; MAX_DOF]>) {
    let n = p.dof;
    let gauss = Normal::new(0.0, 1.0).unwrap();
    let mut best = f64::INFINITY;
    let mut bestv = vec![];
    for r in 0..restarts {
        let mut vel = vec![[0.0; MAX_DOF]; wps.len()];
        if r > 0 {
            for v in vel.iter_mut() {
                for j in 0..n {
                    v[j] = rng.random_range(-p.max_velocity[j]..p.max_velocity[j]);
                }
            }
        }
        let mut t = chain_time(p, wps, &vel);
        let mut sigma = 0.3;
        for _ in 0..steps {
            let mut cand = vel.clone();
            let all = rng.random_bool(0.3);
            let (w0, j0) = (rng.random_range(0..wps.len()), rng.random_range(0..n));
            for (w, c) in cand.iter_mut().enumerate() {
                for j in 0..n {
                    if all || (w == w0 && j == j0) {
                        let vm = p.max_velocity[j];
                        c[j] = (c[j] + sigma * vm * gauss.sample(rng)).clamp(-vm, vm);
                    }
                }
            }
            let tc = chain_time(p, wps, &cand);
            if tc < t {
                (vel, t) = (cand, tc);
                sigma = (sigma * 1.5).min(1.0);
            } else {
                sigma = (sigma * 0.92).max(1e-6);
            }
        }
        if t < best {
            best = t;
            bestv = vel;
        }
    }
    (best, bestv)
}

fn main() {
    let count: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    println!("| joints | problems | median plan time | median evaluations | median saved vs stopping | gap to search: median | worst | search shorter by > 0.1 % |");
    println!("|---|---|---|---|---|---|---|---|");
    for n in [1usize, 3, 6, 7] {
        let mut rng = StdRng::seed_from_u64(1976 + n as u64);
        let pos = Normal::new(0.0, 4.0).unwrap();
        let (mut times, mut evals, mut saved, mut gaps) = (vec![], vec![], vec![], vec![]);
        let mut out = Box::<WaypointTrajectory>::default();
        let mut worse = 0;
        for _ in 0..count {
            let r: Problem<7> = ruckig_problem(&mut rng);
            let mut p = AnyDofProblem::new(n);
            p.position[..n].copy_from_slice(&r.position[..n]);
            p.velocity[..n].copy_from_slice(&r.velocity[..n]);
            p.target_position[..n].copy_from_slice(&r.target_position[..n]);
            p.target_velocity[..n].copy_from_slice(&r.target_velocity[..n]);
            p.max_velocity[..n].copy_from_slice(&r.max_velocity[..n]);
            p.max_acceleration[..n].copy_from_slice(&r.max_acceleration[..n]);
            let k = rng.random_range(2..=5usize);
            let wps: Vec<Waypoint> = (0..k)
                .map(|_| {
                    let v: Vec<f64> = (0..n).map(|_| pos.sample(&mut rng)).collect();
                    Waypoint::new(&v)
                })
                .collect();
            let wp = WaypointProblem {
                problem: p,
                waypoints: &wps,
            };
            let o = WaypointOptions::default();
            let reps = 5;
            let t0 = Instant::now();
            for _ in 0..reps {
                plan_waypoints(&wp, &o, &mut out).expect("plannable");
            }
            times.push(t0.elapsed().as_secs_f64() / reps as f64);
            evals.push(out.evaluations() as f64);
            let ours = out.duration();
            let stop = chain_time(&p, &wps, &vec![[0.0; MAX_DOF]; k]);
            saved.push(1.0 - ours / stop);
            let (found, fv) = search(&p, &wps, &mut rng, 6, 1500);
            let gap = (ours - found) / found;
            if std::env::var("WAYPOINT_DEBUG").is_ok() && gap > 1e-3 {
                let ov: Vec<Vec<f64>> = (0..k)
                    .map(|w| out.waypoint_velocity(w).unwrap().to_vec())
                    .collect();
                let secs: Vec<f64> = out.sections().iter().map(|s| s.duration()).collect();
                eprintln!(
                    "gap {gap:.4}: ours {ov:.3?} {secs:.3?}\n  search {:.3?}\n  {p:?} {wps:?}",
                    fv.iter().map(|v| v[..n].to_vec()).collect::<Vec<_>>()
                );
            }
            if gap > 1e-3 {
                worse += 1;
            }
            gaps.push(gap);
        }
        let worst = gaps.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "| {n} | {count} | {:.2} ms | {:.0} | {:.1} % | {:+.2} % | {:+.2} % | {worse} |",
            median(&mut times) * 1e3,
            median(&mut evals),
            median(&mut saved) * 100.0,
            median(&mut gaps) * 100.0,
            worst * 100.0
        );
    }
}
