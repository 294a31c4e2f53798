//! Random call sequences into the C ABI, decoded from bytes: handles made, used, freed and
//! passed null; lengths wrong; numbers NaN, infinite, huge or negative; enum values that name no
//! member; times that stop or go back. What must hold after every call:
//!
//! * no panic reaches the caller (`ARMCTL_STATUS_PANIC` never comes back);
//! * a call that succeeds leaves the last-error text empty, one that fails leaves a text;
//! * a handle-making call that fails writes null through `out`;
//! * a refused tick writes no torque; an accepted one (`OK` or `FAULT`) writes finite torques
//!   within the controller's torque limits;
//! * a plan that succeeds samples finite.
//!
//! Buffers are allocated at exactly the length passed, so that under a sanitizer (`cargo fuzz`)
//! a write past it is caught. Shared by `tests/fuzz/main.rs` (seeded inputs, in `make test`) and
//! `fuzz/fuzz_targets/capi.rs` (coverage-guided). Returns a hash of what the calls returned, so
//! that a driver can check that the same input gives the same run.

use armctl_capi::*;
use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

/// How far the inputs got, for the driver's report and its floor: controllers made, ticks
/// accepted (`OK` or `FAULT`), moves accepted, plans made, events polled.
pub static REACHED: [AtomicU64; 5] = [const { AtomicU64::new(0) }; 5];

fn reached(k: usize) {
    REACHED[k].fetch_add(1, Relaxed);
}

struct Input<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Input<'_> {
    fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }
    fn byte(&mut self) -> u8 {
        let b = self.bytes.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    fn below(&mut self, n: usize) -> usize {
        self.byte() as usize % n
    }
    /// Mostly ordinary magnitudes, sometimes the edges.
    fn number(&mut self) -> f64 {
        match self.byte() {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 1e300,
            4 => -1e300,
            5 => 0.0,
            6 => f64::MIN_POSITIVE,
            7 => -0.0,
            b => (f64::from(b) - 131.0) / 32.0 * if self.byte() & 1 == 0 { 1.0 } else { 0.05 },
        }
    }
    /// Mostly a modest number (±3), sometimes anything `number` gives.
    fn modest(&mut self) -> f64 {
        match self.byte() {
            b @ 0..=239 => (f64::from(b) - 120.0) / 40.0,
            _ => self.number(),
        }
    }
    /// A length: mostly `n`, sometimes one off or zero or past the capacity.
    fn length(&mut self, n: usize) -> usize {
        match self.byte() % 16 {
            0 => 0,
            1 => n + 1,
            2 => n.saturating_sub(1),
            3 => 13,
            _ => n,
        }
    }
}

const NAMES: [&[u8]; 6] = [
    b"vicarm\0",
    b"puma560\0",
    b"stanford\0",
    b"puma560_modified\0",
    b"nope\0",
    b"\xff\xfe\0",
];

fn last_error() -> String {
    // SAFETY: never null, NUL-terminated.
    unsafe { CStr::from_ptr(armctl_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn check(status: ArmctlStatus, hash: &mut u64) {
    assert_ne!(
        status,
        ArmctlStatus::Panic,
        "a panic reached the caller: {}",
        last_error()
    );
    let text = last_error();
    if status == ArmctlStatus::Ok {
        assert!(text.is_empty(), "OK with an error text: {text}");
    } else {
        assert!(!text.is_empty(), "{status:?} without a text");
    }
    *hash = hash
        .wrapping_mul(0x100_0000_01b3)
        .wrapping_add(status as u64 + 1);
}

/// One input's run; a hash of its statuses and torques.
pub fn capi_case(bytes: &[u8]) -> u64 {
    let mut x = Input { bytes, at: 0 };
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let (mut arm, mut ctl, mut plant, mut tr): (
        *mut ArmctlArm,
        *mut ArmctlController,
        *mut ArmctlPlant,
        *mut ArmctlTrajectory,
    ) = (null_mut(), null_mut(), null_mut(), null_mut());
    let mut n = 6usize;
    let mut t = 0.0f64;
    let mut limits = vec![f64::INFINITY; 12];
    let mut steps = 0;
    // most inputs start from a working loop — a built-in arm, a controller with a preset's
    // defaults, a plant — so that their calls reach the moves and ticks, not only the refusals
    let first = x.byte();
    if first < 192 {
        // SAFETY: the out pointers are locals; the handles are this case's.
        unsafe {
            armctl_arm_builtin(
                NAMES[usize::from(first) % 4].as_ptr() as *const c_char,
                &mut arm,
            );
            armctl_arm_dof(arm, &mut n);
            let mut config = std::mem::MaybeUninit::<ArmctlControllerConfig>::uninit();
            armctl_controller_config_default(u32::from(first >> 7), config.as_mut_ptr());
            let mut config = config.assume_init();
            if first % 4 >= 2 {
                // the Stanford arm and the modified PUMA's model have no drive data to take limits from
                config.has_max_velocity = true;
                config.max_velocity = [1.0; 12];
                config.has_max_acceleration = true;
                config.max_acceleration = [2.0; 12];
                config.has_max_torque = true;
                config.max_torque = [100.0; 12];
            }
            check(armctl_controller_new(arm, &config, &mut ctl), &mut hash);
            if config.has_max_torque {
                limits = config.max_torque.to_vec();
            }
            check(
                armctl_plant_new(arm, u64::from(first), first & 4 == 0, &mut plant),
                &mut hash,
            );
            let (mut q, mut qd, mut tau) = ([0.0; 6], [0.0; 6], [0.0; 6]);
            check(
                armctl_plant_measure(plant, &mut t, q.as_mut_ptr(), qd.as_mut_ptr(), n),
                &mut hash,
            );
            check(
                armctl_controller_update(
                    ctl,
                    t,
                    t,
                    q.as_ptr(),
                    qd.as_ptr(),
                    n,
                    tau.as_mut_ptr(),
                    n,
                ),
                &mut hash,
            );
            reached(0);
        }
    }
    while !x.done() && steps < 64 {
        steps += 1;
        // SAFETY (every call below): the pointers are null, or handles this case made and has not
        // freed, or buffers of at least the length passed.
        unsafe {
            // ticks and moves most often
            let op = match x.byte() {
                b @ 0..=159 => usize::from(b % 16),
                160..=223 => 5,
                224..=247 => 6,
                _ => 7,
            };
            match op {
                0 => {
                    let mut out = std::ptr::dangling_mut::<ArmctlArm>();
                    let name = NAMES[x.below(NAMES.len())];
                    let s = armctl_arm_builtin(name.as_ptr() as *const c_char, &mut out);
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        armctl_arm_free(arm);
                        arm = out;
                        armctl_arm_dof(arm, &mut n);
                    } else {
                        assert!(out.is_null());
                    }
                }
                1 => {
                    let mut out = std::ptr::dangling_mut::<ArmctlArm>();
                    let junk: Vec<u8> = (0..x.below(24))
                        .map(|_| x.byte().max(1))
                        .chain([0])
                        .collect();
                    let s = armctl_arm_from_urdf_string(
                        junk.as_ptr() as *const c_char,
                        null(),
                        &mut out,
                    );
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        armctl_arm_free(out);
                    } else {
                        assert!(out.is_null());
                    }
                }
                2 => {
                    let mut config = std::mem::MaybeUninit::<ArmctlControllerConfig>::uninit();
                    let preset = if x.byte() < 240 {
                        u32::from(x.byte() & 1)
                    } else {
                        u32::from(x.byte())
                    };
                    let s = armctl_controller_config_default(preset, config.as_mut_ptr());
                    check(s, &mut hash);
                    let mut config = if s == ArmctlStatus::Ok {
                        config.assume_init()
                    } else {
                        continue;
                    };
                    if x.byte() < 64 {
                        config.dt = x.number().abs();
                    }
                    let flags = x.byte();
                    config.has_max_velocity = flags & 1 != 0;
                    config.has_max_acceleration = flags & 2 != 0;
                    config.has_max_torque = flags & 4 != 0;
                    config.has_max_torque_rate = flags & 8 != 0;
                    for j in 0..12 {
                        config.max_velocity[j] = x.number().abs();
                        config.max_acceleration[j] = x.number().abs() * 10.0;
                        config.max_torque[j] = x.number().abs() * 50.0;
                        config.max_torque_rate[j] = x.number().abs() * 5000.0;
                    }
                    if flags & 16 != 0 {
                        config.max_velocity[x.below(12)] = x.number();
                    }
                    let a = if flags & 32 != 0 {
                        null()
                    } else {
                        arm as *const ArmctlArm
                    };
                    let mut out = std::ptr::dangling_mut::<ArmctlController>();
                    let s = armctl_controller_new(a, &config, &mut out);
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        reached(0);
                        armctl_controller_free(ctl);
                        ctl = out;
                        armctl_controller_dof(ctl, &mut n);
                        limits = if config.has_max_torque {
                            config.max_torque.to_vec()
                        } else {
                            vec![f64::INFINITY; 12]
                        };
                        t = 0.0;
                    } else {
                        assert!(out.is_null());
                    }
                }
                3 => {
                    let mut out = std::ptr::dangling_mut::<ArmctlPlant>();
                    let a = if x.byte() < 16 {
                        null()
                    } else {
                        arm as *const ArmctlArm
                    };
                    let s = armctl_plant_new(a, u64::from(x.byte()), x.byte() & 1 == 0, &mut out);
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        armctl_plant_free(plant);
                        plant = out;
                    } else {
                        assert!(out.is_null());
                    }
                }
                4 => {
                    let len = x.length(n);
                    let q: Vec<f64> = (0..len).map(|_| x.number()).collect();
                    let qd: Vec<f64> = (0..len).map(|_| x.number()).collect();
                    check(
                        armctl_plant_reset(plant, q.as_ptr(), qd.as_ptr(), len),
                        &mut hash,
                    );
                }
                5 => {
                    // a run of ticks: from the plant's reading where there is one
                    for _ in 0..(1 + x.below(40)) {
                        let len = if x.byte() < 16 { x.length(n) } else { n };
                        let (mut q, mut qd) = (vec![0.0; len], vec![0.0; len]);
                        let mut at = t;
                        if !plant.is_null() {
                            let s = armctl_plant_measure(
                                plant,
                                &mut at,
                                q.as_mut_ptr(),
                                qd.as_mut_ptr(),
                                len,
                            );
                            check(s, &mut hash);
                        }
                        if x.byte() < 3 && len > 0 {
                            let j = x.below(len);
                            q[j] = x.number();
                        }
                        t += if x.byte() < 4 {
                            match x.byte() % 4 {
                                0 => f64::NAN,
                                1 => -0.5,
                                2 => 0.0,
                                _ => 0.5,
                            }
                        } else {
                            1e-3
                        };
                        let tlen = if x.byte() < 8 { x.length(n) } else { n };
                        let mut tau = vec![1234.5; tlen];
                        let s = armctl_controller_update(
                            ctl,
                            t,
                            at,
                            q.as_ptr(),
                            qd.as_ptr(),
                            len,
                            tau.as_mut_ptr(),
                            tlen,
                        );
                        check(s, &mut hash);
                        if !t.is_finite() {
                            t = 0.0;
                        }
                        if matches!(s, ArmctlStatus::Ok | ArmctlStatus::Fault) {
                            reached(1);
                            for (j, v) in tau.iter().enumerate() {
                                assert!(
                                    v.is_finite() && v.abs() <= limits[j] * (1.0 + 1e-12),
                                    "joint {j}: torque {v} (limit {})",
                                    limits[j]
                                );
                                hash = hash.wrapping_mul(31).wrapping_add(v.to_bits());
                            }
                            if !plant.is_null() && x.byte() < 200 {
                                check(armctl_plant_step(plant, tau.as_ptr(), tlen), &mut hash);
                            }
                        } else {
                            assert!(
                                tau.iter().all(|v| *v == 1234.5),
                                "a refused tick wrote torques"
                            );
                        }
                    }
                }
                6 => {
                    let len = x.length(n);
                    let mut target: Vec<f64> = (0..len).map(|_| 0.0).collect();
                    if !plant.is_null() && len == n {
                        let (mut at, mut qd) = (0.0, vec![0.0; n]);
                        armctl_plant_measure(
                            plant,
                            &mut at,
                            target.as_mut_ptr(),
                            qd.as_mut_ptr(),
                            n,
                        );
                    }
                    for v in target.iter_mut() {
                        // mostly a move of up to ±0.1 rad, sometimes anything
                        let b = x.byte();
                        *v += if b < 232 {
                            (f64::from(b) - 116.0) / 1160.0
                        } else {
                            x.number()
                        };
                    }
                    let v: Vec<f64> = (0..len).map(|_| x.number() * 0.1).collect();
                    let vp = if x.byte() < 200 { null() } else { v.as_ptr() };
                    let mut id = 7u32;
                    let s = armctl_controller_move_to(
                        ctl,
                        target.as_ptr(),
                        vp,
                        len,
                        if x.byte() < 32 { null_mut() } else { &mut id },
                    );
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        reached(2);
                    }
                }
                7 => {
                    let mut e = std::mem::MaybeUninit::<ArmctlEvent>::uninit();
                    let mut got = true;
                    for _ in 0..2000 {
                        let s = armctl_controller_poll_event(ctl, e.as_mut_ptr(), &mut got);
                        check(s, &mut hash);
                        if s != ArmctlStatus::Ok || !got {
                            break;
                        }
                        reached(4);
                        let e = e.assume_init_ref();
                        assert!(e.time.is_finite());
                        assert!(!CStr::from_ptr(e.name).to_bytes().is_empty());
                        assert!(CStr::from_ptr(e.message.as_ptr()).to_str().is_ok());
                        assert_eq!(e.kind == ArmctlEventKind::Fault, !e.cause.is_null());
                    }
                }
                8 => {
                    let dof = if x.byte() < 8 { 13 } else { 1 + x.below(12) };
                    let mut p = std::mem::MaybeUninit::<ArmctlPlanProblem>::uninit();
                    let s = armctl_plan_problem_init(p.as_mut_ptr(), dof);
                    check(s, &mut hash);
                    if s != ArmctlStatus::Ok {
                        continue;
                    }
                    let mut p = p.assume_init();
                    for j in 0..dof {
                        p.position[j] = x.modest();
                        p.target_position[j] = x.modest();
                        p.velocity[j] = if x.byte() < 128 { 0.0 } else { x.modest() };
                        p.target_velocity[j] = if x.byte() < 128 {
                            0.0
                        } else {
                            x.modest() * 0.1
                        };
                        p.max_velocity[j] = x.modest().abs() + 0.1;
                        p.max_acceleration[j] = x.modest().abs() + 0.1;
                        p.max_jerk[j] = x.modest().abs() * 10.0 + 0.5;
                    }
                    let flags = x.byte();
                    p.third_order = flags & 1 != 0;
                    p.has_min_velocity = flags & 2 != 0;
                    p.has_min_acceleration = flags & 4 != 0;
                    for j in 0..dof {
                        p.min_velocity[j] = -(x.modest().abs() + 0.1);
                        p.min_acceleration[j] = -(x.modest().abs() + 0.1);
                    }
                    if flags & 8 != 0 {
                        p.acceleration[x.below(dof)] = x.number();
                    }
                    p.synchronization = if flags & 16 != 0 {
                        u32::from(x.byte())
                    } else {
                        u32::from(flags >> 7)
                    };
                    let mut out = std::ptr::dangling_mut::<ArmctlTrajectory>();
                    let s = armctl_plan(&p, &mut out);
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        reached(3);
                        armctl_trajectory_free(tr);
                        tr = out;
                    } else {
                        assert!(out.is_null());
                    }
                }
                9 => {
                    let mut dof = 0;
                    let s = armctl_trajectory_dof(tr, &mut dof);
                    check(s, &mut hash);
                    let len = if x.byte() < 32 { x.length(dof) } else { dof };
                    let (mut q, mut qd, mut qdd) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
                    let mut d = 0.0;
                    armctl_trajectory_duration(tr, &mut d);
                    let at = if x.byte() < 16 {
                        x.number()
                    } else {
                        d * f64::from(x.byte()) / 200.0
                    };
                    let s = armctl_trajectory_at(
                        tr,
                        at,
                        q.as_mut_ptr(),
                        qd.as_mut_ptr(),
                        qdd.as_mut_ptr(),
                        len,
                    );
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        assert!(
                            q.iter().chain(&qd).chain(&qdd).all(|v| v.is_finite()),
                            "{q:?} {qd:?} {qdd:?}"
                        );
                    }
                }
                10 => {
                    let mut out = std::ptr::dangling_mut::<ArmctlTrajectory>();
                    let s = armctl_controller_trajectory(ctl, &mut out);
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        armctl_trajectory_free(tr);
                        tr = out;
                    } else {
                        assert!(out.is_null());
                    }
                }
                11 => check(armctl_controller_clear_fault(ctl), &mut hash),
                // a handle freed (and so passed null from then on), now and then
                12 => match if x.byte() < 64 { x.below(4) } else { 4 } {
                    0 => {
                        armctl_controller_free(ctl);
                        ctl = null_mut();
                    }
                    1 => {
                        armctl_plant_free(plant);
                        plant = null_mut();
                    }
                    2 => {
                        armctl_arm_free(arm);
                        arm = null_mut();
                    }
                    3 => {
                        armctl_trajectory_free(tr);
                        tr = null_mut();
                    }
                    _ => check(armctl_controller_clear_fault(ctl), &mut hash),
                },
                13 => {
                    let mut state = ArmctlControlState::Idle;
                    let (mut b, mut lost, mut dt) = (false, 0u64, 0.0);
                    check(
                        armctl_controller_state(
                            ctl,
                            if x.byte() < 16 {
                                null_mut()
                            } else {
                                &mut state
                            },
                        ),
                        &mut hash,
                    );
                    check(armctl_controller_wants_brakes(ctl, &mut b), &mut hash);
                    check(armctl_controller_events_lost(ctl, &mut lost), &mut hash);
                    check(armctl_controller_dt(ctl, &mut dt), &mut hash);
                    let len = x.length(n);
                    let (mut q, mut qd, mut qdd) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
                    let s = armctl_controller_reference(
                        ctl,
                        q.as_mut_ptr(),
                        qd.as_mut_ptr(),
                        qdd.as_mut_ptr(),
                        len,
                    );
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        assert!(q.iter().chain(&qd).chain(&qdd).all(|v| v.is_finite()));
                    }
                }
                14 => {
                    let com = [x.number(), x.number(), x.number()];
                    check(
                        armctl_plant_set_payload(plant, x.number().abs() * 4.0, com.as_ptr()),
                        &mut hash,
                    );
                    check(armctl_plant_set_brakes(plant, x.byte() & 1 == 0), &mut hash);
                }
                _ => {
                    let len = x.length(n);
                    let q: Vec<f64> = (0..len).map(|_| x.number()).collect();
                    let mut pose = [0.0; 16];
                    let s = armctl_arm_flange_pose(arm, q.as_ptr(), len, pose.as_mut_ptr());
                    check(s, &mut hash);
                    if s == ArmctlStatus::Ok {
                        assert!(pose.iter().all(|v| v.is_finite()));
                    }
                    // a move to that pose (an exact one, or with an entry made anything), to the
                    // flange or a named frame
                    if x.byte() < 128 {
                        if x.byte() < 96 {
                            pose[x.below(16)] = x.number();
                        }
                        let frame: &[u8] = match x.byte() % 4 {
                            0 => b"tool0\0",
                            1 => b"\xff\0",
                            _ => b"\0",
                        };
                        let f = if frame.len() == 1 {
                            null()
                        } else {
                            frame.as_ptr() as *const c_char
                        };
                        let mut id = 0u32;
                        let s = armctl_controller_move_to_pose(
                            ctl,
                            pose.as_ptr(),
                            f,
                            if x.byte() < 32 { null_mut() } else { &mut id },
                        );
                        check(s, &mut hash);
                        if s == ArmctlStatus::Ok {
                            reached(2);
                        }
                    }
                    let (mut lo, mut hi) = (vec![0.0; len], vec![0.0; len]);
                    check(
                        armctl_arm_joint_range(arm, lo.as_mut_ptr(), hi.as_mut_ptr(), len),
                        &mut hash,
                    );
                }
            }
        }
    }
    // SAFETY: handles this case made (or null).
    unsafe {
        armctl_trajectory_free(tr);
        armctl_plant_free(plant);
        armctl_controller_free(ctl);
        armctl_arm_free(arm);
    }
    hash
}
