//! A gravity-loaded joint starting from its brakes (issue 7, item 13): the PUMA 560's shoulder
//! holds a 4.5 kg payload on its brake; the first command above the release threshold lets go,
//! the limb falls until the servo has built up the torque (the paper: "the brakes release and the
//! limb falls until enough proportional error plus integral error exists to reverse its
//! direction"), and the move still completes. Gravity feed-forward from the nominal model (the
//! arm's own links, never the payload) shortens the fall.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig};
use armctl::experiment::metrics::{evaluate, Tolerance};
use armctl::experiment::{run, Move, RunOptions};
use armctl::sim::{Plant, PlantConfig, SensorSide};

const Q0: [f64; 6] = [0.0, 0.3, -1.2, 0.0, 0.4, 0.0];

/// (sag of joint 1 below where it was held, rad; completed; final error, rad; first tick with the
/// brake released, s)
fn lift(gravity_feedforward: bool) -> (f64, bool, f64, f64) {
    let arm = ArmModel::puma560();
    let cfg = PlantConfig::default();
    assert!(cfg.brakes_engaged_at_start && cfg.brake_release_threshold.is_some());
    let mut plant = Plant::new(arm.clone(), cfg, 2).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            4.5,
            [0.0, 0.0, 0.05],
            [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    assert!(plant.state().brake_engaged[1]);
    // gravity pulls the shoulder towards negative angles here
    let mut g = [0.0; 6];
    arm.gravity_efforts(&Q0, &mut g).unwrap();
    assert!(g[1] > 0.0);
    let mut target = Q0;
    target[1] += 0.1;
    target[2] += 0.1;
    let mut c = ControllerConfig::paper();
    c.servo.feedforward.gravity = gravity_feedforward;
    let mut ctl = Controller::new(arm, c).unwrap();
    let r = run(
        &mut plant,
        &mut ctl,
        &[Move::to(&target)],
        &RunOptions {
            max_duration: 4.0,
            settle: None,
        },
    )
    .unwrap();
    let o = evaluate(&r, &Q0, &target, SensorSide::Motor, &Tolerance::default());
    if !o.completed {
        for e in &r.events {
            eprintln!("{:.4} {:?}", e.time, e.kind);
        }
        eprintln!("{o:?}");
    }
    // the brake let go at the first command above the threshold
    let release = r
        .ticks
        .iter()
        .find(|t| t.command[1].abs() > 0.5)
        .map(|t| t.time)
        .unwrap();
    let lowest = r
        .ticks
        .iter()
        .filter(|t| t.time >= release)
        .map(|t| t.link_position[1])
        .fold(f64::INFINITY, f64::min);
    (Q0[1] - lowest, o.completed, o.final_error, release)
}

/// The fall is there to measure, the move recovers from it, and gravity feed-forward makes it
/// smaller (catches a plant whose brake never releases, a servo that never catches the limb, or
/// a feed-forward of the wrong sign).
#[test]
fn the_limb_falls_when_the_brake_releases_and_is_caught() {
    let (sag, done, err, release) = lift(false);
    let (sag_ff, done_ff, err_ff, _) = lift(true);
    eprintln!("brake released at {release} s; sag {sag:.5} rad without, {sag_ff:.5} rad with gravity feed-forward");
    assert!(release < 0.05);
    assert!(sag > 1e-3, "sag {sag}");
    assert!(done && err <= 1e-3, "completed {done}, final error {err}");
    assert!(done_ff && err_ff <= 1e-3);
    assert!(sag_ff < 0.5 * sag, "{sag_ff} vs {sag}");
}
