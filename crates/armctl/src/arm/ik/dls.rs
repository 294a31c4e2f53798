//! Damped-least-squares inverse kinematics for any arm, from a starting guess: Gauss–Newton
//! steps on the flange pose error, damped where the error is large, with the joints held
//! inside their ranges by an active set.

use super::IkError;
use crate::arm::kinematics::{check_q, flange_pose_unchecked, jacobian_into, KinematicsError};
use crate::arm::model::ArmModel;
use crate::MAX_DOF;
use nalgebra::{Isometry3, Matrix6, Vector6};

/// Settings of the damped-least-squares solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DlsOptions {
    /// Most iterations before giving up.
    pub max_iterations: usize,
    /// Damping λ, in m (rad) of pose error: the step is `Jᵀ(JJᵀ + λ²I)⁻¹e`.
    pub damping: f64,
    /// Largest joint step per iteration (Euclidean norm over joints, rad or m).
    pub max_step: f64,
    /// Converged when the position error is below this, m.
    pub position_tolerance: f64,
    /// Converged when the orientation error is below this, rad.
    pub orientation_tolerance: f64,
}

impl Default for DlsOptions {
    fn default() -> Self {
        Self {
            max_iterations: 500,
            damping: 1e-2,
            max_step: 0.2,
            position_tolerance: 1e-10,
            orientation_tolerance: 1e-10,
        }
    }
}

/// What the damped-least-squares solver achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DlsReport {
    /// Iterations made.
    pub iterations: usize,
    /// Final flange position error, m.
    pub position_error: f64,
    /// Final flange orientation error, rad.
    pub orientation_error: f64,
}

/// Damped-least-squares inverse kinematics for any arm: starting from `q0` (rad or m, one per
/// joint), iterate `Δq = Jᵀ(JJᵀ + λ²I)⁻¹ e` on the flange pose error `e` (position m, then
/// rotation vector rad, base frame), keeping each iterate inside the joint ranges (an iterate
/// that leaves a range is put back on its bound; the answer is always within range). Writes the
/// solution into `out` (one entry per joint). Allocation-free. A start far from the answer may
/// not converge: the error then says how close it came.
pub fn dls(
    model: &ArmModel,
    target: &Isometry3<f64>,
    q0: &[f64],
    opts: &DlsOptions,
    out: &mut [f64],
) -> Result<DlsReport, IkError> {
    check_q(model, q0)?;
    let n = model.dof();
    if out.len() != n {
        return Err(KinematicsError::Length {
            what: "solution buffer",
            expected: n,
            got: out.len(),
        }
        .into());
    }
    if target
        .translation
        .vector
        .iter()
        .chain(target.rotation.coords.iter())
        .any(|v| !v.is_finite())
    {
        return Err(IkError::NonFiniteTarget);
    }
    out.copy_from_slice(q0);
    for (qi, j) in out.iter_mut().zip(model.joints()) {
        *qi = qi.clamp(j.min_position, j.max_position);
    }
    let mut cols = [[0.0; 6]; MAX_DOF];
    let lambda2 = opts.damping * opts.damping;
    let mut report = DlsReport {
        iterations: 0,
        position_error: f64::INFINITY,
        orientation_error: f64::INFINITY,
    };
    for it in 0..=opts.max_iterations {
        let pose = flange_pose_unchecked(model, out);
        let ep = target.translation.vector - pose.translation.vector;
        let er = (target.rotation * pose.rotation.inverse()).scaled_axis();
        report = DlsReport {
            iterations: it,
            position_error: ep.norm(),
            orientation_error: er.norm(),
        };
        if report.position_error < opts.position_tolerance
            && report.orientation_error < opts.orientation_tolerance
        {
            return Ok(report);
        }
        if it == opts.max_iterations {
            break;
        }
        jacobian_into(model, out, &mut cols)?;
        let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
        // Damping fades as the error shrinks, so the last steps are Gauss–Newton steps.
        let lam = lambda2 * e.norm().min(1.0) + 1e-14;
        // Active set: a joint on a bound whose step would push it out is held for this step
        // (its column dropped), so the others take up the error instead of the iterate sticking.
        let mut held = [false; MAX_DOF];
        let mut dq = [0.0; MAX_DOF];
        for _ in 0..=n {
            let mut jjt = Matrix6::<f64>::zeros();
            for (c, h) in cols[..n].iter().zip(&held) {
                if !h {
                    let v = Vector6::from_column_slice(c);
                    jjt += v * v.transpose();
                }
            }
            for k in 0..6 {
                jjt[(k, k)] += lam;
            }
            let Some(chol) = jjt.cholesky() else {
                break;
            };
            let y = chol.solve(&e);
            let mut newly_held = false;
            for i in 0..n {
                dq[i] = if held[i] {
                    0.0
                } else {
                    Vector6::from_column_slice(&cols[i]).dot(&y)
                };
                let j = &model.joints()[i];
                let pushes_out = (out[i] <= j.min_position && dq[i] < 0.0)
                    || (out[i] >= j.max_position && dq[i] > 0.0);
                if !held[i] && pushes_out {
                    held[i] = true;
                    newly_held = true;
                }
            }
            if !newly_held {
                break;
            }
        }
        let norm = dq[..n].iter().map(|d| d * d).sum::<f64>().sqrt();
        let scale = if norm > opts.max_step {
            opts.max_step / norm
        } else {
            1.0
        };
        for ((qi, d), j) in out.iter_mut().zip(&dq).zip(model.joints()) {
            *qi = (*qi + scale * d).clamp(j.min_position, j.max_position);
        }
    }
    Err(IkError::NotConverged {
        iterations: report.iterations,
        position_error: report.position_error,
        orientation_error: report.orientation_error,
    })
}
