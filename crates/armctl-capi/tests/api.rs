//! The C ABI called as a C program calls it (the exported functions, raw pointers), checked
//! against closed forms, against the Rust API it wraps, and for what it must refuse.

use armctl::arm::{flange_pose, ArmModel, Payload};
use armctl::control::{Controller, ControllerConfig};
use armctl::plan::{plan_any_dof, AnyDofProblem, PlanOptions};
use armctl::sim::{Plant, PlantConfig};
use armctl_capi::*;
use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};

fn last_error() -> String {
    // SAFETY: never null, NUL-terminated.
    unsafe { CStr::from_ptr(armctl_last_error()) }
        .to_str()
        .unwrap()
        .to_string()
}

fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn builtin(name: &str) -> *mut ArmctlArm {
    let mut arm = null_mut();
    assert_eq!(
        unsafe { armctl_arm_builtin(c(name).as_ptr(), &mut arm) },
        ArmctlStatus::Ok,
        "{}",
        last_error()
    );
    arm
}

fn one_joint(third_order: bool) -> ArmctlPlanProblem {
    let mut p = std::mem::MaybeUninit::<ArmctlPlanProblem>::uninit();
    assert_eq!(
        unsafe { armctl_plan_problem_init(p.as_mut_ptr(), 1) },
        ArmctlStatus::Ok
    );
    let mut p = unsafe { p.assume_init() };
    p.target_position[0] = 1.0;
    p.max_velocity[0] = 1.0;
    p.max_acceleration[0] = 2.0;
    p.max_jerk[0] = 10.0;
    p.third_order = third_order;
    p
}

fn plan(p: &ArmctlPlanProblem) -> Result<*mut ArmctlTrajectory, (ArmctlStatus, String)> {
    let mut tr = null_mut();
    match unsafe { armctl_plan(p, &mut tr) } {
        ArmctlStatus::Ok => Ok(tr),
        s => {
            assert!(tr.is_null(), "a refused plan leaves no handle");
            Err((s, last_error()))
        }
    }
}

fn sample(tr: *const ArmctlTrajectory, t: f64, n: usize) -> ([f64; 12], [f64; 12], [f64; 12]) {
    let (mut q, mut qd, mut qdd) = ([0.0; 12], [0.0; 12], [0.0; 12]);
    assert_eq!(
        unsafe {
            armctl_trajectory_at(tr, t, q.as_mut_ptr(), qd.as_mut_ptr(), qdd.as_mut_ptr(), n)
        },
        ArmctlStatus::Ok
    );
    (q, qd, qdd)
}

#[test]
fn plans_match_their_closed_forms() {
    // catches: fields mapped to the wrong limit, the order flag ignored, the sample's outputs
    // swapped. 1 rad at 1 rad/s and 2 rad/s²: 0.5 s up, 0.5 s cruise... d/v + v/a = 1.5 s; with
    // 10 rad/s³ each ramp of acceleration takes 0.2 s, so 0.2 s more: 1.7 s.
    for (third, expected) in [(false, 1.5), (true, 1.7)] {
        let tr = plan(&one_joint(third)).unwrap();
        let (mut d, mut order) = (0.0, 0);
        unsafe {
            assert_eq!(armctl_trajectory_duration(tr, &mut d), ArmctlStatus::Ok);
            assert_eq!(armctl_trajectory_order(tr, &mut order), ArmctlStatus::Ok);
        }
        assert!(
            (d - expected).abs() < 1e-9,
            "order {order}: {d} s, expected {expected} s"
        );
        assert_eq!(order, if third { 3 } else { 2 });
        // by symmetry, half way at half time, cruising
        let (q, qd, qdd) = sample(tr, d / 2.0, 1);
        assert!(
            (q[0] - 0.5).abs() < 1e-9 && (qd[0] - 1.0).abs() < 1e-9 && qdd[0].abs() < 1e-9,
            "{q:?} {qd:?} {qdd:?}"
        );
        // the acceleration ramp: at 0.1 s into the third-order plan, a = j·t = 1 rad/s²
        if third {
            let (_, _, a) = sample(tr, 0.1, 1);
            assert!((a[0] - 1.0).abs() < 1e-9, "{a:?}");
        } else {
            let (_, _, a) = sample(tr, 0.1, 1);
            assert_eq!(a[0], 2.0);
        }
        unsafe { armctl_trajectory_free(tr) };
    }
}

#[test]
fn a_many_joint_plan_is_the_rust_planners_bit_for_bit() {
    // catches: a field of the C problem read into another one of the Rust problem (every array
    // here differs, so any swap changes the plan), entries past dof read, synchronisation ignored
    let n = 4;
    let mut p = one_joint(false);
    p.dof = n;
    let mut r = AnyDofProblem::new(n);
    for j in 0..n {
        let x = j as f64;
        p.position[j] = 0.1 * x - 0.2;
        p.velocity[j] = 0.05 * x;
        p.target_position[j] = 1.0 - 0.4 * x;
        p.target_velocity[j] = if j == 0 { 0.1 } else { 0.0 };
        p.max_velocity[j] = 1.0 + 0.3 * x;
        p.max_acceleration[j] = 2.0 + 0.7 * x;
        p.min_position[j] = -3.0 - x;
        p.max_position[j] = 3.0 + x;
        r.position[j] = p.position[j];
        r.velocity[j] = p.velocity[j];
        r.target_position[j] = p.target_position[j];
        r.target_velocity[j] = p.target_velocity[j];
        r.max_velocity[j] = p.max_velocity[j];
        r.max_acceleration[j] = p.max_acceleration[j];
        r.min_position[j] = p.min_position[j];
        r.max_position[j] = p.max_position[j];
    }
    // garbage past dof is not read
    p.max_velocity[n] = f64::NAN;
    for (sync_c, sync) in [
        (
            ArmctlSynchronization::Paper,
            armctl::plan::Synchronization::Paper,
        ),
        (
            ArmctlSynchronization::Exact,
            armctl::plan::Synchronization::Exact,
        ),
    ] {
        p.synchronization = sync_c as u32;
        let tr = plan(&p).unwrap();
        let rust = plan_any_dof(
            &r,
            &PlanOptions {
                synchronization: sync,
                ..PlanOptions::default()
            },
        )
        .unwrap();
        let mut d = 0.0;
        unsafe { armctl_trajectory_duration(tr, &mut d) };
        assert_eq!(d.to_bits(), rust.duration().to_bits(), "{sync:?}");
        for k in 0..=20 {
            let t = d * k as f64 / 20.0;
            let (q, qd, qdd) = sample(tr, t, n);
            let s = rust.at(t);
            for j in 0..n {
                assert_eq!(
                    [q[j], qd[j], qdd[j]].map(f64::to_bits),
                    [s[j].position, s[j].velocity, s[j].acceleration].map(f64::to_bits)
                );
            }
        }
        unsafe { armctl_trajectory_free(tr) };
    }
    // the final state, by an independent reading: the plan ends at the target
    p.synchronization = 0;
    let tr = plan(&p).unwrap();
    let mut d = 0.0;
    unsafe { armctl_trajectory_duration(tr, &mut d) };
    let (q, _, _) = sample(tr, d, n);
    for (got, want) in q.iter().zip(&p.target_position).take(n) {
        assert!((got - want).abs() < 1e-9);
    }
    unsafe { armctl_trajectory_free(tr) };
}

#[test]
fn planner_refusals_name_the_joint_and_the_limit() {
    // catches: a refusal reported as Ok, an untyped status, a text that does not say which joint
    let mut p = one_joint(false);
    p.max_acceleration[0] = -2.0;
    let (s, text) = plan(&p).unwrap_err();
    assert_eq!(s, ArmctlStatus::PlanError);
    assert!(
        text.contains("joint 0") && text.contains("max_acceleration"),
        "{text}"
    );
    // a second-order problem with a start acceleration: not silently dropped
    let mut p = one_joint(false);
    p.acceleration[0] = 0.5;
    let (s, text) = plan(&p).unwrap_err();
    assert_eq!(s, ArmctlStatus::InvalidArgument);
    assert!(
        text.contains("joint 0") && text.contains("third_order"),
        "{text}"
    );
    // an enum value that names no member
    let mut p = one_joint(false);
    p.synchronization = 7;
    assert_eq!(plan(&p).unwrap_err().0, ArmctlStatus::InvalidArgument);
    // the joint count
    let mut p = one_joint(false);
    p.dof = 13;
    assert_eq!(plan(&p).unwrap_err().0, ArmctlStatus::InvalidArgument);
    let mut q = one_joint(false);
    assert_eq!(
        unsafe { armctl_plan_problem_init(&mut q, 0) },
        ArmctlStatus::InvalidArgument
    );
    assert_eq!(
        q,
        one_joint(false),
        "a refused init leaves the struct as it was"
    );
    // a NaN limit
    let mut p = one_joint(true);
    p.max_jerk[0] = f64::NAN;
    let (s, text) = plan(&p).unwrap_err();
    assert_eq!(s, ArmctlStatus::PlanError);
    assert!(text.contains("joint 0"), "{text}");
    // nulls
    let mut tr = null_mut();
    assert_eq!(
        unsafe { armctl_plan(null(), &mut tr) },
        ArmctlStatus::NullArgument
    );
    assert!(last_error().contains("problem"), "{}", last_error());
    assert_eq!(
        unsafe { armctl_plan(&one_joint(false), null_mut()) },
        ArmctlStatus::NullArgument
    );
    let tr = plan(&one_joint(false)).unwrap();
    let mut x = [0.0; 2];
    assert_eq!(
        unsafe { armctl_trajectory_at(tr, 0.5, x.as_mut_ptr(), x.as_mut_ptr(), null_mut(), 1) },
        ArmctlStatus::NullArgument
    );
    assert!(
        last_error().contains("acceleration is null"),
        "{}",
        last_error()
    );
    assert_eq!(
        unsafe { armctl_trajectory_at(tr, 0.5, x.as_mut_ptr(), x.as_mut_ptr(), x.as_mut_ptr(), 2) },
        ArmctlStatus::BadLength
    );
    assert!(
        last_error().contains("has 2 entries, the arm has 1 joints"),
        "{}",
        last_error()
    );
    assert_eq!(
        unsafe {
            armctl_trajectory_at(
                tr,
                f64::NAN,
                x.as_mut_ptr(),
                x.as_mut_ptr(),
                x.as_mut_ptr(),
                1,
            )
        },
        ArmctlStatus::InvalidArgument
    );
    let mut d = 0.0;
    assert_eq!(
        unsafe { armctl_trajectory_duration(null(), &mut d) },
        ArmctlStatus::NullArgument
    );
    unsafe { armctl_trajectory_free(tr) };
    unsafe { armctl_trajectory_free(null_mut()) };
}

#[test]
fn arms_from_names_and_urdf_and_their_refusals() {
    // catches: a missing file reported as a model error, a null tip taken as an empty name, the
    // handle left dangling on failure, a pose written column-major
    let mut arm = std::ptr::dangling_mut::<ArmctlArm>();
    assert_eq!(
        unsafe { armctl_arm_builtin(c("vic-arm").as_ptr(), &mut arm) },
        ArmctlStatus::InvalidArgument
    );
    assert!(arm.is_null());
    assert!(
        last_error().contains("vic-arm") && last_error().contains("vicarm"),
        "{}",
        last_error()
    );
    let bad = [0xffu8, 0xfe, 0];
    assert_eq!(
        unsafe { armctl_arm_builtin(bad.as_ptr() as *const c_char, &mut arm) },
        ArmctlStatus::InvalidArgument
    );
    assert!(last_error().contains("UTF-8"), "{}", last_error());
    assert_eq!(
        unsafe { armctl_arm_builtin(null(), &mut arm) },
        ArmctlStatus::NullArgument
    );

    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../armctl/tests/data/arm6.urdf"
    );
    assert_eq!(
        unsafe { armctl_arm_from_urdf_file(c(urdf).as_ptr(), null(), &mut arm) },
        ArmctlStatus::Ok,
        "{}",
        last_error()
    );
    let mut n = 0;
    unsafe { armctl_arm_dof(arm, &mut n) };
    let rust = ArmModel::from_urdf_file(urdf).unwrap();
    assert_eq!(n, rust.dof());
    let q = [0.3, -0.8, 1.1, -0.4, 0.5, 0.2];
    let mut pose = [0.0; 16];
    assert_eq!(
        unsafe { armctl_arm_flange_pose(arm, q.as_ptr(), 6, pose.as_mut_ptr()) },
        ArmctlStatus::Ok
    );
    let m = flange_pose(&rust, &q).unwrap();
    assert_eq!(
        [pose[3], pose[7], pose[11]],
        [m.translation.x, m.translation.y, m.translation.z]
    );
    assert_eq!(&pose[12..], &[0.0, 0.0, 0.0, 1.0]);
    let (mut lo, mut hi) = ([0.0; 6], [0.0; 6]);
    assert_eq!(
        unsafe { armctl_arm_joint_range(arm, lo.as_mut_ptr(), hi.as_mut_ptr(), 6) },
        ArmctlStatus::Ok
    );
    for (j, joint) in rust.joints().iter().enumerate() {
        assert_eq!((lo[j], hi[j]), (joint.min_position, joint.max_position));
    }
    unsafe { armctl_arm_free(arm) };

    let missing = c("/nonexistent/arm.urdf");
    assert_eq!(
        unsafe { armctl_arm_from_urdf_file(missing.as_ptr(), null(), &mut arm) },
        ArmctlStatus::FileError
    );
    assert!(
        arm.is_null() && last_error().contains("/nonexistent/arm.urdf"),
        "{}",
        last_error()
    );
    let xml = std::fs::read_to_string(urdf).unwrap();
    assert_eq!(
        unsafe {
            armctl_arm_from_urdf_string(c(&xml).as_ptr(), c("no_such_link").as_ptr(), &mut arm)
        },
        ArmctlStatus::ModelError
    );
    assert!(last_error().contains("no_such_link"), "{}", last_error());
    assert_eq!(
        unsafe { armctl_arm_from_urdf_string(c("<robot").as_ptr(), null(), &mut arm) },
        ArmctlStatus::ModelError
    );
    assert!(arm.is_null());
}

struct Loop {
    ctl: *mut ArmctlController,
    plant: *mut ArmctlPlant,
    arm: *mut ArmctlArm,
}

impl Loop {
    fn new(name: &str, config: Option<&ArmctlControllerConfig>, seed: u64, start: &[f64]) -> Self {
        let arm = builtin(name);
        let (mut ctl, mut plant) = (null_mut(), null_mut());
        unsafe {
            assert_eq!(
                armctl_controller_new(arm, config.map_or(null(), |c| c as *const _), &mut ctl),
                ArmctlStatus::Ok,
                "{}",
                last_error()
            );
            assert_eq!(
                armctl_plant_new(arm, seed, false, &mut plant),
                ArmctlStatus::Ok
            );
            assert_eq!(
                armctl_plant_reset(plant, start.as_ptr(), [0.0; 12].as_ptr(), start.len()),
                ArmctlStatus::Ok
            );
        }
        Self { ctl, plant, arm }
    }
    fn state(&self) -> ArmctlControlState {
        let mut s = ArmctlControlState::Fault;
        assert_eq!(
            unsafe { armctl_controller_state(self.ctl, &mut s) },
            ArmctlStatus::Ok
        );
        s
    }
    fn events(&mut self) -> Vec<(ArmctlEventKind, String, Option<String>, i32, i64)> {
        let mut out = Vec::new();
        let mut e = std::mem::MaybeUninit::<ArmctlEvent>::uninit();
        let mut got = false;
        loop {
            assert_eq!(
                unsafe { armctl_controller_poll_event(self.ctl, e.as_mut_ptr(), &mut got) },
                ArmctlStatus::Ok
            );
            if !got {
                return out;
            }
            let e = unsafe { e.assume_init_ref() };
            let name = unsafe { CStr::from_ptr(e.name) }
                .to_str()
                .unwrap()
                .to_string();
            let cause = (!e.cause.is_null()).then(|| {
                unsafe { CStr::from_ptr(e.cause) }
                    .to_str()
                    .unwrap()
                    .to_string()
            });
            let message = unsafe { CStr::from_ptr(e.message.as_ptr()) }
                .to_str()
                .unwrap();
            assert!(!message.is_empty());
            out.push((e.kind, name, cause, e.joint, e.move_id));
        }
    }
}

impl Drop for Loop {
    fn drop(&mut self) {
        unsafe {
            armctl_controller_free(self.ctl);
            armctl_plant_free(self.plant);
            armctl_arm_free(self.arm);
        }
    }
}

#[test]
fn the_closed_loop_through_the_c_abi_is_the_rust_loop() {
    // catches: position and velocity swapped, the measurement's time dropped, torques written
    // short, the config's arrays misread (the torque-rate limit here changes every command), the
    // payload's centre of mass misplaced — every torque is compared bit for bit with the same loop
    // in Rust; and the move arrives, judged on the plant's true drive shafts
    let start = [0.0, -0.5, 0.2, 0.0, 0.0, 0.0];
    let target: Vec<f64> = start
        .iter()
        .enumerate()
        .map(|(j, s)| s + if j < 3 { 0.3 } else { 0.0 })
        .collect();
    let mut config = std::mem::MaybeUninit::<ArmctlControllerConfig>::uninit();
    assert_eq!(
        unsafe {
            armctl_controller_config_default(ArmctlPreset::Model as u32, config.as_mut_ptr())
        },
        ArmctlStatus::Ok
    );
    let mut config = unsafe { config.assume_init() };
    config.has_max_torque_rate = true;
    config.max_torque_rate[..6].copy_from_slice(&[5000.0, 5000.0, 4000.0, 3000.0, 3000.0, 3000.0]);
    let mut cl = Loop::new("puma560", Some(&config), 11, &start);
    let com = [0.01, 0.0, 0.04];
    assert_eq!(
        unsafe { armctl_plant_set_payload(cl.plant, 1.5, com.as_ptr()) },
        ArmctlStatus::Ok
    );

    let arm = ArmModel::puma560();
    let mut rust_config = ControllerConfig::model();
    rust_config.max_torque_rate = Some(config.max_torque_rate[..6].to_vec());
    let mut ctl = Controller::new(arm.clone(), rust_config).unwrap();
    let mut plant = Plant::new(arm, PlantConfig::default(), 11).unwrap();
    plant.reset(&start, &[0.0; 6]).unwrap();
    plant
        .set_payload(Payload::from_components(1.5, com, [0.0; 6]))
        .unwrap();

    let mut move_id = 99;
    let (mut q, mut qd, mut torque) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    let mut events = Vec::new();
    for tick in 0..3000 {
        let t = tick as f64 * 1e-3;
        let mut at = 0.0;
        unsafe {
            assert_eq!(
                armctl_plant_measure(cl.plant, &mut at, q.as_mut_ptr(), qd.as_mut_ptr(), 6),
                ArmctlStatus::Ok
            );
            assert_eq!(
                armctl_controller_update(
                    cl.ctl,
                    t,
                    at,
                    q.as_ptr(),
                    qd.as_ptr(),
                    6,
                    torque.as_mut_ptr(),
                    6
                ),
                ArmctlStatus::Ok,
                "{}",
                last_error()
            );
        }
        let rust = ctl.update(t, &plant.measure()).unwrap();
        assert_eq!(
            torque.map(f64::to_bits).as_slice(),
            rust.as_slice()
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
                .as_slice(),
            "tick {tick}"
        );
        if tick == 0 {
            assert_eq!(
                unsafe {
                    armctl_controller_move_to(cl.ctl, target.as_ptr(), null(), 6, &mut move_id)
                },
                ArmctlStatus::Ok
            );
            assert_eq!(ctl.move_to(&target, None).unwrap().id, move_id);
        }
        unsafe {
            assert_eq!(
                armctl_plant_step(cl.plant, torque.as_ptr(), 6),
                ArmctlStatus::Ok
            )
        };
        plant.step(rust.as_slice()).unwrap();
        events.extend(cl.events());
        if events
            .iter()
            .filter(|e| e.0 == ArmctlEventKind::Arrival)
            .count()
            == 6
        {
            break;
        }
    }
    assert_eq!(cl.state(), ArmctlControlState::Holding);
    let arrivals: Vec<_> = events
        .iter()
        .filter(|e| e.0 == ArmctlEventKind::Arrival)
        .collect();
    assert_eq!(arrivals.len(), 6, "{events:?}");
    assert!(arrivals
        .iter()
        .all(|e| e.1 == "arrival" && e.4 == i64::from(move_id) && (0..6).contains(&e.3)));
    let (mut link, mut speed, mut shaft) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    unsafe {
        armctl_plant_true_state(
            cl.plant,
            link.as_mut_ptr(),
            speed.as_mut_ptr(),
            shaft.as_mut_ptr(),
            6,
        )
    };
    for j in 0..6 {
        assert!(
            (shaft[j] - target[j]).abs() < 1e-3,
            "joint {j}: {} rad from its target",
            shaft[j] - target[j]
        );
        assert_eq!(link[j], plant.state().position[j]);
    }
    // the plan the controller follows, copied out, ends at the target it was given
    let mut tr = null_mut();
    assert_eq!(
        unsafe { armctl_controller_trajectory(cl.ctl, &mut tr) },
        ArmctlStatus::Ok
    );
    let (p, _, _) = sample(tr, 1e3, 6);
    for j in 0..6 {
        assert!((p[j] - target[j]).abs() < 1e-9);
    }
    unsafe { armctl_trajectory_free(tr) };
}

#[test]
fn controller_refusals_change_nothing() {
    // catches: a wrong-length or null argument read anyway, a refused tick that still advanced
    // the controller (the next tick at the same time would then be refused), torques written on
    // refusal, an out-of-range preset taken as the default
    let start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let mut cl = Loop::new("vicarm", None, 3, &start);
    let (q, qd) = (start, [0.0; 6]);
    let mut torque = [123.0; 6];
    unsafe {
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.0,
                0.0,
                q.as_ptr(),
                qd.as_ptr(),
                5,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::BadLength
        );
        assert!(
            last_error().contains("position has 5 entries, the arm has 6 joints"),
            "{}",
            last_error()
        );
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.0,
                0.0,
                q.as_ptr(),
                null(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::NullArgument
        );
        assert!(
            last_error().contains("velocity is null"),
            "{}",
            last_error()
        );
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.0,
                0.0,
                q.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                7
            ),
            ArmctlStatus::BadLength
        );
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                f64::NAN,
                0.0,
                q.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::ControlError
        );
        assert_eq!(
            armctl_controller_update(
                null_mut(),
                0.0,
                0.0,
                q.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::NullArgument
        );
        assert!(
            last_error().contains("controller is null"),
            "{}",
            last_error()
        );
    }
    assert_eq!(torque, [123.0; 6], "a refused tick writes no torque");
    assert_eq!(cl.state(), ArmctlControlState::Idle);
    assert!(cl.events().is_empty());
    unsafe {
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.0,
                0.0,
                q.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::Ok
        );
        // a target with a NaN: refused, naming the joint; nothing queued
        let mut target = start;
        target[2] = f64::NAN;
        let mut id = 77;
        assert_eq!(
            armctl_controller_move_to(cl.ctl, target.as_ptr(), null(), 6, &mut id),
            ArmctlStatus::ControlError
        );
        assert!(last_error().contains("joint 2"), "{}", last_error());
        assert_eq!(id, 77);
        // outside the range
        target[2] = 50.0;
        assert_eq!(
            armctl_controller_move_to(cl.ctl, target.as_ptr(), null(), 6, &mut id),
            ArmctlStatus::ControlError
        );
        assert!(
            last_error().contains("joint 2") && last_error().contains("range"),
            "{}",
            last_error()
        );
        assert_eq!(
            armctl_controller_move_to(cl.ctl, start.as_ptr(), null(), 3, &mut id),
            ArmctlStatus::BadLength
        );
    }
    assert!(cl.events().is_empty(), "a refused move is not accepted");
    assert_eq!(cl.state(), ArmctlControlState::Idle);
    // configurations
    let mut config = std::mem::MaybeUninit::<ArmctlControllerConfig>::uninit();
    assert_eq!(
        unsafe { armctl_controller_config_default(7, config.as_mut_ptr()) },
        ArmctlStatus::InvalidArgument
    );
    assert_eq!(
        unsafe {
            armctl_controller_config_default(ArmctlPreset::Paper as u32, config.as_mut_ptr())
        },
        ArmctlStatus::Ok
    );
    let mut config = unsafe { config.assume_init() };
    assert_eq!(config.preset, 1);
    assert_eq!(config.dt, 1e-3);
    config.has_max_velocity = true;
    config.max_velocity = [1.0; 12];
    config.max_velocity[4] = -1.0;
    let mut ctl = std::ptr::dangling_mut::<ArmctlController>();
    assert_eq!(
        unsafe { armctl_controller_new(cl.arm, &config, &mut ctl) },
        ArmctlStatus::ControlError
    );
    assert!(ctl.is_null());
    assert!(
        last_error().contains("joint 4") && last_error().contains("max_velocity"),
        "{}",
        last_error()
    );
    config.max_velocity[4] = 1.0;
    config.preset = 2;
    assert_eq!(
        unsafe { armctl_controller_new(cl.arm, &config, &mut ctl) },
        ArmctlStatus::InvalidArgument
    );
    config.preset = 1;
    config.dt = 0.0;
    assert_eq!(
        unsafe { armctl_controller_new(cl.arm, &config, &mut ctl) },
        ArmctlStatus::ControlError
    );
    assert!(last_error().contains("dt"), "{}", last_error());
}

#[test]
fn a_nan_reading_is_a_fault_with_torques_still_written() {
    // catches: a NaN reading refused (no torque: the arm would run on the last command) or passed
    // on, the fault's status not reported, its cause name missing from the event
    let start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let mut cl = Loop::new("vicarm", None, 3, &start);
    let qd = [0.0; 6];
    let mut torque = [0.0; 6];
    unsafe {
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.0,
                0.0,
                start.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::Ok
        );
        let mut q = start;
        q[3] = f64::NAN;
        torque = [f64::NAN; 6];
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.001,
                0.001,
                q.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::Fault
        );
        assert!(torque.iter().all(|t| t.is_finite()), "{torque:?}");
        assert!(
            last_error().contains("non_finite_measurement") && last_error().contains("joint 3"),
            "{}",
            last_error()
        );
    }
    assert_eq!(cl.state(), ArmctlControlState::Fault);
    let events = cl.events();
    let fault = events
        .iter()
        .find(|e| e.0 == ArmctlEventKind::Fault)
        .expect("a fault event");
    assert_eq!(
        (fault.1.as_str(), fault.2.as_deref(), fault.3),
        ("fault", Some("non_finite_measurement"), 3)
    );
    unsafe {
        // still in fault on the next tick, the text still the fault's though its event was read
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.002,
                0.002,
                start.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::Fault
        );
        assert!(
            last_error().contains("non_finite_measurement"),
            "{}",
            last_error()
        );
        assert_eq!(armctl_controller_clear_fault(cl.ctl), ArmctlStatus::Ok);
        assert_eq!(
            armctl_controller_update(
                cl.ctl,
                0.003,
                0.003,
                start.as_ptr(),
                qd.as_ptr(),
                6,
                torque.as_mut_ptr(),
                6
            ),
            ArmctlStatus::Ok
        );
    }
    assert_eq!(cl.state(), ArmctlControlState::Holding);
    assert!(cl.events().iter().any(|e| e.0 == ArmctlEventKind::Cleared));
}

#[test]
fn the_plant_refuses_what_it_cannot_take() {
    // catches: a NaN torque stepped (the state would go NaN), a refused step that moved the arm
    let arm = builtin("vicarm");
    let mut plant = null_mut();
    unsafe {
        assert_eq!(armctl_plant_new(arm, 1, true, &mut plant), ArmctlStatus::Ok);
        let mut tau = [0.0; 6];
        tau[1] = f64::NAN;
        let before = {
            let (mut q, mut qd, mut m) = ([0.0; 6], [0.0; 6], [0.0; 6]);
            armctl_plant_true_state(plant, q.as_mut_ptr(), qd.as_mut_ptr(), m.as_mut_ptr(), 6);
            (q, qd)
        };
        assert_eq!(
            armctl_plant_step(plant, tau.as_ptr(), 6),
            ArmctlStatus::SimError
        );
        assert!(last_error().contains("joint 1"), "{}", last_error());
        let (mut q, mut qd, mut m) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        armctl_plant_true_state(plant, q.as_mut_ptr(), qd.as_mut_ptr(), m.as_mut_ptr(), 6);
        assert_eq!((q, qd), before);
        let far = [0.0, 40.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(
            armctl_plant_reset(plant, far.as_ptr(), [0.0; 6].as_ptr(), 6),
            ArmctlStatus::SimError
        );
        assert!(last_error().contains("joint 1"), "{}", last_error());
        assert_eq!(
            armctl_plant_set_payload(plant, -1.0, [0.0; 3].as_ptr()),
            ArmctlStatus::SimError
        );
        assert_eq!(
            armctl_plant_set_payload(plant, 1.0, null()),
            ArmctlStatus::NullArgument
        );
        assert_eq!(
            armctl_plant_set_brakes(null_mut(), true),
            ArmctlStatus::NullArgument
        );
        armctl_plant_free(plant);
        armctl_arm_free(arm);
    }
}

#[test]
fn a_move_to_a_pose_plans_to_joints_whose_flange_is_there() {
    // catches: the pose read column-major or its translation from the wrong entries (the flange
    // would end elsewhere), a non-rotation silently orthonormalised, a frame name ignored
    let start = [0.0, -0.5, 0.2, 0.0, 0.3, 0.0];
    let cl = Loop::new("puma560", None, 2, &start);
    let mut torque = [0.0; 6];
    unsafe {
        armctl_controller_update(
            cl.ctl,
            0.0,
            0.0,
            start.as_ptr(),
            [0.0; 6].as_ptr(),
            6,
            torque.as_mut_ptr(),
            6,
        )
    };
    let goal = [0.2, -0.4, 0.3, 0.1, 0.4, -0.2];
    let mut pose = [0.0; 16];
    assert_eq!(
        unsafe { armctl_arm_flange_pose(cl.arm, goal.as_ptr(), 6, pose.as_mut_ptr()) },
        ArmctlStatus::Ok
    );
    let mut id = 9;
    assert_eq!(
        unsafe { armctl_controller_move_to_pose(cl.ctl, pose.as_ptr(), null(), &mut id) },
        ArmctlStatus::Ok,
        "{}",
        last_error()
    );
    assert_eq!(id, 0);
    // the planned end, read from the controller's plan once the move has started
    unsafe {
        armctl_controller_update(
            cl.ctl,
            0.001,
            0.001,
            start.as_ptr(),
            [0.0; 6].as_ptr(),
            6,
            torque.as_mut_ptr(),
            6,
        )
    };
    let mut tr = null_mut();
    unsafe { armctl_controller_trajectory(cl.ctl, &mut tr) };
    let (end, _, _) = sample(tr, 1e3, 6);
    unsafe { armctl_trajectory_free(tr) };
    let mut reached = [0.0; 16];
    assert_eq!(
        unsafe { armctl_arm_flange_pose(cl.arm, end.as_ptr(), 6, reached.as_mut_ptr()) },
        ArmctlStatus::Ok
    );
    for k in 0..16 {
        assert!(
            (reached[k] - pose[k]).abs() < 1e-6,
            "entry {k}: {} against {}",
            reached[k],
            pose[k]
        );
    }
    // not a rotation: refused, not fixed
    let mut bad = pose;
    bad[0] *= 1.01;
    assert_eq!(
        unsafe { armctl_controller_move_to_pose(cl.ctl, bad.as_ptr(), null(), &mut id) },
        ArmctlStatus::InvalidArgument
    );
    assert!(last_error().contains("not a rotation"), "{}", last_error());
    let mut bad = pose;
    bad[14] = 1.0;
    assert_eq!(
        unsafe { armctl_controller_move_to_pose(cl.ctl, bad.as_ptr(), null(), &mut id) },
        ArmctlStatus::InvalidArgument
    );
    let mut bad = pose;
    bad[3] = f64::NAN;
    assert_eq!(
        unsafe { armctl_controller_move_to_pose(cl.ctl, bad.as_ptr(), null(), &mut id) },
        ArmctlStatus::InvalidArgument
    );
    assert!(last_error().contains("pose[3]"), "{}", last_error());
    // out of reach, and an unknown frame
    let mut far = pose;
    far[3] = 5.0;
    assert_eq!(
        unsafe { armctl_controller_move_to_pose(cl.ctl, far.as_ptr(), null(), &mut id) },
        ArmctlStatus::ControlError
    );
    assert_eq!(
        unsafe {
            armctl_controller_move_to_pose(cl.ctl, pose.as_ptr(), c("tool9").as_ptr(), &mut id)
        },
        ArmctlStatus::ControlError
    );
    assert!(last_error().contains("tool9"), "{}", last_error());
    assert_eq!(
        unsafe { armctl_controller_move_to_pose(cl.ctl, null(), null(), &mut id) },
        ArmctlStatus::NullArgument
    );
}
