//! Steps the plant of benches/plant.rs in a loop, for counting instructions per step under
//! `valgrind --tool=callgrind`, which is repeatable where wall-clock time is not. Usage:
//! `plant_count <all|no_backlash|rigid> <steps>`; run it with 0 steps too and subtract, which
//! leaves the stepping alone. Prints a checksum of the final state so that a change that
//! claims to keep the simulation can be compared bit for bit.

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig, WaterTank};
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
    let cfg = PlantConfig {
        backlash,
        medium: Some(WaterTank {
            min: [-2.0, -2.0, 0.0],
            max: [2.0, 2.0, 2.0],
            linear_drag: 5.0,
            quadratic_drag: 1.0,
        }),
        ..Default::default()
    };
    let mut plant = Plant::new(model, cfg, 1).unwrap();
    plant
        .reset(&[0.2, 0.5, -0.6, 0.3, 0.4, 0.1], &[0.0; 6])
        .unwrap();
    plant.set_brakes(false);
    plant
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("all");
    let steps: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let mut plant = match which {
        "all" => full_plant(true),
        "no_backlash" => full_plant(false),
        "rigid" => Plant::new(
            ArmModel::puma560().rigid_body_only(),
            PlantConfig::rigid_body(),
            1,
        )
        .unwrap(),
        _ => panic!("which: all | no_backlash | rigid"),
    };
    let start = *plant.state();
    let rigid = which == "rigid";
    let mut sum = 0u64;
    for k in 1..=steps {
        let t = (k % 4000) as f64 * 1e-3;
        let s = (std::f64::consts::TAU * t).sin();
        let cmd = [
            40.0 * s,
            45.0 + 30.0 * s,
            8.0 * s,
            3.0 * s,
            -3.0 * s,
            2.0 * s,
        ];
        if k % 4000 == 0 || (rigid && k % 200 == 0) {
            plant.reset(&start.position[..6], &[0.0; 6]).unwrap();
            plant.set_brakes(false);
        }
        plant.step(black_box(&cmd)).unwrap();
        let m = black_box(plant.measure());
        for i in 0..6 {
            sum = sum.rotate_left(5)
                ^ m.position[i].to_bits()
                ^ m.velocity[i].to_bits().rotate_left(17);
            sum = sum.rotate_left(3)
                ^ plant.state().position[i].to_bits()
                ^ plant.state().motor_velocity[i].to_bits();
        }
    }
    println!("{which} {steps} steps: checksum {sum:016x}");
}
