//! Inverse kinematics: joint positions that put the flange at a given pose.
//!
//! [`solve`] is the entry for any arm: it uses the closed form where the arm qualifies and damped
//! least squares otherwise. The two solvers, each in its own file:
//!
//! * [`SphericalWristIk`] (`spherical_wrist.rs`), closed form, for six-revolute arms of the PUMA
//!   class (the paper's "three arm joints and three hand joints, solved in two parts"). It
//!   returns every solution, up to eight, each labelled by its [`Configuration`].
//!   Allocation-free (an error naming a joint allocates its name). Which arms qualify, the
//!   labels, singularities and wrap-around are in its documentation.
//! * [`dls`] (`dls.rs`), damped least squares, for any arm (the Stanford arm with its prismatic
//!   joint, arms without a spherical wrist such as a UR5-like URDF arm), from a starting guess;
//!   one solution, the one its iteration finds. Allocation-free.

mod dls;
mod spherical_wrist;

pub use dls::{dls, DlsOptions, DlsReport};
pub use spherical_wrist::{closed_form, SphericalWristIk};

use super::kinematics::KinematicsError;
use super::model::ArmModel;
use crate::signals::JointVector;
use crate::MAX_DOF;
use nalgebra::{Isometry3, UnitQuaternion};
use std::fmt;

/// Why an inverse-kinematics request has no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The pose is beyond the arm's reach.
    #[error(
        "pose out of reach: the wrist centre is {distance:.6} m outside the workspace ({reason})"
    )]
    Unreachable {
        /// How far the wrist centre is from the nearest point it could reach, m.
        distance: f64,
        /// Which limit it breaks.
        reason: &'static str,
    },
    /// Solutions exist but every one has a joint outside its range.
    #[error("the pose is reachable only with joint {joint} ({name}) outside its range")]
    OutOfRange {
        /// Index (0-based) of the joint out of range in the last solution rejected.
        joint: usize,
        /// The joint's name, as the model gives it.
        name: String,
    },
    /// The closed form does not apply to this arm.
    #[error("closed-form IK does not apply: {0}")]
    NotApplicable(&'static str),
    /// The iterative solver stopped before reaching the tolerance.
    #[error("DLS IK did not converge in {iterations} iterations: position error {position_error:.3e} m, orientation error {orientation_error:.3e} rad")]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// Remaining flange position error, m.
        position_error: f64,
        /// Remaining flange orientation error, rad.
        orientation_error: f64,
    },
    /// A bad argument (wrong length, non-finite value).
    #[error(transparent)]
    Argument(#[from] KinematicsError),
    /// The target pose has a non-finite entry.
    #[error("the target pose is not finite")]
    NonFiniteTarget,
}

/// Which side of axis 1 the wrist centre is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shoulder {
    /// The wrist centre is on the side opposite to `axis1 × axis2`.
    Left,
    /// The wrist centre is on the side `axis1 × axis2` points to.
    Right,
}

/// Whether the elbow is above or below the shoulder–wrist line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    /// Above.
    Up,
    /// Below.
    Down,
}

/// Which of the two wrist solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wrist {
    /// `(axis4 × axis6) · axis5 ≥ 0` (PUMA-like: `q5 ≥ 0`).
    NotFlipped,
    /// `(axis4 × axis6) · axis5 < 0`.
    Flipped,
}

/// The configuration a closed-form solution belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Configuration {
    /// Shoulder left or right.
    pub shoulder: Shoulder,
    /// Elbow up or down.
    pub elbow: Elbow,
    /// Wrist flipped or not.
    pub wrist: Wrist,
}

impl fmt::Display for Configuration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self.shoulder {
            Shoulder::Left => "left",
            Shoulder::Right => "right",
        };
        let e = match self.elbow {
            Elbow::Up => "up",
            Elbow::Down => "down",
        };
        let w = match self.wrist {
            Wrist::NotFlipped => "noflip",
            Wrist::Flipped => "flip",
        };
        write!(f, "{s}-{e}-{w}")
    }
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Joint positions, rad (m for a prismatic joint), one per joint of the arm.
    pub q: JointVector,
    /// Its configuration, for a closed-form solution; `None` for one found by [`dls`], which
    /// does not label what it finds.
    pub config: Option<Configuration>,
}

impl fmt::Display for IkSolution {
    /// The configuration's label (`right-up-noflip`, …), or `dls` for an iterative solution.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.config {
            Some(c) => c.fmt(f),
            None => f.write_str("dls"),
        }
    }
}

/// Up to eight solutions, in a fixed-capacity array (no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolutions {
    len: usize,
    items: [IkSolution; 8],
}

impl IkSolutions {
    const EMPTY: IkSolution = IkSolution {
        q: JointVector::from_array([0.0]),
        config: None,
    };

    pub(crate) fn new() -> Self {
        Self {
            len: 0,
            items: [Self::EMPTY; 8],
        }
    }

    /// Add `s` unless one within 1e-9 (joint-space distance) is there already or all eight
    /// places are taken.
    pub(crate) fn push_unique(&mut self, s: IkSolution) {
        if self.iter().any(|o| distance(&o.q, &s.q) < 1e-9) || self.len == self.items.len() {
            return;
        }
        self.items[self.len] = s;
        self.len += 1;
    }

    /// Sort the solutions by joint-space distance to `near`, the nearest first.
    pub(crate) fn sort_nearest(&mut self, near: &[f64]) {
        self.items[..self.len]
            .sort_by(|a, b| distance(&a.q, near).total_cmp(&distance(&b.q, near)));
    }

    /// The solutions found.
    pub fn as_slice(&self) -> &[IkSolution] {
        &self.items[..self.len]
    }

    /// Number of solutions (1 to 8).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none (never true for a value returned by a solver).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The solutions, in order.
    pub fn iter(&self) -> std::slice::Iter<'_, IkSolution> {
        self.as_slice().iter()
    }

    /// The solution nearest `q` (rad, m) in joint-space Euclidean distance, if any; `None` also
    /// when `q` does not have one entry per joint.
    pub fn nearest(&self, q: &[f64]) -> Option<&IkSolution> {
        self.iter()
            .filter(|s| s.q.dof() == q.len())
            .min_by(|a, b| distance(&a.q, q).total_cmp(&distance(&b.q, q)))
    }

    /// The closed-form solution with the given configuration, if it was found (and in range).
    pub fn with_config(&self, config: Configuration) -> Option<&IkSolution> {
        self.iter().find(|s| s.config == Some(config))
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Inverse kinematics for any arm: joint positions (rad, m) that put the flange at `target`
/// (base frame; m, rad), within the joint ranges.
///
/// * Where the closed form applies ([`SphericalWristIk::new`] accepts the arm), every solution
///   it finds (up to eight, labelled), sorted nearest `near` first when `near` is given.
/// * Otherwise [`dls`] with [`DlsOptions::default`], from `near` when given, else from the
///   middle of each joint's range (0 clamped into the range where a bound is infinite): one
///   solution, unlabelled. A start far from the answer may not converge
///   ([`IkError::NotConverged`] says how close it came); give a `near` close to it.
///
/// `near` has one entry per joint, finite. Allocation-free (an error naming a joint allocates
/// its name).
pub fn solve(
    model: &ArmModel,
    target: &Isometry3<f64>,
    near: Option<&[f64]>,
) -> Result<IkSolutions, IkError> {
    match SphericalWristIk::new(model) {
        Ok(closed) => return closed.solve(target, near),
        Err(IkError::NotApplicable(_)) => {}
        Err(e) => return Err(e),
    }
    let n = model.dof();
    let mut start = [0.0; MAX_DOF];
    match near {
        Some(q) => {
            if q.len() != n {
                return Err(KinematicsError::Length {
                    what: "near",
                    expected: n,
                    got: q.len(),
                }
                .into());
            }
            start[..n].copy_from_slice(q);
        }
        None => {
            for (s, j) in start.iter_mut().zip(model.joints()) {
                *s = if j.min_position.is_finite() && j.max_position.is_finite() {
                    0.5 * (j.min_position + j.max_position)
                } else {
                    0.0f64.clamp(j.min_position, j.max_position)
                };
            }
        }
    }
    let mut q = [0.0; MAX_DOF];
    dls(
        model,
        target,
        &start[..n],
        &DlsOptions::default(),
        &mut q[..n],
    )?;
    let q = JointVector::from_slice(&q[..n]).map_err(|_| KinematicsError::Length {
        what: "joint positions",
        expected: MAX_DOF,
        got: n,
    })?;
    let mut out = IkSolutions::new();
    out.push_unique(IkSolution { q, config: None });
    Ok(out)
}

/// The rotation between two orientations, rad (for tests and callers checking a result).
pub fn orientation_error(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b)
}
