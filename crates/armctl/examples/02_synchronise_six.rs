//! Example 2: synchronise six joints. Each joint has its own distance and limits, so each alone
//! would need its own minimum time; the planner stretches every joint to the slowest one's time,
//! so all six start and arrive together. `synchronise_six.png` draws each joint's progress
//! (the fraction of its move done), all reaching 1 at the same instant.
//!
//! `cargo run -p armctl --example 02_synchronise_six [DIR]`

use armctl::plan::{plan, PlanOptions, Problem, Trajectory};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

/// Six joints from rest to rest: distances (rad) and limits (rad/s, rad/s²) all different.
pub fn problem() -> Problem<6> {
    Problem {
        position: [0.0, 0.3, -0.5, 0.0, 0.2, 0.0],
        velocity: [0.0; 6],
        target_position: [1.0, -0.2, 0.4, 1.5, 0.25, -0.8],
        target_velocity: [0.0; 6],
        max_velocity: [1.0, 0.8, 1.2, 2.0, 2.0, 2.5],
        max_acceleration: [2.0, 1.5, 3.0, 4.0, 4.0, 5.0],
        min_position: [-3.0; 6],
        max_position: [3.0; 6],
        min_velocity: None,
        min_acceleration: None,
    }
}

pub struct Report {
    pub trajectory: Trajectory<6>,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let p = problem();
    let tr = plan(&p, &PlanOptions::default())?;
    let min = tr.min_durations();
    let slowest = (0..6)
        .max_by(|&a, &b| min[a].total_cmp(&min[b]))
        .unwrap_or(0);
    println!("each joint alone: {:.4?} s", min);
    println!("slowest joint {slowest}: {:.4} s", min[slowest]);
    println!("duration {:.4} s (every joint)", tr.duration());
    let ticks = (tr.duration() / 1e-3).ceil() as usize;
    let series: Vec<_> = (0..6)
        .map(|j| {
            let d = p.target_position[j] - p.position[j];
            let pts = (0..=ticks)
                .map(|k| (k as f64 * 1e-3).min(tr.duration()))
                .map(|t| (t, (tr.at(t)[j].position - p.position[j]) / d))
                .collect();
            (format!("joint {j} ({:+.2} rad)", d), pts)
        })
        .collect();
    let figure = out.join("synchronise_six.png");
    figure::lines(
        &figure,
        "Six joints, one time-to-go",
        "t (s)",
        "fraction of the move done",
        &series,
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
