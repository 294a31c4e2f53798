//! Example 2: all inverse-kinematics solutions of the PUMA 560 for one flange pose (the arm has
//! a spherical wrist, so `ik::solve` takes the closed form), and the one nearest the current
//! configuration.
//!
//! `cargo run -p armctl --example 02_inverse_kinematics`

use armctl::arm::{ik, kinematics::flange_pose, ArmModel};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = ArmModel::puma560();
    let q_now = [0.1, 0.7, -2.4, 0.3, 0.6, -0.2];
    let target = flange_pose(&arm, &q_now)?;
    println!("flange at {:.4?} m", target.translation.vector.as_slice());
    let solutions = ik::solve(&arm, &target, Some(&q_now))?;
    println!("{} solutions (rad):", solutions.len());
    for s in solutions.iter() {
        let back = flange_pose(&arm, &s.q)?;
        let err = (back.translation.vector - target.translation.vector).norm();
        println!("  {:<16} {:>8.4?}  position error {err:.1e} m", s.to_string(), &s.q[..]);
    }
    if let Some(best) = solutions.nearest(&q_now) {
        println!("nearest to the current configuration: {best}");
    }
    Ok(())
}
