//! Example 11: the simulated plant. The brakes of a loaded PUMA 560 release under a weak
//! velocity servo with no gravity model; the upper arm falls until the servo's integral
//! catches it — the behaviour the paper describes at the start of every move.
//! `brake_release.png` draws joint 1's angle as it falls and is caught.
//!
//! `cargo run -p armctl --example 11_brake_release [DIR]`

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

pub struct Report {
    /// Joint 1's angle a tick (t s, rad).
    pub q1: Vec<(f64, f64)>,
    /// How far it fell below its start (rad).
    pub fell: f64,
    /// Its true speed at the end (rad/s).
    pub final_speed: f64,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let mut plant = Plant::new(ArmModel::puma560(), PlantConfig::default(), 1)?;
    plant.reset(&[0.0, 0.3, -1.2, 0.0, 0.4, 0.0], &[0.0; 6])?;
    plant.set_payload(Payload::from_components(
        4.5,
        [0.0, 0.0, 0.05],
        [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
    ))?;
    plant.set_brakes(false);
    let start = plant.state().position[1];
    let (kp, ki) = (150.0, 3000.0);
    let mut integral = [0.0; 6];
    let mut lowest = start;
    let mut q1 = vec![(0.0, start)];
    for tick in 0..1500 {
        let m = plant.measure();
        let mut torque = [0.0; 6];
        for j in 0..6 {
            // Hold still: velocity error integrated once (position) and twice.
            integral[j] += -m.velocity[j] * 1e-3;
            torque[j] = kp * (-m.velocity[j]) + ki * integral[j];
        }
        plant.step(&torque)?;
        lowest = lowest.min(plant.state().position[1]);
        q1.push((plant.state().time, plant.state().position[1]));
        if tick % 250 == 0 {
            println!(
                "t = {:.3} s  joint 1 at {:+.4} rad, measured speed {:+.4} rad/s",
                plant.state().time,
                plant.state().position[1],
                m.velocity[1]
            );
        }
    }
    let fell = start - lowest;
    let final_speed = plant.state().velocity[1];
    println!("joint 1 fell {fell:.4} rad before the servo caught it; its speed at the end {final_speed:+.5} rad/s");
    let figure = out.join("brake_release.png");
    figure::lines(
        &figure,
        "PUMA 560 with 4.5 kg: brakes released under a weak servo",
        "t (s)",
        "joint 1 angle (rad)",
        &[("joint 1".into(), q1.clone())],
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        q1,
        fell,
        final_speed,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
