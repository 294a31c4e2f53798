//! Example 5: a Cartesian move through inverse kinematics. All closed-form IK solutions of the
//! PUMA 560 for one flange pose (the arm has a spherical wrist), then `Controller::move_to_pose`
//! takes the solution nearest where the arm is and drives the simulated arm there in the closed
//! loop. `cartesian_move.png` draws the flange's distance from the asked point.
//!
//! `cargo run -p armctl --example 05_cartesian_move [DIR]`

use armctl::arm::{ik, kinematics::flange_pose, ArmModel};
use armctl::control::{ControlState, Controller, ControllerConfig};
use armctl::nalgebra::{Isometry3, Translation3};
use armctl::sim::{Plant, PlantConfig};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

/// Where the arm starts (rad).
pub const START: [f64; 6] = [0.1, 0.7, -2.4, 0.3, 0.6, -0.2];

/// The asked flange pose: the start pose moved 5 cm along x and 3 cm down.
pub fn target() -> Result<Isometry3<f64>, Box<dyn Error>> {
    let here = flange_pose(&ArmModel::puma560(), &START)?;
    Ok(Translation3::new(0.05, 0.0, -0.03) * here)
}

pub struct Report {
    pub target: Isometry3<f64>,
    /// Every IK solution (rad).
    pub solutions: Vec<[f64; 6]>,
    /// The joint target the controller chose (rad).
    pub chosen: [f64; 6],
    /// The plant's true joint angles when the controller holds (rad).
    pub final_q: [f64; 6],
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let arm = ArmModel::puma560();
    let target = target()?;
    println!(
        "target flange position {:.4?} m",
        target.translation.vector.as_slice()
    );
    let sols = ik::solve(&arm, &target, Some(&START))?;
    let mut solutions = Vec::new();
    for s in sols.iter() {
        let back = flange_pose(&arm, &s.q)?;
        let err = (back.translation.vector - target.translation.vector).norm();
        println!(
            "  {:<16} {:>8.4?}  position error {err:.1e} m",
            s.to_string(),
            &s.q[..]
        );
        let mut q = [0.0; 6];
        q.copy_from_slice(&s.q[..6]);
        solutions.push(q);
    }
    println!("{} solutions", solutions.len());
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 3)?;
    plant.reset(&START, &[0.0; 6])?;
    let mut ctl = Controller::new(arm.clone(), ControllerConfig::default())?;
    let dt = ctl.dt();
    let mut chosen = [0.0; 6];
    let mut distance = Vec::new();
    for tick in 0..4000u32 {
        let t = f64::from(tick) * dt;
        let torque = ctl.update(t, &plant.measure())?;
        if tick == 0 {
            let accepted = ctl.move_to_pose(&target)?;
            for (j, c) in chosen.iter_mut().enumerate() {
                *c = accepted.trajectory.final_position(j);
            }
            println!(
                "move accepted: duration {:.3} s to {:.4?} rad",
                accepted.trajectory.duration(),
                chosen
            );
        }
        plant.step(torque.as_slice())?;
        let p = flange_pose(&arm, &plant.state().position[..6])?;
        distance.push((
            t,
            1e3 * (p.translation.vector - target.translation.vector).norm(),
        ));
        if tick > 100 && ctl.state() == ControlState::Holding {
            break;
        }
    }
    let mut final_q = [0.0; 6];
    final_q.copy_from_slice(&plant.state().position[..6]);
    let p = flange_pose(&arm, &final_q)?;
    println!(
        "holding at {:.3} s; final flange error {:.3} mm",
        plant.state().time,
        1e3 * (p.translation.vector - target.translation.vector).norm()
    );
    let figure = out.join("cartesian_move.png");
    figure::lines(
        &figure,
        "PUMA 560: flange to a point 5.8 cm away, through IK",
        "t (s)",
        "distance to target (mm)",
        &[("flange".into(), distance)],
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        target,
        solutions,
        chosen,
        final_q,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
