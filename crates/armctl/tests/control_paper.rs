//! The paper's experiment on the simulated VIC-ARM: joints 0–2 move 10° each with a payload
//! far above the arm's rating, 20 % tachometer noise, stiction and backlash; the supervisor
//! sounds the alarm, replans every joint and the arm hovers through the paper's 20 ms of
//! planning; every joint arrives, together, within tolerance.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{ControlState, Controller, ControllerConfig, EventKind};
use armctl::experiment::metrics::{evaluate, Tolerance};
use armctl::experiment::{run, Move, Run, RunOptions};
use armctl::sim::{Plant, PlantConfig, SensorSide};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn target() -> [f64; 6] {
    let d = 10f64.to_radians();
    [Q0[0] + d, Q0[1] + d, Q0[2] + d, 0.0, 0.0, 0.0]
}

/// 2 kg at the flange: over four times the arm's rated pound.
fn paper_run(latency: f64, supervisor: bool, seed: u64) -> Run {
    let arm = ArmModel::vicarm();
    let cfg = PlantConfig::default();
    assert_eq!(cfg.sensors.velocity_noise, 0.2);
    assert!(cfg.stiction && cfg.backlash);
    let mut plant = Plant::new(arm.clone(), cfg, seed).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0, 0.0, 0.0],
            [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut c = ControllerConfig::paper();
    c.supervisor.replan_latency = latency;
    c.supervisor.enabled = supervisor;
    let mut ctl = Controller::new(arm, c).unwrap();
    run(
        &mut plant,
        &mut ctl,
        &[Move::to(&target())],
        &RunOptions {
            max_duration: 4.0,
            settle: Some(0.5),
        },
    )
    .unwrap()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

const SEEDS: [u64; 5] = [11, 12, 13, 14, 15];

/// Alarm, replan, hover, and every joint within 1 mrad at rest, the three moving joints
/// settling within a few milliseconds of one another (catches a supervisor that never fires, a
/// replan that leaves a joint behind, or a hover that drops the arm). Five seeds: the noise
/// makes single runs differ.
#[test]
fn the_paper_experiment() {
    let mut spreads = Vec::new();
    for seed in SEEDS {
        let r = paper_run(0.02, true, seed);
        let alarms = r
            .events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::Alarm { .. }))
            .count();
        let replans = r
            .events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::Replan { .. }))
            .count();
        let hovers: Vec<f64> = r
            .events
            .iter()
            .filter_map(|e| match e.kind {
                EventKind::Hover { duration } => Some(duration),
                _ => None,
            })
            .collect();
        assert!(
            alarms >= 1 && replans >= 1,
            "seed {seed}: alarms {alarms}, replans {replans}"
        );
        assert_eq!(hovers.len(), replans);
        assert!(hovers.iter().all(|&d| d == 0.02));
        let o = evaluate(&r, &Q0, &target(), SensorSide::Motor, &Tolerance::default());
        assert!(o.completed, "seed {seed}: {o:?}");
        assert!(o.final_error <= 1e-3);
        spreads.push(o.arrival_spread.unwrap());
        // the replanned move arrives later than first planned, but not much: it was eased, not
        // abandoned
        let first = r
            .events
            .iter()
            .find_map(|e| match e.kind {
                EventKind::Started { time_to_go, .. } => Some(time_to_go),
                _ => None,
            })
            .unwrap();
        let done = o.completion_time.unwrap();
        if !(done < 2.5 * first) {
            for e in &r.events {
                eprintln!("{:.4} {:?}", e.time, e.kind);
            }
            eprintln!("{o:?}");
        }
        assert!(
            done > first && done < 2.5 * first,
            "seed {seed}: done at {done} s, first planned {first} s"
        );
    }
    eprintln!("arrival spreads {spreads:?}");
    assert!(median(spreads) <= 0.02);
}

/// While hovering, every joint's reference holds the velocity it had when the alarm came, and
/// the command does not step when the hover begins or ends more than it does in ordinary
/// ticks (catches a hover at rest, a reference that jumps to the measured state without the
/// bumpless offset, or a new plan that does not start where the hover is).
#[test]
fn the_hover_holds_the_last_velocity_and_switches_bumplessly() {
    let r = paper_run(0.02, true, 11);
    let n = 6;
    let mut hovering_runs = 0;
    let mut k = 0;
    while k < r.ticks.len() {
        if r.ticks[k].state != ControlState::Hovering {
            k += 1;
            continue;
        }
        hovering_runs += 1;
        let start = k;
        while k < r.ticks.len() && r.ticks[k].state == ControlState::Hovering {
            k += 1;
        }
        let hover = &r.ticks[start..k];
        assert!(
            hover.len() >= 19 && hover.len() <= 21,
            "{} ticks",
            hover.len()
        );
        for j in 0..n {
            let v0 = hover[0].reference[j].velocity;
            for (i, t) in hover.iter().enumerate() {
                assert_eq!(t.reference[j].velocity, v0);
                let want = hover[0].reference[j].position + v0 * (t.time - hover[0].time);
                assert!(
                    (t.reference[j].position - want).abs() < 1e-12,
                    "joint {j}, tick {i}"
                );
            }
            // the hover's velocity is the moving joints' own, measured: within 20 % of the shaft's
            // true mean velocity over the 8 ticks it was fitted to (the reading has 20 % noise,
            // the shaft rattles in its backlash), and nearer to it than the plan's velocity was
            let w = &r.ticks[start - 8..start];
            let truth = w.iter().map(|t| t.motor_velocity[j]).sum::<f64>() / 8.0;
            let planned = r.ticks[start - 1].reference[j].velocity;
            if j < 3 && truth.abs() > 0.05 {
                assert!(
                    (v0 - truth).abs() < 0.2 * truth.abs(),
                    "joint {j}: hover {v0}, true {truth}"
                );
                if (planned - truth).abs() > 0.1 * truth.abs() {
                    assert!(
                        (v0 - truth).abs() < (planned - truth).abs(),
                        "joint {j}: hover {v0}, plan {planned}, true {truth}"
                    );
                }
            }
        }
        // the plan after the hover starts where the hover ends
        if k < r.ticks.len() {
            let (a, b) = (&r.ticks[k - 1], &r.ticks[k]);
            for j in 0..n {
                let dv = (b.reference[j].velocity - a.reference[j].velocity).abs();
                assert!(
                    dv < 0.05,
                    "joint {j}: velocity step {dv} at the end of the hover"
                );
            }
        }
    }
    assert!(hovering_runs >= 1);
    let o = evaluate(&r, &Q0, &target(), SensorSide::Motor, &Tolerance::default());
    assert!(
        o.largest_switch_step <= o.largest_ordinary_step,
        "{} > {}",
        o.largest_switch_step,
        o.largest_ordinary_step
    );
}

/// The same servo on the fixed nominal plan, without the supervisor, shows what the paper
/// describes: the error grows to several times what the adaptive run lets it reach, and the
/// joints arrive further apart (medians over five seeds).
#[test]
fn without_the_supervisor_the_arm_lags() {
    let tol = Tolerance::default();
    let (mut worst_f, mut worst_a, mut spread_f, mut spread_a) = (vec![], vec![], vec![], vec![]);
    for seed in SEEDS {
        let f = evaluate(
            &paper_run(0.0, false, seed),
            &Q0,
            &target(),
            SensorSide::Motor,
            &tol,
        );
        let a = evaluate(
            &paper_run(0.0, true, seed),
            &Q0,
            &target(),
            SensorSide::Motor,
            &tol,
        );
        assert_eq!(f.alarms, 0);
        worst_f.push(f.worst_tracking_error);
        worst_a.push(a.worst_tracking_error);
        spread_f.push(f.arrival_spread.unwrap_or(f64::INFINITY));
        spread_a.push(a.arrival_spread.unwrap_or(f64::INFINITY));
    }
    eprintln!("worst |E1| fixed {worst_f:?} adaptive {worst_a:?}\nspread fixed {spread_f:?} adaptive {spread_a:?}");
    let (wf, wa) = (median(worst_f), median(worst_a));
    assert!(
        wf > 2.0 * wa && wf > 0.01,
        "worst tracking error fixed {wf} vs adaptive {wa}"
    );
    let (sf, sa) = (median(spread_f), median(spread_a));
    assert!(sf > sa, "spread fixed {sf} vs adaptive {sa}");
}

/// The same seed gives the same run, bit for bit (the noise, the fits, the replans).
#[test]
fn the_run_is_deterministic() {
    let a = paper_run(0.02, true, 5);
    let b = paper_run(0.02, true, 5);
    assert_eq!(a.ticks.len(), b.ticks.len());
    for (x, y) in a.ticks.iter().zip(&b.ticks) {
        for j in 0..6 {
            assert_eq!(x.command[j].to_bits(), y.command[j].to_bits());
            assert_eq!(x.link_position[j].to_bits(), y.link_position[j].to_bits());
        }
    }
    assert_eq!(a.events, b.events);
}
