//! Example 1: plan a synchronised three-joint move with final velocities, sample it at the
//! servo rate, and chain a second call onto it.
//!
//! `cargo run -p armctl --example 01_plan`

use armctl::plan::{plan, PlanOptions, Problem};

fn main() -> Result<(), armctl::plan::PlanError> {
    let first = Problem {
        position: [0.0, 0.3, -0.5],
        velocity: [0.0, 0.0, 0.2],
        target_position: [0.4, 0.1, -0.45],
        target_velocity: [0.3, 0.0, 0.2],
        max_velocity: [1.0, 0.8, 1.2],
        max_acceleration: [2.0, 1.5, 3.0],
        min_position: [-2.8; 3],
        max_position: [2.8; 3],
    };
    let a = plan(&first, &PlanOptions::default())?;
    println!("first call: {:.4} s; each joint alone would need {:.4?} s", a.duration(), a.min_durations());
    for j in 0..3 {
        if a.relaxed()[j] {
            println!("  joint {j} gives up final velocity: {} → {:.4} rad/s", first.target_velocity[j], a.final_velocity()[j]);
        }
    }
    // The second call starts where and as fast as the first ends.
    let second = Problem {
        position: a.final_position(),
        velocity: a.final_velocity(),
        target_position: [0.9, 0.1, -0.2],
        target_velocity: [0.0; 3],
        ..first
    };
    let b = plan(&second, &PlanOptions::default())?;
    println!("second call: {:.4} s", b.duration());
    let dt = 1e-3;
    let ticks = ((a.duration() + b.duration()) / dt).ceil() as usize;
    for k in (0..=ticks).step_by(100) {
        let t = k as f64 * dt;
        let s = if t <= a.duration() { a.at(t) } else { b.at(t - a.duration()) };
        println!("  t = {t:.3} s  q = [{:+.4}, {:+.4}, {:+.4}] rad  q̇ = [{:+.4}, {:+.4}, {:+.4}] rad/s", s[0].position, s[1].position, s[2].position, s[0].velocity, s[1].velocity, s[2].velocity);
    }
    Ok(())
}
