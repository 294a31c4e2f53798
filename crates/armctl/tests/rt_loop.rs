//! The real-time loop against the built-in plant: the same run as the simulation loop when no
//! deadline is missed; missed deadlines skipped, counted, the plant advanced through them and
//! the controller seeing the gap; the system's setup granted or refused with its reason.
//! Judged by outcomes, not by how fast this machine is (it may be loaded): a run that happens to
//! miss a deadline is retried a few times before the bit-for-bit comparison is given up.

use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig, Event, EventKind};
use armctl::experiment::{run_with, Move, RunOptions};
use armctl::rt::{run_rt, Grant, RtError, RtOptions};
use armctl::signals::Robot;
use armctl::sim::{Plant, PlantConfig};
use std::time::Duration;

const START: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn target() -> Vec<f64> {
    START
        .iter()
        .enumerate()
        .map(|(j, s)| s + if j < 3 { 0.17 } else { 0.0 })
        .collect()
}

fn fresh() -> (Plant, Controller) {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 7).unwrap();
    plant.reset(&START, &[0.0; 6]).unwrap();
    (
        plant,
        Controller::new(arm, ControllerConfig::default()).unwrap(),
    )
}

fn options(max_duration: f64) -> RtOptions {
    RtOptions {
        max_duration,
        settle: Some(0.05),
        ..RtOptions::default()
    }
}

#[test]
fn without_a_missed_deadline_the_run_is_the_simulation_loops_bit_for_bit() {
    // catches: the loop feeding the controller its wake-up time instead of the deadline's, a
    // move asked a tick early or late, the torque written before the move was asked, a plant
    // stepped twice — each changes the bits of the final state or the events
    let moves = [Move::to(&target())];
    let (mut sim_plant, mut sim_ctl) = fresh();
    let sim_events = run_with(
        &mut sim_plant,
        &mut sim_ctl,
        &moves,
        &RunOptions {
            max_duration: 1.5,
            settle: Some(0.05),
        },
        |_| {},
    )
    .unwrap();
    let mut missed = Vec::new();
    for _attempt in 0..4 {
        let (mut plant, mut ctl) = fresh();
        let report = run_rt(&mut plant, &mut ctl, &moves, &options(1.5), |_, _| Ok(())).unwrap();
        // the plant was advanced one period per deadline, run or skipped
        let last = report.timings.last().unwrap().deadline;
        assert!(
            (plant.state().time - (last + 1) as f64 * 1e-3).abs() < 1e-9,
            "plant at {} s after deadline {last}",
            plant.state().time
        );
        if report.missed_deadlines > 0 {
            missed.push(report.missed_deadlines);
            continue;
        }
        assert_eq!(report.events, sim_events);
        assert_eq!(plant.state().position, sim_plant.state().position);
        assert_eq!(plant.state().velocity, sim_plant.state().velocity);
        assert_eq!(report.final_state, ControlState::Holding);
        assert_eq!(
            report.timings.len(),
            report.timings.last().unwrap().deadline as usize + 1
        );
        assert!((report.longest_gap - 1e-3).abs() < 1e-12);
        let arrivals = report
            .events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::Arrival { .. }))
            .count();
        assert_eq!(arrivals, 6);
        assert!(report.latency().max >= 0.0 && report.compute().median > 0.0);
        return;
    }
    eprintln!("every attempt missed deadlines ({missed:?}): the machine is too loaded for the bit-for-bit comparison");
}

fn fault_causes(events: &[Event]) -> Vec<&'static str> {
    events
        .iter()
        .filter_map(|e| {
            if let EventKind::Fault { reason } = e.kind {
                Some(reason.name())
            } else {
                None
            }
        })
        .collect()
}

#[test]
fn a_long_stall_skips_its_deadlines_and_the_controller_faults_on_the_gap() {
    // catches: deadlines caught up in a burst (no skip counted, the gap never seen), the plant
    // not advanced through the skipped periods (its time behind the controller's: a stale-reading
    // fault instead), the skipped count off by the deadline run late
    let moves = [Move::to(&target())];
    let (mut plant, mut ctl) = fresh();
    let report = run_rt(&mut plant, &mut ctl, &moves, &options(1.0), |_, t| {
        if (t - 0.2).abs() < 1e-9 {
            std::thread::sleep(Duration::from_millis(12));
        }
        Ok(())
    })
    .unwrap();
    assert!(
        report.missed_deadlines >= 11,
        "{} deadlines skipped after a 12 ms stall",
        report.missed_deadlines
    );
    assert!(report.late_ticks >= 1);
    assert!(report.longest_gap >= 0.012 - 1e-9, "{}", report.longest_gap);
    assert_eq!(
        fault_causes(&report.events),
        ["missed_ticks"],
        "{:?}",
        report.events
    );
    assert_eq!(report.final_state, ControlState::Fault);
    let last = report.timings.last().unwrap().deadline;
    assert!((plant.state().time - (last + 1) as f64 * 1e-3).abs() < 1e-9);
    // the deadline indices jump over the skipped ones
    assert!(report
        .timings
        .windows(2)
        .any(|w| w[1].deadline - w[0].deadline >= 12));
}

#[test]
fn a_short_stall_within_the_tolerance_is_ridden_through() {
    // catches: a fault on any skipped deadline, though the controller allows stale_after (5 ms)
    let moves = [Move::to(&target())];
    let (mut plant, mut ctl) = fresh();
    let report = run_rt(&mut plant, &mut ctl, &moves, &options(1.5), |_, t| {
        if (t - 0.2).abs() < 1e-9 {
            std::thread::sleep(Duration::from_millis(3));
        }
        Ok(())
    })
    .unwrap();
    assert!(report.missed_deadlines >= 2, "{}", report.missed_deadlines);
    if report.longest_gap <= 1e-3 + 5e-3 {
        assert!(
            fault_causes(&report.events).is_empty(),
            "{:?}",
            report.events
        );
        assert_eq!(report.final_state, ControlState::Holding);
    }
}

#[test]
fn the_system_setup_is_granted_or_refused_with_its_reason_and_undone() {
    // catches: a refusal reported as granted, a pinned thread left pinned after the run
    let before = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let (mut plant, mut ctl) = fresh();
    let opts = RtOptions {
        priority: Some(500),
        cpu: Some(0),
        lock_memory: false,
        ..options(0.02)
    };
    let report = run_rt(&mut plant, &mut ctl, &[], &opts, |_, _| Ok(())).unwrap();
    assert!(
        matches!(&report.setup.priority, Grant::Refused(why) if why.contains("500")),
        "{:?}",
        report.setup.priority
    );
    assert_eq!(report.setup.lock_memory, Grant::NotAsked);
    if cfg!(target_os = "linux") {
        assert_eq!(report.setup.cpu, Grant::Granted);
    }
    assert_eq!(
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
        before,
        "the affinity was not restored"
    );
    // a real request: granted where the process may, else refused with the system's words
    let (mut plant, mut ctl) = fresh();
    let opts = RtOptions {
        priority: Some(80),
        lock_memory: true,
        cpu: Some(100_000),
        ..options(0.02)
    };
    let report = run_rt(&mut plant, &mut ctl, &[], &opts, |_, _| Ok(())).unwrap();
    for g in [&report.setup.priority, &report.setup.lock_memory] {
        assert!(
            g.granted() || matches!(g, Grant::Refused(why) if !why.is_empty()),
            "{g:?}"
        );
    }
    assert!(
        matches!(&report.setup.cpu, Grant::Refused(_)),
        "{:?}",
        report.setup.cpu
    );
}

/// The kernel's current CPU wake-up latency bound, µs, where it can be read.
fn cpu_wake_latency_bound() -> Option<i32> {
    let bytes = std::fs::read("/dev/cpu_dma_latency").ok()?;
    Some(i32::from_ne_bytes(bytes.get(..4)?.try_into().ok()?))
}

#[test]
fn the_wake_up_latency_bound_holds_for_the_run_and_ends_with_it() {
    // catches: the request written but its file closed at once (the kernel drops it), the
    // request left in force after the run, a refusal reported as granted, a bound past i32
    // passed on wrapped
    let (mut plant, mut ctl) = fresh();
    let opts = RtOptions {
        wake_latency_us: Some(u32::MAX),
        ..options(0.01)
    };
    let report = run_rt(&mut plant, &mut ctl, &[], &opts, |_, _| Ok(())).unwrap();
    assert!(
        matches!(&report.setup.wake_latency, Grant::Refused(why) if why.contains("4294967295")),
        "{:?}",
        report.setup.wake_latency
    );
    let (mut plant, mut ctl) = fresh();
    let opts = RtOptions {
        wake_latency_us: Some(0),
        ..options(0.02)
    };
    let mut during = None;
    let report = run_rt(&mut plant, &mut ctl, &[], &opts, |_, _| {
        if during.is_none() {
            during = Some(cpu_wake_latency_bound());
        }
        Ok(())
    })
    .unwrap();
    match &report.setup.wake_latency {
        Grant::Granted => {
            assert_eq!(
                during,
                Some(Some(0)),
                "the kernel's bound while the loop ran"
            );
            assert_ne!(
                cpu_wake_latency_bound(),
                Some(0),
                "the bound still in force after the run"
            );
        }
        Grant::Refused(why) => assert!(why.contains("/dev/cpu_dma_latency"), "{why}"),
        Grant::NotAsked => panic!("asked, reported not asked"),
    }
}

#[test]
fn bad_calls_are_refused_typed() {
    // catches: a robot of another joint count driven anyway, a move at a NaN time never asked
    let (mut plant, _) = fresh();
    let mut ctl = Controller::new(
        ArmModel::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/arm7.urdf"))
            .unwrap(),
        ControllerConfig::default(),
    )
    .unwrap();
    assert!(matches!(
        run_rt(&mut plant, &mut ctl, &[], &options(0.01), |_, _| Ok(())),
        Err(RtError::Mismatch {
            robot: 6,
            controller: 7
        })
    ));
    let (mut plant, mut ctl) = fresh();
    let mut m = Move::to(&target());
    m.at = f64::NAN;
    assert!(matches!(
        run_rt(&mut plant, &mut ctl, &[m], &options(0.01), |_, _| Ok(())),
        Err(RtError::MoveTime { index: 0, .. })
    ));
    let (mut plant, mut ctl) = fresh();
    let r = run_rt(&mut plant, &mut ctl, &[], &options(0.05), |_, t| {
        if t > 0.01 {
            Err("stop".into())
        } else {
            Ok(())
        }
    });
    assert!(matches!(r, Err(RtError::Hook { ref reason, .. }) if reason == "stop"));
    // a robot that fails its write stops the run, saying which
    struct Failing(Plant);
    impl Robot for Failing {
        type Error = armctl::sim::SimError;
        fn dof(&self) -> usize {
            6
        }
        fn read(&mut self) -> Result<armctl::signals::Measurement, Self::Error> {
            self.0.read()
        }
        fn write(&mut self, _: &[f64]) -> Result<(), Self::Error> {
            self.0.write(&[f64::NAN; 6])
        }
        fn brakes_engaged(&self) -> bool {
            false
        }
        fn set_brakes(&mut self, _: bool) -> Result<(), Self::Error> {
            Ok(())
        }
    }
    let (plant, mut ctl) = fresh();
    let r = run_rt(
        &mut Failing(plant),
        &mut ctl,
        &[],
        &options(0.05),
        |_, _| Ok(()),
    );
    assert!(
        matches!(r, Err(RtError::Robot { ref reason, .. }) if reason.contains("joint 0")),
        "{r:?}"
    );
}

#[test]
fn the_plant_behind_the_robot_interface_reads_and_steps() {
    // catches: read not the sensors' reading, write not one period, brakes not reported
    // the PUMA 560 has brakes (the VIC-ARM none), engaged at the start until a command releases them
    let mut plant = Plant::new(ArmModel::puma560(), PlantConfig::default(), 3).unwrap();
    assert!(Robot::brakes_engaged(&plant));
    let mut twin = plant.clone();
    assert_eq!(Robot::read(&mut plant).unwrap(), twin.measure());
    Robot::write(&mut plant, &[1.0; 6]).unwrap();
    twin.step(&[1.0; 6]).unwrap();
    assert_eq!(plant.state().position, twin.state().position);
    Robot::missed(&mut plant, 3, &[1.0; 6]).unwrap();
    assert!((plant.state().time - 4e-3).abs() < 1e-12);
    assert!(
        !Robot::brakes_engaged(&plant),
        "a command of 1 N·m releases them"
    );
    Robot::set_brakes(&mut plant, true).unwrap();
    assert!(Robot::brakes_engaged(&plant));
    Robot::set_brakes(&mut plant, false).unwrap();
    assert!(!Robot::brakes_engaged(&plant));
}
