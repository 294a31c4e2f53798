//! The counting global allocator of the no-allocation tests (`plan_no_alloc`, `sim_no_alloc`,
//! `dynamics_no_alloc`): it wraps the system allocator and counts, per thread, every
//! allocation and reallocation, so that a test measures only its own thread (the harness may
//! allocate on others meanwhile). A test binary installs it with
//! `#[global_allocator] static GLOBAL: Counting = Counting;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting.
pub struct Counting;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // A const-initialised `Cell` has no destructor: it is there for the thread's whole life,
    // so this never fails (and never allocates).
    let _ = COUNT.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations and reallocations this thread has made so far.
pub fn allocations() -> usize {
    COUNT.with(|c| c.get())
}
