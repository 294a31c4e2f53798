//! armctl's C ABI: the arm, the planner, the controller and the simulated plant behind opaque
//! handles, for C and C++ programs (a robot's control computer, a ros2_control plugin, a vendor
//! SDK's loop). The header is `include/armctl.h` (generated from this crate by cbindgen and
//! committed; a test regenerates it and compares), a C++ wrapper `include/armctl.hpp`; walk-through
//! in `docs/c_api.md`.
//!
//! The rules every function keeps:
//!
//! * It returns an `ArmctlStatus`; `ArmctlStatus::Ok` is 0. On any other status the text of
//!   the failure — naming the argument, the joint and the setting as the Rust errors do — is
//!   `armctl_last_error`'s, for this thread, until the next call on it.
//! * A refused call changes nothing: no handle is written but the `out` one, set to null.
//! * A null pointer where a value is needed is refused (`ArmctlStatus::NullArgument`), never
//!   dereferenced; every array is passed with its length, which must be the joint count
//!   (`ArmctlStatus::BadLength`). An enum value passed in (`uint32_t`) that names no member
//!   is refused (`ArmctlStatus::InvalidArgument`).
//! * No panic crosses the boundary: one inside is caught and reported as
//!   `ArmctlStatus::Panic` (a bug in armctl; please report it).
//! * Handles are not shared between threads without the caller's own lock; different handles
//!   may be used on different threads at once.
//! * `armctl_controller_update` and `armctl_plant_step` allocate nothing, take no lock and do
//!   bounded work, failures included (the last error's text is written into a fixed per-thread
//!   buffer).
//!
//! SI units throughout: rad, rad/s, rad/s², rad/s³ (m… for a prismatic joint), N·m, kg, s.

#![deny(missing_docs)]
// Every exported function checks its pointers before it dereferences them; the safety contract is
// the C caller's (pointers valid for the lengths given), stated once above.
#![allow(clippy::missing_safety_doc)]

use std::cell::RefCell;
use std::ffi::{c_char, CStr};
use std::fmt::{self, Display, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod arm;
mod controller;
mod plan;
mod plant;

pub use arm::*;
pub use controller::*;
pub use plan::*;
pub use plant::*;

/// Most joints an arm, a plan or a controller may have; every fixed array in the C structs has
/// this many entries, of which the first `dof` are read.
pub const ARMCTL_MAX_DOF: usize = 12;
const _: () = assert!(ARMCTL_MAX_DOF == armctl::MAX_DOF);

/// Capacity of the per-thread last-error text, bytes, its terminating NUL included; longer texts
/// are cut at a character boundary.
pub const ARMCTL_ERROR_CAPACITY: usize = 1024;

/// What a call did.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmctlStatus {
    /// It succeeded.
    Ok = 0,
    /// A pointer that must not be null was null (the text names the argument).
    NullArgument = 1,
    /// An array's length is not the joint count (the text names the argument and both counts).
    BadLength = 2,
    /// An argument is out of its range: an unknown name, a non-finite time, an enum value that
    /// names no member, text that is not UTF-8.
    InvalidArgument = 3,
    /// The arm model was refused (a URDF that does not parse, a chain that cannot be built).
    ModelError = 4,
    /// A file could not be read.
    FileError = 5,
    /// The planner refused the problem (the text names the joint and the limit).
    PlanError = 6,
    /// The controller refused the call or its configuration (the text names the joint and the
    /// setting).
    ControlError = 7,
    /// The plant refused the call.
    SimError = 8,
    /// Not a refusal: `armctl_controller_update` wrote its torques, which must be sent, but the
    /// controller is in fault (the text is the fault's); see its fault event.
    Fault = 9,
    /// An internal error (a panic was caught): a bug in armctl.
    Panic = 10,
}

thread_local! {
    static LAST_ERROR: RefCell<[u8; ARMCTL_ERROR_CAPACITY]> = const { RefCell::new([0; ARMCTL_ERROR_CAPACITY]) };
}

/// Writes into a fixed buffer, always leaving room for the NUL; what does not fit is dropped at a
/// character boundary. Allocates nothing.
pub(crate) struct FixedText<'a> {
    buf: &'a mut [u8],
    len: usize,
    full: bool,
}

impl<'a> FixedText<'a> {
    pub(crate) fn new(buf: &'a mut [u8]) -> Self {
        if let Some(b) = buf.first_mut() {
            *b = 0;
        }
        Self {
            buf,
            len: 0,
            full: false,
        }
    }
}

impl Write for FixedText<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        if self.full || self.buf.is_empty() {
            return Ok(());
        }
        let room = self.buf.len() - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.buf[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        self.buf[self.len] = 0;
        if take < s.len() {
            self.full = true;
        }
        Ok(())
    }
}

/// A failed call: its status; its text is already in the thread's last-error buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Failure(pub(crate) ArmctlStatus);

/// Record `message` as this thread's last error and return the failure with `status`.
pub(crate) fn fail(status: ArmctlStatus, message: impl Display) -> Failure {
    set_error(message);
    Failure(status)
}

fn set_error(message: impl Display) {
    LAST_ERROR.with(|b| {
        let mut b = b.borrow_mut();
        let mut w = FixedText::new(&mut b[..]);
        let _ = write!(w, "{message}");
    });
}

fn clear_error() {
    LAST_ERROR.with(|b| b.borrow_mut()[0] = 0);
}

/// Run one exported call: the last error cleared, its failure's status returned, a panic caught.
pub(crate) fn guard(f: impl FnOnce() -> Result<(), Failure>) -> ArmctlStatus {
    clear_error();
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => ArmctlStatus::Ok,
        Ok(Err(Failure(status))) => status,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .copied()
                .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
                .unwrap_or("a panic without a message");
            set_error(format_args!(
                "internal error in armctl (please report it): {what}"
            ));
            ArmctlStatus::Panic
        }
    }
}

/// `p` as a reference, or a refusal naming `name`.
pub(crate) unsafe fn reference<'a, T>(p: *const T, name: &str) -> Result<&'a T, Failure> {
    // SAFETY: non-null pointers are the caller's to keep valid (the module's contract).
    unsafe { p.as_ref() }
        .ok_or_else(|| fail(ArmctlStatus::NullArgument, format_args!("{name} is null")))
}

/// `p` as a mutable reference, or a refusal naming `name`.
pub(crate) unsafe fn reference_mut<'a, T>(p: *mut T, name: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: as in `reference`.
    unsafe { p.as_mut() }
        .ok_or_else(|| fail(ArmctlStatus::NullArgument, format_args!("{name} is null")))
}

/// `len` values at `p`, which must be `dof` of them (one per joint).
pub(crate) unsafe fn joints<'a>(
    p: *const f64,
    len: usize,
    dof: usize,
    name: &str,
) -> Result<&'a [f64], Failure> {
    if p.is_null() {
        return Err(fail(
            ArmctlStatus::NullArgument,
            format_args!("{name} is null"),
        ));
    }
    if len != dof {
        return Err(fail(
            ArmctlStatus::BadLength,
            format_args!("{name} has {len} entries, the arm has {dof} joints"),
        ));
    }
    // SAFETY: non-null, and the caller vouches for `len` values (the module's contract).
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// Room for `len` values at `p`, which must be `dof` of them.
pub(crate) unsafe fn joints_mut<'a>(
    p: *mut f64,
    len: usize,
    dof: usize,
    name: &str,
) -> Result<&'a mut [f64], Failure> {
    if p.is_null() {
        return Err(fail(
            ArmctlStatus::NullArgument,
            format_args!("{name} is null"),
        ));
    }
    if len != dof {
        return Err(fail(
            ArmctlStatus::BadLength,
            format_args!("{name} has {len} entries, the arm has {dof} joints"),
        ));
    }
    // SAFETY: as in `joints`.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

/// NUL-terminated UTF-8 text at `p`.
pub(crate) unsafe fn text<'a>(p: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(fail(
            ArmctlStatus::NullArgument,
            format_args!("{name} is null"),
        ));
    }
    // SAFETY: non-null and NUL-terminated (the module's contract).
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|e| {
        fail(
            ArmctlStatus::InvalidArgument,
            format_args!("{name} is not UTF-8: {e}"),
        )
    })
}

/// Write `value` through `out`, refusing a null `out`.
pub(crate) unsafe fn write_out<T>(out: *mut T, name: &str, value: T) -> Result<(), Failure> {
    // SAFETY: as in `reference_mut`.
    *unsafe { reference_mut(out, name) }? = value;
    Ok(())
}

/// Box `value` into `*out` (an owned handle for the caller to free).
pub(crate) unsafe fn new_handle<T>(
    out: *mut *mut T,
    value: impl FnOnce() -> Result<T, Failure>,
) -> Result<(), Failure> {
    // SAFETY: as in `reference_mut`.
    let out = unsafe { reference_mut(out, "out") }?;
    *out = std::ptr::null_mut();
    *out = Box::into_raw(Box::new(value()?));
    Ok(())
}

/// Free a handle made by `new_handle`; null is ignored.
pub(crate) unsafe fn free_handle<T>(p: *mut T) {
    if !p.is_null() {
        // SAFETY: `p` came from `Box::into_raw` in `new_handle` and is freed once (the caller's
        // contract, as for `free`).
        drop(unsafe { Box::from_raw(p) });
    }
}

/// The text of the last failed call on this thread (empty after a call that succeeded), UTF-8,
/// NUL-terminated; valid until the next armctl call on this thread. Never null.
#[no_mangle]
pub extern "C" fn armctl_last_error() -> *const c_char {
    LAST_ERROR.with(|b| b.as_ptr() as *const c_char)
}

/// The name of a status (`"ok"`, `"null_argument"`, …), a static NUL-terminated string; `"unknown"`
/// for a value that names no status.
#[no_mangle]
pub extern "C" fn armctl_status_name(status: u32) -> *const c_char {
    let name: &'static CStr = match status {
        0 => c"ok",
        1 => c"null_argument",
        2 => c"bad_length",
        3 => c"invalid_argument",
        4 => c"model_error",
        5 => c"file_error",
        6 => c"plan_error",
        7 => c"control_error",
        8 => c"sim_error",
        9 => c"fault",
        10 => c"panic",
        _ => c"unknown",
    };
    name.as_ptr()
}

/// The library's version, `"MAJOR.MINOR.PATCH"`, a static NUL-terminated string.
#[no_mangle]
pub extern "C" fn armctl_version() -> *const c_char {
    const VERSION: &CStr =
        match CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
            Ok(v) => v,
            Err(_) => panic!("the version has a NUL"),
        };
    VERSION.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn last() -> String {
        // SAFETY: armctl_last_error is never null and NUL-terminated.
        unsafe { CStr::from_ptr(armctl_last_error()) }
            .to_str()
            .unwrap()
            .to_string()
    }

    #[test]
    fn a_panic_is_caught_and_reported() {
        // catches: a guard without catch_unwind (the test process aborts), or one that reports Ok
        let status = guard(|| panic!("boom {}", 7));
        assert_eq!(status, ArmctlStatus::Panic);
        assert!(last().contains("boom 7"), "{}", last());
        // the next call clears it
        assert_eq!(guard(|| Ok(())), ArmctlStatus::Ok);
        assert_eq!(last(), "");
    }

    #[test]
    fn long_texts_are_cut_at_a_character_boundary() {
        // catches: a writer that overflows the buffer, drops the NUL, or cuts a character in two
        let long = "é".repeat(ARMCTL_ERROR_CAPACITY);
        let status = guard(|| Err(fail(ArmctlStatus::InvalidArgument, &long)));
        assert_eq!(status, ArmctlStatus::InvalidArgument);
        let got = last();
        assert!(
            got.len() < ARMCTL_ERROR_CAPACITY && got.len() + 2 >= ARMCTL_ERROR_CAPACITY,
            "{}",
            got.len()
        );
        assert!(got.chars().all(|c| c == 'é'));
    }

    #[test]
    fn every_status_has_its_name() {
        // catches: a status added without its name, or two names swapped against the enum
        let all = [
            (ArmctlStatus::Ok, "ok"),
            (ArmctlStatus::NullArgument, "null_argument"),
            (ArmctlStatus::BadLength, "bad_length"),
            (ArmctlStatus::InvalidArgument, "invalid_argument"),
            (ArmctlStatus::ModelError, "model_error"),
            (ArmctlStatus::FileError, "file_error"),
            (ArmctlStatus::PlanError, "plan_error"),
            (ArmctlStatus::ControlError, "control_error"),
            (ArmctlStatus::SimError, "sim_error"),
            (ArmctlStatus::Fault, "fault"),
            (ArmctlStatus::Panic, "panic"),
        ];
        for (s, name) in all {
            // SAFETY: static NUL-terminated strings.
            assert_eq!(
                unsafe { CStr::from_ptr(armctl_status_name(s as u32)) }
                    .to_str()
                    .unwrap(),
                name
            );
            assert_eq!(format!("{s:?}").to_lowercase(), name.replace('_', ""));
        }
        // SAFETY: as above.
        assert_eq!(
            unsafe { CStr::from_ptr(armctl_status_name(99)) }
                .to_str()
                .unwrap(),
            "unknown"
        );
        assert_eq!(
            unsafe { CStr::from_ptr(armctl_version()) }
                .to_str()
                .unwrap(),
            env!("CARGO_PKG_VERSION")
        );
    }
}
