//! The experiment loop for a plant armctl does not simulate itself (MuJoCo, hardware): the
//! caller reads its sensors and steps it; [`ExternalRun`] does the rest of what
//! [`run_scheduled`](super::run_scheduled) does each tick (the controller's update, the moves at
//! their times, the record, the events, when to stop), so that the [`Run`] it records is the
//! one [`run`](super::run) would have recorded of the same plant.

use super::{record, ExperimentError, Move, Run, RunOptions};
use crate::control::{ControlState, Controller};
use crate::signals::{Measurement, SignalError, Torques};
use crate::MAX_DOF;

/// The true state of a plant at a tick, as the record keeps it (one entry per joint; entries
/// past the joint count are 0): what the sensors would read if they were perfect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueState {
    /// Link positions, rad (m).
    pub link_position: [f64; MAX_DOF],
    /// Link velocities, rad/s (m/s).
    pub link_velocity: [f64; MAX_DOF],
    /// Drive-shaft positions in joint units (motor angle / gear ratio), rad (m): where
    /// motor-side sensors sit; the link positions for a plant without a gear train between.
    pub motor_position: [f64; MAX_DOF],
    /// Drive-shaft velocities in joint units, rad/s (m/s).
    pub motor_velocity: [f64; MAX_DOF],
    /// Torque the drives delivered over the last (sub-)step before this tick, N·m (N).
    pub drive_torque: [f64; MAX_DOF],
}

impl TrueState {
    /// The state of a plant whose drives act on the links directly (a MuJoCo model: its joints
    /// are the links, so the drive shafts are too): link positions `q` (rad, m), velocities `qd`
    /// (rad/s, m/s) and the torques the drives delivered `drive_torque` (N·m, N), one per joint.
    /// Refused when the lengths differ, or are 0 or above [`MAX_DOF`].
    pub fn rigid(q: &[f64], qd: &[f64], drive_torque: &[f64]) -> Result<Self, SignalError> {
        let n = q.len();
        if n == 0 || n > MAX_DOF {
            return Err(SignalError::JointCount {
                what: "true state",
                got: n,
                max: MAX_DOF,
            });
        }
        for (what, v) in [("true velocities", qd), ("drive torques", drive_torque)] {
            if v.len() != n {
                return Err(SignalError::Length {
                    what,
                    expected: n,
                    got: v.len(),
                });
            }
        }
        let mut s = TrueState {
            link_position: [0.0; MAX_DOF],
            link_velocity: [0.0; MAX_DOF],
            motor_position: [0.0; MAX_DOF],
            motor_velocity: [0.0; MAX_DOF],
            drive_torque: [0.0; MAX_DOF],
        };
        s.link_position[..n].copy_from_slice(q);
        s.link_velocity[..n].copy_from_slice(qd);
        s.motor_position = s.link_position;
        s.motor_velocity = s.link_velocity;
        s.drive_torque[..n].copy_from_slice(drive_torque);
        Ok(s)
    }
}

/// One run of a [`Controller`] against a plant the caller steps, recorded tick by tick as
/// [`run`](super::run) records a run against the built-in plant.
///
/// Each period the caller reads the plant at its time `t` (s), hands the reading and the true
/// state to [`ExternalRun::tick`], applies the torques it returns for one period `dt` (the
/// controller's), and stops once [`ExternalRun::finished`] says so. Within a tick, as in
/// [`run_scheduled`](super::run_scheduled): the controller updates on the reading, the moves
/// whose time has come (`at ≤ t + dt/2`) are given to it (they start at the next tick), the tick
/// is recorded, and the controller's events are collected. The run is finished once the moves
/// are all given, the controller holds (or is idle or in fault) with none queued, and that has
/// lasted [`RunOptions::settle`]; or after `ceil(max_duration / dt)` ticks.
///
/// ```
/// use armctl::arm::ArmModel;
/// use armctl::control::{Controller, ControllerConfig};
/// use armctl::experiment::{ExternalRun, Move, RunOptions, TrueState};
/// use armctl::signals::Measurement;
///
/// // A "plant" of six unit inertias without gravity, stepped here by hand.
/// let arm = ArmModel::vicarm();
/// let mut ctl = Controller::new(arm, ControllerConfig::paper())?;
/// let target = [0.05, 0.35, -0.4, 0.0, 0.0, 0.0];
/// let opts = RunOptions { max_duration: 0.05, settle: None };
/// let mut run = ExternalRun::new(&ctl, &[Move::to(&target)], &opts)?;
/// let (mut q, mut qd, mut tau, mut t) = ([0.0, 0.3, -0.4, 0.0, 0.0, 0.0], [0.0; 6], [0.0; 6], 0.0);
/// while !run.finished() {
///     let reading = Measurement::new(t, &q, &qd).unwrap();
///     let command = run.tick(&mut ctl, t, &reading, &TrueState::rigid(&q, &qd, &tau)?)?;
///     tau.copy_from_slice(&command);
///     for j in 0..6 {
///         qd[j] += tau[j] * 1e-3;
///         q[j] += qd[j] * 1e-3;
///     }
///     t += 1e-3;
/// }
/// assert_eq!(run.run().ticks.len(), 50);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct ExternalRun {
    dt: f64,
    /// The moves, in the order of their times (stable).
    moves: Vec<Move>,
    next: usize,
    steps: u64,
    ticks: u64,
    settle: Option<f64>,
    settled_since: Option<f64>,
    finished: bool,
    run: Run,
}

impl ExternalRun {
    /// A run of `controller` (its joints and period) through `moves`, stopping as `options`
    /// says. Refused as [`run_scheduled`](super::run_scheduled) refuses: a move's time not
    /// finite and non-negative ([`ExperimentError::Move`]). A `max_duration` below one period
    /// (or NaN) makes a run that is finished at once.
    pub fn new(
        controller: &Controller,
        moves: &[Move],
        options: &RunOptions,
    ) -> Result<Self, ExperimentError> {
        for (index, m) in moves.iter().enumerate() {
            if !m.at.is_finite() || m.at < 0.0 {
                return Err(ExperimentError::Move {
                    index,
                    reason: format!("time {} s is not finite and non-negative", m.at),
                });
            }
        }
        let dt = controller.dt();
        let mut sorted = moves.to_vec();
        sorted.sort_by(|a, b| a.at.total_cmp(&b.at));
        let steps = (options.max_duration / dt).ceil() as u64;
        Ok(Self {
            dt,
            moves: sorted,
            next: 0,
            steps,
            ticks: 0,
            settle: options.settle,
            settled_since: None,
            finished: steps == 0,
            run: Run {
                dof: controller.dof(),
                ticks: Vec::with_capacity(steps.min(1_000_000) as usize),
                events: Vec::new(),
            },
        })
    }

    /// One tick at plant time `t` (s): `controller` (the one the run was made for) updates on
    /// `reading`, the moves due are given to it, the tick is recorded with the plant's true
    /// state `truth`, and the command (N·m, N per joint) for the next period is returned.
    ///
    /// An error of the controller (a move the planner refuses, an update refused) is returned
    /// as it is; the ticks before it stay recorded. A controller of another joint count or
    /// period than the run's is [`ExperimentError::Mismatch`] (its "plant" the run's). Ticks after [`ExternalRun::finished`] are
    /// recorded too (the caller decides when to stop).
    pub fn tick(
        &mut self,
        controller: &mut Controller,
        t: f64,
        reading: &Measurement,
        truth: &TrueState,
    ) -> Result<Torques, ExperimentError> {
        if controller.dof() != self.run.dof || controller.dt() != self.dt {
            return Err(ExperimentError::Mismatch {
                plant_dof: self.run.dof,
                plant_dt: self.dt,
                controller_dof: controller.dof(),
                controller_dt: controller.dt(),
            });
        }
        let tau = controller.update(t, reading)?;
        while self.next < self.moves.len() && self.moves[self.next].at <= t + 0.5 * self.dt {
            let mv = &self.moves[self.next];
            self.next += 1;
            if let Err(e) = controller.move_to(&mv.position, mv.velocity.as_deref()) {
                controller.take_events(&mut self.run.events);
                return Err(e.into());
            }
        }
        self.run
            .ticks
            .push(record(truth, reading, controller, &tau, t));
        controller.take_events(&mut self.run.events);
        self.ticks += 1;
        if self.ticks >= self.steps {
            self.finished = true;
        }
        if let Some(settle) = self.settle {
            let idle = self.next == self.moves.len()
                && controller.queued() == 0
                && matches!(
                    controller.state(),
                    ControlState::Holding | ControlState::Fault | ControlState::Idle
                );
            if idle {
                let since = *self.settled_since.get_or_insert(t);
                if t - since >= settle {
                    self.finished = true;
                }
            } else {
                self.settled_since = None;
            }
        }
        Ok(tau)
    }

    /// Whether the run has ended (see [`ExternalRun`]).
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// The control period, s (the controller's).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The run recorded so far.
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// The run recorded, by value.
    pub fn into_run(self) -> Run {
        self.run
    }
}
