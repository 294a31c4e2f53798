//! Python bindings of `armctl::control` (the `Controller`) and `armctl::experiment` (`simulate`,
//! the `Log` it returns, `evaluate`, and the oracle's `oracle_time_scale` and
//! `critical_payload`).
//!
//! The core keeps its events in a fixed ring that the caller drains; the binding drains it after
//! every call that can produce events (`update`, `move_to`, `move_to_pose`, `clear_fault`,
//! `simulate`) into a Python-side list, so `Controller.events` holds every event since
//! construction.

use crate::arm::Arm;
use crate::convert::{self, Expect};
use crate::errors::{self, catch, guard, Domain};
use crate::plan::{parse_shape, parse_sync, PyTrajectory};
use crate::results;
use crate::sim::Plant;
use armctl::arm::Payload;
use armctl::control::{
    AccelerationDefaults, AlarmAction, ControlState, Controller, ControllerConfig, Estimate, Event,
    EventKind, FaultReason, Gains, IntegralMode, JerkLimits, JointGains, MotionPlan, Smoothing,
    SupervisorMode, VelocitySource,
};
use armctl::experiment::metrics::{evaluate as core_evaluate, Tolerance};
use armctl::experiment::{self, oracle, ExperimentError, Move, Run, RunOptions};
use armctl::log::LogHeader;
use armctl::signals::Measurement;
use armctl::sim::SensorSide;
use armctl::MAX_DOF;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString, PyTuple};

/// The controller's states, in the order of the codes `Log.state` holds.
pub const STATE_NAMES: [&str; 5] = ["idle", "moving", "hovering", "holding", "fault"];

fn state_code(s: ControlState) -> u8 {
    match s {
        ControlState::Idle => 0,
        ControlState::Moving => 1,
        ControlState::Hovering => 2,
        ControlState::Holding => 3,
        ControlState::Fault => 4,
    }
}

mod config;
mod events;
mod log;
mod runs;

use config::*;
use events::*;
pub use log::Log;
pub(crate) use runs::experiment_err;

// ---------------------------------------------------------------------------------------------
// the controller

/// What the controller's payload identification makes of the load at the flange
/// (`Controller.payload_estimate`): `mass` (kg), `com` (the centre of mass, (3,) m, in the
/// flange frame), `inertia` (about the centre of mass, (6,) kg·m² as `(Ixx, Iyy, Izz, Ixy, Iyz,
/// Ixz)`, or None where only mass and centre are identified), `mass_std` (kg) and `com_std`
/// ((3,) m), standard deviations from the estimator's covariance, and `updates` (ticks of data
/// taken).
#[pyclass(module = "armctl", name = "PayloadEstimate", frozen)]
pub struct PyPayloadEstimate {
    inner: armctl::control::PayloadEstimate,
}

#[pymethods]
impl PyPayloadEstimate {
    /// Mass, kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass
    }
    /// Centre of mass in the flange frame, (3,) m.
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.com)
    }
    /// Inertia about the centre of mass, (6,) kg·m² (Ixx, Iyy, Izz, Ixy, Iyz, Ixz), or None.
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.inertia.map(|i| PyArray1::from_slice(py, &i))
    }
    /// Standard deviation of the mass, kg.
    #[getter]
    fn mass_std(&self) -> f64 {
        self.inner.mass_std
    }
    /// Standard deviations of the centre of mass, (3,) m.
    #[getter]
    fn com_std<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.com_std)
    }
    /// Ticks of data the estimate was made from (a count, dimensionless; at 1 kHz each is
    /// 1e-3 s of motion).
    #[getter]
    fn updates(&self) -> usize {
        self.inner.updates
    }
    fn __repr__(&self) -> String {
        let c = self.inner.com;
        format!(
            "PayloadEstimate(mass={:.4} kg ± {:.4}, com=[{:.4}, {:.4}, {:.4}] m, updates={})",
            self.inner.mass, self.inner.mass_std, c[0], c[1], c[2], self.inner.updates
        )
    }
}

/// The paper's controller for one arm: the servo, the tracking supervisor and the motion
/// queue (the core's `armctl::control::Controller`). SI units: rad (m), rad/s, rad/s², N·m (N),
/// s.
///
/// `Controller(arm, dt=0.001, max_velocity=None, max_acceleration=None, max_torque=None,
/// **config)`: `arm` is the controller's *nominal* model (its links and drives; a payload only
/// if it was told of one). `dt` is the control period (s). The limits are per joint (rad/s,
/// rad/s², N·m); None takes them from the arm: half each drive's no-load speed, the torque
/// margin over gravity at the first measured pose (times `acceleration_margin`), each drive's
/// stall torque.
///
/// `**config`, every field of the core's `ControllerConfig`, with plain values:
///
/// * `scheme` = "model" (default: the nominal model's inverse dynamics at the planned state as
///   feed-forward, torque-scaled gains scheduled with the pose, the observer, online payload
///   identification, the supervisor deciding on feasibility) | "paper" (the paper's pure
///   servo and supervisor); every other setting changes the scheme's configuration;
/// * model scheme: `observer` = True | False/None | dict(bandwidth=20.0 rad/s,
///   velocity_bandwidth=200.0 rad/s, tachometer_gain=15.0 1/s, compensation=0.0);
///   `model_feedforward` = True; `payload_feedforward` = False (the identified payload added to
///   the feed-forward, N·m, once its estimate is ready; needs `identify_payload`; it hurts
///   where the drives have dynamics the model lacks, see BENCHMARKS.md); `gain_schedule` = True; `coupled_feedback` = False (the PID terms, over each
///   joint's inertia, mapped to torques by the whole nominal mass matrix); `coupled_rate_limit`
///   = 0.0 (no limit) | the fastest rate the derivative loop's coupled modes may have, a
///   fraction of the control rate (2.5: the nominal model's `M⁻¹·K_d` held to 2.5/dt, the
///   gains of a faster mode's joints lowered; the Panda's chatter between its first and third
///   joints); `supervisor_mode` = "feasibility" |
///   "paper"; `predict` = False; `identify_payload` = True (the estimate in
///   `payload_estimate` and as `payload_estimate` events);
/// * servo: `gains` = "torque" (the model scheme's) | "tuned" (the paper scheme's) | "paper" |
///   one `(kp N·m/rad, ki N·m/(rad·s), kd N·m·s/rad)` per joint; `integral` = "strict" (default) | ("averaged", horizon_s);
///   `strict_integral_when_holding` = True; `smoothing` = None | ("velocity", a) | ("command",
///   a) (the paper's running averager, memory length a ≤ 32); `velocity_source` =
///   "observer" (the model scheme's) | "tachometer" | "encoder"; `gravity_feedforward` = False; `acceleration_feedforward` =
///   False; `bumpless_time_constant` = 0.02 (s); `integral_deadband` = 5e-4 (rad, while
///   holding); `integral_closing_horizon` = 0.3 (s; the paper scheme's 0: while holding, an
///   error the joint would close within this time at its speed is not integrated);
/// * supervisor: `supervisor` = True (on); `alarm_action` = "replan" | "abort"; `ease` = 0.2;
///   `min_fraction` = 0.02; `max_replans` = 8; `replan_latency` = 0.0 (s, the hover);
///   `forbid_overspeed` = False (for the replans); `min_samples` = 8; `state_samples` = 8;
///   `alarm_error` = None (0.01 rad per joint) | one limit per joint (rad);
///   `saturation_ticks` = 12; `stall_ticks` = 100 (ticks at the torque limit without moving
///   0.5 mrad before a `stalled` fault; 0: off); `arrival_position` = 0.001 (rad) and
///   `arrival_velocity` = 0.01 (rad/s): a joint's `arrival` event comes when it is that close
///   to its target and that slow (the velocity the servo reads), the tolerance `evaluate`
///   judges by;
/// * planner: `sync` = "paper" | "exact"; `shape` = "spread" | "trapezoid"; `daring_fraction`
///   = 0.8; `reject_illogical` = True; `plan_forbid_overspeed` = False (for every move's first
///   plan);
/// * `acceleration_margin` = 0.8 (fraction of the torque margin the default accelerations
///   use); `acceleration_defaults` = "start_pose" (one limit per joint, both ways, from the
///   first measured pose) | "per_move" (per move and direction, what the margin allows at the
///   move's start, middle and target poses: gravity helps one way and hinders the other);
///   `stale_after` = 0.005 (s, oldest usable measurement); `max_torque_rate` = None (no
///   limit) | one limit per joint (N·m/s: no command differs from the last by more than
///   `max_torque_rate·dt`); `max_jerk` = None (third order where `max_torque_rate` is given,
///   each joint's jerk limit half its rate over its effective inertia at the first measured
///   pose; second order otherwise) | one limit per joint (rad/s³: every move and replan
///   planned third order, jerk-limited, the acceleration continuous) | "second_order" (the
///   paper's plans whatever the torque-rate limit). Third-order plans are `JerkTrajectory`s.
///
/// An unknown keyword raises `TypeError` naming it; a bad value raises `ControlError` (a
/// `PlanError` for none) with `.setting` naming the keyword and `.joint` where it is one joint's.
#[pyclass(module = "armctl", name = "Controller")]
pub struct PyController {
    inner: Controller,
    /// Every event since construction, as the `armctl.Event`s `events` and `events_since` hand
    /// out (each converted once, when drained; the getters copy slices of this list).
    events: Py<PyList>,
    /// The core's ring is drained into this buffer (kept, so draining allocates only when it
    /// grows).
    pending: Vec<Event>,
}

impl PyController {
    /// Move the core's events into the Python-side list.
    fn drain(&mut self, py: Python<'_>) -> PyResult<()> {
        self.inner.take_events(&mut self.pending);
        self.append(py, &[])
    }
    /// Append the pending events, then `more`, to the Python-side list.
    fn append(&mut self, py: Python<'_>, more: &[Event]) -> PyResult<()> {
        let n = self.n();
        let list = self.events.bind(py);
        for e in self.pending.drain(..).chain(more.iter().copied()) {
            list.append(event_object(py, &e, n)?)?;
        }
        Ok(())
    }
    fn n(&self) -> usize {
        self.inner.dof()
    }
    /// A plan of this controller as Python sees it: a `Trajectory` (second order) or a
    /// `JerkTrajectory` (third).
    fn motion(&self, py: Python<'_>, plan: MotionPlan) -> PyResult<Py<PyAny>> {
        Ok(match plan {
            MotionPlan::Second(t) => Bound::new(py, PyTrajectory::new(t))?.into_any().unbind(),
            MotionPlan::Third(t) => Bound::new(
                py,
                crate::plan_jerk::PyJerkTrajectory::new(
                    t,
                    self.inner.plan_options().synchronization,
                ),
            )?
            .into_any()
            .unbind(),
        })
    }
}

fn joint_array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

type Triple<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (arm, dt=0.001, max_velocity=None, max_acceleration=None, max_torque=None, **config))]
    fn new(
        py: Python<'_>,
        arm: PyRef<'_, Arm>,
        dt: f64,
        max_velocity: Option<&Bound<'_, PyAny>>,
        max_acceleration: Option<&Bound<'_, PyAny>>,
        max_torque: Option<&Bound<'_, PyAny>>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let n = arm.model.dof();
        let cfg = parse_config(
            py,
            n,
            dt,
            max_velocity,
            max_acceleration,
            max_torque,
            config,
        )?;
        let model = arm.model.clone();
        let inner = guard(|| Controller::new(model, cfg).map_err(|e| errors::control(py, e)))?;
        let mut c = Self {
            inner,
            events: PyList::empty(py).unbind(),
            pending: Vec::new(),
        };
        c.drain(py)?;
        Ok(c)
    }

    /// Queue a move to `position` (rad, one per joint) arriving with `velocity` (rad/s; None:
    /// at rest), chained after the moves already queued (one smooth motion through their final
    /// velocities). The planner checks it at once, from the state the queue will end in, and
    /// an `armctl.Move` is returned: its `id` (the `move_id` of its events), the plan it made as
    /// `trajectory` (a `Trajectory`, or a `JerkTrajectory` where the controller plans third
    /// order), its `duration` (s) and `target` (rad). The move itself starts at the next
    /// `update` once the moves before it are done. A refusal raises at once and queues
    /// nothing: `PlanError` (target outside the joint ranges, unreachable final velocity, …)
    /// or `ControlError` (NaN or wrong length naming the joint, no `update` yet, in fault,
    /// queue full).
    #[pyo3(signature = (position, velocity=None))]
    fn move_to<'py>(
        &mut self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let p = convert::vector(position, "position", Expect::Arm(n), Domain::Control)?;
        let v = convert::optional_vector(velocity, "velocity", Expect::Arm(n), Domain::Control)?;
        let r = guard(|| {
            self.inner
                .move_to(&p, v.as_ref().map(|v| v.as_slice()))
                .map_err(|e| errors::control(py, e))
        });
        self.drain(py)?;
        let r = r?;
        let trajectory = self.motion(py, r.trajectory)?;
        results::new_move(
            py,
            r.id,
            trajectory,
            joint_array(py, p.as_slice()).into_any(),
        )
    }

    /// Queue a move of the flange to `pose` (base frame: a 4×4 homogeneous matrix, translation
    /// in m, or `(position (3,) m, quaternion (w, x, y, z))`), arriving at rest, through inverse
    /// kinematics: the closed form where the arm has a spherical wrist (the solution nearest the
    /// configuration the queue ends in), else damped least squares from there. Returns the
    /// `armctl.Move` (as `move_to`; its `target` the solution, rad); raises `KinematicsError`
    /// for a bad pose, `IkError` when there is no solution, and as `move_to` otherwise. With
    /// `frame` (a name of `Arm.frames` carried by the last joint, e.g. a URDF's `tool0`) that
    /// frame is brought to `pose`; another frame raises `ControlError` with `.setting ==
    /// "frame"`.
    #[pyo3(signature = (pose, frame=None))]
    fn move_to_pose<'py>(
        &mut self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let pose = convert::pose(pose, "pose", Domain::Kinematics)?;
        let r = guard(|| {
            match frame {
                None => self.inner.move_to_pose(&pose),
                Some(f) => self.inner.move_to_frame_pose(&pose, f),
            }
            .map_err(|e| errors::control(py, e))
        });
        self.drain(py)?;
        let r = r?;
        let trajectory = self.motion(py, r.trajectory)?;
        let target = trajectory.bind(py).getattr("final_position")?;
        results::new_move(py, r.id, trajectory, target)
    }

    /// One control tick at controller time `t` (s) with the measured joint `position` (rad) and
    /// `velocity` (rad/s), one per joint, taken at `measurement_time` (s; default `t`): the
    /// torque command (N·m), a float array, for the next period. May be called before any
    /// `move_to`: the controller then holds where the arm is.
    ///
    /// A wrong length, or a `t` that is not finite or does not advance, raises `ControlError`
    /// and changes nothing. A NaN or infinite measurement (or a stale or out-of-order one) is
    /// not an error: it puts the controller in "fault" (with a "fault" event naming the joint),
    /// and the commands stay finite: holding where the arm was last measured while readings are
    /// good, fading the last command to zero while they are not.
    #[pyo3(signature = (t, position, velocity, measurement_time=None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        position: &Bound<'py, PyAny>,
        velocity: &Bound<'py, PyAny>,
        measurement_time: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n();
        if !t.is_finite() {
            return Err(Domain::Control.err(
                py,
                None,
                format!("update time t = {t} s is not a finite number"),
            ));
        }
        let p = convert::vector(position, "position", Expect::Arm(n), Domain::Control)?;
        let v = convert::vector(velocity, "velocity", Expect::Arm(n), Domain::Control)?;
        let m = Measurement::new(measurement_time.unwrap_or(t), &p, &v)
            .map_err(|e| Domain::Control.err(py, None, e.to_string()))?;
        let r = guard(|| self.inner.update(t, &m).map_err(|e| errors::control(py, e)));
        self.drain(py)?;
        Ok(joint_array(py, &r?))
    }

    /// Leave a fault: forget the queue and hold where the arm was last measured (a "cleared"
    /// event). Does nothing outside a fault.
    fn clear_fault(&mut self, py: Python<'_>) -> PyResult<()> {
        guard(|| {
            self.inner.clear_fault();
            Ok(())
        })?;
        self.drain(py)
    }

    /// The state after the last call, an `armctl.ControlState` (a `str` enum: it equals its
    /// name, `c.state == "holding"`): IDLE "idle" (no move yet: holding where the arm is),
    /// MOVING "moving", HOVERING "hovering" (holding each joint at its last measured velocity,
    /// rad/s, while a new plan is made), HOLDING "holding" (the last target, rad), or FAULT
    /// "fault". Its `code` is the value `Log.state` records.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        results::control_state(py, self.inner.state().as_str())
    }

    /// The events after the first `k` (a count, dimensionless), oldest first: `events[k:]`,
    /// without copying the events before (each event is converted once, when drained). Poll
    /// with `new = c.events_since(seen); seen += len(new)`. A `k` beyond the count gives an
    /// empty list; a negative `k` raises `ControlError`.
    fn events_since<'py>(&self, py: Python<'py>, k: i64) -> PyResult<Bound<'py, PyList>> {
        if k < 0 {
            return Err(Domain::Control.setting(
                py,
                "k",
                None,
                format!("events_since(k): k = {k} is negative (a count of events)"),
            ));
        }
        let l = self.events.bind(py);
        let n = l.len();
        let k = usize::try_from(k).unwrap_or(usize::MAX).min(n);
        Ok(l.get_slice(k, n))
    }

    /// The PID gains the servo applied to `joint` (from 0) at the last tick, an
    /// `armctl.JointGains`: `kp` (N·m/rad), `ki` (N·m/(rad·s)), `kd` (N·m·s/rad): the configured
    /// gains with their schedule (the pose's inertia, the coupled-rate limit). None where
    /// `joint` is not below `dof`; a negative `joint` raises `ControlError`.
    fn gains_in_force<'py>(
        &self,
        py: Python<'py>,
        joint: i64,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        if joint < 0 {
            return Err(Domain::Control.setting(
                py,
                "joint",
                None,
                format!("gains_in_force(joint): joint = {joint} is negative (joints count from 0)"),
            ));
        }
        match usize::try_from(joint)
            .ok()
            .and_then(|j| self.inner.gains_in_force(j))
        {
            Some(g) => results::joint_gains(py, &g).map(Some),
            None => Ok(None),
        }
    }

    /// Every event since construction, oldest first: a new list of `armctl.Event`s, each with
    /// `t` (controller time, s), `kind`, `joint` and `move_id` where the event is about one
    /// joint or move (None elsewhere), and the kind's own fields as attributes (`to_dict()`
    /// gives the earlier dict):
    ///
    /// * "accepted" (a `move_to` queued): `move_id`, `time_to_go` (s);
    /// * "started" (a move became the one followed): `move_id`, `time_to_go` (s),
    ///   `min_durations` (s, array);
    /// * "alarm": `move_id`, `joint`, `integrated_error` (rad), `limit` (rad), `early`,
    ///   `drive_saturated`, `estimate_kind` ("slope" rad/s² or "speed" rad/s), `estimate`,
    ///   `eased` (the new limit, same unit);
    /// * "hover": `duration` (s);
    /// * "replan": `move_id`, `old_time_to_go`, `new_time_to_go` (s), `max_velocity` (rad/s),
    ///   `max_acceleration` (rad/s²), `relaxed` (bool), `final_velocity` (rad/s) (arrays);
    /// * "arrival" (one per joint): `move_id`, `joint`, `position_error` (target − measured,
    ///   rad), `velocity` (rad/s); when the joint is within `arrival_position` of its target
    ///   and slower than `arrival_velocity` after a move the arm then holds (none for a joint
    ///   that has not arrived when the next move starts or a fault comes), at the plan's end
    ///   for a move followed at once by another;
    /// * "stopping": `move_id`; "aborted": `move_id`, `joint`, `path_error` (rad);
    /// * "fault": `message` (text; `to_dict()`'s `"reason"`, and the deprecated `reason`),
    ///   `cause` (one of `armctl.FAULT_CAUSES`: "too_many_replans", "stale_measurement", …; the
    ///   run log's fault `cause` is the same name), `joint` where there is one, and the cause's
    ///   values;
    /// * "cleared".
    ///
    /// The binding drains the core's fixed ring after every call that can produce events
    /// (`update`, `move_to`, `move_to_pose`, `clear_fault`, `simulate`), so none is lost; the
    /// list grows with the events (a few per move). Each access returns a new list (a shallow
    /// copy: the events are made once, when drained, and shared between copies); to poll, use
    /// `events_since`.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = self.events.bind(py);
        Ok(l.get_slice(0, l.len()))
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.n()
    }

    /// Control period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// Velocity limits each move starts with, rad/s (a float array).
    #[getter]
    fn max_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.max_velocity())
    }

    /// Acceleration limits each move starts with, rad/s² (a float array; zeros until the first
    /// `update` when they come from the arm model).
    #[getter]
    fn max_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.max_acceleration())
    }

    /// Torque limits, N·m (a float array).
    #[getter]
    fn max_torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.max_torque())
    }

    /// The limits in force for the move now followed (eased by alarms): `(velocity rad/s,
    /// acceleration rad/s²)` float arrays.
    #[getter]
    fn limits_in_force<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (v, a) = self.inner.limits_in_force();
        (joint_array(py, v), joint_array(py, a))
    }

    /// The acceleration limits in force towards + and towards − (rad/s², both positive float
    /// arrays; the same with `acceleration_defaults="start_pose"` or limits given): the first is
    /// `limits_in_force`'s.
    #[getter]
    fn acceleration_limits_in_force<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (up, down) = self.inner.acceleration_limits_in_force();
        (joint_array(py, up), joint_array(py, down))
    }

    /// The alarm limits on the integrated error, rad (a float array).
    #[getter]
    fn alarm_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.alarm_error())
    }

    /// The reference of the last tick: `(position rad, velocity rad/s, acceleration rad/s²)`
    /// float arrays (zeros before the first `update`).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> Triple<'py> {
        let r = self.inner.reference();
        let p: Vec<f64> = r.iter().map(|s| s.position).collect();
        let v: Vec<f64> = r.iter().map(|s| s.velocity).collect();
        let a: Vec<f64> = r.iter().map(|s| s.acceleration).collect();
        (
            joint_array(py, &p),
            joint_array(py, &v),
            joint_array(py, &a),
        )
    }

    /// Each joint's integrated velocity error (planned minus measured position) at the last
    /// tick, rad (a float array).
    #[getter]
    fn integrated_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, &self.inner.integrated_error()[..self.n()])
    }

    /// Each joint's double integral of the velocity error at the last tick (strict or
    /// averaged), rad·s (a float array).
    #[getter]
    fn double_integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, &self.inner.double_integral()[..self.n()])
    }

    /// Whether each joint's last command was clamped at what its drive can deliver: +1 at the
    /// upper limit, −1 at the lower, 0 inside (a float array).
    #[getter]
    fn saturation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, &self.inner.saturation()[..self.n()])
    }

    /// The last torque command, N·m (a float array).
    #[getter]
    fn last_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        joint_array(py, self.inner.last_command())
    }

    /// Whether the last tick replaced the reference (a new move, replan, hover entry or exit,
    /// arrival, fault).
    #[getter]
    fn switched(&self) -> bool {
        self.inner.switched()
    }

    /// Whether the controller asks for the brakes: it has lost its measurements and is fading
    /// its commands to zero.
    #[getter]
    fn wants_brakes(&self) -> bool {
        self.inner.wants_brakes()
    }

    /// Moves waiting behind the one followed.
    #[getter]
    fn queued(&self) -> usize {
        self.inner.queued()
    }

    /// The payload identification's estimate, an `armctl.PayloadEstimate` (`mass` kg, `com`
    /// (3,) m in the flange frame, `inertia` (6,) kg·m² or None, `mass_std` kg, `com_std` (3,)
    /// m, `updates`), or None: no identification (`identify_payload=False`, or the paper's
    /// scheme), or the data do not yet tell the mass (nothing is identified before the first
    /// move; it needs motion).
    #[getter]
    fn payload_estimate(&self) -> Option<PyPayloadEstimate> {
        self.inner
            .payload_estimate()
            .map(|e| PyPayloadEstimate { inner: e })
    }

    /// The plan now followed (a hold is a stationary plan), as a `Trajectory` (its time 0 is
    /// when it started).
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.motion(py, *self.inner.trajectory())
    }

    /// Whether the controller plans third order (jerk-limited, rad/s³ bounded): `max_jerk`
    /// given, or a `max_torque_rate` in N·m/s (the jerk limits then derived from it).
    #[getter]
    fn third_order(&self) -> bool {
        self.inner.third_order()
    }

    /// The jerk limits moves are planned with, rad/s³ (one per joint; zeros when the plans are
    /// second order, and before the first `update` where they come from the torque-rate limit).
    #[getter]
    fn max_jerk<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.max_jerk())
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Controller(dof={}, dt={}, state={:?}, events={})",
            self.n(),
            self.inner.dt(),
            self.inner.state().as_str(),
            self.events.bind(py).len()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyPayloadEstimate>()?;
    m.add_class::<Log>()?;
    m.add_class::<runs::PyExternalRun>()?;
    m.add_function(wrap_pyfunction!(runs::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(runs::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(runs::oracle_time_scale, m)?)?;
    m.add_function(wrap_pyfunction!(runs::critical_payload, m)?)?;
    m.add("CONTROL_STATES", STATE_NAMES)?;
    m.add("FAULT_CAUSES", FaultReason::NAMES)?;
    Ok(())
}
