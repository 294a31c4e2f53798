//! Any waypoint problem into the waypoint planners of both orders — 0 to 3 joints, 0 to 4
//! waypoints, plausible or absurd numbers, fixed velocities on some: a typed refusal, or a plan
//! whose every section is checked as a single plan is, from the state the last one ended in.
//! The decoding is `waypoints_case` in `crates/armctl-support/src/fuzz_cases.rs`, shared with
//! the stable driver (`cargo run --release -p armctl --example fuzz_count -- waypoints N`).
#![no_main]

use armctl_support::fuzz_cases;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    fuzz_cases::waypoints_case(bytes);
});
