//! Physical checks of the simulated plant: each effect against what physics says it must do.

use armctl::arm::dynamics::{forward_dynamics_with_armature, gravity};
use armctl::arm::{
    ArmModel, DhConvention, DhLink, Drive, Inertia, Joint, JointKind, ModelError, Payload,
};
use armctl::nalgebra::{Isometry3, Vector3};
use armctl::sim::{Plant, PlantConfig, SensorConfig, SensorSide, SimError, WaterTank};

/// One revolute joint about the base z axis (vertical: gravity exerts no torque on it), moving
/// a link of the given mass properties, driven by `drive`.
fn one_joint(link: Inertia, drive: Drive) -> ArmModel {
    let row = DhLink {
        a: 0.0,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
        kind: JointKind::Revolute,
    };
    ArmModel::from_dh(
        "one",
        DhConvention::Standard,
        &[row],
        &[link],
        &[(-1e3, 1e3)],
        &[drive],
        nalgebra::Isometry3::identity(),
    )
    .unwrap()
}

/// `model` with every joint's total gear play set to `gap`, rad.
fn with_backlash(mut model: ArmModel, gap: f64) -> ArmModel {
    model.set_backlash(gap).unwrap();
    model
}

fn puma_drive0() -> Drive {
    ArmModel::puma560().joints()[0].drive
}

const Q_SWING: [f64; 6] = [0.0, 0.3, -0.5, 0.4, 0.3, 0.2];

/// Energy spread (max − min over the run, J) of a free swing from rest at `Q_SWING`, 10 s.
fn energy_spread(model: ArmModel, cfg: PlantConfig) -> (f64, f64, f64) {
    let mut plant = Plant::new(model, cfg, 0).unwrap();
    plant.reset(&Q_SWING, &[0.0; 6]).unwrap();
    let e0 = plant.mechanical_energy().unwrap();
    let (mut lo, mut hi) = (e0, e0);
    let mut moved = 0.0f64;
    for _ in 0..10_000 {
        plant.step(&[0.0; 6]).unwrap();
        let e = plant.mechanical_energy().unwrap();
        lo = lo.min(e);
        hi = hi.max(e);
        moved = moved.max((plant.state().position[1] - Q_SWING[1]).abs());
    }
    (hi - lo, plant.mechanical_energy().unwrap() - e0, moved)
}

#[test]
fn frictionless_arm_conserves_energy_over_ten_seconds() {
    // Scale: the upper arm's mass × g × its length, 73.7 J; the swing falls through it.
    let mgl = 17.4 * 9.81 * 0.4318;
    // Rigid body alone (no rotor inertia: the wrist is very light and fast).
    let (spread, end, moved) = energy_spread(
        ArmModel::puma560().rigid_body_only(),
        PlantConfig::rigid_body(),
    );
    println!("rigid body: energy spread {spread:.4} J ({:.2} % of m·g·l), end − start {end:.4} J, joint 2 swung {moved:.2} rad", 100.0 * spread / mgl);
    assert!(moved > 1.0, "the arm should swing far: {moved}");
    assert!(spread < 0.03 * mgl, "energy spread {spread} J");
    // With the rotors' inertia (the real PUMA's joint-side inertia), still frictionless.
    let mut cfg = PlantConfig::rigid_body();
    cfg.armature = true;
    let (spread, end, moved) = energy_spread(ArmModel::puma560(), cfg);
    println!("with armature: energy spread {spread:.4} J ({:.2} % of m·g·l), end − start {end:.4} J, joint 2 swung {moved:.2} rad", 100.0 * spread / mgl);
    assert!(moved > 1.0, "the arm should swing far: {moved}");
    assert!(spread < 0.007 * mgl, "energy spread {spread} J");
}

#[test]
fn a_joint_pushed_below_breakaway_stays_put_for_ten_seconds() {
    // The whole PUMA against gravity: each joint gets its gravity torque plus 90 % of its
    // breakaway (alternating in sign), so every joint is held by stiction, all coupled.
    let model = ArmModel::puma560();
    let mut cfg = PlantConfig::default();
    cfg.brakes = false;
    cfg.backlash = false;
    cfg.sensors = SensorConfig::ideal();
    let q0 = [0.3, 0.5, -0.8, 0.2, 0.4, 0.1];
    let mut plant = Plant::new(model.clone(), cfg, 1).unwrap();
    plant.reset(&q0, &[0.0; 6]).unwrap();
    let mut g = [0.0; 6];
    gravity(&model, &q0, &mut g).unwrap();
    let mut cmd = [0.0; 6];
    for i in 0..6 {
        let d = &model.joints()[i].drive;
        let push = if i % 2 == 0 {
            0.9 * d.stiction_link(true)
        } else {
            -0.9 * d.stiction_link(false)
        };
        cmd[i] = g[i] + push;
    }
    for _ in 0..10_000 {
        plant.step(&cmd).unwrap();
        let s = plant.state();
        for i in 0..6 {
            assert_eq!(s.velocity[i], 0.0, "joint {i} crept at t = {}", s.time);
            assert!(
                (s.position[i] - q0[i]).abs() <= 1e-12,
                "joint {i} moved to {}",
                s.position[i]
            );
        }
    }
    // And just above breakaway on joint 1 (index 0): it breaks away and moves.
    let d = &model.joints()[0].drive;
    cmd[0] = g[0] + 1.05 * d.stiction_link(true);
    for _ in 0..100 {
        plant.step(&cmd).unwrap();
    }
    assert!(
        plant.state().position[0] > q0[0] + 1e-6,
        "joint 1 should break away: {}",
        plant.state().position[0]
    );
}

#[test]
fn steady_speed_matches_the_drive_saturation_speed() {
    // v = (τmax − τc)/(b + τmax/v0) for back-EMF, viscous and Coulomb friction together.
    let drive = puma_drive0();
    let link = Inertia::from_components(5.0, [0.3, 0.0, 0.0], [0.05, 0.05, 0.05, 0.0, 0.0, 0.0]);
    let model = one_joint(link, drive);
    let mut cfg = PlantConfig::default();
    cfg.brakes = false;
    cfg.sensors = SensorConfig::ideal();
    let mut plant = Plant::new(model, cfg, 0).unwrap();
    for _ in 0..5000 {
        plant.step(&[1e4]).unwrap();
    }
    let tmax = drive.max_torque();
    let expect =
        (tmax - drive.coulomb_link(true)) / (drive.viscous_link() + tmax / drive.no_load_speed);
    let v = plant.state().velocity[0];
    println!("steady speed {v:.9} rad/s, analytic {expect:.9} rad/s");
    assert!((v - expect).abs() < 1e-9 * expect, "{v} vs {expect}");
    // The other way: the negative Coulomb level applies.
    plant.reset(&[0.0], &[0.0]).unwrap();
    for _ in 0..5000 {
        plant.step(&[-1e4]).unwrap();
    }
    let expect =
        -(tmax - drive.coulomb_link(false)) / (drive.viscous_link() + tmax / drive.no_load_speed);
    let v = plant.state().velocity[0];
    assert!((v - expect).abs() < 1e-9 * expect.abs(), "{v} vs {expect}");
    // Current saturates at the limit.
    assert!((plant.state().current[0].abs() - drive.current_limit).abs() < drive.current_limit);
}

#[test]
fn brakes_hold_then_the_released_arm_falls_as_gravity_says() {
    let mut model = ArmModel::puma560();
    model
        .set_payload(Payload::from_components(
            2.0,
            [0.0, 0.0, 0.05],
            [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut cfg = PlantConfig::default();
    cfg.coulomb = false;
    cfg.stiction = false;
    cfg.backlash = false;
    cfg.brake_release_threshold = None;
    cfg.sensors = SensorConfig::ideal();
    let q0 = [0.0, 0.4, -0.3, 0.0, 0.5, 0.0];
    let mut plant = Plant::new(model.clone(), cfg, 0).unwrap();
    plant.reset(&q0, &[0.0; 6]).unwrap();
    assert!(plant.state().brake_engaged[..6].iter().all(|b| *b));
    for _ in 0..500 {
        plant.step(&[0.0; 6]).unwrap();
    }
    assert_eq!(
        &plant.state().position[..6],
        &q0,
        "engaged brakes hold the arm exactly"
    );
    plant.set_brakes(false);
    plant.step(&[0.0; 6]).unwrap();
    let armature: Vec<f64> = model.joints().iter().map(|j| j.drive.armature()).collect();
    let mut a0 = [0.0; 6];
    forward_dynamics_with_armature(&model, &q0, &[0.0; 6], &[0.0; 6], &armature, &mut a0).unwrap();
    let qd = plant.state().velocity;
    for i in 0..6 {
        let a = qd[i] / 1e-3;
        assert!(
            (a - a0[i]).abs() <= 1e-9 * (1.0 + a0[i].abs()),
            "joint {i}: {a} vs {}",
            a0[i]
        );
    }
    assert!(
        a0[1].abs() > 1.0,
        "the upper arm is gravity loaded: {}",
        a0[1]
    );
    // It keeps falling.
    for _ in 0..100 {
        plant.step(&[0.0; 6]).unwrap();
    }
    assert!((plant.state().position[1] - q0[1]).abs() > 1e-3);
}

#[test]
fn a_command_releases_the_brake_of_its_joint_only() {
    let mut cfg = PlantConfig::default();
    cfg.backlash = false;
    cfg.sensors = SensorConfig::ideal();
    let threshold = cfg.brake_release_threshold.unwrap();
    let mut plant = Plant::new(ArmModel::puma560(), cfg, 0).unwrap();
    plant
        .step(&[0.0, 2.0 * threshold, 0.0, 0.0, 0.0, 0.0])
        .unwrap();
    let s = plant.state();
    assert!(s.brake_engaged[0] && !s.brake_engaged[1] && s.brake_engaged[2]);
}

#[test]
fn backlash_shows_a_dead_band_of_its_width() {
    let gap = 0.01;
    let mut drive = puma_drive0();
    drive.backlash = gap;
    let link = Inertia::from_components(5.0, [0.3, 0.0, 0.0], [0.05, 0.05, 0.05, 0.0, 0.0, 0.0]);
    let model = one_joint(link, drive);
    let mut cfg = PlantConfig::default();
    cfg.brakes = false;
    cfg.sensors = SensorConfig::ideal();
    let mut plant = Plant::new(model, cfg, 0).unwrap();
    // From rest with the rotor centred: the link does not move until the rotor has crossed
    // half the gap.
    let push = 40.0;
    let mut motor_at_first_motion = None;
    for _ in 0..500 {
        plant.step(&[push]).unwrap();
        let s = plant.state();
        if s.position[0] != 0.0 && motor_at_first_motion.is_none() {
            motor_at_first_motion = Some(s.motor_position[0]);
        }
    }
    let m1 = motor_at_first_motion.expect("the link should move once the gap closes");
    println!(
        "rotor travel before the link moved: {m1:.6} rad (half gap {})",
        gap / 2.0
    );
    assert!(m1 >= gap / 2.0 && m1 < gap / 2.0 + 2e-3, "{m1}");
    // Reverse: contact is lost on the + side and regained on the − side; in between the link
    // coasts at constant speed (no torque reaches it) while the rotor crosses the whole gap.
    let (mut lost, mut regained, mut v_lost, mut closing) = (None, None, 0.0, 0.0);
    let mut coast_ok = true;
    for _ in 0..2000 {
        let before = *plant.state();
        plant.step(&[-push]).unwrap();
        let s = plant.state();
        let delta = s.motor_position[0] - s.position[0];
        if lost.is_none() && s.gear_torque[0] == 0.0 {
            lost = Some(delta);
            v_lost = s.velocity[0];
        } else if lost.is_some() && regained.is_none() {
            if s.gear_torque[0] < 0.0 {
                regained = Some(before.motor_position[0] - before.position[0]);
                closing = (before.motor_velocity[0] - before.velocity[0]).abs();
            } else {
                coast_ok &= (s.velocity[0] - v_lost).abs() < 1e-12;
            }
        }
    }
    let (lost, regained) = (
        lost.unwrap(),
        regained.expect("contact regained on the other flank"),
    );
    // Contact is seen once per 1 ms period: the flank crossing is known to within what the
    // rotor travels relative to the link in one period.
    let resolution = closing * 1e-3;
    println!(
        "dead band crossed: {:.6} rad (gap {gap}, resolution {resolution:.2e} rad)",
        lost - regained
    );
    assert!(coast_ok, "the link must not feel the rotor inside the gap");
    assert!(resolution < 0.2 * gap);
    assert!(
        ((lost - regained) - gap).abs() < resolution + 1e-4,
        "dead band {} vs {gap}",
        lost - regained
    );
}

#[test]
fn tachometer_noise_is_twenty_percent_of_speed() {
    let link = Inertia::from_components(1.0, [0.2, 0.0, 0.0], [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]);
    let model = one_joint(link, Drive::ideal());
    let mut cfg = PlantConfig::rigid_body();
    cfg.sensors = SensorConfig {
        side: SensorSide::Link,
        encoder_counts: Some(4000),
        velocity_noise: 0.2,
        velocity_noise_floor: 1e-3,
        delay_ticks: 0,
    };
    let mut plant = Plant::new(model, cfg, 42).unwrap();
    let speed = 2.0;
    plant.reset(&[0.0], &[speed]).unwrap();
    let n = 20_000;
    let (mut s1, mut s2) = (0.0, 0.0);
    let count = std::f64::consts::TAU / 4000.0;
    for _ in 0..n {
        plant.step(&[0.0]).unwrap();
        let m = plant.measure();
        let s = plant.state();
        assert_eq!(
            s.velocity[0], speed,
            "a free frictionless joint keeps its speed"
        );
        let e = m.velocity[0] - s.velocity[0];
        s1 += e;
        s2 += e * e;
        let pe = s.position[0] - m.position[0];
        assert!(
            (0.0..count + 1e-12).contains(&pe),
            "encoder error {pe} outside one count"
        );
    }
    let mean = s1 / n as f64;
    let std = (s2 / n as f64 - mean * mean).sqrt();
    println!(
        "tach error std {std:.5} rad/s at {speed} rad/s = {:.4} of speed, mean {mean:.2e}",
        std / speed
    );
    // Standard error of a std over 20 000 samples ≈ 0.5 %.
    assert!((std / speed - 0.2).abs() < 0.2 * 0.03, "{}", std / speed);
    assert!(mean.abs() < 0.02 * speed);
}

#[test]
fn sensor_delay_returns_old_readings() {
    let link = Inertia::from_components(1.0, [0.2, 0.0, 0.0], [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]);
    let model = one_joint(link, Drive::ideal());
    let mut cfg = PlantConfig::rigid_body();
    cfg.sensors.delay_ticks = 3;
    let mut plant = Plant::new(model, cfg, 0).unwrap();
    plant.reset(&[0.0], &[1.0]).unwrap();
    let mut history = vec![plant.state().position[0]];
    for _ in 0..10 {
        plant.step(&[0.0]).unwrap();
        history.push(plant.state().position[0]);
        let k = history.len() - 1;
        let m: armctl::signals::Measurement = plant.measure();
        assert_eq!(m.position[0], history[k.saturating_sub(3)]);
        // The reading carries the time it was taken, not the plant's time.
        assert_eq!(m.dof(), 1);
        assert!(
            (m.time - k.saturating_sub(3) as f64 * 1e-3).abs() < 1e-12,
            "reading at step {k} stamped {}",
            m.time
        );
    }
}

#[test]
fn same_seed_same_run_different_seed_different_readings() {
    let run = |seed: u64| {
        let model = with_backlash(ArmModel::puma560(), 0.002);
        let mut cfg = PlantConfig::default();
        cfg.medium = Some(WaterTank {
            min: [-2.0, -2.0, 0.0],
            max: [2.0, 2.0, 1.2],
            linear_drag: 5.0,
            quadratic_drag: 2.0,
        });
        let mut plant = Plant::new(model, cfg, seed).unwrap();
        let mut out = Vec::new();
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let cmd = [20.0 * t.sin(), 50.0, 10.0 * (3.0 * t).cos(), 1.0, -1.0, 0.5];
            plant.step(&cmd).unwrap();
            let m = plant.measure();
            let s = plant.state();
            out.extend(
                m.position[..6]
                    .iter()
                    .chain(&m.velocity[..6])
                    .chain(&s.position[..6])
                    .map(|x| x.to_bits()),
            );
        }
        out
    };
    let (a, b, c) = (run(5), run(5), run(6));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn dropping_the_payload_changes_the_dynamics() {
    let mut loaded = ArmModel::puma560();
    loaded
        .set_payload(Payload::from_components(
            10.0,
            [0.0, 0.0, 0.1],
            [0.02, 0.02, 0.02, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let q0 = [0.0, 0.5, -0.5, 0.0, 0.3, 0.0];
    let mut g = [0.0; 6];
    gravity(&loaded, &q0, &mut g).unwrap();
    let mut cfg = PlantConfig::default();
    cfg.brakes = false;
    cfg.backlash = false;
    cfg.sensors = SensorConfig::ideal();
    let mut plant = Plant::new(loaded, cfg, 0).unwrap();
    plant.reset(&q0, &[0.0; 6]).unwrap();
    // Gravity compensated for the load: the arm stays where it is.
    for _ in 0..200 {
        plant.step(&g).unwrap();
    }
    assert_eq!(&plant.state().position[..6], &q0);
    plant.drop_payload();
    for _ in 0..200 {
        plant.step(&g).unwrap();
    }
    let dq = plant.state().position[1] - q0[1];
    println!("upper arm moved {dq:.4} rad in 0.2 s after the drop");
    assert!(
        dq.abs() > 1e-2,
        "without the load the compensation lifts the arm: {dq}"
    );
}

#[test]
fn water_slows_a_link_inside_the_tank_and_not_outside() {
    let (m, r, izz) = (2.0, 0.5, 0.01);
    let link = Inertia::from_components(m, [r, 0.0, 0.0], [0.01, 0.01, izz, 0.0, 0.0, 0.0]);
    let model = one_joint(link, Drive::ideal());
    let c = 4.0;
    // The COM circles the z axis at radius r in the plane z = 0: a tank around all of it, and
    // one beside it.
    let inside = WaterTank {
        min: [-1.0, -1.0, -0.1],
        max: [1.0, 1.0, 0.1],
        linear_drag: c,
        quadratic_drag: 0.0,
    };
    let outside = WaterTank {
        min: [-1.0, -1.0, 0.5],
        max: [1.0, 1.0, 1.0],
        ..inside
    };
    let spin = |tank: WaterTank| {
        let mut cfg = PlantConfig::rigid_body();
        cfg.medium = Some(tank);
        let mut plant = Plant::new(model.clone(), cfg, 0).unwrap();
        plant.reset(&[0.0], &[2.0]).unwrap();
        for _ in 0..1000 {
            plant.step(&[0.0]).unwrap();
        }
        plant.state().velocity[0]
    };
    let (wi, wo) = (spin(inside), spin(outside));
    let rate = c * r * r / (m * r * r + izz);
    let expect = 2.0 * (-rate * 1.0f64).exp();
    println!("after 1 s: {wi:.6} rad/s in water (analytic {expect:.6}), {wo} outside");
    assert_eq!(wo, 2.0);
    assert!((wi - expect).abs() < 2e-3 * expect, "{wi} vs {expect}");
}

#[test]
fn bad_input_is_refused_with_the_joint_named_and_the_state_kept() {
    let mut plant = Plant::new(ArmModel::puma560(), PlantConfig::default(), 0).unwrap();
    plant.step(&[1.0; 6]).unwrap();
    let before = *plant.state();
    assert!(matches!(
        plant.step(&[0.0; 5]),
        Err(SimError::Length {
            expected: 6,
            got: 5,
            ..
        })
    ));
    let mut cmd = [0.0; 6];
    cmd[3] = f64::NAN;
    assert!(matches!(
        plant.step(&cmd),
        Err(SimError::NotFinite { joint: 3, .. })
    ));
    cmd[3] = f64::INFINITY;
    assert!(matches!(
        plant.step(&cmd),
        Err(SimError::NotFinite { joint: 3, .. })
    ));
    assert_eq!(*plant.state(), before);
    let mut cfg = PlantConfig::default();
    cfg.dt = f64::NAN;
    assert!(matches!(
        Plant::new(ArmModel::puma560(), cfg, 0),
        Err(SimError::InvalidConfig(armctl::InvalidSetting {
            quantity: "dt",
            ..
        }))
    ));
    let mut cfg = PlantConfig::default();
    cfg.medium = Some(WaterTank {
        min: [0.0; 3],
        max: [1.0, f64::INFINITY, 1.0],
        linear_drag: 1.0,
        quadratic_drag: 0.0,
    });
    assert!(Plant::new(ArmModel::puma560(), cfg, 0).is_err());
    let mut bad = ArmModel::puma560();
    let mut drive = bad.joints()[2].drive;
    drive.viscous = f64::NAN;
    assert!(matches!(
        bad.set_drive(2, drive),
        Err(ModelError::InvalidParameter {
            joint: 2,
            quantity: "viscous",
            ..
        })
    ));
    assert!(plant
        .set_payload(Payload::from_components(f64::NAN, [0.0; 3], [0.0; 6]))
        .is_err());
    assert!(matches!(
        plant.set_brake(9, true),
        Err(SimError::NoSuchJoint { joint: 9, .. })
    ));
    // A torque far beyond any limit is clamped by the drives; a huge one on an unlimited arm
    // must still not leave NaN in the state.
    let mut wild = Plant::new(
        ArmModel::puma560().rigid_body_only(),
        PlantConfig::rigid_body(),
        0,
    )
    .unwrap();
    for _ in 0..100 {
        match wild.step(&[1e150; 6]) {
            Ok(()) => assert!(wild.state().position.iter().all(|x| x.is_finite())),
            Err(_) => {
                assert!(wild.state().position.iter().all(|x| x.is_finite()));
                break;
            }
        }
    }
}

#[test]
fn a_braked_rotor_lets_its_gravity_loaded_link_fall_only_through_the_backlash() {
    // The brake sits on the motor shaft: with backlash, the upper arm drops through its half
    // gap onto the teeth; the impact may slip the brake a little; then rotor and link are held.
    let gap = 0.004;
    let model = with_backlash(ArmModel::puma560(), gap);
    let mut cfg = PlantConfig::default();
    cfg.brake_release_threshold = None;
    cfg.sensors = SensorConfig::ideal();
    let q0 = [0.0, 0.4, -0.3, 0.0, 0.5, 0.0];
    let mut plant = Plant::new(model, cfg, 0).unwrap();
    plant.reset(&q0, &[0.0; 6]).unwrap();
    for _ in 0..1000 {
        plant.step(&[0.0; 6]).unwrap();
    }
    let s = *plant.state();
    let sag = s.position[1] - q0[1];
    let slip = s.motor_position[1] - q0[1];
    let on_teeth = s.motor_position[1] - s.position[1];
    println!("upper arm sag {sag:.6} rad, brake slip {slip:.2e} rad, rotor − link {on_teeth:.6} rad (half gap {})", gap / 2.0);
    assert!(
        s.stuck[1] && s.motor_velocity[1] == 0.0,
        "the brake holds the rotor at the end"
    );
    assert!(
        s.velocity[1].abs() < 1e-6,
        "the link has settled: {}",
        s.velocity[1]
    );
    // Gravity pulls joint 2 negative here: the link rests on the rotor's far flank.
    assert!((on_teeth - gap / 2.0).abs() < 1e-4, "{on_teeth}");
    assert!(
        slip.abs() < gap,
        "the brake slips less than the gap: {slip}"
    );
    // One second of holding: nothing moves any more.
    let held = *plant.state();
    for _ in 0..1000 {
        plant.step(&[0.0; 6]).unwrap();
    }
    assert_eq!(plant.state().motor_position[1], held.motor_position[1]);
    assert!((plant.state().position[1] - held.position[1]).abs() < 1e-9);
}

#[test]
fn a_servo_catches_the_limb_the_released_brakes_let_fall() {
    // The paper: "the brakes release and the limb falls until enough proportional error plus
    // integral error exists to reverse its direction". A PI velocity servo on the sensed
    // readings, holding position, with no gravity model.
    let model = ArmModel::puma560();
    let mut cfg = PlantConfig::default();
    cfg.backlash = false;
    let q0 = [0.0, 0.4, -0.3, 0.0, 0.5, 0.0];
    let mut plant = Plant::new(model, cfg, 9).unwrap();
    plant.reset(&q0, &[0.0; 6]).unwrap();
    plant.set_brakes(false);
    let (kp, ki) = (300.0, 3000.0);
    let mut integral = [0.0; 6];
    let mut lowest: f64 = q0[1];
    for _ in 0..3000 {
        let m = plant.measure();
        let mut cmd = [0.0; 6];
        for i in 0..6 {
            let e = q0[i] - m.position[i];
            integral[i] += e * 1e-3;
            cmd[i] = kp * e + ki * integral[i] - 20.0 * m.velocity[i];
        }
        plant.step(&cmd).unwrap();
        lowest = lowest.min(plant.state().position[1]);
    }
    let end = plant.state().position[1];
    println!(
        "joint 2 fell {:.4} rad before the servo caught it; {:.2e} rad off at 3 s",
        q0[1] - lowest,
        end - q0[1]
    );
    assert!(q0[1] - lowest > 1e-3, "the limb should fall first");
    assert!(
        (end - q0[1]).abs() < 0.3 * (q0[1] - lowest),
        "and be brought back"
    );
}

#[test]
fn behind_backlash_a_rotor_pushed_below_breakaway_stays_put() {
    // Friction sits on the rotor when the joint has backlash: pushed at 90 % of breakaway
    // (either way) it neither creeps nor chatters, and the link beyond the gap stays at rest.
    let mut drive = puma_drive0();
    drive.backlash = 0.005;
    let link = Inertia::from_components(5.0, [0.3, 0.0, 0.0], [0.05, 0.05, 0.05, 0.0, 0.0, 0.0]);
    let mut cfg = PlantConfig::default();
    cfg.brakes = false;
    cfg.sensors = SensorConfig::ideal();
    for push in [
        0.9 * drive.stiction_link(true),
        -0.9 * drive.stiction_link(false),
    ] {
        let mut plant = Plant::new(one_joint(link, drive), cfg, 0).unwrap();
        for _ in 0..10_000 {
            plant.step(&[push]).unwrap();
            let s = plant.state();
            assert_eq!(
                (
                    s.motor_velocity[0],
                    s.motor_position[0],
                    s.position[0],
                    s.velocity[0]
                ),
                (0.0, 0.0, 0.0, 0.0),
                "push {push} at t = {}",
                s.time
            );
            assert!(s.stuck[0]);
        }
        // Just above breakaway the rotor moves.
        let above = 1.05 * push / 0.9;
        for _ in 0..50 {
            plant.step(&[above]).unwrap();
        }
        assert!(
            plant.state().motor_position[0] * push > 0.0,
            "push {above}: rotor should move"
        );
    }
}

#[test]
fn a_singular_inertia_names_the_joint_whose_pivot_fails() {
    // Two joints turning about the same line, the first carrying nothing of its own: every
    // diagonal entry of M is positive, but joint 2's row repeats joint 1's, so the
    // factorisation fails at joint 2 (index 1) — not at a joint whose diagonal is zero, of
    // which there is none.
    let joint = |name: &str, link: Inertia| Joint {
        name: name.into(),
        kind: JointKind::Revolute,
        placement: Isometry3::identity(),
        axis: Vector3::z_axis(),
        link,
        min_position: -10.0,
        max_position: 10.0,
        drive: Drive {
            rotor_inertia: 1e-4,
            ..Drive::ideal()
        },
    };
    let body = Inertia::from_components(1.0, [0.3, 0.0, 0.0], [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]);
    let model = ArmModel::new(
        "coaxial",
        vec![joint("a", Inertia::zero()), joint("b", body)],
        Isometry3::identity(),
        ArmModel::GRAVITY,
    )
    .unwrap();
    let mut plant = Plant::new(model.clone(), PlantConfig::rigid_body(), 0).unwrap();
    plant.reset(&[0.3, -0.2], &[0.0, 0.0]).unwrap();
    let before = *plant.state();
    assert_eq!(
        plant.step(&[1.0, 0.0]),
        Err(SimError::SingularInertia { joint: 1 })
    );
    assert_eq!(*plant.state(), before);
    // With the rotors' inertia each joint has some of its own: it steps.
    let mut cfg = PlantConfig::rigid_body();
    cfg.armature = true;
    let mut plant = Plant::new(model, cfg, 0).unwrap();
    plant.step(&[1.0, 0.0]).unwrap();
    assert!(plant.state().velocity[0] > 0.0);
}
