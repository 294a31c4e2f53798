//! Plans Ruckig's benchmark distribution (the one of benches/plan.rs) in a loop, for counting
//! instructions per call under `valgrind --tool=callgrind`, which is repeatable where wall-clock
//! time is not. Usage: `plan_count <joints: 1|3|6|7> <exact|paper|exact_into|exact_any_dof|
//! exact_any_dof_into> <calls>`; run it with 0 calls too and subtract, which leaves the planning
//! alone. `plan_count 0 fingerprint <problems>` prints the fingerprints the test
//! `plan_fingerprint` stores.

use armctl::plan::{
    plan, plan_any_dof, plan_any_dof_into, plan_into, AnyDofProblem, AnyDofTrajectory, PlanOptions,
    Problem, Synchronization, Trajectory,
};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::hint::black_box;

use armctl_support::plan_fingerprint;
use armctl_support::ruckig_distribution;
use ruckig_distribution::ruckig_problem;

fn problems<const N: usize>(count: usize) -> Vec<Problem<N>> {
    let mut rng = StdRng::seed_from_u64(42);
    (0..count).map(|_| ruckig_problem(&mut rng)).collect()
}

fn run<const N: usize>(mode: &str, calls: usize) {
    let probs = problems::<N>(4096);
    let o = PlanOptions {
        synchronization: if mode == "paper" {
            Synchronization::Paper
        } else {
            Synchronization::Exact
        },
        reject_illogical: false,
        ..Default::default()
    };
    let mut out = Trajectory::<N>::default();
    if mode.starts_with("exact_any_dof") {
        let dyns: Vec<AnyDofProblem> = probs
            .iter()
            .map(|p| {
                let mut d = AnyDofProblem::new(N);
                d.position[..N].copy_from_slice(&p.position);
                d.velocity[..N].copy_from_slice(&p.velocity);
                d.target_position[..N].copy_from_slice(&p.target_position);
                d.target_velocity[..N].copy_from_slice(&p.target_velocity);
                d.max_velocity[..N].copy_from_slice(&p.max_velocity);
                d.max_acceleration[..N].copy_from_slice(&p.max_acceleration);
                d
            })
            .collect();
        let mut slot = AnyDofTrajectory::default();
        for k in 0..calls {
            let d = black_box(&dyns[k & 4095]);
            if mode == "exact_any_dof_into" {
                black_box(plan_any_dof_into(d, &o, &mut slot)).ok();
            } else {
                black_box(plan_any_dof(d, &o)).ok();
            }
        }
        return;
    }
    for k in 0..calls {
        let p = black_box(&probs[k & 4095]);
        if mode == "exact_into" {
            black_box(plan_into(p, &o, &mut out)).ok();
        } else {
            black_box(plan(p, &o)).ok();
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(6);
    let mode = args.get(2).map_or("exact", String::as_str);
    let calls: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(4096);
    if mode == "fingerprint" {
        println!("{:016x?}", plan_fingerprint::fingerprints(calls));
        return;
    }
    match n {
        1 => run::<1>(mode, calls),
        3 => run::<3>(mode, calls),
        7 => run::<7>(mode, calls),
        _ => run::<6>(mode, calls),
    }
}
