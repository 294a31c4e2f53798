//! The moves: the one accepted, the ones queued behind the one followed, the one followed.

use crate::control::MotionPlan;
use crate::MAX_DOF;

/// Most moves waiting behind the one being followed.
pub const QUEUE_CAPACITY: usize = 64;

/// A move the planner accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceptedMove {
    /// Its number, from 0 in call order.
    pub id: u32,
    /// The plan as checked, from the state the queue will be in when it starts.
    pub trajectory: MotionPlan,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct QueuedMove {
    pub(super) id: u32,
    pub(super) target: [f64; MAX_DOF],
    pub(super) velocity: [f64; MAX_DOF],
    /// The final velocity the check planned (after any relaxation), rad/s.
    pub(super) planned_velocity: [f64; MAX_DOF],
    /// An automatic stop after a move that ended moving.
    pub(super) stop: bool,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct ActiveMove {
    pub(super) id: u32,
    pub(super) target: [f64; MAX_DOF],
    pub(super) velocity: [f64; MAX_DOF],
    pub(super) stop: bool,
    pub(super) alarms: u32,
}

/// The fixed ring of queued moves.
#[derive(Debug, Clone)]
pub(super) struct Queue {
    pub(super) items: [QueuedMove; QUEUE_CAPACITY],
    pub(super) start: usize,
    pub(super) len: usize,
}

impl Queue {
    pub(super) fn push(&mut self, m: QueuedMove) -> bool {
        if self.len == QUEUE_CAPACITY {
            return false;
        }
        self.items[(self.start + self.len) % QUEUE_CAPACITY] = m;
        self.len += 1;
        true
    }
    pub(super) fn pop(&mut self) -> Option<QueuedMove> {
        if self.len == 0 {
            return None;
        }
        let m = self.items[self.start];
        self.start = (self.start + 1) % QUEUE_CAPACITY;
        self.len -= 1;
        Some(m)
    }
    pub(super) fn back(&self) -> Option<&QueuedMove> {
        (self.len > 0).then(|| &self.items[(self.start + self.len - 1) % QUEUE_CAPACITY])
    }
    pub(super) fn clear(&mut self) {
        self.len = 0;
    }
}
