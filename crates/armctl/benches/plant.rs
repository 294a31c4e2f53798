//! One control period of the plant, PUMA 560 with every effect on (backlash, stiction, brakes
//! released, noisy quantised sensors, payload, the arm in a water tank), and the same without
//! backlash (no sub-steps) and as rigid body alone.

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig, WaterTank};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn full_plant(backlash: bool) -> Plant {
    let mut model = ArmModel::puma560();
    model.set_backlash(0.003).unwrap();
    model
        .set_payload(Payload::from_components(
            5.0,
            [0.0, 0.0, 0.05],
            [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut cfg = PlantConfig::default();
    cfg.backlash = backlash;
    cfg.medium = Some(WaterTank {
        min: [-2.0, -2.0, 0.0],
        max: [2.0, 2.0, 2.0],
        linear_drag: 5.0,
        quadratic_drag: 1.0,
    });
    let mut plant = Plant::new(model, cfg, 1).unwrap();
    plant
        .reset(&[0.2, 0.5, -0.6, 0.3, 0.4, 0.1], &[0.0; 6])
        .unwrap();
    plant.set_brakes(false);
    plant
}

fn bench(c: &mut Criterion) {
    // A command that keeps every joint moving and reversing, so friction and backlash work.
    let cmd_at = |k: u64| {
        let t = (k % 4000) as f64 * 1e-3;
        let s = (std::f64::consts::TAU * t).sin();
        [
            40.0 * s,
            45.0 + 30.0 * s,
            8.0 * s,
            3.0 * s,
            -3.0 * s,
            2.0 * s,
        ]
    };
    for (name, mut plant) in [
        ("plant_step_all_effects", full_plant(true)),
        ("plant_step_all_effects_no_backlash", full_plant(false)),
        (
            "plant_step_rigid_body",
            Plant::new(
                ArmModel::puma560().rigid_body_only(),
                PlantConfig::rigid_body(),
                1,
            )
            .unwrap(),
        ),
    ] {
        let start = *plant.state();
        let mut k = 0u64;
        c.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                // The rigid body alone has no limits: restart it before it spins up too far.
                if k % 4000 == 0 || (name == "plant_step_rigid_body" && k % 200 == 0) {
                    plant.reset(&start.position[..6], &[0.0; 6]).unwrap();
                    plant.set_brakes(false);
                }
                plant.step(black_box(&cmd_at(k))).unwrap();
                black_box(plant.measure())
            })
        });
    }
}

/// The rigid-body terms the plant evaluates once per period (mass matrix and bias), for scale.
fn bench_terms(c: &mut Criterion) {
    let mut model = ArmModel::puma560();
    model
        .set_payload(Payload::from_components(
            5.0,
            [0.0, 0.0, 0.05],
            [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let q = [0.2, 0.5, -0.6, 0.3, 0.4, 0.1];
    let qd = [0.1, -0.2, 0.3, 0.5, -0.4, 0.6];
    let mut m = [0.0; 36];
    let mut h = [0.0; 6];
    c.bench_function("rigid_body_terms_mass_matrix_and_bias", |b| {
        b.iter(|| {
            armctl::arm::dynamics::mass_matrix(&model, black_box(&q), &mut m).unwrap();
            armctl::arm::dynamics::inverse_dynamics(&model, black_box(&q), &qd, &[0.0; 6], &mut h)
                .unwrap();
            black_box((m[7], h[1]))
        })
    });
}

criterion_group!(benches, bench, bench_terms);
criterion_main!(benches);
