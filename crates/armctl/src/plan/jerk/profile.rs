//! A single joint's third-order motion: pieces of constant jerk.

use super::joint::advance;

/// Most pieces of a third-order profile: a brake of two and a blend of two seven-phase
/// extremes.
pub const MAX_JERK_SEGMENTS: usize = 18;

/// The state of one joint at one instant, jerk included.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JerkState {
    /// Position (rad, or m for a prismatic joint).
    pub position: f64,
    /// Velocity (rad/s or m/s).
    pub velocity: f64,
    /// Acceleration (rad/s² or m/s²).
    pub acceleration: f64,
    /// Jerk (rad/s³ or m/s³).
    pub jerk: f64,
}

/// One piece of constant jerk, starting at `start_time`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JerkSegment {
    /// Time at which the piece starts, from the start of the profile (s).
    pub start_time: f64,
    /// Position at `start_time` (rad or m).
    pub position: f64,
    /// Velocity at `start_time` (rad/s or m/s).
    pub velocity: f64,
    /// Acceleration at `start_time` (rad/s² or m/s²).
    pub acceleration: f64,
    /// Constant jerk over the piece (rad/s³ or m/s³).
    pub jerk: f64,
}

/// A single joint's motion with continuous acceleration: up to [`MAX_JERK_SEGMENTS`] pieces of
/// constant jerk, stored inline (no allocation). Before time 0 it holds the start state; after
/// [`JerkProfile::duration`] the final acceleration is held (jerk zero), as Ruckig extrapolates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkProfile {
    segments: [JerkSegment; MAX_JERK_SEGMENTS],
    len: usize,
    duration: f64,
    start: JerkState,
    end: JerkState,
}

impl Default for JerkProfile {
    fn default() -> Self {
        let s = JerkState::default();
        Self {
            segments: [JerkSegment::default(); MAX_JERK_SEGMENTS],
            len: 0,
            duration: 0.0,
            start: s,
            end: s,
        }
    }
}

impl JerkProfile {
    /// Builds the profile from (duration, jerk) pieces run from (p0, v0, a0); the state after
    /// the end is the analytic target `end`. An acceleration within rounding of the piece's
    /// terms of 0 or of a limit in `plateaus`, where a piece of zero
    /// jerk follows, is taken as that value, so that a cruise or a plateau stays one over long
    /// times. Returns the end the pieces integrate to and the rounding scales of position and
    /// velocity (the sums of the magnitudes of the terms integrated), for the caller to check.
    pub(crate) fn set(
        &mut self,
        p0: f64,
        v0: f64,
        a0: f64,
        pieces: &[(f64, f64)],
        end: (f64, f64, f64),
        plateaus: [f64; 2],
    ) -> ((f64, f64, f64), (f64, f64)) {
        let (mut t, mut p, mut v, mut a) = (0.0, p0, v0, a0);
        let (mut sp, mut sv) = (p0.abs(), v0.abs());
        let mut len = 0;
        for (k, &(dt, j)) in pieces.iter().enumerate() {
            if !(dt > 0.0) || len == MAX_JERK_SEGMENTS {
                continue;
            }
            self.segments[len] = JerkSegment {
                start_time: t,
                position: p,
                velocity: v,
                acceleration: a,
                jerk: j,
            };
            len += 1;
            let (v_before, a_before) = (v, a);
            (p, v, a) = advance(p, v, a, j, dt);
            sp += dt * (v_before.abs() + dt * (a_before.abs() + dt * j.abs()));
            sv += dt * (a_before.abs() + dt * j.abs());
            t += dt;
            let next_holds = pieces[k + 1..]
                .iter()
                .find(|q| q.0 > 0.0)
                .is_some_and(|q| q.1 == 0.0);
            if j != 0.0 && next_holds {
                let tol = 16.0 * f64::EPSILON * (a_before.abs() + j.abs() * dt);
                let mut best = (tol, a);
                for target in [0.0, plateaus[0], plateaus[1]] {
                    if (a - target).abs() <= best.0 {
                        best = ((a - target).abs(), target);
                    }
                }
                a = best.1;
            }
        }
        self.len = len;
        self.duration = t;
        self.start = JerkState {
            position: p0,
            velocity: v0,
            acceleration: a0,
            jerk: 0.0,
        };
        self.end = JerkState {
            position: end.0,
            velocity: end.1,
            acceleration: end.2,
            jerk: 0.0,
        };
        ((p, v, a), (sp, sv))
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// The pieces, in time order.
    pub fn segments(&self) -> &[JerkSegment] {
        &self.segments[..self.len]
    }
    /// The final state (rad, rad/s, rad/s²; jerk 0).
    pub fn final_state(&self) -> JerkState {
        self.end
    }
    /// The state at time `t` (s) from the start. Before 0 (or NaN): the start state, jerk 0;
    /// at a piece's start, that piece's jerk (the jerk is right-continuous: at 0, the first
    /// piece's); after the end: the final acceleration held. Bounded work, no allocation.
    pub fn at(&self, t: f64) -> JerkState {
        if !(t >= 0.0) || self.len == 0 && t <= self.duration {
            return self.start;
        }
        if t >= self.duration {
            let dt = t - self.duration;
            let e = self.end;
            if dt == 0.0 {
                return e;
            }
            let (p, v, a) = advance(e.position, e.velocity, e.acceleration, 0.0, dt);
            return JerkState {
                position: p,
                velocity: v,
                acceleration: a,
                jerk: 0.0,
            };
        }
        let k = self.segments[..self.len]
            .partition_point(|s| s.start_time <= t)
            .max(1)
            - 1;
        let s = &self.segments[k];
        let (p, v, a) = advance(
            s.position,
            s.velocity,
            s.acceleration,
            s.jerk,
            t - s.start_time,
        );
        JerkState {
            position: p,
            velocity: v,
            acceleration: a,
            jerk: s.jerk,
        }
    }
    /// Lowest and highest position during the motion (rad): at the ends and where the velocity
    /// passes zero inside a piece.
    pub fn position_extrema(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (
            self.start.position.min(self.end.position),
            self.start.position.max(self.end.position),
        );
        for (k, s) in self.segments().iter().enumerate() {
            let t_end = if k + 1 < self.len {
                self.segments[k + 1].start_time
            } else {
                self.duration
            };
            let dt = t_end - s.start_time;
            // v(τ) = v + aτ + jτ²/2 = 0
            let (a2, b, c) = (0.5 * s.jerk, s.acceleration, s.velocity);
            let mut roots = [f64::NAN; 2];
            if a2 == 0.0 {
                if b != 0.0 {
                    roots[0] = -c / b;
                }
            } else {
                let d = b * b - 4.0 * a2 * c;
                if d >= 0.0 {
                    let q = -0.5 * (b + b.signum() * d.sqrt());
                    roots = [q / a2, if q != 0.0 { c / q } else { f64::NAN }];
                }
            }
            for r in roots {
                if r > 0.0 && r < dt {
                    let (p, _, _) = advance(s.position, s.velocity, s.acceleration, s.jerk, r);
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
            lo = lo.min(s.position);
            hi = hi.max(s.position);
        }
        (lo, hi)
    }
}
