//! `armctl robot-sim` as its own process, driven over 127.0.0.1 by a `Controller` fed by a
//! `NetworkRobot`: a controller process that is killed is braked by the robot's watchdog; a
//! robot that is killed makes the controller (in the test) fault on stale measurements and the
//! link report itself lost.
//!
//! Judged by outcomes; the only time bounds are generous ones, named where they are used.

use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig, EventKind, FaultReason};
use armctl::net::{NetError, NetworkRobot, NetworkRobotConfig};
use armctl::signals::Robot;
use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Start `armctl robot-sim` with `args`; the child and the address it printed first.
fn robot_sim(args: &[&str]) -> (Child, SocketAddr) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_armctl"))
        .arg("robot-sim")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("armctl runs");
    let mut line = String::new();
    BufReader::new(child.stdout.as_mut().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .parse()
        .unwrap_or_else(|e| panic!("the first line {line:?} is not an address: {e}"));
    (child, addr)
}

/// The model-based controller at a 1 ms period, stale after 100 ms (generous: a busy machine
/// may hold the test back for tens of ms, and the test is of the link, not of the machine).
fn controller(arm: ArmModel) -> Controller {
    let config = ControllerConfig {
        stale_after: 0.1,
        ..ControllerConfig::default()
    };
    Controller::new(arm, config).unwrap()
}

/// Reads in a row without a packet before the link is lost: 0.4 s of silence at the 2 ms read
/// timeout, well after the controller's staleness (0.1 s).
const LOST_AFTER: u32 = 200;

fn link(addr: SocketAddr) -> NetworkRobot {
    let mut c = NetworkRobotConfig::new(6, addr);
    c.connect_timeout = Duration::from_secs(5);
    c.lost_after = LOST_AFTER;
    NetworkRobot::connect(c).unwrap()
}

/// One period of the loop; the controller's time.
fn tick(robot: &mut NetworkRobot, ctl: &mut Controller) -> Result<f64, NetError> {
    let m = robot.read()?;
    let t = robot.now();
    let torque = ctl.update(t, &m).unwrap();
    robot.write(&torque)?;
    Ok(t)
}

fn wait(child: &mut Child, cap: Duration) -> std::process::ExitStatus {
    let began = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if began.elapsed() > cap {
            let _ = child.kill();
            panic!("robot-sim did not stop within {cap:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The environment variable that makes [`controller_process`] a controller: the robot's address.
const CONTROLLER_FOR: &str = "ARMCTL_TEST_CONTROLLER_FOR";

/// Not a test: the body of the controller process that
/// [`a_killed_controller_process_is_braked_by_the_watchdog`] starts (this test binary run
/// again with `--ignored --exact` and [`CONTROLLER_FOR`] set) and kills. It drives the robot
/// holding a PUMA 560 at rest, printing `driving` once it has sent a hundred torque packets,
/// for at most 30 s.
#[test]
#[ignore = "the body of a child process, run by a_killed_controller_process_is_braked_by_the_watchdog"]
fn controller_process() {
    let Ok(addr) = std::env::var(CONTROLLER_FOR) else {
        return;
    };
    let mut robot = link(addr.parse().unwrap());
    let mut ctl = controller(ArmModel::puma560());
    let began = Instant::now();
    let mut said = false;
    while began.elapsed() < Duration::from_secs(30) {
        tick(&mut robot, &mut ctl).unwrap();
        if !said && robot.stats().sent >= 100 {
            println!("driving");
            said = true;
        }
    }
}

/// A controller process killed (SIGKILL) while it holds the robot (a PUMA 560, at rest): the
/// robot's report says its watchdog engaged the brakes once, at least the watchdog time less a
/// period after the last torque packet and at most the watchdog time plus 100 ms of
/// scheduling slack, after the brakes had been released by the controller's first packets.
/// The watchdog is 100 ms here, not the default 20 ms, so that the controller process being
/// held back by a busy machine does not trip it while it drives (`net_loop` and the
/// `net_loopback` example measure the default). Catches a watchdog that never trips, trips
/// early, or is reset by nothing; a report that does not say when.
#[test]
fn a_killed_controller_process_is_braked_by_the_watchdog() {
    let report = std::env::temp_dir().join(format!("armctl-robot-sim-{}.json", std::process::id()));
    let _ = std::fs::remove_file(&report);
    let (mut robot, addr) = robot_sim(&[
        "--arm",
        "puma560",
        "--watchdog",
        "0.1",
        "--duration",
        "4",
        "--report",
        report.to_str().unwrap(),
    ]);
    let mut controller = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "controller_process",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(CONTROLLER_FOR, addr.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the test binary runs again");
    // wait until it drives (its first hundred packets sent), then kill it
    let mut out = BufReader::new(controller.stdout.take().unwrap());
    let mut line = String::new();
    while !line.contains("driving") {
        line.clear();
        assert!(
            out.read_line(&mut line).unwrap() > 0,
            "the controller process ended before it drove"
        );
    }
    std::thread::sleep(Duration::from_millis(200));
    assert!(
        controller.try_wait().unwrap().is_none(),
        "the controller process ended by itself"
    );
    controller.kill().unwrap();
    let killed = controller.wait().unwrap();
    assert!(!killed.success(), "{killed}");
    let status = wait(&mut robot, Duration::from_secs(20));
    assert!(status.success(), "{status}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["watchdog_trips"], 1, "{r}");
    assert_eq!(r["brakes_engaged"], true, "{r}");
    assert!(
        r["first_torque_at"].is_f64(),
        "the controller's packets released the brakes: {r}"
    );
    assert!(r["torques_applied"].as_u64().unwrap() >= 100, "{r}");
    let gap = r["watchdog_engaged_at"].as_f64().unwrap() - r["last_torque_at"].as_f64().unwrap();
    assert!(
        gap >= 0.1 - 0.001,
        "engaged {gap} s after the last torque packet, a period before the watchdog time"
    );
    assert!(
        gap <= 0.1 + 0.1,
        "engaged {gap} s after the last torque packet"
    );
    eprintln!(
        "controller killed ({killed}); the watchdog engaged {:.1} ms after its last torque packet",
        1e3 * gap
    );
    let _ = std::fs::remove_file(&report);
}

/// The robot killed mid-move: the controller, fed the last reading again and again, faults
/// on it being stale (fault `stale_measurement`), and then `read` reports the link lost,
/// within 10 s (generous: about 0.5 s are needed). Catches a link that hides a dead robot
/// (fresh-looking stamps on old data) or never gives up.
#[test]
fn a_killed_robot_faults_the_controller_and_loses_the_link() {
    let (mut child, addr) = robot_sim(&["--arm", "vicarm"]);
    let mut robot = link(addr);
    let mut ctl = controller(ArmModel::vicarm());
    let began = Instant::now();
    let mut moved = false;
    while began.elapsed() < Duration::from_millis(300) {
        tick(&mut robot, &mut ctl).unwrap();
        if !moved {
            ctl.move_to(&[0.3, 0.2, -0.2, 0.0, 0.0, 0.0], None).unwrap();
            moved = true;
        }
    }
    assert_ne!(
        ctl.state(),
        ControlState::Fault,
        "no fault while the robot runs"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    let killed = Instant::now();
    let mut fault_at = None;
    let lost = loop {
        assert!(
            killed.elapsed() < Duration::from_secs(10),
            "the link was never reported lost"
        );
        match tick(&mut robot, &mut ctl) {
            Ok(t) => {
                if fault_at.is_none() && ctl.state() == ControlState::Fault {
                    fault_at = Some(t);
                }
            }
            Err(e) => break e,
        }
    };
    let reason = ctl.events().find_map(|e| match &e.kind {
        EventKind::Fault { reason } => Some(*reason),
        _ => None,
    });
    assert!(
        matches!(reason, Some(FaultReason::StaleMeasurement { .. })),
        "the controller faulted first on a stale measurement: {reason:?}"
    );
    assert!(
        fault_at.is_some(),
        "the controller faulted before the link was lost"
    );
    assert!(
        matches!(
            lost,
            NetError::LinkLost {
                missing: LOST_AFTER,
                ..
            }
        ),
        "{lost:?}"
    );
    eprintln!(
        "robot killed: the controller faulted ({}), then: {lost}",
        reason.unwrap()
    );
}

/// Settings out of range are refused with exit code 2 and a message naming them.
#[test]
fn bad_settings_are_refused() {
    for (args, needle) in [
        (&["--drop", "1.5"][..], "--drop"),
        (&["--arm", "stanford"][..], "--arm"),
        (&["--period", "0"][..], "--period"),
        (&["--watchdog", "nan"][..], "--watchdog"),
        (&["--watchdog", "0.001"][..], "--watchdog"),
        (&["--delay", "1.5"][..], "--delay"),
        (&["--delay", "0.1", "--delay-by", "5"][..], "--delay-by"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_armctl"))
            .arg("robot-sim")
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(needle),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
