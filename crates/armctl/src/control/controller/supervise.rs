//! The tracking supervisor's tick (chapter 6) as the controller acts on it: the inputs
//! gathered, the decision taken ([`SupervisorOptions`](crate::control::SupervisorOptions)'s
//! methods in [`supervisor`](crate::control::supervisor)), and what follows — the abort, the
//! fault, the alarm events with the eased limits, the replan of every joint from the measured
//! state behind a hover — and the time-scaling the remaining plan's torques need.

use super::mode::{Hover, Mode};
use super::queue::ActiveMove;
use super::Controller;
use crate::arm::dynamics::inverse_dynamics_from;
use crate::control::events::{Estimate, EventKind, FaultReason};
use crate::control::supervisor::{
    braking_need, Alarms, Decision, Limits, SupervisorMode, Watch, FEASIBILITY_PERIOD,
    FEASIBILITY_SAMPLES, MAX_SCALE, SETTLE_TIME,
};
use crate::plan::{JointState, PlanError};
use crate::MAX_DOF;

impl Controller {
    /// The supervisor's tick while a move is followed (`clamp`: each drive's clamp on the last
    /// command, +1, −1 or 0): decide, then act.
    pub(super) fn supervise(
        &mut self,
        t: f64,
        reference: &[JointState; MAX_DOF],
        clamp: &[f64; MAX_DOF],
    ) {
        let n = self.n;
        let Mode::Moving { active: mut cur } = self.mode else {
            return;
        };
        if cur.stop {
            return;
        }
        let w = Watch {
            n,
            reference,
            position: &self.position,
            clamp,
            alarm_error: &self.settings.alarm_error,
            plan_start: self.plan_start,
            history: &self.history,
        };
        let options = self.settings.supervisor;
        let alarms = match options.mode {
            SupervisorMode::Paper => options.detect_paper(
                &w,
                self.settings.saturation_ticks,
                &mut self.saturation_runs,
            ),
            SupervisorMode::Feasibility => {
                let found = options.detect_saturated(
                    &w,
                    self.settings.saturation_ticks,
                    &mut self.saturation_runs,
                );
                // the rest of the plan against the drives, every FEASIBILITY_PERIOD ticks once
                // the observer's load estimate has had time to settle
                self.since_prediction += 1;
                let settled = t - self.plan_start >= SETTLE_TIME || self.observer.is_none();
                if found.is_none()
                    && options.predict
                    && settled
                    && self.since_prediction >= FEASIBILITY_PERIOD
                {
                    self.since_prediction = 0;
                    let mut need = [1.0; MAX_DOF];
                    self.required_scaling(t, 1.0, &mut need);
                    crate::control::SupervisorOptions::detect_predicted(n, &need)
                } else {
                    found
                }
            }
        };
        match options.decide(n, alarms, cur.alarms) {
            Decision::Continue => {}
            Decision::Abort { joint } => {
                let path_error = reference[joint].position - self.position[joint];
                self.emit(
                    t,
                    EventKind::Aborted {
                        move_id: cur.id,
                        joint,
                        path_error,
                    },
                );
                self.queue.clear();
                self.enter(Mode::Holding {
                    hold: self.position,
                    arrival: None,
                });
            }
            Decision::TooManyReplans { joint, alarms } => {
                self.fault(
                    t,
                    FaultReason::TooManyReplans {
                        joint,
                        alarms,
                        max: options.max_replans,
                    },
                );
            }
            Decision::Replan(alarms) => {
                // the same mode, its move's alarm counted
                cur.alarms += 1;
                self.mode = Mode::Moving { active: cur };
                let eased = match options.mode {
                    SupervisorMode::Paper => self.ease_paper(t, &cur, &alarms, reference),
                    SupervisorMode::Feasibility => self.ease_scaled(t, &cur, &alarms, reference),
                };
                if eased {
                    self.replan(t, &cur);
                }
            }
        }
    }

    /// Joint `i`'s limits in force and the move's own.
    fn joint_limits(&self, i: usize) -> Limits {
        Limits {
            vmax: self.vmax[i],
            amax: self.amax[i],
            base_vmax: self.settings.base_vmax[i],
            base_amax: self.move_amax[i],
        }
    }

    /// Joint `i`'s acceleration limit towards + set to `a` (rad/s²), the one towards − eased in
    /// the same ratio (exactly `a` where the two were the same).
    fn set_acceleration(&mut self, i: usize, a: f64) {
        let old = self.amax[i];
        self.adown[i] = if self.adown[i] == old {
            a
        } else {
            self.adown[i] * (a / old)
        };
        self.amax[i] = a;
    }

    /// The paper's easing of each joint in alarm, with its event; false (and a fault) where a
    /// joint is already at its floor.
    fn ease_paper(
        &mut self,
        t: f64,
        cur: &ActiveMove,
        alarms: &Alarms,
        reference: &[JointState; MAX_DOF],
    ) -> bool {
        let options = self.settings.supervisor;
        for i in 0..self.n {
            if !alarms.joints[i] {
                continue;
            }
            let e1 = reference[i].position - self.position[i];
            let cap = self.history.capability(
                i,
                options.min_samples,
                self.plan_start.min(t),
                0.1 * self.vmax[i],
            );
            let braking = if matches!(
                cap,
                Some(crate::control::supervisor::Capability::Speed { .. })
            ) {
                None
            } else {
                braking_need(&self.history, i, options.state_samples, t, cur.target[i])
            };
            match options.ease_paper(cap, self.joint_limits(i), braking) {
                Ok(e) => {
                    self.vmax[i] = e.vmax;
                    self.set_acceleration(i, e.amax);
                    let eased = if matches!(e.estimate, Estimate::Speed(_)) {
                        e.vmax
                    } else {
                        e.amax
                    };
                    self.emit(
                        t,
                        EventKind::Alarm {
                            move_id: cur.id,
                            joint: i,
                            integrated_error: e1,
                            limit: self.settings.alarm_error[i],
                            early: alarms.early[i],
                            drive_saturated: e.drive_saturated,
                            estimate: e.estimate,
                            estimate_used: e.estimate_used,
                            eased,
                        },
                    );
                }
                Err(floor) => {
                    self.fault(t, FaultReason::AtFloor { joint: i, floor });
                    return false;
                }
            }
        }
        true
    }

    /// The feasibility supervisor's easing: each joint slowed by the time-scaling its part of
    /// the remaining plan needs to fit its drive with the acceleration margin, and at least
    /// by the paper's easing where it is in alarm (a drive that saturated though the model says
    /// it need not), with its event; false (and a fault) where a joint is already at its floor.
    fn ease_scaled(
        &mut self,
        t: f64,
        cur: &ActiveMove,
        alarms: &Alarms,
        reference: &[JointState; MAX_DOF],
    ) -> bool {
        let options = self.settings.supervisor;
        let mut need = [1.0; MAX_DOF];
        self.required_scaling(t, self.settings.acceleration_margin, &mut need);
        let least = 1.0 / (1.0 - options.ease).sqrt();
        for i in 0..self.n {
            let k = if alarms.joints[i] {
                need[i].max(least)
            } else {
                need[i]
            };
            if k <= 1.0 {
                continue;
            }
            let braking = braking_need(&self.history, i, options.state_samples, t, cur.target[i]);
            match options.ease_scaled(k, self.joint_limits(i), braking) {
                Ok((v, a)) => {
                    self.vmax[i] = v;
                    self.set_acceleration(i, a);
                }
                Err(floor) => {
                    self.fault(t, FaultReason::AtFloor { joint: i, floor });
                    return false;
                }
            }
            let e1 = reference[i].position - self.position[i];
            let drive_saturated =
                self.saturation_runs.ticks(i) >= self.settings.saturation_ticks.max(1);
            self.emit(
                t,
                EventKind::Alarm {
                    move_id: cur.id,
                    joint: i,
                    integrated_error: e1,
                    limit: self.settings.alarm_error[i],
                    early: alarms.predicted || e1.abs() <= self.settings.alarm_error[i],
                    drive_saturated,
                    estimate: Estimate::TimeScale(k.min(MAX_SCALE)),
                    estimate_used: true,
                    eased: self.amax[i],
                },
            );
        }
        true
    }

    /// Replan every joint of the move `cur` from the measured state within the limits in force,
    /// hovering for the replanning latency.
    ///
    /// Third order: the new plan starts from the measured position and velocity and the
    /// acceleration the reference has there, so the reference's acceleration (the
    /// feed-forward's torque) goes on without a step; the hover follows the old plan moved to
    /// the measured state ([`Hover::follow_state`]) and the new plan starts where it ends.
    pub(super) fn replan(&mut self, t: f64, cur: &ActiveMove) {
        let n = self.n;
        // the state the new plan starts from: a fit of the last encoder readings
        let latency = self.settings.supervisor.replan_latency;
        let third = self.settings.third_order;
        let mut p0 = [0.0; MAX_DOF];
        let mut v0 = [0.0; MAX_DOF];
        let mut a0 = [0.0; MAX_DOF];
        let plan_time = t - self.plan_start;
        let mut hover = Hover {
            t0: t,
            until: t + latency,
            p: [0.0; MAX_DOF],
            v: [0.0; MAX_DOF],
            a: [0.0; MAX_DOF],
            stop: [f64::INFINITY; MAX_DOF],
            follow: third,
            plan_time,
        };
        let (mut now, mut then) = (
            [JointState::default(); MAX_DOF],
            [JointState::default(); MAX_DOF],
        );
        if third {
            self.plan.at_into(plan_time, &mut now[..n]);
            self.plan.at_into(plan_time + latency, &mut then[..n]);
        }
        for i in 0..n {
            let (p, v) = match self
                .history
                .recent_fit(i, self.settings.supervisor.state_samples)
            {
                Some(f) => (f.position(t), f.velocity(t)),
                None => (self.position[i], self.velocity[i]),
            };
            if third {
                hover.p[i] = p - now[i].position;
                hover.v[i] = v - now[i].velocity;
                let s = hover.follow_state(i, latency, then[i]);
                (p0[i], v0[i], a0[i]) = (s.position, s.velocity, s.acceleration);
                continue;
            }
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
        let mut options = self.settings.plan_options;
        options.forbid_overspeed = self.settings.supervisor.forbid_overspeed;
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
            let pr = self.problem(
                &p0,
                &v0,
                &cur.target,
                &vf,
                &self.vmax,
                &self.amax,
                &self.adown,
            );
            match super::plan_motion(&self.settings, &pr, &a0, &options, &mut self.pending) {
                Ok(()) => break,
                Err(PlanError::PathOutOfRange { joint, .. })
                    if restored < n && self.amax[joint] < self.move_amax[joint] =>
                {
                    self.amax[joint] = self.move_amax[joint];
                    self.adown[joint] = self.move_adown[joint];
                    self.vmax[joint] = self.settings.base_vmax[joint];
                    vf[joint] = cur.velocity[joint].clamp(-self.vmax[joint], self.vmax[joint]);
                    restored += 1;
                }
                Err(error) => {
                    self.fault(
                        t,
                        FaultReason::ReplanFailed {
                            move_id: cur.id,
                            error,
                        },
                    );
                    return;
                }
            }
        }
        let new = &self.pending;
        let relaxed: [bool; MAX_DOF] =
            core::array::from_fn(|i| i < n && (new.relaxed()[i] || vf[i] != cur.velocity[i]));
        let fv: [f64; MAX_DOF] =
            core::array::from_fn(|i| if i < n { new.final_velocity(i) } else { 0.0 });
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
        self.saturation_runs.clear();
        if latency > 0.0 {
            self.enter(Mode::Hovering {
                active: *cur,
                hover,
            });
            self.emit(t, EventKind::Hover { duration: latency });
        } else {
            core::mem::swap(&mut self.plan, &mut self.pending);
            self.plan_start = t;
            self.switched = true;
        }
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
            self.plan.at_into(
                elapsed + remaining * (s as f64 + 0.5) / FEASIBILITY_SAMPLES as f64,
                &mut st[..n],
            );
            let q: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].position);
            let v: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].velocity);
            let a: [f64; MAX_DOF] = core::array::from_fn(|i| st[i].acceleration);
            if inverse_dynamics_from(
                &self.model,
                &self.settings.chain,
                &q[..n],
                &v[..n],
                &a[..n],
                &mut full[..n],
                Some(&mut g[..n]),
            )
            .is_err()
            {
                return;
            }
            for (i, j) in self.model.joints().iter().enumerate() {
                let d = &j.drive;
                let moving = full[i] - g[i] + d.armature() * a[i];
                let coulomb = if v[i] >= 0.0 {
                    d.coulomb_link(true)
                } else {
                    -d.coulomb_link(false)
                };
                let load = if self.observer.is_some() {
                    self.load[i]
                } else {
                    0.0
                };
                let still =
                    g[i] + d.viscous_link() * v[i] + coulomb * (v[i] / 0.01).tanh().abs() + load;
                let emf = if d.no_load_speed.is_finite() {
                    (1.0 - v[i].abs() / d.no_load_speed).max(0.0)
                } else {
                    1.0
                };
                let limit = fraction * self.settings.tmax[i] * emf;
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
