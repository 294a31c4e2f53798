//! `armctl robot-sim`: the built-in plant served as a robot over UDP (see `armctl::net` and
//! docs/network_robot.md). It prints the address it is bound to on the first line of standard
//! output, runs, and at exit prints its counters and writes them as JSON where asked.

use armctl::arm::ArmModel;
use armctl::net::{RobotConfig, RobotReport, RobotServer};
use armctl::sim::{Plant, PlantConfig};
use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Arguments of `armctl robot-sim`.
#[derive(Debug, clap::Args)]
pub struct RobotSimArgs {
    /// The arm: vicarm or puma560 (the PUMA has brakes, the VIC-ARM none).
    #[arg(long, default_value = "vicarm")]
    pub arm: String,
    /// Address to bind (port 0: one the system chooses). The address bound is printed on the
    /// first line of standard output.
    #[arg(long, default_value = "127.0.0.1:0")]
    pub bind: SocketAddr,
    /// Where to send the state packets [default: the sender of the first valid torque packet
    /// or hello].
    #[arg(long)]
    pub peer: Option<SocketAddr>,
    /// The period, s (the plant's time step too).
    #[arg(long, default_value_t = 0.001)]
    pub period: f64,
    /// Longest time without a valid torque packet before the brakes are engaged, s.
    #[arg(long, default_value_t = 0.02)]
    pub watchdog: f64,
    /// How long to run, s [default: until interrupted (SIGINT or SIGTERM)].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seed of the plant's sensor noise and of the drop and delay injections.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Fraction of the state packets not sent (drop injection), 0 to 1.
    #[arg(long, default_value_t = 0.0)]
    pub drop: f64,
    /// Fraction of the state packets held back and sent --delay-by later (delay injection), 0
    /// to 1.
    #[arg(long, default_value_t = 0.0)]
    pub delay: f64,
    /// How long a delayed state packet is held, s (at most 1; sent at the first period start
    /// after it).
    #[arg(long, value_name = "S", default_value_t = 0.003)]
    pub delay_by: f64,
    /// Write the counters at exit to FILE as JSON.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
}

static STOP: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_signal(_: libc::c_int) {
    // an atomic store is all a signal handler may safely do here
    STOP.store(true, Ordering::Relaxed);
}

fn seconds(what: &str, v: f64, lo: f64, hi: f64) -> Result<Duration, String> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(format!(
            "{what} {v}: must be a number of seconds from {lo} to {hi}"
        ))
    }
}

/// Run `armctl robot-sim`.
pub fn main(args: &RobotSimArgs) -> ExitCode {
    let checked = (|| -> Result<(ArmModel, f64, RobotConfig), String> {
        let arm = match args.arm.as_str() {
            "vicarm" => ArmModel::vicarm(),
            "puma560" => ArmModel::puma560(),
            other => {
                return Err(format!(
                    "--arm {other}: not a built-in arm (vicarm, puma560)"
                ))
            }
        };
        let period = seconds("--period", args.period, 1e-5, 1.0)?.as_secs_f64();
        let watchdog = seconds("--watchdog", args.watchdog, 1e-6, 3600.0)?;
        if watchdog.as_secs_f64() <= period {
            return Err(format!(
                "--watchdog {}: must be longer than the period ({period} s)",
                args.watchdog
            ));
        }
        let duration = args
            .duration
            .map(|d| seconds("--duration", d, 0.0, 1e7))
            .transpose()?;
        if !(0.0..=1.0).contains(&args.drop) {
            return Err(format!(
                "--drop {}: must be a fraction from 0 to 1",
                args.drop
            ));
        }
        if !(0.0..=1.0).contains(&args.delay) {
            return Err(format!(
                "--delay {}: must be a fraction from 0 to 1",
                args.delay
            ));
        }
        let delay_by = seconds("--delay-by", args.delay_by, 0.0, 1.0)?;
        let config = RobotConfig {
            watchdog,
            duration,
            peer: args.peer,
            drop: args.drop,
            delay: args.delay,
            delay_by,
            seed: args.seed,
        };
        Ok((arm, period, config))
    })();
    let (arm, period, config) = match checked {
        Ok(c) => c,
        Err(e) => {
            eprintln!("armctl: {e}");
            return ExitCode::from(2);
        }
    };
    let plant = match Plant::new(
        arm,
        PlantConfig {
            dt: period,
            ..PlantConfig::default()
        },
        args.seed,
    ) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("armctl: the plant: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut server = match RobotServer::bind(plant, args.bind, config) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("armctl: {e}");
            return ExitCode::from(2);
        }
    };
    match server.local_addr() {
        Ok(a) => println!("{a}"),
        Err(e) => {
            eprintln!("armctl: {e}");
            return ExitCode::FAILURE;
        }
    }
    let _ = std::io::stdout().flush();
    #[cfg(unix)]
    // SAFETY: installing a handler that only stores to an atomic, before the server runs.
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
        libc::signal(
            libc::SIGTERM,
            on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
    }
    let report = match server.run(&STOP) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("armctl: {e}");
            return ExitCode::FAILURE;
        }
    };
    print_report(&report);
    if let Some(path) = &args.report {
        let json = match serde_json::to_string_pretty(&report) {
            Ok(j) => j,
            Err(e) => {
                eprintln!("armctl: the report: {e}");
                return ExitCode::FAILURE;
            }
        };
        if let Err(e) = std::fs::write(path, json + "\n") {
            eprintln!("armctl: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

fn ms(t: Option<f64>) -> String {
    t.map_or("-".into(), |t| format!("{:.1} ms", 1e3 * t))
}

fn print_report(r: &RobotReport) {
    println!(
        "periods {} ({:.3} s of plant time in {:.3} s), overruns {}, resyncs {}",
        r.periods, r.plant_time, r.elapsed, r.overruns, r.resyncs
    );
    println!(
        "states sent {}, dropped (injected) {}, before a peer {}, send errors {}",
        r.states_sent, r.states_dropped, r.states_unaddressed, r.send_errors
    );
    println!("states delayed (injected) {}, of them never sent {}, sent on time with every slot taken {}", r.states_delayed, r.delayed_unsent, r.delay_overflows);
    println!("torques applied {}, hellos {}, duplicates {}, out of order {}, answering unsent states {}, after the watchdog {}, foreign {}", r.torques_applied, r.hellos, r.duplicates, r.out_of_order, r.bad_answers, r.after_watchdog, r.foreign);
    let j = &r.rejected;
    println!("rejected {}: size {}, magic {}, version {}, joint count {}, checksum {}, non-finite {}, brake flags {}", j.total(), j.size, j.magic, j.version, j.joint_count, j.checksum, j.non_finite, j.brake_flags);
    match r.watchdog_engaged_at {
        Some(at) => println!(
            "watchdog: brakes engaged at {} ({} after the last torque packet, at {})",
            ms(Some(at)),
            ms(r.last_torque_at.map(|l| at - l)),
            ms(r.last_torque_at)
        ),
        None => println!(
            "watchdog: not engaged (last torque packet at {})",
            ms(r.last_torque_at)
        ),
    }
}
