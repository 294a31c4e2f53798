//! Time of `plan` for 1, 3, 6 and 7 joints on Ruckig's benchmark distribution (problems drawn
//! beforehand; each iteration plans the next one, cycling through 4096), and for 6 joints the
//! same problems through a Rust port of Ruckig (`rsruckig`, second order: no jerk limit, `Time`
//! synchronisation) in the same run, for the ratio. Both sides compute the whole trajectory
//! into memory that exists beforehand (`calculate` into a `Trajectory`; `plan_into`), and
//! armctl's `plan` also by value. `exact_per_direction`/`paper_per_direction` (6 joints): the
//! per-direction variant of the distribution (lower limits drawn apart from the upper ones).

use armctl::plan::{
    plan, plan_any_dof, plan_into, AnyDofProblem, PlanOptions, Problem, Synchronization, Trajectory,
};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::hint::black_box;

use armctl_support::ruckig_distribution;
use ruckig_distribution::{ruckig_problem, ruckig_problem_per_direction};

fn problems<const N: usize>(count: usize) -> Vec<Problem<N>> {
    let mut rng = StdRng::seed_from_u64(42);
    (0..count).map(|_| ruckig_problem(&mut rng)).collect()
}

fn bench_n<const N: usize>(c: &mut Criterion) {
    let probs = problems::<N>(4096);
    let mut group = c.benchmark_group("plan");
    for (name, synchronization) in [
        ("exact", Synchronization::Exact),
        ("paper", Synchronization::Paper),
    ] {
        let o = PlanOptions {
            synchronization,
            reject_illogical: false,
            ..Default::default()
        };
        let mut k = 0;
        group.bench_function(BenchmarkId::new(name, N), |b| {
            b.iter(|| {
                k = (k + 1) & 4095;
                black_box(plan(black_box(&probs[k]), &o)).ok()
            })
        });
    }
    let o = PlanOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        ..Default::default()
    };
    let mut out = Trajectory::<N>::default();
    let mut k = 0;
    group.bench_function(BenchmarkId::new("exact_into", N), |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(plan_into(black_box(&probs[k]), &o, &mut out)).ok()
        })
    });
    if N == 6 {
        // the run-time joint-count entry on the same problems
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
        let mut k = 0;
        group.bench_function(BenchmarkId::new("exact_any_dof", N), |b| {
            b.iter(|| {
                k = (k + 1) & 4095;
                black_box(plan_any_dof(black_box(&dyns[k]), &o)).ok()
            })
        });
    }
    group.finish();
}

/// The same 6-joint problems through rsruckig: `Ruckig::calculate` into a `Trajectory` made
/// beforehand, max_jerk left infinite (second order).
fn bench_rsruckig(c: &mut Criterion) {
    use rsruckig::prelude::{
        IgnoreErrorHandler, InputParameter, Ruckig, Trajectory as RTrajectory,
    };
    const N: usize = 6;
    let probs = problems::<N>(4096);
    let inputs: Vec<InputParameter<N>> = probs
        .iter()
        .map(|p| {
            let mut inp = InputParameter::<N>::new(None);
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
            }
            inp
        })
        .collect();
    let mut otg = Ruckig::<N, IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = RTrajectory::<N>::new(None);
    // the same durations as armctl's Exact policy (Ruckig's Time synchronisation), checked once
    let o = PlanOptions {
        synchronization: Synchronization::Exact,
        reject_illogical: false,
        ..Default::default()
    };
    let (mut agree, mut failed) = (0, 0);
    for (p, inp) in probs.iter().zip(&inputs) {
        match otg.calculate(inp, &mut traj) {
            Ok(_) => {
                let t = plan(p, &o).expect("armctl plans every problem").duration();
                if (traj.get_duration() - t).abs() <= 1e-9 * t.max(1e-300) {
                    agree += 1;
                }
            }
            Err(_) => failed += 1,
        }
    }
    eprintln!(
        "rsruckig: {agree} of 4096 durations equal armctl's exact ones to 1e-9, {failed} failed"
    );
    let mut group = c.benchmark_group("plan");
    let mut k = 0;
    group.bench_function(BenchmarkId::new("rsruckig", N), |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(otg.calculate(black_box(&inputs[k]), &mut traj)).ok()
        })
    });
    group.finish();
}

/// 6 joints with per-direction limits, both policies.
fn bench_per_direction(c: &mut Criterion) {
    const N: usize = 6;
    let mut rng = StdRng::seed_from_u64(42);
    let probs: Vec<Problem<N>> = (0..4096)
        .map(|_| ruckig_problem_per_direction(&mut rng))
        .collect();
    let mut group = c.benchmark_group("plan");
    for (name, synchronization) in [
        ("exact_per_direction", Synchronization::Exact),
        ("paper_per_direction", Synchronization::Paper),
    ] {
        let o = PlanOptions {
            synchronization,
            reject_illogical: false,
            ..Default::default()
        };
        let mut k = 0;
        group.bench_function(BenchmarkId::new(name, N), |b| {
            b.iter(|| {
                k = (k + 1) & 4095;
                black_box(plan(black_box(&probs[k]), &o)).ok()
            })
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_n::<1>(c);
    bench_n::<3>(c);
    bench_n::<6>(c);
    bench_n::<7>(c);
    bench_rsruckig(c);
    bench_per_direction(c);
}

criterion_group! {
    name = plan_benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = benches
}
criterion_main!(plan_benches);
