//! A valid scenario mutated by the bytes into `Scenario::parse`: a typed refusal naming its file
//! and a line inside it, or a scenario whose plant and controller build, whose moves a fresh
//! controller accepts, and whose first ticks give finite commands. The mutations and the checks
//! are `crates/armctl-support/src/fuzz_cli_cases.rs`, shared with the stable driver
//! (`cargo run --release -p armctl-cli --example fuzz_cli_count -- scenario N`).
#![no_main]

use armctl_support::fuzz_cli_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cli_cases::scenario_case(bytes);
});
