//! A stored fingerprint of every bit the plant produces over long runs: the true state and the
//! sensor reading after each of thousands of steps, on arms and configurations that take every
//! path through `Plant::step` (backlash with its sub-steps, coupled joint-side stiction, brakes
//! engaged and released mid-run, a payload attached and dropped, the water tank entered and
//! left, a prismatic joint, sensor noise, quantisation and delay), once with the end stops off
//! and once with them on (the PUMA run drives its shoulder and elbow into their stops).
//!
//! It guards refactorings that claim to leave the simulation unchanged bit for bit (the step's
//! split into named phases, the shared Cholesky, the shared point Jacobian, snapshots): any
//! change of a single rounding anywhere changes the fingerprint. A deliberate change of the
//! physics changes it too; then the new value is recorded here with the reason in the commit.
//! The fingerprint depends on the platform's `sin`/`cos`/`ln` (libm), so it is pinned for
//! x86-64 Linux, where the test suite runs; elsewhere the runs are still compared with each
//! other for determinism but the stored value is not asserted.

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig, WaterTank};

/// FNV-1a over 64-bit words, and counts of what the runs went through (so that the test
/// proves its runs take the paths it claims to guard).
struct Fnv(u64, Seen);

#[derive(Default, Debug)]
struct Seen {
    stuck: usize,
    sliding: usize,
    gear_open: usize,
    gear_touching: usize,
    braked: usize,
    limited: usize,
    in_stop: usize,
}

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325, Seen::default())
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f(&mut self, x: f64) {
        self.word(x.to_bits());
    }
}

/// Take the state and reading after a step under `cmd` into the fingerprint.
// One index across the state's many per-joint arrays reads as the state is laid out.
#[allow(clippy::needless_range_loop)]
fn absorb(h: &mut Fnv, plant: &Plant, cmd: &[f64]) {
    let n = plant.dof();
    let s = plant.state();
    h.f(s.time);
    for i in 0..n {
        for x in [
            s.position[i],
            s.velocity[i],
            s.motor_position[i],
            s.motor_velocity[i],
            s.drive_torque[i],
            s.current[i],
            s.gear_torque[i],
        ] {
            h.f(x);
        }
        if plant.config().end_stops {
            h.f(s.stop_torque[i]);
        }
        h.word(s.brake_engaged[i] as u64 | (s.stuck[i] as u64) << 1);
        let seen = &mut h.1;
        seen.stuck += s.stuck[i] as usize;
        seen.sliding += (!s.stuck[i] && s.velocity[i] != 0.0) as usize;
        seen.braked += s.brake_engaged[i] as usize;
        let backlash = plant.model().joints()[i].drive.backlash > 0.0 && plant.config().backlash;
        seen.gear_open += (backlash && s.gear_torque[i] == 0.0) as usize;
        seen.gear_touching += (backlash && s.gear_torque[i] != 0.0) as usize;
        seen.limited += (s.drive_torque[i].abs() < cmd[i].abs()) as usize;
        seen.in_stop += (s.stop_torque[i] != 0.0) as usize;
    }
    let m = plant.measure();
    h.f(m.time);
    for i in 0..n {
        h.f(m.position[..n][i]);
        h.f(m.velocity[..n][i]);
    }
}

/// A command that keeps every joint moving and reversing: sines of different periods around a
/// constant, scaled per joint.
fn command(k: usize, amplitude: &[f64], offset: &[f64], out: &mut [f64]) {
    let t = k as f64 * 1e-3;
    for i in 0..out.len() {
        let w = std::f64::consts::TAU * (0.7 + 0.37 * i as f64);
        out[i] = offset[i] + amplitude[i] * (w * t).sin();
    }
}

fn tank() -> WaterTank {
    WaterTank {
        min: [-2.0, -2.0, 0.0],
        max: [2.0, 2.0, 0.9],
        linear_drag: 5.0,
        quadratic_drag: 1.0,
    }
}

/// The VICARM (backlash on every joint: sub-steps, rotor coordinates, gear contact) with a
/// payload, in the tank, delayed noisy sensors; the brakes released by command; mid-run the
/// payload is dropped and the arm taken out of the water.
fn vicarm_run(h: &mut Fnv, end_stops: bool) {
    let mut model = ArmModel::vicarm();
    model
        .set_payload(Payload::from_components(
            0.45,
            [0.0, 0.0, 0.03],
            [2e-4, 2e-4, 1e-4, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut cfg = PlantConfig {
        end_stops,
        ..PlantConfig::default()
    };
    cfg.sensors.delay_ticks = 2;
    cfg.medium = Some(tank());
    let mut plant = Plant::new(model, cfg, 11).unwrap();
    plant
        .reset(&[0.2, 0.9, -1.4, 0.3, 0.5, 0.1], &[0.0; 6])
        .unwrap();
    let (amp, off) = (
        [14.0, 18.0, 10.0, 2.5, 2.0, 1.2],
        [0.0, 6.0, 2.0, 0.0, 0.0, 0.0],
    );
    let mut cmd = [0.0; 6];
    for k in 0..4000 {
        command(k, &amp, &off, &mut cmd);
        plant.step(&cmd).unwrap();
        absorb(h, &plant, &cmd);
        if k == 1500 {
            plant.drop_payload();
        }
        if k == 2500 {
            plant.set_medium(None).unwrap();
        }
    }
}

/// The PUMA 560 without backlash: joint-side Coulomb friction and stiction on every joint,
/// solved together (the coupled friction path); the brakes released, engaged for a while (one
/// of them released early) and released again, by call; a payload attached mid-run.
fn puma_run(h: &mut Fnv, end_stops: bool) {
    let cfg = PlantConfig {
        brake_release_threshold: None,
        medium: Some(tank()),
        end_stops,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(ArmModel::puma560(), cfg, 5).unwrap();
    plant
        .reset(&[0.3, 0.5, -0.8, 0.2, 0.4, 0.1], &[0.0; 6])
        .unwrap();
    plant.set_brakes(false);
    let (amp, off) = (
        [40.0, 50.0, 20.0, 3.0, 3.0, 2.0],
        [0.0, 40.0, 10.0, 0.0, 0.0, 0.0],
    );
    let mut cmd = [0.0; 6];
    for k in 0..4000 {
        command(k, &amp, &off, &mut cmd);
        plant.step(&cmd).unwrap();
        absorb(h, &plant, &cmd);
        if k == 1000 {
            plant.set_brakes(true);
        }
        if k == 1300 {
            plant.set_brake(2, false).unwrap();
        }
        if k == 1600 {
            plant.set_brakes(false);
            plant
                .set_payload(Payload::from_components(
                    3.0,
                    [0.0, 0.0, 0.05],
                    [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
                ))
                .unwrap();
        }
    }
}

/// The Stanford arm (a prismatic joint) as rigid body with rotor inertia, exact sensors, and
/// the PUMA as rigid body alone: the paths without friction (and without end stops, which the
/// rigid body leaves out: these arms swing far past their ranges).
fn frictionless_runs(h: &mut Fnv) {
    let mut cfg = PlantConfig::rigid_body();
    cfg.armature = true;
    let mut plant = Plant::new(ArmModel::stanford(), cfg, 0).unwrap();
    plant
        .reset(&[0.1, 0.4, 0.6, 0.2, 0.3, 0.1], &[0.0; 6])
        .unwrap();
    let (amp, off) = (
        [20.0, 30.0, 40.0, 2.0, 2.0, 1.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let mut cmd = [0.0; 6];
    for k in 0..2000 {
        command(k, &amp, &off, &mut cmd);
        plant.step(&cmd).unwrap();
        absorb(h, &plant, &cmd);
    }
    let mut plant = Plant::new(
        ArmModel::puma560().rigid_body_only(),
        PlantConfig::rigid_body(),
        0,
    )
    .unwrap();
    plant
        .reset(&[0.0, 0.3, -0.5, 0.4, 0.3, 0.2], &[0.0; 6])
        .unwrap();
    for _ in 0..2000 {
        plant.step(&[0.0; 6]).unwrap();
        absorb(h, &plant, &[0.0; 6]);
    }
}

fn fingerprint(end_stops: bool) -> u64 {
    let mut h = Fnv::new();
    vicarm_run(&mut h, end_stops);
    puma_run(&mut h, end_stops);
    frictionless_runs(&mut h);
    let s = &h.1;
    println!("{s:?}");
    for (what, count) in [
        ("stuck", s.stuck),
        ("sliding", s.sliding),
        ("gear gap open", s.gear_open),
        ("gear teeth touching", s.gear_touching),
        ("braked", s.braked),
        ("drive torque limited", s.limited),
    ] {
        assert!(
            count > 100,
            "the runs should see {what} often: {count} joint-steps"
        );
    }
    if end_stops {
        assert!(
            s.in_stop > 100,
            "the runs should press joints into their stops often: {} joint-steps",
            s.in_stop
        );
    } else {
        assert_eq!(s.in_stop, 0, "no stop without end stops");
    }
    h.0
}

/// The value recorded before the plant step was split into phases. History: 0x3e67117a6cd31bf2
/// at commit 13bbd70; changed once, when the water tank took its joint axes from the
/// kinematics' point Jacobian (the axis before the joint's own turn rather than after it: the
/// same line, rounded differently; the drag matrices differ by at most 1.1e-15 of their
/// largest entry over 3000 random states of three arms). Since the end stops came it is the
/// value of the runs with `end_stops: false`, unchanged by them: a plant without stops, or one
/// whose joints stay within their ranges, computes every bit as before.
const RECORDED: u64 = 0xa72d_0bfb_b615_1ff8;

/// The same runs with the end stops on (the default), recorded when they came; their PUMA run
/// presses its shoulder and elbow into their stops (they went 0.9 rad past their ranges
/// without them).
const RECORDED_WITH_END_STOPS: u64 = 0x8c77_bd45_c451_4920;

#[test]
fn long_runs_reproduce_the_recorded_bits() {
    for (end_stops, recorded) in [(false, RECORDED), (true, RECORDED_WITH_END_STOPS)] {
        let a = fingerprint(end_stops);
        println!("plant fingerprint with end_stops = {end_stops}: {a:#018x}");
        assert_eq!(
            a,
            fingerprint(end_stops),
            "two runs of the same seeds differ"
        );
        if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
            assert_eq!(
                a, recorded,
                "the plant's output changed (end_stops = {end_stops}): {a:#018x}"
            );
        }
    }
}
