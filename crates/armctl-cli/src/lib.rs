//! The library half of the `armctl` command line: what reads a user's files, so that tests and
//! the fuzz targets call it without starting a process. [`scenario`] checks scenario files
//! (TOML) for `armctl run`; [`plan_json`] reads and answers `armctl plan`'s JSON.
#![deny(missing_docs)]

pub mod plan_json;
pub mod scenario;
