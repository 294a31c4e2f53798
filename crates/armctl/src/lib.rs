#![doc = include_str!("../../../README.md")]
#![deny(missing_docs)]

pub mod arm;
pub mod plan;
pub mod sim;

pub use nalgebra;
