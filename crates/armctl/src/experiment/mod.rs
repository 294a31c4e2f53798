//! A controller against the built-in plant, tick by tick, with everything recorded: the one loop
//! the tests, the benchmarks, the command line and Python use.
//!
//! Each tick at plant time `t`: the plant's sensors are read ([`Plant::measure`], possibly
//! delayed), the controller turns the reading into torques, the plant advances one period under
//! them, and the tick is handed to a sink. Moves are given to a [`Controller`] at their times
//! (`at`, s), after its first update so that it knows where the arm is.
//!
//! Nothing here is on the controller's real-time path: the loop itself allocates only what the
//! sink keeps.

pub mod compare;
mod external;
pub mod metrics;
pub mod oracle;

pub use external::{ExternalRun, TrueState};

use crate::arm::Payload;
use crate::control::{ControlError, ControlState, Controller, Event, JointController};
use crate::plan::JointState;
use crate::signals::Measurement;
use crate::sim::{Plant, SimError, WaterTank};
use crate::MAX_DOF;

/// A move for [`Controller::move_to`] at a given time.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// When it is asked for, s of plant time (0: before the first tick's command).
    pub at: f64,
    /// Target joint positions, rad.
    pub position: Vec<f64>,
    /// Target joint velocities, rad/s (`None`: at rest).
    pub velocity: Option<Vec<f64>>,
}

impl Move {
    /// A move to `position` (rad) asked at time 0, arriving at rest.
    pub fn to(position: &[f64]) -> Self {
        Self {
            at: 0.0,
            position: position.to_vec(),
            velocity: None,
        }
    }
    /// A move to `position` (rad) asked at time 0, arriving with `velocity` (rad/s).
    pub fn through(position: &[f64], velocity: &[f64]) -> Self {
        Self {
            at: 0.0,
            position: position.to_vec(),
            velocity: Some(velocity.to_vec()),
        }
    }
}

/// When a run stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Longest run, s.
    pub max_duration: f64,
    /// Once every move has been asked for and the controller holds (or is in fault), run this
    /// much longer, s, then stop; `None`: run the full `max_duration`.
    pub settle: Option<f64>,
}

impl Default for RunOptions {
    /// At most 30 s; 0.3 s after the last move is held.
    fn default() -> Self {
        Self {
            max_duration: 30.0,
            settle: Some(0.3),
        }
    }
}

/// Everything one tick recorded; arrays hold one entry per joint (the rest are 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Plant time at which the command was computed, s.
    pub time: f64,
    /// Time of the reading the controller used, s.
    pub measurement_time: f64,
    /// Measured positions, rad.
    pub measured_position: [f64; MAX_DOF],
    /// Measured velocities, rad/s.
    pub measured_velocity: [f64; MAX_DOF],
    /// The controller's reference: planned positions (rad), velocities (rad/s), accelerations
    /// (rad/s²).
    pub reference: [JointState; MAX_DOF],
    /// Integrated velocity errors, rad.
    pub integrated_error: [f64; MAX_DOF],
    /// Torque commands, N·m.
    pub command: [f64; MAX_DOF],
    /// Whether each command was clamped at what the drive can deliver (+1 upper, −1 lower,
    /// 0 inside).
    pub saturation: [f64; MAX_DOF],
    /// The controller's state after the tick.
    pub state: ControlState,
    /// Whether the tick replaced the reference.
    pub switched: bool,
    /// True link positions at the time of the command, rad.
    pub link_position: [f64; MAX_DOF],
    /// True link velocities, rad/s.
    pub link_velocity: [f64; MAX_DOF],
    /// True rotor positions (joint units), rad: what motor-side sensors read, unquantised.
    pub motor_position: [f64; MAX_DOF],
    /// True rotor velocities (joint units), rad/s.
    pub motor_velocity: [f64; MAX_DOF],
    /// Torque the drives delivered over the period's last sub-step, N·m.
    pub drive_torque: [f64; MAX_DOF],
}

/// A whole recorded run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Run {
    /// Joints.
    pub dof: usize,
    /// Every tick.
    pub ticks: Vec<Tick>,
    /// Every event, in order.
    pub events: Vec<Event>,
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    /// The plant refused a step or a change.
    #[error("plant: {0}")]
    Sim(#[from] SimError),
    /// The controller refused a call (a move, or an update).
    #[error("controller: {0}")]
    Control(#[from] ControlError),
    /// The arm model refused a change (a payload).
    #[error("model: {0}")]
    Model(#[from] crate::arm::ModelError),
    /// The dynamics failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] crate::arm::dynamics::DynamicsError),
    /// The plant and the controller do not fit: joint counts or periods differ.
    #[error("the plant has {plant_dof} joints at {plant_dt} s, the controller {controller_dof} at {controller_dt} s")]
    Mismatch {
        /// The plant's joints.
        plant_dof: usize,
        /// The plant's period, s.
        plant_dt: f64,
        /// The controller's joints.
        controller_dof: usize,
        /// The controller's period, s.
        controller_dt: f64,
    },
    /// A move's time is not finite or its lengths are wrong.
    #[error("move {index}: {reason}")]
    Move {
        /// Index of the move in the list.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A plant change's time is not finite and non-negative ([`run_scheduled`]).
    #[error("plant change {index}: {reason}")]
    Change {
        /// Index of the change in the list.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// The sink refused a tick ([`run_scheduled`]): a log that could not be written.
    #[error("at t = {time} s: {reason}")]
    Sink {
        /// Plant time of the tick, s.
        time: f64,
        /// What the sink said.
        reason: String,
    },
}

/// A change to the plant at a given time, applied between two ticks by [`run_scheduled`]: a
/// payload picked up or let go, the arm dipping into water or coming out, the brakes. The
/// controller is told of none of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantChange {
    /// When, s of plant time: applied before the first tick at or after it (to half a period),
    /// so the reading of that tick is still the old plant's and the step after it the new one's.
    pub at: f64,
    /// What changes.
    pub kind: PlantChangeKind,
}

/// What a [`PlantChange`] does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantChangeKind {
    /// This payload at the flange from now on (mass kg, centre of mass m and inertia kg·m² in
    /// the flange frame), replacing any other ([`Plant::set_payload`]).
    SetPayload(Payload),
    /// The payload is let go ([`Plant::drop_payload`]).
    DropPayload,
    /// The arm is in this medium from now on; `None`: out of any tank ([`Plant::set_medium`]).
    SetMedium(Option<WaterTank>),
    /// Every brake engaged (`true`) or released (`false`) ([`Plant::set_brakes`]).
    SetBrakes(bool),
}

impl PlantChange {
    /// Apply the change to `plant` now; a payload or medium the plant refuses is an error and
    /// changes nothing.
    pub fn apply(&self, plant: &mut Plant) -> Result<(), SimError> {
        match self.kind {
            PlantChangeKind::SetPayload(p) => plant.set_payload(p),
            PlantChangeKind::DropPayload => {
                plant.drop_payload();
                Ok(())
            }
            PlantChangeKind::SetMedium(m) => plant.set_medium(m),
            PlantChangeKind::SetBrakes(on) => {
                plant.set_brakes(on);
                Ok(())
            }
        }
    }
}

fn tick_record(
    plant: &Plant,
    m: &Measurement,
    c: &dyn JointController,
    command: &[f64],
    time: f64,
) -> Tick {
    let s = plant.state();
    let truth = TrueState {
        link_position: s.position,
        link_velocity: s.velocity,
        motor_position: s.motor_position,
        motor_velocity: s.motor_velocity,
        drive_torque: s.drive_torque,
    };
    record(&truth, m, c, command, time)
}

/// The tick of a reading `m`, the controller's state after it and its `command`, at plant time
/// `time` with the plant's true state `truth`: the one way every loop records a tick.
fn record(
    truth: &TrueState,
    m: &Measurement,
    c: &dyn JointController,
    command: &[f64],
    time: f64,
) -> Tick {
    let n = m.dof();
    let mut t = Tick {
        time,
        measurement_time: m.time,
        measured_position: *m.position.as_array(),
        measured_velocity: *m.velocity.as_array(),
        reference: [JointState::default(); MAX_DOF],
        integrated_error: c.integrated_error(),
        command: [0.0; MAX_DOF],
        saturation: c.saturation(),
        state: c.state(),
        switched: c.switched(),
        link_position: truth.link_position,
        link_velocity: truth.link_velocity,
        motor_position: truth.motor_position,
        motor_velocity: truth.motor_velocity,
        drive_torque: truth.drive_torque,
    };
    t.reference[..n].copy_from_slice(&c.reference()[..n]);
    t.command[..n].copy_from_slice(command);
    t
}

/// Run `controller` against `plant`, giving it `moves` at their times, handing every tick to
/// `sink`; returns the events. The run stops as [`RunOptions`] says.
pub fn run_with(
    plant: &mut Plant,
    controller: &mut Controller,
    moves: &[Move],
    options: &RunOptions,
    mut sink: impl FnMut(&Tick),
) -> Result<Vec<Event>, ExperimentError> {
    run_scheduled(plant, controller, moves, &[], options, |t, _| {
        sink(t);
        Ok(())
    })
}

/// [`run_with`] with plant `changes` applied at their times (between ticks, see
/// [`PlantChange::at`]), and the events each tick raised handed to `sink` with the tick (in
/// order; they are also returned, all of them, at the end). A sink's `Err` stops the run with
/// [`ExperimentError::Sink`]. With no changes the run is the same as [`run_with`]'s, bit for
/// bit. While a change is still to come the run does not settle (a change after the last move
/// is waited for).
pub fn run_scheduled(
    plant: &mut Plant,
    controller: &mut Controller,
    moves: &[Move],
    changes: &[PlantChange],
    options: &RunOptions,
    mut sink: impl FnMut(&Tick, &[Event]) -> Result<(), String>,
) -> Result<Vec<Event>, ExperimentError> {
    if plant.dof() != controller.dof() || plant.config().dt != controller.dt() {
        return Err(ExperimentError::Mismatch {
            plant_dof: plant.dof(),
            plant_dt: plant.config().dt,
            controller_dof: controller.dof(),
            controller_dt: controller.dt(),
        });
    }
    for (index, m) in moves.iter().enumerate() {
        if !m.at.is_finite() || m.at < 0.0 {
            return Err(ExperimentError::Move {
                index,
                reason: format!("time {} s is not finite and non-negative", m.at),
            });
        }
    }
    for (index, c) in changes.iter().enumerate() {
        if !c.at.is_finite() || c.at < 0.0 {
            return Err(ExperimentError::Change {
                index,
                reason: format!("time {} s is not finite and non-negative", c.at),
            });
        }
    }
    let mut order: Vec<usize> = (0..moves.len()).collect();
    order.sort_by(|&a, &b| moves[a].at.total_cmp(&moves[b].at));
    let mut change_order: Vec<usize> = (0..changes.len()).collect();
    change_order.sort_by(|&a, &b| changes[a].at.total_cmp(&changes[b].at));
    let mut next = 0;
    let mut next_change = 0;
    let mut events = Vec::new();
    let dt = plant.config().dt;
    let steps = (options.max_duration / dt).ceil() as u64;
    let mut settled_since: Option<f64> = None;
    for _ in 0..steps {
        let t = plant.state().time;
        while next_change < change_order.len()
            && changes[change_order[next_change]].at <= t + 0.5 * dt
        {
            changes[change_order[next_change]].apply(plant)?;
            next_change += 1;
        }
        let m = plant.measure();
        let tau = controller.update(t, &m)?;
        while next < order.len() && moves[order[next]].at <= t + 0.5 * dt {
            let mv = &moves[order[next]];
            controller.move_to(&mv.position, mv.velocity.as_deref())?;
            next += 1;
        }
        // a move asked at this tick changes nothing of this tick's command; it starts next tick
        let rec = tick_record(plant, &m, controller, &tau, t);
        plant.step(&tau)?;
        let before = events.len();
        controller.take_events(&mut events);
        sink(&rec, &events[before..])
            .map_err(|reason| ExperimentError::Sink { time: t, reason })?;
        if let Some(settle) = options.settle {
            let idle = next == order.len()
                && next_change == change_order.len()
                && controller.queued() == 0
                && matches!(
                    controller.state(),
                    ControlState::Holding | ControlState::Fault | ControlState::Idle
                );
            if idle {
                let since = *settled_since.get_or_insert(t);
                if t - since >= settle {
                    break;
                }
            } else {
                settled_since = None;
            }
        }
    }
    Ok(events)
}

/// [`run_with`], keeping every tick.
pub fn run(
    plant: &mut Plant,
    controller: &mut Controller,
    moves: &[Move],
    options: &RunOptions,
) -> Result<Run, ExperimentError> {
    let mut ticks =
        Vec::with_capacity((options.max_duration / plant.config().dt).min(1e6) as usize);
    let events = run_with(plant, controller, moves, options, |t| ticks.push(*t))?;
    Ok(Run {
        dof: plant.dof(),
        ticks,
        events,
    })
}

/// Run any [`JointController`] (no moves to give: it carries its own reference) against
/// `plant` for `duration` s, keeping every tick.
pub fn run_plain(
    plant: &mut Plant,
    controller: &mut dyn JointController,
    duration: f64,
) -> Result<Run, ExperimentError> {
    let dt = plant.config().dt;
    let steps = (duration / dt).ceil() as u64;
    let mut ticks = Vec::with_capacity(steps.min(1_000_000) as usize);
    let mut events = Vec::new();
    for _ in 0..steps {
        let t = plant.state().time;
        let m = plant.measure();
        let tau = controller.update(t, &m)?;
        ticks.push(tick_record(plant, &m, controller, &tau, t));
        plant.step(&tau)?;
        controller.take_events(&mut events);
    }
    Ok(Run {
        dof: plant.dof(),
        ticks,
        events,
    })
}
