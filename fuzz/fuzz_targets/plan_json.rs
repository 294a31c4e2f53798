//! `armctl plan`'s JSON built from the bytes into `armctl_cli::plan_json::plan_text`: a refusal
//! with exit code 1 (the planner's, same message) or 2 (not a problem), or a plan checked
//! independently. The generation and the checks are
//! `crates/armctl-support/src/fuzz_cli_cases.rs`, shared with the stable driver
//! (`cargo run --release -p armctl-cli --example fuzz_cli_count -- plan_json N`).
#![no_main]

use armctl_support::fuzz_cli_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cli_cases::plan_json_case(bytes);
});
