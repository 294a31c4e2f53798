//! The arm: its model (links, inertias, drives, limits), kinematics and rigid-body dynamics.

pub mod dynamics;
pub mod ik;
pub mod kinematics;
mod model;
mod models;
pub mod urdf;

pub use ik::{Configuration, Elbow, IkError, IkSolution, IkSolutions, Shoulder, SphericalWristIk, Wrist};
pub use kinematics::{flange_pose, jacobian, jacobian_into, link_poses, link_poses_and_axes, point_jacobian_into, JointAxis, KinematicsError};
pub use model::{ArmModel, DhConvention, DhLink, Drive, Inertia, Joint, JointKind, ModelError, Payload, MAX_COM_DISTANCE, MAX_INERTIA, MAX_MASS};
