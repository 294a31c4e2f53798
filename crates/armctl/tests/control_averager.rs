//! The running-averager experiment of chapter 7 (issue 7, item 14), repeated on the simulated
//! arm: what `benches/averager.rs` tabulates, asserted. The paper found that smoothing the
//! velocity input with a memory of five or more "sent performance down the drain", and that
//! smoothing the motor currents instead was poor too, better as the memory fell towards one.
//! Here, as there: smoothing quiets the command, and costs tracking; on the command output a
//! long memory breaks the loop.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig, Smoothing};
use armctl::experiment::metrics::{evaluate, Outcome, Tolerance};
use armctl::experiment::{run, Move, RunOptions};
use armctl::sim::{Plant, PlantConfig, SensorSide};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// (outcome, rms tick-to-tick command change of joints 0–2 while moving, N·m)
fn trial(smoothing: Smoothing, seed: u64) -> (Outcome, f64) {
    let d = 10f64.to_radians();
    let target = [Q0[0] + d, Q0[1] + d, Q0[2] + d, 0.0, 0.0, 0.0];
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), seed).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0; 3],
            [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut cfg = ControllerConfig::paper();
    cfg.servo.smoothing = smoothing;
    let mut ctl = Controller::new(arm, cfg).unwrap();
    let r = run(
        &mut plant,
        &mut ctl,
        &[Move::to(&target)],
        &RunOptions {
            max_duration: 3.0,
            settle: None,
        },
    )
    .unwrap();
    let (mut s, mut n) = (0.0, 0);
    for w in r.ticks.windows(2) {
        if w[1].reference[1].velocity != 0.0 {
            for j in 0..3 {
                s += (w[1].command[j] - w[0].command[j]).powi(2);
                n += 1;
            }
        }
    }
    (
        evaluate(&r, &Q0, &target, SensorSide::Motor, &Tolerance::default()),
        (s / n as f64).sqrt(),
    )
}

#[test]
fn smoothing_quiets_the_motors_and_costs_tracking() {
    for seed in [3, 4] {
        let (none, dither_none) = trial(Smoothing::Off, seed);
        let (vel, dither_vel) = trial(Smoothing::VelocityInput(8), seed);
        let (cmd_short, dither_cmd) = trial(Smoothing::CommandOutput(1), seed);
        let (cmd_long, _) = trial(Smoothing::CommandOutput(8), seed);
        eprintln!("seed {seed}: dither off {dither_none:.2}, vel(8) {dither_vel:.2}, cmd(1) {dither_cmd:.2} N·m/tick");
        eprintln!(
            "worst |E1|: off {:.4}, vel(8) {:.4}, cmd(1) {:.4}, cmd(8) {:.4}",
            none.worst_tracking_error,
            vel.worst_tracking_error,
            cmd_short.worst_tracking_error,
            cmd_long.worst_tracking_error
        );
        assert!(none.completed);
        // the averager does what it is for: a quieter command
        assert!(
            dither_vel < 0.3 * dither_none,
            "{dither_vel} vs {dither_none}"
        );
        assert!(
            dither_cmd < 0.6 * dither_none,
            "{dither_cmd} vs {dither_none}"
        );
        // and the delay it brings costs tracking
        assert!(vel.worst_tracking_error > 1.3 * none.worst_tracking_error);
        // a long memory on the command output breaks the loop altogether
        assert!(!cmd_long.completed);
        assert!(cmd_long.worst_tracking_error > 5.0 * none.worst_tracking_error);
    }
}
