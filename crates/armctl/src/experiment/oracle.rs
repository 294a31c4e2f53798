//! What the true arm could do: the yardsticks the controllers are measured against, computed
//! with everything the plant knows and no controller may (the payload above all).
//!
//! * [`required_torque`] — the torque the drives must deliver for a motion `(q, q̇, q̈)` of the
//!   true arm: rigid-body inverse dynamics with the payload, plus rotor inertia `J_a·q̈`,
//!   viscous `b·q̇` and Coulomb friction (opposing the velocity; at rest, opposing the
//!   acceleration at the breakaway level), each as the plant's configuration switches them,
//!   and the water's drag where the configuration has a tank. Backlash is taken as closed (the
//!   teeth in contact).
//! * [`is_feasible`] — whether a plan, time-scaled by `k`, asks no drive for more than it can
//!   give: `|τ| ≤ τ_max`, and in the direction of motion `τ ≤ τ_max·(1 − |ω|/ω₀)` (back-EMF),
//!   sampled every control period.
//! * [`oracle_time_scale`] — the smallest `k ≥ 1` that makes a plan feasible: the oracle time
//!   is `k` times its duration.
//! * [`critical_payload`] — `m_crit`, the smallest payload mass (of a given shape, at the
//!   flange) that makes a plan infeasible for the true arm; payloads are then spoken of as
//!   `λ = m / m_crit`.

use crate::arm::dynamics::inverse_dynamics;
use crate::arm::{ArmModel, Payload};
use crate::plan::{AnyDofTrajectory, JointState};
use crate::sim::PlantConfig;
use crate::MAX_DOF;

/// The torque (N·m) the drives of `model` (the true arm, payload included) must deliver for
/// positions `q` (rad), velocities `qd` (rad/s) and accelerations `qdd` (rad/s²), into `out`.
pub fn required_torque(
    model: &ArmModel,
    config: &PlantConfig,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    out: &mut [f64],
) -> Result<(), crate::arm::dynamics::DynamicsError> {
    inverse_dynamics(model, q, qd, qdd, out)?;
    if let Some(tank) = &config.medium {
        let mut drag = [0.0; MAX_DOF];
        let n = model.dof();
        // finite inputs were checked by the inverse dynamics; the kinematics cannot fail then
        if tank.drag_efforts(model, q, qd, &mut drag[..n]).is_ok() {
            for i in 0..n {
                out[i] -= drag[i];
            }
        }
    }
    for (i, j) in model.joints().iter().enumerate() {
        let d = &j.drive;
        if config.armature {
            out[i] += d.armature() * qdd[i];
        }
        if config.viscous {
            out[i] += d.viscous_link() * qd[i];
        }
        if config.coulomb {
            out[i] += if qd[i] > 0.0 {
                d.coulomb_link(true)
            } else if qd[i] < 0.0 {
                -d.coulomb_link(false)
            } else if qdd[i] > 0.0 {
                if config.stiction {
                    d.stiction_link(true)
                } else {
                    d.coulomb_link(true)
                }
            } else if qdd[i] < 0.0 {
                -(if config.stiction {
                    d.stiction_link(false)
                } else {
                    d.coulomb_link(false)
                })
            } else {
                0.0
            };
        }
    }
    Ok(())
}

/// Whether drive `joint` of `model` can deliver `tau` (N·m) while turning at `w` (rad/s).
pub fn drive_can_deliver(
    model: &ArmModel,
    config: &PlantConfig,
    joint: usize,
    tau: f64,
    w: f64,
) -> bool {
    if !config.current_limit {
        return true;
    }
    let d = &model.joints()[joint].drive;
    let tmax = d.max_torque();
    let mut limit = tmax;
    if config.back_emf && d.no_load_speed.is_finite() && tau * w > 0.0 {
        limit = tmax * (1.0 - w.abs() / d.no_load_speed).max(0.0);
    }
    tau.abs() <= limit
}

/// Whether `plan`, slowed down uniformly by `k ≥ 1` (its state at time `t` is the plan's at
/// `t/k`, velocities divided by `k`, accelerations by `k²`), asks no drive of the true arm
/// `model` for more than it can give, checked every `dt` seconds and at the end.
pub fn is_feasible(
    model: &ArmModel,
    config: &PlantConfig,
    plan: &AnyDofTrajectory,
    k: f64,
    dt: f64,
) -> bool {
    let n = plan.dof();
    let total = plan.duration() * k;
    let steps = (total / dt).ceil() as usize;
    let mut st = [JointState::default(); MAX_DOF];
    let mut tau = [0.0; MAX_DOF];
    for s in 0..=steps {
        let t = (s as f64 * dt).min(total);
        plan.at_into(t / k, &mut st[..n]);
        let q: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].position);
        let qd: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].velocity / k);
        let qdd: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].acceleration / (k * k));
        if required_torque(model, config, &q[..n], &qd[..n], &qdd[..n], &mut tau[..n]).is_err() {
            return false;
        }
        for i in 0..n {
            if !drive_can_deliver(model, config, i, tau[i], qd[i]) {
                return false;
            }
        }
    }
    true
}

/// The smallest uniform slow-down `k ≥ 1` (to a relative 1e-4) that makes `plan` feasible for
/// the true arm; `None` if not even `k = 1000` does (the arm cannot hold the load).
pub fn oracle_time_scale(
    model: &ArmModel,
    config: &PlantConfig,
    plan: &AnyDofTrajectory,
    dt: f64,
) -> Option<f64> {
    if is_feasible(model, config, plan, 1.0, dt) {
        return Some(1.0);
    }
    let (mut lo, mut hi) = (1.0, 2.0);
    while !is_feasible(model, config, plan, hi, dt) {
        lo = hi;
        hi *= 2.0;
        if hi > 1000.0 {
            return None;
        }
    }
    while hi - lo > 1e-4 * lo {
        let mid = 0.5 * (lo + hi);
        if is_feasible(model, config, plan, mid, dt) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// `m_crit`: the smallest mass (kg, to a relative 1e-4) of a payload shaped like `shape` (its
/// centre of mass, m, and its inertia per kg of mass, kg·m²/kg, in the flange frame) that makes
/// `plan` infeasible for `model` (the true arm without that payload). `None` when even
/// `max_mass` kg leaves it feasible. `Some(0.0)` when the plan is infeasible already.
pub fn critical_payload(
    model: &ArmModel,
    config: &PlantConfig,
    plan: &AnyDofTrajectory,
    shape: &Payload,
    max_mass: f64,
    dt: f64,
) -> Option<f64> {
    let mut m = model.clone();
    let mut feasible_with = |mass: f64| {
        let p = Payload {
            mass,
            com: shape.com,
            inertia: shape.inertia * mass,
        };
        m.set_payload(p).is_ok() && is_feasible(&m, config, plan, 1.0, dt)
    };
    if !feasible_with(0.0) {
        return Some(0.0);
    }
    if feasible_with(max_mass) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, max_mass);
    while hi - lo > 1e-4 * hi {
        let mid = 0.5 * (lo + hi);
        if feasible_with(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::dynamics::forward_dynamics;
    use crate::plan::{plan_any_dof, AnyDofProblem, PlanOptions};

    /// The required torque of the rigid arm alone is what forward dynamics turns back into the
    /// same accelerations (catches a sign or a term of the drive added twice).
    #[test]
    fn required_torque_inverts_forward_dynamics() {
        let model = ArmModel::puma560().rigid_body_only();
        let cfg = PlantConfig::rigid_body();
        let q = [0.1, -0.4, 0.3, 0.2, -0.5, 0.7];
        let qd = [0.3, -0.2, 0.1, 0.5, 0.0, -0.4];
        let qdd = [1.0, -2.0, 0.5, 0.0, 3.0, -1.0];
        let mut tau = [0.0; 6];
        required_torque(&model, &cfg, &q, &qd, &qdd, &mut tau).unwrap();
        let mut back = [0.0; 6];
        forward_dynamics(&model, &q, &qd, &tau, &mut back).unwrap();
        for i in 0..6 {
            assert!(
                (back[i] - qdd[i]).abs() < 1e-9,
                "{i}: {} vs {}",
                back[i],
                qdd[i]
            );
        }
    }

    /// Slowing a rest-to-rest plan by k divides its acceleration torques by k²: a plan that
    /// needs twice the margin needs about √2 (catches velocities or accelerations not scaled).
    #[test]
    fn time_scale_and_critical_payload_bracket_the_limit() {
        let model = ArmModel::vicarm();
        let cfg = PlantConfig::default();
        let mut pr = AnyDofProblem::new(6);
        pr.position[..6].copy_from_slice(&[0.0, 0.3, -0.4, 0.0, 0.0, 0.0]);
        pr.target_position = pr.position;
        for i in 0..3 {
            pr.target_position[i] += 0.17;
        }
        pr.max_velocity[..6].copy_from_slice(&[0.75; 6]);
        pr.max_acceleration[..6].copy_from_slice(&[6.0, 2.4, 8.0, 40.0, 40.0, 20.0]);
        let plan = plan_any_dof(&pr, &PlanOptions::default()).unwrap();
        let shape = Payload {
            mass: 1.0,
            com: nalgebra::Vector3::zeros(),
            inertia: nalgebra::Matrix3::identity() * 1e-4,
        };
        let m = critical_payload(&model, &cfg, &plan, &shape, 50.0, 1e-3)
            .expect("some payload is too heavy");
        assert!(m > 0.0);
        let mut heavy = model.clone();
        heavy
            .set_payload(Payload {
                mass: 1.05 * m,
                com: shape.com,
                inertia: shape.inertia * 1.05 * m,
            })
            .unwrap();
        let mut light = model.clone();
        light
            .set_payload(Payload {
                mass: 0.95 * m,
                com: shape.com,
                inertia: shape.inertia * 0.95 * m,
            })
            .unwrap();
        assert!(is_feasible(&light, &cfg, &plan, 1.0, 1e-3));
        assert!(!is_feasible(&heavy, &cfg, &plan, 1.0, 1e-3));
        let k = oracle_time_scale(&heavy, &cfg, &plan, 1e-3).unwrap();
        assert!(k > 1.0);
        assert!(is_feasible(&heavy, &cfg, &plan, k, 1e-3));
        assert!(!is_feasible(&heavy, &cfg, &plan, k / (1.0 + 1e-3), 1e-3));
    }
}
