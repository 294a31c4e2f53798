//! `armctl demo --plan-only`: the paper's planning steps for a three-joint move (chapter 5),
//! printed and plotted.
//!
//! Step one plans every joint for minimum time on its own; step two replans all of them to the
//! slowest one's time-to-go, in the paper's *spread* shape and as trapezoids. One joint of the
//! move (joint 2, 3° at 0.25 rad/s in and out) is asked to arrive fast after a short distance,
//! so it cannot use the common time without reversing: the `Paper` policy relaxes its final
//! velocity and says so, while `Exact` keeps it by stopping, backing up and starting again
//! within the same time-to-go. (Exact lengthens a move only when the slowest joint's time falls
//! inside another joint's blocked interval; here it lies past joint 2's, 0.30–0.70 s, so both
//! policies take the same 0.934 s.)

use crate::plot::{self, Figure, Marker, Panel, Series, Style, GREY};
use armctl::plan::{self, PlanOptions, Problem, Profile, Shape, Synchronization, Trajectory};
use std::path::Path;

const DEG: f64 = std::f64::consts::PI / 180.0;
/// The sampling period of the plots, s (the paper's servo period).
const DT: f64 = 1e-3;

/// The move: the paper's three major joints, on the order of ten degrees each.
fn problem() -> Problem<3> {
    Problem {
        position: [0.0, 20.0 * DEG, -30.0 * DEG],
        velocity: [0.0, 0.0, 0.25],
        target_position: [10.0 * DEG, 12.0 * DEG, -27.0 * DEG],
        target_velocity: [0.0, -0.1, 0.25],
        max_velocity: [0.5, 0.5, 0.8],
        max_acceleration: [0.8, 0.6, 1.0],
        min_position: [-160.0 * DEG, -45.0 * DEG, -225.0 * DEG],
        max_position: [160.0 * DEG, 225.0 * DEG, 45.0 * DEG],
        min_velocity: None,
        min_acceleration: None,
    }
}

fn sample(profile: &Profile, until: f64, f: impl Fn(&plan::JointState) -> f64) -> Vec<(f64, f64)> {
    let steps = (until / DT).ceil() as usize;
    (0..=steps)
        .map(|k| {
            let t = (k as f64 * DT).min(until);
            (t, f(&profile.at(t)))
        })
        .collect()
}

fn joint_series(
    profiles: &[&Profile],
    until: f64,
    f: impl Fn(&plan::JointState) -> f64 + Copy,
) -> Vec<Series> {
    profiles
        .iter()
        .enumerate()
        .map(|(j, p)| {
            Series::new(
                format!("joint {j}"),
                sample(p, until.max(p.duration()), f),
                Style::Line,
                j,
            )
        })
        .collect()
}

fn velocity_panel(
    title: &str,
    profiles: &[&Profile],
    until: f64,
    markers: Vec<(f64, String)>,
) -> Panel {
    let mut p = Panel::new(title, "time (s)", "velocity (rad/s)");
    p.series = joint_series(profiles, until, |s| s.velocity);
    p.vlines = markers
        .into_iter()
        .map(|(at, label)| Marker {
            at,
            label,
            colour: GREY,
        })
        .collect();
    p
}

fn position_panel(title: &str, profiles: &[&Profile], until: f64) -> Panel {
    let mut p = Panel::new(title, "time (s)", "position (rad)");
    p.series = joint_series(profiles, until, |s| s.position);
    p
}

fn profiles(t: &Trajectory<3>) -> Vec<&Profile> {
    (0..3).map(|j| t.profile(j)).collect()
}

fn print_plan(label: &str, p: &Problem<3>, t: &Trajectory<3>) {
    println!(
        "\n{label}: time-to-go {:.4} s{}",
        t.duration(),
        if t.daring() { " (daring)" } else { "" }
    );
    println!(
        "  joint  min time (s)  final velocity asked → planned (rad/s)  relaxed  extrema (rad)"
    );
    for j in 0..3 {
        let (lo, hi) = t.position_extrema()[j];
        println!(
            "  {j:>5}  {:>12.4}  {:>12.4} → {:<12.4}            {:<7}  [{lo:.4}, {hi:.4}]",
            t.min_durations()[j],
            p.target_velocity[j],
            t.final_velocity()[j],
            if t.relaxed()[j] { "yes" } else { "no" },
        );
    }
}

/// Run the planning walk-through, writing figures into `out`.
pub fn run(out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let p = problem();
    println!(
        "armctl demo — the paper's two planning iterations for a three-joint move (chapter 5)"
    );
    println!("\nthe call (rad, rad/s, rad/s²):");
    println!("  joint  from      to        v start   v end     v max   a max");
    for j in 0..3 {
        println!(
            "  {j:>5}  {:<8.4}  {:<8.4}  {:<8.4}  {:<8.4}  {:<6.3}  {:<6.3}",
            p.position[j],
            p.target_position[j],
            p.velocity[j],
            p.target_velocity[j],
            p.max_velocity[j],
            p.max_acceleration[j]
        );
    }

    // Step one: each joint alone, for minimum time.
    let mut minimum = Vec::new();
    for j in 0..3 {
        let prof = plan::min_time_profile(
            p.position[j],
            p.velocity[j],
            p.target_position[j],
            p.target_velocity[j],
            p.max_velocity[j],
            p.max_acceleration[j],
        )
        .map_err(|e| e.to_string())?;
        minimum.push(prof);
    }
    println!("\nstep one — minimum time for each joint alone:");
    for (j, prof) in minimum.iter().enumerate() {
        println!("  joint {j}: {:.4} s", prof.duration());
    }
    let slowest = minimum.iter().map(Profile::duration).fold(0.0, f64::max);

    // Step two: all joints replanned to the slowest time, both shapes, both policies.
    let plan_with = |sync, shape| {
        plan::plan(
            &p,
            &PlanOptions {
                synchronization: sync,
                shape,
                ..PlanOptions::default()
            },
        )
        .map_err(|e| e.to_string())
    };
    let spread = plan_with(Synchronization::Paper, Shape::Spread)?;
    let trapezoid = plan_with(Synchronization::Paper, Shape::Trapezoid)?;
    let exact = plan_with(Synchronization::Exact, Shape::Spread)?;
    print_plan("step two, Paper policy, spread shape", &p, &spread);
    print_plan("step two, Paper policy, trapezoid shape", &p, &trapezoid);
    print_plan(
        "step two, Exact policy (final velocities kept, duration outside blocked intervals)",
        &p,
        &exact,
    );

    let min_refs: Vec<&Profile> = minimum.iter().collect();
    let (s_refs, tz_refs, ex_refs) = (profiles(&spread), profiles(&trapezoid), profiles(&exact));
    let t_go = spread.duration();
    let marker = vec![(t_go, format!("time-to-go {t_go:.3} s"))];

    let figures: Vec<(&str, Vec<Panel>)> = vec![
        (
            "step1_minimum_time",
            vec![velocity_panel(
                "step one: each joint's minimum-time velocity profile",
                &min_refs,
                0.0,
                vec![(slowest, "slowest".into())],
            )],
        ),
        (
            "step2_synchronised_spread",
            vec![
                velocity_panel(
                    "step two: synchronised, spread shape (Paper policy)",
                    &s_refs,
                    t_go,
                    marker.clone(),
                ),
                position_panel("positions", &s_refs, t_go),
            ],
        ),
        (
            "step2_synchronised_trapezoid",
            vec![
                velocity_panel(
                    "step two: synchronised, trapezoid shape (Paper policy)",
                    &tz_refs,
                    t_go,
                    marker.clone(),
                ),
                position_panel("positions", &tz_refs, t_go),
            ],
        ),
        (
            "step2_exact",
            vec![velocity_panel(
                "Exact policy: final velocities kept, duration outside blocked intervals",
                &ex_refs,
                exact.duration(),
                vec![(exact.duration(), format!("{:.3} s", exact.duration()))],
            )],
        ),
    ];
    println!();
    for (stem, panels) in figures {
        let path = out.join(stem);
        plot::write(
            &path,
            &Figure {
                title: String::new(),
                panels,
                columns: 1,
            },
        )?;
        println!("wrote {}.png and {}.svg", path.display(), path.display());
    }
    Ok(())
}
