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

/// A setting refused: the one shape of the controller's and the plant's configuration errors
/// ([`control::ControlError::InvalidConfig`], [`sim::SimError::InvalidConfig`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{}{quantity} = {value} is invalid: {reason}", joint.map(|j| format!("joint {j}: ")).unwrap_or_default())]
pub struct InvalidSetting {
    /// The joint it belongs to (0-based), if any.
    pub joint: Option<usize>,
    /// Which setting, as the configuration names it (e.g. `"servo.kp"`).
    pub quantity: &'static str,
    /// The value given (NaN where the setting is not a number), in the setting's unit.
    pub value: f64,
    /// Why it is refused.
    pub reason: &'static str,
}
