//! The controller in third order (issue 15, item 5): jerk limits given, or derived from a
//! torque-rate limit through each joint's inertia; moves, chained moves and replans planned
//! jerk-limited from the measured position and velocity and the reference's acceleration, so
//! the reference's acceleration never steps (checked tick by tick against the jerk limits,
//! where second-order plans are shown to step it).
#![allow(clippy::needless_range_loop)]

use armctl::arm::dynamics::mass_matrix;
use armctl::arm::{ArmModel, Payload};
use armctl::control::{
    ControlError, ControlState, Controller, ControllerConfig, Event, EventKind, JerkLimits,
    MotionPlan, JERK_RATE_FRACTION,
};
use armctl::plan::JointState;
use armctl::sim::{Plant, PlantConfig};
use nalgebra::{Matrix3, Vector3};

const QP: [f64; 6] = [0.0, 0.5, -0.8, 0.0, 0.3, 0.0];

fn out() -> [f64; 6] {
    let mut q = QP;
    for j in 0..3 {
        q[j] += 0.4;
    }
    q
}

/// A closed loop on the PUMA 560's plant (every effect on), recording the reference of every
/// tick and the events.
struct Loop {
    plant: Plant,
    ctl: Controller,
    references: Vec<[JointState; 6]>,
    states: Vec<ControlState>,
    events: Vec<Event>,
}

impl Loop {
    fn new(config: ControllerConfig, payload: Option<f64>) -> Self {
        let arm = ArmModel::puma560();
        let mut plant = Plant::new(arm.clone(), PlantConfig::default(), 11).unwrap();
        plant.reset(&QP, &[0.0; 6]).unwrap();
        if let Some(mass) = payload {
            // the controller is not told of it
            plant
                .set_payload(Payload {
                    mass,
                    com: Vector3::new(0.0, 0.0, 0.05),
                    inertia: Matrix3::identity() * 4e-4 * mass,
                })
                .unwrap();
        }
        let ctl = Controller::new(arm, config).unwrap();
        Self {
            plant,
            ctl,
            references: Vec::new(),
            states: Vec::new(),
            events: Vec::new(),
        }
    }

    fn tick(&mut self) {
        let t = self.plant.state().time;
        let m = self.plant.measure();
        let u = self.ctl.update(t, &m).unwrap();
        let mut r = [JointState::default(); 6];
        r.copy_from_slice(self.ctl.reference());
        self.references.push(r);
        self.states.push(self.ctl.state());
        self.plant.step(&u).unwrap();
        self.ctl.take_events(&mut self.events);
    }

    /// Run until the controller holds again (at most `max` ticks); false if it did not.
    fn until_holding(&mut self, max: usize) -> bool {
        for k in 0..max {
            self.tick();
            if k > 2
                && !matches!(
                    self.ctl.state(),
                    ControlState::Moving | ControlState::Hovering
                )
            {
                return self.ctl.state() == ControlState::Holding;
            }
        }
        false
    }

    fn count(&self, f: impl Fn(&EventKind) -> bool) -> usize {
        self.events.iter().filter(|e| f(&e.kind)).count()
    }

    /// The largest step of each joint's reference acceleration between consecutive ticks
    /// while a move is followed, as a multiple of `jerk·dt` (rad/s² per tick).
    fn worst_acceleration_step(&self, jerk: &[f64], dt: f64) -> f64 {
        let mut worst = 0.0f64;
        for k in 1..self.references.len() {
            let following =
                |s: ControlState| matches!(s, ControlState::Moving | ControlState::Hovering);
            if !(following(self.states[k]) || following(self.states[k - 1])) {
                continue;
            }
            for j in 0..6 {
                let step = (self.references[k][j].acceleration
                    - self.references[k - 1][j].acceleration)
                    .abs();
                worst = worst.max(step / (jerk[j] * dt));
            }
        }
        worst
    }
}

fn paper_with_rate(rate: f64, jerk: JerkLimits) -> ControllerConfig {
    let mut c = ControllerConfig::paper();
    c.supervisor.replan_latency = 0.02;
    c.max_torque_rate = Some(vec![rate; 6]);
    c.jerk = jerk;
    c
}

/// The jerk limits derived at the first reading: half each joint's torque rate over its own
/// inertia there (mass-matrix diagonal plus rotor), computed here from the public dynamics.
/// Would fail with the inertia of another pose (the zero pose's), without the armature, or
/// with the fraction or the cap on the acceleration taken wrongly.
#[test]
fn derived_jerk_limits_are_the_torque_rate_over_the_inertia_at_the_first_pose() {
    let arm = ArmModel::puma560();
    let rate = [1000.0, 800.0, 600.0, 50.0, 40.0, f64::INFINITY];
    let mut cfg = ControllerConfig::paper();
    cfg.max_torque_rate = Some(rate.to_vec());
    let mut ctl = Controller::new(arm.clone(), cfg).unwrap();
    assert!(ctl.third_order());
    let m = armctl::signals::Measurement::new(0.0, &QP, &[0.0; 6]).unwrap();
    ctl.update(0.0, &m).unwrap();
    let mut mm = [0.0; 36];
    mass_matrix(&arm, &QP, &mut mm).unwrap();
    for j in 0..6 {
        let inertia = mm[j * 6 + j] + arm.joints()[j].drive.armature();
        let want =
            (JERK_RATE_FRACTION * rate[j] / inertia).min(ctl.max_acceleration()[j] / ctl.dt());
        let got = ctl.max_jerk()[j];
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "joint {j}: jerk limit {got}, expected {want} (inertia {inertia} kg·m²)"
        );
    }
    // the joint without a rate limit: its acceleration within one period
    assert_eq!(ctl.max_jerk()[5], ctl.max_acceleration()[5] / ctl.dt());
    // without a rate limit, second order
    let ctl2 = Controller::new(arm.clone(), ControllerConfig::paper()).unwrap();
    assert!(!ctl2.third_order());
    // second order asked for, whatever the rate limit
    let c3 = ControllerConfig {
        max_torque_rate: Some(rate.to_vec()),
        jerk: JerkLimits::SecondOrder,
        ..ControllerConfig::paper()
    };
    assert!(!Controller::new(arm, c3).unwrap().third_order());
}

/// A move with an unweighed payload that makes the paper's supervisor alarm and replan (behind
/// its 20 ms hover): in third order the reference's acceleration changes by at most the jerk
/// limit times the period on every tick — across the move's start and end, the replans and
/// the hovers. The same run planned second order steps it by hundreds of times that, so the
/// check can fail: a replan from zero acceleration, a hover that holds the velocity, or a
/// second-order plan anywhere would.
#[test]
fn third_order_replans_and_hovers_never_step_the_reference_acceleration() {
    let jerk = [40.0, 30.0, 100.0, 400.0, 400.0, 400.0];
    let mut l = Loop::new(
        paper_with_rate(f64::INFINITY, JerkLimits::Given(jerk.to_vec())),
        Some(4.0),
    );
    l.tick();
    let accepted = l.ctl.move_to(&out(), None).unwrap();
    assert!(matches!(accepted.trajectory, MotionPlan::Third(_)));
    assert!(
        l.until_holding(20_000),
        "did not arrive: {:?}",
        l.events.last()
    );
    let replans = l.count(|k| matches!(k, EventKind::Replan { .. }));
    let hovers = l.count(|k| matches!(k, EventKind::Hover { .. }));
    assert!(
        replans >= 1 && hovers >= 1,
        "the payload was to cause a replan: {replans} replans, {hovers} hovers"
    );
    let dt = l.ctl.dt();
    let worst = l.worst_acceleration_step(&jerk, dt);
    eprintln!("third order: {replans} replans, {hovers} hovers, worst acceleration step {worst:.3} x jerk·dt");
    assert!(
        worst <= 1.0 + 1e-6,
        "the reference's acceleration stepped by {worst} x jerk·dt"
    );
    assert_eq!(l.count(|k| matches!(k, EventKind::Fault { .. })), 0);

    let mut l2 = Loop::new(
        paper_with_rate(f64::INFINITY, JerkLimits::SecondOrder),
        Some(6.0),
    );
    l2.tick();
    l2.ctl.move_to(&out(), None).unwrap();
    l2.until_holding(20_000);
    let worst2 = l2.worst_acceleration_step(&jerk, dt);
    eprintln!("second order: worst acceleration step {worst2:.1} x jerk·dt");
    assert!(
        worst2 > 10.0,
        "second order stepped the acceleration by only {worst2} x jerk·dt"
    );
}

/// Chained moves in third order: the first ends moving (a final velocity), the second starts
/// from its end state without an acceleration step, and the arm arrives at the second target
/// (the plant's true state within 5 mrad).
#[test]
fn chained_third_order_moves_pass_through_and_arrive() {
    let cfg = ControllerConfig {
        max_torque_rate: Some(vec![1000.0; 6]),
        ..ControllerConfig::model()
    };
    let mut l = Loop::new(cfg, None);
    l.tick();
    let mid: Vec<f64> = (0..6)
        .map(|j| QP[j] + if j < 3 { 0.2 } else { 0.0 })
        .collect();
    let v = [0.2, 0.2, 0.2, 0.0, 0.0, 0.0];
    let a = l.ctl.move_to(&mid, Some(&v)).unwrap();
    for j in 0..3 {
        assert!((a.trajectory.final_velocity(j) - v[j]).abs() < 1e-9 || a.trajectory.relaxed()[j]);
    }
    l.ctl.move_to(&out(), None).unwrap();
    assert!(
        l.until_holding(20_000),
        "did not arrive: {:?}",
        l.events.last()
    );
    let starts = l.count(|k| matches!(k, EventKind::Started { .. }));
    assert_eq!(starts, 2);
    let jerk = l.ctl.max_jerk().to_vec();
    let worst = l.worst_acceleration_step(&jerk, l.ctl.dt());
    assert!(
        worst <= 1.0 + 1e-6,
        "the reference's acceleration stepped by {worst} x jerk·dt"
    );
    for j in 0..6 {
        let e = l.plant.state().position[j] - out()[j];
        assert!(e.abs() < 5e-3, "joint {j}: {e} rad off the target");
    }
}

/// Jerk limits that are not numbers, not positive, beyond the planner's range or of the wrong
/// length are refused, typed, naming the joint and the setting (docs/bad_input.md C24 has the
/// zero's text).
#[test]
fn c24_bad_jerk_limits_are_refused_naming_the_joint() {
    let arm = ArmModel::puma560();
    for (bad, joint) in [(f64::NAN, 2), (0.0, 0), (-5.0, 4), (1e9, 1)] {
        let mut v = vec![100.0; 6];
        v[joint] = bad;
        let cfg = ControllerConfig {
            jerk: JerkLimits::Given(v),
            ..ControllerConfig::paper()
        };
        match Controller::new(arm.clone(), cfg) {
            Err(ControlError::NotFinite {
                joint: j,
                quantity: "max_jerk",
                ..
            }) => assert!(bad.is_nan() && j == joint),
            Err(
                e @ ControlError::InvalidConfig(armctl::InvalidSetting {
                    joint: Some(j),
                    quantity: "max_jerk",
                    ..
                }),
            ) => {
                assert_eq!(j, joint);
                assert!(e.to_string().contains("max_jerk"), "{e}");
            }
            other => panic!("{bad} on joint {joint}: {other:?}"),
        }
    }
    let cfg = ControllerConfig {
        jerk: JerkLimits::Given(vec![100.0; 5]),
        ..ControllerConfig::paper()
    };
    assert!(matches!(
        Controller::new(arm, cfg),
        Err(ControlError::Length {
            what: "max_jerk",
            expected: 6,
            got: 5
        })
    ));
}
