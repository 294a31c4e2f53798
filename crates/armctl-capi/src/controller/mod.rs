//! The controller: its configuration a plain struct, its tick allocation-free, its events read one
//! at a time into a plain struct.

use crate::arm::ArmctlArm;
use crate::plan::ArmctlTrajectory;
use crate::{
    fail, free_handle, guard, joints, joints_mut, new_handle, reference, reference_mut, write_out,
    ArmctlStatus, Failure, FixedText, ARMCTL_MAX_DOF,
};
use armctl::control::{
    ControlError, ControlState, Controller, ControllerConfig, Event, EventKind, FaultReason,
    EVENT_CAPACITY,
};
use armctl::signals::Measurement;
use std::ffi::{c_char, CStr};
use std::fmt::Write;

/// Which scheme a controller runs (`ArmctlControllerConfig::preset`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmctlPreset {
    /// The model-based scheme for any arm (the default): the nominal model as feed-forward, gains
    /// scaled to each drive's torque and scheduled with the pose, the observer, and a supervisor
    /// that decides on feasibility.
    Model = 0,
    /// The paper's scheme: a pure PID servo around the planned velocity, gains from the nominal
    /// inertia, the integrated-error alarm with its 20 % easing.
    Paper = 1,
}

/// What a controller is told. `armctl_controller_config_default` fills it; the first `dof`
/// entries of each array are read where its `has_` flag is set, the preset's model-derived values
/// used where it is not.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmctlControllerConfig {
    /// An `ArmctlPreset` value.
    pub preset: u32,
    /// Control period, s (positive, finite); 0.001 by default.
    pub dt: f64,
    /// Whether `max_velocity` is given; otherwise half each drive's no-load speed.
    pub has_max_velocity: bool,
    /// Velocity limit per joint, rad/s.
    pub max_velocity: [f64; ARMCTL_MAX_DOF],
    /// Whether `max_acceleration` is given; otherwise from the torque margin over gravity at the
    /// start pose (the first measurement).
    pub has_max_acceleration: bool,
    /// Acceleration limit per joint, rad/s².
    pub max_acceleration: [f64; ARMCTL_MAX_DOF],
    /// Whether `max_torque` is given; otherwise each drive's stall torque.
    pub has_max_torque: bool,
    /// Torque limit per joint, N·m.
    pub max_torque: [f64; ARMCTL_MAX_DOF],
    /// Whether `max_torque_rate` is given; otherwise no limit on the command's rate (and
    /// second-order plans).
    pub has_max_torque_rate: bool,
    /// Torque-rate limit per joint, N·m/s (positive; +∞ for none on a joint); with it the plans
    /// are third order, their jerk limits derived from it.
    pub max_torque_rate: [f64; ARMCTL_MAX_DOF],
}

/// The controller's state (`armctl_controller_state`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmctlControlState {
    /// No measurement yet: it holds where the arm is.
    Idle = 0,
    /// Following a plan.
    Moving = 1,
    /// Holding each joint at its measured velocity while a new plan is made.
    Hovering = 2,
    /// Holding the last move's target (or where a cleared fault left it).
    Holding = 3,
    /// Stopped by a fault; commands stay finite (`armctl_controller_clear_fault` to go on).
    Fault = 4,
}

/// What an event reports (`ArmctlEvent::kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmctlEventKind {
    /// A move was checked by the planner and queued. `value`: its time-to-go, s.
    Accepted = 0,
    /// A move became the one followed. `value`: its time-to-go, s.
    Started = 1,
    /// A joint's integrated error passed its limit. `joint`; `value`: the integrated error, rad.
    Alarm = 2,
    /// The arm hovers while a new plan is made. `value`: how long, s.
    Hover = 3,
    /// A new plan replaced the old one. `value`: its time-to-go, s.
    Replan = 4,
    /// A joint arrived. `joint`; `value`: target minus measured position, rad.
    Arrival = 5,
    /// The last move ended moving and nothing followed: the arm is braked to rest.
    Stopping = 6,
    /// An alarm aborted the move. `joint`; `value`: its path error, rad.
    Aborted = 7,
    /// The controller faulted. `cause`: the fault's name; `joint` where it names one.
    Fault = 8,
    /// A fault was cleared.
    Cleared = 9,
    /// The payload identification's estimate. `value`: the mass, kg.
    PayloadEstimate = 10,
}

/// Capacity of an event's text, bytes, the NUL included.
pub const ARMCTL_EVENT_MESSAGE_CAPACITY: usize = 256;

/// One controller event, copied out by `armctl_controller_poll_event`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct ArmctlEvent {
    /// Controller time it happened at, s.
    pub time: f64,
    /// What happened.
    pub kind: ArmctlEventKind,
    /// The kind's name (`"accepted"`, `"alarm"`, `"fault"`, …), static, NUL-terminated.
    pub name: *const c_char,
    /// The move it belongs to (the id `armctl_controller_move_to` gave), −1 for none.
    pub move_id: i64,
    /// The joint it names, −1 for none.
    pub joint: i32,
    /// The kind's number (see `ArmctlEventKind`), 0 where it has none.
    pub value: f64,
    /// A fault's cause (`"too_many_replans"`, `"stalled"`, …; the names the run logs and Python
    /// use), static, NUL-terminated; null for other kinds.
    pub cause: *const c_char,
    /// The event in words (a fault's full text), NUL-terminated, cut to fit.
    pub message: [c_char; ARMCTL_EVENT_MESSAGE_CAPACITY],
}

/// A controller (opaque), made by `armctl_controller_new`, freed by `armctl_controller_free`.
pub struct ArmctlController {
    ctl: Controller,
    /// Events taken from the controller and not yet polled, from `next` on; its capacity, the
    /// controller's ring's, is reserved once, so that taking events never allocates.
    pending: Vec<Event>,
    next: usize,
    /// The fault the controller is in, for the text of `ARMCTL_STATUS_FAULT`.
    fault: Option<FaultReason>,
}

/// The cause names as C strings, in the order of `FaultReason::NAMES`.
const CAUSES: [&CStr; 15] = [
    c"non_finite_measurement",
    c"implausible_measurement",
    c"position_jump",
    c"tachometer_disagrees",
    c"stalled",
    c"missed_ticks",
    c"non_finite_command",
    c"stale_measurement",
    c"time_not_advancing",
    c"move_plan_failed",
    c"replan_failed",
    c"too_many_replans",
    c"at_floor",
    c"nominal_dynamics",
    c"no_torque_margin",
];

fn cause_name(reason: &FaultReason) -> &'static CStr {
    let name = reason.name();
    FaultReason::NAMES
        .iter()
        .position(|n| *n == name)
        .map_or(c"unknown", |k| CAUSES[k])
}

fn control_failure(e: ControlError) -> Failure {
    fail(ArmctlStatus::ControlError, e)
}

/// Fill `*config` with `preset`'s defaults (an `ArmctlPreset` value): every limit from the model.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_config_default(
    preset: u32,
    config: *mut ArmctlControllerConfig,
) -> ArmctlStatus {
    guard(|| unsafe {
        let rust = preset_config(preset)?;
        let z = [0.0; ARMCTL_MAX_DOF];
        write_out(
            config,
            "config",
            ArmctlControllerConfig {
                preset,
                dt: rust.dt,
                has_max_velocity: false,
                max_velocity: z,
                has_max_acceleration: false,
                max_acceleration: z,
                has_max_torque: false,
                max_torque: z,
                has_max_torque_rate: false,
                max_torque_rate: [f64::INFINITY; ARMCTL_MAX_DOF],
            },
        )
    })
}

fn preset_config(preset: u32) -> Result<ControllerConfig, Failure> {
    match preset {
        0 => Ok(ControllerConfig::model()),
        1 => Ok(ControllerConfig::paper()),
        v => Err(fail(
            ArmctlStatus::InvalidArgument,
            format_args!("preset = {v} names no preset (0: model, 1: paper)"),
        )),
    }
}

fn rust_config(c: &ArmctlControllerConfig, n: usize) -> Result<ControllerConfig, Failure> {
    let mut config = preset_config(c.preset)?;
    config.dt = c.dt;
    let given = |has: bool, v: &[f64; ARMCTL_MAX_DOF]| has.then(|| v[..n].to_vec());
    config.max_velocity = given(c.has_max_velocity, &c.max_velocity);
    config.max_acceleration = given(c.has_max_acceleration, &c.max_acceleration);
    config.max_torque = given(c.has_max_torque, &c.max_torque);
    config.max_torque_rate = given(c.has_max_torque_rate, &c.max_torque_rate);
    Ok(config)
}

/// A controller for `arm` configured by `*config` (null: the model preset's defaults), into
/// `*out` (null there on failure). A setting out of range is `ARMCTL_STATUS_CONTROL_ERROR` naming
/// the joint and the setting.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_new(
    arm: *const ArmctlArm,
    config: *const ArmctlControllerConfig,
    out: *mut *mut ArmctlController,
) -> ArmctlStatus {
    guard(|| unsafe {
        new_handle(out, || {
            let arm = reference(arm, "arm")?;
            let config = match config.as_ref() {
                Some(c) => rust_config(c, arm.model.dof())?,
                None => ControllerConfig::model(),
            };
            let ctl = Controller::new(arm.model.clone(), config).map_err(control_failure)?;
            Ok(ArmctlController {
                ctl,
                pending: Vec::with_capacity(EVENT_CAPACITY),
                next: 0,
                fault: None,
            })
        })
    })
}

/// Free a controller; null is ignored.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_free(controller: *mut ArmctlController) {
    unsafe { free_handle(controller) }
}

/// The controller's joint count into `*dof`.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_dof(
    controller: *const ArmctlController,
    dof: *mut usize,
) -> ArmctlStatus {
    guard(|| unsafe { write_out(dof, "dof", reference(controller, "controller")?.ctl.dof()) })
}

/// The controller's period into `*dt`, s.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_dt(
    controller: *const ArmctlController,
    dt: *mut f64,
) -> ArmctlStatus {
    guard(|| unsafe { write_out(dt, "dt", reference(controller, "controller")?.ctl.dt()) })
}

/// Queue a move to `position` (rad), arriving with `velocity` (rad/s; null: at rest), `len`
/// entries each, the joint count. The plan is checked now (a refusal, typed, queues nothing);
/// the move's id into `*move_id` (null: not wanted) — the id its events carry.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_move_to(
    controller: *mut ArmctlController,
    position: *const f64,
    velocity: *const f64,
    len: usize,
    move_id: *mut u32,
) -> ArmctlStatus {
    guard(|| unsafe {
        let c = reference_mut(controller, "controller")?;
        let n = c.ctl.dof();
        let position = joints(position, len, n, "position")?;
        let velocity = if velocity.is_null() {
            None
        } else {
            Some(joints(velocity, len, n, "velocity")?)
        };
        let accepted = c.ctl.move_to(position, velocity).map_err(control_failure)?;
        if let Some(id) = move_id.as_mut() {
            *id = accepted.id;
        }
        Ok(())
    })
}

/// A pose from a row-major homogeneous 4×4 matrix (translation m in the last column): refused
/// unless every entry is finite, the rotation is orthonormal with determinant +1 to 1e-9 and the
/// last row is (0, 0, 0, 1) — never silently made into the nearest rotation.
pub(crate) fn pose_from(
    m: &[f64],
    name: &str,
) -> Result<armctl::nalgebra::Isometry3<f64>, Failure> {
    use armctl::nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
    if let Some(k) = m.iter().position(|v| !v.is_finite()) {
        return Err(fail(
            ArmctlStatus::InvalidArgument,
            format_args!("{name}[{k}] = {} is not a finite number", m[k]),
        ));
    }
    if m[12..16] != [0.0, 0.0, 0.0, 1.0] {
        return Err(fail(
            ArmctlStatus::InvalidArgument,
            format_args!("{name}'s last row is {:?}, not [0, 0, 0, 1]", &m[12..16]),
        ));
    }
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    let off = (r.transpose() * r - Matrix3::identity()).abs().max();
    if off > 1e-9 || (r.determinant() - 1.0).abs() > 1e-9 {
        return Err(fail(
            ArmctlStatus::InvalidArgument,
            format_args!("{name}'s rotation is not a rotation: RᵀR differs from the identity by {off:e}, det R = {}", r.determinant()),
        ));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(m[3], m[7], m[11]),
        rotation,
    ))
}

/// Queue a move of the flange — or of the named `frame` (a URDF's `"tool0"`, …; null: the
/// flange) — to `pose`, a row-major homogeneous 4×4 matrix in the base frame (translation in m),
/// arriving at rest, through inverse kinematics from the configuration the queue ends in (the
/// closed form's nearest solution where the arm has a spherical wrist). The move's id into
/// `*move_id` (null: not wanted). A pose out of reach is `ARMCTL_STATUS_CONTROL_ERROR`.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_move_to_pose(
    controller: *mut ArmctlController,
    pose: *const f64,
    frame: *const c_char,
    move_id: *mut u32,
) -> ArmctlStatus {
    guard(|| unsafe {
        let c = reference_mut(controller, "controller")?;
        let m = joints(pose, 16, 16, "pose")?;
        let pose = pose_from(m, "pose")?;
        let accepted = if frame.is_null() {
            c.ctl.move_to_pose(&pose)
        } else {
            let name = crate::text(frame, "frame")?;
            c.ctl.move_to_frame_pose(&pose, name)
        }
        .map_err(control_failure)?;
        if let Some(id) = move_id.as_mut() {
            *id = accepted.id;
        }
        Ok(())
    })
}

/// One control tick at controller time `t` (s, finite, after the last tick's) with the joints'
/// reading taken at `measured_at` (s): positions (rad) and velocities (rad/s), `len` entries
/// each; the torques for the next period (N·m) into `torque` (`len` entries). Allocation-free,
/// no lock, bounded work.
///
/// A refused call (null, a wrong length, `t` not finite or not advancing) writes nothing and
/// changes nothing. A reading that is NaN, stale or implausible is a fault of the arm's sensors,
/// not a refusal: the controller faults (with an event), the torques are written — finite,
/// holding or fading out — and must be sent, and the call returns `ARMCTL_STATUS_FAULT`, as it
/// does on every tick while the controller is in fault, with the fault's text.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_update(
    controller: *mut ArmctlController,
    t: f64,
    measured_at: f64,
    position: *const f64,
    velocity: *const f64,
    len: usize,
    torque: *mut f64,
    torque_len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let c = reference_mut(controller, "controller")?;
        let n = c.ctl.dof();
        let position = joints(position, len, n, "position")?;
        let velocity = joints(velocity, len, n, "velocity")?;
        let torque = joints_mut(torque, torque_len, n, "torque")?;
        let m = Measurement::new(measured_at, position, velocity)
            .map_err(|e| fail(ArmctlStatus::BadLength, e))?;
        let was_fault = c.ctl.state() == ControlState::Fault;
        let out = c.ctl.update(t, &m).map_err(control_failure)?;
        torque.copy_from_slice(out.as_slice());
        if c.ctl.state() != ControlState::Fault {
            c.fault = None;
            return Ok(());
        }
        if !was_fault || c.fault.is_none() {
            // the fault's event is still in the controller's ring, or already taken
            let ring = c
                .ctl
                .events()
                .filter_map(|e| {
                    if let EventKind::Fault { reason } = e.kind {
                        Some(reason)
                    } else {
                        None
                    }
                })
                .last();
            let taken = c.pending.iter().rev().find_map(|e| {
                if let EventKind::Fault { reason } = e.kind {
                    Some(reason)
                } else {
                    None
                }
            });
            c.fault = ring.or(taken);
        }
        Err(match &c.fault {
            Some(reason) => fail(
                ArmctlStatus::Fault,
                format_args!("the controller is in fault ({}): {reason}", reason.name()),
            ),
            None => fail(ArmctlStatus::Fault, "the controller is in fault"),
        })
    })
}

/// The controller's state into `*state`.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_state(
    controller: *const ArmctlController,
    state: *mut ArmctlControlState,
) -> ArmctlStatus {
    guard(|| unsafe {
        let s = match reference(controller, "controller")?.ctl.state() {
            ControlState::Idle => ArmctlControlState::Idle,
            ControlState::Moving => ArmctlControlState::Moving,
            ControlState::Hovering => ArmctlControlState::Hovering,
            ControlState::Holding => ArmctlControlState::Holding,
            ControlState::Fault => ArmctlControlState::Fault,
        };
        write_out(state, "state", s)
    })
}

/// Clear a fault: the queue forgotten, the controller holds where the arm is (no effect outside a
/// fault).
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_clear_fault(
    controller: *mut ArmctlController,
) -> ArmctlStatus {
    guard(|| unsafe {
        let c = reference_mut(controller, "controller")?;
        c.ctl.clear_fault();
        c.fault = None;
        Ok(())
    })
}

/// Whether the controller asks for the brakes (its readings cannot be trusted) into `*engage`.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_wants_brakes(
    controller: *const ArmctlController,
    engage: *mut bool,
) -> ArmctlStatus {
    guard(|| unsafe {
        write_out(
            engage,
            "engage",
            reference(controller, "controller")?.ctl.wants_brakes(),
        )
    })
}

/// Events overwritten because nobody polled them in time, into `*lost`.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_events_lost(
    controller: *const ArmctlController,
    lost: *mut u64,
) -> ArmctlStatus {
    guard(|| unsafe {
        write_out(
            lost,
            "lost",
            reference(controller, "controller")?.ctl.events_lost(),
        )
    })
}

/// The reference the servo follows now: positions (rad), velocities (rad/s), accelerations
/// (rad/s²), `len` entries each.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_reference(
    controller: *const ArmctlController,
    position: *mut f64,
    velocity: *mut f64,
    acceleration: *mut f64,
    len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let c = reference(controller, "controller")?;
        let n = c.ctl.dof();
        let position = joints_mut(position, len, n, "position")?;
        let velocity = joints_mut(velocity, len, n, "velocity")?;
        let acceleration = joints_mut(acceleration, len, n, "acceleration")?;
        for (j, s) in c.ctl.reference().iter().take(n).enumerate() {
            position[j] = s.position;
            velocity[j] = s.velocity;
            acceleration[j] = s.acceleration;
        }
        Ok(())
    })
}

/// A copy of the plan the controller follows now, as a new trajectory `*out` (its time from the
/// plan's start).
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_trajectory(
    controller: *const ArmctlController,
    out: *mut *mut ArmctlTrajectory,
) -> ArmctlStatus {
    guard(|| unsafe {
        new_handle(out, || {
            let c = reference(controller, "controller")?;
            Ok(ArmctlTrajectory {
                plan: *c.ctl.trajectory(),
            })
        })
    })
}

fn event_fields(kind: &EventKind) -> (ArmctlEventKind, i64, i32, f64) {
    let j = |joint: usize| joint as i32;
    match *kind {
        EventKind::Accepted {
            move_id,
            time_to_go,
        } => (
            ArmctlEventKind::Accepted,
            i64::from(move_id),
            -1,
            time_to_go,
        ),
        EventKind::Started {
            move_id,
            time_to_go,
            ..
        } => (ArmctlEventKind::Started, i64::from(move_id), -1, time_to_go),
        EventKind::Alarm {
            move_id,
            joint,
            integrated_error,
            ..
        } => (
            ArmctlEventKind::Alarm,
            i64::from(move_id),
            j(joint),
            integrated_error,
        ),
        EventKind::Hover { duration } => (ArmctlEventKind::Hover, -1, -1, duration),
        EventKind::Replan {
            move_id,
            new_time_to_go,
            ..
        } => (
            ArmctlEventKind::Replan,
            i64::from(move_id),
            -1,
            new_time_to_go,
        ),
        EventKind::Arrival {
            move_id,
            joint,
            position_error,
            ..
        } => (
            ArmctlEventKind::Arrival,
            i64::from(move_id),
            j(joint),
            position_error,
        ),
        EventKind::Stopping { move_id } => (ArmctlEventKind::Stopping, i64::from(move_id), -1, 0.0),
        EventKind::Aborted {
            move_id,
            joint,
            path_error,
        } => (
            ArmctlEventKind::Aborted,
            i64::from(move_id),
            j(joint),
            path_error,
        ),
        EventKind::Fault { reason } => {
            let move_id = match reason {
                FaultReason::MovePlanFailed { move_id, .. }
                | FaultReason::ReplanFailed { move_id, .. } => i64::from(move_id),
                _ => -1,
            };
            (
                ArmctlEventKind::Fault,
                move_id,
                reason.joint().map_or(-1, j),
                0.0,
            )
        }
        EventKind::Cleared => (ArmctlEventKind::Cleared, -1, -1, 0.0),
        EventKind::PayloadEstimate { move_id, mass, .. } => (
            ArmctlEventKind::PayloadEstimate,
            i64::from(move_id),
            -1,
            mass,
        ),
    }
}

const KIND_NAMES: [&CStr; 11] = [
    c"accepted",
    c"started",
    c"alarm",
    c"hover",
    c"replan",
    c"arrival",
    c"stopping",
    c"aborted",
    c"fault",
    c"cleared",
    c"payload_estimate",
];

fn describe(w: &mut impl Write, kind: &EventKind) -> std::fmt::Result {
    match kind {
        EventKind::Accepted {
            move_id,
            time_to_go,
        } => write!(w, "move {move_id} accepted: {time_to_go:.6} s to go"),
        EventKind::Started {
            move_id,
            time_to_go,
            ..
        } => write!(w, "move {move_id} started: {time_to_go:.6} s to go"),
        EventKind::Alarm {
            move_id,
            joint,
            integrated_error,
            limit,
            eased,
            ..
        } => {
            write!(w, "move {move_id}: joint {joint} alarm, integrated error {integrated_error:.6} rad (limit {limit:.6} rad); its limit eased to {eased:.6}")
        }
        EventKind::Hover { duration } => {
            write!(w, "hovering {duration:.6} s while a new plan is made")
        }
        EventKind::Replan {
            move_id,
            old_time_to_go,
            new_time_to_go,
            ..
        } => write!(
            w,
            "move {move_id} replanned: {old_time_to_go:.6} s to go became {new_time_to_go:.6} s"
        ),
        EventKind::Arrival {
            move_id,
            joint,
            position_error,
            velocity,
        } => {
            write!(w, "move {move_id}: joint {joint} arrived, {position_error:.6} rad from its target at {velocity:.6} rad/s")
        }
        EventKind::Stopping { move_id } => {
            write!(w, "move {move_id} ended moving: braking to rest")
        }
        EventKind::Aborted {
            move_id,
            joint,
            path_error,
        } => write!(
            w,
            "move {move_id} aborted: joint {joint}'s path error {path_error:.6} rad"
        ),
        EventKind::Fault { reason } => write!(w, "fault ({}): {reason}", reason.name()),
        EventKind::Cleared => write!(w, "fault cleared: holding where the arm is"),
        EventKind::PayloadEstimate {
            move_id,
            mass,
            com,
            mass_std,
        } => {
            write!(w, "move {move_id}: payload {mass:.4} kg (± {mass_std:.4} kg), centre of mass [{:.4}, {:.4}, {:.4}] m", com[0], com[1], com[2])
        }
    }
}

/// The oldest event not yet polled into `*event`, and whether there was one into `*got` (false:
/// `*event` untouched). Allocation-free.
#[no_mangle]
pub unsafe extern "C" fn armctl_controller_poll_event(
    controller: *mut ArmctlController,
    event: *mut ArmctlEvent,
    got: *mut bool,
) -> ArmctlStatus {
    guard(|| unsafe {
        let c = reference_mut(controller, "controller")?;
        let event = reference_mut(event, "event")?;
        let got = reference_mut(got, "got")?;
        if c.next == c.pending.len() {
            c.pending.clear();
            c.next = 0;
            c.ctl.take_events(&mut c.pending);
        }
        let Some(e) = c.pending.get(c.next).copied() else {
            *got = false;
            return Ok(());
        };
        c.next += 1;
        let (kind, move_id, joint, value) = event_fields(&e.kind);
        event.time = e.time;
        event.kind = kind;
        event.name = KIND_NAMES[kind as usize].as_ptr();
        event.move_id = move_id;
        event.joint = joint;
        event.value = value;
        event.cause = if let EventKind::Fault { reason } = &e.kind {
            cause_name(reason).as_ptr()
        } else {
            std::ptr::null()
        };
        // SAFETY: c_char and u8 have the same size and alignment.
        let bytes = std::slice::from_raw_parts_mut(
            event.message.as_mut_ptr().cast::<u8>(),
            ARMCTL_EVENT_MESSAGE_CAPACITY,
        );
        let _ = describe(&mut FixedText::new(bytes), &e.kind);
        *got = true;
        Ok(())
    })
}

#[cfg(test)]
mod tests;
