//! The tracking supervisor's tick (chapter 7): the alarms, the easing of the limits in force
//! and the replan of every joint from the measured state behind a hover.

use super::mode::{Hover, Mode};
use super::queue::ActiveMove;
use super::{Controller, LOST_TRACK, MAX_SCALE, SETTLE_TIME};
use crate::arm::dynamics::{gravity, inverse_dynamics};
use crate::control::events::{Estimate, EventKind, FaultReason};
use crate::control::supervisor::{Capability, SupervisorMode, FEASIBILITY_PERIOD, FEASIBILITY_SAMPLES};
use crate::plan::{plan_dyn_into, JointState, PlanError};
use crate::MAX_DOF;

impl Controller {
    /// Whether `joint`'s saturated run, fitted since its error was least, shows it reaching
    /// less than the planned acceleration `a_plan` (rad/s²), beyond doubt: short by more than
    /// two standard errors of the fit and by more than 8 %, the fit's standard error within a
    /// tenth of the plan's value.
    pub(super) fn falls_short(&self, joint: usize, a_plan: f64) -> bool {
        if a_plan == 0.0 {
            return false;
        }
        let want = a_plan.abs();
        match self.history.capability(joint, self.supervisor.min_samples, self.plan_start, f64::INFINITY) {
            Some(Capability::Slope { achieved, error, saturated: true, .. }) => {
                error <= 0.1 * want && achieved < want - 2.0 * error && achieved < 0.92 * want
            }
            _ => false,
        }
    }

    /// Ticks the command of `joint` has been clamped towards its error `e1` (rad): a gap of
    /// up to [`SATURATION_GAP`](crate::control::supervisor::SATURATION_GAP) ticks, where noise pulls it
    /// back inside, does not end the run.
    pub(super) fn count_saturation(&mut self, i: usize, e1: f64) {
        let clamp = self.servo.saturation(i);
        if clamp != 0.0 && clamp * e1 > 0.0 {
            self.sat_count[i] += 1;
            self.sat_gap[i] = 0;
        } else if self.sat_count[i] > 0 {
            self.sat_gap[i] += 1;
            if self.sat_gap[i] > crate::control::supervisor::SATURATION_GAP {
                self.sat_count[i] = 0;
            }
        }
    }

    /// The alarm check of one tick, and what follows an alarm.
    pub(super) fn supervise(&mut self, t: f64, reference: &[JointState; MAX_DOF]) {
        if self.supervisor.mode == SupervisorMode::Feasibility {
            self.supervise_feasibility(t, reference);
            return;
        }
        let n = self.n;
        let Mode::Moving { active: mut cur } = self.mode else { return };
        if cur.stop {
            return;
        }
        let mut alarming = [false; MAX_DOF];
        let mut early = [false; MAX_DOF];
        let mut any = false;
        for i in 0..n {
            let e1 = reference[i].position - self.position[i];
            self.count_saturation(i, e1);
            // the early alarm: the command clamped for a while, and the joint shown (by a fit it
            // can trust, since its error was least) to fall short of the acceleration its plan
            // asks: the plan has become unreachable
            let early_now = self.saturation_ticks > 0
                && self.sat_count[i] >= self.saturation_ticks
                && e1.abs() > 0.3 * self.alarm_error[i]
                && self.falls_short(i, reference[i].acceleration);
            if e1.abs() > self.alarm_error[i] || early_now {
                alarming[i] = true;
                early[i] = e1.abs() <= self.alarm_error[i];
                any = true;
            }
        }
        if !any {
            return;
        }
        if !self.count_alarm(t, &mut cur, &alarming, reference) {
            return;
        }
        let ease = 1.0 - self.supervisor.ease;
        let floor = self.supervisor.min_fraction;
        for i in 0..n {
            if !alarming[i] {
                continue;
            }
            let e1 = reference[i].position - self.position[i];
            let cap = self.history.capability(i, self.supervisor.min_samples, self.plan_start.min(t), 0.1 * self.vmax[i]);
            let mut drive_saturated = false;
            let mut estimate_used = false;
            let (estimate, eased) = match cap {
                Some(Capability::Speed { achieved, .. }) => {
                    let lo = floor * self.base_vmax[i];
                    if self.vmax[i] <= lo * (1.0 + 1e-9) {
                        self.fault(t, FaultReason::AtFloor { joint: i, floor: lo });
                        return;
                    }
                    estimate_used = achieved < self.vmax[i];
                    let v = (ease * achieved).min(ease * self.vmax[i]).max(lo);
                    self.vmax[i] = v;
                    (Estimate::Speed(achieved), v)
                }
                other => {
                    let (achieved, base) = match other {
                        Some(Capability::Slope { achieved, error, saturated, .. }) => {
                            drive_saturated = saturated;
                            // a saturated drive shows what the joint can do, where the fit can be
                            // trusted (its standard error within a tenth); otherwise (too few
                            // ticks for so small a slope, a limb still recovering from a fall)
                            // the limit in force is eased, as where the drive had more to give
                            let trusted = saturated && achieved > 0.0 && error <= 0.1 * achieved;
                            estimate_used = trusted && achieved < self.amax[i];
                            (achieved, if trusted { achieved } else { self.amax[i] })
                        }
                        _ => (self.amax[i], self.amax[i]),
                    };
                    let lo = floor * self.base_amax[i];
                    if self.amax[i] <= lo * (1.0 + 1e-9) {
                        self.fault(t, FaultReason::AtFloor { joint: i, floor: lo });
                        return;
                    }
                    let mut a = (ease * base).min(ease * self.amax[i]).max(lo);
                    // never so low that stopping at the target from the present speed would need
                    // more (with a quarter to spare): a slope eased for speeding up would
                    // otherwise force an overshoot where braking is easy (drag, gravity helping)
                    if let Some(f) = self.history.recent_fit(i, self.supervisor.state_samples) {
                        let (v, d) = (f.velocity(t), cur.target[i] - f.position(t));
                        if v * d > 0.0 {
                            a = a.max((1.25 * v * v / (2.0 * d.abs())).min(self.amax[i]));
                        }
                    }
                    self.amax[i] = a;
                    (Estimate::Slope(achieved), a)
                }
            };
            self.emit(t, EventKind::Alarm { move_id: cur.id, joint: i, integrated_error: e1, limit: self.alarm_error[i], early: early[i], drive_saturated, estimate, estimate_used, eased });
        }
        self.replan(t, &cur);
    }

    /// An alarm of the move `cur` on the joints `alarming`: abort it (the abort-and-hold
    /// action), fault past the replan bound, or count it; true where a replan follows.
    pub(super) fn count_alarm(&mut self, t: f64, cur: &mut ActiveMove, alarming: &[bool; MAX_DOF], reference: &[JointState; MAX_DOF]) -> bool {
        let first = (0..self.n).find(|&i| alarming[i]).unwrap_or(0);
        if self.supervisor.action == crate::control::supervisor::AlarmAction::AbortAndHold {
            let path_error = reference[first].position - self.position[first];
            self.emit(t, EventKind::Aborted { move_id: cur.id, joint: first, path_error });
            self.queue.clear();
            self.enter(Mode::Holding { hold: self.position });
            return false;
        }
        cur.alarms += 1;
        self.mode = Mode::Moving { active: *cur };
        if cur.alarms > self.supervisor.max_replans {
            self.fault(t, FaultReason::TooManyReplans { joint: first, alarms: cur.alarms, max: self.supervisor.max_replans });
            return false;
        }
        true
    }

    /// Replan every joint of the move `cur` from the measured state within the limits in force,
    /// hovering for the replanning latency.
    pub(super) fn replan(&mut self, t: f64, cur: &ActiveMove) {
        let n = self.n;
        // the state the new plan starts from: a fit of the last encoder readings
        let latency = self.supervisor.replan_latency;
        let mut p0 = [0.0; MAX_DOF];
        let mut v0 = [0.0; MAX_DOF];
        let mut hover = Hover { t0: t, until: t + latency, p: [0.0; MAX_DOF], v: [0.0; MAX_DOF], a: [0.0; MAX_DOF], stop: [f64::INFINITY; MAX_DOF] };
        for i in 0..n {
            let (p, v) = match self.history.recent_fit(i, self.supervisor.state_samples) {
                Some(f) => (f.position(t), f.velocity(t)),
                None => (self.position[i], self.velocity[i]),
            };
            // the hover holds the velocity, unless that would carry the joint past its target
            // within the latency: then it brakes evenly to rest at the target
            let d = cur.target[i] - p;
            let (mut a, mut stop) = (0.0, f64::INFINITY);
            if latency > 0.0 && v * d > 0.0 && (v * latency).abs() > d.abs() {
                a = -v * v / (2.0 * d);
                stop = 2.0 * d / v;
            }
            hover.p[i] = p;
            hover.v[i] = v;
            hover.a[i] = a;
            hover.stop[i] = stop;
            let s = hover.state(i, latency);
            p0[i] = s.position;
            v0[i] = s.velocity;
        }
        let mut vf = cur.velocity;
        for i in 0..n {
            vf[i] = vf[i].clamp(-self.vmax[i], self.vmax[i]);
        }
        let mut options = self.plan_options;
        options.forbid_overspeed = self.supervisor.forbid_overspeed;
        // The move was checked logical when it was asked. From the measured state a joint that
        // has overshot, or lags short of where a chained move's final velocity was to carry it,
        // can have its distance against that velocity; that is the state's doing, not a caller's
        // mistake, and the planner's rules make the reversal it needs (a stop, the way back, a
        // run-up) where refusing it faulted the move mid-way (31 of 500 runs on the published
        // arms in MuJoCo).
        options.reject_illogical = false;
        self.since_prediction = 0;
        let old_ttg = (self.plan_start + self.plan.duration() - t).max(0.0);
        // A joint whose eased limits would carry it past its range while it brakes gets its
        // own limits back (braking within the range first; the eased slope is what the
        // supervisor guessed it achieves, the range is hard): at most one retry per joint.
        let mut restored = 0;
        loop {
            let pr = self.problem(&p0, &v0, &cur.target, &vf, &self.vmax, &self.amax);
            match plan_dyn_into(&pr, &options, &mut self.pending) {
                Ok(()) => break,
                Err(PlanError::PathOutOfRange { joint, .. }) if restored < n && self.amax[joint] < self.base_amax[joint] => {
                    self.amax[joint] = self.base_amax[joint];
                    self.vmax[joint] = self.base_vmax[joint];
                    vf[joint] = cur.velocity[joint].clamp(-self.vmax[joint], self.vmax[joint]);
                    restored += 1;
                }
                Err(error) => {
                    self.fault(t, FaultReason::ReplanFailed { move_id: cur.id, error });
                    return;
                }
            }
        }
        let new = &self.pending;
        let relaxed: [bool; MAX_DOF] = core::array::from_fn(|i| i < n && (new.relaxed()[i] || vf[i] != cur.velocity[i]));
        let fv: [f64; MAX_DOF] = core::array::from_fn(|i| if i < n { new.final_velocity(i) } else { 0.0 });
        let kind = EventKind::Replan {
            move_id: cur.id,
            old_time_to_go: old_ttg,
            new_time_to_go: new.duration() + latency,
            max_velocity: self.vmax,
            max_acceleration: self.amax,
            relaxed,
            final_velocity: fv,
        };
        self.emit(t, kind);
        self.sat_count = [0; MAX_DOF];
        if latency > 0.0 {
            self.enter(Mode::Hovering { active: *cur, hover });
            self.emit(t, EventKind::Hover { duration: latency });
        } else {
            core::mem::swap(&mut self.plan, &mut self.pending);
            self.plan_start = t;
            self.switched = true;
        }
    }

    /// The supervisor deciding on feasibility ([`SupervisorMode::Feasibility`]).
    pub(super) fn supervise_feasibility(&mut self, t: f64, reference: &[JointState; MAX_DOF]) {
        let n = self.n;
        let Mode::Moving { active: mut cur } = self.mode else { return };
        if cur.stop {
            return;
        }
        let mut alarming = [false; MAX_DOF];
        let mut any = false;
        for i in 0..n {
            let e1 = reference[i].position - self.position[i];
            self.count_saturation(i, e1);
            let saturated = self.saturation_ticks > 0 && self.sat_count[i] >= self.saturation_ticks && e1.abs() > self.alarm_error[i];
            if saturated || e1.abs() > LOST_TRACK * self.alarm_error[i] {
                alarming[i] = true;
                any = true;
            }
        }
        // the rest of the plan against the drives, every FEASIBILITY_PERIOD ticks once the
        // observer's load estimate has had time to settle
        self.since_prediction += 1;
        let mut need = [1.0; MAX_DOF];
        let mut predicted = false;
        let settled = t - self.plan_start >= SETTLE_TIME || self.observer.is_none();
        if self.supervisor.predict && !any && settled && self.since_prediction >= FEASIBILITY_PERIOD {
            self.since_prediction = 0;
            self.required_scaling(t, 1.0, &mut need);
            for i in 0..n {
                if need[i] > 1.0 {
                    alarming[i] = true;
                    any = true;
                    predicted = true;
                }
            }
        }
        if !any {
            return;
        }
        if !self.count_alarm(t, &mut cur, &alarming, reference) {
            return;
        }
        // the scaling each joint needs to fit its limit with the margin, and at least the
        // paper's easing on a joint whose drive saturated though the model says it need not
        let margin = self.acceleration_margin;
        self.required_scaling(t, margin, &mut need);
        let least = 1.0 / (1.0 - self.supervisor.ease).sqrt();
        let floor = self.supervisor.min_fraction;
        for i in 0..n {
            let k = if alarming[i] { need[i].max(least) } else { need[i] };
            if k <= 1.0 {
                continue;
            }
            let lo = floor * self.base_amax[i];
            if self.amax[i] <= lo * (1.0 + 1e-9) {
                self.fault(t, FaultReason::AtFloor { joint: i, floor: lo });
                return;
            }
            let k = k.min(MAX_SCALE);
            self.vmax[i] = (self.vmax[i] / k).max(floor * self.base_vmax[i]);
            let mut a = (self.amax[i] / (k * k)).max(lo);
            // never so low that stopping at the target from the present speed would need more
            // (with a quarter to spare), as the paper's easing: the slowed plan must not carry
            // the joint past its target
            if let Some(f) = self.history.recent_fit(i, self.supervisor.state_samples) {
                let (v, d) = (f.velocity(t), cur.target[i] - f.position(t));
                if v * d > 0.0 {
                    a = a.max((1.25 * v * v / (2.0 * d.abs())).min(self.amax[i]));
                }
            }
            self.amax[i] = a;
            let e1 = reference[i].position - self.position[i];
            let drive_saturated = self.sat_count[i] >= self.saturation_ticks.max(1);
            self.emit(
                t,
                EventKind::Alarm {
                    move_id: cur.id,
                    joint: i,
                    integrated_error: e1,
                    limit: self.alarm_error[i],
                    early: predicted || e1.abs() <= self.alarm_error[i],
                    drive_saturated,
                    estimate: Estimate::TimeScale(k),
                    estimate_used: true,
                    eased: self.amax[i],
                },
            );
        }
        self.replan(t, &cur);
    }

    /// The time-scaling `k` (≥ 1; velocity ÷ k, acceleration ÷ k²) each joint's part of the
    /// rest of the plan needs for its torques to fit `fraction` of what its drive can give,
    /// into `need`: the nominal model at [`FEASIBILITY_SAMPLES`] instants of the remaining
    /// plan, plus the observer's present load estimate (taken as constant). The rigid-body
    /// terms that move with the plan (inertia, Coriolis, armature) shrink as 1/k²; gravity,
    /// friction and the load do not. A joint whose static torque alone passes its limit
    /// somewhere gets [`MAX_SCALE`]: no easing makes that reachable.
    pub(super) fn required_scaling(&self, t: f64, fraction: f64, need: &mut [f64; MAX_DOF]) {
        let n = self.n;
        *need = [1.0; MAX_DOF];
        let elapsed = t - self.plan_start;
        let remaining = (self.plan.duration() - elapsed).max(0.0);
        if remaining <= 0.0 {
            return;
        }
        let mut st = [JointState::default(); MAX_DOF];
        let (mut full, mut g) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
        for s in 0..FEASIBILITY_SAMPLES {
            self.plan.at_into(elapsed + remaining * (s as f64 + 0.5) / FEASIBILITY_SAMPLES as f64, &mut st[..n]);
            let q: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].position);
            let v: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].velocity);
            let a: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].acceleration);
            if inverse_dynamics(&self.model, &q[..n], &v[..n], &a[..n], &mut full[..n]).is_err() || gravity(&self.model, &q[..n], &mut g[..n]).is_err() {
                return;
            }
            for (i, j) in self.model.joints().iter().enumerate() {
                let d = &j.drive;
                let moving = full[i] - g[i] + d.armature() * a[i];
                let coulomb = if v[i] >= 0.0 { d.coulomb_link(true) } else { -d.coulomb_link(false) };
                let load = if self.observer.is_some() { self.load[i] } else { 0.0 };
                let still = g[i] + d.viscous_link() * v[i] + coulomb * (v[i] / 0.01).tanh().abs() + load;
                let emf = if d.no_load_speed.is_finite() { (1.0 - v[i].abs() / d.no_load_speed).max(0.0) } else { 1.0 };
                let limit = fraction * self.tmax[i] * emf;
                let k2 = if still.abs() >= limit {
                    MAX_SCALE * MAX_SCALE
                } else if moving > 0.0 {
                    moving / (limit - still)
                } else {
                    -moving / (limit + still)
                };
                need[i] = need[i].max(k2.sqrt()).min(MAX_SCALE);
            }
        }
    }
}
