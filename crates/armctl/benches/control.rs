//! The controller's 1 kHz path, six joints of the paper's arm:
//!
//! * `tick` — one `update` while following a plan, no alarm;
//! * `replan tick` — the update that sounds the alarm: slope fits, easing, the replan of every
//!   joint (each iteration starts from a clone of the controller one tick before);
//! * `tick, model scheme` — one `update` of the model-based scheme (model feed-forward, the observer,
//!   gains scheduled with the pose), on the paper's arm and on the seven-joint arm of
//!   `tests/data/arm7.urdf` (with the payload identification, and with its estimate fed forward);
//! * `tick + plant step` — the closed loop, every effect of the plant on;
//! * `10 s move` — a whole closed-loop simulation of a 10 s move (1e4 ticks).

use armctl::arm::{ArmModel, Payload};
use armctl::control::{ControlState, Controller, ControllerConfig, JerkLimits};
use armctl::signals::Measurement;
use armctl::sim::{Plant, PlantConfig};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::hint::black_box;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// Rate at which joint 1 falls behind its plan in the ticks before the alarm, rad/s: 9 mrad
/// over 50 ticks, read consistently by encoder and tachometer (so no sensor check objects).
const LAG_RATE: f64 = 0.18;

/// A controller on `arm` 50 ticks into a move of joints 0–2 by 0.17 rad from `home` (rad),
/// joint 1 lagging `LAG_RATE·t` behind its plan.
fn moving_controller(arm: ArmModel, home: &[f64], config: ControllerConfig) -> (Controller, f64) {
    let n = home.len();
    let mut c = Controller::new(arm, config).unwrap();
    c.update(0.0, &Measurement::new(0.0, home, &vec![0.0; n]).unwrap())
        .unwrap();
    let mut t = home.to_vec();
    for j in 0..3 {
        t[j] += 0.17;
    }
    c.move_to(&t, None).unwrap();
    let mut time = 0.0;
    for _ in 0..50 {
        time += 1e-3;
        let mut p: Vec<f64> = c.reference().iter().map(|r| r.position).collect();
        let mut v: Vec<f64> = c.reference().iter().map(|r| r.velocity).collect();
        p[1] -= LAG_RATE * time;
        v[1] -= LAG_RATE;
        c.update(time, &Measurement::new(time, &p, &v).unwrap())
            .unwrap();
    }
    (c, time)
}

/// Time `update` of `config` on `arm` while it follows a slow plan exactly, to and fro between
/// `home` (rad) and 0.5 rad further on joints 0–2.
fn ordinary_tick<const N: usize>(
    cr: &mut Criterion,
    name: &str,
    arm: ArmModel,
    home: [f64; N],
    mut config: ControllerConfig,
) {
    assert_eq!(arm.dof(), N);
    config.max_velocity = Some(vec![0.02; N]);
    let mut c = Controller::new(arm, config).unwrap();
    c.update(0.0, &Measurement::new(0.0, &home, &[0.0; N]).unwrap())
        .unwrap();
    let mut far = home;
    for j in 0..3 {
        far[j] += 0.5;
    }
    let mut t = 0.0;
    cr.bench_function(name, |b| {
        b.iter(|| {
            if c.state() == ControlState::Holding || c.state() == ControlState::Idle {
                let back = if c.reference()[0].position > home[0] + 0.25 {
                    home
                } else {
                    far
                };
                c.move_to(&back, None).unwrap();
            }
            t += 1e-3;
            let p: [f64; N] = core::array::from_fn(|j| c.reference()[j].position);
            let v: [f64; N] = core::array::from_fn(|j| c.reference()[j].velocity);
            black_box(c.update(t, &Measurement::new(t, &p, &v).unwrap()).unwrap())
        })
    });
    assert_ne!(
        c.state(),
        ControlState::Fault,
        "{:?}",
        c.events().collect::<Vec<_>>()
    );
}

/// The seven-joint arm of `tests/data/arm7.urdf` and a bent pose of it (rad).
fn seven() -> (ArmModel, [f64; 7]) {
    let arm =
        ArmModel::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/arm7.urdf"))
            .unwrap();
    (arm, [0.0, 0.3, 0.0, -1.5, 0.0, 1.5, 0.0])
}

/// Time the tick on which joint 1, lagging its plan, sounds the alarm and every joint is
/// replanned (`config`'s order) from the measured state.
fn replan_tick(
    cr: &mut Criterion,
    name: &str,
    arm: ArmModel,
    home: &[f64],
    config: ControllerConfig,
) {
    let (c1, t1) = moving_controller(arm, home, config);
    let n = home.len();
    let t_alarm = t1 + 1e-3;
    let mut p: Vec<f64> = c1.reference().iter().map(|r| r.position).collect();
    let mut v: Vec<f64> = c1.reference().iter().map(|r| r.velocity).collect();
    p[1] -= 0.012;
    v[1] -= LAG_RATE;
    assert_eq!(p.len(), n);
    let reading = Measurement::new(t_alarm, &p, &v).unwrap();
    {
        let mut probe = c1.clone();
        probe.update(t_alarm, &reading).unwrap();
        assert_eq!(
            probe.state(),
            ControlState::Moving,
            "{:?}",
            probe.events().collect::<Vec<_>>()
        );
        assert!(
            probe
                .events()
                .any(|e| matches!(e.kind, armctl::control::EventKind::Replan { .. })),
            "the benchmarked tick must replan"
        );
        assert_eq!(
            probe.trajectory().order(),
            if probe.third_order() { 3 } else { 2 }
        );
    }
    // each iteration clones the controller of the tick before and times the update alone
    cr.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            for _ in 0..iters {
                let mut c = c1.clone();
                let start = std::time::Instant::now();
                black_box(c.update(t_alarm, &reading).unwrap());
                total += start.elapsed();
            }
            total
        })
    });
}

fn bench(cr: &mut Criterion) {
    // an ordinary tick of each scheme: the arm follows a slow plan (25 s long) exactly; a new
    // one is queued whenever it ends
    ordinary_tick(
        cr,
        "control/tick (6 joints, moving)",
        ArmModel::vicarm(),
        Q0,
        ControllerConfig::paper(),
    );
    ordinary_tick(
        cr,
        "control/tick, model scheme (6 joints, moving)",
        ArmModel::vicarm(),
        Q0,
        ControllerConfig::model(),
    );
    // the default scheme on seven joints: the observer, the payload identification, the model's
    // feed-forward; and with the identified payload fed forward too
    let (arm7, home7) = seven();
    ordinary_tick(
        cr,
        "control/tick, model scheme (7 joints, moving)",
        arm7.clone(),
        home7,
        ControllerConfig::model(),
    );
    let mut with_payload = ControllerConfig::model();
    with_payload.servo.feedforward.payload = true;
    ordinary_tick(
        cr,
        "control/tick, model scheme + payload feed-forward (7 joints, moving)",
        arm7,
        home7,
        with_payload,
    );

    // the tick that replans: joint 1 has fallen 12 mrad behind its plan (3 mrad of it in this
    // tick, within what the encoder-jump check allows); second order on the paper's arm, and
    // third order (jerk-limited plans, issue 15's aim: under 10 us at seven joints)
    replan_tick(
        cr,
        "control/replan tick (alarm, fits, ease, replan of 6 joints)",
        ArmModel::vicarm(),
        &Q0,
        ControllerConfig::paper(),
    );
    let third = |n: usize| ControllerConfig {
        jerk: JerkLimits::Given(vec![50.0; n]),
        ..ControllerConfig::paper()
    };
    replan_tick(
        cr,
        "control/replan tick, third order (6 joints)",
        ArmModel::vicarm(),
        &Q0,
        third(6),
    );
    let (arm7, home7) = seven();
    replan_tick(
        cr,
        "control/replan tick, third order (7 joints)",
        arm7,
        &home7,
        third(7),
    );

    // the closed loop: controller and plant, every effect on, a payload the arm was not told of
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 3).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            1.0,
            [0.0; 3],
            [4e-4, 4e-4, 4e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut ctl = Controller::new(arm.clone(), ControllerConfig::paper()).unwrap();
    let step = |plant: &mut Plant, ctl: &mut Controller| {
        let t = plant.state().time;
        let m = plant.measure();
        let tau = ctl.update(t, &m).unwrap();
        plant.step(&tau).unwrap();
    };
    step(&mut plant, &mut ctl);
    let mut target = Q0;
    for j in 0..3 {
        target[j] += 0.17;
    }
    ctl.move_to(&target, None).unwrap();
    cr.bench_function("control/tick + plant step (vicarm, every effect)", |b| {
        b.iter(|| {
            // keep it moving: a new move whenever the last is held
            if ctl.state() == ControlState::Holding {
                let back = if ctl.reference()[0].position > 0.1 {
                    Q0
                } else {
                    target
                };
                ctl.move_to(&back, None).unwrap();
            }
            step(&mut plant, &mut ctl)
        })
    });

    // a 10 s move, simulated whole
    cr.bench_function("control/10 s move, closed loop (1e4 ticks)", |b| {
        b.iter_batched_ref(
            || {
                let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 3).unwrap();
                plant.reset(&Q0, &[0.0; 6]).unwrap();
                let mut c = ControllerConfig::paper();
                // slow enough to take 10 s over a long way
                c.max_velocity = Some(vec![0.2; 6]);
                let mut ctl = Controller::new(arm.clone(), c).unwrap();
                step(&mut plant, &mut ctl);
                let mut far = Q0;
                far[0] = 1.9;
                let a = ctl.move_to(&far, None).unwrap();
                assert!(
                    (a.trajectory.duration() - 10.0).abs() < 1.0,
                    "{}",
                    a.trajectory.duration()
                );
                (plant, ctl)
            },
            |(plant, ctl)| {
                for _ in 0..10_000 {
                    step(plant, ctl);
                }
            },
            BatchSize::LargeInput,
        )
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
