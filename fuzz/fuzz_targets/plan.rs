//! Any problem into the planner — 0 to 13 joints, plausible or absurd numbers (NaN, infinities,
//! subnormals, 1e300), any options, symmetric or per-direction limits (`min_velocity`,
//! `min_acceleration`): a typed refusal, or a plan checked independently (its segments,
//! integrated from the start with their accelerations alone, end at the target, keep to the
//! limits of both signs and the range; every sample finite); a moderate problem must be planned; with 3
//! joints the const-generic planner gives the same bits. The decoding and the checks are
//! `crates/armctl-support/src/fuzz_cases.rs`, shared with the stable driver
//! (`cargo run --release -p armctl --example fuzz_count -- plan N`).
#![no_main]

use armctl_support::fuzz_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cases::plan_case(bytes);
});
