//! Limits and gains a controller takes from the arm model when it is not given them.
//!
//! * **Torque** — each drive's stall torque `K_t·I_max·G` (N·m).
//! * **Velocity** — half the drive's no-load speed (rad/s): there the back-EMF leaves half the
//!   stall torque for gravity, friction and acceleration; or the joint's rated top speed where
//!   the description gives a lower one ([`Drive::max_speed`](crate::arm::Drive), a URDF's
//!   `<limit velocity>`).
//! * **Acceleration** — from the nominal model's torque margin over gravity at the start pose
//!   (the first measurement): per joint, the torque left at the velocity limit,
//!   `m_i = τ_max·(1 − v_max/ω₀) − |g_i(q₀)| − τ_c − b·v_max`, is shared out so that the nominal
//!   arm, every joint accelerating at its limit at once in the worst combination of directions,
//!   needs `Σ_j |M_ij(q₀) + J_a δ_ij|·a_j ≤ margin·m_i` (the `acceleration_margin`, 0.8 by
//!   default, keeps a fifth for the servo's corrections). Each joint first gets
//!   `margin·m_i / (M_ii + J_a)`; all are then scaled by one factor until every row holds.
//!   A joint with no margin left (its drive cannot hold the arm there) is an error.
//!   [`AccelerationDefaults::PerMove`](crate::control::AccelerationDefaults) (the model-based
//!   scheme's) makes them per move and per direction instead ([`directional_accelerations`]):
//!   gravity hinders a joint one way and helps it the other, so the margins are
//!   `m_i^± = τ_max·(1 − v_max/ω₀) − τ_c − b·v_max ∓ g_i(q)`, each the least over the move's
//!   start, middle and target poses, and the rows must hold in the worst direction of the other
//!   joints.
//!
//! The nominal model is the arm as the controller was given it: its links and drives, and a
//! payload only if it was told of one.
//!
//! **Tuned gains** place the three closed-loop poles of each joint, modelled as its nominal
//! inertia `J = M_ii(q_home) + J_a` under PID, at `−ω` (a triple pole): `K_d = 3Jω`,
//! `K_p = 3Jω²`, `K_i = Jω³`; `q_home` is the zero pose held inside the ranges and `ω` is a
//! bandwidth chosen per built-in arm (see [`tuned_bandwidth`]). The **torque-scaled gains**
//! (the model-based scheme's, [`torque_scaled_gains`]) choose `ω` per joint from its drive's
//! torque and hold the integral low enough for the loop to stay stable with the
//! [`heaviest_payload`] the drives can hold.
//!
//! **The paper's gains** were 5, 3/16 and 8 for P, I and D in the VIC-ARM's machine units,
//! the two integrals being sums over 1 ms samples. A sum of samples of the velocity error is
//! `E₁/dt`, a double sum `E₂/dt²`, so in SI the same law reads
//! `u = c·(5·E₁/dt + (3/16)·E₂/dt² + 8·(v_d − v))`: `K_p/K_d = 5/(8·dt) = 625 s⁻¹` and
//! `K_i/K_d = 3/(128·dt²) = 23 437.5 s⁻²` at 1 ms. The scale `c` (torque per unit of the
//! paper's velocity signal) is not recoverable; the preset takes `K_d` from the tuned gains
//! and keeps the paper's ratios, at the controller's own `dt`.

use super::servo::JointGains;
use crate::arm::dynamics::{gravity, mass_matrix};
use crate::arm::{jacobian_into, ArmModel, JointKind};
use crate::MAX_DOF;

/// The bandwidth `ω` (rad/s) of the tuned gains for the arm named `name`: the built-in arms
/// have their own, any other arm gets 25 rad/s.
pub fn tuned_bandwidth(name: &str) -> f64 {
    match name {
        "vicarm" => 70.0,
        "puma560" | "puma560_modified" => 25.0,
        "stanford" => 20.0,
        _ => 25.0,
    }
}

/// The zero pose, held inside each joint's range.
pub(crate) fn home_pose(model: &ArmModel, out: &mut [f64]) {
    for (o, j) in out.iter_mut().zip(model.joints()) {
        *o = 0.0f64.clamp(j.min_position, j.max_position);
    }
}

/// Each joint's nominal inertia at the [`home_pose`] (the mass matrix's diagonal plus the
/// drive's armature), kg·m² (kg for a prismatic joint); entries past the joint count are 0.
pub(crate) fn home_inertia(
    model: &ArmModel,
) -> Result<[f64; MAX_DOF], crate::arm::dynamics::DynamicsError> {
    let n = model.dof();
    let mut q = [0.0; MAX_DOF];
    home_pose(model, &mut q[..n]);
    let mut m = [0.0; MAX_DOF * MAX_DOF];
    mass_matrix(model, &q[..n], &mut m[..n * n])?;
    Ok(core::array::from_fn(|i| {
        if i < n {
            m[i * n + i] + model.joints()[i].drive.armature()
        } else {
            0.0
        }
    }))
}

/// The triple pole at `−w` (rad/s) on the inertia `j` (kg·m²).
fn triple_pole(j: f64, w: f64) -> JointGains {
    JointGains {
        proportional: 3.0 * j * w * w,
        integral: j * w * w * w,
        derivative: 3.0 * j * w,
    }
}

/// Tuned gains for each joint of `model` (see the module doc), into `out` (one per joint).
pub fn tuned_gains(
    model: &ArmModel,
    out: &mut [JointGains],
) -> Result<(), crate::arm::dynamics::DynamicsError> {
    let inertia = home_inertia(model)?;
    let w = tuned_bandwidth(&model.name);
    for (o, &j) in out.iter_mut().zip(&inertia) {
        *o = triple_pole(j, w);
    }
    Ok(())
}

/// Position error (rad; m for a prismatic joint) at which [`torque_scaled_gains`] have the
/// proportional term ask for the drive's whole torque.
pub const FULL_TORQUE_ERROR: f64 = 0.1;

/// Largest bandwidth of [`torque_scaled_gains`], as a fraction of the control rate (`ω·dt`).
pub const MAX_BANDWIDTH_FRACTION: f64 = 0.15;

/// Margin of the torque-scaled gains' integral over the heaviest payload the drives can hold:
/// with it at the flange, each joint's PID keeps `K_d·K_p ≥ PAYLOAD_MARGIN·J_max·K_i`.
pub const PAYLOAD_MARGIN: f64 = 1.5;

/// The heaviest point payload at the flange that every drive can hold against gravity with the
/// lever it has at the zero pose, its weight acting across it, kg: the least over the joints of
/// `(τ_max − |g(q_home)|)/(|g|·r)`, `τ_max` from `max_torque` (N·m, one per joint), `r` the
/// distance (m) from the joint's axis to the flange at the zero pose (a prismatic joint's `r`
/// is 1; a joint with the flange on its axis does not bound it). Into `inertia` (kg·m², one
/// per joint on entry), each joint's inertia with that payload added as a point mass
/// (`J + m·r²`). `None`, and `inertia` untouched, where nothing bounds the mass (no gravity, or
/// the flange on every axis) or `max_torque` has fewer entries than the arm has joints.
pub fn heaviest_payload(
    model: &ArmModel,
    max_torque: &[f64],
    inertia: &mut [f64; MAX_DOF],
) -> Option<f64> {
    let n = model.dof();
    if max_torque.len() < n {
        return None;
    }
    let mut q = [0.0; MAX_DOF];
    home_pose(model, &mut q[..n]);
    let mut cols = [[0.0; 6]; MAX_DOF];
    // the zero pose held in the ranges is a valid pose of every model
    jacobian_into(model, &q[..n], &mut cols).ok()?;
    let mut g = [0.0; MAX_DOF];
    gravity(model, &q[..n], &mut g[..n]).ok()?;
    let g_acc = model.gravity().norm();
    let reach: [f64; MAX_DOF] = core::array::from_fn(|i| {
        if i >= n {
            0.0
        } else if model.joints()[i].kind == JointKind::Prismatic {
            1.0
        } else {
            (cols[i][0] * cols[i][0] + cols[i][1] * cols[i][1] + cols[i][2] * cols[i][2]).sqrt()
        }
    });
    let mass = (0..n)
        .filter(|&i| reach[i] > 1e-3)
        .map(|i| (max_torque[i] - g[i].abs()).max(0.0) / (g_acc * reach[i]))
        .fold(f64::INFINITY, f64::min);
    if !mass.is_finite() {
        return None;
    }
    for i in 0..n {
        inertia[i] += mass * reach[i] * reach[i];
    }
    Some(mass)
}

/// Gains scaled to each drive's torque (the model-based scheme's): the triple pole of
/// [`tuned_gains`] on the nominal inertia `J` (the zero pose's mass-matrix diagonal plus
/// armature), its bandwidth chosen per joint so that the proportional term asks for the drive's
/// whole torque `τ_max` at [`FULL_TORQUE_ERROR`] of error, `ω = √(τ_max/(3·J·e))`, held between
/// the arm's [`tuned_bandwidth`] and [`MAX_BANDWIDTH_FRACTION`]`/dt`. A light wrist behind a
/// strong drive gets a stiff servo: friction of a few per cent of its torque then holds it a
/// fraction of a milliradian off target, where gains from its inertia alone (which a URDF gives
/// without the rotor's) would leave it tens of milliradians off, or not move it at all.
///
/// The integral is then lowered where a payload could make the loop unstable: a PID on an
/// inertia `J'` is stable only while `K_d·K_p > J'·K_i` (Routh), which the triple pole meets
/// up to `J' = 9·J`; a payload the controller is not told of, on a joint whose own links are
/// light, passes that (on the Kinova's wrist, 0.9 of the benchmark's critical mass made the
/// hold oscillate by tens of milliradians). So `K_i ≤ K_d·K_p/(`[`PAYLOAD_MARGIN`]`·J_max)`,
/// `J_max` the joint's inertia with the [`heaviest_payload`] the drives can hold; joints a
/// payload barely loads keep the triple pole. Into `out` (one per joint); `max_torque` in N·m,
/// `dt` in s.
pub fn torque_scaled_gains(
    model: &ArmModel,
    max_torque: &[f64],
    dt: f64,
    out: &mut [JointGains],
) -> Result<(), crate::arm::dynamics::DynamicsError> {
    let inertia = home_inertia(model)?;
    // unbounded (no gravity), `loaded` stays the joints' own inertia, where the bound below
    // (six times the triple pole's integral) never binds
    let mut loaded = inertia;
    heaviest_payload(model, max_torque, &mut loaded);
    let low = tuned_bandwidth(&model.name);
    let high = (MAX_BANDWIDTH_FRACTION / dt).max(low);
    for (i, (o, &j)) in out.iter_mut().zip(&inertia).enumerate() {
        let w = if j > 0.0 {
            (max_torque[i] / (3.0 * j * FULL_TORQUE_ERROR))
                .sqrt()
                .clamp(low, high)
        } else {
            low
        };
        *o = triple_pole(j, w);
        if loaded[i] > 0.0 {
            o.integral = o
                .integral
                .min(o.derivative * o.proportional / (PAYLOAD_MARGIN * loaded[i]));
        }
    }
    Ok(())
}

/// The paper's ratios (see the module doc) at period `dt` (s), with the derivative gain of
/// `tuned`.
pub(crate) fn paper_gains(tuned: &JointGains, dt: f64) -> JointGains {
    let kd = tuned.derivative;
    JointGains {
        proportional: kd * 5.0 / (8.0 * dt),
        integral: kd * 3.0 / (128.0 * dt * dt),
        derivative: kd,
    }
}

/// Why the acceleration defaults could not be made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum MarginError {
    /// The joint's drive has no torque left at its velocity limit, N·m.
    NoMargin { joint: usize, margin: f64 },
    /// The dynamics refused the pose.
    Dynamics(crate::arm::dynamics::DynamicsError),
}

/// Default acceleration limits (rad/s²) at pose `q0` (rad), given the velocity and torque
/// limits, into `out` (see the module doc).
pub(crate) fn default_accelerations(
    model: &ArmModel,
    q0: &[f64],
    max_velocity: &[f64],
    max_torque: &[f64],
    margin_fraction: f64,
    out: &mut [f64],
) -> Result<(), MarginError> {
    let n = model.dof();
    let mut g = [0.0; MAX_DOF];
    gravity(model, q0, &mut g[..n]).map_err(MarginError::Dynamics)?;
    let mut m = [0.0; MAX_DOF * MAX_DOF];
    mass_matrix(model, q0, &mut m[..n * n]).map_err(MarginError::Dynamics)?;
    let mut margin = [0.0; MAX_DOF];
    for (i, jm) in model.joints().iter().enumerate() {
        let d = &jm.drive;
        let v = max_velocity[i];
        let emf = if d.no_load_speed.is_finite() {
            (1.0 - v / d.no_load_speed).max(0.0)
        } else {
            1.0
        };
        let coulomb = d.coulomb_link(true).max(d.coulomb_link(false));
        let left = max_torque[i] * emf - g[i].abs() - coulomb - d.viscous_link() * v;
        if !(left > 0.0) {
            return Err(MarginError::NoMargin {
                joint: i,
                margin: left,
            });
        }
        margin[i] = margin_fraction * left;
        m[i * n + i] += d.armature();
        out[i] = margin[i] / m[i * n + i];
    }
    // one common factor so that every row's worst case fits its margin
    let mut scale: f64 = 1.0;
    for i in 0..n {
        let need: f64 = (0..n).map(|j| m[i * n + j].abs() * out[j]).sum();
        if need > margin[i] {
            scale = scale.min(margin[i] / need);
        }
    }
    for o in out[..n].iter_mut() {
        *o *= scale;
    }
    Ok(())
}

/// Per-direction acceleration limits (rad/s², both positive: `up` the most the joint may
/// accelerate towards +, `down` towards −) that hold at every pose of `poses` (rad; a move's
/// start, middle and target), given the velocity and torque limits; see the module doc. A row
/// holds in each direction with the other joints accelerating at their larger limit in the
/// worst combination of signs; one common factor scales every joint until all rows hold.
pub(crate) fn directional_accelerations(
    model: &ArmModel,
    poses: &[&[f64]],
    max_velocity: &[f64],
    max_torque: &[f64],
    margin_fraction: f64,
    up: &mut [f64],
    down: &mut [f64],
) -> Result<(), MarginError> {
    let n = model.dof();
    // per pose: the margins each way and the mass matrix with the armature on its diagonal
    let mut m_up = [[0.0; MAX_DOF]; 3];
    let mut m_down = [[0.0; MAX_DOF]; 3];
    let mut masses = [[0.0; MAX_DOF * MAX_DOF]; 3];
    let count = poses.len().min(masses.len());
    for (k, q) in poses[..count].iter().enumerate() {
        let mut g = [0.0; MAX_DOF];
        gravity(model, q, &mut g[..n]).map_err(MarginError::Dynamics)?;
        let m = &mut masses[k];
        mass_matrix(model, q, &mut m[..n * n]).map_err(MarginError::Dynamics)?;
        for (i, jm) in model.joints().iter().enumerate() {
            let d = &jm.drive;
            let v = max_velocity[i];
            let emf = if d.no_load_speed.is_finite() {
                (1.0 - v / d.no_load_speed).max(0.0)
            } else {
                1.0
            };
            let coulomb = d.coulomb_link(true).max(d.coulomb_link(false));
            let left = max_torque[i] * emf - coulomb - d.viscous_link() * v;
            let (lu, ld) = (left - g[i], left + g[i]);
            if !(lu > 0.0 && ld > 0.0) {
                return Err(MarginError::NoMargin {
                    joint: i,
                    margin: lu.min(ld),
                });
            }
            m_up[k][i] = margin_fraction * lu;
            m_down[k][i] = margin_fraction * ld;
            m[i * n + i] += d.armature();
        }
    }
    // each joint alone: the least over the poses of its margin over its own inertia
    for i in 0..n {
        let (mut a_up, mut a_down) = (f64::INFINITY, f64::INFINITY);
        for k in 0..count {
            let own = masses[k][i * n + i];
            a_up = a_up.min(m_up[k][i] / own);
            a_down = a_down.min(m_down[k][i] / own);
        }
        up[i] = a_up;
        down[i] = a_down;
    }
    // one common factor: at every pose, row i's own term in each direction with every other
    // joint at its larger limit against it
    let mut scale: f64 = 1.0;
    for k in 0..count {
        let m = &masses[k];
        for i in 0..n {
            let others: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| m[i * n + j].abs() * up[j].max(down[j]))
                .sum();
            let own = m[i * n + i];
            for (a, margin) in [(up[i], m_up[k][i]), (down[i], m_down[k][i])] {
                let need = own * a + others;
                if need > margin {
                    scale = scale.min(margin / need);
                }
            }
        }
    }
    for (u, d) in up[..n].iter_mut().zip(down[..n].iter_mut()) {
        *u *= scale;
        *d *= scale;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The torque-scaled integral keeps the PID stable (Routh: `K_d·K_p ≥ margin·J_max·K_i`)
    /// with the heaviest payload the drives can hold at the flange, `J_max` taken from the mass
    /// matrix of the model carrying that payload as a point mass (an independent computation of
    /// `J + m·r²`); the drives do hold that payload at the zero pose; and on the seven-joint
    /// test arm the rule lowers some joint's integral below the triple pole while a joint it
    /// barely loads keeps it. Catches a reach taken from the Jacobian's angular rows, a mass
    /// bound that is not the least over the joints, a payload inertia left out or the rule not
    /// applied.
    #[test]
    fn the_integral_stays_stable_with_the_heaviest_payload_the_drives_hold() {
        let arm7 = ArmModel::from_urdf_str(include_str!("../../tests/data/arm7.urdf")).unwrap();
        let mut lowered_somewhere = false;
        for model in [ArmModel::vicarm(), ArmModel::puma560(), arm7] {
            let n = model.dof();
            let tmax: Vec<f64> = model
                .joints()
                .iter()
                .map(|j| j.drive.max_torque())
                .collect();
            let mut g = [JointGains {
                proportional: 0.0,
                integral: 0.0,
                derivative: 0.0,
            }; MAX_DOF];
            torque_scaled_gains(&model, &tmax, 1e-3, &mut g[..n]).unwrap();
            let mut loaded = home_inertia(&model).unwrap();
            let mass =
                heaviest_payload(&model, &tmax, &mut loaded).expect("gravity bounds the payload");
            assert!(mass > 0.0 && mass.is_finite(), "{}: {mass} kg", model.name);
            let mut carrying = model.clone();
            carrying
                .set_payload(crate::arm::Payload::from_components(
                    mass,
                    [0.0; 3],
                    [1e-12, 1e-12, 1e-12, 0.0, 0.0, 0.0],
                ))
                .unwrap();
            let mut q = [0.0; MAX_DOF];
            home_pose(&model, &mut q[..n]);
            let mut m = [0.0; MAX_DOF * MAX_DOF];
            mass_matrix(&carrying, &q[..n], &mut m[..n * n]).unwrap();
            let mut grav = [0.0; MAX_DOF];
            gravity(&carrying, &q[..n], &mut grav[..n]).unwrap();
            let own = home_inertia(&model).unwrap();
            for i in 0..n {
                let j_max = m[i * n + i] + model.joints()[i].drive.armature();
                assert!(
                    (j_max - loaded[i]).abs() <= 1e-9 * j_max + 1e-11,
                    "{} joint {i}: {j_max} against {}",
                    model.name,
                    loaded[i]
                );
                assert!(
                    g[i].derivative * g[i].proportional
                        >= PAYLOAD_MARGIN * j_max * g[i].integral * (1.0 - 1e-9),
                    "{} joint {i}: {:?}, J_max {j_max}, own {}, {mass} kg",
                    model.name,
                    g[i],
                    own[i]
                );
                assert!(
                    grav[i].abs() <= tmax[i] * (1.0 + 1e-12),
                    "{} joint {i}: {} N·m to hold {mass} kg",
                    model.name,
                    grav[i]
                );
                let triple = g[i].derivative.powi(3) / (27.0 * own[i] * own[i]);
                if g[i].integral < 0.99 * triple {
                    lowered_somewhere = true;
                } else {
                    assert!(
                        (g[i].integral - triple).abs() <= 1e-9 * triple,
                        "{} joint {i}: {:?}",
                        model.name,
                        g[i]
                    );
                }
            }
        }
        assert!(lowered_somewhere, "no joint's integral was lowered");
        let mut untouched = [1.0; MAX_DOF];
        assert_eq!(
            heaviest_payload(&ArmModel::vicarm(), &[10.0; 3], &mut untouched),
            None
        );
        assert_eq!(untouched, [1.0; MAX_DOF]);
    }

    /// The worst-case torque the defaults need stays within the margin, with equality on the
    /// binding row (catches a margin computed without gravity or without the coupling).
    #[test]
    fn accelerations_fit_the_margin_on_the_binding_row() {
        let model = ArmModel::vicarm();
        let n = model.dof();
        let q0 = [0.1, 0.8, -0.5, 0.0, 0.3, 0.0];
        let mut vmax = [0.0; 6];
        let mut tmax = [0.0; 6];
        for (i, j) in model.joints().iter().enumerate() {
            vmax[i] = 0.5 * j.drive.no_load_speed;
            tmax[i] = j.drive.max_torque();
        }
        let mut a = [0.0; 6];
        default_accelerations(&model, &q0, &vmax, &tmax, 0.8, &mut a).unwrap();
        let mut g = [0.0; 6];
        model.gravity_efforts(&q0, &mut g).unwrap();
        let mut m = [0.0; 36];
        model.mass_matrix(&q0, &mut m).unwrap();
        let mut tightest: f64 = 0.0;
        for (i, jm) in model.joints().iter().enumerate() {
            let d = &jm.drive;
            let left =
                tmax[i] * 0.5 - g[i].abs() - d.coulomb_link(true) - d.viscous_link() * vmax[i];
            let need: f64 = (0..n)
                .map(|j| (m[i * n + j] + if i == j { d.armature() } else { 0.0 }).abs() * a[j])
                .sum();
            assert!(
                need <= 0.8 * left * (1.0 + 1e-12),
                "joint {i}: {need} > {}",
                0.8 * left
            );
            tightest = tightest.max(need / (0.8 * left));
            assert!(a[i] > 0.0);
        }
        assert!((tightest - 1.0).abs() < 1e-12, "{tightest}");
    }

    /// A drive too weak to hold its limb is refused, naming the joint.
    #[test]
    fn no_margin_is_an_error() {
        let model = ArmModel::vicarm();
        let mut tmax = [0.0; 6];
        let mut vmax = [0.0; 6];
        for (i, j) in model.joints().iter().enumerate() {
            vmax[i] = 0.5 * j.drive.no_load_speed;
            tmax[i] = j.drive.max_torque();
        }
        tmax[1] = 1.0; // the shoulder, against the arm's weight
        let mut a = [0.0; 6];
        let e = default_accelerations(
            &model,
            &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            &vmax,
            &tmax,
            0.8,
            &mut a,
        )
        .unwrap_err();
        assert!(matches!(e, MarginError::NoMargin { joint: 1, .. }), "{e:?}");
    }

    /// The paper preset keeps its ratios at 1 ms: 5 : 3/16 : 8 on sums of samples.
    #[test]
    fn paper_ratios() {
        let g = paper_gains(
            &JointGains {
                proportional: 1.0,
                integral: 1.0,
                derivative: 8.0,
            },
            1e-3,
        );
        let dt = 1e-3;
        // back to the paper's units: P per sum of samples, I per double sum
        let (p, i, d) = (g.proportional * dt, g.integral * dt * dt, g.derivative);
        assert!((p / d - 5.0 / 8.0).abs() < 1e-12);
        assert!((i / d - (3.0 / 16.0) / 8.0).abs() < 1e-12);
    }

    /// The per-direction limits at one pose against their rule worked out here: each joint's
    /// two limits stand in the ratio of its two margins `(m − g)/(m + g)` (one common factor
    /// scales both), every row holds each way with the other joints at their larger limit
    /// against it, and one row is tight; with a second pose the limits are no larger (catches a
    /// factor applied per direction, the coupling left out, a pose ignored).
    #[test]
    fn directional_limits_follow_the_margins_each_way() {
        let arm = ArmModel::puma560();
        let n = arm.dof();
        let q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];
        let vmax: Vec<f64> = arm
            .joints()
            .iter()
            .map(|j| j.drive.default_speed_limit())
            .collect();
        let tmax: Vec<f64> = arm.joints().iter().map(|j| j.drive.max_torque()).collect();
        let (mut up, mut down) = ([0.0; 6], [0.0; 6]);
        directional_accelerations(&arm, &[&q0], &vmax, &tmax, 0.8, &mut up, &mut down).unwrap();
        let mut g = [0.0; 6];
        gravity(&arm, &q0, &mut g).unwrap();
        let mut m = [0.0; 36];
        mass_matrix(&arm, &q0, &mut m).unwrap();
        let mut tight: f64 = 0.0;
        for (i, j) in arm.joints().iter().enumerate() {
            let d = &j.drive;
            let emf = if d.no_load_speed.is_finite() {
                1.0 - vmax[i] / d.no_load_speed
            } else {
                1.0
            };
            let left = tmax[i] * emf
                - d.coulomb_link(true).max(d.coulomb_link(false))
                - d.viscous_link() * vmax[i];
            let (mu, md) = (0.8 * (left - g[i]), 0.8 * (left + g[i]));
            assert!(
                (up[i] / down[i] - mu / md).abs() < 1e-12 * (mu / md),
                "joint {i}"
            );
            m[i * n + i] += d.armature();
            let others: f64 = (0..n)
                .filter(|&k| k != i)
                .map(|k| m[i * n + k].abs() * up[k].max(down[k]))
                .sum();
            for (a, margin) in [(up[i], mu), (down[i], md)] {
                let need = m[i * n + i] * a + others;
                assert!(
                    need <= margin * (1.0 + 1e-12),
                    "joint {i}: {need} > {margin}"
                );
                tight = tight.max(need / margin);
            }
        }
        assert!((tight - 1.0).abs() < 1e-9, "{tight}");
        // a second pose where the shoulder carries more gravity than at q0
        let shoulder = |q: &[f64; 6]| {
            let mut g = [0.0; 6];
            gravity(&arm, q, &mut g).unwrap();
            g[1].abs()
        };
        let q1 = [
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, -1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, -1.5, 0.0, 0.0, 0.0],
        ]
        .into_iter()
        .max_by(|a, b| shoulder(a).total_cmp(&shoulder(b)))
        .unwrap();
        assert!(
            shoulder(&q1) > 1.2 * shoulder(&q0),
            "{} {}",
            shoulder(&q1),
            shoulder(&q0)
        );
        let (mut up2, mut down2) = ([0.0; 6], [0.0; 6]);
        directional_accelerations(&arm, &[&q0, &q1], &vmax, &tmax, 0.8, &mut up2, &mut down2)
            .unwrap();
        for i in 0..n {
            assert!(
                up2[i] <= up[i] * (1.0 + 1e-12) && down2[i] <= down[i] * (1.0 + 1e-12),
                "joint {i}"
            );
        }
        assert!(
            (0..n).any(|i| up2[i] < 0.99 * up[i] || down2[i] < 0.99 * down[i]),
            "the second pose changed nothing"
        );
    }
}
