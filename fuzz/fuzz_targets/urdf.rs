//! Arbitrary text as a URDF: a model or a typed error, never a panic; a model that loads is valid.
#![no_main]

#[path = "../../crates/armctl/tests/support/fuzz_input.rs"]
mod fuzz_input;
#[path = "../../crates/armctl/tests/support/fuzz_cases.rs"]
mod fuzz_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cases::urdf_case(bytes);
});
