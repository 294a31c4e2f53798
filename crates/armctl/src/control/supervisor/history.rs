//! The joint's recent ticks and the fit of the acceleration it achieves.

use super::*;

/// One tick of one joint, as the supervisor remembers it.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Sample {
    /// s
    pub(super) t: f64,
    /// encoder position, rad
    pub(super) p: f64,
    /// planned velocity, rad/s
    pub(super) plan_v: f64,
    /// integrated velocity error (planned minus encoder position), rad
    pub(super) e: f64,
    /// sign of the planned acceleration (−1, 0, +1)
    pub(super) plan_acc: i8,
    /// whether the command was clamped in the direction of the planned acceleration
    pub(super) clamped: bool,
}

/// The per-joint rings of samples.
#[derive(Debug, Clone)]
pub(crate) struct History {
    pub(super) samples: [[Sample; HISTORY]; MAX_DOF],
    pub(super) head: usize,
    pub(super) len: usize,
}

/// A least-squares quadratic `p(t) ≈ c0 + c1·(t − tc) + c2·(t − tc)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fit {
    pub tc: f64,
    pub c0: f64,
    pub c1: f64,
    pub c2: f64,
    pub t_last: f64,
    /// Standard error of the fitted acceleration `2·c2` (rad/s²), from the residuals; infinite
    /// where it cannot be told (a line, or as many points as coefficients).
    pub acceleration_error: f64,
}

impl Fit {
    /// The fitted position at `t` (rad).
    pub fn position(&self, t: f64) -> f64 {
        let x = t - self.tc;
        self.c0 + x * (self.c1 + x * self.c2)
    }
    /// The fitted velocity at `t` (rad/s).
    pub fn velocity(&self, t: f64) -> f64 {
        self.c1 + 2.0 * self.c2 * (t - self.tc)
    }
    /// The fitted acceleration (rad/s²).
    pub fn acceleration(&self) -> f64 {
        2.0 * self.c2
    }
}

/// Least squares over `(t, p)` pairs: a quadratic where there are at least 3 distinct times, a
/// line where 2, `None` otherwise. Times are centred on their mean and positions taken from the
/// first one, for conditioning.
pub(crate) fn fit_quadratic(points: impl Iterator<Item = (f64, f64)> + Clone) -> Option<Fit> {
    let mut n = 0.0;
    let mut tsum = 0.0;
    let mut t_last = f64::NEG_INFINITY;
    let mut pr = f64::NAN;
    for (t, p) in points.clone() {
        if n == 0.0 {
            pr = p;
        }
        n += 1.0;
        tsum += t;
        t_last = t_last.max(t);
    }
    if n < 2.0 {
        return None;
    }
    let tc = tsum / n;
    // normal equations of [1, x, x²]
    let (mut s1, mut s2, mut s3, mut s4) = (0.0, 0.0, 0.0, 0.0);
    let (mut p0, mut p1, mut p2) = (0.0, 0.0, 0.0);
    for (t, p) in points.clone() {
        let x = t - tc;
        let x2 = x * x;
        let p = p - pr;
        s1 += x;
        s2 += x2;
        s3 += x2 * x;
        s4 += x2 * x2;
        p0 += p;
        p1 += p * x;
        p2 += p * x2;
    }
    if !(s2 > 0.0) {
        return None;
    }
    if n >= 3.0 {
        // solve [[n, s1, s2], [s1, s2, s3], [s2, s3, s4]]·c = [p0, p1, p2] by Cramer's rule
        let det = n * (s2 * s4 - s3 * s3) - s1 * (s1 * s4 - s3 * s2) + s2 * (s1 * s3 - s2 * s2);
        let scale = n * s2 * s4;
        if det.abs() > 1e-12 * scale {
            let c0 = (p0 * (s2 * s4 - s3 * s3) - s1 * (p1 * s4 - s3 * p2)
                + s2 * (p1 * s3 - s2 * p2))
                / det;
            let c1 = (n * (p1 * s4 - s3 * p2) - p0 * (s1 * s4 - s3 * s2)
                + s2 * (s1 * p2 - p1 * s2))
                / det;
            let c2 = (n * (s2 * p2 - p1 * s3) - s1 * (s1 * p2 - p1 * s2)
                + p0 * (s1 * s3 - s2 * s2))
                / det;
            let acceleration_error = if n > 3.0 {
                let ssr: f64 = points
                    .map(|(t, p)| {
                        let x = t - tc;
                        let r = p - pr - (c0 + x * (c1 + x * c2));
                        r * r
                    })
                    .sum();
                // Var(c2) = s²·(M⁻¹)₂₂, (M⁻¹)₂₂ = (n·s2 − s1²)/det
                2.0 * (ssr / (n - 3.0) * (n * s2 - s1 * s1) / det).max(0.0).sqrt()
            } else {
                f64::INFINITY
            };
            return Some(Fit {
                tc,
                c0: c0 + pr,
                c1,
                c2,
                t_last,
                acceleration_error,
            });
        }
    }
    // a line
    let c1 = (n * p1 - s1 * p0) / (n * s2 - s1 * s1);
    let c0 = (p0 - c1 * s1) / n + pr;
    Some(Fit {
        tc,
        c0,
        c1,
        c2: 0.0,
        t_last,
        acceleration_error: f64::INFINITY,
    })
}

/// What the supervisor concludes about one joint at an alarm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Capability {
    /// The slope it achieved in its last acceleration phase, rad/s² (≥ 0 along the asked
    /// direction; 0 when it did not accelerate that way at all), from this many samples.
    Slope {
        achieved: f64,
        /// standard error of `achieved`, rad/s²
        error: f64,
        samples: usize,
        saturated: bool,
    },
    /// The speed it kept while the plan coasted, rad/s (≥ 0).
    Speed { achieved: f64, samples: usize },
}

impl History {
    pub fn new() -> Self {
        Self {
            samples: [[Sample::default(); HISTORY]; MAX_DOF],
            head: 0,
            len: 0,
        }
    }

    /// Record one tick: time (s), encoder positions (rad), the reference (planned velocity
    /// rad/s, acceleration rad/s²) and the servo's clamp sign per joint (from the last command).
    pub fn push(&mut self, t: f64, position: &[f64], reference: &[JointState], clamp: &[f64]) {
        for i in 0..position.len() {
            let a = reference[i].acceleration;
            let s = if a > 0.0 {
                1
            } else if a < 0.0 {
                -1
            } else {
                0
            };
            self.samples[i][self.head] = Sample {
                t,
                p: position[i],
                plan_v: reference[i].velocity,
                e: reference[i].position - position[i],
                plan_acc: s,
                clamped: s != 0 && clamp[i] * s as f64 > 0.0,
            };
        }
        self.head = (self.head + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
    }

    /// The joint's samples from newest to oldest.
    pub(super) fn newest_first(&self, joint: usize) -> impl Iterator<Item = &Sample> + Clone {
        let ring = &self.samples[joint];
        let head = self.head;
        (0..self.len).map(move |k| &ring[(head + HISTORY - 1 - k) % HISTORY])
    }

    /// A straight line through the last `count` encoder samples of `joint`: its present state
    /// as the controller can know it (a line, not a parabola: the end of a fitted parabola is
    /// where it is least sure, and the shaft rattles in its backlash).
    pub fn recent_fit(&self, joint: usize, count: usize) -> Option<Fit> {
        let pts = self
            .newest_first(joint)
            .take(count.max(2))
            .map(|s| (s.t, s.p));
        let (mut n, mut tm, mut pm) = (0.0, 0.0, 0.0);
        for (t, p) in pts.clone() {
            n += 1.0;
            tm += t;
            pm += p;
        }
        if n < 2.0 {
            return None;
        }
        tm /= n;
        pm /= n;
        let (mut sxy, mut sxx, mut t_last) = (0.0, 0.0, f64::NEG_INFINITY);
        for (t, p) in pts {
            sxy += (t - tm) * (p - pm);
            sxx += (t - tm) * (t - tm);
            t_last = t_last.max(t);
        }
        if !(sxx > 0.0) {
            return None;
        }
        Some(Fit {
            tc: tm,
            c0: pm,
            c1: sxy / sxx,
            c2: 0.0,
            t_last,
            acceleration_error: f64::INFINITY,
        })
    }

    /// What `joint` could do, judged from its history since `since` (s; see the module doc).
    /// `min_samples` is the fewest samples a slope is fitted to; a coast counts only where the
    /// plan moved faster than `min_speed` (rad/s) on average: a joint asked to stand still that
    /// drifts tells nothing of the speed it can keep.
    pub fn capability(
        &self,
        joint: usize,
        min_samples: usize,
        since: f64,
        min_speed: f64,
    ) -> Option<Capability> {
        let newest = self.newest_first(joint).next()?;
        if newest.plan_acc == 0 {
            // coasting: the speed over the coast so far
            let coast = self
                .newest_first(joint)
                .take_while(|s| s.plan_acc == 0 && s.t >= since);
            let samples = coast.clone().count();
            let planned =
                coast.clone().map(|s| s.plan_v.abs()).sum::<f64>() / samples.max(1) as f64;
            if samples >= min_samples.max(2) && planned > min_speed {
                let fit = fit_quadratic(coast.map(|s| (s.t, s.p)))?;
                return Some(Capability::Speed {
                    achieved: fit.velocity(fit.t_last).abs(),
                    samples,
                });
            }
        }
        // the last acceleration phase: skip any coast after it, then take the ticks with the
        // sign it had
        let sign = self
            .newest_first(joint)
            .map(|s| s.plan_acc)
            .find(|&s| s != 0)?;
        let phase = self
            .newest_first(joint)
            .skip_while(|s| s.plan_acc != sign)
            .take_while(|s| s.plan_acc == sign && s.t >= since);
        // its last saturated run (gaps of up to SATURATION_GAP ticks, where noise pulls the
        // command back inside its limit, do not end it), and in it the ticks since the error
        // was least: from there on the joint fell behind with everything its drive had
        let (run, from) = self.saturated_run(joint, sign, since);
        let recent = self.since_least_error(joint, from, run, min_samples);
        let (fit, samples, saturated) = if run > 0 && recent >= min_samples.max(3) {
            let pts = self
                .newest_first(joint)
                .skip(from)
                .take(recent)
                .map(|s| (s.t, s.p));
            (fit_quadratic(pts.clone())?, pts.count(), true)
        } else {
            let n = phase.clone().count();
            if n < 3 {
                return None;
            }
            (fit_quadratic(phase.map(|s| (s.t, s.p)))?, n, false)
        };
        let achieved = (fit.acceleration() * sign as f64).max(0.0);
        Some(Capability::Slope {
            achieved,
            error: fit.acceleration_error,
            samples,
            saturated,
        })
    }

    /// The last saturated run of `joint` in its phase of planned-acceleration sign `sign` since
    /// `since`: its length and where it starts, in ticks back from the newest (0 length when
    /// there is none).
    pub(super) fn saturated_run(&self, joint: usize, sign: i8, since: f64) -> (usize, usize) {
        let phase = self
            .newest_first(joint)
            .enumerate()
            .skip_while(|(_, s)| s.plan_acc != sign)
            .take_while(|(_, s)| s.plan_acc == sign && s.t >= since);
        let (mut first, mut last, mut gap) = (None, 0, 0);
        for (k, s) in phase {
            if s.clamped {
                first.get_or_insert(k);
                last = k;
                gap = 0;
            } else if first.is_some() {
                gap += 1;
                if gap > SATURATION_GAP {
                    break;
                }
            }
        }
        match first {
            Some(f) => (last + 1 - f, f),
            None => (0, 0),
        }
    }

    /// Within the saturated run `[from, from + run)` (ticks back from the newest), how many of
    /// the newest ticks lie after the least error; the whole run when that leaves fewer than
    /// `min_samples`.
    pub(super) fn since_least_error(
        &self,
        joint: usize,
        from: usize,
        run: usize,
        min_samples: usize,
    ) -> usize {
        let ring = &self.samples[joint];
        let at = |k: usize| &ring[(self.head + HISTORY - 1 - k) % HISTORY];
        let mut least = from;
        for k in from..from + run {
            if at(k).e.abs() < at(least).e.abs() {
                least = k;
            }
        }
        let n = least + 1 - from;
        if n >= min_samples.max(3) {
            n
        } else {
            run
        }
    }
}
