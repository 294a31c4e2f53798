//! Arbitrary torque commands (NaN and infinities included) into the full plant, with or without
//! a payload: each step either refuses with a typed error, leaving the state as it was, or
//! leaves a finite state. Shared with the stable driver (`crates/armctl/tests/support/fuzz_cases.rs`).
#![no_main]

#[path = "../../crates/armctl/tests/support/fuzz_input.rs"]
mod fuzz_input;
#[path = "../../crates/armctl/tests/support/fuzz_cases.rs"]
mod fuzz_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cases::plant_case(bytes);
});
