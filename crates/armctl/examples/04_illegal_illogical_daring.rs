//! Example 4: the calls the planner refuses, and the one it plans but flags (the paper's
//! chapter 5). An *illegal* call asks what the limits forbid (here a target speed above the
//! velocity limit); an *illogical* call asks a final velocity pointing against the displacement
//! (the joint would have to overshoot and come back); a *daring* call is planned, but drives a
//! joint faster than 80 % of its limit. Each refusal is a typed `PlanError` naming the joint.
//! With `reject_illogical: false` the illogical call is planned as an overshoot, drawn with the
//! daring plan in `illegal_illogical_daring.png`.
//!
//! `cargo run -p armctl --example 04_illegal_illogical_daring [DIR]`

use armctl::plan::{plan, PlanError, PlanOptions, Problem, Trajectory};
use std::error::Error;
use std::path::{Path, PathBuf};

use armctl_support::figure;

fn base() -> Problem<2> {
    Problem {
        position: [0.0, 0.0],
        velocity: [0.0, 0.0],
        target_position: [0.5, 0.5],
        target_velocity: [0.0, 0.0],
        max_velocity: [1.0, 1.0],
        max_acceleration: [2.0, 2.0],
        min_position: [-3.0; 2],
        max_position: [3.0; 2],
        min_velocity: None,
        min_acceleration: None,
    }
}

/// Illegal: joint 0 asked to end at 1.5 rad/s with a 1 rad/s limit.
pub fn illegal() -> Problem<2> {
    Problem {
        target_velocity: [1.5, 0.0],
        ..base()
    }
}

/// Illogical: joint 1 moves +0.5 rad but is asked to end moving at −0.3 rad/s.
pub fn illogical() -> Problem<2> {
    Problem {
        target_velocity: [0.0, -0.3],
        ..base()
    }
}

/// Daring: joint 0 goes 2.5 rad, long enough to cruise at its velocity limit.
pub fn daring() -> Problem<2> {
    Problem {
        target_position: [2.5, 0.5],
        ..base()
    }
}

pub struct Report {
    pub illegal: PlanError,
    pub illogical: PlanError,
    /// The illogical call planned with `reject_illogical: false`.
    pub overshoot: Trajectory<2>,
    pub daring: Trajectory<2>,
    pub figure: PathBuf,
}

pub fn run(out: &Path) -> Result<Report, Box<dyn Error>> {
    let opts = PlanOptions::default();
    let illegal = match plan(&illegal(), &opts) {
        Err(e) => e,
        Ok(_) => return Err("the illegal call was planned".into()),
    };
    println!(
        "illegal call: error: PlanError {} joint {}: {illegal}",
        illegal.kind().as_str(),
        illegal.joint().map_or(-1, |j| j as i64)
    );
    let illogical_err = match plan(&illogical(), &opts) {
        Err(e) => e,
        Ok(_) => return Err("the illogical call was planned".into()),
    };
    println!(
        "illogical call: error: PlanError {} joint {}: {illogical_err}",
        illogical_err.kind().as_str(),
        illogical_err.joint().map_or(-1, |j| j as i64)
    );
    let overshoot = plan(
        &illogical(),
        &PlanOptions {
            reject_illogical: false,
            ..opts
        },
    )?;
    let (lo, hi) = overshoot.profile(1).position_extrema();
    println!("illogical call allowed: duration {:.4} s; joint 1 overshoots to {hi:.4} rad (range {lo:.4}..{hi:.4}) and ends at {:.4} rad/s", overshoot.duration(), overshoot.final_velocity()[1]);
    let dar = plan(&daring(), &opts)?;
    println!(
        "daring call: duration {:.4} s; daring joints {:?} (faster than {:.0} % of the limit)",
        dar.duration(),
        dar.daring_joints(),
        100.0 * opts.daring_fraction
    );
    let sample = |tr: &Trajectory<2>, j: usize| {
        let n = (tr.duration() / 1e-3).ceil() as usize;
        (0..=n)
            .map(|k| (k as f64 * 1e-3).min(tr.duration()))
            .map(|t| (t, tr.at(t)[j].position))
            .collect::<Vec<_>>()
    };
    let figure = out.join("illegal_illogical_daring.png");
    figure::lines(
        &figure,
        "Illogical call allowed (overshoot) and a daring call",
        "t (s)",
        "q (rad)",
        &[
            (
                "illogical, joint 1 (overshoots)".into(),
                sample(&overshoot, 1),
            ),
            ("daring, joint 0".into(), sample(&dar, 0)),
        ],
    )?;
    println!("wrote {}", figure.display());
    Ok(Report {
        illegal,
        illogical: illogical_err,
        overshoot,
        daring: dar,
        figure,
    })
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn Error>> {
    run(&figure::out_dir()?).map(|_| ())
}
