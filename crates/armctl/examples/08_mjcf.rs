//! Example 8: the arm as a MuJoCo model. `armctl::arm::to_mjcf` writes the VIC-ARM and a 2 kg
//! payload at its flange as MJCF (`vicarm.xml`: one body, hinge joint and torque motor per
//! joint, the payload a body of its own), the file `mujoco.MjModel.from_xml_path` loads; the
//! Python example 08 drives it in MuJoCo. `mjcf.png` draws the arm's side view (x–z) at its
//! start pose, from its forward kinematics.
//!
//! `cargo run -p armctl --example 08_mjcf [DIR]`

use armctl::arm::{kinematics::link_poses, to_mjcf, ArmModel, Payload};
use armctl::nalgebra::Isometry3;
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

pub const START: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
pub const PAYLOAD_KG: f64 = 2.0;

pub struct Report {
    pub model_file: PathBuf,
    pub xml: String,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let arm = ArmModel::vicarm();
    let load = Payload::from_components(PAYLOAD_KG, [0.0; 3], [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0]);
    let xml = to_mjcf(&arm, Some(&load))?;
    let model_file = out.join("vicarm.xml");
    std::fs::write(&model_file, &xml)?;
    let joints = xml.matches("<joint ").count();
    let motors = xml.matches("<motor ").count();
    println!(
        "wrote {} ({} bytes): {joints} joints, {motors} motors, payload body {}",
        model_file.display(),
        xml.len(),
        xml.contains("<body name=\"payload\"")
    );
    let mut poses = [Isometry3::identity(); 6];
    let flange = link_poses(&arm, &START, &mut poses)?;
    let mut side = vec![(0.0, 0.0)];
    side.extend(
        poses
            .iter()
            .chain([&flange])
            .map(|p| (p.translation.x, p.translation.z)),
    );
    println!(
        "flange at x {:.4} m, z {:.4} m",
        flange.translation.x, flange.translation.z
    );
    let figure = out.join("mjcf.png");
    figure::lines(
        &figure,
        "VIC-ARM at its start pose (the MJCF's kinematics), side view",
        "x (m)",
        "z (m)",
        &[("base → joint frames → flange".into(), side)],
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        model_file,
        xml,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
