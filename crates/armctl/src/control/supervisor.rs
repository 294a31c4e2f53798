//! The tracking supervisor of chapter 6 ("a recipe for coordinating tracking feedback among N
//! joints"): it watches each joint's integrated error, sounds the alarm when one passes its
//! limit, decides what slope that joint can really manage, eases it off, and has the controller
//! replan every joint from the measured state.
//!
//! # What the joint could really do
//!
//! The paper decides "what slope can be expected of it based on how long it had taken to change
//! its velocity by so much". With 20 % noise on the tachometer, a difference of two velocity
//! readings is useless; the encoder, read every tick, is exact to a few counts. So the
//! supervisor keeps the last [`HISTORY`] ticks of each joint (time, encoder position, the
//! planned acceleration, whether its command was clamped) and, at the alarm, fits
//! `p(t) = c₀ + c₁·t + c₂·t²` by least squares to the encoder positions of the joint's last
//! acceleration phase (the ticks in which its plan asked for an acceleration of the sign it asked
//! for last). The achieved slope is `2·c₂` along the asked direction: the velocity change over
//! the time it took, measured with every sample of the phase. Where the command was clamped for
//! at least [`SupervisorOptions::min_samples`] ticks of that phase, only those ticks are fitted:
//! there the joint gave all it had, so that is what it can do. The velocity the joint reached is
//! the fit's derivative at its last sample.
//!
//! Where the alarm comes while the plan coasts (no acceleration asked), the joint could not keep
//! the planned speed: its speed over the coast (a fit of the same kind) is what it can do, and
//! the velocity limit is eased instead.
//!
//! # Easing, and why the sequence converges
//!
//! The new limit is `(1 − ease)` times the estimate (the paper's 20 %), and never more than
//! `(1 − ease)` times the limit in force, so every alarm of a joint lowers its limit by at least
//! that factor; it is never lowered below `min_fraction` of the limit the move started with.
//! A move may be replanned at most `max_replans` times; an alarm past that, or on a joint already
//! at its floor, is a fault, not another replan.
//!
//! # Decisions apart from actions
//!
//! The controller gathers a tick's inputs into a `Watch` (the reference, the measured
//! positions, each drive's clamp, the alarm limits, the history) and asks: which joints are in
//! alarm (`detect_paper`, `detect_saturated`, `detect_predicted`), what that leads to (`decide`:
//! go on, abort, fault past the replan bound, or replan, a `Decision`) and the limits each
//! joint in alarm gets (`ease_paper`, `ease_scaled`). What is decided here is a function of
//! those inputs; the controller does what follows (the events, the mode it enters, the replan).

use crate::control::events::Estimate;
use crate::plan::JointState;
use crate::MAX_DOF;

/// Ticks of history the supervisor keeps per joint.
pub const HISTORY: usize = 256;

/// Longest gap (ticks) in a saturated run: with 20 % noise on the velocity the D term pulls the
/// command back inside its limit now and then while the drive, on average, stays saturated.
pub const SATURATION_GAP: usize = 5;

/// What an alarm leads to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum AlarmAction {
    /// The paper's recipe: estimate, ease, replan every joint.
    Replan,
    /// What the common industrial trajectory controller does when a joint's path error passes
    /// its tolerance: abort the move (and the queue) and hold the measured position.
    AbortAndHold,
}

/// On what the supervisor sounds the alarm, and how it replans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SupervisorMode {
    /// The paper's recipe: an alarm when a joint's integrated error passes its limit (or early,
    /// on a saturated drive shown to fall short); the slope or speed it achieved estimated and
    /// eased by `ease`, every joint replanned; repeated until the plan can be followed.
    Paper,
    /// On feasibility: lag is the servo's and the observer's to remove, so no alarm while the
    /// drives have margin. An alarm when a drive has been saturated against its error (for
    /// `saturation_ticks` ticks, the error past its limit), when the error passes ten times its
    /// limit, or (with [`SupervisorOptions::predict`]) when the rest of the plan is predicted to
    /// need more torque than a drive can
    /// give (the nominal model plus the observer's load estimate, checked every
    /// [`FEASIBILITY_PERIOD`] ticks). The replan then takes, per joint, the smallest
    /// time-scaling of the remaining plan that fits every torque limit with the
    /// `acceleration_margin` (velocity limit ÷ k, acceleration limit ÷ k²): one replan where one
    /// suffices.
    Feasibility,
}

/// Ticks between two predictions of the remaining plan's torques
/// ([`SupervisorMode::Feasibility`]).
pub const FEASIBILITY_PERIOD: usize = 20;

/// Instants of the remaining plan whose torques are checked ([`SupervisorMode::Feasibility`]).
pub const FEASIBILITY_SAMPLES: usize = 8;

/// How the supervisor decides.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SupervisorOptions {
    /// Whether it runs at all (off: the servo follows the plan it was given, whatever happens).
    pub enabled: bool,
    /// On what it sounds the alarm and how it replans.
    #[serde(default = "paper_mode")]
    pub mode: SupervisorMode,
    /// In [`SupervisorMode::Feasibility`], also predict every [`FEASIBILITY_PERIOD`] ticks
    /// whether the rest of the plan fits the drives (the nominal model plus the observer's load
    /// estimate) and replan before a drive saturates. Off by default: on the published arms in
    /// MuJoCo the load estimate, which also carries the unmodelled armature's reaction, made
    /// false predictions whose replans cost more runs than they saved.
    #[serde(default)]
    pub predict: bool,
    /// What an alarm leads to.
    pub action: AlarmAction,
    /// The fraction the estimated slope is eased off by (dimensionless; the paper's 0.2).
    pub ease: f64,
    /// Floor of an eased limit, as a fraction of the limit the move started with.
    pub min_fraction: f64,
    /// Most replans in one move; an alarm past it is a fault.
    pub max_replans: u32,
    /// Time the controller waits, hovering, before the new plan takes over, s (the paper's
    /// planner took 20 ms; armctl's takes microseconds, so 0 replaces the plan at once).
    pub replan_latency: f64,
    /// Plan the replacement with the paper's no-overspeeding rule
    /// ([`PlanOptions::forbid_overspeed`](crate::plan::PlanOptions)).
    pub forbid_overspeed: bool,
    /// Fewest samples a slope is fitted to.
    pub min_samples: usize,
    /// Samples the state (position, velocity) a replan starts from is fitted to.
    pub state_samples: usize,
}

fn paper_mode() -> SupervisorMode {
    SupervisorMode::Paper
}

impl Default for SupervisorOptions {
    /// The paper's: on; 20 % ease; floor 2 % of the starting limit; 8 replans; no latency; overspeeding
    /// allowed; slopes fitted to at least 8 samples; the replan's start state to the last 8.
    fn default() -> Self {
        Self {
            enabled: true,
            mode: SupervisorMode::Paper,
            predict: false,
            action: AlarmAction::Replan,
            ease: 0.2,
            min_fraction: 0.02,
            max_replans: 8,
            replan_latency: 0.0,
            forbid_overspeed: false,
            min_samples: 8,
            state_samples: 8,
        }
    }
}

/// One tick of one joint, as the supervisor remembers it.
#[derive(Debug, Clone, Copy, Default)]
struct Sample {
    /// s
    t: f64,
    /// encoder position, rad
    p: f64,
    /// planned velocity, rad/s
    plan_v: f64,
    /// integrated velocity error (planned minus encoder position), rad
    e: f64,
    /// sign of the planned acceleration (−1, 0, +1)
    plan_acc: i8,
    /// whether the command was clamped in the direction of the planned acceleration
    clamped: bool,
}

/// The per-joint rings of samples.
#[derive(Debug, Clone)]
pub(crate) struct History {
    samples: [[Sample; HISTORY]; MAX_DOF],
    head: usize,
    len: usize,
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
    fn newest_first(&self, joint: usize) -> impl Iterator<Item = &Sample> + Clone {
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
    fn saturated_run(&self, joint: usize, sign: i8, since: f64) -> (usize, usize) {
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
    fn since_least_error(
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

// ---------------------------------------------------------------------------------------------
// The decisions. The controller gathers a tick's inputs into a [`Watch`], asks for a
// [`Decision`], and acts on it (the abort, the fault, the easing's events, the replan); what to
// do is decided here, from the inputs alone.

/// How many alarm limits of error mean that a joint has lost its plan whatever its drive says
/// ([`SupervisorMode::Feasibility`]).
pub(crate) const LOST_TRACK: f64 = 10.0;
/// Time into a plan before its remaining torques are predicted, s: the observer's load
/// estimate settles first.
pub(crate) const SETTLE_TIME: f64 = 0.05;
/// The largest time-scaling one replan takes (dimensionless).
pub(crate) const MAX_SCALE: f64 = 4.0;

/// What the supervisor reads at one tick of a move.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Watch<'a> {
    /// Joints.
    pub n: usize,
    /// The reference at `t` (rad, rad/s, rad/s²).
    pub reference: &'a [JointState; MAX_DOF],
    /// The measured positions, rad.
    pub position: &'a [f64; MAX_DOF],
    /// Each joint's last command against its torque limit: +1 at the upper, −1 at the lower, 0
    /// inside.
    pub clamp: &'a [f64; MAX_DOF],
    /// The alarm limits on the integrated error, rad.
    pub alarm_error: &'a [f64; MAX_DOF],
    /// When the plan followed started, s.
    pub plan_start: f64,
    /// The joints' recent history.
    pub history: &'a History,
}

impl Watch<'_> {
    /// Joint `i`'s integrated error (the reference's position less the measured one), rad.
    pub fn error(&self, i: usize) -> f64 {
        self.reference[i].position - self.position[i]
    }
}

/// Each joint's run of ticks with its command clamped towards its error: a gap of up to
/// [`SATURATION_GAP`] ticks, where noise pulls it back inside, does not end the run.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SaturationRuns {
    count: [usize; MAX_DOF],
    gap: [usize; MAX_DOF],
}

impl SaturationRuns {
    /// Joint `i`'s tick with its command's clamp `clamp` and its error `e1` (rad).
    pub fn tick(&mut self, i: usize, clamp: f64, e1: f64) {
        if clamp != 0.0 && clamp * e1 > 0.0 {
            self.count[i] += 1;
            self.gap[i] = 0;
        } else if self.count[i] > 0 {
            self.gap[i] += 1;
            if self.gap[i] > SATURATION_GAP {
                self.count[i] = 0;
            }
        }
    }
    /// The length of joint `i`'s run, ticks.
    pub fn ticks(&self, i: usize) -> usize {
        self.count[i]
    }
    /// Every run ended (a new plan).
    pub fn clear(&mut self) {
        self.count = [0; MAX_DOF];
    }
}

/// The joints an alarm is sounded on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Alarms {
    /// Each joint in alarm.
    pub joints: [bool; MAX_DOF],
    /// Sounded before the joint's error reached its limit (the drive shown to fall short).
    pub early: [bool; MAX_DOF],
    /// Sounded on the remaining plan's predicted torques rather than on the joints' state.
    pub predicted: bool,
}

impl Alarms {
    /// The first joint in alarm (0 where none is).
    pub fn first(&self, n: usize) -> usize {
        (0..n).find(|&i| self.joints[i]).unwrap_or(0)
    }
}

/// What the supervisor decides at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Decision {
    /// The move goes on.
    Continue,
    /// Abort the move and hold where the arm is ([`AlarmAction::AbortAndHold`]); `joint` the
    /// first in alarm.
    Abort { joint: usize },
    /// The move has had all its replans: fault, naming the first joint in alarm and the
    /// alarm's number.
    TooManyReplans { joint: usize, alarms: u32 },
    /// Ease the limits of the joints in alarm and replan every joint.
    Replan(Alarms),
}

impl SupervisorOptions {
    /// The paper's alarm ([`SupervisorMode::Paper`]): a joint's integrated error
    /// past its limit, or (with `saturation_ticks` > 0) its command clamped for that many ticks
    /// with the error past 30 % of its limit and its saturated run shown, by a fit it can
    /// trust, to fall short of the acceleration its plan asks. Updates the saturation runs.
    pub(crate) fn detect_paper(
        &self,
        w: &Watch,
        saturation_ticks: usize,
        runs: &mut SaturationRuns,
    ) -> Option<Alarms> {
        let mut a = Alarms {
            joints: [false; MAX_DOF],
            early: [false; MAX_DOF],
            predicted: false,
        };
        let mut any = false;
        for i in 0..w.n {
            let e1 = w.error(i);
            runs.tick(i, w.clamp[i], e1);
            let early_now = saturation_ticks > 0
                && runs.ticks(i) >= saturation_ticks
                && e1.abs() > 0.3 * w.alarm_error[i]
                && self.falls_short(w, i, w.reference[i].acceleration);
            if e1.abs() > w.alarm_error[i] || early_now {
                a.joints[i] = true;
                a.early[i] = e1.abs() <= w.alarm_error[i];
                any = true;
            }
        }
        any.then_some(a)
    }

    /// Whether `joint`'s saturated run, fitted since its error was least, shows it reaching
    /// less than the planned acceleration `a_plan` (rad/s²), beyond doubt: short by more than
    /// two standard errors of the fit and by more than 8 %, the fit's standard error within a
    /// tenth of the plan's value.
    fn falls_short(&self, w: &Watch, joint: usize, a_plan: f64) -> bool {
        if a_plan == 0.0 {
            return false;
        }
        let want = a_plan.abs();
        match w
            .history
            .capability(joint, self.min_samples, w.plan_start, f64::INFINITY)
        {
            Some(Capability::Slope {
                achieved,
                error,
                saturated: true,
                ..
            }) => error <= 0.1 * want && achieved < want - 2.0 * error && achieved < 0.92 * want,
            _ => false,
        }
    }

    /// The feasibility supervisor's alarm on the joints' state
    /// ([`SupervisorMode::Feasibility`]): no alarm for lag while the drive has margin; an alarm
    /// where the command has been clamped for `saturation_ticks` ticks with the error past its
    /// limit, or where the error passes [`LOST_TRACK`] limits whatever the drive says. Updates
    /// the saturation runs.
    pub(crate) fn detect_saturated(
        &self,
        w: &Watch,
        saturation_ticks: usize,
        runs: &mut SaturationRuns,
    ) -> Option<Alarms> {
        let mut a = Alarms {
            joints: [false; MAX_DOF],
            early: [false; MAX_DOF],
            predicted: false,
        };
        let mut any = false;
        for i in 0..w.n {
            let e1 = w.error(i);
            runs.tick(i, w.clamp[i], e1);
            let saturated = saturation_ticks > 0
                && runs.ticks(i) >= saturation_ticks
                && e1.abs() > w.alarm_error[i];
            if saturated || e1.abs() > LOST_TRACK * w.alarm_error[i] {
                a.joints[i] = true;
                any = true;
            }
        }
        any.then_some(a)
    }

    /// The feasibility supervisor's alarm on the remaining plan: every joint whose predicted
    /// torques need the plan slowed (`need` > 1, see the controller's time-scaling).
    pub(crate) fn detect_predicted(n: usize, need: &[f64; MAX_DOF]) -> Option<Alarms> {
        let mut a = Alarms {
            joints: [false; MAX_DOF],
            early: [false; MAX_DOF],
            predicted: true,
        };
        for i in 0..n {
            a.joints[i] = need[i] > 1.0;
        }
        a.joints[..n].iter().any(|&x| x).then_some(a)
    }

    /// What the tick's alarms (if any) lead to, for a move that has had `before` of them: the
    /// move goes on, the abort, a fault past [`SupervisorOptions::max_replans`], or a replan.
    pub(crate) fn decide(&self, n: usize, alarms: Option<Alarms>, before: u32) -> Decision {
        let Some(alarms) = alarms else {
            return Decision::Continue;
        };
        let joint = alarms.first(n);
        if self.action == AlarmAction::AbortAndHold {
            return Decision::Abort { joint };
        }
        if before + 1 > self.max_replans {
            return Decision::TooManyReplans {
                joint,
                alarms: before + 1,
            };
        }
        Decision::Replan(alarms)
    }

    /// The paper's easing of one joint in alarm from what it achieved (`cap`): the velocity
    /// limit where it could not keep a coast's speed, else the acceleration limit; `(1 − ease)`
    /// times the estimate where a saturated drive's fit can be trusted, else times the limit
    /// in force, never above `(1 − ease)` times the limit in force nor below `min_fraction` of
    /// the move's own; an acceleration never so low that stopping at the target from the
    /// present speed would need more (`braking`, with its margin). `Err(floor)` where the limit
    /// is already at its floor (rad/s or rad/s²).
    pub(crate) fn ease_paper(
        &self,
        cap: Option<Capability>,
        limits: Limits,
        braking: Option<f64>,
    ) -> Result<Eased, f64> {
        let ease = 1.0 - self.ease;
        let floor = self.min_fraction;
        let Limits {
            vmax,
            amax,
            base_vmax,
            base_amax,
        } = limits;
        if let Some(Capability::Speed { achieved, .. }) = cap {
            let lo = floor * base_vmax;
            if vmax <= lo * (1.0 + 1e-9) {
                return Err(lo);
            }
            let v = (ease * achieved).min(ease * vmax).max(lo);
            return Ok(Eased {
                vmax: v,
                amax,
                estimate: Estimate::Speed(achieved),
                estimate_used: achieved < vmax,
                drive_saturated: false,
            });
        }
        let (achieved, base, drive_saturated, used) = match cap {
            Some(Capability::Slope {
                achieved,
                error,
                saturated,
                ..
            }) => {
                // a saturated drive shows what the joint can do, where the fit can be trusted
                // (its standard error within a tenth); otherwise (too few ticks for so small a
                // slope, a limb still recovering from a fall) the limit in force is eased, as
                // where the drive had more to give
                let trusted = saturated && achieved > 0.0 && error <= 0.1 * achieved;
                (
                    achieved,
                    if trusted { achieved } else { amax },
                    saturated,
                    trusted && achieved < amax,
                )
            }
            _ => (amax, amax, false, false),
        };
        let lo = floor * base_amax;
        if amax <= lo * (1.0 + 1e-9) {
            return Err(lo);
        }
        let mut a = (ease * base).min(ease * amax).max(lo);
        if let Some(b) = braking {
            a = a.max(b.min(amax));
        }
        Ok(Eased {
            vmax,
            amax: a,
            estimate: Estimate::Slope(achieved),
            estimate_used: used,
            drive_saturated,
        })
    }

    /// The feasibility supervisor's easing of one joint by the time-scaling `k` (> 1, capped
    /// at [`MAX_SCALE`]): velocity ÷ k, acceleration ÷ k², neither below `min_fraction` of the
    /// move's own, the acceleration never below what stopping at the target needs
    /// (`braking`). `Err(floor)` where the acceleration limit is already at its floor.
    pub(crate) fn ease_scaled(
        &self,
        k: f64,
        limits: Limits,
        braking: Option<f64>,
    ) -> Result<(f64, f64), f64> {
        let floor = self.min_fraction;
        let Limits {
            vmax,
            amax,
            base_vmax,
            base_amax,
        } = limits;
        let lo = floor * base_amax;
        if amax <= lo * (1.0 + 1e-9) {
            return Err(lo);
        }
        let k = k.min(MAX_SCALE);
        let v = (vmax / k).max(floor * base_vmax);
        let mut a = (amax / (k * k)).max(lo);
        if let Some(b) = braking {
            a = a.max(b.min(amax));
        }
        Ok((v, a))
    }
}

/// One joint's limits: in force (eased by this move's alarms) and the move's own, rad/s and
/// rad/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Limits {
    pub vmax: f64,
    pub amax: f64,
    pub base_vmax: f64,
    pub base_amax: f64,
}

/// A joint's limits after the paper's easing, with what the alarm event reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Eased {
    /// The new velocity limit, rad/s.
    pub vmax: f64,
    /// The new acceleration limit, rad/s².
    pub amax: f64,
    /// What the joint was judged to achieve.
    pub estimate: Estimate,
    /// Whether the estimate set the new limit (rather than the limit in force).
    pub estimate_used: bool,
    /// Whether the fit was of a saturated drive.
    pub drive_saturated: bool,
}

/// The deceleration (rad/s², with a quarter to spare) that stopping at `target` (rad) from
/// joint `i`'s present state (a fit of its last `samples` readings at `t`) needs, where it moves
/// towards the target: a slope eased for speeding up would otherwise force an overshoot where
/// braking is easy (drag, gravity helping).
pub(crate) fn braking_need(
    history: &History,
    i: usize,
    samples: usize,
    t: f64,
    target: f64,
) -> Option<f64> {
    let f = history.recent_fit(i, samples)?;
    let (v, d) = (f.velocity(t), target - f.position(t));
    (v * d > 0.0).then(|| 1.25 * v * v / (2.0 * d.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit recovers a parabola exactly and a noisy one closely (catches a wrong normal
    /// equation or a factor 2 in the acceleration).
    #[test]
    fn quadratic_fit_recovers_a_parabola() {
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|k| {
                let t = 1.0 + k as f64 * 1e-3;
                (t, 0.3 + 0.2 * t + 0.5 * 3.0 * t * t)
            })
            .collect();
        let f = fit_quadratic(pts.iter().copied()).unwrap();
        assert!(
            (f.acceleration() - 3.0).abs() < 1e-6,
            "{}",
            f.acceleration()
        );
        let t = pts[49].0;
        assert!((f.velocity(t) - (0.2 + 3.0 * t)).abs() < 1e-8);
        assert!((f.position(t) - pts[49].1).abs() < 1e-10);
        // two points: a line
        let f = fit_quadratic([(0.0, 1.0), (1.0, 3.0)].into_iter()).unwrap();
        assert_eq!(f.acceleration(), 0.0);
        assert!((f.velocity(0.5) - 2.0).abs() < 1e-12);
        assert!(fit_quadratic([(0.0, 1.0)].into_iter()).is_none());
    }

    /// Quantised positions of a joint that accelerates at 2 rad/s² while its plan asks 5, clamped
    /// throughout: the estimate is within 1 % of 2 (catches fitting the planned instead of the
    /// measured motion, or the coast instead of the phase).
    #[test]
    fn capability_from_a_quantised_saturated_phase() {
        let mut h = History::new();
        let q = std::f64::consts::TAU / 400_000.0;
        for k in 0..120 {
            let t = k as f64 * 1e-3;
            let p = 0.5 * 2.0 * t * t;
            let p = (p / q).floor() * q;
            h.push(
                t,
                &[p],
                &[JointState {
                    position: 2.5 * t * t,
                    velocity: 5.0 * t,
                    acceleration: 5.0,
                }],
                &[1.0],
            );
        }
        match h.capability(0, 8, f64::NEG_INFINITY, 0.01) {
            Some(Capability::Slope {
                achieved,
                samples,
                saturated,
                ..
            }) => {
                assert!((achieved - 2.0).abs() < 0.02, "{achieved}");
                assert_eq!(samples, 120);
                assert!(saturated);
            }
            other => panic!("{other:?}"),
        }
        // then the plan coasts and the joint keeps 0.2 rad/s: a speed
        let p0 = 0.5 * 2.0 * 0.119 * 0.119;
        for k in 0..40 {
            let t = 0.12 + k as f64 * 1e-3;
            h.push(
                t,
                &[p0 + 0.2 * (t - 0.12)],
                &[JointState {
                    position: 0.0,
                    velocity: 0.6,
                    acceleration: 0.0,
                }],
                &[0.0],
            );
        }
        match h.capability(0, 8, f64::NEG_INFINITY, 0.01) {
            Some(Capability::Speed { achieved, .. }) => {
                assert!((achieved - 0.2).abs() < 1e-6, "{achieved}")
            }
            other => panic!("{other:?}"),
        }
        // a joint whose plan decelerates while it keeps moving at constant speed achieved no slope
        let mut h = History::new();
        for k in 0..50 {
            let t = k as f64 * 1e-3;
            h.push(
                t,
                &[0.3 * t],
                &[JointState {
                    position: 0.0,
                    velocity: 0.3 - 4.0 * t,
                    acceleration: -4.0,
                }],
                &[-1.0],
            );
        }
        match h.capability(0, 8, f64::NEG_INFINITY, 0.01) {
            Some(Capability::Slope { achieved, .. }) => assert!(achieved.abs() < 1e-6),
            other => panic!("{other:?}"),
        }
    }

    fn limits(vmax: f64, amax: f64) -> Limits {
        Limits {
            vmax,
            amax,
            base_vmax: 2.0,
            base_amax: 10.0,
        }
    }

    fn two_joints<'a>(
        reference: &'a [JointState; MAX_DOF],
        position: &'a [f64; MAX_DOF],
        clamp: &'a [f64; MAX_DOF],
        alarm: &'a [f64; MAX_DOF],
        history: &'a History,
    ) -> Watch<'a> {
        Watch {
            n: 2,
            reference,
            position,
            clamp,
            alarm_error: alarm,
            plan_start: 0.0,
            history,
        }
    }

    /// The response to an alarm: abort under abort-and-hold, a replan up to the bound, the fault
    /// at the alarm past it, naming the first joint in alarm and the alarm's number (catches an
    /// off-by-one in the bound, or the fault naming joint 0 whatever alarmed).
    #[test]
    fn an_alarm_is_replanned_up_to_the_bound_then_faults() {
        let o = SupervisorOptions {
            max_replans: 2,
            ..SupervisorOptions::default()
        };
        let mut a = Alarms {
            joints: [false; MAX_DOF],
            early: [false; MAX_DOF],
            predicted: false,
        };
        a.joints[1] = true;
        a.joints[2] = true;
        assert_eq!(o.decide(3, None, 0), Decision::Continue);
        assert_eq!(o.decide(3, Some(a), 0), Decision::Replan(a));
        assert_eq!(o.decide(3, Some(a), 1), Decision::Replan(a));
        assert_eq!(
            o.decide(3, Some(a), 2),
            Decision::TooManyReplans {
                joint: 1,
                alarms: 3
            }
        );
        let abort = SupervisorOptions {
            action: AlarmAction::AbortAndHold,
            ..o
        };
        assert_eq!(abort.decide(3, Some(a), 5), Decision::Abort { joint: 1 });
    }

    /// The paper's easing against its rule worked by hand: 80 % of a trusted saturated slope,
    /// 80 % of the limit in force where the fit is not trusted or the drive had more to give,
    /// never above 80 % of the limit in force, the floor refused, the braking need kept, the
    /// velocity eased on a coast (catches easing the estimate where it is not trusted, or
    /// easing past the floor).
    #[test]
    fn the_paper_easing_follows_its_rule() {
        let o = SupervisorOptions::default();
        let trusted = Capability::Slope {
            achieved: 4.0,
            error: 0.1,
            samples: 20,
            saturated: true,
        };
        let e = o.ease_paper(Some(trusted), limits(1.0, 8.0), None).unwrap();
        assert!(
            (e.amax - 3.2).abs() < 1e-12 && e.estimate_used && e.drive_saturated && e.vmax == 1.0,
            "{e:?}"
        );
        // a noisy fit (standard error past a tenth) eases the limit in force
        let noisy = Capability::Slope {
            achieved: 4.0,
            error: 0.5,
            samples: 20,
            saturated: true,
        };
        let e = o.ease_paper(Some(noisy), limits(1.0, 8.0), None).unwrap();
        assert!((e.amax - 6.4).abs() < 1e-12 && !e.estimate_used, "{e:?}");
        // an estimate above the limit in force does not raise it
        let high = Capability::Slope {
            achieved: 20.0,
            error: 0.1,
            samples: 20,
            saturated: true,
        };
        assert!(
            (o.ease_paper(Some(high), limits(1.0, 8.0), None)
                .unwrap()
                .amax
                - 6.4)
                .abs()
                < 1e-12
        );
        // never below the floor (2 % of the move's 10 rad/s²), and at the floor a fault
        let tiny = Capability::Slope {
            achieved: 1e-3,
            error: 1e-5,
            samples: 20,
            saturated: true,
        };
        assert!(
            (o.ease_paper(Some(tiny), limits(1.0, 8.0), None)
                .unwrap()
                .amax
                - 0.2)
                .abs()
                < 1e-12
        );
        assert_eq!(o.ease_paper(Some(tiny), limits(1.0, 0.2), None), Err(0.2));
        // the braking need wins over the easing, but never passes the limit in force
        assert!(
            (o.ease_paper(Some(trusted), limits(1.0, 8.0), Some(5.0))
                .unwrap()
                .amax
                - 5.0)
                .abs()
                < 1e-12
        );
        assert!(
            (o.ease_paper(Some(trusted), limits(1.0, 8.0), Some(50.0))
                .unwrap()
                .amax
                - 8.0)
                .abs()
                < 1e-12
        );
        // a coast eases the velocity limit to 80 % of the speed kept
        let e = o
            .ease_paper(
                Some(Capability::Speed {
                    achieved: 0.5,
                    samples: 30,
                }),
                limits(1.0, 8.0),
                None,
            )
            .unwrap();
        assert!(
            (e.vmax - 0.4).abs() < 1e-12 && e.amax == 8.0 && e.estimate == Estimate::Speed(0.5),
            "{e:?}"
        );
    }

    /// The time-scaling's easing: velocity ÷ k, acceleration ÷ k², k capped at MAX_SCALE, the
    /// floors and the braking need (catches ÷ k on the acceleration, or no cap).
    #[test]
    fn the_scaled_easing_divides_by_k_and_k_squared() {
        let o = SupervisorOptions::default();
        let (v, a) = o.ease_scaled(2.0, limits(1.0, 8.0), None).unwrap();
        assert!(
            (v - 0.5).abs() < 1e-12 && (a - 2.0).abs() < 1e-12,
            "{v} {a}"
        );
        let (v, a) = o.ease_scaled(100.0, limits(1.0, 8.0), None).unwrap();
        assert!(
            (v - 1.0 / MAX_SCALE).abs() < 1e-12
                && (a - 8.0 / (MAX_SCALE * MAX_SCALE)).abs() < 1e-12
        );
        let (_, a) = o.ease_scaled(2.0, limits(1.0, 8.0), Some(3.0)).unwrap();
        assert!((a - 3.0).abs() < 1e-12);
        assert_eq!(o.ease_scaled(2.0, limits(1.0, 0.2), None), Err(0.2));
    }

    /// A saturated run survives gaps of up to SATURATION_GAP ticks and ends after a longer one;
    /// a clamp away from the error does not count (catches a run reset by every noisy tick).
    #[test]
    fn saturation_runs_bridge_short_gaps() {
        let mut r = SaturationRuns::default();
        for _ in 0..10 {
            r.tick(0, 1.0, 0.01);
        }
        for _ in 0..SATURATION_GAP {
            r.tick(0, 0.0, 0.01);
        }
        r.tick(0, 1.0, 0.01);
        assert_eq!(r.ticks(0), 11);
        r.tick(0, -1.0, 0.01);
        assert_eq!(r.ticks(0), 11);
        for _ in 0..SATURATION_GAP {
            r.tick(0, 0.0, 0.01);
        }
        assert_eq!(r.ticks(0), 0);
    }

    /// The alarms on the joints' state: the paper's at the error limit; the feasibility
    /// supervisor's not for lag within ten limits while the drive has margin, but for a
    /// saturated drive past the limit, or past ten limits whatever (catches the feasibility
    /// supervisor alarming on lag, the paper's missing it).
    #[test]
    fn the_alarms_on_the_joints_state() {
        let h = History::new();
        let mut reference = [JointState::default(); MAX_DOF];
        reference[0].position = 0.02;
        reference[1].position = 0.005;
        let position = [0.0; MAX_DOF];
        let alarm = [0.01; MAX_DOF];
        let free = [0.0; MAX_DOF];
        let w = two_joints(&reference, &position, &free, &alarm, &h);
        let o = SupervisorOptions::default();
        let a = o
            .detect_paper(&w, 0, &mut SaturationRuns::default())
            .unwrap();
        assert!(a.joints[0] && !a.joints[1] && !a.early[0] && !a.predicted);
        // feasibility: 2 limits of lag with a free drive is no alarm
        assert_eq!(
            o.detect_saturated(&w, 5, &mut SaturationRuns::default()),
            None
        );
        // … the drive clamped towards the error for 5 ticks is
        let clamped = [1.0; MAX_DOF];
        let w = two_joints(&reference, &position, &clamped, &alarm, &h);
        let mut runs = SaturationRuns::default();
        for _ in 0..4 {
            assert_eq!(o.detect_saturated(&w, 5, &mut runs), None);
        }
        let a = o.detect_saturated(&w, 5, &mut runs).unwrap();
        assert!(a.joints[0] && !a.joints[1], "{a:?}");
        // … and past LOST_TRACK limits, at once
        reference[1].position = 0.11;
        let w = two_joints(&reference, &position, &free, &alarm, &h);
        let a = o
            .detect_saturated(&w, 5, &mut SaturationRuns::default())
            .unwrap();
        assert!(!a.joints[0] && a.joints[1]);
        // the prediction's alarm: the joints whose plan needs slowing
        let mut need = [1.0; MAX_DOF];
        assert_eq!(SupervisorOptions::detect_predicted(2, &need), None);
        need[1] = 1.3;
        let a = SupervisorOptions::detect_predicted(2, &need).unwrap();
        assert!(a.predicted && a.joints[1] && !a.joints[0]);
    }
}
