//! The model-based scheme ([`ControllerConfig::model`]): the nominal model's feed-forward, the observer, and the supervisor that
//! decides on feasibility rather than on lag.

use armctl::arm::dynamics::{inverse_dynamics, mass_matrix};
use armctl::arm::ArmModel;
use armctl::control::limits::{torque_scaled_gains, FULL_TORQUE_ERROR, MAX_BANDWIDTH_FRACTION};
use armctl::control::{
    ControlState, Controller, ControllerConfig, EventKind, Gains, JointGains, ServoOptions,
    SupervisorMode, VelocitySource,
};
use armctl::signals::Measurement;

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;
use counting_alloc::allocations;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// Follow the plan exactly, the readings being the reference itself, for `ticks` ticks after
/// a move to `target`; `lag` (rad) is subtracted from joint 1's reading.
fn follow(
    c: &mut Controller,
    target: &[f64; 6],
    ticks: usize,
    lag: f64,
    mut each: impl FnMut(&Controller, f64),
) {
    c.update(0.0, &Measurement::new(0.0, &Q0, &[0.0; 6]).unwrap())
        .unwrap();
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
    // no PID (the readings lag the reference by a tick, which stiff gains would answer): the
    // command is then the feed-forward alone
    let zero = JointGains {
        proportional: 0.0,
        integral: 0.0,
        derivative: 0.0,
    };
    let config = ControllerConfig {
        observer: None,
        payload: None,
        gains: Gains::Custom(vec![zero; 6]),
        servo: ServoOptions {
            velocity: VelocitySource::Tachometer,
            ..ControllerConfig::model().servo
        },
        ..ControllerConfig::model()
    };
    assert!(config.servo.feedforward.model);
    let mut c = Controller::new(arm.clone(), config).unwrap();
    let target = [0.6, -0.2, 0.5, 0.4, -0.5, 0.6];
    let mut checked = 0;
    let mut accelerations: Vec<[f64; 6]> = Vec::new();
    follow(&mut c, &target, 900, 0.0, |c, t| {
        accelerations.push(core::array::from_fn(|j| c.reference()[j].acceleration));
        // past the bumpless fade of the move's start (20 ms time constant), and where the plan's
        // acceleration has held for 100 ms (the feed-forward smooths it over 5 ms)
        let k = accelerations.len();
        if t < 0.3
            || c.state() != ControlState::Moving
            || accelerations[k - 100..]
                .iter()
                .any(|a| a != &accelerations[k - 1])
        {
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
            let coulomb = if v[i] >= 0.0 {
                d.coulomb_link(true)
            } else {
                d.coulomb_link(false)
            };
            let want = tau[i]
                + d.armature() * a[i]
                + d.viscous_link() * v[i]
                + coulomb * (v[i] / 0.01).tanh();
            let got = c.last_command()[i];
            assert!(
                (got - want).abs() <= 1e-6 * want.abs().max(1.0) + 1e-6,
                "t {t}, joint {i}: {got} vs {want}"
            );
        }
        checked += 1;
    });
    assert!(checked > 50, "{checked}");
}

/// A joint lagging past its alarm limit with its drive far from saturation: the paper's
/// supervisor sounds the alarm and replans; the feasibility supervisor leaves the lag to the
/// servo (catches a feasibility mode that still alarms on the integrated error alone).
#[test]
fn lag_with_margin_alarms_the_paper_supervisor_only() {
    let arm = ArmModel::puma560();
    let target = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let mut alarms = [0usize; 2];
    for (k, base) in [ControllerConfig::paper(), ControllerConfig::model()]
        .into_iter()
        .enumerate()
    {
        let config = ControllerConfig {
            alarm_error: Some(vec![2e-3; 6]),
            ..base
        };
        let mode = config.supervisor.mode;
        let mut c = Controller::new(arm.clone(), config).unwrap();
        let mut saturated = false;
        follow(&mut c, &target, 400, 3e-3, |c, _| {
            saturated |= c.saturation()[1] != 0.0
        });
        assert!(
            !saturated,
            "{mode:?}: the lag must not saturate joint 1's drive"
        );
        alarms[k] = c
            .events()
            .filter(|e| matches!(e.kind, EventKind::Alarm { .. }))
            .count();
        if mode == SupervisorMode::Feasibility {
            assert_ne!(c.state(), ControlState::Fault);
        }
    }
    assert!(
        alarms[0] > 0,
        "the paper's supervisor alarms on 3 mrad of lag past a 2 mrad limit"
    );
    assert_eq!(
        alarms[1], 0,
        "the feasibility supervisor does not alarm on lag alone"
    );
    assert_eq!(
        ControllerConfig::model().supervisor.mode,
        SupervisorMode::Feasibility
    );
    assert_eq!(ControllerConfig::default(), ControllerConfig::model());
}

/// Torque-scaled gains: a triple pole on the zero pose's inertia (the integral no higher) whose
/// bandwidth makes the P term ask for the drive's whole torque at `FULL_TORQUE_ERROR`, within the arm's tuned
/// bandwidth and `MAX_BANDWIDTH_FRACTION/dt`. Torque limits are chosen here so that the
/// bandwidths come out at 10, 60 and 400 rad/s by the closed form (catches gains from the
/// inertia alone, a wrong square root, an unbounded bandwidth or a missing lower bound).
#[test]
fn torque_scaled_gains_reach_the_whole_torque_at_the_stated_error() {
    let arm = ArmModel::puma560();
    let dt = 1e-3;
    let mut m = [0.0; 36];
    mass_matrix(&arm, &[0.0; 6], &mut m).unwrap();
    let inertia: Vec<f64> = (0..6)
        .map(|i| m[i * 6 + i] + arm.joints()[i].drive.armature())
        .collect();
    let want_w = [10.0, 60.0, 400.0, 60.0, 10.0, 400.0];
    let tmax: Vec<f64> = (0..6)
        .map(|i| 3.0 * inertia[i] * FULL_TORQUE_ERROR * want_w[i] * want_w[i])
        .collect();
    let mut g = [JointGains {
        proportional: 0.0,
        integral: 0.0,
        derivative: 0.0,
    }; 6];
    torque_scaled_gains(&arm, &tmax, dt, &mut g).unwrap();
    let (low, high) = (25.0, MAX_BANDWIDTH_FRACTION / dt);
    for i in 0..6 {
        let w = want_w[i].clamp(low, high);
        let j = inertia[i];
        assert!(
            (g[i].derivative - 3.0 * j * w).abs() <= 1e-9 * g[i].derivative,
            "joint {i}: {:?}",
            g[i]
        );
        assert!(
            (g[i].proportional - 3.0 * j * w * w).abs() <= 1e-9 * g[i].proportional,
            "joint {i}: {:?}",
            g[i]
        );
        // the integral is the triple pole's or lower (bounded for the heaviest payload the
        // drives hold: limits.rs's own test checks that bound against the mass matrix)
        assert!(
            g[i].integral > 0.0 && g[i].integral <= j * w * w * w * (1.0 + 1e-9),
            "joint {i}: {:?}",
            g[i]
        );
        if want_w[i] == 60.0 {
            assert!((g[i].proportional * FULL_TORQUE_ERROR - tmax[i]).abs() <= 1e-9 * tmax[i]);
        }
    }
}

/// An alarm while a joint brakes into its target, ahead of its plan, with 50 ms of replanning:
/// holding the measured velocity for the latency would carry the joint past its target, so the
/// hover brakes instead, and its reference never passes the target (catches a hover that holds
/// the velocity whatever the distance left).
#[test]
fn the_hover_never_carries_a_joint_past_its_target() {
    let arm = ArmModel::puma560();
    let mut config = ControllerConfig::paper();
    config.supervisor.replan_latency = 0.05;
    let mut c = Controller::new(arm, config).unwrap();
    c.update(0.0, &Measurement::new(0.0, &Q0, &[0.0; 6]).unwrap())
        .unwrap();
    let mut target = Q0;
    target[0] += 0.3;
    c.move_to(&target, None).unwrap();
    // joint 0's reading: the reference until the distance left is near what the velocity
    // covers in the latency, then 0.6 rad/s faster than the reference asks (running ahead)
    let (mut t, mut ahead, mut hovered) = (0.0, false, 0);
    let mut p0 = Q0[0];
    for _ in 0..3000 {
        t += 1e-3;
        let r0 = c.reference()[0];
        if !ahead && r0.velocity > 0.0 && target[0] - r0.position < 0.012 + 0.8 * r0.velocity * 0.05
        {
            ahead = true;
        }
        let v0 = if ahead && c.state() == ControlState::Moving {
            r0.velocity + 0.6
        } else {
            r0.velocity
        };
        p0 = if ahead { p0 + v0 * 1e-3 } else { r0.position };
        let mut p: [f64; 6] = core::array::from_fn(|j| c.reference()[j].position);
        let mut v: [f64; 6] = core::array::from_fn(|j| c.reference()[j].velocity);
        (p[0], v[0]) = (p0, v0);
        c.update(t, &Measurement::new(t, &p, &v).unwrap()).unwrap();
        if c.state() == ControlState::Hovering {
            hovered += 1;
            assert!(
                c.reference()[0].position <= target[0] + 1e-12,
                "t {t}: hover reference {} past the target {}",
                c.reference()[0].position,
                target[0]
            );
        }
        if matches!(c.state(), ControlState::Holding | ControlState::Fault) {
            break;
        }
    }
    assert!(
        hovered > 0,
        "the case must hover while braking (ahead {ahead})"
    );
}

/// The payload identification of the default scheme, on the built-in PUMA 560 plant carrying
/// 2 kg at its flange that the controller is not told of: after a move of the three large
/// joints the estimate is reported as an event and its mass is near the true one (catches an
/// estimator not fed, fed the wrong sign of the load, or fed rows that lag the load estimate
/// differently).
#[test]
fn the_default_scheme_identifies_an_unknown_payload() {
    use armctl::arm::Payload;
    use armctl::experiment::{run, Move, RunOptions};
    use armctl::sim::{Plant, PlantConfig};
    let arm = ArmModel::puma560();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 5).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            2.0,
            [0.0, 0.0, 0.05],
            [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut c = Controller::new(arm, ControllerConfig::default()).unwrap();
    let target = [0.5, -0.2, 0.2, 0.0, 0.0, 0.0];
    let r = run(
        &mut plant,
        &mut c,
        &[Move::to(&target)],
        &RunOptions {
            max_duration: 4.0,
            settle: Some(0.3),
        },
    )
    .unwrap();
    let reported: Vec<f64> = r
        .events
        .iter()
        .filter_map(|e| {
            if let EventKind::PayloadEstimate { mass, .. } = e.kind {
                Some(mass)
            } else {
                None
            }
        })
        .collect();
    let e = c.payload_estimate().expect("an estimate after a move");
    eprintln!(
        "reported {reported:?}, final {} kg ± {} (com {:?})",
        e.mass, e.mass_std, e.com
    );
    // one when the data first tell the mass (150 ms into the move: the load estimate has not
    // settled, 1.1 kg here), one at the move's end, near the truth
    assert_eq!(reported.len(), 2, "{reported:?}");
    assert!(
        (reported[1] - 2.0).abs() < 0.2,
        "{} kg at the end",
        reported[1]
    );
    assert!((e.mass - 2.0).abs() < 0.2, "{} kg", e.mass);
}

/// The identified payload fed forward (`servo.feedforward.payload`): on the built-in PUMA 560
/// with 4 kg at the flange the controller was not told of, a move out identifies it, and on
/// the move back the tracking error of the joints that carry its weight (0–2: measured link
/// position against the reference, the largest over the move) is smaller with the payload in
/// the feed-forward than without — the plant, not the controller's own numbers, says so — and
/// the identification still finds the whole mass (the payload term kept out of what the
/// observer takes to produce the planned acceleration). Catches a payload term of the wrong
/// sign or at the wrong state, one never applied, and one fed back into the identification
/// (which then settled at half the mass). The wrist's roll (joint 5) is not held to it: the
/// centre of mass is identified centimetres off (biased by what the nominal model lacks), and
/// that offset puts a torque on the roll that the true payload, centred on it, does not.
#[test]
fn the_identified_payload_fed_forward_tracks_closer() {
    use armctl::arm::Payload;
    use armctl::experiment::{run, Move, RunOptions};
    use armctl::sim::{Plant, PlantConfig};
    let arm = ArmModel::puma560();
    let out = [0.6, -0.4, 0.5, 0.0, 0.3, 0.0];
    let run_back = |payload_ff: bool| {
        let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 5).unwrap();
        plant.reset(&Q0, &[0.0; 6]).unwrap();
        plant
            .set_payload(Payload::from_components(
                4.0,
                [0.0, 0.0, 0.05],
                [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
            ))
            .unwrap();
        let mut config = ControllerConfig::default();
        config.servo.feedforward.payload = payload_ff;
        let mut c = Controller::new(arm.clone(), config).unwrap();
        let r = run(
            &mut plant,
            &mut c,
            &[Move::to(&out), Move::to(&Q0)],
            &RunOptions {
                max_duration: 8.0,
                settle: Some(0.3),
            },
        )
        .unwrap();
        let mass = c.payload_estimate().expect("identified").mass;
        // the move back: from the second move's start to its end
        let started: Vec<f64> = r
            .events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::Started { .. }))
            .map(|e| e.time)
            .collect();
        assert_eq!(started.len(), 2, "{:?}", r.events);
        let mut worst = [0.0f64; 6];
        for k in r
            .ticks
            .iter()
            .filter(|k| k.time > started[1] && k.state == ControlState::Moving)
        {
            for j in 0..6 {
                worst[j] = worst[j].max((k.reference[j].position - k.link_position[j]).abs());
            }
        }
        eprintln!("payload fed forward {payload_ff}: {mass:.3} kg identified, worst tracking error per joint (rad) {worst:.5?}");
        (mass, worst)
    };
    let ((m_without, without), (m_with, with)) = (run_back(false), run_back(true));
    for m in [m_without, m_with] {
        assert!((m - 4.0).abs() < 0.4, "{m} kg identified of 4");
    }
    for j in 0..3 {
        assert!(
            with[j] < 0.7 * without[j],
            "joint {j}: {} rad with, {} rad without",
            with[j],
            without[j]
        );
    }
}

/// The default scheme's tick allocates nothing: a closed loop on the built-in PUMA 560 through
/// moves with a payload it was not told of (the observer, the payload identification, the
/// feed-forward, the scheduled gains, alarms and replans), counted by the counting allocator
/// (catches a Vec or Box made in the observer, the identification or the supervisor's
/// feasibility path).
#[test]
fn the_default_scheme_tick_does_not_allocate() {
    use armctl::arm::Payload;
    use armctl::sim::{Plant, PlantConfig};
    let arm = ArmModel::puma560();
    let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 7).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(
            4.0,
            [0.0, 0.0, 0.05],
            [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
        ))
        .unwrap();
    let mut config = ControllerConfig::default();
    config.supervisor.predict = true;
    config.servo.feedforward.payload = true;
    let mut c = Controller::new(arm, config).unwrap();
    let mut events = Vec::with_capacity(1 << 14);
    let (mut counted, mut sink) = (0usize, 0.0);
    let targets = [
        [0.6, -0.3, 0.3, 0.2, -0.2, 0.3],
        Q0,
        [-0.5, 0.1, -0.6, -0.2, 0.3, -0.3],
        Q0,
    ];
    for target in targets {
        if c.state() != ControlState::Fault {
            let _ = c.move_to(&target, None);
        }
        for _ in 0..2500 {
            let t = plant.state().time;
            let m = plant.measure();
            let before = allocations();
            let tau = c.update(t, &m).unwrap();
            plant.step(&tau).unwrap();
            counted += allocations() - before;
            sink += tau[1];
        }
        c.take_events(&mut events);
    }
    assert!(sink.is_finite());
    assert_eq!(counted, 0, "allocations in update + step");
    let count = |f: &dyn Fn(&EventKind) -> bool| events.iter().filter(|e| f(&e.kind)).count();
    assert!(count(&|k| matches!(k, EventKind::Started { .. })) >= 3);
    assert!(count(&|k| matches!(k, EventKind::PayloadEstimate { .. })) >= 3);
}

/// Feedback through the mass matrix (`servo.coupled_feedback`): on the built-in PUMA 560 with
/// 4 kg at the flange the controller was not told of, a move of the shoulder (joint 1) alone;
/// the elbow (joint 2), planned to stay still, is pushed off by the reaction of joint 1's
/// corrections through the coupled inertia (M₁₂) where each joint's servo sees only its own
/// error, and is held closer where the corrections go out through the mass matrix (joint 2's
/// row then carries M₂₁·J₁⁻¹ of joint 1's term). Measured on the plant's link positions.
/// Catches the matrix not applied (the two runs the same), applied transposed (`J⁻¹·M`) or
/// with the wrong sign (joint 2's error then grows).
#[test]
fn coupled_feedback_holds_a_still_joint_against_its_neighbours_corrections() {
    use armctl::arm::Payload;
    use armctl::experiment::{run, Move, RunOptions};
    use armctl::sim::{Plant, PlantConfig};
    let arm = ArmModel::puma560();
    let mut target = Q0;
    target[1] += 0.6;
    let worst = |coupled: bool| {
        let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 5).unwrap();
        plant.reset(&Q0, &[0.0; 6]).unwrap();
        plant
            .set_payload(Payload::from_components(
                4.0,
                [0.0, 0.0, 0.05],
                [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0],
            ))
            .unwrap();
        let mut config = ControllerConfig::default();
        config.servo.coupled_feedback = coupled;
        let mut c = Controller::new(arm.clone(), config).unwrap();
        let r = run(
            &mut plant,
            &mut c,
            &[Move::to(&target)],
            &RunOptions {
                max_duration: 5.0,
                settle: Some(0.3),
            },
        )
        .unwrap();
        let mut worst = [0.0f64; 6];
        for k in r.ticks.iter().filter(|k| k.state == ControlState::Moving) {
            for j in 0..6 {
                worst[j] = worst[j].max((k.reference[j].position - k.link_position[j]).abs());
            }
        }
        eprintln!("coupled {coupled}: worst tracking error per joint (rad) {worst:.6?}");
        worst
    };
    let (diagonal, coupled) = (worst(false), worst(true));
    // 1.5 against 4.3 mrad; M's transpose scaled instead (J⁻¹·M) gives 2.6
    assert!(
        coupled[2] < 0.5 * diagonal[2],
        "joint 2: {} rad coupled, {} rad diagonal",
        coupled[2],
        diagonal[2]
    );
    // the wrist, still and hardly coupled to the shoulder here, is left alone (J⁻¹·M pushes
    // joint 4 by 0.7 mrad)
    for j in 3..6 {
        assert!(coupled[j] < 1e-4, "joint {j}: {} rad", coupled[j]);
    }
}

/// A move's joints arrive when their readings are within the arrival tolerance of the target
/// and at rest, not when the plan ends: joint 1 is fed 5 mrad short of its target for 0.2 s
/// past the plan's end, joint 2 on its target but drifting at 0.05 rad/s for 0.1 s, the others
/// on the plan. Each arrival's time is checked against the first tick at which the fed readings
/// meet the tolerance, computed here from what was fed (catches arrivals at the plan's end, as
/// they came before, with joint 1's 5 mrad error; a velocity criterion left out; a joint reported
/// twice, or not at all).
#[test]
fn joints_arrive_within_the_tolerance_and_at_rest() {
    let config = ControllerConfig {
        observer: None,
        payload: None,
        servo: ServoOptions {
            velocity: VelocitySource::Tachometer,
            ..ControllerConfig::model().servo
        },
        ..ControllerConfig::model()
    };
    let (tol_p, tol_v) = (config.arrival_position, config.arrival_velocity);
    assert_eq!((tol_p, tol_v), (1e-3, 0.01));
    let mut c = Controller::new(ArmModel::puma560(), config).unwrap();
    let target = [0.3, 0.6, -0.1, 0.2, 0.0, 0.0];
    let mut q0 = Q0;
    q0[2] -= 0.48e-3;
    c.update(0.0, &Measurement::new(0.0, &q0, &[0.0; 6]).unwrap())
        .unwrap();
    let accepted = c.move_to(&target, None).unwrap();
    // the plan ends at its duration after the first tick (the move starts there)
    let end = 1e-3 + accepted.trajectory.duration();
    let mut first_within: [Option<f64>; 6] = [None; 6];
    let mut t = 0.0;
    for _ in 0..3000 {
        t += 1e-3;
        let mut p: [f64; 6] = core::array::from_fn(|j| c.reference()[j].position);
        let mut v: [f64; 6] = core::array::from_fn(|j| c.reference()[j].velocity);
        // joint 1 falls 5 mrad behind over the plan's last 50 ms, then creeps on at 25 mrad/s
        // for 0.2 s (within 1 mrad from 0.16 s, at rest from 0.2 s); joint 2 lags 0.48 mrad
        // throughout, then drifts at 12 mrad/s across its target from 40 ms before the end to
        // 40 ms after (within 1 mrad all the while, at rest from then); the velocities fed are
        // the positions' derivatives, as the tachometer check wants
        let (o1, w1) = if t <= end - 0.05 {
            (0.0, 0.0)
        } else if t <= end {
            (-5e-3 * (t - (end - 0.05)) / 0.05, -0.1)
        } else if t <= end + 0.2 {
            (-5e-3 * (1.0 - (t - end) / 0.2), 0.025)
        } else {
            (0.0, 0.0)
        };
        let (o2, w2) = if t > end - 0.04 && t <= end + 0.04 {
            (-0.48e-3 + 0.012 * (t - (end - 0.04)), 0.012)
        } else if t > end {
            (0.48e-3, 0.0)
        } else {
            (-0.48e-3, 0.0)
        };
        p[1] += o1;
        v[1] += w1;
        p[2] += o2;
        v[2] += w2;
        for j in 0..6 {
            if t >= end - 1e-9
                && first_within[j].is_none()
                && (p[j] - target[j]).abs() <= tol_p
                && v[j].abs() <= tol_v
            {
                first_within[j] = Some(t);
            }
        }
        c.update(t, &Measurement::new(t, &p, &v).unwrap()).unwrap();
    }
    let arrivals: Vec<(f64, usize, f64)> = c
        .events()
        .filter_map(|e| match e.kind {
            EventKind::Arrival {
                move_id,
                joint,
                position_error,
                ..
            } if move_id == accepted.id => Some((e.time, joint, position_error)),
            _ => None,
        })
        .collect();
    assert_eq!(
        arrivals.len(),
        6,
        "{arrivals:?} {:?}",
        c.events().collect::<Vec<_>>()
    );
    for j in 0..6 {
        let (time, _, error) = *arrivals
            .iter()
            .find(|a| a.1 == j)
            .unwrap_or_else(|| panic!("joint {j} did not arrive: {arrivals:?}"));
        let want = first_within[j].unwrap();
        // the controller reads the measurement of its own tick: the first one within
        assert!(
            (time - want).abs() < 0.5e-3,
            "joint {j}: arrived at {time}, readings within from {want} (plan end {end})"
        );
        assert!(error.abs() <= tol_p, "joint {j}: {error}");
    }
    let at = |j: usize| arrivals.iter().find(|a| a.1 == j).unwrap().0;
    assert!(
        at(1) > end + 0.199 && at(2) > end + 0.039 && at(2) < end + 0.042 && at(0) < end + 0.002,
        "{arrivals:?} (end {end})"
    );
}

/// The largest eigenvalue of M⁻¹·K_d at `q`, computed here with nalgebra's symmetric eigen
/// solver on K_d^½·M⁻¹·K_d^½ (M the PUMA's mass matrix with its armature, K_d the
/// controller's derivative gains in force), 1/s.
fn coupled_rate_at(arm: &ArmModel, c: &Controller, q: &[f64; 6]) -> f64 {
    let mut m = vec![0.0; 36];
    mass_matrix(arm, q, &mut m).unwrap();
    let mut mm = nalgebra::DMatrix::from_row_slice(6, 6, &m);
    for i in 0..6 {
        mm[(i, i)] += arm.joints()[i].drive.armature();
    }
    let inv = mm.try_inverse().unwrap();
    let root = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_fn(6, |i, _| {
        c.gains_in_force(i).unwrap().derivative.sqrt()
    }));
    let s = &root * inv * &root;
    let s = (&s + s.transpose()) * 0.5;
    s.symmetric_eigen().eigenvalues.max()
}

/// With `coupled_rate_limit`, the derivative loop's fastest coupled mode with the gains in force
/// stays within the limit (checked with an eigen solver of its own, not the controller's power
/// iteration), the rate the controller reports before the limit is that of the unlimited gains,
/// and no gain is raised. Catches the rate taken from the wrong matrix (M for M⁻¹, no armature),
/// a limit not applied or applied to one mode only while another stays too fast, and gains
/// raised where they should be lowered.
#[test]
fn the_coupled_rate_limit_holds_the_fastest_mode() {
    let arm = ArmModel::puma560();
    let q = [0.2, -0.4, 0.9, 0.3, -0.6, 0.4];
    let hold = |config: ControllerConfig| {
        let mut c = Controller::new(arm.clone(), config).unwrap();
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            c.update(t, &Measurement::new(t, &q, &[0.0; 6]).unwrap())
                .unwrap();
        }
        c
    };
    let free = hold(ControllerConfig::model());
    assert_eq!(free.coupled_rate(), 0.0, "no limit: not computed");
    let rate = coupled_rate_at(&arm, &free, &q);
    let dt = free.dt();
    let limit = 0.5 * rate * dt;
    let mut config = ControllerConfig::model();
    config.servo.coupled_rate_limit = limit;
    let held = hold(config);
    assert!(
        (held.coupled_rate() - rate).abs() <= 1e-6 * rate,
        "the controller's rate {} against {rate}",
        held.coupled_rate()
    );
    let after = coupled_rate_at(&arm, &held, &q);
    // to the power iteration's accuracy: after the limit the two fastest modes lie close
    // together, where its estimate converges slowly from below (4e-4 here)
    assert!(
        after <= limit / dt * (1.0 + 1e-3),
        "{after} 1/s with the limit {} 1/s (free: {rate})",
        limit / dt
    );
    assert!(
        after >= 0.9 * limit / dt,
        "lowered more than the limit asks: {after} against {}",
        limit / dt
    );
    for i in 0..6 {
        let (a, b) = (
            free.gains_in_force(i).unwrap(),
            held.gains_in_force(i).unwrap(),
        );
        assert!(
            b.derivative <= a.derivative * (1.0 + 1e-12)
                && b.proportional <= a.proportional * (1.0 + 1e-12),
            "joint {i}: {b:?} against {a:?}"
        );
    }
    assert!(free.gains_in_force(6).is_none());
}
