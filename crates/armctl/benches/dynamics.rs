//! Per-call time of the rigid-body dynamics of the PUMA 560 (six joints), including argument
//! checks: inverse dynamics, mass matrix, gravity, Coriolis, and forward dynamics by the
//! articulated-body algorithm against the Cholesky solve of the mass matrix.

use armctl::arm::dynamics::*;
use armctl::arm::ArmModel;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = ArmModel::puma560();
    let q = [0.1, 0.7, -2.0, 0.3, 0.5, -0.4];
    let qd = [0.5, -0.2, 0.3, 1.0, -1.5, 2.0];
    let qdd = [1.0, 2.0, -1.0, 0.5, 0.0, 3.0];
    let tau = [10.0, 40.0, 5.0, 0.5, 0.3, 0.1];
    let armature = [0.78, 2.32, 0.58, 0.19, 0.17, 0.19];
    let mut out = [0.0; 6];
    let mut m = [0.0; 36];
    let mut g = c.benchmark_group("puma560");
    g.bench_function("inverse_dynamics", |b| {
        b.iter(|| inverse_dynamics(&model, black_box(&q), black_box(&qd), black_box(&qdd), &mut out).unwrap())
    });
    g.bench_function("mass_matrix", |b| b.iter(|| mass_matrix(&model, black_box(&q), &mut m).unwrap()));
    g.bench_function("gravity", |b| b.iter(|| gravity(&model, black_box(&q), &mut out).unwrap()));
    g.bench_function("coriolis", |b| b.iter(|| coriolis(&model, black_box(&q), black_box(&qd), &mut out).unwrap()));
    g.bench_function("forward_dynamics_aba", |b| {
        b.iter(|| forward_dynamics_aba(&model, black_box(&q), black_box(&qd), black_box(&tau), &mut out).unwrap())
    });
    g.bench_function("forward_dynamics_cholesky", |b| {
        b.iter(|| forward_dynamics_cholesky(&model, black_box(&q), black_box(&qd), black_box(&tau), &mut out).unwrap())
    });
    g.bench_function("forward_dynamics_with_armature_aba", |b| {
        b.iter(|| forward_dynamics_with_armature(&model, black_box(&q), black_box(&qd), black_box(&tau), &armature, &mut out).unwrap())
    });
    g.bench_function("forward_dynamics_with_armature_cholesky", |b| {
        b.iter(|| {
            forward_dynamics_cholesky_with_armature(&model, black_box(&q), black_box(&qd), black_box(&tau), &armature, &mut out).unwrap()
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
