//! The controller: the user's calls, the motion queue, and the 1 kHz `update`.
//!
//! Split by concern: `config` (what a controller can be told, its construction, and the
//! `Settings` fixed at it — options, limits, ranges — apart from the per-tick state, as a
//! simulator keeps its model apart from its data), `mode` (the modes, each with its own data),
//! `queue` (the moves), `sensors` (the readings' checks), `stall` (the stall detector), `model`
//! (the feed-forward and the payload identification), `supervise` (the supervisor's decisions
//! acted on), `inspect` (what the controller shows of itself), `progress` (going through the
//! queue). This file holds the user's calls, the state machine and the tick.

mod config;
mod inspect;
mod mode;
mod model;
mod progress;
mod queue;
mod sensors;
mod stall;
mod supervise;

pub use config::{
    AccelerationDefaults, ControllerConfig, Gains, JerkLimits, DEFAULT_ALARM_ERROR,
    INTEGRAL_CLOSING_HORIZON, JERK_RATE_FRACTION,
};
pub use queue::{AcceptedMove, QUEUE_CAPACITY};
pub use sensors::{JUMP_TOLERANCE, TACHOMETER_TOLERANCE, TACHOMETER_WINDOW};
pub use stall::{STALL_MOTION, STALL_SATURATED};

use super::events::{ControlState, Event, EventKind, EventRing, FaultReason};
use super::limits::{default_accelerations, directional_accelerations, MarginError};
use super::motion::MotionPlan;
use super::observer::Observer;
use super::payload::{PayloadEstimator, PAYLOAD_PARAMETERS};
use super::servo::{JointGains, Servo, VelocitySource};
use super::supervisor::{History, SaturationRuns};
use super::ControlError;
use crate::arm::dynamics::mass_matrix_from;
use crate::arm::ik::{closed_form, dls, DlsOptions};
use crate::arm::ArmModel;
use crate::plan::{
    plan_any_dof_into, plan_jerk_any_dof_into, AnyDofJerkProblem, AnyDofJerkTrajectory,
    AnyDofProblem, AnyDofTrajectory, JerkOptions, JointState, PlanError, PlanOptions,
};
use crate::signals::{Measurement, Torques};
use crate::MAX_DOF;
use config::{arr, check_vec, Settings};
use mode::{Hover, Mode, PendingArrival};
use nalgebra::Isometry3;
use queue::{ActiveMove, Queue, QueuedMove};
use sensors::SensorCheck;

/// Speed below which a held joint's load estimate is kept rather than followed, rad/s (m/s):
/// see [`Observer`].
const ADAPT_SPEED: f64 = 0.02;
/// Planned speed above which the observer's load estimate is added to the command in full
/// (below it, in proportion), rad/s (m/s).
const COMPENSATION_SPEED: f64 = 0.05;
/// Time constant of the first-order smoothing of the planned acceleration in the model's
/// feed-forward, s: a second-order plan's acceleration steps from +a to −a, and the feed-forward
/// through the mass matrix would step the torque by nearly twice what the drive has, shaking the
/// light links; 5 ms spreads the step over a few ticks at the cost of 5 ms of lag in that term.
const FEEDFORWARD_SMOOTHING: f64 = 0.005;

/// How far, in multiples of its alarm limit, a joint may be carried from where the controller
/// holds it in a fault before it asks for the brakes (a drive stuck at its limit, a load it
/// cannot hold): holding has failed.
pub const HOLD_LOST: f64 = 10.0;

/// Power-iteration steps a tick takes towards the derivative loop's fastest coupled mode
/// (from the last tick's, which the pose has barely moved).
const COUPLED_ITERATIONS: usize = 4;

/// The default arrival tolerance on position, rad: a joint has arrived when within it of its
/// target and slower than [`ARRIVAL_VELOCITY`]; [`evaluate`](crate::experiment::evaluate)'s
/// default tolerance is the same.
pub const ARRIVAL_POSITION: f64 = 1e-3;

/// The default arrival tolerance on speed, rad/s (see [`ARRIVAL_POSITION`]).
pub const ARRIVAL_VELOCITY: f64 = 0.01;

/// The paper's controller for one arm (see the [module doc](super)).
#[derive(Debug, Clone)]
pub struct Controller {
    model: ArmModel,
    n: usize,
    dt: f64,
    /// What the controller was told and derived at construction (the limits each move starts
    /// with among them): fixed, apart from the per-tick state below.
    settings: Settings,
    /// Per joint: ticks without moving [`STALL_MOTION`] from `stall_from` (rad) while a move
    /// is followed, and how many of them had the command at the limit towards the error.
    stall_count: [usize; MAX_DOF],
    stall_pushed: [usize; MAX_DOF],
    stall_from: [f64; MAX_DOF],
    /// The limits in force (eased by this move's alarms): velocity (rad/s), acceleration
    /// towards + and towards − (rad/s², both positive).
    vmax: [f64; MAX_DOF],
    amax: [f64; MAX_DOF],
    adown: [f64; MAX_DOF],
    /// The acceleration limits the move followed started with, towards + and − (rad/s²).
    move_amax: [f64; MAX_DOF],
    move_adown: [f64; MAX_DOF],
    servo: Servo,
    /// The mode, with its own data; entered by [`Controller::enter`] alone.
    mode: Mode,
    started: bool,
    t_last: f64,
    m_time_last: f64,
    position: [f64; MAX_DOF],
    velocity: [f64; MAX_DOF],
    plan: Box<MotionPlan>,
    plan_start: f64,
    /// The replan a hover waits on (it starts at the hover's end).
    pending: Box<MotionPlan>,
    queue: Box<Queue>,
    history: Box<History>,
    events: EventRing,
    next_id: u32,
    /// Each joint's run of ticks clamped towards its error.
    saturation_runs: SaturationRuns,
    reference: [JointState; MAX_DOF],
    command: Torques,
    switched: bool,
    wants_brakes: bool,
    signal_lost: bool,
    /// Whether the last reading was used (so the next one can be compared with it).
    last_good: bool,
    sensor_check: Box<SensorCheck>,
    observer: Option<Observer>,
    /// Each joint's effective inertia (mass-matrix diagonal plus armature) at the last
    /// measured pose, kg·m².
    inertia: [f64; MAX_DOF],
    /// The nominal model's feed-forward of the last tick (without the load compensation), N·m.
    feedforward: [f64; MAX_DOF],
    /// The nominal mass matrix at the last measured pose with the armature on its diagonal
    /// (row-major, stride `n`), and whether it could be factored (its Cholesky factor), kg·m².
    mass: [f64; MAX_DOF * MAX_DOF],
    factor: [f64; MAX_DOF * MAX_DOF],
    factored: bool,
    /// The observer's load torques `−M·w` at the last tick, N·m.
    load: [f64; MAX_DOF],
    /// Ticks since the remaining plan's torques were last predicted.
    since_prediction: usize,
    /// The planned acceleration smoothed over [`FEEDFORWARD_SMOOTHING`], rad/s².
    smoothed_acceleration: [f64; MAX_DOF],
    /// The payload identification, and the regressor's rows passed through the observer's
    /// own lag (three first-order stages at its bandwidth), so that they meet the load estimate
    /// they are fitted to at the same delay.
    payload_id: Option<Box<PayloadEstimator>>,
    payload_rows: Box<[[[f64; PAYLOAD_PARAMETERS]; MAX_DOF]; 3]>,
    /// Whether this move has reported its first estimate.
    payload_reported: bool,
    /// The fastest coupled mode of the derivative loop at the last tick, with the scheduled
    /// gains and then with them limited (unit length; the power iterations' starts at the
    /// next), and the first one's rate, 1/s.
    coupled_mode: [[f64; MAX_DOF]; 2],
    coupled_rate: f64,
}

impl Controller {
    fn emit(&mut self, time: f64, kind: EventKind) {
        self.events.push(Event { time, kind });
    }

    /// The state the next queued move will start from: position (rad) and velocity (rad/s);
    /// its acceleration is zero (every move ends with none).
    fn queue_end(&self) -> Option<([f64; MAX_DOF], [f64; MAX_DOF])> {
        if let Some(b) = self.queue.back() {
            return Some((b.target, b.planned_velocity));
        }
        match self.mode {
            Mode::Idle { hold } | Mode::Holding { hold, .. } if self.started => {
                Some((hold, [0.0; MAX_DOF]))
            }
            Mode::Moving { .. } | Mode::Hovering { .. } => {
                let t = if matches!(self.mode, Mode::Hovering { .. }) {
                    &self.pending
                } else {
                    &self.plan
                };
                let p =
                    core::array::from_fn(|i| if i < self.n { t.final_position(i) } else { 0.0 });
                let v =
                    core::array::from_fn(|i| if i < self.n { t.final_velocity(i) } else { 0.0 });
                Some((p, v))
            }
            _ => None,
        }
    }

    /// The hover's reference `tau` s into it, into `out` (its first `n` entries).
    fn hover_reference(&self, hover: &Hover, tau: f64, out: &mut [JointState]) {
        let n = self.n;
        if hover.follow {
            self.plan.at_into(hover.plan_time + tau, &mut out[..n]);
            for (i, r) in out[..n].iter_mut().enumerate() {
                *r = hover.follow_state(i, tau, *r);
            }
        } else {
            for (i, r) in out[..n].iter_mut().enumerate() {
                *r = hover.state(i, tau);
            }
        }
    }

    /// The planning problem from (p0, v0) to (target, vf) within the limits. A joint that starts
    /// outside its range (pressed into an end stop, carried off by a fault) may come back in:
    /// its range reaches out to where it is, never further. `amax` and `adown` are the acceleration limits towards + and − (rad/s², positive); the
    /// same both ways, the problem is the symmetric one.
    #[allow(clippy::too_many_arguments)]
    fn problem(
        &self,
        p0: &[f64; MAX_DOF],
        v0: &[f64; MAX_DOF],
        target: &[f64; MAX_DOF],
        vf: &[f64; MAX_DOF],
        vmax: &[f64; MAX_DOF],
        amax: &[f64; MAX_DOF],
        adown: &[f64; MAX_DOF],
    ) -> AnyDofProblem {
        let n = self.n;
        let symmetric = (0..n).all(|i| adown[i] == amax[i]);
        let min_position = core::array::from_fn(|i| self.settings.pmin[i].min(p0[i]));
        let max_position = core::array::from_fn(|i| self.settings.pmax[i].max(p0[i]));
        AnyDofProblem {
            dof: self.n,
            position: *p0,
            velocity: *v0,
            target_position: *target,
            target_velocity: *vf,
            max_velocity: *vmax,
            max_acceleration: *amax,
            min_position,
            max_position,
            min_velocity: None,
            min_acceleration: (!symmetric)
                .then(|| core::array::from_fn(|i| if i < n { -adown[i] } else { 0.0 })),
        }
    }

    /// Queue a move to `position` (rad, one per joint) arriving with `velocity` (rad/s; `None`:
    /// at rest), chained after the moves already queued. The planner checks it at once, from
    /// the state the queue will end in; a refusal is returned and nothing is queued. Needs one
    /// [`Controller::update`] first (the controller must know where the arm is).
    pub fn move_to(
        &mut self,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<AcceptedMove, ControlError> {
        let n = self.n;
        check_vec("position", position, n)?;
        let vf = match velocity {
            Some(v) => {
                check_vec("velocity", v, n)?;
                arr(v)
            }
            None => [0.0; MAX_DOF],
        };
        if matches!(self.mode, Mode::Fault { .. }) {
            return Err(ControlError::Faulted);
        }
        let (p0, v0) = self.queue_end().ok_or(ControlError::NotStarted)?;
        if self.queue.len == QUEUE_CAPACITY {
            return Err(ControlError::QueueFull {
                capacity: QUEUE_CAPACITY,
            });
        }
        // the target within the joint's own range (the plan's range reaches out to a start
        // outside it, so the planner alone would take a target between the two)
        for (joint, &value) in position.iter().enumerate() {
            let (min, max) = (self.settings.pmin[joint], self.settings.pmax[joint]);
            if !(value >= min && value <= max) {
                return Err(ControlError::Plan(
                    crate::plan::PlanError::TargetOutOfRange {
                        joint,
                        value,
                        min,
                        max,
                    },
                ));
            }
        }
        let target = arr(position);
        let (up, down) = self.move_accelerations(&p0, &target).map_err(|e| match e {
            MarginError::NoMargin { joint, margin } => {
                ControlError::NoTorqueMargin { joint, margin }
            }
            MarginError::Dynamics(error) => ControlError::Dynamics(error),
        })?;
        let pr = self.problem(&p0, &v0, &target, &vf, &self.settings.base_vmax, &up, &down);
        let mut traj = MotionPlan::default();
        plan_motion(
            &self.settings,
            &pr,
            &[0.0; MAX_DOF],
            &self.settings.plan_options,
            &mut traj,
        )?;
        let id = self.next_id;
        self.next_id += 1;
        let planned: [f64; MAX_DOF] =
            core::array::from_fn(|i| if i < n { traj.final_velocity(i) } else { 0.0 });
        self.queue.push(QueuedMove {
            id,
            target,
            velocity: vf,
            planned_velocity: planned,
            stop: false,
        });
        let t = self.t_last;
        self.emit(
            t,
            EventKind::Accepted {
                move_id: id,
                time_to_go: traj.duration(),
            },
        );
        Ok(AcceptedMove {
            id,
            trajectory: traj,
        })
    }

    /// Queue a move of the flange to `pose` (base frame, m and rad), arriving at rest, through
    /// inverse kinematics: the closed form where the arm has a spherical wrist (the solution
    /// nearest the configuration the queue ends in), else damped least squares from there.
    pub fn move_to_pose(&mut self, pose: &Isometry3<f64>) -> Result<AcceptedMove, ControlError> {
        if matches!(self.mode, Mode::Fault { .. }) {
            return Err(ControlError::Faulted);
        }
        let (p0, _) = self.queue_end().ok_or(ControlError::NotStarted)?;
        let n = self.n;
        let near = &p0[..n];
        let mut q = [0.0; MAX_DOF];
        if self.settings.ik {
            let sols = closed_form(&self.model, pose, Some(near))?;
            let best =
                sols.nearest(near)
                    .or_else(|| sols.iter().next())
                    .ok_or(ControlError::Ik(crate::arm::IkError::NotApplicable(
                        "no solution",
                    )))?;
            q[..6].copy_from_slice(&best.q);
        } else {
            dls(&self.model, pose, near, &DlsOptions::default(), &mut q[..n])?;
        }
        self.move_to(&q[..n], None)
    }

    /// Queue a move that brings the named frame ([`ArmModel::frames`](crate::arm::ArmModel::frames),
    /// e.g. a URDF's `tool0`; `"flange"` is the flange) to `pose` (base frame, m and rad),
    /// arriving at rest, as [`move_to_pose`](Self::move_to_pose) does for the flange. The frame
    /// must be carried by the last joint: a frame on an earlier link does not fix the flange's
    /// pose, and is refused ([`ControlError::Frame`]).
    pub fn move_to_frame_pose(
        &mut self,
        pose: &Isometry3<f64>,
        frame: &str,
    ) -> Result<AcceptedMove, ControlError> {
        let last = self.n - 1;
        let placement = match self.model.frame(frame) {
            Some(f) if f.joint == Some(last) => f.placement,
            Some(f) => {
                let on = f
                    .joint
                    .map_or("the base".to_string(), |j| format!("joint {j}"));
                return Err(ControlError::Frame { frame: frame.into(), reason: format!("it is carried by {on}, not by the last joint ({last}): its pose does not fix the flange's") });
            }
            None if frame == "flange" => *self.model.flange(),
            None => {
                let mut known: Vec<&str> = self
                    .model
                    .frames()
                    .iter()
                    .map(|f| f.name.as_str())
                    .collect();
                known.push("flange");
                return Err(ControlError::Frame {
                    frame: frame.into(),
                    reason: format!("the arm has no such frame (frames: {})", known.join(", ")),
                });
            }
        };
        // frame = carrier · placement and flange = carrier · F, so flange = frame · placement⁻¹ · F
        let flange = pose * placement.inverse() * self.model.flange();
        self.move_to_pose(&flange)
    }

    /// Leave a fault: forget the queue and hold where the arm was last measured. Does nothing
    /// outside a fault.
    pub fn clear_fault(&mut self) {
        if !matches!(self.mode, Mode::Fault { .. }) {
            return;
        }
        self.queue.clear();
        let hold = self.position;
        self.enter(if self.started {
            Mode::Holding {
                hold,
                arrival: None,
            }
        } else {
            Mode::Idle { hold }
        });
        self.servo.realign();
        for i in 0..self.n {
            self.servo.freeze_integral(i, false);
        }
        self.wants_brakes = false;
        // the sensors are judged afresh: what was read in the fault is not held against them
        self.sensor_check.clear();
        let t = self.t_last;
        self.emit(t, EventKind::Cleared);
    }

    /// Enter `mode`: the reference is replaced (a switch); a mode that holds a position
    /// follows it as a stationary plan from now.
    fn enter(&mut self, mode: Mode) {
        if let Some(hold) = mode.hold() {
            *self.plan = MotionPlan::stationary(&hold[..self.n]);
            self.plan_start = self.t_last;
        }
        self.mode = mode;
        self.switched = true;
    }

    /// Enter the fault `reason` (an event where the controller was not already in fault):
    /// the queue forgotten, holding where the arm was last measured.
    fn fault(&mut self, t: f64, reason: FaultReason) {
        let hold_lost = match self.mode {
            Mode::Fault { hold_lost, .. } => hold_lost,
            _ => {
                self.emit(t, EventKind::Fault { reason });
                false
            }
        };
        self.queue.clear();
        self.servo.realign();
        self.servo.set_holding(true);
        self.enter(Mode::Fault {
            hold: self.position,
            hold_lost,
        });
    }

    /// One control tick at controller time `t` (s) with the latest `measurement`: the torque
    /// command (N·m) for the next period. Allocation-free, bounded work.
    ///
    /// A measurement of the wrong joint count, or a `t` that is not finite or does not advance,
    /// is refused (`Err`) and changes nothing. A measurement that is NaN, stale or out of
    /// order faults the controller (with an event), and it keeps returning finite torques:
    /// holding where the arm was last measured while the readings are good, fading its last
    /// command to zero (and asking for the brakes) while they are not.
    pub fn update(&mut self, t: f64, measurement: &Measurement) -> Result<Torques, ControlError> {
        let n = self.n;
        if measurement.dof() != n {
            return Err(ControlError::Length {
                what: "measurement",
                expected: n,
                got: measurement.dof(),
            });
        }
        if !t.is_finite() {
            return Err(ControlError::NonFiniteTime { value: t });
        }
        if t <= self.t_last {
            return Err(ControlError::TimeNotAdvancing {
                time: t,
                last: self.t_last,
            });
        }
        self.switched = false;
        // the reading itself
        let gap = t - self.t_last;
        self.t_last = t;
        let reason = self
            .check_measurement(t, measurement)
            .or_else(|| self.check_consistency(measurement));
        if let Some(reason) = reason {
            self.signal_lost = true;
            self.last_good = false;
            self.sensor_check.clear();
            if !matches!(self.mode, Mode::Fault { .. }) {
                // keep the last good reading as the hold
                self.fault(t, reason);
            }
            return Ok(self.fade_out());
        }
        self.signal_lost = false;
        let last_good_before = core::mem::replace(&mut self.last_good, true);
        let elapsed = measurement.time - self.m_time_last;
        if let Some(o) = &mut self.observer {
            // a reading after a gap of more than a few periods starts the estimates afresh
            if !self.started || !last_good_before || elapsed > 8.0 * self.dt {
                o.reset(&measurement.position, &measurement.velocity);
            } else if elapsed > 0.0 {
                o.correct(elapsed, &measurement.position, &measurement.velocity);
            }
        }
        self.m_time_last = measurement.time;
        self.position[..n].copy_from_slice(&measurement.position);
        self.velocity[..n].copy_from_slice(&measurement.velocity);
        if !self.started {
            self.start(t);
        }
        // ticks missed while a move is followed: the arm ran on an old command
        let bound = self.dt + self.settings.stale_after;
        if self.mode.following() && gap > bound {
            self.fault(t, FaultReason::MissedTicks { gap, bound });
        }
        if let Mode::Fault { hold, hold_lost } = &mut self.mode {
            // holding where it faulted; a joint carried away from the hold cannot be held
            *hold_lost |= (0..n).any(|i| {
                (self.position[i] - hold[i]).abs() > HOLD_LOST * self.settings.alarm_error[i]
            });
            self.wants_brakes = *hold_lost;
        }
        self.advance(t);
        if let Mode::Holding {
            arrival: Some(mut a),
            hold,
        } = self.mode
        {
            self.report_arrivals(t, &mut a, false);
            self.mode = Mode::Holding {
                hold,
                arrival: a.joints[..n].contains(&true).then_some(a),
            };
        }
        // reference at t
        let mut reference = [JointState::default(); MAX_DOF];
        match &self.mode {
            Mode::Hovering { hover, .. } => {
                self.hover_reference(hover, t - hover.t0, &mut reference[..n])
            }
            _ => self.plan.at_into(t - self.plan_start, &mut reference[..n]),
        }
        // each drive's clamp on the last command: what the supervisor and the history read
        let clamp: [f64; MAX_DOF] =
            core::array::from_fn(|i| if i < n { self.servo.saturation(i) } else { 0.0 });
        // the supervisor
        if matches!(self.mode, Mode::Moving { .. }) && self.settings.supervisor.enabled {
            self.supervise(t, &reference, &clamp);
            if let Mode::Hovering { hover, .. } = &self.mode {
                self.hover_reference(hover, 0.0, &mut reference[..n]);
            } else if self.switched {
                self.plan.at_into(t - self.plan_start, &mut reference[..n]);
            }
        }
        self.history.push(
            measurement.time,
            &measurement.position,
            &reference[..n],
            &clamp[..n],
        );
        // the pose's inertia: the observer's model and the gain schedule
        let so = *self.servo.options();
        if so.gain_schedule
            || so.coupled_feedback
            || so.coupled_rate_limit > 0.0
            || self.observer.is_some()
        {
            let m = &mut self.mass;
            if mass_matrix_from(
                &self.model,
                &self.settings.chain,
                &self.position[..n],
                &mut m[..n * n],
            )
            .is_ok()
            {
                for i in 0..n {
                    m[i * n + i] += self.model.joints()[i].drive.armature();
                    if m[i * n + i] > 0.0 {
                        self.inertia[i] = m[i * n + i];
                    }
                }
                self.factor = *m;
                self.factored = crate::linalg::cholesky(&mut self.factor, n, n).is_ok();
            } else {
                self.factored = false;
            }
            if so.gain_schedule || so.coupled_rate_limit > 0.0 {
                let mut scale: [f64; MAX_DOF] = core::array::from_fn(|i| {
                    if i < n && so.gain_schedule && self.settings.home_inertia[i] > 0.0 {
                        self.inertia[i] / self.settings.home_inertia[i]
                    } else {
                        1.0
                    }
                });
                if so.coupled_rate_limit > 0.0 && self.factored {
                    let cap = so.coupled_rate_limit / self.dt;
                    let rate = self.fastest_coupled_rate(&scale, 0);
                    self.coupled_rate = rate;
                    if rate > cap {
                        // the joints of that mode slowed, each as much as it takes part in it;
                        // where another mode is then still too fast, every gain evenly
                        let c = cap / rate;
                        let mode = self.coupled_mode[0];
                        let top = mode[..n].iter().map(|v| v * v).fold(0.0, f64::max);
                        for i in 0..n {
                            let share = if top > 0.0 {
                                mode[i] * mode[i] / top
                            } else {
                                1.0
                            };
                            scale[i] *= 1.0 - (1.0 - c) * share;
                        }
                        let after = self.fastest_coupled_rate(&scale, 1);
                        if after > cap {
                            for s in &mut scale[..n] {
                                *s *= cap / after;
                            }
                        }
                    }
                }
                self.servo.schedule(&scale[..n]);
            }
            if so.coupled_feedback {
                // M·J⁻¹, J the diagonal the gains were scaled to (a joint with no inertia of
                // its own, or a pose the dynamics refused: its terms go out as they are)
                let m = &self.mass;
                let ok = self.factored && (0..n).all(|i| m[i * n + i] > 0.0);
                let c: [f64; MAX_DOF * MAX_DOF] = core::array::from_fn(|k| {
                    if k < n * n && ok {
                        m[k] / m[(k % n) * n + k % n]
                    } else {
                        0.0
                    }
                });
                self.servo.set_coupling(ok.then_some(&c[..n * n]));
            }
        }
        // the planned acceleration the feed-forward takes, smoothed over FEEDFORWARD_SMOOTHING
        // (second order: its steps; a third-order plan's acceleration is continuous already)
        let k = if self.settings.third_order {
            1.0
        } else {
            self.dt / (FEEDFORWARD_SMOOTHING + self.dt)
        };
        for i in 0..n {
            self.smoothed_acceleration[i] +=
                k * (reference[i].acceleration - self.smoothed_acceleration[i]);
        }
        // feed-forward from the nominal model
        let holding = self.mode.holding();
        let mut ff = [0.0; MAX_DOF];
        self.nominal_feedforward(&reference, &mut ff);
        self.feedforward = ff;
        let mut total = ff;
        self.payload_feedforward(&reference, &mut total);
        if let Some(o) = &mut self.observer {
            for i in 0..n {
                o.set_adapting(i, !holding || o.velocity(i).abs() > ADAPT_SPEED);
            }
            // τ_load = −M·w, through the whole mass matrix (the diagonal where it is not known)
            // added while the plan moves the joint, faded out as it slows to rest: at rest the
            // estimate would chase static friction and the unmodelled inertia's reaction
            let k = o.options().compensation;
            for r in 0..n {
                self.load[r] = if self.factored {
                    -(0..n)
                        .map(|c| self.mass[r * n + c] * o.unexplained(c))
                        .sum::<f64>()
                } else {
                    -self.inertia[r] * o.unexplained(r)
                };
                let fade = (reference[r].velocity.abs() / COMPENSATION_SPEED).min(1.0);
                total[r] += k * fade * self.load[r];
            }
        }
        self.identify_payload(t);
        if self.switched {
            self.servo.realign();
        }
        self.servo.set_holding(holding);
        self.servo
            .set_settling(!matches!(self.mode, Mode::Fault { .. }));
        let mut out = [0.0; MAX_DOF];
        let velocity = match (&self.observer, so.velocity) {
            (Some(o), VelocitySource::Observer) => {
                core::array::from_fn(|i| if i < n { o.velocity(i) } else { 0.0 })
            }
            _ => self.velocity,
        };
        self.servo.command(
            &reference[..n],
            &self.position[..n],
            &velocity[..n],
            &total[..n],
            &mut out[..n],
        );
        self.reference = reference;
        // never a NaN passed on: a command whose terms overflowed faults, and the last finite
        // command fades out
        if let Some(joint) = (0..n).find(|&i| !out[i].is_finite()) {
            self.fault(t, FaultReason::NonFiniteCommand { joint });
            self.reference = self.plan.at(0.0);
            self.servo.reset_last(&self.command[..n]);
            return Ok(self.fade_out());
        }
        self.command.copy_from_slice(&out[..n]);
        if let Some(o) = &mut self.observer {
            // the arm's acceleration the nominal model predicts: q̈_d + M⁻¹·(u − τ_ff)
            let mut a: [f64; MAX_DOF] =
                core::array::from_fn(|i| if i < n { out[i] - ff[i] } else { 0.0 });
            if self.factored {
                crate::linalg::cholesky_solve(&self.factor, n, n, &mut a[..n]);
            } else {
                for i in 0..n {
                    a[i] /= self.inertia[i];
                }
            }
            for i in 0..n {
                a[i] += self.reference[i].acceleration;
            }
            o.input(&a[..n]);
        }
        self.detect_stall(t, &out);
        Ok(self.command)
    }

    /// The command while readings are lost: the last one fading to zero (50 ms time constant,
    /// no faster than the torque-rate limit allows).
    fn fade_out(&mut self) -> Torques {
        self.wants_brakes = true;
        let k = (-self.dt / 0.05).exp();
        for (i, u) in self.command.iter_mut().enumerate() {
            let faded = *u * k;
            let step = self.servo.max_step(i);
            *u = if (*u - faded).abs() <= step {
                faded
            } else {
                *u - step.copysign(*u)
            };
        }
        // what was sent is where the servo continues from
        self.servo.set_last(&self.command[..self.n]);
        self.command
    }
}

use progress::plan_motion;
