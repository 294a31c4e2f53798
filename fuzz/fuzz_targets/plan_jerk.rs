//! Any problem into the third-order planner — 0 to 13 joints, plausible or absurd numbers, any
//! options, starts beyond the limits, target velocities and accelerations, per-direction
//! limits: a typed refusal, or a plan checked joint by joint without the planner's code
//! (`crates/armctl-support/src/jerk_check.rs`); with 3 joints the const-generic planner gives
//! the same bits. The decoding is `plan_jerk_case` in `crates/armctl-support/src/fuzz_cases.rs`,
//! shared with the stable driver (`cargo run --release -p armctl --example fuzz_count -- plan_jerk N`).
#![no_main]

use armctl_support::fuzz_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cases::plan_jerk_case(bytes);
});
