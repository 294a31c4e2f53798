//! `ExternalRun`, the experiment loop for a plant the caller steps (MuJoCo, hardware), is the
//! loop of `experiment::run`: the built-in plant stepped by hand through it records the same
//! run, tick for tick and event for event, bit for bit.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig, EventKind};
use armctl::experiment::{run, ExperimentError, ExternalRun, Move, Run, RunOptions, TrueState};
use armctl::signals::SignalError;
use armctl::sim::{Plant, PlantConfig};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn setup() -> (Plant, Controller) {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 11).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    // the paper's experiment: 2 kg the controller is not told of, so it alarms and replans
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0; 3],
            [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut cfg = ControllerConfig::paper();
    cfg.supervisor.replan_latency = 0.02;
    (plant, Controller::new(arm, cfg).unwrap())
}

fn moves() -> Vec<Move> {
    let d = 10f64.to_radians();
    // given out of order: both loops sort them by time
    vec![
        Move {
            at: 1.2,
            position: vec![0.0, 0.3, -0.4, 0.0, 0.0, 0.0],
            velocity: None,
        },
        Move {
            at: 0.0,
            position: vec![d, 0.3 + d, -0.4 + d, 0.0, 0.0, 0.0],
            velocity: None,
        },
    ]
}

fn by_hand(plant: &mut Plant, ctl: &mut Controller, moves: &[Move], opts: &RunOptions) -> Run {
    let mut ext = ExternalRun::new(ctl, moves, opts).unwrap();
    while !ext.finished() {
        let t = plant.state().time;
        let m = plant.measure();
        let s = plant.state();
        let truth = TrueState {
            link_position: s.position,
            link_velocity: s.velocity,
            motor_position: s.motor_position,
            motor_velocity: s.motor_velocity,
            drive_torque: s.drive_torque,
        };
        let tau = ext.tick(ctl, t, &m, &truth).unwrap();
        plant.step(&tau).unwrap();
    }
    ext.into_run()
}

fn bits(r: &Run) -> Vec<u64> {
    r.ticks
        .iter()
        .flat_map(|t| {
            let mut v = vec![t.time.to_bits(), t.measurement_time.to_bits()];
            for j in 0..r.dof {
                v.extend(
                    [
                        t.command[j],
                        t.link_position[j],
                        t.motor_velocity[j],
                        t.drive_torque[j],
                        t.integrated_error[j],
                        t.reference[j].velocity,
                    ]
                    .map(f64::to_bits),
                );
            }
            v
        })
        .collect()
}

#[test]
fn the_built_in_plant_stepped_by_hand_records_the_run_of_experiment_run() {
    for opts in [
        RunOptions {
            max_duration: 4.0,
            settle: Some(0.3),
        },
        RunOptions {
            max_duration: 0.7,
            settle: None,
        },
    ] {
        let (mut plant, mut ctl) = setup();
        let old = run(&mut plant, &mut ctl, &moves(), &opts).unwrap();
        let (mut plant, mut ctl) = setup();
        let new = by_hand(&mut plant, &mut ctl, &moves(), &opts);
        assert_eq!(new.ticks.len(), old.ticks.len(), "{opts:?}");
        assert_eq!(bits(&new), bits(&old));
        assert_eq!(new, old, "every field of every tick, and the events");
        // the run is the paper's: it alarmed and replanned, so the events are not trivial
        assert!(
            old.events
                .iter()
                .any(|e| matches!(e.kind, EventKind::Replan { .. })),
            "{:?}",
            old.events
        );
    }
    // the settle rule stopped the first run before its cap
    let (mut plant, mut ctl) = setup();
    let r = by_hand(
        &mut plant,
        &mut ctl,
        &moves(),
        &RunOptions {
            max_duration: 30.0,
            settle: Some(0.3),
        },
    );
    assert!(r.ticks.len() < 5000, "{}", r.ticks.len());
}

#[test]
fn refusals_name_what_is_wrong() {
    let (_, ctl) = setup();
    let bad = [Move {
        at: f64::NAN,
        position: Q0.to_vec(),
        velocity: None,
    }];
    assert!(matches!(
        ExternalRun::new(&ctl, &bad, &RunOptions::default()),
        Err(ExperimentError::Move { index: 0, .. })
    ));
    assert_eq!(
        TrueState::rigid(&[0.0; 3], &[0.0; 2], &[0.0; 3]),
        Err(SignalError::Length {
            what: "true velocities",
            expected: 3,
            got: 2
        })
    );
    assert!(matches!(
        TrueState::rigid(&[], &[], &[]),
        Err(SignalError::JointCount { got: 0, .. })
    ));
    let s = TrueState::rigid(&[1.0, 2.0], &[3.0, 4.0], &[5.0, 6.0]).unwrap();
    assert_eq!(
        (
            s.motor_position[1],
            s.motor_velocity[0],
            s.drive_torque[1],
            s.link_position[2]
        ),
        (2.0, 3.0, 6.0, 0.0)
    );
    // a controller of another arm
    let mut ext = ExternalRun::new(&ctl, &[], &RunOptions::default()).unwrap();
    let mut other = Controller::new(
        ArmModel::vicarm(),
        ControllerConfig {
            dt: 2e-3,
            ..ControllerConfig::paper()
        },
    )
    .unwrap();
    let m = armctl::signals::Measurement::new(0.0, &Q0, &[0.0; 6]).unwrap();
    let truth = TrueState::rigid(&Q0, &[0.0; 6], &[0.0; 6]).unwrap();
    assert!(
        matches!(ext.tick(&mut other, 0.0, &m, &truth), Err(ExperimentError::Mismatch { controller_dt, .. }) if controller_dt == 2e-3)
    );
    assert!(ext.run().ticks.is_empty());
}
