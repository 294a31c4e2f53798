//! The stall detector: a joint that does not move while its command is at the torque limit.

use super::Controller;
use crate::control::events::FaultReason;
use crate::MAX_DOF;

/// How little a joint may move, rad (m), over `stall_ticks` ticks of a move while its command
/// is at the torque limit towards its error (on [`STALL_SATURATED`] of them) to be found
/// stalled ([`FaultReason::Stalled`]).
pub const STALL_MOTION: f64 = 5e-4;

/// Ticks of the stall window on which the command must have been at the torque limit towards
/// the error.
pub const STALL_SATURATED: usize = 10;

impl Controller {
    /// The stall detector: while a move is followed, a joint that has moved less than
    /// [`STALL_MOTION`] for `stall_ticks` ticks, with its command at the torque limit towards
    /// its error on at least [`STALL_SATURATED`] of them, faults the controller, which then
    /// holds where the joint stopped. (The supervisor's alarms come sooner, but they ease the
    /// limits and replan; a joint that cannot move at all would be replanned to the floor.)
    pub(super) fn detect_stall(&mut self, t: f64, out: &[f64; MAX_DOF]) {
        let following = self.mode.following();
        for i in 0..self.n {
            if !following
                || self.settings.stall_ticks == 0
                || (self.position[i] - self.stall_from[i]).abs() > STALL_MOTION
            {
                self.stall_from[i] = self.position[i];
                self.stall_count[i] = 0;
                self.stall_pushed[i] = 0;
                continue;
            }
            self.stall_count[i] += 1;
            let clamp = self.servo.saturation(i);
            if clamp != 0.0 && clamp * (self.reference[i].position - self.position[i]) > 0.0 {
                self.stall_pushed[i] += 1;
            }
            if self.stall_count[i] >= self.settings.stall_ticks
                && self.stall_pushed[i] >= STALL_SATURATED.min(self.settings.stall_ticks)
            {
                let reason = FaultReason::Stalled {
                    joint: i,
                    ticks: self.stall_count[i],
                    pushed: self.stall_pushed[i],
                    moved: self.position[i] - self.stall_from[i],
                    command: out[i],
                };
                self.fault(t, reason);
                // held where it stopped, pushing no harder: what stops it may push it back,
                // and an integrator would wind up against that
                self.servo.freeze_integral(i, true);
                for j in 0..self.n {
                    self.stall_from[j] = self.position[j];
                    self.stall_count[j] = 0;
                    self.stall_pushed[j] = 0;
                }
                return;
            }
        }
    }
}
