//! The decisions. The controller gathers a tick's inputs into a [`Watch`], asks for a
//! [`Decision`], and acts on it (the abort, the fault, the easing's events, the replan); what to
//! do is decided here, from the inputs alone.

use super::*;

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
    pub(super) count: [usize; MAX_DOF],
    pub(super) gap: [usize; MAX_DOF],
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
    pub(super) fn falls_short(&self, w: &Watch, joint: usize, a_plan: f64) -> bool {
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
