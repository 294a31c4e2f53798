//! Bad calls into the core, one test per row of `docs/bad_input.md`: each asserts the typed
//! error (its variant, and the joint or setting it names) and the exact text a user sees (its
//! `Display`), and that the call changed nothing. Rows marked *fixed* were silently accepted,
//! clamped or passed on as NaN before issue 10; their test is the regression.
//!
//! `BAD_INPUT_PRINT=1 cargo test -p armctl --test bad_input -- --nocapture --test-threads 1`
//! prints each row's text instead of comparing it (to regenerate the table).
#![allow(clippy::field_reassign_with_default)]

use armctl::arm::{flange_pose, ArmModel, IkError, KinematicsError, ModelError, Payload};
use armctl::control::{
    ControlError, ControlState, Controller, ControllerConfig, EventKind, FaultReason, Gains,
    JointGains, QUEUE_CAPACITY,
};
use armctl::nalgebra::{Isometry3, Translation3, UnitQuaternion};
use armctl::plan::{
    plan, plan_any_dof, plan_jerk, AnyDofProblem, JerkOptions, JerkProblem, PlanError, PlanOptions,
    Problem,
};
use armctl::signals::{Measurement, SignalError};
use armctl::sim::{Plant, PlantConfig, SimError, WaterTank};

/// Compares the text a user sees with the table's (or prints it, see the module doc).
fn shows(row: &str, e: &dyn std::fmt::Display, want: &str) {
    let got = e.to_string();
    if std::env::var_os("BAD_INPUT_PRINT").is_some() {
        println!("ROW {row}\t{got}");
        return;
    }
    assert_eq!(
        got, want,
        "row {row}: the message changed (update docs/bad_input.md)"
    );
}

/// Two joints, 1 rad/s and 2 rad/s², from rest at 0 to (0.5, -0.2).
fn two() -> Problem<2> {
    Problem {
        position: [0.0, 0.0],
        velocity: [0.0, 0.0],
        target_position: [0.5, -0.2],
        target_velocity: [0.0, 0.0],
        max_velocity: [1.0, 1.0],
        max_acceleration: [2.0, 2.0],
        min_position: [f64::NEG_INFINITY; 2],
        max_position: [f64::INFINITY; 2],
        min_velocity: None,
        min_acceleration: None,
    }
}

fn refused(p: &Problem<2>) -> PlanError {
    plan(p, &PlanOptions::default()).expect_err("refused")
}

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

/// A VIC-ARM controller that has had its first reading (at rest at `Q0`, t = 0).
fn started() -> Controller {
    let mut c = Controller::new(ArmModel::vicarm(), ControllerConfig::paper()).unwrap();
    c.update(0.0, &Measurement::new(0.0, &Q0, &[0.0; 6]).unwrap())
        .unwrap();
    c
}

fn config_error(change: impl FnOnce(&mut ControllerConfig)) -> ControlError {
    let mut c = ControllerConfig::paper();
    change(&mut c);
    Controller::new(ArmModel::vicarm(), c).expect_err("refused")
}

/// The fault the controller reports after `reading` at t = 0.001 s, and what it commands.
fn fault_after(reading: Measurement) -> (FaultReason, Controller, Vec<f64>) {
    let mut c = started();
    let tau = c
        .update(0.001, &reading)
        .expect("a bad reading faults, it is not refused");
    assert_eq!(c.state(), ControlState::Fault);
    assert!(c.wants_brakes(), "a lost reading asks for the brakes");
    let mut events = Vec::new();
    c.take_events(&mut events);
    let reason = events
        .iter()
        .find_map(|e| {
            if let EventKind::Fault { reason } = e.kind {
                Some(reason)
            } else {
                None
            }
        })
        .expect("a fault event");
    (reason, c, tau.to_vec())
}

// ---------------------------------------------------------------------------------------------
// The planner

/// P1. Catches a NaN start passed through to a NaN plan.
#[test]
fn p01_nan_position() {
    let mut p = two();
    p.position[1] = f64::NAN;
    let e = refused(&p);
    assert!(
        matches!(
            e,
            PlanError::NotFinite {
                joint: 1,
                quantity: "position",
                ..
            }
        ),
        "{e:?}"
    );
    shows("P1", &e, "joint 1: position is NaN, not a finite number");
}

/// P2. Catches a negative limit taken as its magnitude.
#[test]
fn p02_negative_acceleration_limit() {
    let mut p = two();
    p.max_acceleration[0] = -2.0;
    let e = refused(&p);
    assert!(
        matches!(
            e,
            PlanError::NonPositiveLimit {
                joint: 0,
                quantity: "max_acceleration",
                ..
            }
        ),
        "{e:?}"
    );
    shows(
        "P2",
        &e,
        "joint 0: max_acceleration is -2; it must be positive",
    );
}

/// P3. Catches an inverted range swapped silently.
#[test]
fn p03_inverted_range() {
    let mut p = two();
    p.min_position[1] = 1.0;
    p.max_position[1] = -1.0;
    let e = refused(&p);
    assert!(matches!(e, PlanError::EmptyRange { joint: 1, .. }), "{e:?}");
    shows("P3", &e, "joint 1: min_position 1 is above max_position -1");
}

/// P4. Catches a target clamped into the range.
#[test]
fn p04_target_outside_the_range() {
    let mut p = two();
    p.max_position[0] = 0.4;
    let e = refused(&p);
    assert!(
        matches!(e, PlanError::TargetOutOfRange { joint: 0, .. }),
        "{e:?}"
    );
    shows(
        "P4",
        &e,
        "joint 0: target position 0.5 is outside the range [-inf, 0.4]",
    );
}

/// P5. Catches a target speed clamped to the limit.
#[test]
fn p05_target_velocity_above_the_limit() {
    let mut p = two();
    p.target_velocity[0] = 1.5;
    let e = refused(&p);
    assert!(
        matches!(e, PlanError::TargetVelocityOutOfReach { joint: 0, .. }),
        "{e:?}"
    );
    shows(
        "P5",
        &e,
        "joint 0: target velocity 1.5 exceeds the velocity limit 1",
    );
}

/// P6. Catches a braking overshoot past a bound planned anyway.
#[test]
fn p06_the_brake_carries_the_joint_out_of_its_range() {
    let mut p = two();
    p.velocity[0] = 1.0;
    p.target_position[0] = 0.1;
    p.max_acceleration[0] = 1.0;
    p.max_position[0] = 0.2;
    let e = refused(&p);
    assert!(
        matches!(e, PlanError::PathOutOfRange { joint: 0, .. }),
        "{e:?}"
    );
    shows(
        "P6",
        &e,
        "joint 0: the motion reaches position 0.5, beyond the bound 0.2",
    );
}

/// P7. Catches an arrival velocity pointing back along the move accepted (the paper's illegal
/// call).
#[test]
fn p07_illogical_call() {
    let mut p = two();
    p.target_velocity[1] = 0.5;
    let e = refused(&p);
    assert!(matches!(e, PlanError::Illogical { joint: 1, .. }), "{e:?}");
    shows("P7", &e, "joint 1: illogical call: target velocity 0.5 with displacement -0.2; split the move into two calls");
}

/// P8. Catches numbers whose squares overflow planned into infinities.
#[test]
fn p08_out_of_scale() {
    let mut p = two();
    p.target_position[1] = 1e200;
    let e = refused(&p);
    assert!(
        matches!(
            e,
            PlanError::OutOfScale {
                joint: 1,
                quantity: "target_position",
                ..
            }
        ),
        "{e:?}"
    );
    shows("P8", &e, "joint 1: target_position is 100000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000, beyond the 10000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000 the planner takes; rescale the units");
}

/// P9. Catches a run-time problem of 13 joints indexing past the arrays (a panic).
#[test]
fn p09_too_many_joints() {
    let mut p = AnyDofProblem::new(12);
    p.dof = 13;
    let e = plan_any_dof(&p, &PlanOptions::default()).expect_err("refused");
    assert!(
        matches!(
            e,
            PlanError::TooManyJoints {
                got: 13,
                max: 12,
                ..
            }
        ),
        "{e:?}"
    );
    shows("P9", &e, "joint 12: a plan takes at most 12 joints, got 13");
}

/// P10. Catches a NaN option taken as the default.
#[test]
fn p10_nan_option() {
    let o = PlanOptions {
        daring_fraction: f64::NAN,
        ..Default::default()
    };
    let e = plan(&two(), &o).expect_err("refused");
    assert!(
        matches!(
            e,
            PlanError::InvalidOption {
                name: "daring_fraction",
                ..
            }
        ),
        "{e:?}"
    );
    shows(
        "P10",
        &e,
        "option daring_fraction is NaN; it must be a finite number above 0",
    );
}

/// P11. Catches a plan sampled at a NaN time returning NaN states.
#[test]
fn p11_sampling_at_a_nan_time() {
    let tr = plan(&two(), &PlanOptions::default()).unwrap();
    let e = tr.try_at(f64::NAN).expect_err("refused");
    assert!(
        matches!(
            e,
            PlanError::NotFinite {
                quantity: "time",
                ..
            }
        ),
        "{e:?}"
    );
    shows("P11", &e, "joint 0: time is NaN, not a finite number");
}

/// P12. Catches a per-direction lower limit that is not negative planned with (a division by
/// zero or a slope of the wrong sign).
#[test]
fn p12_non_negative_lower_limit() {
    let mut p = two();
    p.min_acceleration = Some([-2.0, 0.5]);
    let e = refused(&p);
    assert!(
        matches!(
            e,
            PlanError::NonNegativeLimit {
                joint: 1,
                quantity: "min_acceleration",
                ..
            }
        ),
        "{e:?}"
    );
    shows(
        "P12",
        &e,
        "joint 1: min_acceleration is 0.5; it must be negative",
    );
}

/// P13. Catches a target velocity below min_velocity planned (it would be passed on as a
/// final velocity the joint must not reach).
#[test]
fn p13_target_velocity_below_the_lower_limit() {
    let mut p = two();
    p.target_velocity = [0.0, -0.5];
    p.min_velocity = Some([-1.0, -0.3]);
    let e = refused(&p);
    assert!(
        matches!(e, PlanError::TargetVelocityOutOfReach { joint: 1, .. }),
        "{e:?}"
    );
    shows(
        "P13",
        &e,
        "joint 1: target velocity -0.5 exceeds the velocity limit -0.3",
    );
}

/// Two joints, third order: 1 rad/s, 2 rad/s², 10 rad/s³, from rest at 0 to (0.5, -0.2).
fn two_jerk() -> JerkProblem<2> {
    JerkProblem::rest_to_rest(
        [0.0, 0.0],
        [0.5, -0.2],
        [1.0, 1.0],
        [2.0, 2.0],
        [10.0, 10.0],
    )
}

/// Plans `p` third order (the default options), expecting a refusal.
fn refused_jerk(p: &JerkProblem<2>) -> PlanError {
    plan_jerk(p, &JerkOptions::default()).expect_err("the planner accepted bad input")
}

/// P14. Catches a jerk limit of zero planned (an infinitely long ramp) or divided by.
#[test]
fn p14_zero_jerk_limit() {
    let mut p = two_jerk();
    p.max_jerk[1] = 0.0;
    let e = refused_jerk(&p);
    assert!(
        matches!(
            e,
            PlanError::NonPositiveLimit {
                joint: 1,
                quantity: "max_jerk",
                ..
            }
        ),
        "{e:?}"
    );
    shows("P14", &e, "joint 1: max_jerk is 0; it must be positive");
}

/// P15. Catches an arrival acceleration beyond the acceleration limit accepted (third order).
#[test]
fn p15_target_acceleration_beyond_the_limit() {
    let mut p = two_jerk();
    p.target_acceleration[0] = 2.5;
    let e = refused_jerk(&p);
    assert!(
        matches!(
            e,
            PlanError::TargetStateOutOfReach {
                joint: 0,
                quantity: "target_acceleration",
                ..
            }
        ),
        "{e:?}"
    );
    shows(
        "P15",
        &e,
        "joint 0: target_acceleration is 2.5, beyond the limit 2",
    );
}

/// P16. Catches an arrival state that can only be reached from beyond the velocity limit
/// accepted: 0.9 rad/s while still decelerating at 2 rad/s² came from 0.9 + 2²/(2·10) = 1.1.
#[test]
fn p16_target_state_reached_only_from_beyond_the_velocity_limit() {
    let mut p = two_jerk();
    p.target_velocity[0] = 0.9;
    p.target_acceleration[0] = -2.0;
    let e = refused_jerk(&p);
    assert!(
        matches!(
            e,
            PlanError::TargetStateOutOfReach {
                joint: 0,
                quantity: "velocity before the target",
                ..
            }
        ),
        "{e:?}"
    );
    shows(
        "P16",
        &e,
        "joint 0: velocity before the target is 1.1, beyond the limit 1",
    );
}

/// P17. Catches a target velocity on its limit with the acceleration pointing back inside
/// accepted (it came from beyond the limit by less than f64 shows; step one then found no
/// profile and said so less clearly).
#[test]
fn p17_target_on_the_velocity_limit_still_decelerating() {
    let mut p = two_jerk();
    p.target_velocity[0] = 1.0;
    p.target_acceleration[0] = -1e-9;
    let e = refused_jerk(&p);
    assert!(
        matches!(
            e,
            PlanError::TargetStateOutOfReach {
                joint: 0,
                quantity: "target_acceleration on the velocity limit",
                ..
            }
        ),
        "{e:?}"
    );
    shows(
        "P17",
        &e,
        "joint 0: target_acceleration on the velocity limit is -0.000000001, beyond the limit 0",
    );
}

// ---------------------------------------------------------------------------------------------
// The arm and its URDF reader

const URDF_HEAD: &str = r#"<robot name="r"><link name="base"/><link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#;

fn urdf(joint: &str) -> String {
    format!("{URDF_HEAD}<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/>{joint}</joint></robot>")
}

/// A1. Catches text that is not XML reaching the model as an empty arm (or a panic).
#[test]
fn a01_urdf_that_is_not_xml() {
    let e = ArmModel::from_urdf_str("<robot name=\"r\"><link").expect_err("refused");
    assert!(
        matches!(&e, ModelError::Urdf { element, .. } if element == "robot"),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("URDF: robot: "), "{e}");
    shows("A1", &e, "URDF: robot: malformed URDF: No elements found");
}

/// A2. Catches a revolute joint without limits taken as unlimited.
#[test]
fn a02_urdf_joint_without_limits() {
    let e = ArmModel::from_urdf_str(&urdf("")).expect_err("refused");
    assert!(
        matches!(&e, ModelError::Urdf { element, .. } if element == "j1"),
        "{e:?}"
    );
    shows(
        "A2",
        &e,
        "URDF: j1: a revolute or prismatic joint needs <limit lower upper>",
    );
}

/// A3. Catches an inverted joint range swapped or emptied silently.
#[test]
fn a03_urdf_inverted_limits() {
    let e = ArmModel::from_urdf_str(&urdf(
        r#"<limit lower="1" upper="-1" effort="10" velocity="1"/>"#,
    ))
    .expect_err("refused");
    assert!(
        matches!(&e, ModelError::Urdf { element, .. } if element == "j1"),
        "{e:?}"
    );
    shows("A3", &e, "URDF: j1: limit lower 1 exceeds upper -1");
}

/// A4. Catches a negative effort limit taken as its magnitude.
#[test]
fn a04_urdf_negative_effort() {
    let e = ArmModel::from_urdf_str(&urdf(
        r#"<limit lower="-1" upper="1" effort="-10" velocity="1"/>"#,
    ))
    .expect_err("refused");
    assert!(
        matches!(&e, ModelError::Urdf { element, .. } if element == "j1"),
        "{e:?}"
    );
    shows(
        "A4",
        &e,
        "URDF: j1: limit effort = -10 must be non-negative",
    );
}

/// A5. Catches a link of negative mass.
#[test]
fn a05_urdf_negative_mass() {
    let text = urdf(r#"<limit lower="-1" upper="1" effort="10" velocity="1"/>"#)
        .replace("<mass value=\"1\"/>", "<mass value=\"-1\"/>");
    let e = ArmModel::from_urdf_str(&text).expect_err("refused");
    assert!(
        matches!(&e, ModelError::Urdf { element, .. } if element == "l1"),
        "{e:?}"
    );
    shows(
        "A5",
        &e,
        "URDF: l1: inertial mass -1 must be finite and non-negative",
    );
}

/// A6. Catches a tip link that is not in the file ignored (the whole chain taken).
#[test]
fn a06_urdf_unknown_tip_link() {
    let text = urdf(r#"<limit lower="-1" upper="1" effort="10" velocity="1"/>"#);
    let e = ArmModel::from_urdf_str_with_tip(&text, Some("hand")).expect_err("refused");
    assert!(
        matches!(&e, ModelError::Urdf { element, .. } if element == "hand"),
        "{e:?}"
    );
    shows("A6", &e, "URDF: hand: tip link does not exist");
}

/// A7. Catches a range set backwards, and a refused change that still changed the model.
#[test]
fn a07_joint_range_backwards() {
    let mut arm = ArmModel::vicarm();
    let before = arm.clone();
    let e = arm.set_joint_range(2, 1.0, -1.0).expect_err("refused");
    assert!(
        matches!(
            e,
            ModelError::InvalidParameter {
                joint: 2,
                quantity: "min_position",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(arm, before);
    shows(
        "A7",
        &e,
        "joint 2 (joint3): min_position = 1 is invalid: must not exceed max_position",
    );
}

/// A8. Catches a payload of negative mass.
#[test]
fn a08_payload_of_negative_mass() {
    let mut arm = ArmModel::vicarm();
    let e = arm
        .set_payload(Payload::from_components(-1.0, [0.0; 3], [0.0; 6]))
        .expect_err("refused");
    assert!(
        matches!(
            e,
            ModelError::InvalidArmParameter {
                part: "payload",
                quantity: "mass",
                ..
            }
        ),
        "{e:?}"
    );
    shows(
        "A8",
        &e,
        "payload: mass = -1 is invalid: must be finite and non-negative",
    );
}

/// A9 (*fixed*). Catches a payload beyond the scale of arms (1e100 m out) accepted: the plant
/// then failed to factor the arm's inertia on its first step.
#[test]
fn a09_payload_beyond_the_scale_of_arms() {
    let mut arm = ArmModel::vicarm();
    let e = arm
        .set_payload(Payload::from_components(1.0, [0.0, 0.0, 1e100], [0.0; 6]))
        .expect_err("refused");
    assert!(
        matches!(
            e,
            ModelError::InvalidArmParameter {
                part: "payload",
                quantity: "centre of mass",
                ..
            }
        ),
        "{e:?}"
    );
    // a kilometre out, which prints shorter
    let e = arm
        .set_payload(Payload::from_components(1.0, [0.0, 1000.0, 0.0], [0.0; 6]))
        .expect_err("refused");
    assert_eq!(
        arm.payload().mass,
        0.0,
        "the refused payloads were not attached"
    );
    shows("A9", &e, "payload: centre of mass = 1000 is invalid: is beyond the scale of an arm (at most 100 m from its frame)");
}

/// A10. Catches forward kinematics of too few joint positions reading past the slice.
#[test]
fn a10_kinematics_wrong_length() {
    let e = flange_pose(&ArmModel::vicarm(), &[0.0; 5]).expect_err("refused");
    assert!(
        matches!(
            e,
            KinematicsError::Length {
                expected: 6,
                got: 5,
                ..
            }
        ),
        "{e:?}"
    );
    shows("A10", &e, "joint positions: expected 6 entries, got 5");
}

/// A11. Catches a NaN joint position giving a NaN pose.
#[test]
fn a11_kinematics_nan() {
    let mut q = Q0;
    q[3] = f64::NAN;
    let e = flange_pose(&ArmModel::vicarm(), &q).expect_err("refused");
    assert!(
        matches!(e, KinematicsError::NotFinite { joint: 3, .. }),
        "{e:?}"
    );
    shows(
        "A11",
        &e,
        "joint 3 (joint4): position is NaN, not a finite number",
    );
}

/// A12. Catches a pose out of reach "solved" to the nearest configuration.
#[test]
fn a12_ik_pose_out_of_reach() {
    let pose = Isometry3::from_parts(Translation3::new(5.0, 0.0, 0.5), UnitQuaternion::identity());
    let e = armctl::arm::ik::closed_form(&ArmModel::puma560(), &pose, None).expect_err("refused");
    assert!(matches!(e, IkError::Unreachable { .. }), "{e:?}");
    assert!(
        e.to_string()
            .starts_with("pose out of reach: the wrist centre is "),
        "{e}"
    );
    shows("A12", &e, "pose out of reach: the wrist centre is 4.125943 m outside the workspace (farther from the shoulder than the arm reaches)");
}

// ---------------------------------------------------------------------------------------------
// The controller

/// C1. Catches a negative velocity limit taken as its magnitude.
#[test]
fn c01_negative_velocity_limit() {
    let e = config_error(|c| c.max_velocity = Some(vec![0.5, 0.5, -0.5, 0.5, 0.5, 0.5]));
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: Some(2),
                quantity: "max_velocity",
                ..
            })
        ),
        "{e:?}"
    );
    shows(
        "C1",
        &e,
        "joint 2: max_velocity = -0.5 is invalid: must be positive",
    );
}

/// C2. Catches a limit vector of the wrong length read short or padded.
#[test]
fn c02_torque_limits_of_the_wrong_length() {
    let e = config_error(|c| c.max_torque = Some(vec![10.0; 5]));
    assert!(
        matches!(
            e,
            ControlError::Length {
                what: "max_torque",
                expected: 6,
                got: 5
            }
        ),
        "{e:?}"
    );
    shows("C2", &e, "max_torque has 5 entries, the arm has 6 joints");
}

/// C3. Catches an easing factor outside (0, 1) clamped.
#[test]
fn c03_ease_out_of_range() {
    let e = config_error(|c| c.supervisor.ease = 1.5);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: None,
                quantity: "supervisor.ease",
                ..
            })
        ),
        "{e:?}"
    );
    shows(
        "C3",
        &e,
        "supervisor.ease = 1.5 is invalid: must lie in (0, 1)",
    );
}

/// C4. Catches a zero control period (a division by zero in the gains).
#[test]
fn c04_zero_period() {
    let e = config_error(|c| c.dt = 0.0);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting { quantity: "dt", .. })
        ),
        "{e:?}"
    );
    shows("C4", &e, "dt = 0 is invalid: must be finite and positive");
}

/// C5. Catches negative custom gains taken.
#[test]
fn c05_negative_gain() {
    let e = config_error(|c| {
        let mut g = vec![
            JointGains {
                proportional: 100.0,
                integral: 10.0,
                derivative: 5.0
            };
            6
        ];
        g[4].derivative = -5.0;
        c.gains = Gains::Custom(g);
    });
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: Some(4),
                quantity: "gains.derivative",
                ..
            })
        ),
        "{e:?}"
    );
    shows(
        "C5",
        &e,
        "joint 4: gains.derivative = -5 is invalid: must be finite and non-negative",
    );
}

/// C6. Catches a move before the controller knows where the arm is (a plan from zero).
#[test]
fn c06_move_before_the_first_reading() {
    let mut c = Controller::new(ArmModel::vicarm(), ControllerConfig::paper()).unwrap();
    let e = c.move_to(&Q0, None).expect_err("refused");
    assert_eq!(e, ControlError::NotStarted);
    assert_eq!(c.queued(), 0);
    shows("C6", &e, "no measurement yet: call update once before the first move, so the controller knows where the arm is");
}

/// C7. Catches a NaN target queued.
#[test]
fn c07_nan_target() {
    let mut c = started();
    let mut q = Q0;
    q[1] = f64::NAN;
    let e = c.move_to(&q, None).expect_err("refused");
    assert!(
        matches!(
            e,
            ControlError::NotFinite {
                joint: 1,
                quantity: "position",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(c.queued(), 0);
    shows("C7", &e, "joint 1: position is NaN, not a finite number");
}

/// C8. Catches a target beyond the joint's range clamped to its end.
#[test]
fn c08_target_outside_the_joint_range() {
    let mut c = started();
    let mut q = Q0;
    q[1] = 3.5;
    let e = c.move_to(&q, None).expect_err("refused");
    assert!(
        matches!(
            e,
            ControlError::Plan(PlanError::TargetOutOfRange { joint: 1, .. })
        ),
        "{e:?}"
    );
    assert_eq!(c.queued(), 0);
    shows("C8", &e, "joint 1: target position 3.5 is outside the range [-0.17453292519943295, 3.3161255787892263]");
}

/// C9. Catches a target of the wrong length read short.
#[test]
fn c09_target_of_the_wrong_length() {
    let mut c = started();
    let e = c.move_to(&[0.0; 7], None).expect_err("refused");
    assert!(
        matches!(
            e,
            ControlError::Length {
                what: "position",
                expected: 6,
                got: 7
            }
        ),
        "{e:?}"
    );
    shows("C9", &e, "position has 7 entries, the arm has 6 joints");
}

/// C10. Catches a full queue overwriting its oldest move.
#[test]
fn c10_queue_full() {
    let mut c = started();
    for k in 0..QUEUE_CAPACITY {
        let mut q = Q0;
        q[0] = if k % 2 == 0 { 0.1 } else { 0.0 };
        c.move_to(&q, None).unwrap();
    }
    let e = c.move_to(&Q0, None).expect_err("refused");
    assert_eq!(
        e,
        ControlError::QueueFull {
            capacity: QUEUE_CAPACITY
        }
    );
    assert_eq!(c.queued(), QUEUE_CAPACITY);
    shows("C10", &e, "the move queue is full (64 moves)");
}

/// C11. Catches a NaN update time taken as "now".
#[test]
fn c11_nan_update_time() {
    let mut c = started();
    let before = c.last_command().to_vec();
    let e = c
        .update(f64::NAN, &Measurement::new(0.001, &Q0, &[0.0; 6]).unwrap())
        .expect_err("refused");
    assert!(matches!(e, ControlError::NonFiniteTime { .. }), "{e:?}");
    assert_eq!(c.last_command().to_vec(), before);
    shows("C11", &e, "update time NaN s is not a finite number");
}

/// C12. Catches an update time going back re-running ticks.
#[test]
fn c12_update_time_going_back() {
    let mut c = started();
    let e = c
        .update(-0.001, &Measurement::new(0.0, &Q0, &[0.0; 6]).unwrap())
        .expect_err("refused");
    assert!(matches!(e, ControlError::TimeNotAdvancing { .. }), "{e:?}");
    assert_eq!(c.state(), ControlState::Idle);
    shows(
        "C12",
        &e,
        "update time -0.001 s does not advance past the last one, 0 s",
    );
}

/// C13. Catches a reading of another arm's joint count read short.
#[test]
fn c13_reading_of_the_wrong_joint_count() {
    let mut c = started();
    let e = c
        .update(
            0.001,
            &Measurement::new(0.001, &[0.0; 5], &[0.0; 5]).unwrap(),
        )
        .expect_err("refused");
    assert!(
        matches!(
            e,
            ControlError::Length {
                what: "measurement",
                expected: 6,
                got: 5
            }
        ),
        "{e:?}"
    );
    shows("C13", &e, "measurement has 5 entries, the arm has 6 joints");
}

/// C14. Catches a NaN reading passed into the servo (a NaN command): it faults, holds, fades
/// out, asks for the brakes.
#[test]
fn c14_nan_reading() {
    let mut v = [0.0; 6];
    v[4] = f64::NAN;
    let (reason, c, tau) = fault_after(Measurement::new(0.001, &Q0, &v).unwrap());
    assert!(
        matches!(
            reason,
            FaultReason::NonFiniteMeasurement {
                joint: 4,
                quantity: "velocity",
                ..
            }
        ),
        "{reason:?}"
    );
    assert!(tau.iter().all(|u| u.is_finite()));
    assert_eq!(c.state(), ControlState::Fault);
    shows(
        "C14",
        &reason,
        "joint 4: measured velocity is NaN, not a finite number",
    );
}

/// C15 (*fixed*). Catches a finite but absurd reading (1e308 rad) passed into the servo: its
/// command was NaN.
#[test]
fn c15_absurd_reading() {
    let mut q = Q0;
    q[1] = 1e308;
    let (reason, _, tau) = fault_after(Measurement::new(0.001, &q, &[0.0; 6]).unwrap());
    assert!(
        matches!(
            reason,
            FaultReason::ImplausibleMeasurement {
                joint: 1,
                quantity: "position",
                ..
            }
        ),
        "{reason:?}"
    );
    assert!(tau.iter().all(|u| u.is_finite()), "{tau:?}");
    shows(
        "C15",
        &reason,
        "joint 1: measured position 1e308 is beyond 9.599310885968812, not a reading of this arm",
    );
}

/// C16. Catches a stale reading used as if it were fresh.
#[test]
fn c16_stale_reading() {
    let mut c = started();
    c.update(0.001, &Measurement::new(0.001, &Q0, &[0.0; 6]).unwrap())
        .unwrap();
    let tau = c
        .update(0.020, &Measurement::new(0.001, &Q0, &[0.0; 6]).unwrap())
        .unwrap();
    assert!(tau.iter().all(|u| u.is_finite()));
    let mut events = Vec::new();
    c.take_events(&mut events);
    let reason = events
        .iter()
        .find_map(|e| {
            if let EventKind::Fault { reason } = e.kind {
                Some(reason)
            } else {
                None
            }
        })
        .expect("a fault");
    assert!(
        matches!(reason, FaultReason::StaleMeasurement { .. }),
        "{reason:?}"
    );
    shows(
        "C16",
        &reason,
        "the measurement is 0.019 s old, more than the 0.005 s allowed",
    );
}

/// C17. Catches a move queued while the controller is in fault.
#[test]
fn c17_move_in_fault() {
    let mut v = [0.0; 6];
    v[0] = f64::INFINITY;
    let (_, mut c, _) = fault_after(Measurement::new(0.001, &Q0, &v).unwrap());
    let e = c.move_to(&Q0, None).expect_err("refused");
    assert_eq!(e, ControlError::Faulted);
    shows("C17", &e, "the controller is in fault; clear_fault() first");
    // and after clearing it, a move is taken
    c.clear_fault();
    c.update(0.002, &Measurement::new(0.002, &Q0, &[0.0; 6]).unwrap())
        .unwrap();
    c.move_to(&Q0, None).unwrap();
}

/// C18 (*fixed*). Catches gains so large that the servo's terms overflow (1e308 on a 2 rad/s
/// velocity error is +inf; the bumpless offset of the first tick then makes inf − inf, a NaN
/// command passed on): it faults and fades the last finite command.
#[test]
fn c18_gains_that_overflow() {
    let mut cfg = ControllerConfig::paper();
    cfg.gains = Gains::Custom(vec![
        JointGains {
            proportional: 1e308,
            integral: 0.0,
            derivative: 1e308
        };
        6
    ]);
    let mut c = Controller::new(ArmModel::vicarm(), cfg).unwrap();
    let tau = c
        .update(
            0.0,
            &Measurement::new(0.0, &Q0, &[0.0, 0.0, -2.0, 0.0, 0.0, 0.0]).unwrap(),
        )
        .unwrap();
    assert!(tau.iter().all(|u| u.is_finite()), "{tau:?}");
    assert_eq!(c.state(), ControlState::Fault);
    let reason = c
        .events()
        .find_map(|e| {
            if let EventKind::Fault { reason } = e.kind {
                Some(reason)
            } else {
                None
            }
        })
        .expect("a fault");
    assert!(
        matches!(reason, FaultReason::NonFiniteCommand { joint: 2 }),
        "{reason:?}"
    );
    // the next ticks stay finite too
    for k in 1..50 {
        let t = k as f64 * 1e-3;
        let tau = c
            .update(t, &Measurement::new(t, &Q0, &[0.0; 6]).unwrap())
            .unwrap();
        assert!(tau.iter().all(|u| u.is_finite()), "tick {k}: {tau:?}");
    }
    shows("C18", &reason, "joint 2: the servo's command is not a finite number (its terms overflow); the last command is faded out");
}

/// C19 (*fixed*, found by the fuzzer). Catches a target outside the range accepted because
/// the arm starts outside it (in its end stop): the plan may bring the joint back in, never end
/// out there.
#[test]
fn c19_target_outside_the_range_from_outside_it() {
    let arm = ArmModel::vicarm();
    let hi = arm.joints()[1].max_position;
    let mut c = Controller::new(arm, ControllerConfig::paper()).unwrap();
    let mut q = Q0;
    q[1] = hi + 0.05;
    c.update(0.0, &Measurement::new(0.0, &q, &[0.0; 6]).unwrap())
        .unwrap();
    let mut t = q;
    t[1] = hi + 0.02;
    let e = c.move_to(&t, None).expect_err("refused");
    assert!(
        matches!(
            e,
            ControlError::Plan(PlanError::TargetOutOfRange { joint: 1, .. })
        ),
        "{e:?}"
    );
    assert_eq!(c.queued(), 0);
    // back into the range is taken
    t[1] = hi - 0.1;
    c.move_to(&t, None).unwrap();
    shows("C19", &e, "joint 1: target position 3.3361255787892263 is outside the range [-0.17453292519943295, 3.3161255787892263]");
}

/// C20. Catches a NaN torque-rate limit taken as no limit (every comparison with NaN is false).
#[test]
fn c20_nan_torque_rate_limit() {
    let e = config_error(|c| {
        c.max_torque_rate = Some(vec![1000.0, 1000.0, 1000.0, f64::NAN, 1000.0, 1000.0])
    });
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: Some(3),
                quantity: "max_torque_rate",
                ..
            })
        ),
        "{e:?}"
    );
    shows(
        "C20",
        &e,
        "joint 3: max_torque_rate = NaN is invalid: must be positive (N·m/s; inf for no limit)",
    );
}

/// C21. Catches a stall window too long to mean anything taken (or wrapped).
#[test]
fn c21_stall_window_too_long() {
    let e = config_error(|c| c.stall_ticks = 1_000_000);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: None,
                quantity: "stall_ticks",
                ..
            })
        ),
        "{e:?}"
    );
    shows(
        "C21",
        &e,
        "stall_ticks = 1000000 is invalid: must be at most 60000 (a minute at 1 kHz)",
    );
}

/// C22. A URDF without inertial data (every mass and inertia zero): its gains and default
/// acceleration limits cannot come from the model. Catches a controller built with zero gains
/// and infinite limits (it was accepted, and the first move refused with "max_acceleration is
/// inf"), and one that refuses although the user gave both.
#[test]
fn c22_an_arm_without_inertial_data() {
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/arm6.urdf"))
        .unwrap();
    let massless: String = xml
        .lines()
        .map(|l| {
            if l.contains("<mass ") {
                "<mass value=\"0\"/>"
            } else if l.contains("<inertia ") {
                "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let arm = ArmModel::from_urdf_str(&massless)
        .expect("a URDF without masses is a valid kinematic model");
    let n = arm.dof();
    for scheme in [ControllerConfig::default(), ControllerConfig::paper()] {
        let e = Controller::new(arm.clone(), scheme.clone()).expect_err("refused");
        assert!(
            matches!(
                e,
                ControlError::NoInertia {
                    joint: 0,
                    missing: "gains and max_acceleration"
                }
            ),
            "{e:?}"
        );
        let mut c = scheme.clone();
        c.max_acceleration = Some(vec![2.0; n]);
        let e = Controller::new(arm.clone(), c).expect_err("refused");
        assert!(
            matches!(
                e,
                ControlError::NoInertia {
                    joint: 0,
                    missing: "gains"
                }
            ),
            "{e:?}"
        );
        let mut c = scheme;
        c.gains = Gains::Custom(vec![
            JointGains {
                proportional: 50.0,
                integral: 100.0,
                derivative: 5.0
            };
            n
        ]);
        c.max_acceleration = Some(vec![2.0; n]);
        let mut ctl = Controller::new(arm.clone(), c).expect("both given: accepted");
        ctl.update(
            0.0,
            &Measurement::new(0.0, &vec![0.0; n], &vec![0.0; n]).unwrap(),
        )
        .unwrap();
        let mut target = vec![0.0; n];
        target[0] = 0.3;
        ctl.move_to(&target, None)
            .expect("a move with the limits given");
    }
    let e = Controller::new(arm, ControllerConfig::default()).expect_err("refused");
    shows("C22", &e, "joint 0: the arm model gives it no inertia (no mass beyond it, no drive armature), so its gains and max_acceleration cannot be derived from the model; give gains and max_acceleration, or the model's inertial data");
}

/// C23. The identified payload's feed-forward asked without the identification (the paper's
/// scheme has none). Catches an option that silently does nothing.
#[test]
fn c23_payload_feedforward_without_identification() {
    let e = config_error(|c| c.servo.feedforward.payload = true);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: None,
                quantity: "servo.feedforward.payload",
                ..
            })
        ),
        "{e:?}"
    );
    shows("C23", &e, "servo.feedforward.payload = NaN is invalid: the identified payload's feed-forward needs the model feed-forward and the payload identification on");
    // with both on (the default scheme) it is taken
    let mut c = ControllerConfig::default();
    c.servo.feedforward.payload = true;
    Controller::new(ArmModel::vicarm(), c).expect("accepted");
}

/// C24. A jerk limit the planner cannot take (zero here; negative, 1e9 and NaN in
/// tests/control_jerk.rs). Catches a zero jerk accepted (every third-order plan then refused
/// mid-move) or clamped silently.
#[test]
fn c24_zero_jerk_limit() {
    let e = config_error(|c| {
        c.jerk = armctl::control::JerkLimits::Given(vec![0.0, 100.0, 100.0, 100.0, 100.0, 100.0])
    });
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: Some(0),
                quantity: "max_jerk",
                ..
            })
        ),
        "{e:?}"
    );
    shows(
        "C24",
        &e,
        "joint 0: max_jerk = 0 is invalid: must lie in [1e-8, 1e8] rad/s³",
    );
}

/// C25. An arrival tolerance of zero (no joint would ever be reported arrived) or NaN (every
/// comparison false: the same). Catches either accepted.
#[test]
fn c25_zero_arrival_tolerance() {
    let e = config_error(|c| c.arrival_position = 0.0);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: None,
                quantity: "arrival_position",
                ..
            })
        ),
        "{e:?}"
    );
    shows(
        "C25",
        &e,
        "arrival_position = 0 is invalid: must be finite and positive (rad)",
    );
    let e = config_error(|c| c.arrival_velocity = f64::NAN);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: None,
                quantity: "arrival_velocity",
                ..
            })
        ),
        "{e:?}"
    );
}

/// C26. A negative coupled-rate limit (or NaN) accepted: every mode would be "too fast" and
/// every gain driven to zero. Catches either taken.
#[test]
fn c26_negative_coupled_rate_limit() {
    let e = config_error(|c| c.servo.coupled_rate_limit = -1.0);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                joint: None,
                quantity: "servo.coupled_rate_limit",
                ..
            })
        ),
        "{e:?}"
    );
    shows("C26", &e, "servo.coupled_rate_limit = -1 is invalid: must be finite and non-negative (a fraction of the control rate; 0: no limit)");
    let e = config_error(|c| c.servo.coupled_rate_limit = f64::NAN);
    assert!(
        matches!(
            e,
            ControlError::InvalidConfig(armctl::InvalidSetting {
                quantity: "servo.coupled_rate_limit",
                ..
            })
        ),
        "{e:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// The plant and the signals

/// S1. Catches a NaN torque integrated into a NaN state.
#[test]
fn s01_nan_torque() {
    let mut plant = Plant::new(ArmModel::puma560(), PlantConfig::default(), 1).unwrap();
    let before = *plant.state();
    let mut tau = [0.0; 6];
    tau[5] = f64::NAN;
    let e = plant.step(&tau).expect_err("refused");
    assert!(
        matches!(
            e,
            SimError::NotFinite {
                joint: 5,
                quantity: "torque command",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(*plant.state(), before);
    shows(
        "S1",
        &e,
        "joint 5: torque command is NaN, not a finite number",
    );
}

/// S2. Catches a negative period.
#[test]
fn s02_negative_period() {
    let cfg = PlantConfig {
        dt: -1e-3,
        ..Default::default()
    };
    let e = Plant::new(ArmModel::puma560(), cfg, 1).expect_err("refused");
    assert!(
        matches!(
            e,
            SimError::InvalidConfig(armctl::InvalidSetting { quantity: "dt", .. })
        ),
        "{e:?}"
    );
    shows(
        "S2",
        &e,
        "dt = -0.001 is invalid: must be finite and positive",
    );
}

/// S3 (*fixed*). Catches a gear contact too stiff for the sub-step (1 kHz at ζ = 1, 5
/// sub-steps of 1 ms): taken, it diverged to positions of 1e300 rad before the step erred.
#[test]
fn s03_gear_contact_too_stiff_for_the_sub_step() {
    let cfg = PlantConfig {
        backlash_frequency: 1000.0,
        ..Default::default()
    };
    let e = Plant::new(ArmModel::vicarm(), cfg, 1).expect_err("refused");
    assert!(
        matches!(
            e,
            SimError::InvalidConfig(armctl::InvalidSetting {
                quantity: "backlash_frequency",
                ..
            })
        ),
        "{e:?}"
    );
    // more sub-steps integrate it
    Plant::new(
        ArmModel::vicarm(),
        PlantConfig {
            backlash_frequency: 1000.0,
            backlash_substeps: 20,
            ..Default::default()
        },
        1,
    )
    .unwrap();
    shows("S3", &e, "backlash_frequency = 1000 is invalid: the gear contact would not be stable at this sub-step: (2πf·h)² + 4ζ·2πf·h must stay within 2 and ζ·2πf·h within 0.5, h = dt / backlash_substeps; lower backlash_frequency or backlash_damping_ratio, or raise backlash_substeps");
}

/// S4. Catches a negative drag coefficient (a tank that pushes).
#[test]
fn s04_negative_drag() {
    let mut plant = Plant::new(ArmModel::vicarm(), PlantConfig::default(), 1).unwrap();
    let tank = WaterTank {
        min: [-1.0; 3],
        max: [1.0; 3],
        linear_drag: -2.0,
        quadratic_drag: 0.0,
    };
    let e = plant.set_medium(Some(tank)).expect_err("refused");
    assert!(
        matches!(
            e,
            SimError::InvalidConfig(armctl::InvalidSetting {
                quantity: "linear_drag",
                ..
            })
        ),
        "{e:?}"
    );
    assert!(plant.medium().is_none());
    shows(
        "S4",
        &e,
        "linear_drag = -2 is invalid: must be finite and non-negative",
    );
}

/// S8 (*fixed*, found by the fuzzer). Catches a drag coefficient beyond any liquid's (1e234
/// N·s²/m²) accepted: the plant's dynamics were NaN on the first step in the tank.
#[test]
fn s08_drag_beyond_the_scale_of_a_liquid() {
    let mut plant = Plant::new(ArmModel::vicarm(), PlantConfig::default(), 1).unwrap();
    let tank = WaterTank {
        min: [-1.0; 3],
        max: [1.0; 3],
        linear_drag: 2.0,
        quadratic_drag: 1.766542101052911e234,
    };
    let e = plant.set_medium(Some(tank)).expect_err("refused");
    assert!(
        matches!(
            e,
            SimError::InvalidConfig(armctl::InvalidSetting {
                quantity: "quadratic_drag",
                ..
            })
        ),
        "{e:?}"
    );
    assert!(plant.medium().is_none());
    let mut tank = tank;
    tank.quadratic_drag = 2e6;
    shows(
        "S8",
        &plant.set_medium(Some(tank)).expect_err("refused"),
        "quadratic_drag = 2000000 is invalid: is beyond the scale of a liquid (at most 1e6)",
    );
}

/// S9 (*fixed*, found by the fuzzer). Catches a drag too strong for the period accepted: held
/// explicitly over it, 3.3e5 N·s/m made the dynamics NaN on the first step, 300 N·s/m grew the
/// VIC-ARM's speeds to 1.8e3 rad/s. Refused when the tank is set (at the present state) and by
/// every step (as the arm moves deeper in, or faster), the state kept.
#[test]
fn s09_drag_too_strong_for_the_period() {
    let mut plant = Plant::new(ArmModel::vicarm(), PlantConfig::default(), 1).unwrap();
    plant.reset(&Q0, &[0.0; 6]).unwrap();
    let tank = WaterTank {
        min: [-1e3; 3],
        max: [1e3; 3],
        linear_drag: 331898.9852750438,
        quadratic_drag: 0.0,
    };
    let e = plant.set_medium(Some(tank)).expect_err("refused");
    assert!(matches!(e, SimError::DragTooStiff { .. }), "{e:?}");
    assert!(plant.medium().is_none());
    // a quadratic drag that is fine at rest and too strong at speed: the step refuses it
    let tank = WaterTank {
        min: [-1e3; 3],
        max: [1e3; 3],
        linear_drag: 0.0,
        quadratic_drag: 3e4,
    };
    plant.set_medium(Some(tank)).unwrap();
    plant.reset(&Q0, &[0.0, 0.0, 0.0, 2.0, 2.0, 2.0]).unwrap();
    let before = *plant.state();
    let e = plant.step(&[0.0; 6]).expect_err("refused");
    assert!(matches!(e, SimError::DragTooStiff { .. }), "{e:?}");
    assert_eq!(*plant.state(), before);
    shows("S9", &e, "joint 4: the water's drag is too strong to hold over a period (dt·λ_max(M⁻¹D) = 16.384250301814763, at most 1.5)");
}

/// S10. Catches an end stop too stiff for the sub-step accepted (100 Hz at ζ = 1 on the PUMA,
/// one sub-step of 1 ms: past semi-implicit Euler's half margin), and a refusal of the same
/// stop where more sub-steps integrate it.
#[test]
fn s10_end_stop_too_stiff_for_the_sub_step() {
    let cfg = PlantConfig {
        end_stop_frequency: 100.0,
        ..Default::default()
    };
    let e = Plant::new(ArmModel::puma560(), cfg, 1).expect_err("refused");
    assert!(
        matches!(
            e,
            SimError::InvalidConfig(armctl::InvalidSetting {
                quantity: "end_stop_frequency",
                joint: None,
                ..
            })
        ),
        "{e:?}"
    );
    // more sub-steps integrate it
    Plant::new(
        ArmModel::puma560(),
        PlantConfig {
            end_stop_frequency: 100.0,
            substeps: 2,
            ..Default::default()
        },
        1,
    )
    .unwrap();
    shows("S10", &e, "end_stop_frequency = 100 is invalid: the end-stop contact would not be stable at this sub-step: (2πf·h)² + 4ζ·2πf·h must stay within 2 and ζ·2πf·h within 0.5, h = dt / substeps (dt / backlash_substeps when a joint has backlash); lower end_stop_frequency or end_stop_damping_ratio, raise the sub-steps, or turn end_stops off");
}

/// S5. Catches a reset to a NaN state.
#[test]
fn s05_reset_to_nan() {
    let mut plant = Plant::new(ArmModel::vicarm(), PlantConfig::default(), 1).unwrap();
    let mut qd = [0.0; 6];
    qd[2] = f64::INFINITY;
    let e = plant.reset(&Q0, &qd).expect_err("refused");
    assert!(
        matches!(
            e,
            SimError::NotFinite {
                joint: 2,
                quantity: "qd",
                ..
            }
        ),
        "{e:?}"
    );
    shows("S5", &e, "joint 2: qd is inf, not a finite number");
}

/// S6. Catches a brake of a joint the arm does not have (an index past the arrays).
#[test]
fn s06_brake_of_a_missing_joint() {
    let mut plant = Plant::new(ArmModel::vicarm(), PlantConfig::default(), 1).unwrap();
    let e = plant.set_brake(6, true).expect_err("refused");
    assert_eq!(e, SimError::NoSuchJoint { joint: 6, dof: 6 });
    shows("S6", &e, "joint 6 does not exist: the arm has 6 joints");
}

/// S7. Catches a reading whose velocity has fewer entries than its position.
#[test]
fn s07_reading_of_mismatched_lengths() {
    let e = Measurement::new(0.0, &[0.0; 6], &[0.0; 5]).expect_err("refused");
    assert_eq!(
        e,
        SignalError::Length {
            what: "velocity",
            expected: 6,
            got: 5
        }
    );
    shows("S7", &e, "velocity has 5 entries, 6 were expected");
}
