//! Random calls into the controller (`move_to`, `move_to_pose`, `clear_fault`, `update` runs fed
//! by a synthetic arm, NaN, infinite, huge, stale and reordered readings, times that stop, go
//! back or jump): every command finite and within the torque limit, every refusal typed and
//! changing nothing, every accepted move a checked plan. The decoding and the checks are
//! `crates/armctl-support/src/fuzz_cases.rs`, shared with the stable driver
//! (`cargo run --release -p armctl --example fuzz_count -- controller N`).
#![no_main]

use armctl_support::fuzz_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cases::controller_case(bytes);
});
