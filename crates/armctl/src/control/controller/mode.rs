//! The controller's mode, each with its own data, and the hover's reference.

use super::queue::ActiveMove;
use crate::control::events::ControlState;
use crate::plan::JointState;
use crate::MAX_DOF;

/// Where the controller is. The mode carries what belongs to it alone: the position held
/// (rad), the move followed, the hover's reference; [`Controller::enter`](super::Controller)
/// is the one way into a mode.
#[derive(Debug, Clone, Copy)]
pub(super) enum Mode {
    /// No move yet: holding where the first reading found the arm (zeros before it).
    Idle { hold: [f64; MAX_DOF] },
    /// At rest after a move (or an aborted one), holding `hold`; `arrival`: the joints of the
    /// move just ended that are still to be reported arrived.
    Holding {
        hold: [f64; MAX_DOF],
        arrival: Option<PendingArrival>,
    },
    /// Following the plan of `active`.
    Moving { active: ActiveMove },
    /// Holding the reference of `hover` while the replan of `active` (the controller's pending
    /// plan) waits for its start.
    Hovering { active: ActiveMove, hover: Hover },
    /// Holding where the fault found the arm; `hold_lost`: a joint was carried more than
    /// [`HOLD_LOST`](super::HOLD_LOST) alarm limits from it since (the brakes are asked until
    /// the fault is cleared).
    Fault {
        hold: [f64; MAX_DOF],
        hold_lost: bool,
    },
}

impl Mode {
    /// The state as the public API names it.
    pub(super) fn state(&self) -> ControlState {
        match self {
            Mode::Idle { .. } => ControlState::Idle,
            Mode::Holding { .. } => ControlState::Holding,
            Mode::Moving { .. } => ControlState::Moving,
            Mode::Hovering { .. } => ControlState::Hovering,
            Mode::Fault { .. } => ControlState::Fault,
        }
    }

    /// The position held (rad), in the modes that hold one.
    pub(super) fn hold(&self) -> Option<&[f64; MAX_DOF]> {
        match self {
            Mode::Idle { hold } | Mode::Holding { hold, .. } | Mode::Fault { hold, .. } => {
                Some(hold)
            }
            Mode::Moving { .. } | Mode::Hovering { .. } => None,
        }
    }

    /// The move followed (moving or hovering).
    pub(super) fn active(&self) -> Option<ActiveMove> {
        match self {
            Mode::Moving { active } | Mode::Hovering { active, .. } => Some(*active),
            _ => None,
        }
    }

    /// Whether a move is followed (moving or hovering).
    pub(super) fn following(&self) -> bool {
        matches!(self, Mode::Moving { .. } | Mode::Hovering { .. })
    }

    /// Whether the servo holds (the arm is not following a move).
    pub(super) fn holding(&self) -> bool {
        !self.following()
    }
}

/// The joints of a move that has ended, holding at its target, whose arrival is still to be
/// reported (once each is within the arrival tolerance of `target`, rad), and the move's id.
#[derive(Debug, Clone, Copy)]
pub(super) struct PendingArrival {
    pub(super) move_id: u32,
    pub(super) target: [f64; MAX_DOF],
    pub(super) joints: [bool; MAX_DOF],
}

/// The hover's reference while a replan is made: from `t0` (s, controller time) each joint
/// holds its velocity from the measured state, or, where holding it would carry the joint past
/// its target before the new plan starts at `until` (s), brakes evenly to rest at the target.
/// In third order (`follow`) each joint instead goes on along the plan it was following, moved
/// to the measured state: the old plan's reference from `plan_time` (s into it) plus the
/// offsets `p` (rad) and `v` (rad/s) the measured state had from it, so the acceleration goes
/// on without a step and the plan's own approach to the target is kept.
#[derive(Debug, Clone, Copy)]
pub(super) struct Hover {
    /// Start of the hover, s.
    pub(super) t0: f64,
    /// When the new plan takes over, s.
    pub(super) until: f64,
    /// Each joint's state at the start: position (rad), velocity (rad/s); in third order the
    /// offsets from the old plan.
    pub(super) p: [f64; MAX_DOF],
    pub(super) v: [f64; MAX_DOF],
    /// The hover's acceleration, rad/s²: zero (the velocity held) unless holding it would carry
    /// the joint past its target before the new plan takes over.
    pub(super) a: [f64; MAX_DOF],
    /// When (s into the hover) a braking hover comes to rest (∞: it does not brake).
    pub(super) stop: [f64; MAX_DOF],
    /// Third order: the old plan followed, shifted by the offsets.
    pub(super) follow: bool,
    /// Third order: the old plan's time at the hover's start, s.
    pub(super) plan_time: f64,
}

impl Hover {
    /// The reference of joint `i` at `tau` s into the hover: the velocity held, or an even
    /// braking to rest at the target (second order; see [`Hover::follow_state`] for third).
    pub(super) fn state(&self, i: usize, tau: f64) -> JointState {
        let (p, v, a) = (self.p[i], self.v[i], self.a[i]);
        let t = tau.min(self.stop[i]);
        JointState {
            position: p + v * t + 0.5 * a * t * t,
            velocity: v + a * t,
            acceleration: if tau < self.stop[i] { a } else { 0.0 },
        }
    }

    /// Third order: joint `i`'s reference at `tau` s into the hover from the old plan's state
    /// `old` at that time (its `plan_time + tau`).
    pub(super) fn follow_state(&self, i: usize, tau: f64, old: JointState) -> JointState {
        JointState {
            position: old.position + self.p[i] + self.v[i] * tau,
            velocity: old.velocity + self.v[i],
            acceleration: old.acceleration,
        }
    }
}
