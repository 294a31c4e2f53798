//! Example 5: the closed loop by hand. The paper's arm carries a payload four times its rating
//! that the controller is not told of; the loop a user writes around a real arm (read, update,
//! command, once a millisecond) drives the simulated one. The supervisor sounds the alarm,
//! eases the limit it cannot keep and replans every joint, and all of them arrive together.
//!
//! `cargo run --release -p armctl --example 05_closed_loop`

use armctl::arm::{ArmModel, Payload};
use armctl::control::{ControlState, Controller, ControllerConfig, Estimate, EventKind};
use armctl::sim::{Plant, PlantConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = ArmModel::vicarm();
    let start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let d = 10f64.to_radians();
    let target = [d, 0.3 + d, -0.4 + d, 0.0, 0.0, 0.0];
    // the true arm: 2 kg at the flange, 20 % tachometer noise, stiction and backlash
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 7)?;
    plant.reset(&start, &[0.0; 6])?;
    plant.set_payload(Payload::from_components(2.0, [0.0; 3], [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0]))?;
    // the controller plans with the nominal arm, as the paper's did
    let mut ctl = Controller::new(arm, ControllerConfig::default())?;
    let dt = ctl.dt();
    let mut moved = false;
    let mut events = Vec::new();
    for tick in 0..3000u32 {
        let t = f64::from(tick) * dt;
        let m = plant.measure();
        let torque = ctl.update(t, &m)?;
        if !moved {
            let accepted = ctl.move_to(&target, None)?;
            println!("move accepted: time-to-go {:.3} s", accepted.trajectory.duration());
            moved = true;
        }
        plant.step(torque.as_slice())?;
        ctl.take_events(&mut events);
        for e in events.drain(..) {
            match e.kind {
                EventKind::Alarm { joint, integrated_error, estimate, eased, .. } => {
                    let (what, unit) = match estimate {
                        Estimate::Slope(_) => ("acceleration", "rad/s²"),
                        Estimate::Speed(_) => ("velocity", "rad/s"),
                    };
                    println!("{:6.3} s  alarm: joint {joint}, integrated error {:.2} mrad; its {what} limit eased to {eased:.3} {unit}", e.time, 1e3 * integrated_error)
                }
                EventKind::Replan { old_time_to_go, new_time_to_go, .. } => println!("{:6.3} s  replan: time-to-go {old_time_to_go:.3} → {new_time_to_go:.3} s", e.time),
                EventKind::Arrival { joint, position_error, .. } if joint < 3 => println!("{:6.3} s  joint {joint} arrived, {:+.3} mrad from target", e.time, 1e3 * position_error),
                _ => {}
            }
        }
        if moved && ctl.state() == ControlState::Holding && tick > 100 {
            println!("holding at {:.3} s; drive shafts within {:.3} mrad of target", t, 1e3 * (0..3).map(|j| (plant.state().motor_q[j] - target[j]).abs()).fold(0.0, f64::max));
            break;
        }
    }
    Ok(())
}
