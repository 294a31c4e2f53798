//! Closed-form inverse kinematics of six-revolute arms with a spherical wrist (the PUMA class;
//! the paper's "three arm joints and three hand joints, solved in two parts"): every solution,
//! up to eight, each labelled by its [`Configuration`].
//!
//!
//! Which arms qualify, the labels, singularities and wrap-around: see [`SphericalWristIk`].

use super::{Configuration, Elbow, IkError, IkSolution, IkSolutions, Shoulder, Wrist};
use crate::arm::kinematics::KinematicsError;
use crate::arm::model::{ArmModel, JointKind};
use crate::signals::JointVector;
use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use std::f64::consts::PI;

/// Tolerance on distances between axes, m.
const AXIS_TOL: f64 = 1e-9;

/// A line in space: a unit direction `w` through a point `r` (both in the base frame).
#[derive(Debug, Clone, Copy)]
struct Axis {
    w: Vector3<f64>,
    r: Vector3<f64>,
}

impl Axis {
    /// Rotation by `theta` about this line, applied to a point.
    fn rotate_point(&self, theta: f64, p: &Vector3<f64>) -> Vector3<f64> {
        self.r + rotate(&self.w, theta, &(p - self.r))
    }

    fn distance_to_point(&self, p: &Vector3<f64>) -> f64 {
        let d = p - self.r;
        (d - self.w * self.w.dot(&d)).norm()
    }
}

/// Rodrigues: `v` turned by `theta` about the unit vector `w`.
fn rotate(w: &Vector3<f64>, theta: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = theta.sin_cos();
    v * c + w.cross(v) * s + w * (w.dot(v) * (1.0 - c))
}

fn rot(w: &Vector3<f64>, theta: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*w), theta)
}

/// Closest points of two lines; `None` when they are parallel.
fn closest_points(a: &Axis, b: &Axis) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let n = a.w.cross(&b.w);
    let nn = n.norm_squared();
    if nn < 1e-18 {
        return None;
    }
    let d = b.r - a.r;
    let ta = d.cross(&b.w).dot(&n) / nn;
    let tb = d.cross(&a.w).dot(&n) / nn;
    Some((a.r + a.w * ta, b.r + b.w * tb))
}

/// Paden–Kahan subproblem 1: the angle turning `u` into `v` about the unit `w` (both taken
/// relative to a point on the axis). `None` when `u` (or `v`) lies on the axis: the angle is free.
fn subproblem1(w: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Option<f64> {
    let up = u - w * w.dot(u);
    let vp = v - w * w.dot(v);
    let scale = u.norm().max(v.norm()).max(1e-300);
    if up.norm() < 1e-12 * scale || vp.norm() < 1e-12 * scale {
        return None;
    }
    Some(w.dot(&up.cross(&vp)).atan2(up.dot(&vp)))
}

/// Paden–Kahan subproblem 2 for two axes through a common point: the `z` with `e2·p = z` and
/// `e1·z = q` (`p`, `q` relative to the common point). Returns the candidate `z`s (0, 1 or 2) and,
/// when there is none, how short `|p|` falls of what is needed (a length in the units of `p`).
fn subproblem2(
    w1: &Vector3<f64>,
    w2: &Vector3<f64>,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
) -> Result<([Vector3<f64>; 2], usize), f64> {
    let c = w1.dot(w2);
    let den = 1.0 - c * c;
    let alpha = (w1.dot(q) - c * w2.dot(p)) / den;
    let beta = (w2.dot(p) - c * w1.dot(q)) / den;
    let n = w1.cross(w2);
    let par = w1 * alpha + w2 * beta;
    // γ² = |q⊥|²/(1 − c²) − β², with |q⊥| the distance of q from axis 1 taken as the norm of a
    // vector (the same as (|q|² − |αω1 + βω2|²)/|n|², but accurate when q is near axis 1, and
    // from |q| rather than |p| so that e1·z = q is exactly solvable where γ ≈ 0; rounding would
    // otherwise tilt z by the square root of the rounding error).
    let q_perp = q - w1 * w1.dot(q);
    let g2 = q_perp.norm_squared() / den - beta * beta;
    // Rounding may make a tangent case (γ = 0) slightly negative; anything larger is a miss.
    let tol = 1e-13 * (1.0 + q.norm_squared());
    if g2 < -tol {
        // How far `q` is from where it could be reached. For perpendicular axes (the PUMA
        // class) this is exactly the distance inside the cylinder about axis 1 whose radius is
        // the offset along axis 2; otherwise the shortfall of |p| against the fixed components.
        let short = if c.abs() < 1e-9 {
            beta.abs() - (q.norm_squared() - alpha * alpha).max(0.0).sqrt()
        } else {
            par.norm() - p.norm()
        };
        return Err(short);
    }
    if g2 <= 0.0 {
        return Ok(([par, par], 1));
    }
    // No snapping of small γ to zero: near a tangency the two solutions are both kept (they
    // differ, if only slightly, and each is exact).
    let g = g2.sqrt();
    Ok(([par + n * g, par - n * g], 2))
}

/// Wrap an angle to (−π, π].
fn wrap(a: f64) -> f64 {
    let mut x = a % (2.0 * PI);
    if x > PI {
        x -= 2.0 * PI;
    } else if x <= -PI {
        x += 2.0 * PI;
    }
    x
}

/// The closed-form solver for one arm: its zero-position screw axes and ranges, and the model
/// it borrows (for the joints' names in errors). Building it checks that the closed form applies
/// (see [`SphericalWristIk::new`]); it holds no heap data, so it may be built per call or kept.
///
/// # When the closed form applies
///
/// It is derived from the joint axes themselves (the model's zero-position screw axes), not
/// from a DH table, so a URDF arm qualifies as well as a DH one. [`SphericalWristIk::new`]
/// checks, at zero joint position (the checks are independent of the joint positions), that
///
/// 1. there are six joints, all revolute;
/// 2. axes 1 and 2 intersect (closest distance ≤ 1e-9 m) and are not parallel: their
///    intersection is the shoulder point `s`;
/// 3. axes 4, 5 and 6 pass through one point (≤ 1e-9 m), the wrist centre `c`, with 4 ∦ 5 and
///    5 ∦ 6;
/// 4. axis 3 does not pass through `s`, and `c` is not on axis 3 (joint 3 changes the
///    shoulder–wrist distance).
///
/// The solution is then the Paden–Kahan decomposition: the wrist centre fixes `|w − s|`, which
/// gives joint 3 (two solutions, elbow up/down); joints 1 and 2 then turn the wrist centre onto
/// its target (two solutions, shoulder left/right); the orientation left for the wrist gives
/// joints 4 and 5 (two solutions, wrist flipped or not) and then joint 6.
///
/// # Labels
///
/// The labels are geometric, with the base z axis taken as "up" and named as for the PUMA 560:
/// * shoulder `Right` when the wrist centre lies on the side of axis 1 that `axis1 × axis2`
///   points to (PUMA 560 at zero: `Right`); `Left` otherwise;
/// * elbow `Up` when, seen in the arm's plane with the wrist centre ahead, the elbow (the point
///   of axis 3 nearest the shoulder) lies above the line from the shoulder to the wrist centre;
/// * wrist `NotFlipped` when `(axis4 × axis6) · axis5 ≥ 0` for the current axes (for a
///   PUMA-like wrist: `sin q5 ≥ 0`), `Flipped` otherwise.
///
/// # Singularities
///
/// Where an angle is free (wrist aligned, q5 = 0: only q4 + q6 is fixed; wrist centre on axis
/// 1: q1 is free) the free joint keeps the value it has in `near` when one is given, else 0,
/// and the others follow. Coinciding solutions (arm stretched, wrist aligned) are returned
/// once.
///
/// # Joint ranges and wrap-around
///
/// A revolute angle found in (−π, π] is shifted by whole turns to the value inside the joint's
/// range nearest the corresponding entry of `near` (nearest 0 without one); a solution with a
/// joint that has no such value is dropped. With `near`, solutions come sorted by joint-space
/// distance to it, the nearest first.
#[derive(Debug, Clone, Copy)]
pub struct SphericalWristIk<'a> {
    model: &'a ArmModel,
    axes: [Axis; 6],
    /// Shoulder point (intersection of axes 1 and 2), m.
    shoulder: Vector3<f64>,
    /// Wrist centre at zero position, m.
    wrist: Vector3<f64>,
    /// Point of axis 3 nearest the shoulder at zero position (the elbow), m.
    elbow: Vector3<f64>,
    /// Flange pose at zero position.
    home: Isometry3<f64>,
    ranges: [(f64, f64); 6],
}

impl<'a> SphericalWristIk<'a> {
    /// Check that the closed form applies to `model` and prepare it; `NotApplicable` says which
    /// condition fails.
    pub fn new(model: &'a ArmModel) -> Result<Self, IkError> {
        if model.dof() != 6 {
            return Err(IkError::NotApplicable("the arm does not have six joints"));
        }
        if model.joints().iter().any(|j| j.kind != JointKind::Revolute) {
            return Err(IkError::NotApplicable("a joint is not revolute"));
        }
        let mut axes = [Axis {
            w: Vector3::z(),
            r: Vector3::zeros(),
        }; 6];
        let mut pose = Isometry3::identity();
        let mut ranges = [(0.0, 0.0); 6];
        for (i, j) in model.joints().iter().enumerate() {
            pose *= j.placement;
            axes[i] = Axis {
                w: pose.rotation * j.axis.into_inner(),
                r: pose.translation.vector,
            };
            ranges[i] = (j.min_position, j.max_position);
        }
        let home = pose * *model.flange();
        let scale = 1.0 + axes.iter().map(|a| a.r.norm()).fold(0.0, f64::max);
        let tol = AXIS_TOL * scale;
        let (s1, s2) = closest_points(&axes[0], &axes[1])
            .ok_or(IkError::NotApplicable("axes 1 and 2 are parallel"))?;
        if (s1 - s2).norm() > tol {
            return Err(IkError::NotApplicable("axes 1 and 2 do not intersect"));
        }
        let shoulder = s1;
        let (c4, c5) = closest_points(&axes[3], &axes[4])
            .ok_or(IkError::NotApplicable("axes 4 and 5 are parallel"))?;
        if (c4 - c5).norm() > tol {
            return Err(IkError::NotApplicable(
                "axes 4 and 5 do not intersect (no spherical wrist)",
            ));
        }
        let wrist = c4;
        if axes[5].distance_to_point(&wrist) > tol {
            return Err(IkError::NotApplicable(
                "axis 6 does not pass through the wrist centre (no spherical wrist)",
            ));
        }
        if axes[4].w.cross(&axes[5].w).norm() < 1e-9 {
            return Err(IkError::NotApplicable("axes 5 and 6 are parallel"));
        }
        if axes[2].distance_to_point(&shoulder) < tol || axes[2].distance_to_point(&wrist) < tol {
            return Err(IkError::NotApplicable(
                "joint 3 does not change the shoulder-wrist distance",
            ));
        }
        let d = shoulder - axes[2].r;
        let elbow = axes[2].r + axes[2].w * axes[2].w.dot(&d);
        Ok(Self {
            model,
            axes,
            shoulder,
            wrist,
            elbow,
            home,
            ranges,
        })
    }

    /// All solutions (up to eight) putting the flange at `target` (base frame; m, rad), within
    /// the joint ranges; sorted nearest `near` (six joint positions, rad) first when given.
    /// Allocation-free.
    pub fn solve(
        &self,
        target: &Isometry3<f64>,
        near: Option<&[f64]>,
    ) -> Result<IkSolutions, IkError> {
        if target
            .translation
            .vector
            .iter()
            .chain(target.rotation.coords.iter())
            .any(|v| !v.is_finite())
        {
            return Err(IkError::NonFiniteTarget);
        }
        if let Some(n) = near {
            if n.len() != 6 {
                return Err(KinematicsError::Length {
                    what: "near",
                    expected: 6,
                    got: n.len(),
                }
                .into());
            }
            if let Some(i) = n.iter().position(|v| !v.is_finite()) {
                return Err(KinematicsError::NotFinite {
                    joint: i,
                    name: format!("near[{i}]"),
                    value: n[i],
                }
                .into());
            }
        }
        let free = |i: usize| near.map_or(0.0, |n| n[i]);
        let [a1, a2, a3, a4, a5, a6] = &self.axes;
        let s = self.shoulder;
        // Target = g1…g6 · home, so g1…g6 = G; g4…g6 fix the wrist centre.
        let g = target * self.home.inverse();
        let w = g.transform_point(&Point3::from(self.wrist)).coords;
        let delta = (w - s).norm();

        // Joint 3: |g3(θ3)·c − s| = δ.
        let u = self.wrist - a3.r;
        let v = s - a3.r;
        let h = a3.w.dot(&(self.wrist - s));
        let up = u - a3.w * a3.w.dot(&u);
        let vp = v - a3.w * a3.w.dot(&v);
        let (lu, lv) = (up.norm(), vp.norm());
        let dp2 = delta * delta - h * h;
        let cos_arg = (lu * lu + lv * lv - dp2) / (2.0 * lu * lv);
        let reach_max = ((lu + lv).powi(2) + h * h).sqrt();
        let reach_min = ((lu - lv).powi(2) + h * h).sqrt();
        let eps = 1e-12;
        if cos_arg < -1.0 - eps || delta > reach_max + eps * reach_max {
            return Err(IkError::Unreachable {
                distance: delta - reach_max,
                reason: "farther from the shoulder than the arm reaches",
            });
        }
        if cos_arg > 1.0 + eps || delta < reach_min - eps * reach_max {
            return Err(IkError::Unreachable {
                distance: reach_min - delta,
                reason: "nearer the shoulder than the arm folds",
            });
        }
        let theta0 = a3.w.dot(&up.cross(&vp)).atan2(up.dot(&vp));
        let phi = cos_arg.clamp(-1.0, 1.0).acos();
        let n3 = if phi < 1e-9 { 1 } else { 2 };
        let t3s = [theta0 - phi, theta0 + phi];

        let mut out = IkSolutions::new();
        let mut shoulder_short = f64::NAN;
        let mut rejected: Option<usize> = None;
        for &t3 in &t3s[..n3] {
            let p = a3.rotate_point(t3, &self.wrist) - s;
            let q = w - s;
            let (zs, nz) = match subproblem2(&a1.w, &a2.w, &p, &q) {
                Ok(z) => z,
                Err(short) => {
                    shoulder_short = if shoulder_short.is_nan() {
                        short
                    } else {
                        shoulder_short.min(short)
                    };
                    continue;
                }
            };
            for z in &zs[..nz] {
                let t2 = subproblem1(&a2.w, &p, z).unwrap_or_else(|| free(1));
                let t1 = subproblem1(&a1.w, z, &q).unwrap_or_else(|| free(0));
                // Orientation left for the wrist, in zero-position coordinates.
                let r123 = rot(&a1.w, t1) * rot(&a2.w, t2) * rot(&a3.w, t3);
                let hr = r123.inverse() * g.rotation.to_rotation_matrix();
                let (ws, nw) = match subproblem2(&a4.w, &a5.w, &a6.w, &(hr * a6.w)) {
                    Ok(z) => z,
                    // The orientation is out of this wrist's reach (only for non-orthogonal wrists).
                    Err(_) => continue,
                };
                for zw in &ws[..nw] {
                    let t5 = subproblem1(&a5.w, &a6.w, zw).unwrap_or_else(|| free(4));
                    let t4 = subproblem1(&a4.w, zw, &(hr * a6.w)).unwrap_or_else(|| free(3));
                    let r45 = rot(&a4.w, t4) * rot(&a5.w, t5);
                    let rest = r45.inverse() * hr;
                    let x = any_perpendicular(&a6.w);
                    let t6 = subproblem1(&a6.w, &x, &(rest * x)).unwrap_or(0.0);
                    let raw = [t1, t2, t3, t4, t5, t6];
                    let config = self.label(&raw, &w);
                    match self.fit_ranges(&raw, near) {
                        Ok(q) => out.push_unique(IkSolution {
                            q: JointVector::from_array(q),
                            config: Some(config),
                        }),
                        Err(j) => rejected = Some(j),
                    }
                }
            }
        }
        if out.is_empty() {
            if let Some(j) = rejected {
                return Err(IkError::OutOfRange {
                    joint: j,
                    name: self.model.joints()[j].name.clone(),
                });
            }
            if !shoulder_short.is_nan() {
                return Err(IkError::Unreachable {
                    distance: shoulder_short.max(0.0),
                    reason: "too near axis 1 for the shoulder offset",
                });
            }
            return Err(IkError::Unreachable {
                distance: 0.0,
                reason: "orientation out of the wrist's reach",
            });
        }
        if let Some(n) = near {
            out.sort_nearest(n);
        }
        Ok(out)
    }

    fn label(&self, t: &[f64; 6], w: &Vector3<f64>) -> Configuration {
        let [a1, a2, _, a4, a5, a6] = &self.axes;
        let up = a1.w;
        let w2 = rotate(&a1.w, t[0], &a2.w);
        let side = up.cross(&w2);
        let rel = w - self.shoulder;
        let shoulder = if rel.dot(&side) >= 0.0 {
            Shoulder::Right
        } else {
            Shoulder::Left
        };
        let fwd = if shoulder == Shoulder::Right {
            side
        } else {
            -side
        };
        // Elbow: rotate the zero-position elbow point by joints 1 and 2 (both axes pass through s).
        let e = rotate(
            &a1.w,
            t[0],
            &rotate(&a2.w, t[1], &(self.elbow - self.shoulder)),
        );
        let (wf, wu) = (rel.dot(&fwd), rel.dot(&up));
        let (ef, eu) = (e.dot(&fwd), e.dot(&up));
        let elbow = if wf * eu - wu * ef > 0.0 {
            Elbow::Up
        } else {
            Elbow::Down
        };
        let w6 = rotate(&a5.w, t[4], &a6.w);
        let wrist = if a4.w.cross(&w6).dot(&a5.w) >= 0.0 {
            Wrist::NotFlipped
        } else {
            Wrist::Flipped
        };
        Configuration {
            shoulder,
            elbow,
            wrist,
        }
    }

    /// Shift each angle by whole turns into its range, nearest `near` (or 0); the failing joint
    /// when one cannot be.
    fn fit_ranges(&self, raw: &[f64; 6], near: Option<&[f64]>) -> Result<[f64; 6], usize> {
        let mut q = [0.0; 6];
        for i in 0..6 {
            let th = wrap(raw[i]);
            let (lo, hi) = self.ranges[i];
            let turn = 2.0 * PI;
            let k_lo = ((lo - th) / turn).ceil();
            let k_hi = ((hi - th) / turn).floor();
            if k_lo > k_hi {
                return Err(i);
            }
            let reference = near.map_or(0.0, |n| n[i]);
            let k = ((reference - th) / turn).round().clamp(k_lo, k_hi);
            q[i] = th + k * turn;
        }
        Ok(q)
    }
}

fn any_perpendicular(w: &Vector3<f64>) -> Vector3<f64> {
    let t = if w.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    w.cross(&t).normalize()
}

/// Closed-form inverse kinematics of a PUMA-class arm: [`SphericalWristIk::new`] then
/// [`SphericalWristIk::solve`]. Allocation-free.
pub fn closed_form(
    model: &ArmModel,
    target: &Isometry3<f64>,
    near: Option<&[f64]>,
) -> Result<IkSolutions, IkError> {
    SphericalWristIk::new(model)?.solve(target, near)
}
