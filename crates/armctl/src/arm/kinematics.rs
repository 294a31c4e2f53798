//! Forward kinematics and the geometric Jacobian.
//!
//! Every function here is allocation-free except the convenience [`jacobian`], which returns an
//! `nalgebra` matrix. Joint positions are in rad (revolute) or m (prismatic); poses are in the
//! base frame, translations in m.

use super::model::{ArmModel, Joint, JointKind};
use crate::MAX_DOF;
use nalgebra::{Dyn, Isometry3, OMatrix, Translation3, UnitQuaternion, Vector3, U6};

/// Why a kinematics call was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// A slice given has the wrong number of entries.
    #[error("{what}: expected {expected} entries, got {got}")]
    Length {
        /// Which argument.
        what: &'static str,
        /// How many entries it must have (at least, for output buffers).
        expected: usize,
        /// How many it has.
        got: usize,
    },
    /// The model has no frame of the name given.
    #[error("no frame named '{name}' (frames: {known})")]
    UnknownFrame {
        /// The name asked for.
        name: String,
        /// The model's frames, comma-separated (`flange` is always one).
        known: String,
    },
    /// A joint position is NaN or infinite.
    #[error("joint {joint} ({name}): position is {value}, not a finite number")]
    NotFinite {
        /// Index of the joint (0-based).
        joint: usize,
        /// The joint's name.
        name: String,
        /// The value given, rad or m.
        value: f64,
    },
}

/// Check that `q` has exactly one finite entry per joint.
pub(crate) fn check_q(model: &ArmModel, q: &[f64]) -> Result<(), KinematicsError> {
    if q.len() != model.dof() {
        return Err(KinematicsError::Length {
            what: "joint positions",
            expected: model.dof(),
            got: q.len(),
        });
    }
    for (i, (v, j)) in q.iter().zip(model.joints()).enumerate() {
        if !v.is_finite() {
            return Err(KinematicsError::NotFinite {
                joint: i,
                name: j.name.clone(),
                value: *v,
            });
        }
    }
    Ok(())
}

/// The transform a joint's own motion makes: a turn of `q` rad about its axis (revolute) or a
/// slide of `q` m along it (prismatic).
pub fn joint_motion(joint: &Joint, q: f64) -> Isometry3<f64> {
    match joint.kind {
        JointKind::Revolute => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&joint.axis, q),
        ),
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(joint.axis.into_inner() * q),
            UnitQuaternion::identity(),
        ),
    }
}

/// Pose in the base frame of every joint's moving frame (the frame its link's mass properties
/// are given in), for joint positions `q` (rad or m, one per joint). Writes `model.dof()` poses
/// into the first entries of `out` (which may be longer, e.g. `[_; MAX_DOF]`);
/// returns the flange pose. No allocation.
pub fn link_poses(
    model: &ArmModel,
    q: &[f64],
    out: &mut [Isometry3<f64>],
) -> Result<Isometry3<f64>, KinematicsError> {
    check_q(model, q)?;
    if out.len() < model.dof() {
        return Err(KinematicsError::Length {
            what: "pose buffer",
            expected: model.dof(),
            got: out.len(),
        });
    }
    Ok(walk(model, q, |i, _, _, pose| out[i] = *pose))
}

/// Walk the chain at positions `q` (`model.dof()` finite entries, not checked), calling
/// `visit(i, joint, frame, pose)` for each joint with its frame (after its placement, where its
/// axis is defined: its motion starts there) and its moving frame's pose, both in the base
/// frame; returns the flange pose. Every kinematic function is this walk.
#[inline(always)]
fn walk(
    model: &ArmModel,
    q: &[f64],
    mut visit: impl FnMut(usize, &Joint, &Isometry3<f64>, &Isometry3<f64>),
) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for (i, (joint, qi)) in model.joints().iter().zip(q).enumerate() {
        let frame = pose * joint.placement;
        pose = frame * joint_motion(joint, *qi);
        visit(i, joint, &frame, &pose);
    }
    pose * model.flange()
}

/// Pose of the flange in the base frame for joint positions `q` (rad or m, one per joint).
/// No allocation.
pub fn flange_pose(model: &ArmModel, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
    check_q(model, q)?;
    Ok(flange_pose_unchecked(model, q))
}

/// [`flange_pose`] without the argument checks; `q` must hold `model.dof()` finite entries.
pub(crate) fn flange_pose_unchecked(model: &ArmModel, q: &[f64]) -> Isometry3<f64> {
    walk(model, q, |_, _, _, _| {})
}

/// Where a named frame sits: the joint carrying it (`None`: the base) and its placement there.
/// `"flange"` names the flange unless the model has a frame of that name.
fn find_frame(
    model: &ArmModel,
    name: &str,
) -> Result<(Option<usize>, Isometry3<f64>), KinematicsError> {
    if let Some(f) = model.frame(name) {
        return Ok((f.joint, f.placement));
    }
    if name == "flange" {
        return Ok((Some(model.dof() - 1), *model.flange()));
    }
    let mut known: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
    known.push("flange");
    Err(KinematicsError::UnknownFrame {
        name: name.into(),
        known: known.join(", "),
    })
}

/// Pose in the base frame of the frame called `frame` ([`ArmModel::frames`], or `"flange"`)
/// for joint positions `q` (rad or m, one per joint). No allocation once the frame is found.
pub fn frame_pose(
    model: &ArmModel,
    q: &[f64],
    frame: &str,
) -> Result<Isometry3<f64>, KinematicsError> {
    check_q(model, q)?;
    let (joint, placement) = find_frame(model, frame)?;
    let Some(k) = joint else { return Ok(placement) };
    let mut carrier = Isometry3::identity();
    walk(model, q, |i, _, _, pose| {
        if i == k {
            carrier = *pose;
        }
    });
    Ok(carrier * placement)
}

/// The geometric Jacobian of the frame called `frame` ([`ArmModel::frames`], or `"flange"`)
/// in the base frame, as a 6 × n matrix laid out as [`jacobian`]'s (linear rows `vx, vy, vz`
/// in m/s, then angular `ωx, ωy, ωz` in rad/s, per unit joint velocity): the velocity of the
/// frame's origin and the frame's angular velocity. Joints after the one carrying the frame do
/// not move it: their columns are zero. Allocates the matrix.
pub fn frame_jacobian(
    model: &ArmModel,
    q: &[f64],
    frame: &str,
) -> Result<OMatrix<f64, U6, Dyn>, KinematicsError> {
    check_q(model, q)?;
    let (joint, placement) = find_frame(model, frame)?;
    let n = model.dof();
    let mut out = OMatrix::<f64, U6, Dyn>::zeros(n);
    let Some(k) = joint else { return Ok(out) };
    let mut axes = [JointAxis {
        kind: JointKind::Revolute,
        direction: Vector3::zeros(),
        origin: Vector3::zeros(),
    }; MAX_DOF];
    let mut carrier = Isometry3::identity();
    walk(model, q, |i, joint, frame, pose| {
        axes[i] = JointAxis::of(joint, frame);
        if i == k {
            carrier = *pose;
        }
    });
    let p = (carrier * placement).translation.vector;
    for (c, a) in axes[..=k].iter().enumerate() {
        let (v, w) = (a.point_velocity(&p), a.angular_velocity());
        for r in 0..3 {
            out[(r, c)] = v[r];
            out[(r + 3, c)] = w[r];
        }
    }
    Ok(out)
}

/// One joint's line of motion in the base frame at some joint positions: what every column of
/// a Jacobian is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAxis {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit direction of the axis in base-frame coordinates: the turn's axis (right-hand rule)
    /// or the slide's direction.
    pub direction: Vector3<f64>,
    /// A point on the axis in the base frame (the joint frame's origin), m.
    pub origin: Vector3<f64>,
}

impl JointAxis {
    /// The axis of `joint` whose frame (after its placement, before its own motion) is at
    /// `frame` in the base frame.
    #[inline(always)]
    fn of(joint: &Joint, frame: &Isometry3<f64>) -> Self {
        JointAxis {
            kind: joint.kind,
            direction: frame.rotation * joint.axis.into_inner(),
            origin: frame.translation.vector,
        }
    }

    /// The velocity (m/s) of the base-frame point `p` (m) per unit velocity of this joint
    /// (1 rad/s or 1 m/s), if `p` moves with it: `a × (p − o)` for a revolute joint, `a` for a
    /// prismatic one.
    #[inline]
    pub fn point_velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        match self.kind {
            JointKind::Revolute => self.direction.cross(&(p - self.origin)),
            JointKind::Prismatic => self.direction,
        }
    }

    /// The angular velocity (rad/s) this joint gives the bodies it moves per unit velocity:
    /// `a` for a revolute joint, zero for a prismatic one.
    #[inline]
    pub fn angular_velocity(&self) -> Vector3<f64> {
        match self.kind {
            JointKind::Revolute => self.direction,
            JointKind::Prismatic => Vector3::zeros(),
        }
    }
}

/// Pose in the base frame of every joint's moving frame (as [`link_poses`]) and every joint's
/// axis in the base frame ([`JointAxis`], taken where the joint's own motion starts, after its
/// placement), for joint positions `q` (rad or m, one per joint). Writes `model.dof()` entries
/// into each of `poses` and `axes` (which may be longer); returns the flange pose. No
/// allocation.
pub fn link_poses_and_axes(
    model: &ArmModel,
    q: &[f64],
    poses: &mut [Isometry3<f64>],
    axes: &mut [JointAxis],
) -> Result<Isometry3<f64>, KinematicsError> {
    check_q(model, q)?;
    let n = model.dof();
    if poses.len() < n {
        return Err(KinematicsError::Length {
            what: "pose buffer",
            expected: n,
            got: poses.len(),
        });
    }
    if axes.len() < n {
        return Err(KinematicsError::Length {
            what: "axis buffer",
            expected: n,
            got: axes.len(),
        });
    }
    Ok(walk(model, q, |i, joint, frame, pose| {
        axes[i] = JointAxis::of(joint, frame);
        poses[i] = *pose;
    }))
}

/// The point Jacobian: for a point `p` (base frame, m) carried by the link of the last joint in
/// `axes` (so moved by exactly those joints, e.g. `&axes[..=k]` for link `k`), the velocity of
/// `p` (m/s, base frame) per unit velocity of each of them ([`JointAxis::point_velocity`]), one
/// column per joint into `out[..axes.len()]`. `J·q̇` is the point's velocity and `Jᵀ·f` the joint efforts a force `f`
/// (N) at `p` needs. No allocation.
#[inline]
pub fn point_jacobian_into(axes: &[JointAxis], p: &Vector3<f64>, out: &mut [Vector3<f64>]) {
    for (col, axis) in out.iter_mut().zip(axes) {
        *col = axis.point_velocity(p);
    }
}

/// The geometric Jacobian of the flange in the base frame, written one column per joint into
/// the first `model.dof()` entries of `out` (which may be longer, e.g. `[_; MAX_DOF]`).
///
/// Column `i` is `[vx, vy, vz, ωx, ωy, ωz]`: the linear velocity (m/s) of the flange origin and
/// the angular velocity (rad/s) of the flange, both in base-frame axes, for a unit velocity of
/// joint `i` (1 rad/s or 1 m/s) — **linear rows first, then angular**. The linear part is the
/// point Jacobian ([`JointAxis::point_velocity`]) of the flange origin: for a revolute joint with axis `z` through `o`
/// the column is `[z × (p − o); z]`, for a prismatic joint `[z; 0]`.
/// Returns the flange pose as well. No allocation.
pub fn jacobian_into(
    model: &ArmModel,
    q: &[f64],
    out: &mut [[f64; 6]],
) -> Result<Isometry3<f64>, KinematicsError> {
    check_q(model, q)?;
    let n = model.dof();
    if out.len() < n {
        return Err(KinematicsError::Length {
            what: "Jacobian buffer",
            expected: n,
            got: out.len(),
        });
    }
    // The flange position is needed by every column: keep each axis in its column until the
    // walk has found it.
    let flange = walk(model, q, |i, joint, frame, _| {
        let a = JointAxis::of(joint, frame);
        out[i] = [
            a.direction.x,
            a.direction.y,
            a.direction.z,
            a.origin.x,
            a.origin.y,
            a.origin.z,
        ];
    });
    let p = flange.translation.vector;
    for (col, joint) in out.iter_mut().zip(model.joints()) {
        let [dx, dy, dz, ox, oy, oz] = *col;
        let a = JointAxis {
            kind: joint.kind,
            direction: Vector3::new(dx, dy, dz),
            origin: Vector3::new(ox, oy, oz),
        };
        let (v, w) = (a.point_velocity(&p), a.angular_velocity());
        *col = [v.x, v.y, v.z, w.x, w.y, w.z];
    }
    Ok(flange)
}

/// The geometric Jacobian of the flange in the base frame as a 6 × n matrix (rows
/// `vx, vy, vz` in m/s and `ωx, ωy, ωz` in rad/s per unit joint velocity; linear rows first).
/// Allocates the matrix; use [`jacobian_into`] in a control loop.
pub fn jacobian(model: &ArmModel, q: &[f64]) -> Result<OMatrix<f64, U6, Dyn>, KinematicsError> {
    let mut cols = [[0.0; 6]; MAX_DOF];
    jacobian_into(model, q, &mut cols)?;
    let n = model.dof();
    Ok(OMatrix::<f64, U6, Dyn>::from_fn(n, |r, c| cols[c][r]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn puma560_ready_pose_matches_the_toolbox() {
        // Corke's toolbox: fkine(qz) of the PUMA 560 with base 0.67183 m puts the flange at
        // x = a2 + a3, y = -d3, z = base + d4, from the DH table by hand.
        let m = ArmModel::puma560();
        let t = flange_pose(&m, &[0.0; 6]).unwrap();
        let p = t.translation.vector;
        assert!((p.x - 0.4521).abs() < 1e-12, "{p}");
        assert!((p.y + 0.15005).abs() < 1e-12, "{p}");
        assert!((p.z - (0.67183 + 0.4318)).abs() < 1e-12, "{p}");
    }

    #[test]
    fn wrong_lengths_and_nan_are_errors() {
        let m = ArmModel::puma560();
        assert!(matches!(
            flange_pose(&m, &[0.0; 5]),
            Err(KinematicsError::Length {
                expected: 6,
                got: 5,
                ..
            })
        ));
        let mut q = [0.0; 6];
        q[2] = f64::NAN;
        assert!(matches!(
            flange_pose(&m, &q),
            Err(KinematicsError::NotFinite { joint: 2, .. })
        ));
        let mut short = [[0.0; 6]; 5];
        assert!(jacobian_into(&m, &[0.0; 6], &mut short).is_err());
        let mut poses = [Isometry3::identity(); 3];
        assert!(link_poses(&m, &[0.0; 6], &mut poses).is_err());
    }

    #[test]
    fn puma_jacobian_at_zero_by_hand() {
        // At qz joint 1 turns about the base z axis through the origin; the flange is at
        // (0.4521, -0.15005, 1.10363), so its column is z × p = (0.15005, 0.4521, 0).
        let m = ArmModel::puma560();
        let j = jacobian(&m, &[0.0; 6]).unwrap();
        let col0 = j.column(0);
        assert!(
            (col0[0] - 0.15005).abs() < 1e-12
                && (col0[1] - 0.4521).abs() < 1e-12
                && col0[2].abs() < 1e-12
        );
        assert_eq!(Vector3::new(col0[3], col0[4], col0[5]), Vector3::z());
    }
}
