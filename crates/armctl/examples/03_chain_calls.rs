//! Example 3: chain calls with final velocities. A synchronised three-joint move that ends
//! moving (the paper's final velocities: the arm passes through a point without stopping), and a
//! second call that starts where and as fast as the first ends and brings the arm to rest.
//! `chain_calls.png` draws the velocities through both calls: continuous at the joint between.
//!
//! `cargo run -p armctl --example 03_chain_calls [DIR]`

use armctl::plan::{plan, PlanOptions, Problem, Trajectory};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

/// The first call: joint 0 to end at 0.3 rad/s, joint 2 to keep moving at 0.2 rad/s.
pub fn first_problem() -> Problem<3> {
    Problem {
        position: [0.0, 0.3, -0.5],
        velocity: [0.0, 0.0, 0.2],
        target_position: [0.4, 0.1, -0.45],
        target_velocity: [0.3, 0.0, 0.2],
        max_velocity: [1.0, 0.8, 1.2],
        max_acceleration: [2.0, 1.5, 3.0],
        min_position: [-2.8; 3],
        max_position: [2.8; 3],
        min_velocity: None,
        min_acceleration: None,
    }
}

/// The second call's target (rad), at rest.
pub const SECOND_TARGET: [f64; 3] = [0.9, 0.1, -0.2];

pub struct Report {
    pub first: Trajectory<3>,
    pub second: Trajectory<3>,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let first = first_problem();
    let a = plan(&first, &PlanOptions::default())?;
    println!(
        "first call: duration {:.4} s; each joint alone would need {:.4?} s",
        a.duration(),
        a.min_durations()
    );
    println!(
        "first call ends at {:.4?} rad moving at {:.4?} rad/s",
        a.final_position(),
        a.final_velocity()
    );
    for j in 0..3 {
        if a.relaxed()[j] {
            println!(
                "  joint {j} gives up final velocity: {} → {:.4} rad/s",
                first.target_velocity[j],
                a.final_velocity()[j]
            );
        }
    }
    // The second call starts where and as fast as the first ends.
    let second = Problem {
        position: a.final_position(),
        velocity: a.final_velocity(),
        target_position: SECOND_TARGET,
        target_velocity: [0.0; 3],
        ..first
    };
    let b = plan(&second, &PlanOptions::default())?;
    println!(
        "second call: duration {:.4} s, ends at rest at {:.4?} rad",
        b.duration(),
        b.final_position()
    );
    let dt = 1e-3;
    let total = a.duration() + b.duration();
    let ticks = (total / dt).ceil() as usize;
    let at = |t: f64| {
        if t <= a.duration() {
            a.at(t)
        } else {
            b.at((t - a.duration()).min(b.duration()))
        }
    };
    let series: Vec<_> = (0..3)
        .map(|j| {
            (
                format!("joint {j}"),
                (0..=ticks)
                    .map(|k| (k as f64 * dt).min(total))
                    .map(|t| (t, at(t)[j].velocity))
                    .collect(),
            )
        })
        .collect();
    let figure = out.join("chain_calls.png");
    figure::lines(
        &figure,
        &format!(
            "Two chained calls; the second starts at {:.3} s",
            a.duration()
        ),
        "t (s)",
        "q̇ (rad/s)",
        &series,
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        first: a,
        second: b,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
