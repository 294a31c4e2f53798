//! Braking: a start speed above the velocity limit is brought down to it first, at full
//! acceleration, never refused (a replan from a noisy measurement may start a little too fast).

/// The brake that brings a start speed above the limit down to it at full acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Brake {
    /// Duration of the brake (s), 0 when none is needed.
    pub dt: f64,
    /// Its acceleration (rad/s²).
    pub a: f64,
    /// Position (rad) at its end.
    pub p: f64,
    /// Velocity (rad/s) at its end.
    pub v: f64,
}

impl Brake {
    /// No brake, all bits zero.
    pub(crate) const NONE: Self = Self {
        dt: 0.0,
        a: 0.0,
        p: 0.0,
        v: 0.0,
    };
}

/// The brake of a joint at (`p0` rad, `v0` rad/s) with limits `vm` (rad/s) and `a` (rad/s²).
pub(crate) fn brake(p0: f64, v0: f64, vm: f64, a: f64) -> Brake {
    if v0.abs() <= vm {
        return Brake {
            dt: 0.0,
            a: 0.0,
            p: p0,
            v: v0,
        };
    }
    let s = v0.signum();
    let dt = (v0.abs() - vm) / a;
    let acc = -s * a;
    Brake {
        dt,
        a: acc,
        p: p0 + dt * (v0 + 0.5 * acc * dt),
        v: s * vm,
    }
}
