//! Acceleration limits per move and per direction
//! ([`AccelerationDefaults::PerMove`]): gravity hinders a joint one way and helps it the other.

use armctl::arm::dynamics::{gravity, inverse_dynamics};
use armctl::arm::ArmModel;
use armctl::control::{
    AccelerationDefaults, ControlError, ControlState, Controller, ControllerConfig,
};
use armctl::signals::Measurement;
use armctl::sim::{Plant, PlantConfig};

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn per_move() -> ControllerConfig {
    ControllerConfig {
        acceleration_defaults: AccelerationDefaults::PerMove,
        ..ControllerConfig::model()
    }
}

fn started(arm: ArmModel, config: ControllerConfig, q0: &[f64; 6]) -> Controller {
    let mut c = Controller::new(arm, config).unwrap();
    c.update(0.0, &Measurement::new(0.0, q0, &[0.0; 6]).unwrap())
        .unwrap();
    c
}

/// The PUMA 560's shoulder moved both ways: the direction gravity helps gets the larger limit
/// (by the sign of the gravity torque at the start, computed here), the plan's accelerations
/// stay within the limits each way, and along the plan the nominal arm's torque (inverse
/// dynamics with the armature and the drive friction, computed here) stays within every drive
/// at its speed (catches the gravity's sign taken the wrong way, which asks the hindered
/// direction for more than its drive has, or the lower limit not passed to the planner).
#[test]
fn gravity_helps_one_way_and_the_plan_stays_within_the_drives() {
    let arm = ArmModel::puma560();
    let mut g0 = [0.0; 6];
    gravity(&arm, &Q0, &mut g0).unwrap();
    assert!(
        g0[1].abs() > 5.0,
        "the shoulder must carry gravity at the start: {g0:?}"
    );
    for dq in [0.4, -0.4] {
        let mut c = started(arm.clone(), per_move(), &Q0);
        let mut target = Q0;
        target[1] += dq;
        target[2] -= 0.5 * dq;
        c.move_to(&target, None).unwrap();
        c.update(1e-3, &Measurement::new(1e-3, &Q0, &[0.0; 6]).unwrap())
            .unwrap();
        assert_eq!(c.state(), ControlState::Moving);
        let (up, down) = c.acceleration_limits_in_force();
        let (up, down) = (up.to_vec(), down.to_vec());
        // holding against gravity needs +g: accelerating towards + is the hindered way
        if g0[1] > 0.0 {
            assert!(up[1] < 0.9 * down[1], "up {up:?} down {down:?}");
        } else {
            assert!(down[1] < 0.9 * up[1], "up {up:?} down {down:?}");
        }
        // the start pose's symmetric limit lies between the two
        let sym = c.max_acceleration()[1];
        assert!(
            up[1].min(down[1]) <= sym * (1.0 + 1e-12) && sym <= up[1].max(down[1]) * (1.0 + 1e-12),
            "{sym} within {up:?} / {down:?}"
        );
        let plan = *c.trajectory();
        let tmax = c.max_torque().to_vec();
        let steps = 400;
        for k in 0..=steps {
            let t = plan.duration() * k as f64 / steps as f64;
            let s = plan.at(t);
            let s = &s[..6];
            let (q, v, a): (Vec<f64>, Vec<f64>, Vec<f64>) = (
                s.iter().map(|x| x.position).collect(),
                s.iter().map(|x| x.velocity).collect(),
                s.iter().map(|x| x.acceleration).collect(),
            );
            for i in 0..6 {
                assert!(
                    a[i] <= up[i] * (1.0 + 1e-9) && a[i] >= -down[i] * (1.0 + 1e-9),
                    "joint {i} at {t}: {} outside [-{}, {}]",
                    a[i],
                    down[i],
                    up[i]
                );
            }
            let mut tau = [0.0; 6];
            inverse_dynamics(&arm, &q, &v, &a, &mut tau).unwrap();
            for (i, j) in arm.joints().iter().enumerate() {
                let d = &j.drive;
                let friction =
                    d.coulomb_link(true).max(d.coulomb_link(false)) + d.viscous_link() * v[i].abs();
                let need = (tau[i] + d.armature() * a[i]).abs() + friction;
                let emf = if d.no_load_speed.is_finite() {
                    1.0 - v[i].abs() / d.no_load_speed
                } else {
                    1.0
                };
                assert!(
                    need <= tmax[i] * emf * (1.0 + 1e-9),
                    "move {dq}: joint {i} at {t:.3} s needs {need:.2} N·m, the drive has {:.2}",
                    tmax[i] * emf
                );
            }
        }
    }
}

/// With the paper's start-pose limits the two ways are the same and equal the start pose's
/// (catches the per-direction path taken where it was not asked for).
#[test]
fn start_pose_limits_are_the_same_both_ways() {
    let mut c = started(ArmModel::puma560(), ControllerConfig::model(), &Q0);
    let mut target = Q0;
    target[1] += 0.4;
    c.move_to(&target, None).unwrap();
    c.update(1e-3, &Measurement::new(1e-3, &Q0, &[0.0; 6]).unwrap())
        .unwrap();
    let (up, down) = c.acceleration_limits_in_force();
    assert_eq!(up, down);
    assert_eq!(up, c.max_acceleration());
}

/// A target where the shoulder's drive cannot hold the arm is refused per move, naming the
/// joint, while the start-pose limits, blind to it, accept the move (catches the target pose
/// left out of the margins).
#[test]
fn a_target_the_drive_cannot_hold_is_refused() {
    let arm = ArmModel::puma560();
    // the shoulder's gravity torque over its range: the least at the start, the most at the target
    let at = |q1: f64| {
        let mut q = Q0;
        q[1] = q1;
        let mut g = [0.0; 6];
        gravity(&arm, &q, &mut g).unwrap();
        (q, g[1].abs())
    };
    let (j1min, j1max) = (arm.joints()[1].min_position, arm.joints()[1].max_position);
    let grid: Vec<f64> = (0..=200)
        .map(|k| j1min + (j1max - j1min) * k as f64 / 200.0)
        .collect();
    let light = grid
        .iter()
        .copied()
        .min_by(|a, b| at(*a).1.total_cmp(&at(*b).1))
        .unwrap();
    let heavy = grid
        .iter()
        .copied()
        .max_by(|a, b| at(*a).1.total_cmp(&at(*b).1))
        .unwrap();
    let ((start, g_light), (target, g_heavy)) = (at(light), at(heavy));
    assert!(g_heavy > g_light + 10.0, "{g_light} {g_heavy}");
    // a torque limit for the shoulder halfway between what the two poses need
    let probe = Controller::new(arm.clone(), per_move()).unwrap();
    let d = &arm.joints()[1].drive;
    let v = probe.max_velocity()[1];
    let emf = if d.no_load_speed.is_finite() {
        1.0 - v / d.no_load_speed
    } else {
        1.0
    };
    let losses = d.coulomb_link(true).max(d.coulomb_link(false)) + d.viscous_link() * v;
    let mut tmax = probe.max_torque().to_vec();
    tmax[1] = (0.5 * (g_light + g_heavy) + losses) / emf;
    let config = ControllerConfig {
        max_torque: Some(tmax.clone()),
        ..per_move()
    };
    let mut c = started(arm.clone(), config, &start);
    match c.move_to(&target, None) {
        Err(ControlError::NoTorqueMargin { joint: 1, margin }) => {
            assert!(margin <= 0.0, "{margin}")
        }
        other => panic!("expected the shoulder refused, got {other:?}"),
    }
    let mut blind = started(
        arm,
        ControllerConfig {
            max_torque: Some(tmax),
            ..ControllerConfig::model()
        },
        &start,
    );
    blind.move_to(&target, None).unwrap();
}

/// The built-in plant (friction, noise, backlash) under the paper's scheme follows per-move
/// limits to the target and holds there (catches limits the closed loop cannot follow: a
/// fault, no arrival).
#[test]
fn the_built_in_plant_arrives_with_per_move_limits() {
    let arm = ArmModel::vicarm();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 5).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    let config = ControllerConfig {
        acceleration_defaults: AccelerationDefaults::PerMove,
        ..ControllerConfig::paper()
    };
    let mut c = Controller::new(arm, config).unwrap();
    let mut asymmetric = false;
    let mut target = Q0;
    target[0] += 0.6;
    target[1] -= 0.4;
    target[2] += 0.5;
    for k in 0..6000 {
        let t = plant.state().time;
        let m = plant.measure();
        let tau = c.update(t, &m).unwrap();
        if k == 0 {
            c.move_to(&target, None).unwrap();
        }
        plant.step(&tau).unwrap();
        let (up, down) = c.acceleration_limits_in_force();
        asymmetric |= c.state() == ControlState::Moving && up[1] != down[1];
    }
    assert!(asymmetric, "the move must have had per-direction limits");
    assert_eq!(
        c.state(),
        ControlState::Holding,
        "{:?}",
        c.events().collect::<Vec<_>>()
    );
    assert!(!c
        .events()
        .any(|e| matches!(e.kind, armctl::control::EventKind::Fault { .. })));
    // the encoders (the link behind the gears' backlash may sit a few mrad off)
    let m = plant.measure();
    for i in 0..3 {
        assert!(
            (m.position[i] - target[i]).abs() < 1e-3,
            "joint {i}: {} against {}",
            m.position[i],
            target[i]
        );
    }
}
