//! The controller's calls: what it accepts, what it refuses (and that a refusal changes
//! nothing), its states and events, chaining, faults on bad readings.

use armctl::arm::ArmModel;
use armctl::control::{
    ControlError, ControlState, Controller, ControllerConfig, EventKind, FaultReason,
};
use armctl::plan::PlanError;
use armctl::signals::Measurement;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn reading(t: f64, p: &[f64]) -> Measurement {
    Measurement::new(t, p, &[0.0; 6]).unwrap()
}

fn started() -> Controller {
    let mut c = Controller::new(ArmModel::vicarm(), ControllerConfig::paper()).unwrap();
    c.update(0.0, &reading(0.0, &Q0)).unwrap();
    c
}

/// Before any move the controller holds where the arm was first measured (catches a hold at
/// zero or at the model's home pose).
#[test]
fn update_before_any_move_holds_where_the_arm_is() {
    let mut c = Controller::new(ArmModel::vicarm(), ControllerConfig::paper()).unwrap();
    assert_eq!(c.state(), ControlState::Idle);
    let tau = c.update(0.0, &reading(0.0, &Q0)).unwrap();
    assert!(tau.iter().all(|u| u.is_finite()));
    for (r, q) in c.reference().iter().zip(Q0) {
        assert_eq!(r.position, q);
        assert_eq!(r.velocity, 0.0);
    }
    // the arm sags 1 mrad at joint 1: the command pushes it back up
    let mut sagged = Q0;
    sagged[1] -= 1e-3;
    let tau = c.update(0.001, &reading(0.001, &sagged)).unwrap();
    assert!(tau[1] > 0.0, "{tau:?}");
}

/// A move before the first measurement is refused with a message that says why.
#[test]
fn a_move_needs_a_first_measurement() {
    let mut c = Controller::new(ArmModel::vicarm(), ControllerConfig::paper()).unwrap();
    let e = c.move_to(&Q0, None).unwrap_err();
    assert_eq!(e, ControlError::NotStarted);
    assert!(e.to_string().contains("update"));
}

/// Bad moves are refused at once, naming the joint, and leave the queue as it was (catches a
/// check made only when the move starts, or a partly queued move).
#[test]
fn bad_moves_are_refused_at_once_and_change_nothing() {
    let mut c = started();
    let mut nan = Q0;
    nan[2] = f64::NAN;
    assert!(matches!(
        c.move_to(&nan, None),
        Err(ControlError::NotFinite { joint: 2, .. })
    ));
    assert!(matches!(
        c.move_to(&Q0[..5], None),
        Err(ControlError::Length {
            expected: 6,
            got: 5,
            ..
        })
    ));
    let mut far = Q0;
    far[1] = 4.0; // beyond the shoulder's range (−10° … 190°)
    match c.move_to(&far, None) {
        Err(ControlError::Plan(PlanError::TargetOutOfRange { joint: 1, .. })) => {}
        other => panic!("{other:?}"),
    }
    // illogical: a positive displacement arriving with a negative velocity
    let mut t = Q0;
    t[0] += 0.1;
    let mut v = [0.0; 6];
    v[0] = -0.1;
    match c.move_to(&t, Some(&v)) {
        Err(ControlError::Plan(PlanError::Illogical { joint: 0, .. })) => {}
        other => panic!("{other:?}"),
    }
    assert_eq!(c.queued(), 0);
    assert_eq!(
        c.events()
            .filter(|e| matches!(e.kind, EventKind::Accepted { .. }))
            .count(),
        0
    );
    // a good one is accepted and numbered from 0
    let a = c.move_to(&t, None).unwrap();
    assert_eq!(a.id, 0);
    assert_eq!(c.queued(), 1);
}

/// Chained calls make one motion: the reference velocity never steps, even across the move
/// boundaries where each move ends at its asked velocity (catches a chain planned from rest,
/// or a next move started a tick late).
#[test]
fn chained_moves_are_one_smooth_motion() {
    let mut c = started();
    let (vmax, amax) = (c.max_velocity().to_vec(), c.max_acceleration().to_vec());
    let mut p1 = Q0;
    let mut v1 = [0.0; 6];
    for j in 0..3 {
        p1[j] += 0.1;
        v1[j] = vmax[j] / 3.0;
    }
    let mut p2 = p1;
    for j in 0..3 {
        p2[j] += 0.1;
    }
    c.move_to(&p1, Some(&v1)).unwrap();
    let second = c.move_to(&p2, None).unwrap();
    // the second was checked from where the first ends
    assert!((second.trajectory.at(0.0)[0].velocity - v1[0]).abs() < 1e-12);
    let mut last = c.reference().to_vec();
    let mut t = 0.0;
    let mut boundaries = 0;
    for _ in 0..3000 {
        t += 1e-3;
        // the arm follows its reference exactly: the test is of the reference alone
        let p: Vec<f64> = last.iter().map(|r| r.position).collect();
        let v: Vec<f64> = last.iter().map(|r| r.velocity).collect();
        c.update(t, &Measurement::new(t, &p, &v).unwrap()).unwrap();
        let r = c.reference();
        for j in 0..6 {
            let dv = (r[j].velocity - last[j].velocity).abs();
            assert!(
                dv <= amax[j] * 1e-3 * (1.0 + 1e-9) + 1e-12,
                "joint {j} at {t}: velocity step {dv}"
            );
        }
        boundaries += c
            .events()
            .filter(|e| matches!(e.kind, EventKind::Started { .. }))
            .count();
        last = r.to_vec();
        if c.state() == ControlState::Holding {
            break;
        }
    }
    assert_eq!(c.state(), ControlState::Holding);
    for j in 0..6 {
        assert!((last[j].position - p2[j]).abs() < 1e-9);
    }
    assert!(boundaries >= 2);
}

/// The last move of a queue ending with a velocity is followed by a stop at the limits: the
/// arm holds where it comes to rest, and says so (catches a reference that runs on forever).
#[test]
fn a_move_that_ends_moving_is_braked_to_rest() {
    let mut c = started();
    let mut p1 = Q0;
    p1[0] += 0.1;
    let mut v1 = [0.0; 6];
    v1[0] = 0.2;
    c.move_to(&p1, Some(&v1)).unwrap();
    let mut t = 0.0;
    let mut r = c.reference().to_vec();
    while c.state() != ControlState::Holding && t < 5.0 {
        t += 1e-3;
        let p: Vec<f64> = r.iter().map(|s| s.position).collect();
        let v: Vec<f64> = r.iter().map(|s| s.velocity).collect();
        c.update(t, &Measurement::new(t, &p, &v).unwrap()).unwrap();
        r = c.reference().to_vec();
    }
    assert_eq!(c.state(), ControlState::Holding);
    assert!(c
        .events()
        .any(|e| matches!(e.kind, EventKind::Stopping { move_id: 0 })));
    // v²/2a past the target, braking at the limit
    let a = c.max_acceleration()[0];
    let want = p1[0] + 0.2 * 0.2 / (2.0 * a);
    assert!(
        (r[0].position - want).abs() < 1e-9,
        "{} vs {want}",
        r[0].position
    );
}

/// A NaN reading faults the controller with an event naming the joint, and it keeps returning
/// finite torques that fade out; a good reading afterwards holds, and clearing the fault lets
/// moves be queued again (catches NaN passed to the motors, or a fault that cannot be left).
#[test]
fn a_nan_reading_faults_and_torques_stay_finite() {
    let mut c = started();
    let mut t = 0.0;
    for _ in 0..10 {
        t += 1e-3;
        c.update(t, &reading(t, &Q0)).unwrap();
    }
    let mut bad = Q0;
    bad[4] = f64::NAN;
    t += 1e-3;
    let tau = c.update(t, &reading(t, &bad)).unwrap();
    assert!(tau.iter().all(|u| u.is_finite()));
    assert_eq!(c.state(), ControlState::Fault);
    assert!(c.wants_brakes());
    let fault = c.events().find_map(|e| match e.kind {
        EventKind::Fault { reason } => Some(reason),
        _ => None,
    });
    assert!(
        matches!(
            fault,
            Some(FaultReason::NonFiniteMeasurement {
                joint: 4,
                quantity: "position",
                ..
            })
        ),
        "{fault:?}"
    );
    assert_eq!(c.move_to(&Q0, None).unwrap_err(), ControlError::Faulted);
    for _ in 0..5 {
        t += 1e-3;
        let tau = c.update(t, &reading(t, &bad)).unwrap();
        assert!(tau.iter().all(|u| u.is_finite()));
    }
    t += 1e-3;
    c.update(t, &reading(t, &Q0)).unwrap();
    assert!(!c.wants_brakes());
    c.clear_fault();
    assert_eq!(c.state(), ControlState::Holding);
    c.move_to(&Q0, None).unwrap();
}

/// A stale reading and one from the past fault the controller; an update whose own time does
/// not advance is refused and changes nothing.
#[test]
fn stale_and_backward_readings() {
    let mut c = started();
    c.update(0.001, &reading(0.001, &Q0)).unwrap();
    assert_eq!(
        c.update(0.001, &reading(0.001, &Q0)).unwrap_err(),
        ControlError::TimeNotAdvancing {
            time: 0.001,
            last: 0.001
        }
    );
    assert_eq!(c.state(), ControlState::Idle);
    c.update(0.010, &reading(0.002, &Q0)).unwrap();
    assert_eq!(c.state(), ControlState::Fault);
    assert!(c.events().any(|e| matches!(
        e.kind,
        EventKind::Fault {
            reason: FaultReason::StaleMeasurement { .. }
        }
    )));

    let mut c = started();
    c.update(0.002, &reading(0.002, &Q0)).unwrap();
    c.update(0.003, &reading(0.001, &Q0)).unwrap();
    assert!(c.events().any(|e| matches!(
        e.kind,
        EventKind::Fault {
            reason: FaultReason::TimeNotAdvancing { .. }
        }
    )));
}

/// A Cartesian move goes through inverse kinematics to the solution nearest where the queue
/// ends: from the start pose, the pose of a nearby configuration gives that configuration back.
#[test]
fn move_to_pose_picks_the_nearest_solution() {
    let arm = ArmModel::vicarm();
    let mut c = started();
    let q = [0.05, 0.35, -0.35, 0.1, 0.2, -0.1];
    let pose = armctl::arm::flange_pose(&arm, &q).unwrap();
    let a = c.move_to_pose(&pose).unwrap();
    for j in 0..6 {
        assert!(
            (a.trajectory.final_position(j) - q[j]).abs() < 1e-8,
            "joint {j}: {} vs {}",
            a.trajectory.final_position(j),
            q[j]
        );
    }
}

/// Configuration values out of range are refused by name (catches an ease of 1 that would
/// make the slope zero, or a negative latency).
#[test]
fn bad_configuration_is_refused() {
    let bad = |f: &dyn Fn(&mut ControllerConfig)| {
        let mut cfg = ControllerConfig::paper();
        f(&mut cfg);
        Controller::new(ArmModel::vicarm(), cfg).unwrap_err()
    };
    assert!(matches!(
        bad(&|c| c.supervisor.ease = 1.0),
        ControlError::InvalidConfig(armctl::InvalidSetting {
            quantity: "supervisor.ease",
            ..
        })
    ));
    assert!(matches!(
        bad(&|c| c.supervisor.replan_latency = -0.01),
        ControlError::InvalidConfig(armctl::InvalidSetting {
            quantity: "supervisor.replan_latency",
            ..
        })
    ));
    assert!(matches!(
        bad(&|c| c.dt = f64::NAN),
        ControlError::InvalidConfig(armctl::InvalidSetting { quantity: "dt", .. })
    ));
    assert!(matches!(
        bad(&|c| c.max_velocity = Some(vec![1.0; 5])),
        ControlError::Length {
            what: "max_velocity",
            ..
        }
    ));
    assert!(matches!(
        bad(&|c| c.max_torque = Some(vec![1.0, 1.0, -1.0, 1.0, 1.0, 1.0])),
        ControlError::InvalidConfig(armctl::InvalidSetting {
            joint: Some(2),
            quantity: "max_torque",
            ..
        })
    ));
}

/// Readings of joint 1 reversing hard (from +3 to −3 rad/s at 120 rad/s², then on at −3 rad/s)
/// whose positions were integrated with the velocity at the end of each step, as MuJoCo's
/// semi-implicit Euler does and as a drive that differentiates its encoder reports: the
/// displacement differs from the trapezoid of the readings by half a period times the change
/// of speed, 3 mrad over the 50 ms window while the net displacement is near zero. Catches the
/// tachometer check without its half-period timing allowance (it faulted the SO-101 in 47 of
/// 100 benchmark runs). The same readings with the tachometer at half the speed must still
/// fault: the allowance does not hide a wrong tachometer.
#[test]
fn a_hard_reversal_integrated_at_the_step_end_is_not_a_tachometer_fault() {
    let run = |scale: f64| {
        let mut c = started();
        let (dt, mut p, mut v) = (1e-3, Q0, [0.0; 6]);
        v[1] = 3.0;
        let mut fault = None;
        for k in 1..=120 {
            let t = k as f64 * dt;
            v[1] = (3.0 - 120.0 * (t - 0.001)).max(-3.0);
            p[1] += dt * v[1];
            let mut read = v;
            read[1] *= scale;
            c.update(t, &Measurement::new(t, &p, &read).unwrap())
                .unwrap();
            let mut events = Vec::new();
            c.take_events(&mut events);
            if let Some(r) = events.iter().find_map(|e| {
                if let EventKind::Fault { reason } = e.kind {
                    Some(reason)
                } else {
                    None
                }
            }) {
                fault = Some(r);
                break;
            }
        }
        fault
    };
    assert_eq!(run(1.0), None);
    assert!(
        matches!(
            run(0.5),
            Some(FaultReason::TachometerDisagrees { joint: 1, .. })
        ),
        "{:?}",
        run(0.5)
    );
}
