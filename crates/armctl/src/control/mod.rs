//! The closed loop of chapters 4, 6 and 7: the servo, the tracking supervisor and the controller.
//!
//! A [`Controller`] reads what a real arm gives — measured joint positions and velocities with
//! their time ([`Measurement`](crate::signals::Measurement)) — and writes joint torque commands
//! ([`Torques`](crate::signals::Torques)), once a tick, through [`Controller::update`]. It knows
//! the arm only through its nominal [`ArmModel`](crate::arm::ArmModel) (links, drives, ranges);
//! it never sees the simulated plant, so the same controller drives the built-in plant, a
//! MuJoCo model or hardware. This module imports `plan` and `arm`, never `sim`.
//!
//! # One tick
//!
//! 1. The reading is checked: NaN or infinite values, a position a revolution outside the range
//!    or a speed ten times the drive's, an encoder that jumps where the tachometer says the
//!    joint did not move, a tachometer that disagrees with the encoder over the last 50 ms, a
//!    time that goes back, or one older than `stale_after`, fault the controller (it then holds,
//!    or fades its command out while it has no good reading); so does an `update` late by more
//!    than a period plus `stale_after` while a move is followed (ticks missed).
//! 2. The state machine moves on: a hover ends and the new plan takes over; a move ends (its
//!    arrival is reported per joint) and the next queued one starts from the end state of the
//!    last, so chained calls make one smooth motion; a last move that ends moving brakes to rest.
//! 3. The reference `(p_d, v_d, a_d)` is the plan sampled at `t` (a hover: the last measured
//!    velocity held; a hold: the target at rest). The plans are second order (the paper's), or
//!    third order — jerk-limited, a [`MotionPlan::Third`] — where the controller is given jerk
//!    limits or a torque-rate limit ([`JerkLimits`]): then every move and replan starts from the
//!    reference's acceleration, the hover follows the old plan moved to the measured state, and
//!    the reference's acceleration never steps.
//! 4. The [supervisor](supervisor) compares each joint's integrated error with its limit and,
//!    on an alarm, estimates what the joint can do, eases it off by 20 % and replans *every*
//!    joint from the measured state, so that all still arrive together; over-constrained joints
//!    give up final velocity, never position.
//! 5. The [servo] turns the reference and the reading into torques.
//!
//! # States
//!
//! [`ControlState`]: idle (no move yet: it holds where the arm is), moving, hovering (holding
//! each joint at its last measured velocity while the new plan is made: the paper's remedy for
//! a planner that took 20 ms), holding (the last target), fault.
//!
//! # Real-time discipline
//!
//! [`Controller::update`] allocates nothing, takes no lock, does no I/O and does bounded work
//! (one plan of at most [`MAX_DOF`](crate::MAX_DOF) joints on a replan, a least-squares fit of at most
//! [`HISTORY`](supervisor::HISTORY) samples per alarming joint). Events go into a fixed ring of
//! [`EVENT_CAPACITY`](events::EVENT_CAPACITY) that the caller drains. The same readings give
//! the same commands, bit for bit.

// `!(x > 0.0)` is meant: it is true for NaN as well. Joint loops index several parallel arrays.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

mod averager;
pub mod baseline;
mod controller;
mod events;
pub mod limits;
mod motion;
pub mod observer;
pub mod payload;
pub mod servo;
pub mod supervisor;

pub use averager::{MemoryTooLong, RunningAverager};
pub use controller::{
    AccelerationDefaults, AcceptedMove, Controller, ControllerConfig, Gains, JerkLimits,
    ARRIVAL_POSITION, ARRIVAL_VELOCITY, DEFAULT_ALARM_ERROR, HOLD_LOST, INTEGRAL_CLOSING_HORIZON,
    JERK_RATE_FRACTION, JUMP_TOLERANCE, QUEUE_CAPACITY, STALL_MOTION, STALL_SATURATED,
    TACHOMETER_TOLERANCE, TACHOMETER_WINDOW,
};
pub use events::{ControlState, Estimate, Event, EventKind, FaultReason, EVENT_CAPACITY};
pub use motion::MotionPlan;
pub use observer::{Observer, ObserverOptions};
pub use payload::{
    ParameterSet, PayloadError, PayloadEstimate, PayloadEstimator, PayloadEstimatorOptions,
    PAYLOAD_PARAMETERS,
};
pub use servo::{FeedForward, IntegralMode, JointGains, ServoOptions, Smoothing, VelocitySource};
pub use supervisor::{AlarmAction, SupervisorMode, SupervisorOptions};

/// Why a call to the controller was refused. The controller is left as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A vector has the wrong number of entries.
    #[error("{what} has {got} entries, the arm has {expected} joints")]
    Length {
        /// Which argument.
        what: &'static str,
        /// Joints of the arm.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// An input is NaN or infinite.
    #[error("joint {joint}: {quantity} is {value}, not a finite number")]
    NotFinite {
        /// Joint index.
        joint: usize,
        /// Which input.
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// A configuration value is out of range.
    #[error(transparent)]
    InvalidConfig(#[from] crate::InvalidSetting),
    /// The planner refused the move.
    #[error(transparent)]
    Plan(#[from] crate::plan::PlanError),
    /// Inverse kinematics found no configuration for the pose.
    #[error("inverse kinematics: {0}")]
    Ik(#[from] crate::arm::IkError),
    /// A move of a named frame was asked that the controller cannot make: the model has no such
    /// frame, or it is not carried by the last joint (only such a frame's pose fixes the
    /// flange's).
    #[error("frame '{frame}': {reason}")]
    Frame {
        /// The frame's name.
        frame: String,
        /// Why.
        reason: String,
    },
    /// The arm model is invalid.
    #[error(transparent)]
    Model(#[from] crate::arm::ModelError),
    /// The nominal dynamics failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] crate::arm::dynamics::DynamicsError),
    /// The arm model gives a joint no inertia at the home pose (no mass beyond it, no drive
    /// armature: a URDF without inertial data), so the gains and the acceleration limit the
    /// controller derives from the model would be zero and infinite; refused unless both are
    /// given (`gains = Gains::Custom(…)` and `max_acceleration`).
    #[error("joint {joint}: the arm model gives it no inertia (no mass beyond it, no drive armature), so its {missing} cannot be derived from the model; give {missing}, or the model's inertial data")]
    NoInertia {
        /// Joint index.
        joint: usize,
        /// What must then be given: "gains", "max_acceleration" or "gains and max_acceleration".
        missing: &'static str,
    },
    /// A move's target (or the way to it) is a pose where a joint's drive has no torque left
    /// over gravity and friction for the acceleration limits the model gives
    /// ([`AccelerationDefaults::PerMove`]): the drive cannot hold the arm there.
    #[error("joint {joint}: no torque margin on the move's way ({margin} N·m left after gravity and friction at its limit speed): the drive cannot hold the arm there; give max_acceleration, or a reachable target")]
    NoTorqueMargin {
        /// The joint.
        joint: usize,
        /// The torque left, N·m (≤ 0).
        margin: f64,
    },
    /// A move was asked before the first `update`: the controller does not know where the arm is.
    #[error("no measurement yet: call update once before the first move, so the controller knows where the arm is")]
    NotStarted,
    /// A move was asked while the controller is in fault: clear it first.
    #[error("the controller is in fault; clear_fault() first")]
    Faulted,
    /// The move queue is full.
    #[error("the move queue is full ({capacity} moves)")]
    QueueFull {
        /// Its capacity.
        capacity: usize,
    },
    /// `update` was called with a time that is NaN or infinite.
    #[error("update time {value} s is not a finite number")]
    NonFiniteTime {
        /// The time given, s.
        value: f64,
    },
    /// `update` was called with a time that does not advance.
    #[error("update time {time} s does not advance past the last one, {last} s")]
    TimeNotAdvancing {
        /// The time given, s.
        time: f64,
        /// The last update's time, s.
        last: f64,
    },
}

/// What the experiment loop (or a bridge to MuJoCo or hardware) needs of anything that turns
/// measurements into torques: the paper's [`Controller`], and the baselines it is compared
/// with ([`baseline`]).
pub trait JointController {
    /// One tick at controller time `t` (s): the torque command (N·m) for the next period.
    fn update(
        &mut self,
        t: f64,
        measurement: &crate::signals::Measurement,
    ) -> Result<crate::signals::Torques, ControlError>;
    /// The reference of the last tick (rad, rad/s, rad/s²), one per joint.
    fn reference(&self) -> &[crate::plan::JointState];
    /// The state after the last tick.
    fn state(&self) -> ControlState;
    /// Whether the last tick replaced the reference (a switch, for the bumpless check).
    fn switched(&self) -> bool {
        false
    }
    /// Move the events since the last call into `out`.
    fn take_events(&mut self, out: &mut Vec<Event>) {
        let _ = out;
    }
    /// Integrated velocity error of each joint at the last tick, rad (entries past the joint
    /// count are 0).
    fn integrated_error(&self) -> [f64; crate::MAX_DOF];
    /// Whether each joint's last command was clamped at what its drive can deliver: +1 at the
    /// upper limit, −1 at the lower, 0 inside (entries past the joint count are 0).
    fn saturation(&self) -> [f64; crate::MAX_DOF];
}

impl JointController for Controller {
    fn update(
        &mut self,
        t: f64,
        measurement: &crate::signals::Measurement,
    ) -> Result<crate::signals::Torques, ControlError> {
        Controller::update(self, t, measurement)
    }
    fn reference(&self) -> &[crate::plan::JointState] {
        Controller::reference(self)
    }
    fn state(&self) -> ControlState {
        Controller::state(self)
    }
    fn switched(&self) -> bool {
        Controller::switched(self)
    }
    fn take_events(&mut self, out: &mut Vec<Event>) {
        Controller::take_events(self, out)
    }
    fn integrated_error(&self) -> [f64; crate::MAX_DOF] {
        Controller::integrated_error(self)
    }
    fn saturation(&self) -> [f64; crate::MAX_DOF] {
        Controller::saturation(self)
    }
}
