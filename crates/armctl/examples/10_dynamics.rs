//! Example 3: rigid-body dynamics of the PUMA 560 — gravity torques, the mass matrix's diagonal
//! (how the inertia a joint feels changes with the pose) and forward dynamics, with and
//! without a payload.
//!
//! `cargo run -p armctl --example 03_dynamics`

use armctl::arm::{dynamics, ArmModel, Payload};
use std::f64::consts::FRAC_PI_2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut arm = ArmModel::puma560();
    let poses = [("stretched", [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0]), ("folded", [0.0, FRAC_PI_2, -2.8, 0.0, 0.0, 0.0])];
    for load in [0.0, 2.5] {
        arm.set_payload(Payload::from_components(load, [0.0, 0.0, 0.05], [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0]))?;
        println!("payload {load} kg");
        for (name, q) in &poses {
            let mut g = [0.0; 6];
            dynamics::gravity(&arm, q, &mut g)?;
            let mut m = [0.0; 36];
            dynamics::mass_matrix(&arm, q, &mut m)?;
            let diag: Vec<f64> = (0..6).map(|i| m[i * 6 + i]).collect();
            let mut qdd = [0.0; 6];
            dynamics::forward_dynamics(&arm, q, &[0.0; 6], &[0.0; 6], &mut qdd)?;
            println!("  {name:<9} gravity {g:>8.3?} N·m");
            println!("            M diag  {diag:>8.4?} kg·m²");
            println!("            falling {qdd:>8.3?} rad/s² with no torque");
        }
    }
    Ok(())
}
