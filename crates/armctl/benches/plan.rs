//! Time of `plan` for 1, 3, 6 and 7 joints on Ruckig's benchmark distribution (problems drawn
//! beforehand; each iteration plans the next one, cycling through 4096).

use armctl::plan::{plan, plan_into, PlanOptions, Problem, Synchronization, Trajectory};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::hint::black_box;

#[path = "../tests/support/ruckig_distribution.rs"]
mod ruckig_distribution;
use ruckig_distribution::ruckig_problem;

fn problems<const N: usize>(count: usize) -> Vec<Problem<N>> {
    let mut rng = StdRng::seed_from_u64(42);
    (0..count).map(|_| ruckig_problem(&mut rng)).collect()
}

fn bench_n<const N: usize>(c: &mut Criterion) {
    let probs = problems::<N>(4096);
    let mut group = c.benchmark_group("plan");
    for (name, sync) in [("exact", Synchronization::Exact), ("paper", Synchronization::Paper)] {
        let o = PlanOptions {
            synchronization: sync,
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
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_n::<1>(c);
    bench_n::<3>(c);
    bench_n::<6>(c);
    bench_n::<7>(c);
}

criterion_group! {
    name = plan_benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = benches
}
criterion_main!(plan_benches);
