//! Example 6: the closed loop with an unknown payload, by hand. The paper's arm carries a payload four times its rating
//! that the controller is not told of; the loop a user writes around a real arm (read, update,
//! command, once a millisecond) drives the simulated one. The supervisor sounds the alarm,
//! eases the limit it cannot keep and replans every joint, and all of them arrive together.
//! `closed_loop.png` draws joints 0-2's distance from their targets.
//!
//! `cargo run --release -p armctl --example 06_closed_loop [DIR]`

use armctl::arm::{ArmModel, Payload};
use armctl::control::{ControlState, Controller, ControllerConfig, Estimate, EventKind};
use armctl::sim::{Plant, PlantConfig};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

pub struct Report {
    pub target: [f64; 6],
    /// The drive shafts' angles (what the sensors read, in joint units) when the controller
    /// holds (rad); the links differ from them by the gears' backlash.
    pub final_q: [f64; 6],
    pub alarms: usize,
    pub replans: usize,
    /// Arrival time of joints 0-2 (s).
    pub arrivals: Vec<f64>,
    pub holding: bool,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let arm = ArmModel::vicarm();
    let start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let d = 10f64.to_radians();
    let target = [d, 0.3 + d, -0.4 + d, 0.0, 0.0, 0.0];
    // the true arm: 2 kg at the flange, 20 % tachometer noise, stiction and backlash
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 7)?;
    plant.reset(&start, &[0.0; 6])?;
    plant.set_payload(Payload::from_components(
        2.0,
        [0.0; 3],
        [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
    ))?;
    // the controller plans with the nominal arm, as the paper's did
    let mut ctl = Controller::new(arm, ControllerConfig::paper())?;
    let dt = ctl.dt();
    let mut moved = false;
    let mut events = Vec::new();
    let (mut alarms, mut replans, mut arrivals, mut holding) = (0, 0, Vec::new(), false);
    let mut err: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 3];
    for tick in 0..3000u32 {
        let t = f64::from(tick) * dt;
        let m = plant.measure();
        let torque = ctl.update(t, &m)?;
        if !moved {
            let accepted = ctl.move_to(&target, None)?;
            println!(
                "move accepted: time-to-go {:.3} s",
                accepted.trajectory.duration()
            );
            moved = true;
        }
        plant.step(torque.as_slice())?;
        for (j, e) in err.iter_mut().enumerate() {
            e.push((t, 1e3 * (plant.state().position[j] - target[j])));
        }
        ctl.take_events(&mut events);
        for e in events.drain(..) {
            match e.kind {
                EventKind::Alarm {
                    joint,
                    integrated_error,
                    estimate,
                    eased,
                    ..
                } => {
                    alarms += 1;
                    let (what, unit) = match estimate {
                        Estimate::Slope(_) => ("acceleration", "rad/s²"),
                        Estimate::Speed(_) => ("velocity", "rad/s"),
                        Estimate::TimeScale(_) => ("acceleration", "rad/s²"),
                    };
                    println!("{:6.3} s  alarm: joint {joint}, integrated error {:.2} mrad; its {what} limit eased to {eased:.3} {unit}", e.time, 1e3 * integrated_error)
                }
                EventKind::Replan {
                    old_time_to_go,
                    new_time_to_go,
                    ..
                } => {
                    replans += 1;
                    println!(
                        "{:6.3} s  replan: time-to-go {old_time_to_go:.3} → {new_time_to_go:.3} s",
                        e.time
                    )
                }
                EventKind::Arrival {
                    joint,
                    position_error,
                    ..
                } if joint < 3 => {
                    arrivals.push(e.time);
                    println!(
                        "{:6.3} s  joint {joint} arrived, {:+.3} mrad from target",
                        e.time,
                        1e3 * position_error
                    )
                }
                _ => {}
            }
        }
        if moved && ctl.state() == ControlState::Holding && tick > 100 {
            println!(
                "holding at {:.3} s; drive shafts within {:.3} mrad of target",
                t,
                1e3 * (0..3)
                    .map(|j| (plant.state().motor_position[j] - target[j]).abs())
                    .fold(0.0, f64::max)
            );
            holding = true;
            break;
        }
    }
    let mut final_q = [0.0; 6];
    final_q.copy_from_slice(&plant.state().motor_position[..6]);
    let worst = (0..6)
        .map(|j| (final_q[j] - target[j]).abs())
        .fold(0.0, f64::max);
    let link = (0..6)
        .map(|j| (plant.state().position[j] - target[j]).abs())
        .fold(0.0, f64::max);
    println!("{alarms} alarm(s), {replans} replan(s); final error {:.3} mrad (the links, through the backlash: {:.3} mrad)", 1e3 * worst, 1e3 * link);
    let figure = out.join("closed_loop.png");
    let series: Vec<_> = err
        .into_iter()
        .enumerate()
        .map(|(j, e)| (format!("joint {j}"), e))
        .collect();
    figure::lines(
        &figure,
        "VIC-ARM, 2 kg it was not told of: distance to target",
        "t (s)",
        "q − target (mrad)",
        &series,
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        target,
        final_q,
        alarms,
        replans,
        arrivals,
        holding,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
