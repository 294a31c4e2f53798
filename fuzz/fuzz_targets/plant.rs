//! Arbitrary torque commands (NaN and infinities included) into the full plant, with or without
//! a payload: each step either refuses with a typed error, leaving the state as it was, or
//! leaves a finite state. Shared with the stable driver (`crates/armctl-support/src/fuzz_cases.rs`).
#![no_main]

use armctl_support::fuzz_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cases::plant_case(bytes);
});
