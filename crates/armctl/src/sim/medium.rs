//! The medium the arm moves in: an axis-aligned water tank that drags on links inside it.

use crate::linalg::{ix, Mat};
use crate::MAX_DOF;
use crate::arm::{kinematics::link_poses, ArmModel, JointKind};
use nalgebra::{Isometry3, Point3, Vector3};

/// A box-shaped tank of liquid, axis-aligned in the base frame.
///
/// A sample point inside the box (each link's centre of mass, and the payload's) moving at
/// velocity `v` (m/s) feels the force `−(linear_drag + quadratic_drag·|v|)·v` (N). Buoyancy and
/// added mass are not modelled.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaterTank {
    /// Lower corner (x, y, z) in the base frame, m.
    pub min: [f64; 3],
    /// Upper corner (x, y, z) in the base frame, m.
    pub max: [f64; 3],
    /// Linear drag coefficient per sample point, N·s/m.
    pub linear_drag: f64,
    /// Quadratic drag coefficient per sample point, N·s²/m².
    pub quadratic_drag: f64,
}

impl WaterTank {
    /// Whether the point `p` (m, base frame) lies inside the tank (faces included).
    pub fn contains(&self, p: &[f64; 3]) -> bool {
        (0..3).all(|k| p[k] >= self.min[k] && p[k] <= self.max[k])
    }

    /// Check every number: finite, corners ordered, coefficients non-negative.
    pub(crate) fn validate(&self) -> Result<(), (&'static str, f64, &'static str)> {
        for k in 0..3 {
            if !self.min[k].is_finite() || !self.max[k].is_finite() {
                return Err(("tank corner", if self.min[k].is_finite() { self.max[k] } else { self.min[k] }, "must be finite"));
            }
            if self.min[k] > self.max[k] {
                return Err(("tank corner", self.min[k], "lower corner must not exceed the upper one"));
            }
        }
        for (q, v) in [("linear_drag", self.linear_drag), ("quadratic_drag", self.quadratic_drag)] {
            if !v.is_finite() || v < 0.0 {
                return Err((q, v, "must be finite and non-negative"));
            }
        }
        Ok(())
    }
}

/// The joint-space damping matrix `D = Σ c_k·J_kᵀ·J_k` (N·m·s/rad) of the drag on every sample
/// point inside the tank, at joint positions `q` and velocities `qd`; `c_k = linear +
/// quadratic·|v_k|` is taken at the velocity `v_k = J_k·q̇` the point has now. Writes the
/// leading `n×n` block of `d`; returns how many sample points are inside.
pub(crate) fn drag_matrix(model: &ArmModel, tank: &WaterTank, q: &[f64], qd: &[f64], d: &mut Mat) -> Result<usize, crate::arm::KinematicsError> {
    let n = model.dof();
    let mut poses = [Isometry3::identity(); MAX_DOF];
    let flange = link_poses(model, q, &mut poses[..n])?;
    for r in 0..n {
        for c in 0..n {
            d[ix(r, c)] = 0.0;
        }
    }
    let mut axes = [Vector3::zeros(); MAX_DOF];
    let mut origins = [Vector3::zeros(); MAX_DOF];
    for j in 0..n {
        axes[j] = poses[j].rotation * model.joints()[j].axis.into_inner();
        origins[j] = poses[j].translation.vector;
    }
    let mut inside = 0;
    // Sample points: link k's centre of mass (moved by joints 0..=k), then the payload's.
    for k in 0..=n {
        let (p, upto) = if k < n {
            if model.joints()[k].link.mass <= 0.0 {
                continue;
            }
            (poses[k] * Point3::from(model.joints()[k].link.com), k + 1)
        } else {
            if model.payload().mass <= 0.0 {
                continue;
            }
            (flange * Point3::from(model.payload().com), n)
        };
        if !tank.contains(&[p.x, p.y, p.z]) {
            continue;
        }
        inside += 1;
        let mut cols = [Vector3::zeros(); MAX_DOF];
        let mut v = Vector3::zeros();
        for j in 0..upto {
            cols[j] = match model.joints()[j].kind {
                JointKind::Revolute => axes[j].cross(&(p.coords - origins[j])),
                JointKind::Prismatic => axes[j],
            };
            v += cols[j] * qd[j];
        }
        let c = tank.linear_drag + tank.quadratic_drag * v.norm();
        for r in 0..upto {
            for s in r..upto {
                let v = c * cols[r].dot(&cols[s]);
                d[ix(r, s)] += v;
                if s != r {
                    d[ix(s, r)] += v;
                }
            }
        }
    }
    Ok(inside)
}
