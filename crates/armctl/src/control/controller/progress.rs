//! Going through the queue: the first measurement, the move in force advanced tick by tick,
//! its arrivals reported, the next move started and planned.

use super::*;

impl Controller {
    /// The first good measurement: hold there; make the default accelerations.
    pub(super) fn start(&mut self, t: f64) {
        let n = self.n;
        self.started = true;
        // the mode stays (idle, or a fault of the readings before this one): it holds here
        if let Mode::Idle { hold } | Mode::Holding { hold, .. } | Mode::Fault { hold, .. } =
            &mut self.mode
        {
            *hold = self.position;
        }
        *self.plan = MotionPlan::stationary(&self.position[..n]);
        self.plan_start = t;
        if !self.settings.amax_given {
            let mut a = [0.0; MAX_DOF];
            match default_accelerations(
                &self.model,
                &self.position[..n],
                &self.settings.base_vmax[..n],
                &self.settings.tmax[..n],
                self.settings.acceleration_margin,
                &mut a[..n],
            ) {
                Ok(()) => self.settings.base_amax = a,
                Err(MarginError::NoMargin { joint, margin }) => {
                    self.fault(t, FaultReason::NoTorqueMargin { joint, margin });
                    return;
                }
                Err(MarginError::Dynamics(error)) => {
                    self.fault(t, FaultReason::NominalDynamics { error });
                    return;
                }
            }
        }
        if self.settings.third_order && self.settings.jerk_given.is_none() && !self.derive_jerk(t) {
            return;
        }
        self.vmax = self.settings.base_vmax;
        self.amax = self.settings.base_amax;
        self.adown = self.settings.base_amax;
        self.move_amax = self.settings.base_amax;
        self.move_adown = self.settings.base_amax;
        self.servo.realign();
    }

    /// The jerk limits from the torque-rate limits at the first measured pose
    /// ([`JerkLimits::FromTorqueRate`]): [`JERK_RATE_FRACTION`] of each joint's rate over its
    /// effective inertia (the mass matrix's diagonal plus the armature), at most its acceleration
    /// limit reached in one period (also where it has no rate limit). False (and a fault)
    /// where the nominal dynamics cannot be evaluated there.
    pub(super) fn derive_jerk(&mut self, t: f64) -> bool {
        let n = self.n;
        let mut m = [0.0; MAX_DOF * MAX_DOF];
        if let Err(error) = mass_matrix_from(
            &self.model,
            &self.settings.chain,
            &self.position[..n],
            &mut m[..n * n],
        ) {
            self.fault(t, FaultReason::NominalDynamics { error });
            return false;
        }
        for i in 0..n {
            let inertia = m[i * n + i] + self.model.joints()[i].drive.armature();
            let fastest = self.settings.base_amax[i] / self.dt;
            let j = if inertia > 0.0 {
                JERK_RATE_FRACTION * self.settings.torque_rate[i] / inertia
            } else {
                f64::INFINITY
            };
            self.settings.base_jerk[i] = j
                .min(fastest)
                .clamp(crate::plan::MIN_LIMIT_3, crate::plan::MAX_MAGNITUDE_3);
        }
        true
    }

    /// The acceleration limits a move from `p0` to `target` (rad) starts with, towards + and
    /// towards − (rad/s², positive): the settings' own (given, or from the start pose, the same
    /// both ways), or per move and direction ([`AccelerationDefaults::PerMove`]) what the
    /// model's margin allows at the move's start, middle and target poses.
    pub(super) fn move_accelerations(
        &self,
        p0: &[f64; MAX_DOF],
        target: &[f64; MAX_DOF],
    ) -> Result<([f64; MAX_DOF], [f64; MAX_DOF]), MarginError> {
        let s = &self.settings;
        if s.amax_given || s.acceleration_defaults == AccelerationDefaults::StartPose {
            return Ok((s.base_amax, s.base_amax));
        }
        let n = self.n;
        let mid: [f64; MAX_DOF] = core::array::from_fn(|i| 0.5 * (p0[i] + target[i]));
        let (mut up, mut down) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
        directional_accelerations(
            &self.model,
            &[&p0[..n], &mid[..n], &target[..n]],
            &s.base_vmax[..n],
            &s.tmax[..n],
            s.acceleration_margin,
            &mut up[..n],
            &mut down[..n],
        )?;
        Ok((up, down))
    }

    /// Moves on through the state machine: hover ending, moves ending and starting.
    pub(super) fn advance(&mut self, t: f64) {
        if matches!(self.mode, Mode::Fault { .. }) {
            return;
        }
        if let Mode::Hovering { active, hover } = self.mode {
            if t >= hover.until {
                core::mem::swap(&mut self.plan, &mut self.pending);
                self.plan_start = hover.until;
                self.enter(Mode::Moving { active });
            }
        }
        // a bounded number of moves may end in one tick (zero-length moves)
        for _ in 0..=QUEUE_CAPACITY + 1 {
            match self.mode {
                Mode::Idle { hold } | Mode::Holding { hold, .. } => {
                    if self.queue.len == 0 {
                        return;
                    }
                    let (p, v) = (hold, [0.0; MAX_DOF]);
                    if !self.start_next(t, t, p, v, [0.0; MAX_DOF]) {
                        return;
                    }
                }
                Mode::Moving { active } => {
                    let end = self.plan_start + self.plan.duration();
                    if t < end {
                        return;
                    }
                    let arrival = self.ended_move();
                    let n = self.n;
                    let p = core::array::from_fn(|i| {
                        if i < n {
                            self.plan.final_position(i)
                        } else {
                            0.0
                        }
                    });
                    let v: [f64; MAX_DOF] = core::array::from_fn(|i| {
                        if i < n {
                            self.plan.final_velocity(i)
                        } else {
                            0.0
                        }
                    });
                    let a: [f64; MAX_DOF] = core::array::from_fn(|i| {
                        if i < n {
                            self.plan.final_acceleration(i)
                        } else {
                            0.0
                        }
                    });
                    let (stopped_move, id) = (active.stop, active.id);
                    if self.queue.len == 0 {
                        if v[..n].iter().any(|&x| x != 0.0) && !stopped_move {
                            // brake to rest where the deceleration limits take it
                            let mut target = p;
                            for i in 0..n {
                                let brake = if v[i] > 0.0 {
                                    self.move_adown[i]
                                } else {
                                    self.move_amax[i]
                                };
                                // third order: the acceleration ramps to the brake's and back
                                let ramp = if self.settings.third_order {
                                    v[i] * brake / (2.0 * self.settings.base_jerk[i])
                                } else {
                                    0.0
                                };
                                target[i] = (p[i] + v[i] * v[i].abs() / (2.0 * brake) + ramp)
                                    .clamp(self.settings.pmin[i], self.settings.pmax[i]);
                            }
                            self.queue.push(QueuedMove {
                                id,
                                target,
                                velocity: [0.0; MAX_DOF],
                                planned_velocity: [0.0; MAX_DOF],
                                stop: true,
                            });
                            self.emit(t, EventKind::Stopping { move_id: id });
                        } else {
                            if let Some(a) = &arrival {
                                self.report_payload(t, a.move_id);
                            }
                            self.enter(Mode::Holding { hold: p, arrival });
                            return;
                        }
                    }
                    // the move is followed at once by the next (or by braking to rest): its
                    // joints arrive at its end, wherever they are
                    if let Some(mut a) = arrival {
                        self.report_arrivals(t, &mut a, true);
                        self.report_payload(t, a.move_id);
                    }
                    if !self.start_next(t, end, p, v, a) {
                        return;
                    }
                }
                _ => return,
            }
        }
    }

    /// The joints of the move that ends now, to be reported arrived (`None` for the braking
    /// that follows a move's final velocity).
    pub(super) fn ended_move(&self) -> Option<PendingArrival> {
        let c = self.mode.active().filter(|c| !c.stop)?;
        let mut joints = [false; MAX_DOF];
        joints[..self.n].fill(true);
        Some(PendingArrival {
            move_id: c.id,
            target: c.target,
            joints,
        })
    }

    /// Report the payload estimate at the end of move `move_id`, where there is one.
    pub(super) fn report_payload(&mut self, t: f64, move_id: u32) {
        if let Some(e) = self.payload_estimate() {
            self.emit(
                t,
                EventKind::PayloadEstimate {
                    move_id,
                    mass: e.mass,
                    com: e.com,
                    mass_std: e.mass_std,
                },
            );
        }
    }

    /// The rate (1/s) of the derivative loop's fastest coupled mode with the gains scaled by
    /// `scale`: the largest eigenvalue of M⁻¹·K_d (M the pose's mass matrix with armature,
    /// factored this tick), by power iteration on K_d^½·M⁻¹·K_d^½ from the last tick's mode
    /// `which` (0: the scheduled gains', 1: the limited ones').
    /// Each joint's gains are made for its own inertia M_ii, where the loop's rate is
    /// K_d,i/M_ii; where joints share their links (the Panda's first and third axes nearly in
    /// line), M⁻¹ is large along their difference and the shared mode runs faster than any
    /// joint's own.
    pub(super) fn fastest_coupled_rate(&mut self, scale: &[f64; MAX_DOF], which: usize) -> f64 {
        let n = self.n;
        let root: [f64; MAX_DOF] = core::array::from_fn(|i| {
            if i < n {
                (self.servo.base_gains(i).derivative * scale[i])
                    .max(0.0)
                    .sqrt()
            } else {
                0.0
            }
        });
        let mut x = self.coupled_mode[which];
        let norm = x[..n].iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm > 0.0) || !norm.is_finite() {
            x = [1.0 / (n as f64).sqrt(); MAX_DOF];
        } else {
            for v in &mut x[..n] {
                *v /= norm;
            }
        }
        let mut rate = 0.0;
        for _ in 0..COUPLED_ITERATIONS {
            let mut y: [f64; MAX_DOF] = core::array::from_fn(|i| root[i] * x[i]);
            crate::linalg::cholesky_solve(&self.factor, n, n, &mut y[..n]);
            for i in 0..n {
                y[i] *= root[i];
            }
            rate = (0..n).map(|i| x[i] * y[i]).sum::<f64>();
            let norm = y[..n].iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(norm > 0.0) || !norm.is_finite() {
                return 0.0;
            }
            for i in 0..n {
                x[i] = y[i] / norm;
            }
        }
        self.coupled_mode[which] = x;
        rate
    }

    /// Report the arrival of each joint of `a` that is within the arrival tolerance of its
    /// target and at rest (by the velocity reading: an observer's estimate lags and carries the
    /// nominal model's errors), or of every one still pending where `all`.
    pub(super) fn report_arrivals(&mut self, t: f64, a: &mut PendingArrival, all: bool) {
        for j in 0..self.n {
            if !a.joints[j] {
                continue;
            }
            let velocity = self.velocity[j];
            let error = a.target[j] - self.position[j];
            if all
                || (error.abs() <= self.settings.arrival_position
                    && velocity.abs() <= self.settings.arrival_velocity)
            {
                a.joints[j] = false;
                self.emit(
                    t,
                    EventKind::Arrival {
                        move_id: a.move_id,
                        joint: j,
                        position_error: error,
                        velocity,
                    },
                );
            }
        }
    }

    /// Start the next queued move at `start` (s) from the reference state (p, v, a); false (and
    /// a fault) when the planner refuses it there.
    pub(super) fn start_next(
        &mut self,
        t: f64,
        start: f64,
        p: [f64; MAX_DOF],
        v: [f64; MAX_DOF],
        a: [f64; MAX_DOF],
    ) -> bool {
        let Some(m) = self.queue.pop() else {
            return false;
        };
        self.vmax = self.settings.base_vmax;
        match self.move_accelerations(&p, &m.target) {
            Ok((up, down)) => {
                (self.amax, self.adown, self.move_amax, self.move_adown) = (up, down, up, down)
            }
            Err(MarginError::NoMargin { joint, margin }) => {
                self.fault(t, FaultReason::NoTorqueMargin { joint, margin });
                return false;
            }
            Err(MarginError::Dynamics(error)) => {
                self.fault(t, FaultReason::NominalDynamics { error });
                return false;
            }
        }
        let pr = self.problem(
            &p,
            &v,
            &m.target,
            &m.velocity,
            &self.vmax,
            &self.amax,
            &self.adown,
        );
        if let Err(error) = plan_motion(
            &self.settings,
            &pr,
            &a,
            &self.settings.plan_options,
            &mut self.plan,
        ) {
            self.fault(
                t,
                FaultReason::MovePlanFailed {
                    move_id: m.id,
                    error,
                },
            );
            return false;
        }
        self.plan_start = start;
        self.enter(Mode::Moving {
            active: ActiveMove {
                id: m.id,
                target: m.target,
                velocity: m.velocity,
                stop: m.stop,
                alarms: 0,
            },
        });
        self.payload_reported = false;
        self.saturation_runs.clear();
        let md: [f64; MAX_DOF] = core::array::from_fn(|i| {
            if i < self.n {
                self.plan.min_durations()[i]
            } else {
                0.0
            }
        });
        if !m.stop {
            self.emit(
                t,
                EventKind::Started {
                    move_id: m.id,
                    time_to_go: self.plan.duration(),
                    min_durations: md,
                },
            );
        }
        true
    }
}

/// Plan `pr`, its joints starting with the accelerations `a0` (rad/s²; third order only),
/// arriving with none, into `out`: third order with the jerk limits where the controller
/// plans so, second order otherwise. Allocates nothing.
pub(super) fn plan_motion(
    settings: &Settings,
    pr: &AnyDofProblem,
    a0: &[f64; MAX_DOF],
    options: &PlanOptions,
    out: &mut MotionPlan,
) -> Result<(), PlanError> {
    if !settings.third_order {
        if let MotionPlan::Second(t) = out {
            return plan_any_dof_into(pr, options, t);
        }
        *out = MotionPlan::Second(AnyDofTrajectory::default());
        return match out {
            MotionPlan::Second(t) => plan_any_dof_into(pr, options, t),
            MotionPlan::Third(_) => Ok(()),
        };
    }
    let mut jp = AnyDofJerkProblem::new(pr.dof);
    jp.position = pr.position;
    jp.velocity = pr.velocity;
    jp.acceleration = *a0;
    jp.target_position = pr.target_position;
    jp.target_velocity = pr.target_velocity;
    jp.max_velocity = pr.max_velocity;
    jp.max_acceleration = pr.max_acceleration;
    jp.max_jerk = settings.base_jerk;
    jp.min_velocity = pr.min_velocity;
    jp.min_acceleration = pr.min_acceleration;
    jp.min_position = pr.min_position;
    jp.max_position = pr.max_position;
    let jo = JerkOptions {
        synchronization: options.synchronization,
        reject_illogical: options.reject_illogical,
        phase: false,
    };
    if let MotionPlan::Third(t) = out {
        return plan_jerk_any_dof_into(&jp, &jo, t);
    }
    *out = MotionPlan::Third(AnyDofJerkTrajectory::default());
    match out {
        MotionPlan::Third(t) => plan_jerk_any_dof_into(&jp, &jo, t),
        MotionPlan::Second(_) => Ok(()),
    }
}
