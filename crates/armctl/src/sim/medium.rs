//! The medium the arm moves in: an axis-aligned water tank that drags on links inside it.

use crate::arm::kinematics::{link_poses_and_axes, point_jacobian_into, JointAxis};
use crate::arm::{ArmModel, JointKind};
use crate::linalg::{ix, Mat};
use crate::MAX_DOF;
use nalgebra::{Isometry3, Point3, Vector3};

/// Largest drag coefficient a tank takes, linear (N·s/m) or quadratic (N·s²/m²): far beyond
/// water's on an arm's links (a few to a few tens). Past it the drag's damping matrix overflows
/// (a quadratic coefficient of 1e234 made the plant's dynamics NaN on its first step).
pub const MAX_DRAG: f64 = 1e6;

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

    /// The joint efforts the water exerts on `model` at positions `q` (rad, m) and velocities
    /// `qd` (rad/s, m/s): `−D(q, q̇)·q̇` (N·m, N) into `out`, one per joint (see the drag model
    /// above). Allocation-free.
    pub fn drag_efforts(
        &self,
        model: &ArmModel,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) -> Result<(), crate::arm::KinematicsError> {
        let n = model.dof();
        if qd.len() != n || out.len() != n {
            return Err(crate::arm::KinematicsError::Length {
                what: "velocities and efforts",
                expected: n,
                got: qd.len().min(out.len()),
            });
        }
        let mut d = [0.0; MAX_DOF * MAX_DOF];
        drag_matrix(model, self, q, qd, &mut d)?;
        for r in 0..n {
            out[r] = -(0..n).map(|c| d[ix(r, c)] * qd[c]).sum::<f64>();
        }
        Ok(())
    }

    /// Check every number: finite, corners ordered, coefficients non-negative.
    pub(crate) fn validate(&self) -> Result<(), (&'static str, f64, &'static str)> {
        for k in 0..3 {
            if !self.min[k].is_finite() || !self.max[k].is_finite() {
                return Err((
                    "tank corner",
                    if self.min[k].is_finite() {
                        self.max[k]
                    } else {
                        self.min[k]
                    },
                    "must be finite",
                ));
            }
            if self.min[k] > self.max[k] {
                return Err((
                    "tank corner",
                    self.min[k],
                    "lower corner must not exceed the upper one",
                ));
            }
        }
        for (q, v) in [
            ("linear_drag", self.linear_drag),
            ("quadratic_drag", self.quadratic_drag),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err((q, v, "must be finite and non-negative"));
            }
            if v > MAX_DRAG {
                return Err((q, v, "is beyond the scale of a liquid (at most 1e6)"));
            }
        }
        Ok(())
    }
}

/// The joint-space damping matrix `D = Σ c_k·J_kᵀ·J_k` (N·m·s/rad) of the drag on every sample
/// point inside the tank, `J_k` the point Jacobian of sample point `k`
/// ([`point_jacobian_into`]), at joint positions `q` and velocities `qd`; `c_k = linear +
/// quadratic·|v_k|` is taken at the velocity `v_k = J_k·q̇` the point has now. Writes the
/// leading `n×n` block of `d`; returns how many sample points are inside.
pub(crate) fn drag_matrix(
    model: &ArmModel,
    tank: &WaterTank,
    q: &[f64],
    qd: &[f64],
    d: &mut Mat,
) -> Result<usize, crate::arm::KinematicsError> {
    let n = model.dof();
    let mut poses = [Isometry3::identity(); MAX_DOF];
    let mut axes = [JointAxis {
        kind: JointKind::Revolute,
        direction: Vector3::zeros(),
        origin: Vector3::zeros(),
    }; MAX_DOF];
    let flange = link_poses_and_axes(model, q, &mut poses[..n], &mut axes[..n])?;
    for r in 0..n {
        for c in 0..n {
            d[ix(r, c)] = 0.0;
        }
    }
    let mut inside = 0;
    // Sample points: link k's centre of mass (moved by joints 0..=k), then the payload's.
    for k in 0..=n {
        let (p, upto) = if k < n {
            let link = &model.joints()[k].link;
            if link.mass <= 0.0 {
                continue;
            }
            (poses[k] * Point3::from(link.com), k + 1)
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
        point_jacobian_into(&axes[..upto], &p.coords, &mut cols[..upto]);
        let mut v = Vector3::zeros();
        for j in 0..upto {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::kinematics::link_poses;
    use crate::arm::Payload;

    /// The water only takes energy out (q̇·τ ≤ 0, strictly while anything inside moves), nothing
    /// out of the tank feels it, and at low speed the efforts are linear in the velocity
    /// (catches a drag of the wrong sign, or one applied outside the tank).
    #[test]
    fn drag_efforts_dissipate_and_scale() {
        let model = ArmModel::puma560();
        let tank = WaterTank {
            min: [-2.0; 3],
            max: [2.0; 3],
            linear_drag: 5.0,
            quadratic_drag: 0.0,
        };
        let q = [0.2, -0.5, 0.3, 0.1, 0.4, -0.2];
        let qd = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2];
        let mut tau = [0.0; 6];
        tank.drag_efforts(&model, &q, &qd, &mut tau).unwrap();
        let power: f64 = tau.iter().zip(&qd).map(|(t, v)| t * v).sum();
        assert!(power < 0.0, "{power}");
        let half: Vec<f64> = qd.iter().map(|v| 0.5 * v).collect();
        let mut tau_half = [0.0; 6];
        tank.drag_efforts(&model, &q, &half, &mut tau_half).unwrap();
        for i in 0..6 {
            assert!((tau_half[i] - 0.5 * tau[i]).abs() < 1e-12 * (1.0 + tau[i].abs()));
        }
        let away = WaterTank {
            min: [10.0; 3],
            max: [11.0; 3],
            ..tank
        };
        away.drag_efforts(&model, &q, &qd, &mut tau).unwrap();
        assert!(tau.iter().all(|&t| t == 0.0));
    }

    /// Every sample point in the base frame at `q`: link centres of mass (massless links
    /// skipped), then the payload's; each with the number of joints that move it.
    fn points(model: &ArmModel, q: &[f64]) -> Vec<(Vector3<f64>, usize)> {
        let n = model.dof();
        let mut poses = vec![Isometry3::identity(); n];
        let flange = link_poses(model, q, &mut poses).unwrap();
        let mut out: Vec<(Vector3<f64>, usize)> = (0..n)
            .filter(|&k| model.joints()[k].link.mass > 0.0)
            .map(|k| {
                (
                    (poses[k] * Point3::from(model.joints()[k].link.com)).coords,
                    k + 1,
                )
            })
            .collect();
        out.push(((flange * Point3::from(model.payload().com)).coords, n));
        out
    }

    #[test]
    fn drag_matrix_is_the_sum_over_points_of_c_jt_j_by_finite_differences() {
        // Independent of the point Jacobian: each point's Jacobian by central differences of
        // its position from the forward kinematics, and c from the point's velocity J·q̇.
        // Big enough for the Stanford arm's far-out centres of mass.
        let tank = WaterTank {
            min: [-10.0; 3],
            max: [10.0; 3],
            linear_drag: 5.0,
            quadratic_drag: 2.0,
        };
        for mut model in [ArmModel::puma560(), ArmModel::stanford()] {
            model
                .set_payload(Payload::from_components(
                    2.0,
                    [0.0, 0.0, 0.05],
                    [0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
                ))
                .unwrap();
            let n = model.dof();
            let q = [0.3, 0.7, 0.5, -0.4, 0.6, 0.2];
            let qd = [0.5, -1.0, 0.3, 2.0, -0.7, 1.5];
            let mut d = [0.0; MAX_DOF * MAX_DOF];
            let inside = drag_matrix(&model, &tank, &q, &qd, &mut d).unwrap();
            let p0 = points(&model, &q);
            assert_eq!(
                inside,
                p0.len(),
                "{}: every point is in this tank",
                model.name
            );
            let h = 1e-6;
            let mut expect = vec![0.0; n * n];
            let mut jac = vec![vec![Vector3::zeros(); n]; p0.len()];
            for j in 0..n {
                let (mut qp, mut qm) = (q, q);
                qp[j] += h;
                qm[j] -= h;
                let (pp, pm) = (points(&model, &qp), points(&model, &qm));
                for k in 0..p0.len() {
                    jac[k][j] = (pp[k].0 - pm[k].0) / (2.0 * h);
                }
            }
            for (k, (_, upto)) in p0.iter().enumerate() {
                // Joints beyond the point's link do not move it.
                assert!(jac[k][*upto..].iter().all(|c| c.norm() < 1e-9));
                let v: Vector3<f64> = (0..n).map(|j| jac[k][j] * qd[j]).sum();
                let c = tank.linear_drag + tank.quadratic_drag * v.norm();
                for r in 0..n {
                    for s in 0..n {
                        expect[r * n + s] += c * jac[k][r].dot(&jac[k][s]);
                    }
                }
            }
            for r in 0..n {
                for s in 0..n {
                    let (got, want) = (d[ix(r, s)], expect[r * n + s]);
                    assert!(
                        (got - want).abs() < 1e-7 * (1.0 + want.abs()),
                        "{} D[{r},{s}] = {got} vs {want}",
                        model.name
                    );
                }
            }
            // Out of the water: nothing.
            let dry = WaterTank {
                min: [10.0; 3],
                max: [11.0; 3],
                ..tank
            };
            assert_eq!(drag_matrix(&model, &dry, &q, &qd, &mut d).unwrap(), 0);
            assert!((0..n).all(|r| (0..n).all(|s| d[ix(r, s)] == 0.0)));
        }
    }
}
