//! Forward kinematics, Jacobian and closed-form inverse kinematics of the PUMA 560.

use armctl::arm::ik::SphericalWristIk;
use armctl::arm::{flange_pose, jacobian_into, link_poses, ArmModel};
use armctl::nalgebra::Isometry3;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn kinematics(c: &mut Criterion) {
    let m = ArmModel::puma560();
    let q = [0.3, 0.6, -1.2, 0.4, 0.7, -0.5];
    c.bench_function("puma560 flange_pose", |b| {
        b.iter(|| flange_pose(black_box(&m), black_box(&q)).unwrap())
    });
    let mut poses = [Isometry3::identity(); 6];
    c.bench_function("puma560 link_poses", |b| {
        b.iter(|| link_poses(black_box(&m), black_box(&q), &mut poses).unwrap())
    });
    let mut cols = [[0.0; 6]; 6];
    c.bench_function("puma560 jacobian_into", |b| {
        b.iter(|| jacobian_into(black_box(&m), black_box(&q), &mut cols).unwrap())
    });
    let target = flange_pose(&m, &q).unwrap();
    c.bench_function("puma560 ik closed_form (new + solve)", |b| {
        b.iter(|| {
            SphericalWristIk::new(black_box(&m))
                .unwrap()
                .solve(black_box(&target), Some(&q))
                .unwrap()
        })
    });
    let solver = SphericalWristIk::new(&m).unwrap();
    c.bench_function("puma560 ik closed_form (solve)", |b| {
        b.iter(|| solver.solve(black_box(&target), Some(&q)).unwrap())
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
