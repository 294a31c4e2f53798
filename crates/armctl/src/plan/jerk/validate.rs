//! One joint's third-order inputs checked: the typed error of the first test it fails.

use super::*;

/// Checks one joint's inputs; the typed error of the first test it fails.
pub(super) fn validate(i: usize, x: &Joint3, reject_illogical: bool) -> Result<(), PlanError> {
    let l = &x.lim;
    for (q, v) in [
        ("position", x.p0),
        ("velocity", x.v0),
        ("acceleration", x.a0),
        ("target_position", x.pf),
        ("target_velocity", x.vf),
        ("target_acceleration", x.af),
        ("max_velocity", l.vmax),
        ("max_acceleration", l.amax),
        ("max_jerk", l.j),
        ("min_velocity", l.vmin),
        ("min_acceleration", l.amin),
    ] {
        finite(i, q, v)?;
        if v.abs() > MAX_MAGNITUDE_3 {
            return Err(PlanError::OutOfScale {
                joint: i,
                quantity: q,
                value: v,
                bound: MAX_MAGNITUDE_3,
            });
        }
    }
    for (q, v) in [
        ("max_velocity", l.vmax),
        ("max_acceleration", l.amax),
        ("max_jerk", l.j),
    ] {
        if !(v > 0.0) {
            return Err(PlanError::NonPositiveLimit {
                joint: i,
                quantity: q,
                value: v,
            });
        }
    }
    for (q, v) in [("min_velocity", l.vmin), ("min_acceleration", l.amin)] {
        if !(v < 0.0) {
            return Err(PlanError::NonNegativeLimit {
                joint: i,
                quantity: q,
                value: v,
            });
        }
    }
    for (q, v) in [
        ("max_velocity", l.vmax),
        ("max_acceleration", l.amax),
        ("max_jerk", l.j),
        ("min_velocity", -l.vmin),
        ("min_acceleration", -l.amin),
    ] {
        if v < MIN_LIMIT_3 {
            return Err(PlanError::OutOfScale {
                joint: i,
                quantity: q,
                value: v,
                bound: MIN_LIMIT_3,
            });
        }
    }
    if x.pmin.is_nan() || x.pmax.is_nan() {
        return finite(i, "position limit", f64::NAN);
    }
    if x.pmin > x.pmax {
        return Err(PlanError::EmptyRange {
            joint: i,
            min: x.pmin,
            max: x.pmax,
        });
    }
    if x.pf < x.pmin || x.pf > x.pmax {
        return Err(PlanError::TargetOutOfRange {
            joint: i,
            value: x.pf,
            min: x.pmin,
            max: x.pmax,
        });
    }
    if x.vf > l.vmax || x.vf < l.vmin {
        let bound = if x.vf > l.vmax { l.vmax } else { l.vmin };
        return Err(PlanError::TargetVelocityOutOfReach {
            joint: i,
            value: x.vf,
            bound,
        });
    }
    if x.af > l.amax || x.af < l.amin {
        let bound = if x.af > l.amax { l.amax } else { l.amin };
        return Err(PlanError::TargetStateOutOfReach {
            joint: i,
            quantity: "target_acceleration",
            value: x.af,
            bound,
        });
    }
    let before = x.vf - x.af * x.af.abs() / (2.0 * l.j);
    if before > l.vmax || before < l.vmin {
        let bound = if before > l.vmax { l.vmax } else { l.vmin };
        return Err(PlanError::TargetStateOutOfReach {
            joint: i,
            quantity: "velocity before the target",
            value: before,
            bound,
        });
    }
    // on a velocity limit itself, an acceleration pointing back inside says the velocity was
    // beyond the limit just before, by less than f64 shows
    if (x.vf == l.vmax && x.af < 0.0) || (x.vf == l.vmin && x.af > 0.0) {
        return Err(PlanError::TargetStateOutOfReach {
            joint: i,
            quantity: "target_acceleration on the velocity limit",
            value: x.af,
            bound: 0.0,
        });
    }
    let d = x.pf - x.p0;
    if reject_illogical && (x.vf * d < 0.0 || (d == 0.0 && x.vf != 0.0)) {
        return Err(PlanError::Illogical {
            joint: i,
            displacement: d,
            target_velocity: x.vf,
        });
    }
    Ok(())
}
