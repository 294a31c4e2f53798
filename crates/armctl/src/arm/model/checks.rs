//! The checks a model passes: every joint's numbers, frames, poses, payload and gravity.

use super::inertia::check_inertia;
use super::*;

impl Joint {
    /// Check every number of this joint, reporting it as joint `index`: the link's mass
    /// properties physical (finite, mass ≥ 0, inertia symmetric and positive semi-definite, within the scale of arms: [`MAX_MASS`], [`MAX_COM_DISTANCE`], [`MAX_INERTIA`]),
    /// the placement finite, the range ordered and not NaN, the drive's parameters finite and
    /// non-negative (gear ratio positive, breakaway at least Coulomb, current limit and no-load
    /// speed positive or infinite).
    pub fn validate(&self, index: usize) -> Result<(), ModelError> {
        let j = self;
        let bad = |quantity: &'static str, value: f64, reason: &'static str| {
            ModelError::InvalidParameter {
                joint: index,
                name: j.name.clone(),
                quantity,
                value,
                reason,
            }
        };
        check_inertia(&j.link).map_err(|(q, v, r)| bad(q, v, r))?;
        check_pose(&j.placement).map_err(|(v, reason)| bad("placement", v, reason))?;
        if j.min_position.is_nan() || j.max_position.is_nan() {
            return Err(bad("position range", f64::NAN, "must not be NaN"));
        }
        if j.min_position > j.max_position {
            return Err(bad(
                "min_position",
                j.min_position,
                "must not exceed max_position",
            ));
        }
        let d = &j.drive;
        let nonneg: [(&'static str, f64); 10] = [
            ("gear_ratio", d.gear_ratio),
            ("rotor_inertia", d.rotor_inertia),
            ("viscous", d.viscous),
            ("coulomb_positive", d.coulomb_positive),
            ("coulomb_negative", d.coulomb_negative),
            ("stiction_positive", d.stiction_positive),
            ("stiction_negative", d.stiction_negative),
            ("torque_constant", d.torque_constant),
            ("brake_torque", d.brake_torque),
            ("backlash", d.backlash),
        ];
        for (q, v) in nonneg {
            if !v.is_finite() || v < 0.0 {
                return Err(bad(q, v, "must be finite and non-negative"));
            }
        }
        if d.gear_ratio == 0.0 {
            return Err(bad("gear_ratio", 0.0, "must be positive"));
        }
        if d.stiction_positive < d.coulomb_positive {
            return Err(bad(
                "stiction_positive",
                d.stiction_positive,
                "must be at least coulomb_positive",
            ));
        }
        if d.stiction_negative < d.coulomb_negative {
            return Err(bad(
                "stiction_negative",
                d.stiction_negative,
                "must be at least coulomb_negative",
            ));
        }
        if d.current_limit.is_nan() || d.current_limit <= 0.0 {
            return Err(bad(
                "current_limit",
                d.current_limit,
                "must be positive (infinite for none)",
            ));
        }
        if d.no_load_speed.is_nan() || d.no_load_speed <= 0.0 {
            return Err(bad(
                "no_load_speed",
                d.no_load_speed,
                "must be positive (infinite for none)",
            ));
        }
        if d.max_speed.is_nan() || d.max_speed <= 0.0 {
            return Err(bad(
                "max_speed",
                d.max_speed,
                "must be positive (infinite for none)",
            ));
        }
        Ok(())
    }
}

/// The first non-finite number of a transform, if any.
pub(super) fn check_frame(f: &Frame, dof: usize, others: &[Frame]) -> Result<(), ModelError> {
    let bad = |reason: String| ModelError::InvalidFrame {
        name: f.name.clone(),
        reason,
    };
    if f.name.is_empty() {
        return Err(bad("a frame needs a name".into()));
    }
    if others.iter().any(|o| o.name == f.name) {
        return Err(bad("another frame has this name".into()));
    }
    if let Some(j) = f.joint {
        if j >= dof {
            return Err(bad(format!(
                "it is fixed to joint {j}, but the arm has {dof} joints"
            )));
        }
    }
    check_pose(&f.placement).map_err(|(v, reason)| bad(format!("placement holds {v}: {reason}")))
}

/// A pose's numbers finite, its offset within [`MAX_COM_DISTANCE`] (m) on each axis: the value
/// at fault and why.
pub(super) fn check_pose(p: &Isometry3<f64>) -> Result<(), (f64, &'static str)> {
    if let Some(v) = p
        .translation
        .vector
        .iter()
        .chain(p.rotation.coords.iter())
        .find(|v| !v.is_finite())
    {
        return Err((*v, "must be finite"));
    }
    match p
        .translation
        .vector
        .iter()
        .find(|v| v.abs() > MAX_COM_DISTANCE)
    {
        Some(v) => Err((*v, "must lie within 100 m on each axis (the scale of arms)")),
        None => Ok(()),
    }
}

pub(super) fn check_payload(p: &Payload) -> Result<(), ModelError> {
    check_inertia(p).map_err(
        |(quantity, value, reason)| ModelError::InvalidArmParameter {
            part: "payload",
            quantity,
            value,
            reason,
        },
    )
}

pub(super) fn check_gravity(g: &Vector3<f64>) -> Result<(), ModelError> {
    match g.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(ModelError::InvalidArmParameter {
            part: "gravity",
            quantity: "gravity",
            value: *v,
            reason: "must be finite",
        }),
        None => Ok(()),
    }
}
