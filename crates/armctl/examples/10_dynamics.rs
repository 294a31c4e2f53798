//! Example 10: rigid-body dynamics of the PUMA 560 — gravity torques, the mass matrix's diagonal
//! (how the inertia a joint feels changes with the pose) and forward dynamics, with and
//! without a payload. `dynamics.png` draws joint 1's gravity torque against its angle, with and
//! without 2.5 kg.
//!
//! `cargo run -p armctl --example 10_dynamics [DIR]`

use armctl::arm::{dynamics, ArmModel, Payload};
use std::error::Error;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

use armctl_support::figure;

pub const POSES: [(&str, [f64; 6]); 2] = [
    ("stretched", [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0]),
    ("folded", [0.0, FRAC_PI_2, -2.8, 0.0, 0.0, 0.0]),
];
pub const LOADS: [f64; 2] = [0.0, 2.5];

pub fn payload(kg: f64) -> Payload {
    Payload::from_components(kg, [0.0, 0.0, 0.05], [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0])
}

/// One pose under one load.
pub struct Case {
    pub load: f64,
    pub q: [f64; 6],
    pub gravity: [f64; 6],
    pub mass_matrix: [f64; 36],
    /// Accelerations with no torque and at rest (rad/s²): the arm falling.
    pub falling: [f64; 6],
}

pub struct Report {
    pub cases: Vec<Case>,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let mut arm = ArmModel::puma560();
    let mut cases = Vec::new();
    let mut curves = Vec::new();
    for load in LOADS {
        arm.set_payload(payload(load))?;
        println!("payload {load} kg");
        for (name, q) in &POSES {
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
            cases.push(Case {
                load,
                q: *q,
                gravity: g,
                mass_matrix: m,
                falling: qdd,
            });
        }
        let mut curve = Vec::new();
        for k in 0..=90 {
            let q1 = -FRAC_PI_2 + k as f64 * (std::f64::consts::PI / 90.0);
            let mut g = [0.0; 6];
            dynamics::gravity(&arm, &[0.0, q1, -FRAC_PI_2, 0.0, 0.0, 0.0], &mut g)?;
            curve.push((q1, g[1]));
        }
        curves.push((format!("{load} kg"), curve));
    }
    let figure = out.join("dynamics.png");
    figure::lines(
        &figure,
        "PUMA 560: gravity torque at joint 1",
        "joint 1 angle (rad)",
        "joint 1 torque (N·m)",
        &curves,
    )?;
    println!("wrote {}", figure.display());
    Ok(Report { cases, figure })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
