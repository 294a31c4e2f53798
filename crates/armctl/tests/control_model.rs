//! The model-based scheme ([`ControllerConfig::model`]): the nominal model's feed-forward, the observer, and the supervisor that
//! decides on feasibility rather than on lag.

use armctl::arm::dynamics::inverse_dynamics;
use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig, EventKind, ServoOptions, SupervisorMode, VelocitySource};
use armctl::signals::Measurement;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// Follow the plan exactly, the readings being the reference itself, for `ticks` ticks after
/// a move to `target`; `lag` (rad) is subtracted from joint 1's reading.
fn follow(c: &mut Controller, target: &[f64; 6], ticks: usize, lag: f64, mut each: impl FnMut(&Controller, f64)) {
    c.update(0.0, &Measurement::new(0.0, &Q0, &[0.0; 6]).unwrap()).unwrap();
    c.move_to(target, None).unwrap();
    let mut t = 0.0;
    for _ in 0..ticks {
        t += 1e-3;
        let mut p: [f64; 6] = core::array::from_fn(|j| c.reference()[j].position);
        let v: [f64; 6] = core::array::from_fn(|j| c.reference()[j].velocity);
        p[1] -= lag;
        c.update(t, &Measurement::new(t, &p, &v).unwrap()).unwrap();
        each(c, t);
    }
}

/// With the arm on its plan, the command is the nominal model's torque at the planned state:
/// inverse dynamics with the coupled mass matrix, Coriolis and gravity, plus the armature and
/// the drive friction the model has — computed here independently from the reference (catches
/// a feed-forward through the mass matrix's diagonal only, one without Coriolis, armature or
/// friction, or one at the wrong state).
#[test]
fn on_the_plan_the_command_is_the_models_torque_at_the_planned_state() {
    let arm = ArmModel::puma560();
    let config = ControllerConfig { observer: None, servo: ServoOptions { velocity: VelocitySource::Tachometer, ..ControllerConfig::model().servo }, ..ControllerConfig::model() };
    assert!(config.servo.feedforward.model);
    let mut c = Controller::new(arm.clone(), config).unwrap();
    let target = [0.6, -0.2, 0.5, 0.4, -0.5, 0.6];
    let mut checked = 0;
    follow(&mut c, &target, 900, 0.0, |c, t| {
        // past the bumpless fade of the move's start (20 ms time constant)
        if t < 0.3 || c.state() != ControlState::Moving {
            return;
        }
        let r = c.reference();
        let q: Vec<f64> = r.iter().map(|s| s.position).collect();
        let v: Vec<f64> = r.iter().map(|s| s.velocity).collect();
        let a: Vec<f64> = r.iter().map(|s| s.acceleration).collect();
        let mut tau = vec![0.0; 6];
        inverse_dynamics(&arm, &q, &v, &a, &mut tau).unwrap();
        for (i, j) in arm.joints().iter().enumerate() {
            let d = &j.drive;
            let coulomb = if v[i] >= 0.0 { d.coulomb_link(true) } else { d.coulomb_link(false) };
            let want = tau[i] + d.armature() * a[i] + d.viscous_link() * v[i] + coulomb * (v[i] / 0.01).tanh();
            let got = c.last_command()[i];
            assert!((got - want).abs() <= 1e-6 * want.abs().max(1.0), "t {t}, joint {i}: {got} vs {want}");
        }
        checked += 1;
    });
    assert!(checked > 100, "{checked}");
}

/// A joint lagging past its alarm limit with its drive far from saturation: the paper's
/// supervisor sounds the alarm and replans; the feasibility supervisor leaves the lag to the
/// servo (catches a feasibility mode that still alarms on the integrated error alone).
#[test]
fn lag_with_margin_alarms_the_paper_supervisor_only() {
    let arm = ArmModel::puma560();
    let target = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let mut alarms = [0usize; 2];
    for (k, base) in [ControllerConfig::paper(), ControllerConfig::model()].into_iter().enumerate() {
        let config = ControllerConfig { alarm_error: Some(vec![2e-3; 6]), ..base };
        let mode = config.supervisor.mode;
        let mut c = Controller::new(arm.clone(), config).unwrap();
        let mut saturated = false;
        follow(&mut c, &target, 400, 3e-3, |c, _| saturated |= c.saturation()[1] != 0.0);
        assert!(!saturated, "{mode:?}: the lag must not saturate joint 1's drive");
        alarms[k] = c.events().filter(|e| matches!(e.kind, EventKind::Alarm { .. })).count();
        assert_ne!(c.state(), ControlState::Fault, "{mode:?}");
    }
    assert!(alarms[0] > 0, "the paper's supervisor alarms on 3 mrad of lag past a 2 mrad limit");
    assert_eq!(alarms[1], 0, "the feasibility supervisor does not alarm on lag alone");
    assert_eq!(ControllerConfig::model().supervisor.mode, SupervisorMode::Feasibility);
    assert_eq!(ControllerConfig::default(), ControllerConfig::paper());
}
