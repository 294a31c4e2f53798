//! `Plant::step` and `Plant::measure` never touch the heap: a counting global allocator sees
//! no allocation while a plant with every effect on runs.

use armctl::arm::{ArmModel, Payload};
use armctl::sim::{Plant, PlantConfig, WaterTank};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only the test's own thread is watched: the test harness may allocate on others.
    static WATCHED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if WATCHED.with(|w| w.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_and_measure_do_not_allocate() {
    let mut model = ArmModel::puma560();
    for i in 0..6 {
        let mut d = model.joints()[i].drive;
        d.backlash = 0.003;
        model.set_drive(i, d).unwrap();
    }
    model.set_payload(Payload::from_components(5.0, [0.0, 0.0, 0.05], [0.01, 0.01, 0.01, 0.0, 0.0, 0.0])).unwrap();
    let mut cfg = PlantConfig::default();
    cfg.sensors.delay_ticks = 2;
    cfg.medium = Some(WaterTank { min: [-2.0, -2.0, 0.0], max: [2.0, 2.0, 1.5], linear_drag: 5.0, quadratic_drag: 1.0 });
    let mut plant = Plant::new(model, cfg, 3).unwrap();
    // The counter sees an allocation when there is one.
    WATCHED.with(|w| w.set(true));
    let probe = ALLOCATIONS.load(Ordering::SeqCst);
    drop(std::hint::black_box(vec![1u8; 16]));
    WATCHED.with(|w| w.set(false));
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst) - probe, 1);
    let mut sink = 0.0;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    WATCHED.with(|w| w.set(true));
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let cmd = [30.0 * t.sin(), 60.0, -20.0 * t.cos(), 2.0, -2.0, 1.0];
        plant.step(&cmd).unwrap();
        let m = plant.measure();
        sink += m.position[1] + m.velocity[2] + plant.state().q[0];
        if k == 1500 {
            plant.set_brakes(true);
        }
        if k == 1600 {
            plant.set_brakes(false);
            plant.drop_payload();
        }
    }
    // The error paths do not allocate either.
    assert!(plant.step(&[f64::NAN; 6]).is_err());
    assert!(plant.step(&[0.0; 5]).is_err());
    WATCHED.with(|w| w.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "step/measure allocated {} times", after - before);
}
