//! The running-averager experiment of chapter 7, repeated (issue 7, item 14): the paper's move
//! (joints 0–2 by 10°, 2 kg at the flange, 20 % tachometer noise, stiction, backlash) with the
//! averager `Y_n = (U + Y_{n-1} + … + Y_{n-a})/(a + 1)` on the velocity input or on the command
//! output, for memory lengths `a` from 0 to 8; eight seeds each. Prints one table.
//! Run: `cargo bench -p armctl --bench averager`.

use armctl::arm::{ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig, Smoothing};
use armctl::experiment::metrics::{evaluate, Tolerance};
use armctl::experiment::{run, Move, RunOptions};
use armctl::sim::{Plant, PlantConfig, SensorSide};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn main() {
    let d = 10f64.to_radians();
    let target = [Q0[0] + d, Q0[1] + d, Q0[2] + d, 0.0, 0.0, 0.0];
    let arm = ArmModel::vicarm();
    println!("| smoothing | memory a | completed | completion median (s) | worst \\|E₁\\| median (mrad) | mean \\|E₁\\| in motion (mrad) | velocity-error dither (rad/s, rms) | command dither (N·m/tick, rms) | alarms |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, make) in [
        (
            "velocity input",
            Smoothing::VelocityInput as fn(usize) -> Smoothing,
        ),
        (
            "command output",
            Smoothing::CommandOutput as fn(usize) -> Smoothing,
        ),
    ] {
        for a in [0usize, 1, 2, 3, 5, 8] {
            let mut done = 0;
            let mut completion = Vec::new();
            let mut worst = Vec::new();
            let (mut e_sum, mut e_n) = (0.0, 0usize);
            let (mut dv_sum, mut du_sum, mut d_n) = (0.0, 0.0, 0usize);
            let mut alarms = 0;
            let seeds = 8;
            for seed in 0..seeds {
                let mut plant =
                    Plant::new(arm.clone(), PlantConfig::default(), 100 + seed).unwrap();
                plant.reset(&Q0, &[0.0; 6]).unwrap();
                plant
                    .set_payload(Payload::from_components(
                        2.0,
                        [0.0; 3],
                        [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],
                    ))
                    .unwrap();
                let mut cfg = ControllerConfig::paper();
                cfg.servo.smoothing = make(a);
                let mut ctl = Controller::new(arm.clone(), cfg).unwrap();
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
                if o.completed {
                    done += 1;
                    completion.push(o.completion_time.unwrap());
                }
                worst.push(1e3 * o.worst_tracking_error);
                alarms += o.alarms;
                for w in r.ticks.windows(2) {
                    let (p, t) = (&w[0], &w[1]);
                    if t.reference[1].velocity != 0.0 {
                        for j in 0..3 {
                            e_sum += 1e3 * t.integrated_error[j].abs();
                            e_n += 1;
                            // dither: the tick-to-tick change of the velocity error and the command
                            let ev = |k: &armctl::experiment::Tick| {
                                k.reference[j].velocity - k.measured_velocity[j]
                            };
                            dv_sum += (ev(t) - ev(p)).powi(2);
                            du_sum += (t.command[j] - p.command[j]).powi(2);
                            d_n += 1;
                        }
                    }
                }
            }
            completion.sort_by(f64::total_cmp);
            worst.sort_by(f64::total_cmp);
            let med = |v: &Vec<f64>| {
                if v.is_empty() {
                    f64::NAN
                } else {
                    v[v.len() / 2]
                }
            };
            let completion_median = if completion.is_empty() {
                "—".to_string()
            } else {
                format!("{:.3}", med(&completion))
            };
            println!(
                "| {name} | {a} | {done}/{seeds} | {completion_median} | {:.2} | {:.2} | {:.3} | {:.2} | {alarms} |",
                med(&worst),
                e_sum / e_n.max(1) as f64,
                (dv_sum / d_n.max(1) as f64).sqrt(),
                (du_sum / d_n.max(1) as f64).sqrt()
            );
        }
    }
}
