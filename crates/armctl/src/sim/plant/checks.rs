//! The configuration's checks: every setting finite and in range, the drag and the contacts
//! stable at the sub-step.

use super::*;

pub(super) fn invalid(
    joint: Option<usize>,
    quantity: &'static str,
    value: f64,
    reason: &'static str,
) -> SimError {
    SimError::InvalidConfig(crate::InvalidSetting {
        joint,
        quantity,
        value,
        reason,
    })
}

pub(super) fn validate_config(c: &PlantConfig) -> Result<(), SimError> {
    if !(c.dt.is_finite() && c.dt > 0.0) {
        return Err(invalid(None, "dt", c.dt, "must be finite and positive"));
    }
    for (q, v) in [
        ("substeps", c.substeps),
        ("backlash_substeps", c.backlash_substeps),
    ] {
        if v == 0 || v > MAX_SUBSTEPS {
            return Err(invalid(
                None,
                q,
                v as f64,
                "must be between 1 and MAX_SUBSTEPS",
            ));
        }
    }
    if !(c.backlash_frequency.is_finite() && c.backlash_frequency > 0.0) {
        return Err(invalid(
            None,
            "backlash_frequency",
            c.backlash_frequency,
            "must be finite and positive",
        ));
    }
    if !(c.backlash_damping_ratio.is_finite() && c.backlash_damping_ratio >= 0.0) {
        return Err(invalid(
            None,
            "backlash_damping_ratio",
            c.backlash_damping_ratio,
            "must be finite and non-negative",
        ));
    }
    if !(c.end_stop_frequency.is_finite() && c.end_stop_frequency > 0.0) {
        return Err(invalid(
            None,
            "end_stop_frequency",
            c.end_stop_frequency,
            "must be finite and positive",
        ));
    }
    if !(c.end_stop_damping_ratio.is_finite() && c.end_stop_damping_ratio >= 0.0) {
        return Err(invalid(
            None,
            "end_stop_damping_ratio",
            c.end_stop_damping_ratio,
            "must be finite and non-negative",
        ));
    }
    if let Some(t) = c.brake_release_threshold {
        if !(t.is_finite() && t >= 0.0) {
            return Err(invalid(
                None,
                "brake_release_threshold",
                t,
                "must be finite and non-negative",
            ));
        }
    }
    if let Some(tank) = &c.medium {
        tank.validate()
            .map_err(|(q, v, r)| invalid(None, q, v, r))?;
    }
    let s = &c.sensors;
    if !(s.velocity_noise.is_finite() && s.velocity_noise >= 0.0) {
        return Err(invalid(
            None,
            "velocity_noise",
            s.velocity_noise,
            "must be finite and non-negative",
        ));
    }
    if !(s.velocity_noise_floor.is_finite() && s.velocity_noise_floor >= 0.0) {
        return Err(invalid(
            None,
            "velocity_noise_floor",
            s.velocity_noise_floor,
            "must be finite and non-negative",
        ));
    }
    if s.encoder_counts == Some(0) {
        return Err(invalid(
            None,
            "encoder_counts",
            0.0,
            "must be positive (None for an exact reading)",
        ));
    }
    if s.delay_ticks > MAX_DELAY_TICKS {
        return Err(invalid(
            None,
            "delay_ticks",
            s.delay_ticks as f64,
            "must not exceed MAX_DELAY_TICKS",
        ));
    }
    Ok(())
}

/// Whether the water's drag `D` (N·m·s/rad), held explicitly over the period `dt` (s) against
/// the inertia whose inverse is `minv`, is stable. Held over the period, the drag is an explicit
/// Euler step of `q̈ = −M⁻¹D·q̇`, stable while `dt·λ_max(M⁻¹D) < 2` (`M⁻¹D` is similar to a
/// symmetric semi-definite matrix: its eigenvalues are real and non-negative); half a margin is
/// asked, `dt·λ_max ≤ 1.5`. Cheap first: the trace bounds `λ_max` from above; only past it is
/// `λ_max` found by power iteration. Past the bound the held drag overshoots and the velocities
/// grow tick on tick (a linear drag of 300 N·s/m on the VIC-ARM reached 1.8e3 rad/s; 3.3e5
/// N·s/m made the dynamics NaN on the first step): refused, naming the joint that moves most in
/// the fastest mode.
pub(super) fn drag_stable(minv: &Mat, drag: &Mat, n: usize, dt: f64) -> Result<(), SimError> {
    const LIMIT: f64 = 1.5;
    let mut a = [0.0; MAX_DOF * MAX_DOF];
    let mut trace = 0.0;
    for i in 0..n {
        for j in 0..n {
            let mut p = 0.0;
            for k in 0..n {
                p += minv[ix(i, k)] * drag[ix(k, j)];
            }
            a[i * MAX_DOF + j] = p;
        }
        trace += a[i * MAX_DOF + i];
    }
    if dt * trace <= LIMIT {
        return Ok(());
    }
    // the largest eigenvalue, by power iteration from the all-ones vector
    let mut x = [1.0; MAX_DOF];
    let mut lambda = 0.0;
    for _ in 0..100 {
        let mut y = [0.0; MAX_DOF];
        let mut norm = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                y[i] += a[i * MAX_DOF + j] * x[j];
            }
            norm = norm.max(y[i].abs());
        }
        if !(norm > 0.0) || !norm.is_finite() {
            lambda = norm;
            break;
        }
        for i in 0..n {
            x[i] = y[i] / norm;
        }
        lambda = norm;
    }
    let ratio = dt * lambda;
    if !(ratio <= LIMIT) {
        let joint = (0..n)
            .max_by(|&p, &q| x[p].abs().total_cmp(&x[q].abs()))
            .unwrap_or(0);
        return Err(SimError::DragTooStiff { joint, ratio });
    }
    Ok(())
}

/// Whether a contact of natural frequency `ω` and damping ratio `zeta`, integrated by
/// semi-implicit Euler at the sub-step `h` (`wh = ω·h`), keeps half of each stability margin.
/// The recursion of `ẍ = −ω²x − 2ζω·ẋ` (velocity first, then position) has the characteristic
/// polynomial `λ² − (2 − a − b)·λ + (1 − b)`, `a = (ωh)²`, `b = 2ζωh`; by Jury's test it is
/// stable while `a + 2b < 4` and `b < 2`, i.e. `(ωh)² + 4ζωh < 4` and `ζωh < 1`; asked here:
/// within 2 and 0.5. The margin covers a contact whose mode is stiffer than its own `ω`: the
/// gear contact's link share, or two coupled joints in their stops at once (both terms scale by
/// at most 2).
pub(super) fn contact_keeps_half_margin(wh: f64, zeta: f64) -> bool {
    wh * wh + 4.0 * zeta * wh <= 2.0 && zeta * wh <= 0.5
}
