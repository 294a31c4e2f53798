//! What a controller shows of itself: its limits and settings in force, its reference, its
//! errors, its queue and its events.

use super::*;

impl Controller {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }
    /// Control period, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The nominal arm model.
    pub fn model(&self) -> &ArmModel {
        &self.model
    }
    /// The state now.
    pub fn state(&self) -> ControlState {
        self.mode.state()
    }
    /// Velocity limits each move starts with, rad/s.
    pub fn max_velocity(&self) -> &[f64] {
        &self.settings.base_vmax[..self.n]
    }
    /// Acceleration limits each move starts with, rad/s² (zeros until the first measurement
    /// when they come from the model).
    pub fn max_acceleration(&self) -> &[f64] {
        &self.settings.base_amax[..self.n]
    }
    /// Torque limits, N·m.
    pub fn max_torque(&self) -> &[f64] {
        &self.settings.tmax[..self.n]
    }
    /// Torque-rate limit of `joint`, N·m/s (∞: none).
    pub fn max_torque_rate(&self, joint: usize) -> f64 {
        self.servo.max_step(joint) / self.dt
    }
    /// The limits in force for the move now followed (eased by alarms): velocity (rad/s) and
    /// acceleration (rad/s²).
    pub fn limits_in_force(&self) -> (&[f64], &[f64]) {
        (&self.vmax[..self.n], &self.amax[..self.n])
    }
    /// The acceleration limits in force towards + and towards − (rad/s², both positive; the
    /// same where the limits are symmetric): what [`limits_in_force`](Self::limits_in_force)
    /// gives is the first.
    pub fn acceleration_limits_in_force(&self) -> (&[f64], &[f64]) {
        (&self.amax[..self.n], &self.adown[..self.n])
    }
    /// The alarm limits on the integrated error, rad.
    pub fn alarm_error(&self) -> &[f64] {
        &self.settings.alarm_error[..self.n]
    }
    /// The gains in force for `joint` at the last tick (N·m/rad, N·m/(rad·s), N·m·s/rad): the
    /// configured gains with their schedule (the pose's inertia, the coupled-rate limit);
    /// `None` where `joint` is not below [`Controller::dof`].
    pub fn gains_in_force(&self, joint: usize) -> Option<JointGains> {
        (joint < self.n).then(|| self.servo.gains(joint))
    }
    /// The rate of the derivative loop's fastest coupled mode found at the last tick, before
    /// the limit (1/s; 0 where [`ServoOptions::coupled_rate_limit`](crate::control::ServoOptions::coupled_rate_limit) is off).
    pub fn coupled_rate(&self) -> f64 {
        self.coupled_rate
    }
    /// The reference (planned position rad, velocity rad/s, acceleration rad/s²) of the last
    /// tick.
    pub fn reference(&self) -> &[JointState] {
        &self.reference[..self.n]
    }
    /// The plan now followed (or the hold, as a stationary plan): second order, or third where
    /// the controller plans jerk-limited ([`JerkLimits`]).
    pub fn trajectory(&self) -> &MotionPlan {
        &self.plan
    }
    /// Each joint's integrated velocity error at the last tick, rad.
    pub fn integrated_error(&self) -> [f64; MAX_DOF] {
        core::array::from_fn(|i| {
            if i < self.n {
                self.servo.integrated_error(i)
            } else {
                0.0
            }
        })
    }
    /// Whether each joint's last command was clamped at what its drive can deliver: +1 at the
    /// upper limit, −1 at the lower, 0 inside.
    pub fn saturation(&self) -> [f64; MAX_DOF] {
        core::array::from_fn(|i| {
            if i < self.n {
                self.servo.saturation(i)
            } else {
                0.0
            }
        })
    }
    /// Each joint's double integral at the last tick (strict or averaged), rad·s.
    pub fn double_integral(&self) -> [f64; MAX_DOF] {
        core::array::from_fn(|i| {
            if i < self.n {
                self.servo.double_integral(i)
            } else {
                0.0
            }
        })
    }
    /// The last command, N·m.
    pub fn last_command(&self) -> &Torques {
        &self.command
    }
    /// Whether the last tick replaced the reference (a new move, replan, hover entry or exit,
    /// arrival, fault): the ticks the bumpless switching is judged on.
    pub fn switched(&self) -> bool {
        self.switched
    }
    /// Whether the controller asks for the brakes: it has lost its measurements and is
    /// fading its commands to zero, or in a fault a joint was carried more than [`HOLD_LOST`]
    /// alarm limits from where it is held (holding has failed; until `clear_fault`).
    pub fn wants_brakes(&self) -> bool {
        self.wants_brakes
    }
    /// Moves waiting behind the one followed.
    pub fn queued(&self) -> usize {
        self.queue.len
    }
    /// The events since the last [`Controller::take_events`], oldest first.
    pub fn events(&self) -> impl Iterator<Item = &Event> {
        self.events.iter()
    }
    /// Move the events out into `out` (appended), emptying the controller's ring.
    pub fn take_events(&mut self, out: &mut Vec<Event>) {
        self.events.drain_into(out);
    }
    /// Events overwritten because nobody took them in time.
    pub fn events_lost(&self) -> u64 {
        self.events.lost()
    }

    /// How moves are planned (synchronisation policy, shape, illogical calls).
    pub fn plan_options(&self) -> &PlanOptions {
        &self.settings.plan_options
    }

    /// Whether this controller's plans are third order ([`JerkLimits`]).
    pub fn third_order(&self) -> bool {
        self.settings.third_order
    }

    /// The jerk limits moves are planned with, rad/s³ (third order; zeros in second order, and
    /// until the first measurement where they come from the torque-rate limit).
    pub fn max_jerk(&self) -> &[f64] {
        &self.settings.base_jerk[..self.n]
    }
}
