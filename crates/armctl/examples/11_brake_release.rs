//! Example 4: the simulated plant. The brakes of a loaded PUMA 560 release under a weak
//! velocity servo with no gravity model; the upper arm falls until the servo's integral
//! catches it — the behaviour the paper describes at the start of every move.
//!
//! `cargo run -p armctl --example 04_plant_brake_release`

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut plant = Plant::new(ArmModel::puma560(), PlantConfig::default(), 1)?;
    plant.reset(&[0.0, 0.3, -1.2, 0.0, 0.4, 0.0], &[0.0; 6])?;
    plant.set_payload(Payload::from_components(4.5, [0.0, 0.0, 0.05], [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]))?;
    plant.set_brakes(false);
    let start = plant.state().q[1];
    let (kp, ki) = (150.0, 3000.0);
    let mut integral = [0.0; 6];
    let mut lowest = start;
    for tick in 0..1500 {
        let m = plant.measure();
        let mut torque = [0.0; 6];
        for j in 0..6 {
            // Hold still: velocity error integrated once (position) and twice.
            integral[j] += -m.velocity[j] * 1e-3;
            torque[j] = kp * (-m.velocity[j]) + ki * integral[j];
        }
        plant.step(&torque)?;
        lowest = lowest.min(plant.state().q[1]);
        if tick % 250 == 0 {
            println!("t = {:.3} s  joint 2 at {:+.4} rad, measured speed {:+.4} rad/s", plant.state().time, plant.state().q[1], m.velocity[1]);
        }
    }
    println!("joint 2 fell {:.4} rad before the servo caught it", start - lowest);
    Ok(())
}
