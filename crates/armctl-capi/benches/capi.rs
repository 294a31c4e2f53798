//! What the C ABI adds to the controller's tick: `armctl_controller_update` (the exported function
//! a C or C++ program calls: its pointer and length checks, the panic guard, the measurement's
//! copy) against `Controller::update` called from Rust, side by side in one run, both following
//! the same slow plan exactly on the paper's arm (model scheme, six joints), to and fro — the C
//! side reading the state and the reference through the ABI too, as a C loop would (three calls
//! a tick). Then the update call alone, both holding the arm at the same reading, so that the
//! difference is the one call's checks, guard and copies.

use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig};
use armctl::signals::Measurement;
use armctl_capi::*;
use criterion::{criterion_group, criterion_main, Criterion};
use std::ffi::CString;
use std::hint::black_box;
use std::ptr::{null, null_mut};

const HOME: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn far() -> [f64; 6] {
    let mut f = HOME;
    for x in f.iter_mut().take(3) {
        *x += 0.5;
    }
    f
}

fn config() -> ControllerConfig {
    let mut c = ControllerConfig::model();
    c.max_velocity = Some(vec![0.02; 6]);
    c
}

fn rust(cr: &mut Criterion) {
    let mut c = Controller::new(ArmModel::vicarm(), config()).unwrap();
    c.update(0.0, &Measurement::new(0.0, &HOME, &[0.0; 6]).unwrap())
        .unwrap();
    let mut t = 0.0;
    cr.bench_function("update, Rust", |b| {
        b.iter(|| {
            if matches!(c.state(), ControlState::Holding | ControlState::Idle) {
                let back = if c.reference()[0].position > HOME[0] + 0.25 {
                    HOME
                } else {
                    far()
                };
                c.move_to(&back, None).unwrap();
            }
            t += 1e-3;
            let p: [f64; 6] = core::array::from_fn(|j| c.reference()[j].position);
            let v: [f64; 6] = core::array::from_fn(|j| c.reference()[j].velocity);
            black_box(c.update(t, &Measurement::new(t, &p, &v).unwrap()).unwrap())
        })
    });
    assert_ne!(c.state(), ControlState::Fault);
}

fn c_abi(cr: &mut Criterion) {
    let (mut arm, mut ctl) = (null_mut(), null_mut());
    let mut cfg = std::mem::MaybeUninit::<ArmctlControllerConfig>::uninit();
    unsafe {
        assert_eq!(
            armctl_arm_builtin(CString::new("vicarm").unwrap().as_ptr(), &mut arm),
            ArmctlStatus::Ok
        );
        assert_eq!(
            armctl_controller_config_default(ArmctlPreset::Model as u32, cfg.as_mut_ptr()),
            ArmctlStatus::Ok
        );
    }
    let mut cfg = unsafe { cfg.assume_init() };
    cfg.has_max_velocity = true;
    cfg.max_velocity = [0.02; ARMCTL_MAX_DOF];
    let (mut q, mut qd, mut qdd, mut tau) = ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6]);
    unsafe {
        assert_eq!(armctl_controller_new(arm, &cfg, &mut ctl), ArmctlStatus::Ok);
        assert_eq!(
            armctl_controller_update(
                ctl,
                0.0,
                0.0,
                HOME.as_ptr(),
                qd.as_ptr(),
                6,
                tau.as_mut_ptr(),
                6
            ),
            ArmctlStatus::Ok
        );
    }
    let mut t = 0.0;
    let mut state = ArmctlControlState::Idle;
    cr.bench_function("update, C ABI", |b| {
        b.iter(|| unsafe {
            armctl_controller_state(ctl, &mut state);
            armctl_controller_reference(ctl, q.as_mut_ptr(), qd.as_mut_ptr(), qdd.as_mut_ptr(), 6);
            if matches!(
                state,
                ArmctlControlState::Holding | ArmctlControlState::Idle
            ) {
                let back = if q[0] > HOME[0] + 0.25 { HOME } else { far() };
                armctl_controller_move_to(ctl, back.as_ptr(), null(), 6, null_mut());
            }
            t += 1e-3;
            black_box(armctl_controller_update(
                ctl,
                t,
                t,
                q.as_ptr(),
                qd.as_ptr(),
                6,
                tau.as_mut_ptr(),
                6,
            ));
            black_box(&tau);
        })
    });
    unsafe {
        armctl_controller_state(ctl, &mut state);
        assert_ne!(state, ArmctlControlState::Fault);
        armctl_controller_free(ctl);
        armctl_arm_free(arm);
    }
}

/// The update alone: both controllers hold the arm at rest at `HOME`, fed the same reading.
fn hold(cr: &mut Criterion) {
    let zero = [0.0; 6];
    let mut c = Controller::new(ArmModel::vicarm(), config()).unwrap();
    let mut t = 0.0;
    cr.bench_function("update alone (holding), Rust", |b| {
        b.iter(|| {
            t += 1e-3;
            black_box(
                c.update(
                    t,
                    &Measurement::new(t, black_box(&HOME), black_box(&zero)).unwrap(),
                )
                .unwrap(),
            )
        })
    });
    assert!(
        matches!(c.state(), ControlState::Holding | ControlState::Idle),
        "{:?}",
        c.state()
    );
    let (mut arm, mut ctl) = (null_mut(), null_mut());
    let mut cfg = std::mem::MaybeUninit::<ArmctlControllerConfig>::uninit();
    unsafe {
        assert_eq!(
            armctl_arm_builtin(CString::new("vicarm").unwrap().as_ptr(), &mut arm),
            ArmctlStatus::Ok
        );
        assert_eq!(
            armctl_controller_config_default(ArmctlPreset::Model as u32, cfg.as_mut_ptr()),
            ArmctlStatus::Ok
        );
    }
    let mut cfg = unsafe { cfg.assume_init() };
    cfg.has_max_velocity = true;
    cfg.max_velocity = [0.02; ARMCTL_MAX_DOF];
    let mut tau = [0.0; 6];
    unsafe { assert_eq!(armctl_controller_new(arm, &cfg, &mut ctl), ArmctlStatus::Ok) };
    let mut t = 0.0;
    cr.bench_function("update alone (holding), C ABI", |b| {
        b.iter(|| unsafe {
            t += 1e-3;
            black_box(armctl_controller_update(
                ctl,
                t,
                t,
                black_box(&HOME).as_ptr(),
                black_box(&zero).as_ptr(),
                6,
                tau.as_mut_ptr(),
                6,
            ));
            black_box(&tau);
        })
    });
    let mut state = ArmctlControlState::Fault;
    unsafe {
        armctl_controller_state(ctl, &mut state);
        assert!(
            matches!(
                state,
                ArmctlControlState::Holding | ArmctlControlState::Idle
            ),
            "{state:?}"
        );
        armctl_controller_free(ctl);
        armctl_arm_free(arm);
    }
}

fn both(cr: &mut Criterion) {
    rust(cr);
    c_abi(cr);
    hold(cr);
}

criterion_group!(benches, both);
criterion_main!(benches);
