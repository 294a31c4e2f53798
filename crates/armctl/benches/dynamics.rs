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
        b.iter(|| {
            inverse_dynamics(
                &model,
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
                &mut out,
            )
            .unwrap()
        })
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| mass_matrix(&model, black_box(&q), &mut m).unwrap())
    });
    g.bench_function("gravity", |b| {
        b.iter(|| gravity(&model, black_box(&q), &mut out).unwrap())
    });
    g.bench_function("coriolis", |b| {
        b.iter(|| coriolis(&model, black_box(&q), black_box(&qd), &mut out).unwrap())
    });
    g.bench_function("forward_dynamics_aba", |b| {
        b.iter(|| {
            forward_dynamics_aba(
                &model,
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
                &mut out,
            )
            .unwrap()
        })
    });
    g.bench_function("forward_dynamics_cholesky", |b| {
        b.iter(|| {
            forward_dynamics_cholesky(
                &model,
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
                &mut out,
            )
            .unwrap()
        })
    });
    g.bench_function("forward_dynamics_with_armature_aba", |b| {
        b.iter(|| {
            forward_dynamics_aba_with_armature(
                &model,
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
                &armature,
                &mut out,
            )
            .unwrap()
        })
    });
    g.bench_function("forward_dynamics_with_armature_cholesky", |b| {
        b.iter(|| {
            forward_dynamics_cholesky_with_armature(
                &model,
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
                &armature,
                &mut out,
            )
            .unwrap()
        })
    });
    g.finish();
}

/// ABA against the Cholesky route, interleaved in blocks so that both see the same machine
/// load (a shared machine's load drifts between criterion's separate runs): prints the median
/// per-call time of each over the blocks and their ratio.
fn interleaved(_c: &mut Criterion) {
    let model = ArmModel::puma560();
    let mut states = Vec::new();
    let mut x = 0.3f64;
    for _ in 0..64 {
        let mut s = [[0.0; 6]; 3];
        for v in s.iter_mut().flatten() {
            x = (x * 3.7 + 0.61).fract();
            *v = 4.0 * x - 2.0;
        }
        states.push(s);
    }
    let armature = [0.78, 2.32, 0.58, 0.19, 0.17, 0.19];
    let mut out = [0.0; 6];
    type Fd =
        fn(&ArmModel, &[f64], &[f64], &[f64], &[f64], &mut [f64]) -> Result<(), DynamicsError>;
    let cases: [(&str, Fd, Fd); 2] = [
        (
            "rigid",
            |m, q, v, t, _, o| forward_dynamics_aba(m, q, v, t, o),
            |m, q, v, t, _, o| forward_dynamics_cholesky(m, q, v, t, o),
        ),
        (
            "with armature",
            forward_dynamics_aba_with_armature,
            forward_dynamics_with_armature,
        ),
    ];
    for (name, aba, chol) in cases {
        let (mut ta, mut tc) = (Vec::new(), Vec::new());
        for block in 0..400 {
            for (f, times) in [(aba, &mut ta), (chol, &mut tc)] {
                let t0 = std::time::Instant::now();
                for s in &states {
                    f(
                        &model,
                        black_box(&s[0]),
                        black_box(&s[1]),
                        black_box(&s[2]),
                        &armature,
                        &mut out,
                    )
                    .unwrap();
                }
                if block >= 20 {
                    times.push(t0.elapsed().as_secs_f64() / states.len() as f64);
                }
            }
        }
        ta.sort_by(f64::total_cmp);
        tc.sort_by(f64::total_cmp);
        let (a, c) = (ta[ta.len() / 2] * 1e9, tc[tc.len() / 2] * 1e9);
        println!("forward dynamics ({name}), interleaved medians: ABA {a:.0} ns, Cholesky {c:.0} ns, ABA/Cholesky {:.2}", a / c);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench, interleaved
}
criterion_main!(benches);
