//! Timed plant changes in the experiment loop: applied between ticks at their time, nothing
//! else changed; the loop without changes is the old loop, bit for bit; events reach the sink
//! with the tick they were raised in.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig, EventKind};
use armctl::experiment::{
    run, run_scheduled, ExperimentError, Move, PlantChange, PlantChangeKind, RunOptions, Tick,
};
use armctl::sim::{Plant, PlantConfig, WaterTank};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn setup() -> (Plant, Controller) {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 9).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    (
        plant,
        Controller::new(arm, ControllerConfig::paper()).unwrap(),
    )
}

fn moves() -> Vec<Move> {
    vec![Move::to(&[0.3, 0.6, -0.2, 0.0, 0.0, 0.0])]
}

const OPTS: RunOptions = RunOptions {
    max_duration: 1.5,
    settle: Some(0.2),
};

fn scheduled(
    changes: &[PlantChange],
) -> (Vec<Tick>, Vec<armctl::control::Event>, Vec<(usize, usize)>) {
    let (mut plant, mut ctl) = setup();
    let mut ticks = Vec::new();
    let mut per_tick = Vec::new();
    let events = run_scheduled(&mut plant, &mut ctl, &moves(), changes, &OPTS, |t, ev| {
        per_tick.push((ticks.len(), ev.len()));
        ticks.push(*t);
        Ok(())
    })
    .unwrap();
    (ticks, events, per_tick)
}

fn same(a: &Tick, b: &Tick) -> bool {
    (0..6).all(|j| {
        a.link_position[j].to_bits() == b.link_position[j].to_bits()
            && a.command[j].to_bits() == b.command[j].to_bits()
    })
}

/// With no changes the scheduled loop is `run`'s loop, bit for bit, and it hands each event
/// to the sink once, with the tick it was raised in (catches a refactor of the loop that
/// changes a run, and events handed twice or late).
#[test]
fn without_changes_it_is_the_old_loop() {
    let (mut plant, mut ctl) = setup();
    let old = run(&mut plant, &mut ctl, &moves(), &OPTS).unwrap();
    let (ticks, events, per_tick) = scheduled(&[]);
    assert_eq!(old.ticks.len(), ticks.len());
    assert!(old.ticks.iter().zip(&ticks).all(|(a, b)| a == b));
    assert_eq!(old.events, events);
    assert_eq!(per_tick.iter().map(|(_, n)| n).sum::<usize>(), events.len());
    let mut e = 0;
    for &(k, n) in &per_tick {
        for ev in &events[e..e + n] {
            assert!(
                ev.time <= ticks[k].time + 1e-12 && ev.time > ticks[k].time - 1e-3 - 1e-12,
                "event at {} handed with tick {}",
                ev.time,
                ticks[k].time
            );
        }
        e += n;
    }
    assert!(events
        .iter()
        .any(|e| matches!(e.kind, EventKind::Arrival { .. })));
}

/// A payload set at 0.5 s changes nothing before the step of the tick at 0.5 s and the true
/// motion after it (catches a change applied a tick early or late, or never).
#[test]
fn a_change_applies_between_ticks_at_its_time() {
    let (base, _, _) = scheduled(&[]);
    let p = Payload::from_components(3.0, [0.0; 3], [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0]);
    let (ticks, _, _) = scheduled(&[PlantChange {
        at: 0.5,
        kind: PlantChangeKind::SetPayload(p),
    }]);
    let first = base
        .iter()
        .zip(&ticks)
        .position(|(a, b)| !same(a, b))
        .expect("the payload changed the motion");
    // tick 500 is taken at 0.5 s, before its step: the first the new payload moves is 501
    assert_eq!(first, 501, "first differing tick");
    assert!((ticks[500].time - 0.5).abs() < 1e-9);
    // a drop undoes it from its time on: before the drop the two runs agree
    let (dropped, _, _) = scheduled(&[
        PlantChange {
            at: 0.5,
            kind: PlantChangeKind::SetPayload(p),
        },
        PlantChange {
            at: 0.8,
            kind: PlantChangeKind::DropPayload,
        },
    ]);
    assert!(dropped[..801]
        .iter()
        .zip(&ticks[..801])
        .all(|(a, b)| same(a, b)));
    assert!(!same(&dropped[850], &ticks[850]));
    // the water slows the arm from its time on
    let tank = WaterTank {
        min: [-2.0; 3],
        max: [2.0; 3],
        linear_drag: 40.0,
        quadratic_drag: 0.0,
    };
    let (wet, _, _) = scheduled(&[PlantChange {
        at: 0.2,
        kind: PlantChangeKind::SetMedium(Some(tank)),
    }]);
    assert_eq!(
        base.iter().zip(&wet).position(|(a, b)| !same(a, b)),
        Some(201)
    );
}

/// A change after the last move is waited for before the run settles (catches a run that
/// stops with a change still to come).
#[test]
fn a_pending_change_keeps_the_run_going() {
    let (base, _, _) = scheduled(&[]);
    let late = base.len() as f64 * 1e-3 + 0.05;
    assert!(late < OPTS.max_duration);
    let (ticks, _, _) = scheduled(&[PlantChange {
        at: late,
        kind: PlantChangeKind::DropPayload,
    }]);
    assert!(
        ticks.last().unwrap().time >= late + 0.2 - 1e-9,
        "ended at {} s, the change was at {late} s",
        ticks.last().unwrap().time
    );
}

/// A change at a time that is not a number, and a sink that fails, stop the run with an error
/// that says so.
#[test]
fn bad_changes_and_failing_sinks_are_errors() {
    let (mut plant, mut ctl) = setup();
    let bad = [PlantChange {
        at: f64::NAN,
        kind: PlantChangeKind::DropPayload,
    }];
    let e = run_scheduled(&mut plant, &mut ctl, &moves(), &bad, &OPTS, |_, _| Ok(())).unwrap_err();
    assert!(matches!(e, ExperimentError::Change { index: 0, .. }), "{e}");
    let (mut plant, mut ctl) = setup();
    let mut n = 0;
    let e = run_scheduled(&mut plant, &mut ctl, &moves(), &[], &OPTS, |_, _| {
        n += 1;
        if n == 10 {
            Err("disk full".to_string())
        } else {
            Ok(())
        }
    })
    .unwrap_err();
    assert!(
        matches!(&e, ExperimentError::Sink { time, reason } if reason == "disk full" && (time - 0.009).abs() < 1e-9),
        "{e}"
    );
    assert_eq!(n, 10, "the run stopped at the failing tick");
}
