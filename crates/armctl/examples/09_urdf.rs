//! Example 9: loading a URDF. A six-joint arm from a URDF file (`tests/data/arm6.urdf`, or the
//! path given as the second argument): its joints, the named frames it keeps (every link, the
//! fixed `tool0` included), and where `tool0` is at a pose (`frame_pose`), which is the flange
//! pose times the frame's fixed placement. `urdf.png` draws the frames' origins, side view.
//!
//! `cargo run -p armctl --example 09_urdf [DIR] [URDF]`

use armctl::arm::{
    kinematics::{flange_pose, frame_pose},
    ArmModel,
};
use armctl::nalgebra::Isometry3;
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

/// The shipped test arm.
pub fn default_urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/arm6.urdf")
}

pub const Q: [f64; 6] = [0.3, -0.8, 1.1, -0.4, 0.5, 0.2];

pub struct Report {
    pub arm: ArmModel,
    /// Each frame's pose at `Q`, by name.
    pub frames: Vec<(String, Isometry3<f64>)>,
    pub figure: PathBuf,
}

pub fn run(out: &Path, urdf: &Path) -> Result<Report, Box<dyn Error>> {
    let arm = ArmModel::from_urdf_file(urdf)?;
    println!("{}: dof {}", urdf.display(), arm.dof());
    let names: Vec<&str> = arm.joints().iter().map(|j| j.name.as_str()).collect();
    println!("joints {names:?}");
    println!(
        "frames {:?}",
        arm.frames()
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
    );
    let flange = flange_pose(&arm, &Q)?;
    println!("flange at {:+.4?} m", flange.translation.vector.as_slice());
    let mut frames = Vec::new();
    for f in arm.frames() {
        let p = frame_pose(&arm, &Q, &f.name)?;
        println!(
            "  {:<16} on joint {:<4} at {:+.4?} m",
            f.name,
            f.joint.map_or("base".to_string(), |j| j.to_string()),
            p.translation.vector.as_slice()
        );
        frames.push((f.name.clone(), p));
    }
    let side: Vec<_> = frames
        .iter()
        .map(|(_, p)| (p.translation.x, p.translation.z))
        .collect();
    let figure = out.join("urdf.png");
    figure::lines(
        &figure,
        "arm6.urdf: its frames at q = Q, side view",
        "x (m)",
        "z (m)",
        &[("frames, base to tool0".into(), side)],
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        arm,
        frames,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    let urdf = std::env::args()
        .nth(2)
        .map(PathBuf::from)
        .unwrap_or_else(default_urdf);
    run(&figure::out_dir()?, &urdf).map(|_| ())
}
