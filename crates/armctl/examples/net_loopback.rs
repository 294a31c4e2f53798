//! The network robot measured on loopback: a `RobotServer` thread serving the VIC-ARM plant,
//! a `Controller` fed by a `NetworkRobot` moving it to and fro, for SECONDS (default 60) at
//! PERIOD (default 0.001 s), once without drops, once with 1 % of the state packets
//! dropped and once with 1 % delayed three periods. Prints a table: ticks, the server's periods and overruns, packets sent, dropped,
//! received, lost, late and superseded, read timeouts, the worst lateness, the controller's
//! ticks that neither got a fresh packet nor counted a timeout (the aim: none — every missed
//! tick is counted), the moves asked and arrived, and the
//! controller's faults (each cleared and counted, the run going on). At the end of each run the
//! controller stops sending, as a killed one would, and the table gives how long after the last
//! torque packet the robot's watchdog (the default, 20 ms) engaged the brakes.
//!
//! `cargo run --release -p armctl --example net_loopback [SECONDS] [PERIOD] [PRIORITY]`
//!
//! PRIORITY (Linux, root or `CAP_SYS_NICE`): run the robot's thread and the controller's under
//! `SCHED_FIFO` at that priority, as both would run on real hardware; without it a busy or
//! virtual machine's scheduling stalls show as late packets and stale-measurement faults.

use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig, EventKind};
use armctl::net::{
    LinkStats, NetworkRobot, NetworkRobotConfig, RobotConfig, RobotReport, RobotServer,
};
use armctl::signals::Robot;
use armctl::sim::{Plant, PlantConfig};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

struct Run {
    ticks: u64,
    report: RobotReport,
    stats: LinkStats,
    faults: BTreeMap<&'static str, u64>,
    asked: u64,
    arrived: u64,
}

/// The calling thread under `SCHED_FIFO` at `priority`, or a message why not.
fn fifo(priority: Option<i32>) -> Result<(), String> {
    let Some(p) = priority else { return Ok(()) };
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: p };
        // SAFETY: a plain system call on the calling thread with a valid parameter.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
            return Err(format!(
                "SCHED_FIFO {p}: {}",
                std::io::Error::last_os_error()
            ));
        }
        Ok(())
    }
    #[cfg(not(target_os = "linux"))]
    Err(format!("SCHED_FIFO {p}: only on Linux"))
}

fn run(
    seconds: f64,
    period: f64,
    drop: f64,
    delay: f64,
    priority: Option<i32>,
) -> Result<Run, Box<dyn std::error::Error>> {
    let arm = ArmModel::vicarm();
    let plant = Plant::new(
        arm.clone(),
        PlantConfig {
            dt: period,
            ..PlantConfig::default()
        },
        7,
    )?;
    let mut server = RobotServer::bind(
        plant,
        "127.0.0.1:0".parse()?,
        RobotConfig {
            drop,
            delay,
            delay_by: Duration::from_secs_f64(3.0 * period),
            seed: 3,
            ..RobotConfig::default()
        },
    )?;
    let addr = server.local_addr()?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let thread = std::thread::spawn(move || -> Result<RobotReport, String> {
        fifo(priority)?;
        server.run(&flag).map_err(|e| e.to_string())
    });
    fifo(priority)?;
    let mut net = NetworkRobotConfig::new(6, addr).with_period(Duration::from_secs_f64(period));
    net.lost_after = 1000;
    let mut robot = NetworkRobot::connect(net)?;
    let mut ctl = Controller::new(
        arm,
        ControllerConfig {
            dt: period,
            ..ControllerConfig::default()
        },
    )?;
    let poses = [
        [0.2, 0.15, -0.1, 0.1, -0.05, 0.1],
        [-0.1, 0.3, 0.1, -0.1, 0.05, -0.1],
    ];
    let (mut ticks, mut next_move, mut which, mut asked, mut arrived) = (0u64, 0.0, 0, 0u64, 0u64);
    let mut faults = BTreeMap::new();
    let mut joints_arrived = BTreeMap::new();
    let mut events = Vec::new();
    let began = Instant::now();
    while began.elapsed().as_secs_f64() < seconds {
        let m = robot.read()?;
        let t = robot.now();
        let torque = ctl.update(t, &m)?;
        robot.write(&torque)?;
        ticks += 1;
        ctl.take_events(&mut events);
        for e in events.drain(..) {
            match e.kind {
                EventKind::Fault { reason } => *faults.entry(reason.name()).or_insert(0) += 1,
                EventKind::Arrival { move_id, .. } => {
                    let n = joints_arrived.entry(move_id).or_insert(0);
                    *n += 1;
                    if *n == 6 {
                        arrived += 1; // every joint of the move arrived
                    }
                }
                _ => {}
            }
        }
        if ctl.state() == ControlState::Fault {
            ctl.clear_fault();
        }
        if t >= next_move && matches!(ctl.state(), ControlState::Holding | ControlState::Idle) {
            if ctl.move_to(&poses[which], None).is_ok() {
                which = 1 - which;
                asked += 1;
            }
            next_move = t + 2.0;
        }
    }
    let stats = robot.stats();
    // the controller goes silent, as a killed one would: the watchdog's turn
    std::thread::sleep(Duration::from_millis(200));
    stop.store(true, Ordering::Relaxed);
    let report = thread.join().map_err(|_| "the server panicked")??;
    Ok(Run {
        ticks,
        report,
        stats,
        faults,
        asked,
        arrived,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(60.0);
    let period: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1e-3);
    let priority: Option<i32> = args.next().map(|s| s.parse()).transpose()?;
    let scheduling = priority.map_or("normal scheduling".to_string(), |p| {
        format!("both threads SCHED_FIFO {p}")
    });
    println!("loopback, {seconds} s at a {:.1} ms period, VIC-ARM, default plant and controller, {scheduling}", 1e3 * period);
    println!("| drop / delay | ticks | periods | overruns | resyncs | sent | dropped | received | lost | late | superseded | timeouts | worst lateness | unaccounted | moves asked / arrived | controller faults | watchdog after the last torque |");
    println!("|--------------|-------|---------|----------|---------|------|---------|----------|------|------|------------|----------|----------------|-------------|-----------------------|-------------------|-------------------------------|");
    for (drop, delay) in [(0.0, 0.0), (0.01, 0.0), (0.0, 0.01)] {
        let r = run(seconds, period, drop, delay, priority)?;
        // each tick's read either took a fresh packet (received, less those a newer one replaced
        // in the same read, less the one `connect` took) or counted a timeout: a tick in neither
        // went unnoticed
        let unaccounted = r.ticks as i64
            - (r.stats.received - r.stats.superseded - 1) as i64
            - r.stats.timeouts as i64;
        let watchdog = match (r.report.watchdog_engaged_at, r.report.last_torque_at) {
            (Some(on), Some(last)) => format!("{:.1} ms", 1e3 * (on - last)),
            _ => "never".to_string(),
        };
        let faults = if r.faults.is_empty() {
            "none".to_string()
        } else {
            r.faults
                .iter()
                .map(|(k, v)| format!("{k} {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "| {:.0} % / {:.0} % | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} ms | {} | {} / {} | {} | {} |",
            100.0 * drop,
            100.0 * delay,
            r.ticks,
            r.report.periods,
            r.report.overruns,
            r.report.resyncs,
            r.report.states_sent,
            r.report.states_dropped,
            r.stats.received,
            r.stats.lost,
            r.stats.late,
            r.stats.superseded,
            r.stats.timeouts,
            1e3 * r.stats.worst_lateness,
            unaccounted,
            r.asked,
            r.arrived,
            faults,
            watchdog
        );
    }
    Ok(())
}
