//! `armctl run SCENARIO.toml`: check a scenario, run it, write its log as it goes, report.

use crate::figures::View;
use crate::plot;
use crate::scenario::Scenario;
use armctl::control::{Estimate, Event, EventKind};
use armctl::experiment::{run_scheduled, PlantChangeKind, Tick};
use armctl::log::{BackgroundRecorder, FlushPolicy};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Arguments of `armctl run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scenario file (TOML; see examples/scenarios/ and `armctl run --help`).
    pub scenario: PathBuf,
    /// Folder for the run log (ticks.csv, events.csv, run.mcap) and its figures (overview, and
    /// per moving joint its velocity and cumulative error; PNG and SVG) [default: out/<scenario
    /// file stem>]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Check the scenario (every key, every move) and say what would run; run nothing.
    #[arg(long)]
    pub check: bool,
    /// Pace the run: at most FACTOR simulated seconds per wall-clock second (1 = real time).
    /// Default: as fast as it computes.
    #[arg(long, value_name = "FACTOR")]
    pub speed: Option<f64>,
    /// Say on stderr how many ticks the log holds after a flush (at most five lines a second).
    #[arg(long)]
    pub progress: bool,
    /// Write the log only, no figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// About how many ticks a figure's curve draws at most.
const FIGURE_POINTS: f64 = 20_000.0;

/// The run's figures into `out`: the overview of its moving joints, and each one's velocity and
/// cumulative error. Returns how many were written.
fn figures(
    sc: &Scenario,
    ticks: &[Tick],
    events: &[Event],
    out: &std::path::Path,
) -> Result<usize, String> {
    let view = View {
        ticks,
        events,
        latency: sc.controller.supervisor.replan_latency,
    };
    let mut joints = view.moving_joints(sc.arm.dof());
    if joints.is_empty() {
        joints = (0..sc.arm.dof()).collect();
    }
    let mut figs = vec![(
        "overview".to_string(),
        view.overview(
            format!(
                "{}: {}",
                sc.name,
                sc.description.as_deref().unwrap_or("armctl run").trim()
            ),
            &sc.arm,
            &joints,
        ),
    )];
    let noise = sc.plant_config.sensors.velocity_noise;
    for &j in &joints {
        figs.push((
            format!("velocity_joint{j}"),
            view.velocity(
                j,
                &format!("joint {j}: velocity"),
                &format!("{}: velocity of joint {j}", sc.name),
                noise,
            ),
        ));
        figs.push((
            format!("cumulative_error_joint{j}"),
            view.cumulative_error(
                j,
                &format!("joint {j}: cumulative error"),
                &format!("{}: cumulative error of joint {j}", sc.name),
            ),
        ));
    }
    for (stem, fig) in &figs {
        plot::write(&out.join(stem), fig)?;
    }
    Ok(figs.len())
}

fn fmt_list(v: &[f64], digits: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.digits$}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Run the command; errors are printed here. Exit code 2: the scenario was refused (nothing
/// ran); 1: the run or its log failed; 0: done.
pub fn main(args: &RunArgs) -> ExitCode {
    if let Some(s) = args.speed {
        if !(s.is_finite() && s > 0.0) {
            eprintln!(
                "armctl: --speed {s}: must be a positive number (simulated seconds per second)"
            );
            return ExitCode::from(2);
        }
    }
    let sc = match Scenario::load(&args.scenario) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("armctl: scenario refused: {e}");
            return ExitCode::from(2);
        }
    };
    let dt = sc.plant_config.dt;
    println!("armctl run — {} ({})", sc.name, sc.file.display());
    if let Some(d) = &sc.description {
        println!("  {}", d.trim());
    }
    println!(
        "arm {} ({} joints), period {} ms, seed {}, start [{}] rad, payload {}",
        sc.arm.name,
        sc.arm.dof(),
        dt * 1e3,
        sc.seed,
        fmt_list(&sc.start, 3),
        sc.payload
            .map_or("none".to_string(), |p| format!("{} kg", p.mass))
    );
    for m in &sc.moves {
        println!(
            "  {} (line {}): at {:.3} s to [{}] rad{}{}; planned time-to-go {:.4} s",
            m.label,
            m.line,
            m.motion.at,
            fmt_list(&m.motion.position, 4),
            if m.from_pose { " (from its pose)" } else { "" },
            m.motion
                .velocity
                .as_ref()
                .map_or(String::new(), |v| format!(
                    " arriving at [{}] rad/s",
                    fmt_list(v, 3)
                )),
            m.planned_time_to_go
        );
    }
    for c in &sc.changes {
        let what = match c.kind {
            PlantChangeKind::SetPayload(p) => format!("payload {} kg", p.mass),
            PlantChangeKind::DropPayload => "payload dropped".into(),
            PlantChangeKind::SetMedium(Some(_)) => "into the water tank".into(),
            PlantChangeKind::SetMedium(None) => "out of the water".into(),
            PlantChangeKind::SetBrakes(on) => {
                format!("brakes {}", if on { "engaged" } else { "released" })
            }
        };
        println!("  at {:.3} s: {what}", c.at);
    }
    if args.check {
        println!("scenario checked: nothing run (--check)");
        return ExitCode::SUCCESS;
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(sc.file.file_stem().unwrap_or_default()));
    let (mut plant, mut ctl) = match (sc.plant(), sc.controller()) {
        (Ok(p), Ok(c)) => (p, c),
        (Err(e), _) => {
            eprintln!("armctl: plant: {e}");
            return ExitCode::FAILURE;
        }
        (_, Err(e)) => {
            eprintln!("armctl: controller: {e}");
            return ExitCode::FAILURE;
        }
    };
    // the header and the files are the library's, so that Python's `armctl.run_scenario` writes
    // the same bytes
    let sinks = match sc.log_sinks(&out) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("armctl: log: {e}");
            return ExitCode::FAILURE;
        }
    };
    // written by a thread of its own: the loop only queues each tick (see BackgroundRecorder)
    let mut rec = match BackgroundRecorder::new(sinks, FlushPolicy::default()) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("armctl: log: {e}");
            return ExitCode::FAILURE;
        }
    };
    let moves = sc.loop_moves();
    let started = Instant::now();
    let mut last_print = Instant::now() - Duration::from_secs(1);
    let mut last: Option<Tick> = None;
    // the figures' ticks: every one, or every k-th of a long run (at most about 20 000 points a
    // curve)
    let stride = ((sc.options.max_duration / dt) / FIGURE_POINTS)
        .ceil()
        .max(1.0) as u64;
    let mut kept: Vec<Tick> = Vec::new();
    let mut index = 0u64;
    let result = run_scheduled(
        &mut plant,
        &mut ctl,
        &moves,
        &sc.changes,
        &sc.options,
        |tick, events| {
            rec.record(tick, events).map_err(|e| e.to_string())?;
            if args.progress && last_print.elapsed() >= Duration::from_millis(200) {
                eprintln!(
                    "armctl: logged {} ticks ({:.3} s)",
                    rec.flushed_ticks(),
                    rec.flushed_ticks() as f64 * dt
                );
                last_print = Instant::now();
            }
            if let Some(speed) = args.speed {
                let due = Duration::from_secs_f64((tick.time + dt) / speed);
                let now = started.elapsed();
                if due > now + Duration::from_millis(1) {
                    std::thread::sleep(due - now);
                }
            }
            last = Some(*tick);
            if !args.no_figures && index.is_multiple_of(stride) {
                kept.push(*tick);
            }
            index += 1;
            Ok(())
        },
    );
    let ticks = rec.ticks();
    let finished = rec.finish();
    let wall = started.elapsed().as_secs_f64();
    let mut code = ExitCode::SUCCESS;
    let events = match result {
        Ok(ev) => ev,
        Err(e) => {
            eprintln!("armctl: the run stopped: {e}");
            code = ExitCode::FAILURE;
            Vec::new()
        }
    };
    println!(
        "\nran {:.3} s of plant time ({ticks} ticks) in {wall:.2} s",
        ticks as f64 * dt
    );
    report(&sc, &events, last.as_ref());
    if !args.no_figures && !kept.is_empty() {
        if let Some(t) = last {
            if kept.last().is_some_and(|k| k.time != t.time) {
                kept.push(t);
            }
        }
        match figures(&sc, &kept, &events, &out) {
            Ok(n) => println!("\nfigures: {n} (PNG and SVG) in {}", out.display()),
            Err(e) => {
                eprintln!("armctl: figures: {e}");
                code = ExitCode::FAILURE;
            }
        }
    }
    match finished {
        Ok(_) => println!("\nlog: {} (ticks.csv, events.csv, run.mcap)", out.display()),
        Err(e) => {
            eprintln!("armctl: log: {e}");
            code = ExitCode::FAILURE;
        }
    }
    code
}

/// Per move: time-to-go, alarms (with the slope or speed estimated and the eased limit), hovers
/// and replans, arrivals with their errors; the last move's error at the end of the run.
fn report(sc: &Scenario, events: &[Event], last: Option<&Tick>) {
    let n = sc.arm.dof();
    let label = |id: u32| {
        sc.moves
            .get(id as usize)
            .map_or_else(|| format!("move {id}"), |m| m.label.clone())
    };
    let mut started_at = vec![None; sc.moves.len().max(1) + 64];
    for e in events {
        let t = e.time;
        let tick = (t / sc.plant_config.dt).round() as u64;
        match e.kind {
            EventKind::Started {
                move_id,
                time_to_go,
                min_durations,
            } => {
                if let Some(s) = started_at.get_mut(move_id as usize) {
                    *s = Some(t);
                }
                println!("\n{} started at {t:.3} s: time-to-go {time_to_go:.4} s (each joint's minimum: [{}] s)", label(move_id), fmt_list(&min_durations[..n], 3));
            }
            EventKind::Alarm {
                joint,
                integrated_error,
                limit,
                early,
                drive_saturated,
                estimate,
                eased,
                ..
            } => {
                let est = match estimate {
                    Estimate::Slope(s) => format!("estimated slope {s:.3} rad/s², eased to {eased:.3} rad/s²"),
                    Estimate::Speed(s) => format!("estimated speed {s:.3} rad/s, eased to {eased:.3} rad/s"),
                    Estimate::TimeScale(k) => format!("the rest of its plan needs a time-scaling of {k:.3} to fit its torque limit: acceleration limit {eased:.3} rad/s²"),
                };
                println!(
                    "  alarm at {t:.3} s (tick {tick}): joint {joint}, integrated error {integrated_error:+.4} rad (limit {limit:.4}){}{}; {est}",
                    if early { ", early" } else { "" },
                    if drive_saturated { ", drive saturated" } else { "" }
                );
            }
            EventKind::Hover { duration } => {
                println!("  hover for {:.0} ms while replanning", duration * 1e3)
            }
            EventKind::Replan {
                old_time_to_go,
                new_time_to_go,
                relaxed,
                final_velocity,
                ..
            } => {
                let r: Vec<String> = (0..n)
                    .filter(|&j| relaxed[j])
                    .map(|j| format!("joint {j} to {:.3} rad/s", final_velocity[j]))
                    .collect();
                println!(
                    "  replan at {t:.3} s: time-to-go {old_time_to_go:.4} s → {new_time_to_go:.4} s; relaxed: {}",
                    if r.is_empty() { "none".to_string() } else { r.join(", ") }
                );
            }
            EventKind::Arrival {
                move_id,
                joint,
                position_error,
                velocity,
            } => {
                let since = started_at
                    .get(move_id as usize)
                    .copied()
                    .flatten()
                    .map_or(String::new(), |s| {
                        format!(", {:.3} s after its start", t - s)
                    });
                println!("  joint {joint} arrived at {t:.3} s{since}: position error {position_error:+.5} rad, velocity {velocity:+.4} rad/s");
            }
            EventKind::Stopping { move_id } => println!(
                "  {} ended moving: braking to rest at {t:.3} s",
                label(move_id)
            ),
            EventKind::Aborted {
                move_id,
                joint,
                path_error,
            } => println!(
                "  {} aborted at {t:.3} s: joint {joint} path error {path_error:+.4} rad",
                label(move_id)
            ),
            EventKind::Fault { reason } => println!("  FAULT at {t:.3} s: {reason}"),
            EventKind::Cleared => println!("  fault cleared at {t:.3} s"),
            EventKind::PayloadEstimate {
                mass,
                com,
                mass_std,
                ..
            } => {
                println!("  payload estimate at {t:.3} s: {mass:.3} kg (± {mass_std:.3}) at [{:.3}, {:.3}, {:.3}] m in the flange frame", com[0], com[1], com[2])
            }
            EventKind::Accepted { .. } => {}
        }
    }
    if let (Some(t), Some(m)) = (last, sc.moves.last()) {
        let err: Vec<f64> = (0..n)
            .map(|j| m.motion.position[j] - t.measured_position[j])
            .collect();
        println!(
            "\nat the end ({:.3} s, {}): target minus measured position [{}] rad",
            t.time,
            t.state.as_str(),
            fmt_list(&err, 5)
        );
    }
}
