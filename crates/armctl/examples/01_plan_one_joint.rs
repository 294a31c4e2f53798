//! Example 1: plan one joint. A minimum-time, acceleration-limited move of a single joint from
//! rest to rest; the plan's constant-acceleration segments, and its position and velocity at the
//! servo rate (1 kHz) drawn into `plan_one_joint.png`.
//!
//! `cargo run -p armctl --example 01_plan_one_joint [DIR]`

use armctl::plan::{plan, PlanOptions, Problem, Trajectory};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

/// The problem this example plans: 1 rad in one joint, 1 rad/s, 2 rad/s².
pub fn problem() -> Problem<1> {
    Problem {
        position: [0.0],
        velocity: [0.0],
        target_position: [1.0],
        target_velocity: [0.0],
        max_velocity: [1.0],
        max_acceleration: [2.0],
        min_position: [-3.0],
        max_position: [3.0],
        min_velocity: None,
        min_acceleration: None,
    }
}

/// What the example shows: the plan and its figure.
pub struct Report {
    pub trajectory: Trajectory<1>,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let p = problem();
    let tr = plan(&p, &PlanOptions::default())?;
    println!("duration {:.4} s", tr.duration());
    for s in tr.profile(0).segments() {
        println!(
            "  segment from {:.4} s: q {:+.4} rad, q̇ {:+.4} rad/s, q̈ {:+.4} rad/s²",
            s.start_time, s.position, s.velocity, s.acceleration
        );
    }
    let end = tr.at(tr.duration());
    println!(
        "final position {:.6} rad, final velocity {:.6} rad/s",
        end[0].position, end[0].velocity
    );
    let ticks = (tr.duration() / 1e-3).ceil() as usize;
    let samples: Vec<_> = (0..=ticks)
        .map(|k| (k as f64 * 1e-3).min(tr.duration()))
        .map(|t| (t, tr.at(t)[0]))
        .collect();
    let figure = out.join("plan_one_joint.png");
    figure::lines(
        &figure,
        "One joint, 1 rad at 1 rad/s and 2 rad/s²",
        "t (s)",
        "q (rad), q̇ (rad/s)",
        &[
            (
                "position".into(),
                samples.iter().map(|(t, s)| (*t, s.position)).collect(),
            ),
            (
                "velocity".into(),
                samples.iter().map(|(t, s)| (*t, s.velocity)).collect(),
            ),
        ],
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        trajectory: tr,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
