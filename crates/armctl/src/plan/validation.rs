//! Validation: which calls are legal (chapter 5: "identification and rejection of *illegal*
//! user calls"), every test at once without branches on the fast path, and the typed error of
//! the first test a joint fails.

// NaN-aware comparisons (`!(x > 0.0)`) are written that way on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::error::PlanError;
use super::per_direction::Lim;

/// One joint's inputs: start (rad, rad/s), target (rad, rad/s), limits (rad/s, rad/s²). The
/// velocity stays in [`vmin`, `vm`] and the acceleration in [`amin`, `a`]; symmetric limits
/// have `vmin` = −`vm` and `amin` = −`a` exactly.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointInput {
    pub p0: f64,
    pub v0: f64,
    pub pf: f64,
    pub vf: f64,
    pub vm: f64,
    pub a: f64,
    pub vmin: f64,
    pub amin: f64,
}

impl JointInput {
    /// Whether the limits are the same both ways (then the symmetric planner runs, bit for bit
    /// the plans it always gave).
    #[inline(always)]
    pub(crate) fn symmetric(&self) -> bool {
        self.vmin == -self.vm && self.amin == -self.a
    }
    /// The limits in the real frame.
    #[inline(always)]
    pub(crate) fn lim(&self) -> Lim {
        Lim {
            lo: self.vmin,
            hi: self.vm,
            dn: -self.amin,
            up: self.a,
        }
    }
}

/// `Ok` when `value` is finite, else the error naming `joint` and `quantity`.
pub(crate) fn finite(joint: usize, quantity: &'static str, value: f64) -> Result<(), PlanError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PlanError::NotFinite {
            joint,
            quantity,
            value,
        })
    }
}

/// Largest magnitude of a position (rad, m), velocity (rad/s, m/s) or limit the planner takes:
/// with every input within it, the squares and products the closed forms use stay finite.
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest velocity limit (rad/s, m/s) or acceleration limit (rad/s², m/s²) the planner takes.
pub const MIN_LIMIT: f64 = 1e-100;
/// Longest plan (s): with inputs within [`MAX_MAGNITUDE`], every sample of a plan no longer than
/// this is a finite number (v·t ≤ 1e200, a·t² ≤ 1e300).
pub const MAX_DURATION: f64 = 1e100;

/// Whether `validate` accepts the joint: every one of its tests at once, without branches.
#[inline(always)]
pub(crate) fn is_valid(j: &JointInput, min: f64, max: f64, reject_illogical: bool) -> bool {
    // within the scale implies finite (NaN fails every comparison) and positive limits
    let in_scale = (j.p0.abs() <= MAX_MAGNITUDE)
        & (j.v0.abs() <= MAX_MAGNITUDE)
        & (j.pf.abs() <= MAX_MAGNITUDE)
        & (j.vf.abs() <= MAX_MAGNITUDE)
        & (j.vm <= MAX_MAGNITUDE)
        & (j.a <= MAX_MAGNITUDE)
        & (j.vm >= MIN_LIMIT)
        & (j.a >= MIN_LIMIT)
        & (j.vmin >= -MAX_MAGNITUDE)
        & (j.amin >= -MAX_MAGNITUDE)
        & (j.vmin <= -MIN_LIMIT)
        & (j.amin <= -MIN_LIMIT);
    // with every number finite and no bound NaN, these are the negations of the tests below
    let within =
        (min <= max) & (j.pf >= min) & (j.pf <= max) & (j.vf.abs() <= j.vm) & (j.vf >= j.vmin);
    in_scale & within & (!reject_illogical | is_logical(j))
}

/// The first test a joint fails, as an error (`Ok` when [`is_valid`] holds).
#[inline(always)]
pub(crate) fn validate(
    joint: usize,
    j: &JointInput,
    min: f64,
    max: f64,
    reject_illogical: bool,
) -> Result<(), PlanError> {
    if is_valid(j, min, max, reject_illogical) {
        Ok(())
    } else {
        invalid(joint, j, min, max, reject_illogical)
    }
}

#[cold]
#[inline(never)]
fn invalid(
    joint: usize,
    j: &JointInput,
    min: f64,
    max: f64,
    reject_illogical: bool,
) -> Result<(), PlanError> {
    finite(joint, "position", j.p0)?;
    finite(joint, "velocity", j.v0)?;
    finite(joint, "target_position", j.pf)?;
    finite(joint, "target_velocity", j.vf)?;
    finite(joint, "max_velocity", j.vm)?;
    finite(joint, "max_acceleration", j.a)?;
    finite(joint, "min_velocity", j.vmin)?;
    finite(joint, "min_acceleration", j.amin)?;
    if min.is_nan() {
        return Err(PlanError::NotFinite {
            joint,
            quantity: "min_position",
            value: min,
        });
    }
    if max.is_nan() {
        return Err(PlanError::NotFinite {
            joint,
            quantity: "max_position",
            value: max,
        });
    }
    if !(j.vm > 0.0) {
        return Err(PlanError::NonPositiveLimit {
            joint,
            quantity: "max_velocity",
            value: j.vm,
        });
    }
    if !(j.a > 0.0) {
        return Err(PlanError::NonPositiveLimit {
            joint,
            quantity: "max_acceleration",
            value: j.a,
        });
    }
    for (quantity, value) in [("min_velocity", j.vmin), ("min_acceleration", j.amin)] {
        if !(value < 0.0) {
            return Err(PlanError::NonNegativeLimit {
                joint,
                quantity,
                value,
            });
        }
    }
    if min > max {
        return Err(PlanError::EmptyRange { joint, min, max });
    }
    for (quantity, value) in [
        ("position", j.p0),
        ("velocity", j.v0),
        ("target_position", j.pf),
        ("target_velocity", j.vf),
        ("max_velocity", j.vm),
        ("max_acceleration", j.a),
    ] {
        if value.abs() > MAX_MAGNITUDE {
            return Err(PlanError::OutOfScale {
                joint,
                quantity,
                value,
                bound: MAX_MAGNITUDE,
            });
        }
    }
    for (quantity, value) in [("max_velocity", j.vm), ("max_acceleration", j.a)] {
        if value < MIN_LIMIT {
            return Err(PlanError::OutOfScale {
                joint,
                quantity,
                value,
                bound: MIN_LIMIT,
            });
        }
    }
    for (quantity, value) in [("min_velocity", j.vmin), ("min_acceleration", j.amin)] {
        if value < -MAX_MAGNITUDE {
            return Err(PlanError::OutOfScale {
                joint,
                quantity,
                value,
                bound: -MAX_MAGNITUDE,
            });
        }
        if value > -MIN_LIMIT {
            return Err(PlanError::OutOfScale {
                joint,
                quantity,
                value,
                bound: -MIN_LIMIT,
            });
        }
    }
    if j.pf < min || j.pf > max {
        return Err(PlanError::TargetOutOfRange {
            joint,
            value: j.pf,
            min,
            max,
        });
    }
    if j.vf > j.vm {
        return Err(PlanError::TargetVelocityOutOfReach {
            joint,
            value: j.vf,
            bound: j.vm,
        });
    }
    if j.vf < j.vmin {
        return Err(PlanError::TargetVelocityOutOfReach {
            joint,
            value: j.vf,
            bound: j.vmin,
        });
    }
    let d = j.pf - j.p0;
    if reject_illogical && j.vf != 0.0 && (d == 0.0 || (d > 0.0) != (j.vf > 0.0)) {
        return Err(PlanError::Illogical {
            joint,
            displacement: d,
            target_velocity: j.vf,
        });
    }
    Ok(())
}

pub(crate) fn is_logical(j: &JointInput) -> bool {
    let d = j.pf - j.p0;
    j.vf == 0.0 || (d != 0.0 && (d > 0.0) == (j.vf > 0.0))
}
