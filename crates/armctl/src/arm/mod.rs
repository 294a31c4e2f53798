//! The arm: its model (links, inertias, drives, limits), kinematics, rigid-body dynamics, and
//! its export to MuJoCo (MJCF).

pub mod dynamics;
pub mod ik;
pub mod kinematics;
pub mod mjcf;
mod model;
mod models;
pub mod urdf;
pub mod urdf_writer;

pub use ik::{
    Configuration, Elbow, IkError, IkSolution, IkSolutions, Shoulder, SphericalWristIk, Wrist,
};
pub use kinematics::{
    flange_pose, frame_jacobian, frame_pose, jacobian, jacobian_into, link_poses,
    link_poses_and_axes, point_jacobian_into, JointAxis, KinematicsError,
};
pub use mjcf::{to_mjcf, MjcfError};
pub use model::{
    ArmModel, DhConvention, DhLink, Drive, Frame, Inertia, Joint, JointKind, ModelError, Payload,
    UrdfSource, MAX_COM_DISTANCE, MAX_INERTIA, MAX_MASS,
};
