//! Example 7: the water tank. The same move of the VIC-ARM carrying 1.2 kg, once in air and once
//! with the arm in a tank of water (`armctl::experiment::compare::water_tank`: linear and
//! quadratic drag on every link inside the box). Neither controller is told of the payload or
//! the water. In air the plan is kept; in the water the drives fall short of it, the
//! supervisor eases and replans, and the move ends later. `water_tank.png` draws joint 1's speed in both.
//!
//! `cargo run -p armctl --example 07_water_tank [DIR]`

use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig, EventKind};
use armctl::experiment::compare::{point_payload, water_tank};
use armctl::sim::{Plant, PlantConfig, WaterTank};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

/// Enough that the water, not the load alone, makes the plan infeasible (kg).
pub const PAYLOAD_KG: f64 = 1.2;

pub const START: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// Joints 0-2 +10° (rad).
pub fn target() -> [f64; 6] {
    let d = 10f64.to_radians();
    [d, 0.3 + d, -0.4 + d, 0.0, 0.0, 0.0]
}

/// One run's outcome.
pub struct Run {
    /// When the controller holds, every joint arrived (s).
    pub done: f64,
    pub replans: usize,
    /// Largest |q − target| of the drive shafts (what the sensors read) at the end (rad).
    pub final_error: f64,
    /// Joint 1's true speed a tick (t, rad/s).
    pub speed: Vec<(f64, f64)>,
}

fn drive(medium: Option<WaterTank>) -> Result<Run, Box<dyn Error>> {
    let arm = ArmModel::vicarm();
    let target = target();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 7)?;
    plant.reset(&START, &[0.0; 6])?;
    plant.set_payload(point_payload(PAYLOAD_KG))?;
    plant.set_medium(medium)?;
    let mut ctl = Controller::new(arm, ControllerConfig::paper())?;
    let dt = ctl.dt();
    let (mut replans, mut events, mut speed, mut done) = (0, Vec::new(), Vec::new(), f64::NAN);
    for tick in 0..4000u32 {
        let t = f64::from(tick) * dt;
        let torque = ctl.update(t, &plant.measure())?;
        if tick == 0 {
            ctl.move_to(&target, None)?;
        }
        plant.step(torque.as_slice())?;
        speed.push((t, plant.state().velocity[1]));
        ctl.take_events(&mut events);
        replans += events
            .drain(..)
            .filter(|e| matches!(e.kind, EventKind::Replan { .. }))
            .count();
        if tick > 100 && ctl.state() == ControlState::Holding {
            done = t;
            break;
        }
    }
    let final_error = (0..6)
        .map(|j| (plant.state().motor_position[j] - target[j]).abs())
        .fold(0.0, f64::max);
    Ok(Run {
        done,
        replans,
        final_error,
        speed,
    })
}

pub struct Report {
    pub air: Run,
    pub water: Run,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let air = drive(None)?;
    let water = drive(Some(water_tank()))?;
    for (name, r) in [("air", &air), ("water", &water)] {
        println!(
            "{name}: done at {:.3} s, {} replan(s), final error {:.3} mrad",
            r.done,
            r.replans,
            1e3 * r.final_error
        );
    }
    println!("the water adds {:.3} s", water.done - air.done);
    let figure = out.join("water_tank.png");
    figure::lines(
        &figure,
        "VIC-ARM with 1.2 kg: joint 1 in air and in water",
        "t (s)",
        "joint 1 speed (rad/s)",
        &[
            ("air".into(), air.speed.clone()),
            ("water".into(), water.speed.clone()),
        ],
    )?;
    println!("wrote {}", figure.display());
    Ok(Report { air, water, figure })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
