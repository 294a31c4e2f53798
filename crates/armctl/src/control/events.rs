//! What the controller tells: events with their times, kept in a fixed ring.

use crate::plan::PlanError;
use crate::MAX_DOF;

/// The controller's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ControlState {
    /// No measurement yet, or none since the start: it holds where the arm is.
    Idle,
    /// Following a plan.
    Moving,
    /// Holding each joint at its last measured velocity while a new plan is made.
    Hovering,
    /// Holding the target of the last move (or where a fault left it, once cleared).
    Holding,
    /// Stopped by a fault (see the fault event); commands stay finite.
    Fault,
}

impl ControlState {
    /// The lower-case name: "idle", "moving", "hovering", "holding", "fault".
    pub fn as_str(&self) -> &'static str {
        match self {
            ControlState::Idle => "idle",
            ControlState::Moving => "moving",
            ControlState::Hovering => "hovering",
            ControlState::Holding => "holding",
            ControlState::Fault => "fault",
        }
    }
}

/// Why the controller faulted.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FaultReason {
    /// A measured position or velocity was NaN or infinite.
    #[error("joint {joint}: measured {quantity} is {value}, not a finite number")]
    NonFiniteMeasurement {
        /// Joint index.
        joint: usize,
        /// "position" or "velocity".
        quantity: &'static str,
        /// The value read.
        value: f64,
    },
    /// A measured position or velocity was finite but no reading of this arm: a position more
    /// than one revolution (2π rad; 2π m for a prismatic joint) outside the joint's range, or
    /// a speed above ten times the drive's no-load speed (a hundred times the velocity limit
    /// where the drive gives none). A glitch like this would otherwise overflow the servo.
    #[error("joint {joint}: measured {quantity} {value:?} is beyond {bound:?}, not a reading of this arm")]
    ImplausibleMeasurement {
        /// Joint index.
        joint: usize,
        /// "position" or "velocity".
        quantity: &'static str,
        /// The value read, rad or rad/s (m, m/s).
        value: f64,
        /// The bound it broke, rad or rad/s (m, m/s): the nearer end of the plausible band
        /// for a position, the largest plausible speed for a velocity.
        bound: f64,
    },
    /// A joint's encoder jumped between consecutive readings by more than its tachometer says
    /// it moved: by more than [`JUMP_TOLERANCE`](super::JUMP_TOLERANCE) (rad, m) plus half the
    /// tachometer's displacement. The reading is not used (an encoder glitch, a slipped
    /// coupling).
    #[error("joint {joint}: the encoder moved {jump:?} between readings where the tachometer says {expected:?}: a glitch, the reading is not used")]
    PositionJump {
        /// Joint index.
        joint: usize,
        /// The encoder's change, rad (m).
        jump: f64,
        /// The change the tachometer's readings integrate to, rad (m).
        expected: f64,
    },
    /// A joint's tachometer disagrees with its encoder over the last
    /// [`TACHOMETER_WINDOW`](super::TACHOMETER_WINDOW) readings: the displacements differ by
    /// more than 30 % of the larger plus [`TACHOMETER_TOLERANCE`](super::TACHOMETER_TOLERANCE)
    /// (a tachometer frozen, dropped out to zero, or miswired).
    #[error("joint {joint}: over the last {window:?} s the tachometer integrates to {tachometer:?} but the encoder moved {encoder:?}: the velocity reading cannot be trusted")]
    TachometerDisagrees {
        /// Joint index.
        joint: usize,
        /// The window, s.
        window: f64,
        /// What the tachometer's readings integrate to over it, rad (m).
        tachometer: f64,
        /// What the encoder moved over it, rad (m).
        encoder: f64,
    },
    /// A joint stalled: over `ticks` ticks of a move it moved less than
    /// [`STALL_MOTION`](super::STALL_MOTION), its command at the drive's torque limit towards
    /// its error on `pushed` of them (an obstacle, a jammed gear, an end stop, a load beyond
    /// the drive).
    #[error("joint {joint}: moved {moved:?} rad (m) in {ticks} ticks of its move, pushed at its torque limit on {pushed} of them (now {command:?} N·m): stalled")]
    Stalled {
        /// Joint index.
        joint: usize,
        /// Ticks of the move it did not move.
        ticks: usize,
        /// Of them, the ticks its command was at the torque limit towards its error.
        pushed: usize,
        /// How far it moved meanwhile, rad (m).
        moved: f64,
        /// The command it was held at, N·m (N).
        command: f64,
    },
    /// `update` was called late while a move was followed: the last command stood for longer
    /// than a period plus `stale_after` (ticks missed), so the arm ran on a command computed
    /// from a reading older than allowed.
    #[error("update {gap:?} s after the last one while moving, more than the {bound:?} s allowed (dt + stale_after): ticks were missed")]
    MissedTicks {
        /// Time since the last update, s.
        gap: f64,
        /// The bound, s.
        bound: f64,
    },
    /// The servo's command for a joint was not a finite number (gains so large that its
    /// terms overflow): the last finite command is faded out instead.
    #[error("joint {joint}: the servo's command is not a finite number (its terms overflow); the last command is faded out")]
    NonFiniteCommand {
        /// Joint index.
        joint: usize,
    },
    /// The measurement was older than allowed, s.
    #[error("the measurement is {age} s old, more than the {limit} s allowed")]
    StaleMeasurement {
        /// Its age at the update, s.
        age: f64,
        /// The limit, s.
        limit: f64,
    },
    /// The measurement's time did not advance (or went back).
    #[error("the measurement's time {time} s does not follow the last one's {last} s")]
    TimeNotAdvancing {
        /// Its time, s.
        time: f64,
        /// The previous measurement's time, s.
        last: f64,
    },
    /// The next queued move could not be planned from where the arm then was.
    #[error("move {move_id}: {error}")]
    MovePlanFailed {
        /// The move.
        move_id: u32,
        /// The planner's refusal.
        error: PlanError,
    },
    /// A replan after an alarm was refused by the planner.
    #[error("replanning move {move_id}: {error}")]
    ReplanFailed {
        /// The move.
        move_id: u32,
        /// The planner's refusal.
        error: PlanError,
    },
    /// More alarms in one move than `max_replans` allows.
    #[error("joint {joint}: alarm number {alarms} in one move; at most {max} replans are allowed")]
    TooManyReplans {
        /// The joint of the last alarm.
        joint: usize,
        /// Alarms so far in the move.
        alarms: u32,
        /// The bound.
        max: u32,
    },
    /// A joint alarmed again with its limit already at the floor: it cannot move its load.
    #[error("joint {joint}: cannot follow even at the floor slope {floor} rad/s²")]
    AtFloor {
        /// The joint.
        joint: usize,
        /// Its floor, rad/s² (or rad/s for a speed).
        floor: f64,
    },
    /// The nominal model's dynamics failed at the start pose (a model holding numbers that
    /// overflow), so no default acceleration limits could be made.
    #[error("the nominal dynamics failed at the start pose: {error}")]
    NominalDynamics {
        /// The failure.
        error: crate::arm::dynamics::DynamicsError,
    },
    /// The default acceleration limits could not be made at the start pose: the joint's
    /// drive has no torque left over gravity and friction there.
    #[error("joint {joint}: the drive has {margin} N·m left over gravity and friction at the start pose; give max_acceleration")]
    NoTorqueMargin {
        /// The joint.
        joint: usize,
        /// The torque left, N·m (≤ 0).
        margin: f64,
    },
}

impl FaultReason {
    /// The reason's one name, read by the run logs, the CLI and Python (every name:
    /// [`FaultReason::NAMES`]).
    pub fn name(&self) -> &'static str {
        match self {
            FaultReason::NonFiniteMeasurement { .. } => "non_finite_measurement",
            FaultReason::ImplausibleMeasurement { .. } => "implausible_measurement",
            FaultReason::PositionJump { .. } => "position_jump",
            FaultReason::TachometerDisagrees { .. } => "tachometer_disagrees",
            FaultReason::Stalled { .. } => "stalled",
            FaultReason::MissedTicks { .. } => "missed_ticks",
            FaultReason::NonFiniteCommand { .. } => "non_finite_command",
            FaultReason::StaleMeasurement { .. } => "stale_measurement",
            FaultReason::TimeNotAdvancing { .. } => "time_not_advancing",
            FaultReason::MovePlanFailed { .. } => "move_plan_failed",
            FaultReason::ReplanFailed { .. } => "replan_failed",
            FaultReason::TooManyReplans { .. } => "too_many_replans",
            FaultReason::AtFloor { .. } => "at_floor",
            FaultReason::NominalDynamics { .. } => "nominal_dynamics",
            FaultReason::NoTorqueMargin { .. } => "no_torque_margin",
        }
    }

    /// Every reason's [`FaultReason::name`], in declaration order.
    pub const NAMES: [&'static str; 15] = [
        "non_finite_measurement",
        "implausible_measurement",
        "position_jump",
        "tachometer_disagrees",
        "stalled",
        "missed_ticks",
        "non_finite_command",
        "stale_measurement",
        "time_not_advancing",
        "move_plan_failed",
        "replan_failed",
        "too_many_replans",
        "at_floor",
        "nominal_dynamics",
        "no_torque_margin",
    ];

    /// The joint the fault names, if it names one.
    pub fn joint(&self) -> Option<usize> {
        match self {
            FaultReason::NonFiniteMeasurement { joint, .. }
            | FaultReason::ImplausibleMeasurement { joint, .. }
            | FaultReason::NonFiniteCommand { joint }
            | FaultReason::PositionJump { joint, .. }
            | FaultReason::TachometerDisagrees { joint, .. }
            | FaultReason::Stalled { joint, .. }
            | FaultReason::TooManyReplans { joint, .. }
            | FaultReason::AtFloor { joint, .. }
            | FaultReason::NoTorqueMargin { joint, .. } => Some(*joint),
            FaultReason::MovePlanFailed { error, .. } | FaultReason::ReplanFailed { error, .. } => {
                error.joint()
            }
            FaultReason::NominalDynamics { .. }
            | FaultReason::StaleMeasurement { .. }
            | FaultReason::TimeNotAdvancing { .. }
            | FaultReason::MissedTicks { .. } => None,
        }
    }
}

/// What the supervisor found a joint could do at an alarm.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Estimate {
    /// The slope it achieved, rad/s².
    Slope(f64),
    /// The speed it kept, rad/s.
    Speed(f64),
    /// The time-scaling the rest of its plan needs to fit its torque limit (dimensionless, ≥ 1):
    /// its velocity limit is divided by it, its acceleration limit by its square.
    TimeScale(f64),
}

/// What happened.
// Events live in a fixed ring, copied, never boxed: the replan's arrays set the size of all.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// A `move_to` call was checked by the planner and queued.
    Accepted {
        /// The move's number (from 0, in call order).
        move_id: u32,
        /// Its planned duration from the state it was checked from, s.
        time_to_go: f64,
    },
    /// A move became the one followed.
    Started {
        /// The move.
        move_id: u32,
        /// Its time-to-go, s.
        time_to_go: f64,
        /// Each joint's own minimum time, s (entries past the joint count are 0).
        min_durations: [f64; MAX_DOF],
    },
    /// A joint's integrated error passed its limit (or its drive stayed saturated while the
    /// error grew).
    Alarm {
        /// The move.
        move_id: u32,
        /// The joint.
        joint: usize,
        /// Its integrated velocity error, rad.
        integrated_error: f64,
        /// The limit, rad.
        limit: f64,
        /// Whether the alarm came early: the command stayed clamped while the error grew, before
        /// the error reached its limit.
        early: bool,
        /// Whether the command was clamped through the phase the estimate was fitted to: only
        /// then is the achieved slope taken as what the joint can do (otherwise the joint had
        /// more to give, and the limit in force is eased instead).
        drive_saturated: bool,
        /// What the joint was found to manage.
        estimate: Estimate,
        /// Whether the eased limit came from the estimate; otherwise (the fit could not be
        /// trusted, or the drive had more to give) the limit in force was eased.
        estimate_used: bool,
        /// The eased limit that replaces the old (rad/s² for a slope, rad/s for a speed).
        eased: f64,
    },
    /// The arm hovers while a new plan is made.
    Hover {
        /// How long, s.
        duration: f64,
    },
    /// A new plan replaced the old one.
    Replan {
        /// The move.
        move_id: u32,
        /// Time-to-go the old plan had left, s.
        old_time_to_go: f64,
        /// Time-to-go of the new plan, s.
        new_time_to_go: f64,
        /// The velocity limits it was planned with, rad/s.
        max_velocity: [f64; MAX_DOF],
        /// The acceleration limits it was planned with, rad/s².
        max_acceleration: [f64; MAX_DOF],
        /// Which joints gave up final velocity.
        relaxed: [bool; MAX_DOF],
        /// The final velocities planned, rad/s.
        final_velocity: [f64; MAX_DOF],
    },
    /// A joint arrived. At the end of a move the arm then holds: at the first tick at which it
    /// is within the controller's arrival tolerance of its target and at rest
    /// ([`ControllerConfig::arrival_position`](super::ControllerConfig::arrival_position),
    /// `arrival_velocity`; the tolerance [`evaluate`](crate::experiment::evaluate) judges by),
    /// once per joint; a joint that has not arrived when the next move starts or a fault comes
    /// is not reported. At the end of a move followed at once by another (a chained move, or
    /// braking to rest after a final velocity): at the end of its plan, wherever it is.
    Arrival {
        /// The move.
        move_id: u32,
        /// The joint.
        joint: usize,
        /// Target minus measured position, rad.
        position_error: f64,
        /// Measured velocity, rad/s.
        velocity: f64,
    },
    /// The last move ended with a non-zero velocity and nothing followed: the controller brakes
    /// the arm to rest at the acceleration limits and holds where it stops.
    Stopping {
        /// The move it follows.
        move_id: u32,
    },
    /// An alarm aborted the move ([`AlarmAction::AbortAndHold`](super::supervisor::AlarmAction)):
    /// the queue is dropped and the arm held where it was measured.
    Aborted {
        /// The move.
        move_id: u32,
        /// The joint whose error passed its limit.
        joint: usize,
        /// Its integrated (path) error, rad.
        path_error: f64,
    },
    /// The controller faulted.
    Fault {
        /// Why.
        reason: FaultReason,
    },
    /// A fault was cleared; the controller holds where the arm is.
    Cleared,
    /// The payload identification's estimate (see [`payload`](super::payload)): the first in a
    /// move, when the data first tell the mass, and one at the move's end.
    PayloadEstimate {
        /// The move.
        move_id: u32,
        /// Mass, kg.
        mass: f64,
        /// Centre of mass in the flange frame, m.
        com: [f64; 3],
        /// Standard deviation of the mass, kg.
        mass_std: f64,
    },
}

impl EventKind {
    /// The kind's name: "accepted", "started", "alarm", "hover", "replan", "arrival",
    /// "stopping", "aborted", "fault", "cleared", "payload_estimate".
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::Accepted { .. } => "accepted",
            EventKind::Started { .. } => "started",
            EventKind::Alarm { .. } => "alarm",
            EventKind::Hover { .. } => "hover",
            EventKind::Replan { .. } => "replan",
            EventKind::Arrival { .. } => "arrival",
            EventKind::Stopping { .. } => "stopping",
            EventKind::Aborted { .. } => "aborted",
            EventKind::Fault { .. } => "fault",
            EventKind::Cleared => "cleared",
            EventKind::PayloadEstimate { .. } => "payload_estimate",
        }
    }
}

/// An event and the controller time it happened at (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Controller time, s.
    pub time: f64,
    /// What happened.
    pub kind: EventKind,
}

/// Most events kept between two [`Controller::take_events`](super::Controller::take_events).
pub const EVENT_CAPACITY: usize = 1024;

/// A fixed ring of events; when full, the oldest are overwritten and counted as lost.
#[derive(Debug, Clone)]
pub(crate) struct EventRing {
    items: Box<[Event]>,
    start: usize,
    len: usize,
    lost: u64,
}

impl EventRing {
    pub fn new() -> Self {
        let blank = Event {
            time: 0.0,
            kind: EventKind::Cleared,
        };
        Self {
            items: vec![blank; EVENT_CAPACITY].into_boxed_slice(),
            start: 0,
            len: 0,
            lost: 0,
        }
    }

    pub fn push(&mut self, e: Event) {
        let cap = self.items.len();
        if self.len == cap {
            self.items[self.start] = e;
            self.start = (self.start + 1) % cap;
            self.lost += 1;
        } else {
            self.items[(self.start + self.len) % cap] = e;
            self.len += 1;
        }
    }

    pub fn iter(&self) -> impl Iterator<Item = &Event> {
        let cap = self.items.len();
        (0..self.len).map(move |k| &self.items[(self.start + k) % cap])
    }

    pub fn drain_into(&mut self, out: &mut Vec<Event>) {
        out.extend(self.iter().copied());
        self.start = 0;
        self.len = 0;
    }

    pub fn lost(&self) -> u64 {
        self.lost
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::dynamics::DynamicsError;

    /// One reason of every kind, in declaration order.
    fn one_of_each() -> Vec<FaultReason> {
        let plan = PlanError::InvalidOption {
            name: "daring_fraction",
            value: 2.0,
        };
        let dynamics = DynamicsError::Length {
            what: "q",
            expected: 6,
            got: 5,
        };
        vec![
            FaultReason::NonFiniteMeasurement {
                joint: 1,
                quantity: "position",
                value: f64::NAN,
            },
            FaultReason::ImplausibleMeasurement {
                joint: 1,
                quantity: "velocity",
                value: 1e9,
                bound: 1e3,
            },
            FaultReason::PositionJump {
                joint: 1,
                jump: 0.5,
                expected: 0.001,
            },
            FaultReason::TachometerDisagrees {
                joint: 1,
                window: 0.05,
                tachometer: 0.1,
                encoder: 0.0,
            },
            FaultReason::Stalled {
                joint: 1,
                ticks: 500,
                pushed: 400,
                moved: 0.0,
                command: 10.0,
            },
            FaultReason::MissedTicks {
                gap: 0.1,
                bound: 0.006,
            },
            FaultReason::NonFiniteCommand { joint: 1 },
            FaultReason::StaleMeasurement {
                age: 0.1,
                limit: 0.005,
            },
            FaultReason::TimeNotAdvancing {
                time: 1.0,
                last: 1.0,
            },
            FaultReason::MovePlanFailed {
                move_id: 0,
                error: plan,
            },
            FaultReason::ReplanFailed {
                move_id: 0,
                error: plan,
            },
            FaultReason::TooManyReplans {
                joint: 1,
                alarms: 9,
                max: 8,
            },
            FaultReason::AtFloor {
                joint: 1,
                floor: 0.01,
            },
            FaultReason::NominalDynamics { error: dynamics },
            FaultReason::NoTorqueMargin {
                joint: 1,
                margin: -1.0,
            },
        ]
    }

    /// Each name is its variant's identifier in snake case, derived here from the `Debug`
    /// output (independently of the hand-written match), the names are distinct, and `NAMES`
    /// lists them all. Catches a name copied to the wrong variant, a variant added without
    /// its own name, or a list that falls behind the enum.
    #[test]
    fn every_fault_reason_has_its_own_name() {
        let reasons = one_of_each();
        assert_eq!(reasons.len(), FaultReason::NAMES.len());
        for (r, listed) in reasons.iter().zip(FaultReason::NAMES) {
            let debug = format!("{r:?}");
            let ident = debug.split([' ', '{', '(']).next().unwrap();
            let mut snake = String::new();
            for (i, c) in ident.chars().enumerate() {
                if c.is_ascii_uppercase() && i > 0 {
                    snake.push('_');
                }
                snake.push(c.to_ascii_lowercase());
            }
            assert_eq!(r.name(), snake, "{debug}");
            assert_eq!(r.name(), listed, "NAMES out of order at {debug}");
        }
        let mut names = FaultReason::NAMES.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(
            names.len(),
            FaultReason::NAMES.len(),
            "a name is used twice"
        );
    }
}
