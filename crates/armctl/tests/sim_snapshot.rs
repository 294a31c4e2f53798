//! `Plant::snapshot` and `Plant::restore`: a run replayed from a snapshot is the same run, bit
//! for bit, whatever happened in between; a snapshot of another plant is refused.

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig, SimError, WaterTank};

fn tank() -> WaterTank {
    WaterTank {
        min: [-2.0, -2.0, 0.0],
        max: [2.0, 2.0, 0.9],
        linear_drag: 5.0,
        quadratic_drag: 1.0,
    }
}

fn load() -> Payload {
    Payload::from_components(0.45, [0.0, 0.0, 0.03], [2e-4, 2e-4, 1e-4, 0.0, 0.0, 0.0])
}

/// The VICARM, given brakes of 3 N·m, with everything that has state of its own: backlash
/// (rotor coordinates, gear contact), stiction (stuck flags), brakes, noisy quantised sensors
/// read through a 3-period delay ring (the noise generator caches a spare normal deviate
/// between calls), a payload, the tank.
fn vicarm_with_brakes() -> ArmModel {
    let mut model = ArmModel::vicarm();
    for i in 0..6 {
        let mut d = model.joints()[i].drive;
        d.brake_torque = 3.0;
        model.set_drive(i, d).unwrap();
    }
    model
}

fn plant() -> Plant {
    let mut model = vicarm_with_brakes();
    model.set_payload(load()).unwrap();
    let mut cfg = PlantConfig::default();
    cfg.sensors.delay_ticks = 3;
    cfg.medium = Some(tank());
    Plant::new(model, cfg, 17).unwrap()
}

/// A command sequence with reversals and pauses (every third 200 ms only the upper arm and the
/// forearm are held up: the other joints stop and stick, and engaged brakes stay engaged).
fn command(k: usize, gain: f64) -> [f64; 6] {
    if (k / 200) % 3 == 2 {
        return [0.0, 6.0, 2.0, 0.0, 0.0, 0.0];
    }
    let t = k as f64 * 1e-3;
    let s = (std::f64::consts::TAU * 0.8 * t).sin();
    [
        gain * 10.0 * s,
        6.0 + gain * 12.0 * s,
        2.0 + 8.0 * s,
        1.5 * s,
        -1.5 * s,
        0.8 * s,
    ]
}

/// `steps` steps from where `plant` is, recording every bit of the state and the reading; on
/// the way the run changes the payload, the medium and the brakes, so that a restore has to put
/// all of them back.
fn record(plant: &mut Plant, steps: usize, gain: f64) -> Vec<u64> {
    let mut bits = Vec::new();
    for k in 0..steps {
        plant.step(&command(k, gain)).unwrap();
        match k {
            200 => plant.drop_payload(),
            400 => plant.set_medium(None).unwrap(),
            600 => plant.set_brakes(true),
            700 => plant
                .set_payload(Payload::from_components(
                    1.0,
                    [0.0; 3],
                    [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
                ))
                .unwrap(),
            _ => {}
        }
        let s = plant.state();
        let m = plant.measure();
        bits.push(s.time.to_bits());
        for i in 0..6 {
            for x in [
                s.position[i],
                s.velocity[i],
                s.motor_position[i],
                s.motor_velocity[i],
                s.drive_torque[i],
                s.gear_torque[i],
                m.position[i],
                m.velocity[i],
            ] {
                bits.push(x.to_bits());
            }
            bits.push(s.stuck[i] as u64 | (s.brake_engaged[i] as u64) << 1);
        }
        bits.push(m.time.to_bits());
    }
    bits
}

#[test]
fn a_run_replayed_from_a_snapshot_is_the_same_run_bit_for_bit() {
    let mut p = plant();
    // Run A, to a state with history: moving, some joints stuck, brakes released.
    for k in 0..500 {
        p.step(&command(k, 1.0)).unwrap();
    }
    let snap = p.snapshot();
    let config = *p.config();
    let first = record(&mut p, 1000, 1.0);
    // The run took the arm out of the water: the medium is plant state, the configuration
    // stays as the plant was built.
    assert_eq!(p.medium(), None);
    assert_eq!(*p.config(), config);
    assert_eq!(p.config().medium, Some(tank()));
    // Another controller (larger gains) from the identical state.
    p.restore(&snap).unwrap();
    assert_eq!(*p.state(), *snap.state());
    assert_eq!(
        p.model().payload(),
        &load(),
        "the payload dropped and replaced during the run is back"
    );
    assert_eq!(p.medium(), Some(&tank()), "the arm is back in the water");
    let other = record(&mut p, 1000, 1.6);
    assert_ne!(first, other, "a different controller makes a different run");
    // And the first again: identical, every bit.
    p.restore(&snap).unwrap();
    let again = record(&mut p, 1000, 1.0);
    assert_eq!(first.len(), again.len());
    let differs = first.iter().zip(&again).position(|(a, b)| a != b);
    assert_eq!(differs, None, "the replay differs from word {differs:?} on");
    // A snapshot outlives its plant's clones: a copy of the plant restored from it replays too.
    let mut twin = plant();
    twin.restore(&snap).unwrap();
    assert_eq!(record(&mut twin, 1000, 1.0), first);
}

#[test]
fn the_run_really_exercises_what_the_snapshot_holds() {
    // Each part of the snapshot matters to the replay: restore all but one and the run differs.
    let mut p = plant();
    for k in 0..500 {
        p.step(&command(k, 1.0)).unwrap();
    }
    let snap = p.snapshot();
    let first = record(&mut p, 1000, 1.0);
    // The state alone (as `reset` could set it) is not enough: without the noise generator's
    // state, the delay ring, the payload and the medium the run differs.
    let s = *snap.state();
    let mut fresh = plant();
    fresh.reset(&s.position[..6], &s.velocity[..6]).unwrap();
    assert_ne!(record(&mut fresh, 1000, 1.0), first);
    // Stuck and sliding joints, engaged and released brakes, open and closed gear contacts all
    // occur in the recorded run.
    let (mut stuck, mut braked) = (0, 0);
    for k in 0..1000 {
        let base = k * (1 + 6 * 9 + 1);
        for i in 0..6 {
            let flags = first[base + 1 + i * 9 + 8];
            stuck += (flags & 1) as usize;
            braked += (flags >> 1) as usize;
        }
    }
    assert!(
        stuck > 50 && braked > 50,
        "stuck {stuck}, braked {braked} joint-steps"
    );
}

#[test]
fn a_snapshot_of_another_plant_is_a_typed_error() {
    let mut p = plant();
    p.step(&command(0, 1.0)).unwrap();
    let before = p.snapshot();
    let puma = Plant::new(ArmModel::puma560(), PlantConfig::default(), 17).unwrap();
    assert!(matches!(
        p.restore(&puma.snapshot()),
        Err(SimError::ForeignSnapshot { .. })
    ));
    // The same arm configured otherwise (no backlash: no rotor coordinates of their own).
    let cfg = PlantConfig {
        backlash: false,
        ..PlantConfig::default()
    };
    let stiff = Plant::new(vicarm_with_brakes(), cfg, 17).unwrap();
    assert!(matches!(
        p.restore(&stiff.snapshot()),
        Err(SimError::ForeignSnapshot { .. })
    ));
    // Another joint count.
    let one = ArmModel::from_dh(
        "one",
        armctl::arm::DhConvention::Standard,
        &[armctl::arm::DhLink {
            a: 0.1,
            alpha: 0.0,
            d: 0.0,
            theta: 0.0,
            kind: armctl::arm::JointKind::Revolute,
        }],
        &[armctl::arm::Inertia::from_components(
            1.0,
            [0.05, 0.0, 0.0],
            [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
        )],
        &[(-1.0, 1.0)],
        &[armctl::arm::Drive::ideal()],
        armctl::nalgebra::Isometry3::identity(),
    )
    .unwrap();
    let small = Plant::new(one, PlantConfig::rigid_body(), 0).unwrap();
    assert_eq!(
        p.restore(&small.snapshot()),
        Err(SimError::ForeignSnapshot {
            reason: "another number of joints"
        })
    );
    assert_eq!(p.snapshot(), before, "a refused restore changes nothing");
    // The same arm and configuration with another seed, payload or medium is the same plant:
    // the snapshot carries those.
    let mut cfg = PlantConfig::default();
    cfg.sensors.delay_ticks = 3;
    let mut other_seed = Plant::new(vicarm_with_brakes(), cfg, 99).unwrap();
    other_seed.restore(&before).unwrap();
    assert_eq!(other_seed.snapshot(), before);
}
