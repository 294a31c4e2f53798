//! The arm: its model (links, inertias, drives, limits), kinematics and rigid-body dynamics.

pub mod dynamics;
pub mod kinematics;
mod model;
mod models;

pub use model::{ArmModel, DhConvention, DhLink, Drive, Inertia, Joint, JointKind, ModelError, Payload};
