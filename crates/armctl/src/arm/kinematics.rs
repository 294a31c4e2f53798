//! Forward kinematics: where every link frame and the flange are for given joint positions.

use super::model::{ArmModel, Joint, JointKind};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

/// The transform a joint's own motion makes: a turn of `q` rad about its axis (revolute) or a
/// slide of `q` m along it (prismatic).
pub fn joint_motion(joint: &Joint, q: f64) -> Isometry3<f64> {
    match joint.kind {
        JointKind::Revolute => Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&joint.axis, q)),
        JointKind::Prismatic => Isometry3::from_parts(Translation3::from(joint.axis.into_inner() * q), UnitQuaternion::identity()),
    }
}

/// Pose in the base frame of every joint's moving frame (the frame its link's mass properties
/// are given in), for joint positions `q` (rad or m). Writes `model.dof()` poses into `out`;
/// returns the flange pose. No allocation. `q` and `out` must hold at least `model.dof()` entries.
pub fn link_poses(model: &ArmModel, q: &[f64], out: &mut [Isometry3<f64>]) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for (i, joint) in model.joints.iter().enumerate() {
        pose = pose * joint.placement * joint_motion(joint, q[i]);
        out[i] = pose;
    }
    pose * model.flange
}

/// Pose of the flange in the base frame for joint positions `q` (rad or m).
pub fn flange_pose(model: &ArmModel, q: &[f64]) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for (i, joint) in model.joints.iter().enumerate() {
        pose = pose * joint.placement * joint_motion(joint, q[i]);
    }
    pose * model.flange
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn puma560_ready_pose_matches_the_toolbox() {
        // Corke's toolbox: fkine(qz) of the PUMA 560 with base 0.67183 m puts the flange at
        // x = a2 + a3... computed from the DH table by hand:
        // qz = 0: x = 0.4318 + 0.0203 = 0.4521, y = -0.15005, z = 0.67183 + 0.4318.
        let m = ArmModel::puma560();
        let t = flange_pose(&m, &[0.0; 6]);
        let p = t.translation.vector;
        assert!((p.x - 0.4521).abs() < 1e-12, "{p}");
        assert!((p.y + 0.15005).abs() < 1e-12, "{p}");
        assert!((p.z - (0.67183 + 0.4318)).abs() < 1e-12, "{p}");
    }
}
