//! A single joint's motion: a few constant-acceleration segments.

/// Most segments a profile holds: the brake of a start speed above the limit, the brake of a
/// start velocity pointing away (paper policy), and two ramps with a plateau between them.
pub const MAX_SEGMENTS: usize = 5;

/// The state of one joint at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointState {
    /// Position (rad, or m for a prismatic joint).
    pub position: f64,
    /// Velocity (rad/s or m/s).
    pub velocity: f64,
    /// Acceleration (rad/s² or m/s²).
    pub acceleration: f64,
}

/// One piece of constant acceleration, starting at `start_time`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Segment {
    /// Time at which the piece starts, from the start of the profile (s).
    pub start_time: f64,
    /// Position at `start_time` (rad or m).
    pub position: f64,
    /// Velocity at `start_time` (rad/s or m/s).
    pub velocity: f64,
    /// Constant acceleration over the piece (rad/s² or m/s²).
    pub acceleration: f64,
}

impl Segment {
    fn state(&self, t: f64) -> JointState {
        let dt = t - self.start_time;
        JointState {
            position: self.position + dt * (self.velocity + 0.5 * self.acceleration * dt),
            velocity: self.velocity + self.acceleration * dt,
            acceleration: self.acceleration,
        }
    }
}

/// A single joint's velocity-continuous motion from its start state to its final state: up to
/// [`MAX_SEGMENTS`] constant-acceleration segments, stored inline (no allocation).
///
/// Before time 0 it holds the start state; after [`Profile::duration`] it continues at the final
/// velocity with zero acceleration, so the position extrapolates linearly (what a chained call
/// expects).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    segments: [Segment; MAX_SEGMENTS],
    len: usize,
    duration: f64,
    start: JointState,
    final_position: f64,
    final_velocity: f64,
    /// The largest |acceleration| (rad/s² or m/s²) of final pieces dropped as shorter than the
    /// time resolution at the end ([`Profile::set_duration`]); 0 where none was. What such a
    /// piece changes of the end velocity is bounded by it ([`Profile::landing`]).
    dropped_slope: f64,
}

impl Default for Profile {
    fn default() -> Self {
        Self::stationary(0.0)
    }
}

impl Profile {
    /// A joint resting at `position` (rad or m): zero duration.
    pub fn stationary(position: f64) -> Self {
        let start = JointState {
            position,
            velocity: 0.0,
            acceleration: 0.0,
        };
        Self {
            segments: [Segment::default(); MAX_SEGMENTS],
            len: 0,
            duration: 0.0,
            start,
            final_position: position,
            final_velocity: 0.0,
            dropped_slope: 0.0,
        }
    }

    /// Builds a profile from (duration, acceleration) pieces starting at (p0, v0); zero-length
    /// pieces are skipped. `pf`, `vf` are the analytic end state, used after the end (the
    /// integrated end agrees with them to rounding).
    #[inline(always)]
    pub(crate) fn from_pieces(p0: f64, v0: f64, pieces: &[(f64, f64)], pf: f64, vf: f64) -> Self {
        let mut p = Self::stationary(p0);
        p.set_pieces(p0, v0, pieces, pf, vf);
        p
    }

    /// [`Profile::from_pieces`] in place (no copy of the profile).
    #[inline(always)]
    pub(crate) fn set_pieces(&mut self, p0: f64, v0: f64, pieces: &[(f64, f64)], pf: f64, vf: f64) {
        let segments = &mut self.segments;
        let mut len = 0;
        let (mut t, mut p, mut v) = (0.0, p0, v0);
        for &(dt, a) in pieces {
            if !(dt > 0.0) || len == MAX_SEGMENTS {
                continue;
            }
            segments[len] = Segment {
                start_time: t,
                position: p,
                velocity: v,
                acceleration: a,
            };
            len += 1;
            p += dt * (v + 0.5 * a * dt);
            v += a * dt;
            t += dt;
        }
        let start = JointState {
            position: p0,
            velocity: v0,
            acceleration: if len > 0 {
                segments[0].acceleration
            } else {
                0.0
            },
        };
        self.len = len;
        self.duration = t;
        self.start = start;
        self.final_position = pf;
        self.final_velocity = vf;
        self.dropped_slope = 0.0;
    }

    /// Prepends a piece of constant acceleration `a` lasting `dt` seconds that starts at
    /// (p0, v0) and ends at this profile's start; where the first segment has the same
    /// acceleration, that segment is lengthened instead (one segment, not two).
    #[inline(always)]
    pub(crate) fn prepend(&mut self, p0: f64, v0: f64, dt: f64, a: f64) {
        if !(dt > 0.0) {
            return;
        }
        let merge = self.len > 0 && self.segments[0].acceleration == a;
        if !merge && self.len == MAX_SEGMENTS {
            return;
        }
        if merge {
            for s in &mut self.segments[1..self.len] {
                s.start_time += dt;
            }
            self.segments[0].position = p0;
            self.segments[0].velocity = v0;
            self.duration += dt;
            self.start = JointState {
                position: p0,
                velocity: v0,
                acceleration: a,
            };
            return;
        }
        for i in (0..self.len).rev() {
            self.segments[i + 1] = self.segments[i];
            self.segments[i + 1].start_time += dt;
        }
        self.segments[0] = Segment {
            start_time: 0.0,
            position: p0,
            velocity: v0,
            acceleration: a,
        };
        self.len += 1;
        self.duration += dt;
        self.start = JointState {
            position: p0,
            velocity: v0,
            acceleration: a,
        };
    }

    /// Duration of the motion (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The constant-acceleration segments, in time order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments[..self.len]
    }

    /// Final position (rad or m).
    pub fn final_position(&self) -> f64 {
        self.final_position
    }

    /// Final velocity (rad/s or m/s): what the joint really ends with.
    pub fn final_velocity(&self) -> f64 {
        self.final_velocity
    }

    /// State at time `t` (s) from the start. Before 0: the start state; after the end: moving on
    /// at the final velocity with zero acceleration (at rest on the final position when that
    /// velocity is zero, `t = +∞` included). A NaN time is read as no time elapsed: it gives the
    /// start state, never NaN (use [`Profile::try_at`] to have it refused). Bounded work, no
    /// allocation.
    pub fn at(&self, t: f64) -> JointState {
        if !(t > 0.0) {
            return self.start;
        }
        if t >= self.duration {
            let position = if self.final_velocity == 0.0 {
                self.final_position
            } else {
                self.final_position + self.final_velocity * (t - self.duration)
            };
            return JointState {
                position,
                velocity: self.final_velocity,
                acceleration: 0.0,
            };
        }
        let mut i = 0;
        while i + 1 < self.len && self.segments[i + 1].start_time <= t {
            i += 1;
        }
        self.segments[i].state(t)
    }

    /// [`Profile::at`] for a time that must be a number: a NaN `t` is refused with
    /// [`PlanError::NotFinite`](super::PlanError::NotFinite) (joint 0, quantity "time").
    pub fn try_at(&self, t: f64) -> Result<JointState, super::PlanError> {
        if t.is_nan() {
            return Err(super::PlanError::NotFinite {
                joint: 0,
                quantity: "time",
                value: t,
            });
        }
        Ok(self.at(t))
    }

    /// Lowest and highest positions reached between time 0 and the end (rad or m).
    pub fn position_extrema(&self) -> (f64, f64) {
        let mut lo = self.start.position.fmin(self.final_position);
        let mut hi = self.start.position.fmax(self.final_position);
        for (i, s) in self.segments().iter().enumerate() {
            let end = if i + 1 < self.len {
                self.segments[i + 1].start_time
            } else {
                self.duration
            };
            let dt = end - s.start_time;
            let mut consider = |p: f64| {
                lo = lo.fmin(p);
                hi = hi.fmax(p);
            };
            consider(s.position);
            consider(s.state(end).position);
            if s.acceleration != 0.0 {
                let tv = -s.velocity / s.acceleration;
                if tv > 0.0 && tv < dt {
                    consider(s.state(s.start_time + tv).position);
                }
            }
        }
        (lo, hi)
    }

    /// Lowest and highest position (rad or m), largest |velocity| (rad/s or m/s) and
    /// |acceleration| (rad/s² or m/s²) between time 0 and the end, in one pass.
    pub fn envelope(&self) -> (f64, f64, f64, f64) {
        let mut lo = self.start.position.fmin(self.final_position);
        let mut hi = self.start.position.fmax(self.final_position);
        let mut v: f64 = self.start.velocity.abs().fmax(self.final_velocity.abs());
        let mut acc: f64 = 0.0;
        for i in 0..self.len {
            let s = &self.segments[i];
            let end = if i + 1 < self.len {
                self.segments[i + 1].start_time
            } else {
                self.duration
            };
            let e = s.state(end);
            lo = lo.fmin(s.position).fmin(e.position);
            hi = hi.fmax(s.position).fmax(e.position);
            v = v.fmax(s.velocity.abs()).fmax(e.velocity.abs());
            acc = acc.fmax(s.acceleration.abs());
            // a turning point inside the segment: the velocity changes sign
            if (s.velocity > 0.0) != (e.velocity > 0.0) && s.acceleration != 0.0 {
                let tv = -s.velocity / s.acceleration;
                if tv > 0.0 && tv < end - s.start_time {
                    let p = s.state(s.start_time + tv).position;
                    lo = lo.fmin(p);
                    hi = hi.fmax(p);
                }
            }
        }
        (lo, hi, v, acc)
    }

    /// Largest |velocity| (rad/s or m/s) and |acceleration| (rad/s² or m/s²) the profile uses.
    pub fn peaks(&self) -> (f64, f64) {
        // velocity is piecewise linear: its extremes lie at segment ends
        let mut v: f64 = self.start.velocity.abs().fmax(self.final_velocity.abs());
        let mut a: f64 = 0.0;
        for s in self.segments() {
            v = v.fmax(s.velocity.abs());
            a = a.fmax(s.acceleration.abs());
        }
        (v, a)
    }

    /// Lowest and highest velocity (rad/s or m/s) the profile passes through, its start and
    /// final velocities included (velocity is piecewise linear: segment ends suffice).
    pub fn velocity_range(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (
            self.start.velocity.fmin(self.final_velocity),
            self.start.velocity.fmax(self.final_velocity),
        );
        for s in self.segments() {
            lo = lo.fmin(s.velocity);
            hi = hi.fmax(s.velocity);
        }
        (lo, hi)
    }

    /// Lowest velocity times `dir` (±1) over the profile (rad/s or m/s) after the first `skip`
    /// segments. Velocity is piecewise linear, so segment ends suffice.
    pub(crate) fn min_velocity_after(&self, skip: usize, dir: f64) -> f64 {
        let mut m = dir * self.final_velocity;
        for s in self.segments().iter().skip(skip) {
            m = m.fmin(dir * s.velocity);
        }
        m
    }

    /// Whether integrating the segments lands on the analytic end state, and if so the peak
    /// speed (rad/s or m/s): the end position within `rel` of the largest position magnitude
    /// the profile passes through (its segments' ends), the end velocity within `rel` of its
    /// peak speed, each plus what representing instants near the end in f64 costs at the peak
    /// speed and acceleration (that of pieces dropped at the end included). Scales are the profile's own, so a long, slow or nearly still
    /// motion is held to what it really does, not to its limits. Where it does not land, the
    /// miss: which end quantity, where integration ends, the target and the margin allowed.
    #[inline(always)]
    pub(crate) fn landing(&self, rel: f64) -> Result<f64, Miss> {
        let mut pmax = self.start.position.abs().fmax(self.final_position.abs());
        let mut vpeak = self.start.velocity.abs().fmax(self.final_velocity.abs());
        // a piece dropped at the end as shorter than the time resolution changed the end
        // velocity by at most its slope times that resolution
        let mut apeak: f64 = self.dropped_slope;
        for s in self.segments() {
            pmax = pmax.fmax(s.position.abs());
            vpeak = vpeak.fmax(s.velocity.abs());
            apeak = apeak.fmax(s.acceleration.abs());
        }
        let (p, v) = match self.len {
            0 => (self.start.position, self.start.velocity),
            n => {
                let s = self.segments[n - 1].state(self.duration);
                (s.position, s.velocity)
            }
        };
        let te = 4.0 * f64::EPSILON * self.duration;
        // MIN_POSITIVE: a relative bound of a subnormal scale underflows to zero, and no
        // difference below the smallest normal number says anything about accuracy.
        let ptol = rel * pmax + te * vpeak + f64::MIN_POSITIVE;
        let vtol = rel * vpeak + te * apeak + f64::MIN_POSITIVE;
        if !((p - self.final_position).abs() <= ptol) {
            return Err(Miss {
                quantity: "position",
                value: p,
                target: self.final_position,
                allowed: ptol,
            });
        }
        if !((v - self.final_velocity).abs() <= vtol) {
            return Err(Miss {
                quantity: "velocity",
                value: v,
                target: self.final_velocity,
                allowed: vtol,
            });
        }
        Ok(vpeak)
    }

    /// [`Profile::landing`] for a profile integrated from its start state with only its
    /// segments' start times and accelerations (as a user who integrates the segments does):
    /// the same margins, and a miss where a piece between others is shorter than the time
    /// resolution at its start (it keeps its velocity change but no length). Per-direction
    /// limits of very different sizes make such pieces (a ramp at one limit far shorter than
    /// one at the other); the symmetric planner's pieces never are.
    pub(crate) fn integrated_landing(&self, rel: f64) -> Result<(), Miss> {
        let (mut p, mut v) = (self.start.position, self.start.velocity);
        let mut pmax = p.abs().fmax(self.final_position.abs());
        let mut vpeak = v.abs().fmax(self.final_velocity.abs());
        let mut apeak: f64 = self.dropped_slope;
        let n = self.len;
        for i in 0..n {
            let s = &self.segments[i];
            let end = if i + 1 < n {
                self.segments[i + 1].start_time
            } else {
                self.duration
            };
            let dt = (end - s.start_time).fmax(0.0);
            p += dt * (v + 0.5 * s.acceleration * dt);
            v += s.acceleration * dt;
            pmax = pmax.fmax(p.abs());
            vpeak = vpeak.fmax(v.abs());
            apeak = apeak.fmax(s.acceleration.abs());
        }
        let te = 4.0 * f64::EPSILON * self.duration;
        let ptol = rel * pmax + te * vpeak + f64::MIN_POSITIVE;
        let vtol = rel * vpeak + te * apeak + f64::MIN_POSITIVE;
        if !((p - self.final_position).abs() <= ptol) {
            return Err(Miss {
                quantity: "position",
                value: p,
                target: self.final_position,
                allowed: ptol,
            });
        }
        if !((v - self.final_velocity).abs() <= vtol) {
            return Err(Miss {
                quantity: "velocity",
                value: v,
                target: self.final_velocity,
                allowed: vtol,
            });
        }
        Ok(())
    }

    /// [`Profile::landing`] as a yes or no.
    #[inline(always)]
    pub(crate) fn lands(&self, rel: f64) -> bool {
        self.landing(rel).is_ok()
    }

    /// Sets the duration to `t` (s), which differs from the sum of the pieces by rounding only.
    /// A last segment shorter than that rounding (it would start at or after `t`) is dropped:
    /// time cannot resolve it (the landing check bounds what that costs).
    pub(crate) fn set_duration(&mut self, t: f64) {
        let n = self.len;
        if n > 1 && self.segments[n - 1].start_time >= t {
            self.drop_after(t);
        }
        self.duration = t;
    }

    #[cold]
    fn drop_after(&mut self, t: f64) {
        while self.len > 1 && self.segments[self.len - 1].start_time >= t {
            self.len -= 1;
            self.dropped_slope = self
                .dropped_slope
                .fmax(self.segments[self.len].acceleration.abs());
        }
    }

    /// Mirror image: positions and velocities negated.
    pub(crate) fn negate(&mut self) {
        for s in &mut self.segments[..self.len] {
            s.position = -s.position;
            s.velocity = -s.velocity;
            s.acceleration = -s.acceleration;
        }
        self.start.position = -self.start.position;
        self.start.velocity = -self.start.velocity;
        self.start.acceleration = -self.start.acceleration;
        self.final_position = -self.final_position;
        self.final_velocity = -self.final_velocity;
    }
}

/// Writes a profile piece by piece, in place (no intermediate list): pieces are given in a
/// frame whose positive direction is `dir` (±1) and stored in the real one; empty pieces are
/// skipped. More pieces than a profile holds make [`Builder::finish`] fail (the spread shape
/// needs at most five: a brake, a full-slope change, and a bump of three).
pub(crate) struct Builder<'a> {
    out: &'a mut Profile,
    dir: f64,
    len: usize,
    t: f64,
    p: f64,
    v: f64,
    overflow: bool,
}

impl<'a> Builder<'a> {
    /// Starts `out` at (`p0`, `v0`) (real frame).
    #[inline(always)]
    pub(crate) fn new(out: &'a mut Profile, dir: f64, p0: f64, v0: f64) -> Self {
        out.start = JointState {
            position: p0,
            velocity: v0,
            acceleration: 0.0,
        };
        Self {
            out,
            dir,
            len: 0,
            t: 0.0,
            p: p0,
            v: v0,
            overflow: false,
        }
    }

    /// A piece lasting `dt` (s) at acceleration `acc` (rad/s², in the frame of `dir`).
    #[inline(always)]
    pub(crate) fn push(&mut self, dt: f64, acc: f64) {
        if !(dt > 0.0) {
            return;
        }
        let acc = self.dir * acc;
        let n = self.len;
        if n == MAX_SEGMENTS {
            self.overflow = true;
            return;
        }
        self.out.segments[n] = Segment {
            start_time: self.t,
            position: self.p,
            velocity: self.v,
            acceleration: acc,
        };
        self.len = n + 1;
        self.p += dt * (self.v + 0.5 * acc * dt);
        self.v += acc * dt;
        self.t += dt;
    }

    /// Closes the profile with the analytic end state (`pf`, `vf`), used after its end;
    /// `false` when the pieces did not fit.
    #[inline(always)]
    pub(crate) fn finish(self, pf: f64, vf: f64) -> bool {
        let out = self.out;
        out.len = self.len;
        out.duration = self.t;
        out.start.acceleration = if self.len > 0 {
            out.segments[0].acceleration
        } else {
            0.0
        };
        out.final_position = pf;
        out.final_velocity = vf;
        out.dropped_slope = 0.0;
        !self.overflow
    }
}

/// Maximum, minimum and clamp as one compare and select each, for the planner's inner loops.
/// They differ from `f64::max`/`min`/`clamp` only when the second operand is NaN (then it is
/// returned) and in the sign of a zero result; the planner's inputs are validated finite, and
/// every plan is checked to land before it is returned.
pub(crate) trait Select {
    /// The larger of `self` and `other`.
    fn fmax(self, other: f64) -> f64;
    /// The smaller of `self` and `other`.
    fn fmin(self, other: f64) -> f64;
    /// `self` held within `[lo, hi]`.
    fn fclamp(self, lo: f64, hi: f64) -> f64;
}

impl Select for f64 {
    #[inline(always)]
    fn fmax(self, other: f64) -> f64 {
        if self > other {
            self
        } else {
            other
        }
    }
    #[inline(always)]
    fn fmin(self, other: f64) -> f64 {
        if self < other {
            self
        } else {
            other
        }
    }
    #[inline(always)]
    fn fclamp(self, lo: f64, hi: f64) -> f64 {
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
}

/// The larger of two numbers that are neither NaN nor −0: there `f64::max` gives the same, and
/// this needs no NaN handling (one `maxsd`).
#[inline(always)]
pub(crate) fn larger(x: f64, y: f64) -> f64 {
    if x > y {
        x
    } else {
        y
    }
}

/// Where a profile's integrated end misses its analytic end ([`Profile::landing`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Miss {
    /// "position" (rad or m) or "velocity" (rad/s or m/s).
    pub quantity: &'static str,
    /// Where integrating the segments ends.
    pub value: f64,
    /// The target.
    pub target: f64,
    /// The margin allowed.
    pub allowed: f64,
}
