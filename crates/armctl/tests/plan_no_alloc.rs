//! Planning and sampling with fixed N allocate nothing: a counting global allocator proves it.

use armctl::plan::{
    fixed_time_profile, fixed_time_profile_limits, fixed_time_profile_relaxed_limits,
    min_time_profile, min_time_profile_limits, plan, plan_any_dof, plan_any_dof_into, plan_into,
    AnyDofProblem, AnyDofTrajectory, JointLimits, JointState, PlanOptions, Problem, Shape,
    Synchronization, Trajectory,
};
use armctl::plan::{
    plan_jerk, plan_jerk_any_dof, plan_jerk_any_dof_into, plan_jerk_into, AnyDofJerkProblem,
    AnyDofJerkTrajectory, JerkOptions, JerkProblem, JerkState, JerkTrajectory,
};
use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;
use counting_alloc::allocations;

#[test]
fn plan_and_sample_without_allocation() {
    // problems prepared before counting: blocked, relaxed, braked, illogical-rejected, errors
    let mut a = Problem::<7>::rest_to_rest(
        [0.0; 7],
        [0.5, 0.2, -1.0, 3.0, 0.0, 0.1, 2.0],
        [1.0; 7],
        [1.0; 7],
    );
    a.velocity = [1.0, 0.0, 2.5, -0.5, 0.3, 1.0, 0.0];
    a.target_velocity = [1.0, 0.0, -0.2, 0.5, 0.0, 0.5, 0.0];
    let mut dynamic = AnyDofProblem::new(7);
    dynamic.position[..7].copy_from_slice(&a.position);
    dynamic.velocity[..7].copy_from_slice(&a.velocity);
    dynamic.target_position[..7].copy_from_slice(&a.target_position);
    dynamic.target_velocity[..7].copy_from_slice(&a.target_velocity);
    dynamic.max_velocity[..7].copy_from_slice(&a.max_velocity);
    dynamic.max_acceleration[..7].copy_from_slice(&a.max_acceleration);
    let mut too_many = dynamic;
    too_many.dof = 13;
    let mut bad = a;
    bad.target_velocity[1] = -0.5;
    let mut nan = a;
    nan.max_acceleration[6] = f64::NAN;
    // per-direction limits, with a start below min_velocity (braked) and a bad lower limit
    let mut asym = a;
    asym.min_velocity = Some([-0.4, -2.0, -2.0, -0.6, -0.3, -1.0, -0.5]);
    asym.min_acceleration = Some([-3.0, -0.2, -1.5, -0.7, -4.0, -1.0, -0.25]);
    let mut asym_any_dof = dynamic;
    let (mut mv, mut ma) = ([-1.0; armctl::MAX_DOF], [-1.0; armctl::MAX_DOF]);
    mv[..7].copy_from_slice(&asym.min_velocity.unwrap());
    ma[..7].copy_from_slice(&asym.min_acceleration.unwrap());
    asym_any_dof.min_velocity = Some(mv);
    asym_any_dof.min_acceleration = Some(ma);
    let mut asym_bad = asym;
    asym_bad.min_acceleration.as_mut().unwrap()[3] = 0.0;
    let lim = JointLimits {
        min_velocity: -0.5,
        max_velocity: 1.0,
        min_acceleration: -2.0,
        max_acceleration: 0.5,
    };
    let options = [
        PlanOptions::default(),
        PlanOptions {
            forbid_overspeed: true,
            ..Default::default()
        },
        PlanOptions {
            synchronization: Synchronization::Exact,
            ..Default::default()
        },
        PlanOptions {
            shape: Shape::Trapezoid,
            ..Default::default()
        },
        PlanOptions {
            synchronization: Synchronization::Exact,
            shape: Shape::Trapezoid,
            ..Default::default()
        },
    ];
    let before = allocations();
    let mut acc = 0.0;
    for o in &options {
        let tr = plan(&a, o).expect("plannable");
        for k in 0..200 {
            let s = tr.at(tr.duration() * (k as f64 / 150.0 - 0.1));
            acc += s[0].position + s[6].velocity;
        }
        acc += tr.position_extrema()[2].0 + tr.final_velocity()[0];
        assert!(plan(&bad, o).is_err());
        assert!(plan(&nan, o).is_err());
        let tr = plan(&asym, o).expect("plannable");
        acc += tr.at(0.7)[2].position + tr.duration();
        assert!(plan(&asym_bad, o).is_err());
        let tr = plan_any_dof(&asym_any_dof, o).expect("plannable");
        acc += tr.at(0.7)[2].position;
    }
    acc += min_time_profile_limits(0.0, -0.8, 1.0, 0.2, &lim)
        .unwrap()
        .duration();
    acc += fixed_time_profile_limits(0.0, 0.0, -1.0, 0.0, &lim, 6.0, Shape::Spread)
        .unwrap()
        .duration();
    acc += fixed_time_profile_relaxed_limits(0.0, 0.9, 0.1, 0.5, &lim, 6.0, Shape::Trapezoid)
        .unwrap()
        .final_velocity;
    let p = min_time_profile(0.0, 1.0, 0.5, 1.0, 1.0, 1.0).unwrap();
    acc += p.at(0.3).velocity;
    let q = fixed_time_profile(0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 3.0, Shape::Spread).unwrap();
    acc += q.at(1.0).position;
    let mut slot = Trajectory::<7>::default();
    for o in &options {
        plan_into(&a, o, &mut slot).expect("plannable");
        acc += slot.at(0.5)[3].position;
    }
    let mut dyn_slot = AnyDofTrajectory::default();
    let mut states = [JointState::default(); 7];
    for o in &options {
        let tr = plan_any_dof(&dynamic, o).expect("plannable");
        acc += tr.at(0.4)[2].velocity + tr.final_velocity(0);
        plan_any_dof_into(&dynamic, o, &mut dyn_slot).expect("plannable");
        dyn_slot.at_into(0.3, &mut states);
        acc += states[6].position;
        assert!(dyn_slot.try_at_into(f64::NAN, &mut states).is_err());
        assert!(plan_any_dof(&too_many, o).is_err());
    }
    assert!(slot.try_at(f64::NAN).is_err());
    let after = allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "allocations while planning or sampling");
}

#[test]
fn third_order_plan_and_sample_without_allocation() {
    // prepared before counting: a braked start, blocked and relaxed joints, per-direction
    // limits, a refused problem, a NaN time
    let mut a = JerkProblem::<7>::rest_to_rest(
        [0.0; 7],
        [0.5, 0.2, -1.0, 3.0, 0.0, 0.1, 2.0],
        [1.0; 7],
        [1.0; 7],
        [4.0, 1.0, 10.0, 2.0, 3.0, 1.0, 0.5],
    );
    a.velocity = [1.3, 0.0, 0.9, -0.5, 0.3, 1.0, 0.0];
    a.acceleration = [0.2, -0.5, 0.0, 0.9, -1.0, 0.0, 0.3];
    a.target_velocity = [0.5, 0.0, -0.2, 0.5, 0.0, 0.5, 0.0];
    a.target_acceleration = [0.0, 0.1, 0.0, -0.2, 0.0, 0.0, 0.0];
    let mut asym = a;
    asym.min_velocity = Some([-0.4, -2.0, -2.0, -0.6, -0.3, -1.0, -0.5]);
    asym.min_acceleration = Some([-3.0, -0.2, -1.5, -0.7, -4.0, -1.0, -0.25]);
    let mut bad = a;
    bad.max_jerk[5] = -1.0;
    let mut d = AnyDofJerkProblem::new(7);
    d.position[..7].copy_from_slice(&a.position);
    d.velocity[..7].copy_from_slice(&a.velocity);
    d.acceleration[..7].copy_from_slice(&a.acceleration);
    d.target_position[..7].copy_from_slice(&a.target_position);
    d.target_velocity[..7].copy_from_slice(&a.target_velocity);
    d.target_acceleration[..7].copy_from_slice(&a.target_acceleration);
    d.max_velocity[..7].copy_from_slice(&a.max_velocity);
    d.max_acceleration[..7].copy_from_slice(&a.max_acceleration);
    d.max_jerk[..7].copy_from_slice(&a.max_jerk);
    let options = [
        JerkOptions::default(),
        JerkOptions {
            synchronization: Synchronization::Exact,
            ..Default::default()
        },
        JerkOptions {
            reject_illogical: false,
            ..Default::default()
        },
    ];
    let mut slot = JerkTrajectory::<7>::default();
    let mut dyn_slot = AnyDofJerkTrajectory::default();
    let mut states = [JerkState::default(); 7];
    let before = allocations();
    let mut acc = 0.0;
    for o in &options {
        let tr = plan_jerk(&a, o).expect("plannable");
        for k in 0..200 {
            let s = tr.at(tr.duration() * (k as f64 / 150.0 - 0.1));
            acc += s[0].position + s[6].velocity + s[3].jerk;
        }
        acc += tr.position_extrema()[2].0 + tr.final_state()[0].velocity + tr.min_durations()[1];
        let tr = plan_jerk(&asym, o).expect("plannable");
        acc += tr.at(0.7)[2].position;
        assert!(plan_jerk(&bad, o).is_err());
        plan_jerk_into(&a, o, &mut slot).expect("plannable");
        acc += slot.at(0.5)[3].acceleration;
        let tr = plan_jerk_any_dof(&d, o).expect("plannable");
        acc += tr.duration();
        plan_jerk_any_dof_into(&d, o, &mut dyn_slot).expect("plannable");
        dyn_slot.try_at_into(0.3, &mut states).expect("finite time");
        acc += states[6].position;
        assert!(dyn_slot.try_at_into(f64::NAN, &mut states).is_err());
    }
    let after = allocations();
    assert!(acc.is_finite());
    assert_eq!(
        after - before,
        0,
        "allocations while planning or sampling third order"
    );
}

/// Waypoint plans of both orders into slots made beforehand, and phase synchronisation,
/// allocate nothing (the search and its scratch plans live on the stack).
#[test]
fn waypoint_and_phase_plans_without_allocation() {
    use armctl::plan::{
        plan_waypoints, plan_waypoints_jerk, JerkWaypointProblem, JerkWaypointTrajectory, Waypoint,
        WaypointOptions, WaypointProblem, WaypointTrajectory,
    };
    let mut p2 = AnyDofProblem::new(3);
    p2.target_position[..3].copy_from_slice(&[1.0, -0.5, 0.3]);
    p2.max_velocity[..3].copy_from_slice(&[1.0, 1.0, 2.0]);
    p2.max_acceleration[..3].copy_from_slice(&[2.0, 1.0, 3.0]);
    let mut p3 = AnyDofJerkProblem::new(3);
    p3.target_position = p2.target_position;
    p3.max_velocity = p2.max_velocity;
    p3.max_acceleration = p2.max_acceleration;
    p3.max_jerk[..3].copy_from_slice(&[8.0, 5.0, 10.0]);
    let wps = [
        Waypoint::new(&[0.4, 0.2, -0.1]),
        Waypoint::new(&[0.8, -0.3, 0.2]),
    ];
    let options = WaypointOptions {
        sweeps: 1,
        ..Default::default()
    };
    let mut out2 = Box::<WaypointTrajectory>::default();
    let mut out3 = Box::<JerkWaypointTrajectory>::default();
    let phase = JerkOptions {
        phase: true,
        synchronization: Synchronization::Exact,
        ..Default::default()
    };
    let mut slot = AnyDofJerkTrajectory::default();
    let before = allocations();
    plan_waypoints(
        &WaypointProblem {
            problem: p2,
            waypoints: &wps,
        },
        &options,
        &mut out2,
    )
    .expect("plannable");
    plan_waypoints_jerk(
        &JerkWaypointProblem {
            problem: p3,
            waypoints: &wps,
        },
        &options,
        &mut out3,
    )
    .expect("plannable");
    plan_jerk_any_dof_into(&p3, &phase, &mut slot).expect("plannable");
    let mut states = [JerkState::default(); 3];
    out3.at_into(0.5, &mut states);
    let after = allocations();
    assert!(slot.phase_synchronized());
    assert!(
        out2.duration() > 0.0
            && out3.duration() > out2.duration() * 0.5
            && states[0].position.is_finite()
    );
    assert_eq!(
        after - before,
        0,
        "allocations while planning through waypoints or in phase"
    );
}
