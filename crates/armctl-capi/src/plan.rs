//! The planner: a problem as a plain struct, its trajectory behind a handle.

use crate::{
    fail, free_handle, guard, joints_mut, new_handle, reference, write_out, ArmctlStatus, Failure,
    ARMCTL_MAX_DOF,
};
use armctl::control::MotionPlan;
use armctl::plan::{
    plan_any_dof, plan_jerk_any_dof, AnyDofJerkProblem, AnyDofProblem, JerkOptions, JointState,
    PlanError, PlanOptions, Synchronization,
};
use armctl::MAX_DOF;

/// How the joints of a plan are brought to one duration (`ArmctlPlanProblem::synchronization`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmctlSynchronization {
    /// The paper's (the default): the duration is the slowest joint's minimum time; a joint that
    /// cannot take that long without reversing gives up its final velocity, never its position.
    Paper = 0,
    /// Final states exactly as asked: the shortest duration every joint can take.
    Exact = 1,
}

/// A planning problem for `dof` joints, from a state to a target state within limits. Made ready by
/// `armctl_plan_problem_init` (rest to rest at 0 rad, zero limits the planner refuses until they
/// are set, unbounded positions, second order, the paper's synchronisation); the first `dof`
/// entries of each array are read.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmctlPlanProblem {
    /// Number of joints, 1 ..= ARMCTL_MAX_DOF.
    pub dof: usize,
    /// Start positions, rad (m).
    pub position: [f64; ARMCTL_MAX_DOF],
    /// Start velocities, rad/s; may exceed the limit (the joint is braked first).
    pub velocity: [f64; ARMCTL_MAX_DOF],
    /// Start accelerations, rad/s² (third order only; 0 in a second-order problem).
    pub acceleration: [f64; ARMCTL_MAX_DOF],
    /// Target positions, rad.
    pub target_position: [f64; ARMCTL_MAX_DOF],
    /// Target velocities, rad/s.
    pub target_velocity: [f64; ARMCTL_MAX_DOF],
    /// Target accelerations, rad/s² (third order only; 0 in a second-order problem).
    pub target_acceleration: [f64; ARMCTL_MAX_DOF],
    /// Velocity limits, rad/s, positive.
    pub max_velocity: [f64; ARMCTL_MAX_DOF],
    /// Acceleration limits, rad/s², positive.
    pub max_acceleration: [f64; ARMCTL_MAX_DOF],
    /// Jerk limits, rad/s³, positive (read when `third_order`).
    pub max_jerk: [f64; ARMCTL_MAX_DOF],
    /// Whether `min_velocity` is given; otherwise the limit is −`max_velocity` (symmetric).
    pub has_min_velocity: bool,
    /// Lower velocity limits, rad/s, negative.
    pub min_velocity: [f64; ARMCTL_MAX_DOF],
    /// Whether `min_acceleration` is given; otherwise −`max_acceleration`.
    pub has_min_acceleration: bool,
    /// Lower acceleration limits, rad/s², negative.
    pub min_acceleration: [f64; ARMCTL_MAX_DOF],
    /// Lower position bounds, rad; −∞ for none.
    pub min_position: [f64; ARMCTL_MAX_DOF],
    /// Upper position bounds, rad; +∞ for none.
    pub max_position: [f64; ARMCTL_MAX_DOF],
    /// Third order (jerk-limited, the acceleration continuous) where true; second order (the
    /// paper's, acceleration-limited) where false.
    pub third_order: bool,
    /// An `ArmctlSynchronization` value.
    pub synchronization: u32,
}

/// A planned trajectory (opaque), second or third order; freed by `armctl_trajectory_free`.
pub struct ArmctlTrajectory {
    pub(crate) plan: MotionPlan,
}

fn plan_failure(e: PlanError) -> Failure {
    fail(ArmctlStatus::PlanError, e)
}

/// Make `*problem` ready for `dof` joints (see `ArmctlPlanProblem`).
#[no_mangle]
pub unsafe extern "C" fn armctl_plan_problem_init(
    problem: *mut ArmctlPlanProblem,
    dof: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        if !(1..=MAX_DOF).contains(&dof) {
            return Err(fail(
                ArmctlStatus::InvalidArgument,
                format_args!("dof = {dof}: a plan has 1 ..= {MAX_DOF} joints"),
            ));
        }
        let z = [0.0; ARMCTL_MAX_DOF];
        write_out(
            problem,
            "problem",
            ArmctlPlanProblem {
                dof,
                position: z,
                velocity: z,
                acceleration: z,
                target_position: z,
                target_velocity: z,
                target_acceleration: z,
                max_velocity: z,
                max_acceleration: z,
                max_jerk: z,
                has_min_velocity: false,
                min_velocity: z,
                has_min_acceleration: false,
                min_acceleration: z,
                min_position: [f64::NEG_INFINITY; ARMCTL_MAX_DOF],
                max_position: [f64::INFINITY; ARMCTL_MAX_DOF],
                third_order: false,
                synchronization: ArmctlSynchronization::Paper as u32,
            },
        )
    })
}

pub(crate) fn synchronization(value: u32, name: &str) -> Result<Synchronization, Failure> {
    match value {
        0 => Ok(Synchronization::Paper),
        1 => Ok(Synchronization::Exact),
        v => Err(fail(
            ArmctlStatus::InvalidArgument,
            format_args!("{name} = {v} names no synchronisation (0: paper, 1: exact)"),
        )),
    }
}

fn plan_problem(p: &ArmctlPlanProblem) -> Result<MotionPlan, Failure> {
    if !(1..=MAX_DOF).contains(&p.dof) {
        return Err(fail(
            ArmctlStatus::InvalidArgument,
            format_args!("dof = {}: a plan has 1 ..= {MAX_DOF} joints", p.dof),
        ));
    }
    let sync = synchronization(p.synchronization, "synchronization")?;
    let min_velocity = p.has_min_velocity.then_some(p.min_velocity);
    let min_acceleration = p.has_min_acceleration.then_some(p.min_acceleration);
    if p.third_order {
        let problem = AnyDofJerkProblem {
            dof: p.dof,
            position: p.position,
            velocity: p.velocity,
            acceleration: p.acceleration,
            target_position: p.target_position,
            target_velocity: p.target_velocity,
            target_acceleration: p.target_acceleration,
            max_velocity: p.max_velocity,
            max_acceleration: p.max_acceleration,
            max_jerk: p.max_jerk,
            min_velocity,
            min_acceleration,
            min_position: p.min_position,
            max_position: p.max_position,
        };
        let options = JerkOptions {
            synchronization: sync,
            ..JerkOptions::default()
        };
        return plan_jerk_any_dof(&problem, &options)
            .map(MotionPlan::Third)
            .map_err(plan_failure);
    }
    for j in 0..p.dof {
        for (name, v) in [
            ("acceleration", p.acceleration[j]),
            ("target_acceleration", p.target_acceleration[j]),
        ] {
            if v != 0.0 {
                return Err(fail(
                    ArmctlStatus::InvalidArgument,
                    format_args!("joint {j}: {name} = {v:?} rad/s², but a second-order plan starts and ends each joint at zero acceleration; set third_order"),
                ));
            }
        }
    }
    let problem = AnyDofProblem {
        dof: p.dof,
        position: p.position,
        velocity: p.velocity,
        target_position: p.target_position,
        target_velocity: p.target_velocity,
        max_velocity: p.max_velocity,
        max_acceleration: p.max_acceleration,
        min_position: p.min_position,
        max_position: p.max_position,
        min_velocity,
        min_acceleration,
    };
    let options = PlanOptions {
        synchronization: sync,
        ..PlanOptions::default()
    };
    plan_any_dof(&problem, &options)
        .map(MotionPlan::Second)
        .map_err(plan_failure)
}

/// Plan `*problem` into a new trajectory `*out` (null there on failure). A refusal is
/// `ARMCTL_STATUS_PLAN_ERROR` naming the joint and the limit.
#[no_mangle]
pub unsafe extern "C" fn armctl_plan(
    problem: *const ArmctlPlanProblem,
    out: *mut *mut ArmctlTrajectory,
) -> ArmctlStatus {
    guard(|| unsafe {
        new_handle(out, || {
            let p = reference(problem, "problem")?;
            plan_problem(p).map(|plan| ArmctlTrajectory { plan })
        })
    })
}

/// Free a trajectory; null is ignored.
#[no_mangle]
pub unsafe extern "C" fn armctl_trajectory_free(trajectory: *mut ArmctlTrajectory) {
    unsafe { free_handle(trajectory) }
}

/// The trajectory's joint count into `*dof`.
#[no_mangle]
pub unsafe extern "C" fn armctl_trajectory_dof(
    trajectory: *const ArmctlTrajectory,
    dof: *mut usize,
) -> ArmctlStatus {
    guard(|| unsafe { write_out(dof, "dof", reference(trajectory, "trajectory")?.plan.dof()) })
}

/// The trajectory's duration into `*duration`, s.
#[no_mangle]
pub unsafe extern "C" fn armctl_trajectory_duration(
    trajectory: *const ArmctlTrajectory,
    duration: *mut f64,
) -> ArmctlStatus {
    guard(|| unsafe {
        write_out(
            duration,
            "duration",
            reference(trajectory, "trajectory")?.plan.duration(),
        )
    })
}

/// The trajectory's order into `*order`: 2 (acceleration-limited) or 3 (jerk-limited).
#[no_mangle]
pub unsafe extern "C" fn armctl_trajectory_order(
    trajectory: *const ArmctlTrajectory,
    order: *mut u32,
) -> ArmctlStatus {
    guard(|| unsafe {
        write_out(
            order,
            "order",
            u32::from(reference(trajectory, "trajectory")?.plan.order()),
        )
    })
}

/// Every joint's state at time `t` (s from the start; finite): positions (rad), velocities
/// (rad/s) and accelerations (rad/s²), `len` entries each, the joint count. Before the start the
/// start state; after the end the final velocity held.
#[no_mangle]
pub unsafe extern "C" fn armctl_trajectory_at(
    trajectory: *const ArmctlTrajectory,
    t: f64,
    position: *mut f64,
    velocity: *mut f64,
    acceleration: *mut f64,
    len: usize,
) -> ArmctlStatus {
    guard(|| unsafe {
        let tr = reference(trajectory, "trajectory")?;
        let n = tr.plan.dof();
        let position = joints_mut(position, len, n, "position")?;
        let velocity = joints_mut(velocity, len, n, "velocity")?;
        let acceleration = joints_mut(acceleration, len, n, "acceleration")?;
        if !t.is_finite() {
            return Err(fail(
                ArmctlStatus::InvalidArgument,
                format_args!("t = {t} s is not a finite number"),
            ));
        }
        let mut s = [JointState::default(); MAX_DOF];
        tr.plan.at_into(t, &mut s[..n]);
        for j in 0..n {
            position[j] = s[j].position;
            velocity[j] = s[j].velocity;
            acceleration[j] = s[j].acceleration;
        }
        Ok(())
    })
}
