#![doc = include_str!("../../../README.md")]
#![deny(missing_docs)]

pub mod arm;
pub mod control;
pub mod experiment;
mod linalg;
pub mod log;
pub mod net;
pub mod plan;
pub mod rt;
pub mod signals;
pub mod sim;

/// Most joints an arm, a plan, a plant or a controller may have: every fixed-capacity array in
/// the crate is sized by it.
pub const MAX_DOF: usize = 12;

pub use nalgebra;
