//! The real-time calls allocate nothing: `armctl_controller_update`, `armctl_plant_measure`,
//! `armctl_plant_step` and `armctl_controller_poll_event`, through a whole move with its events, a
//! refused tick and a fault included. A counting allocator for this test binary alone, counting on
//! the test's own thread only while armed.

use armctl_capi::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::CString;
use std::ptr::{null, null_mut};

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn armed<T>(f: impl FnOnce() -> T) -> (T, u64) {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    let out = f();
    ARMED.with(|a| a.set(false));
    (out, COUNT.with(Cell::get))
}

#[test]
fn the_tick_allocates_nothing() {
    // catches: an event drain that grows a vector, an error text formatted into a String, a
    // measurement built on the heap, a config or trajectory cloned in the tick
    let (mut arm, mut ctl, mut plant) = (null_mut(), null_mut(), null_mut());
    let start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
    let target = [0.17, 0.47, -0.23, 0.1, 0.0, 0.0];
    unsafe {
        assert_eq!(
            armctl_arm_builtin(CString::new("vicarm").unwrap().as_ptr(), &mut arm),
            ArmctlStatus::Ok
        );
        assert_eq!(
            armctl_controller_new(arm, null(), &mut ctl),
            ArmctlStatus::Ok
        );
        assert_eq!(
            armctl_plant_new(arm, 5, false, &mut plant),
            ArmctlStatus::Ok
        );
        assert_eq!(
            armctl_plant_reset(plant, start.as_ptr(), [0.0; 6].as_ptr(), 6),
            ArmctlStatus::Ok
        );
    }
    // the counter is live: an allocation on the armed thread is counted
    assert_eq!(armed(|| drop(std::hint::black_box(vec![1u8; 8]))).1, 1);
    let (mut q, mut qd, mut tau) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    let mut event = std::mem::MaybeUninit::<ArmctlEvent>::uninit();
    let mut got = false;
    let mut events = 0;
    let mut total = 0;
    for tick in 0..1500 {
        let t = tick as f64 * 1e-3;
        if tick == 1 {
            let mut id = 0;
            assert_eq!(
                unsafe { armctl_controller_move_to(ctl, target.as_ptr(), null(), 6, &mut id) },
                ArmctlStatus::Ok
            );
        }
        let (status, n) = armed(|| unsafe {
            let mut at = 0.0;
            assert_eq!(
                armctl_plant_measure(plant, &mut at, q.as_mut_ptr(), qd.as_mut_ptr(), 6),
                ArmctlStatus::Ok
            );
            if tick == 700 {
                // a refused tick (time not advancing) and a faulting one (a NaN reading)
                assert_eq!(
                    armctl_controller_update(
                        ctl,
                        t - 1.0,
                        at,
                        q.as_ptr(),
                        qd.as_ptr(),
                        6,
                        tau.as_mut_ptr(),
                        6
                    ),
                    ArmctlStatus::ControlError
                );
                q[0] = f64::NAN;
            }
            let s = armctl_controller_update(
                ctl,
                t,
                at,
                q.as_ptr(),
                qd.as_ptr(),
                6,
                tau.as_mut_ptr(),
                6,
            );
            assert_eq!(armctl_plant_step(plant, tau.as_ptr(), 6), ArmctlStatus::Ok);
            loop {
                assert_eq!(
                    armctl_controller_poll_event(ctl, event.as_mut_ptr(), &mut got),
                    ArmctlStatus::Ok
                );
                if !got {
                    break;
                }
                events += 1;
            }
            s
        });
        total += n;
        assert_eq!(n, 0, "tick {tick}: {n} allocations");
        assert_eq!(
            status,
            if tick < 700 {
                ArmctlStatus::Ok
            } else {
                ArmctlStatus::Fault
            },
            "tick {tick}"
        );
    }
    assert_eq!(total, 0);
    assert!(events >= 8, "the move's events were polled ({events})");
    unsafe {
        armctl_plant_free(plant);
        armctl_controller_free(ctl);
        armctl_arm_free(arm);
    }
}
