//! Random call sequences into the C ABI (handles made, used, freed and passed null; wrong
//! lengths; NaN, infinite and huge numbers; enum values that name no member; times that stop or
//! go back): no panic reaches the caller, every failure has its text and leaves no handle, a
//! refused tick writes no torque, an accepted one finite torques within the limits. Buffers are
//! exactly the length passed, so the sanitizer catches a write past one. The decoding and the
//! checks are `crates/armctl-capi/tests/fuzz/case.rs`, shared with the seeded driver
//! (`ARMCTL_FUZZ_INPUTS=N cargo test --release -p armctl-capi --test fuzz`).
#![no_main]

#[path = "../../crates/armctl-capi/tests/fuzz/case.rs"]
mod case;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    case::capi_case(bytes);
});
