//! What the C ABI adds to one controller update, measured so that a noisy machine cannot hide
//! it: two controllers holding the paper's arm at the same reading, one called as
//! `Controller::update` from Rust and one through `armctl_controller_update` (the exported
//! function, its pointer and length checks, the panic guard, the error slot cleared, the torque
//! copy), timed in alternating batches of BATCH calls for ROUNDS rounds, so that both see the same
//! machine at the same moments. Prints each side's median ns per call and the median of the
//! rounds' differences (C ABI − Rust) with its interquartile range.
//!
//! `cargo run --release -p armctl-capi --example abi_overhead [ROUNDS] [BATCH]`
//!
//! `… --example abi_overhead count rust|c N` makes N updates of one side only, for
//! `valgrind --tool=callgrind`: the two counts' difference over N is the overhead in
//! instructions per call, which no timer noise touches.

use armctl::arm::ArmModel;
use armctl::control::{ControlState, Controller, ControllerConfig};
use armctl::signals::Measurement;
use armctl_capi::*;
use std::ffi::CString;
use std::hint::black_box;
use std::ptr::null_mut;
use std::time::Instant;

const HOME: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
const ZERO: [f64; 6] = [0.0; 6];

struct Sides {
    rust: Controller,
    arm: *mut ArmctlArm,
    ctl: *mut ArmctlController,
    t_rust: f64,
    t_c: f64,
    tau: [f64; 6],
    tau_rust: [f64; 6],
}

impl Sides {
    fn new() -> Self {
        let rust = Controller::new(ArmModel::vicarm(), ControllerConfig::model()).unwrap();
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
            assert_eq!(
                armctl_controller_new(arm, cfg.as_ptr(), &mut ctl),
                ArmctlStatus::Ok
            );
        }
        Self {
            rust,
            arm,
            ctl,
            t_rust: 0.0,
            t_c: 0.0,
            tau: [0.0; 6],
            tau_rust: [0.0; 6],
        }
    }

    fn rust(&mut self, n: u32) {
        for _ in 0..n {
            self.t_rust += 1e-3;
            let t = self.t_rust;
            let tau = self
                .rust
                .update(
                    t,
                    &Measurement::new(t, black_box(&HOME), black_box(&ZERO)).unwrap(),
                )
                .unwrap();
            self.tau_rust.copy_from_slice(black_box(tau.as_slice()));
        }
    }

    fn c(&mut self, n: u32) {
        for _ in 0..n {
            self.t_c += 1e-3;
            let t = self.t_c;
            let s = unsafe {
                armctl_controller_update(
                    self.ctl,
                    t,
                    t,
                    black_box(&HOME).as_ptr(),
                    black_box(&ZERO).as_ptr(),
                    6,
                    self.tau.as_mut_ptr(),
                    6,
                )
            };
            black_box((s, &self.tau));
        }
    }

    /// Both controllers still holding, and their torques the same bits (the same computation).
    fn check(&mut self) {
        assert!(
            matches!(
                self.rust.state(),
                ControlState::Holding | ControlState::Idle
            ),
            "{:?}",
            self.rust.state()
        );
        let mut state = ArmctlControlState::Fault;
        unsafe { armctl_controller_state(self.ctl, &mut state) };
        assert!(
            matches!(
                state,
                ArmctlControlState::Holding | ArmctlControlState::Idle
            ),
            "{state:?}"
        );
        if self.t_rust == self.t_c {
            assert_eq!(
                self.tau_rust.map(f64::to_bits),
                self.tau.map(f64::to_bits),
                "the two sides computed different torques"
            );
        }
    }
}

impl Drop for Sides {
    fn drop(&mut self) {
        unsafe {
            armctl_controller_free(self.ctl);
            armctl_arm_free(self.arm);
        }
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn quartiles(v: &mut [f64]) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 4], v[3 * v.len() / 4])
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut sides = Sides::new();
    if args.first().map(String::as_str) == Some("count") {
        let n: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
        match args.get(1).map(String::as_str) {
            Some("rust") => sides.rust(n),
            Some("c") => sides.c(n),
            other => panic!("count rust|c N, not {other:?}"),
        }
        sides.check();
        println!("{n} updates");
        return;
    }
    let rounds: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(2000);
    let batch: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    // warm both up
    sides.rust(10 * batch);
    sides.c(10 * batch);
    let (mut rust, mut c, mut diff) = (
        Vec::with_capacity(rounds),
        Vec::with_capacity(rounds),
        Vec::with_capacity(rounds),
    );
    for k in 0..rounds {
        let time = |side: &mut Sides, which: bool| {
            let began = Instant::now();
            if which {
                side.c(batch)
            } else {
                side.rust(batch)
            }
            1e9 * began.elapsed().as_secs_f64() / f64::from(batch)
        };
        // alternate which goes first, so that neither always follows the other
        let (r, cc) = if k % 2 == 0 {
            let r = time(&mut sides, false);
            (r, time(&mut sides, true))
        } else {
            let cc = time(&mut sides, true);
            (time(&mut sides, false), cc)
        };
        rust.push(r);
        c.push(cc);
        diff.push(cc - r);
    }
    sides.check();
    let (q1, q3) = quartiles(&mut diff.clone());
    println!("{rounds} rounds of {batch} updates each side, alternating; ns per update (holding the VIC-ARM, model scheme)");
    println!("| side | median ns |");
    println!("|---|---:|");
    println!("| Controller::update (Rust) | {:.1} |", median(&mut rust));
    println!(
        "| armctl_controller_update (C ABI) | {:.1} |",
        median(&mut c)
    );
    println!(
        "| C ABI − Rust, median of the rounds' differences | {:.1} (IQR {:.1} … {:.1}) |",
        median(&mut diff),
        q1,
        q3
    );
}
