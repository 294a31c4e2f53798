//! What armctl's tests, examples, benches and fuzz targets share, in one crate rather than
//! included file by file: the independent checks of plans (`plan_check`, `jerk_check`), the
//! planner's fingerprint and Ruckig's problem distribution, the fuzz cases and the bytes they
//! read, the counting allocator of the no-allocation tests, and the examples' figures. Not
//! published; nothing of the library depends on it.

pub mod counting_alloc;
pub mod figure;
pub mod fuzz_cases;
pub mod fuzz_cli_cases;
pub mod fuzz_input;
pub mod jerk_check;
pub mod net_fuzz_case;
pub mod plan_check;
pub mod plan_fingerprint;
pub mod ruckig_distribution;
pub mod stats;
