//! `armctl rt`: a scenario run in real time by absolute deadlines (the library's
//! [`armctl::rt::run_rt`]), its latency and compute time reported, on the built-in plant.

use crate::scenario::Scenario;
use armctl::control::EventKind;
use armctl::rt::{run_rt, RtOptions, RtReport, Spread};
use armctl::sim::Plant;
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// `armctl rt`'s arguments.
#[derive(Args)]
pub struct RtArgs {
    /// The scenario file (TOML, as for `armctl run`): its arm, plant, controller, moves and plant
    /// changes; its period is the loop's.
    pub scenario: PathBuf,
    /// Longest run, s [default: the scenario's]
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Run the loop's thread under SCHED_FIFO at this priority (1–99); needs CAP_SYS_NICE or an
    /// rtprio limit (said so when refused).
    #[arg(long, value_name = "N")]
    pub priority: Option<i32>,
    /// Lock the process's memory (mlockall) so that no page fault delays a tick.
    #[arg(long)]
    pub lock_memory: bool,
    /// Pin the loop's thread to this CPU.
    #[arg(long, value_name = "N")]
    pub cpu: Option<usize>,
    /// Keep the CPUs out of idle states slower than this to leave, µs, for the run (the kernel's
    /// PM QoS, /dev/cpu_dma_latency; needs write access to it, said so when refused). 0: the
    /// CPUs poll instead of sleeping, as cyclictest asks by default.
    #[arg(long, value_name = "US")]
    pub wake_latency: Option<u32>,
    /// Write every tick's timing as CSV: deadline index, wake-up latency (µs), compute time (µs).
    #[arg(long, value_name = "FILE")]
    pub timings: Option<PathBuf>,
    /// Write the report as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

fn us(s: f64) -> f64 {
    s * 1e6
}

fn spread_json(s: &Spread) -> String {
    format!(
        "{{\"median_us\": {:.3}, \"p99_us\": {:.3}, \"p999_us\": {:.3}, \"max_us\": {:.3}}}",
        us(s.median),
        us(s.p99),
        us(s.p999),
        us(s.max)
    )
}

fn json_string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// The report as JSON.
pub fn report_json(r: &RtReport) -> String {
    let faults: Vec<String> = r
        .events
        .iter()
        .filter_map(|e| {
            if let EventKind::Fault { reason } = e.kind {
                Some(json_string(reason.name()))
            } else {
                None
            }
        })
        .collect();
    let arrivals = r
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Arrival { .. }))
        .count();
    format!(
        "{{\"period_s\": {}, \"ticks\": {}, \"missed_deadlines\": {}, \"late_ticks\": {}, \"longest_gap_s\": {}, \"latency\": {}, \"compute\": {}, \
\"setup\": {{\"priority\": {}, \"lock_memory\": {}, \"cpu\": {}, \"wake_latency\": {}}}, \"final_state\": {}, \"faults\": [{}], \"arrivals\": {}, \"refused_moves\": {}, \"events_dropped\": {}}}",
        r.period,
        r.timings.len(),
        r.missed_deadlines,
        r.late_ticks,
        r.longest_gap,
        spread_json(&r.latency()),
        spread_json(&r.compute()),
        json_string(&r.setup.priority.to_string()),
        json_string(&r.setup.lock_memory.to_string()),
        json_string(&r.setup.cpu.to_string()),
        json_string(&r.setup.wake_latency.to_string()),
        json_string(r.final_state.as_str()),
        faults.join(", "),
        arrivals,
        r.refused_moves.len(),
        r.events_dropped
    )
}

fn print_report(r: &RtReport) {
    println!(
        "setup: SCHED_FIFO {}; mlockall {}; CPU pinning {}; wake-up latency bound {}",
        r.setup.priority, r.setup.lock_memory, r.setup.cpu, r.setup.wake_latency
    );
    println!(
        "{} ticks at {:.3} ms; {} deadlines missed (after {} late ticks); longest gap {:.3} ms",
        r.timings.len(),
        r.period * 1e3,
        r.missed_deadlines,
        r.late_ticks,
        r.longest_gap * 1e3
    );
    println!(
        "{:<22} {:>10} {:>10} {:>10} {:>10}",
        "µs", "median", "99 %", "99.9 %", "max"
    );
    for (name, s) in [
        ("wake-up latency", r.latency()),
        ("compute (read..write)", r.compute()),
    ] {
        println!(
            "{name:<22} {:>10.1} {:>10.1} {:>10.1} {:>10.1}",
            us(s.median),
            us(s.p99),
            us(s.p999),
            us(s.max)
        );
    }
    let arrivals = r
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Arrival { .. }))
        .count();
    println!(
        "controller: {} at the end; {arrivals} arrival(s)",
        r.final_state.as_str()
    );
    for e in &r.events {
        if let EventKind::Fault { reason } = e.kind {
            println!("  {:.3} s  fault ({}): {reason}", e.time, reason.name());
        }
    }
    for (index, t, error) in &r.refused_moves {
        println!("  {t:.3} s  move {index} refused: {error}");
    }
}

/// Create the folder a file is to be written in.
fn create_parent(path: &std::path::Path) -> std::io::Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir),
        _ => Ok(()),
    }
}

/// Run `armctl rt`.
pub fn main(args: &RtArgs) -> ExitCode {
    let sc = match Scenario::load(&args.scenario) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("armctl: {e}");
            return ExitCode::FAILURE;
        }
    };
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            eprintln!("armctl: --duration {d} must be a positive number of seconds");
            return ExitCode::FAILURE;
        }
    }
    let (mut plant, mut ctl) = match (sc.plant(), sc.controller()) {
        (Ok(p), Ok(c)) => (p, c),
        (Err(e), _) => {
            eprintln!("armctl: the plant: {e}");
            return ExitCode::FAILURE;
        }
        (_, Err(e)) => {
            eprintln!("armctl: the controller: {e}");
            return ExitCode::FAILURE;
        }
    };
    let options = RtOptions {
        max_duration: args.duration.unwrap_or(sc.options.max_duration),
        settle: sc.options.settle,
        priority: args.priority,
        lock_memory: args.lock_memory,
        cpu: args.cpu,
        wake_latency_us: args.wake_latency,
        ..RtOptions::default()
    };
    let mut changes: Vec<_> = sc.changes.clone();
    changes.sort_by(|a, b| a.at.total_cmp(&b.at));
    let mut next_change = 0;
    let dt = ctl.dt();
    println!("{}: in real time, {:.3} ms period", sc.name, dt * 1e3);
    let result = run_rt(
        &mut plant,
        &mut ctl,
        &sc.loop_moves(),
        &options,
        |plant: &mut Plant, t| {
            while next_change < changes.len() && changes[next_change].at <= t + 0.5 * dt {
                changes[next_change]
                    .apply(plant)
                    .map_err(|e| e.to_string())?;
                next_change += 1;
            }
            Ok(())
        },
    );
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("armctl: the run stopped: {e}");
            return ExitCode::FAILURE;
        }
    };
    print_report(&report);
    if let Some(path) = &args.timings {
        let written = (|| -> std::io::Result<()> {
            create_parent(path)?;
            let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
            writeln!(f, "deadline,latency_us,compute_us")?;
            for t in &report.timings {
                writeln!(
                    f,
                    "{},{:.3},{:.3}",
                    t.deadline,
                    us(t.latency),
                    us(t.compute)
                )?;
            }
            f.flush()
        })();
        if let Err(e) = written {
            eprintln!("armctl: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    if let Some(path) = &args.json {
        if let Err(e) =
            create_parent(path).and_then(|()| std::fs::write(path, report_json(&report) + "\n"))
        {
            eprintln!("armctl: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    // as for `armctl run`: a controller that faulted is a result the report gives, not a failure
    // of the command
    ExitCode::SUCCESS
}
