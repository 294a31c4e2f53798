"""armctl.plan_waypoints: a movement through waypoints, checked from the outside by sampling.

Each test names the wrong binding it catches.
"""

import math

import numpy as np
import pytest

import armctl


def straight(d=2.0, a=1.0):
    return armctl.plan_waypoints([0.0], [d], [[d / 2]], [100.0], [a])


def test_straight_line_is_one_triangle():
    """Rest to rest through the midpoint: total 2·sqrt(d/a) s, passed at sqrt(a·d) rad/s.
    Catches a binding that plans with the velocities at rest (41 % longer) or reports another
    object's duration."""
    tr = straight(2.0, 1.0)
    assert tr.duration == pytest.approx(2 * math.sqrt(2.0), rel=1e-9)
    assert tr.waypoint_velocities.shape == (1, 1)
    assert tr.waypoint_velocities[0, 0] == pytest.approx(math.sqrt(2.0), rel=1e-6)
    assert tr.waypoint_times[0] == pytest.approx(math.sqrt(2.0), rel=1e-6)


def test_passes_every_waypoint_continuously_within_limits():
    """Three joints, three waypoints: each waypoint's position at its time, position and velocity
    continuous across the boundaries, final state the target, limits kept (per direction too).
    Catches section start times not added to the sampling clock, rows of the waypoint array read
    as columns, and per-direction limits dropped on the way in."""
    start = [0.0, 1.0, -1.0]
    target = [2.0, -1.0, 0.5]
    wps = np.array([[0.5, 0.0, 0.0], [1.5, -0.5, 0.3], [1.8, 0.2, 0.4]])
    vmax, amax = [1.0, 2.0, 0.5], [2.0, 1.0, 3.0]
    vmin, amin = [-0.8, -1.5, -0.5], [-1.0, -1.0, -2.0]
    tr = armctl.plan_waypoints(start, target, wps, vmax, amax, velocity=[0.2, 0.0, 0.0], target_velocity=[0.1, 0.0, 0.0],
                               min_velocity=vmin, min_acceleration=amin)
    assert tr.dof == 3 and len(tr.sections) == 4
    starts = [s for s, _ in tr.sections]
    assert starts[0] == 0.0
    assert np.allclose(np.diff(starts + [tr.duration]), [t.duration for _, t in tr.sections])
    for k, tb in enumerate(tr.waypoint_times):
        p, v, _ = tr.at_time(tb)
        assert np.allclose(p, wps[k], atol=1e-8)
        assert np.allclose(v, tr.waypoint_velocities[k], atol=1e-8)
        pb, vb, _ = tr.at_time(tb - 1e-7)
        pa, va, _ = tr.at_time(tb + 1e-7)
        assert np.all(np.abs(pa - pb) < 1e-6) and np.all(np.abs(va - vb) < 1e-5)
    p, v, _ = tr.at_time(tr.duration)
    assert np.allclose(p, target, atol=1e-8) and np.allclose(v, [0.1, 0.0, 0.0], atol=1e-8)
    P, V, A = tr.sample(np.linspace(0, tr.duration, 3001))
    assert np.all(V <= np.array(vmax) + 1e-9) and np.all(V >= np.array(vmin) - 1e-9)
    assert np.all(A <= np.array(amax) + 1e-9) and np.all(A >= np.array(amin) - 1e-9)
    # the velocity integrates to the position
    ts = np.linspace(0, tr.duration, 3001)
    integ = P[0] + np.sum(0.5 * (V[1:] + V[:-1]) * np.diff(ts)[:, None], axis=0)
    assert np.allclose(integ, P[-1], atol=1e-3)


def test_fixed_velocities_and_stopping():
    """Given pass-through velocities are kept (None leaves a waypoint's to the planner), and the
    free plan is never slower than stopping at each. Catches a binding that ignores
    `waypoint_velocities` or mixes up which waypoint an entry belongs to."""
    args = ([0.0, 0.0], [3.0, 1.0], [[1.0, 0.5], [2.0, 0.2]], [1.5, 1.0], [2.0, 0.8])
    free = armctl.plan_waypoints(*args)
    stop = armctl.plan_waypoints(*args, waypoint_velocities=[[0.0, 0.0], [0.0, 0.0]])
    assert free.duration < stop.duration
    half = armctl.plan_waypoints(*args, waypoint_velocities=[None, [0.5, -0.1]])
    assert np.allclose(half.waypoint_velocities[1], [0.5, -0.1])
    assert half.duration >= free.duration - 1e-9


def test_bad_waypoints_raise_plan_error_with_the_waypoint():
    """Wrong length, NaN, outside the position limits, too many, a fixed velocity beyond its
    limit: `PlanError` naming joint, waypoint and keyword. Catches a check that names the wrong
    index or lets a bad waypoint through to the planner."""
    base = dict(position=[0.0, 0.0], target_position=[1.0, 1.0], max_velocity=[1.0, 1.0], max_acceleration=[1.0, 1.0])
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan_waypoints(waypoints=[[0.5, 0.5], [0.1, 0.2, 0.3]], **base)
    assert (e.value.waypoint, e.value.joint, e.value.setting, e.value.kind) == (1, 2, "waypoints", "invalid_input")
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan_waypoints(waypoints=[[0.5, float("nan")]], **base)
    assert (e.value.waypoint, e.value.joint) == (0, 1)
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan_waypoints(waypoints=[[0.5, 0.5], [0.0, 2.5]], position_limits=[[-2, 2], [-2, 2]], **base)
    assert (e.value.waypoint, e.value.joint, e.value.kind) == (1, 1, "out_of_reach")
    assert "2.5" in str(e.value) and "2" in str(e.value)
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan_waypoints(waypoints=[[0.5, 0.5]] * 33, **base)
    assert e.value.setting == "waypoints"
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan_waypoints(waypoints=[[0.5, 0.5]], waypoint_velocities=[[0.0, -1.5]], **base)
    assert (e.value.waypoint, e.value.joint, e.value.setting) == (0, 1, "waypoint_velocities")
    with pytest.raises(armctl.PlanError):
        armctl.plan_waypoints(waypoints=[[0.5, 0.5]], waypoint_velocities=[], **base)
    with pytest.raises(armctl.PlanError):
        straight().at_time(float("nan"))


def test_sections_are_trajectories():
    """The sections are `armctl.Trajectory` objects whose ends meet. Catches sections handed out
    as copies of one section."""
    tr = armctl.plan_waypoints([0.0], [0.0], [[1.0], [-0.5]], [2.0], [3.0])
    (s0, t0), (s1, t1), (s2, t2) = tr.sections
    assert isinstance(t0, armctl.Trajectory)
    assert t0.final_position[0] == pytest.approx(1.0) and t1.final_position[0] == pytest.approx(-0.5)
    assert s1 == pytest.approx(t0.duration) and s2 == pytest.approx(t0.duration + t1.duration)
    assert repr(tr).startswith("<WaypointTrajectory dof=1 waypoints=2")


def test_third_order_waypoints_from_python():
    # Catches `max_jerk` not reaching the third-order waypoint planner (a second-order
    # WaypointTrajectory: its acceleration steps at the corners), a section started from
    # another acceleration than the last ended with, a waypoint missed, the jerk beyond its
    # limit, and the second-order-only options accepted with max_jerk.
    start, target = [0.0, 0.0], [1.0, -0.5]
    wps = [[0.4, 0.3], [0.8, -0.2]]
    vmax, amax, jmax = [1.0, 1.0], [2.0, 2.0], [8.0, 8.0]
    tr = armctl.plan_waypoints(start, target, wps, vmax, amax, max_jerk=jmax)
    assert isinstance(tr, armctl.JerkWaypointTrajectory) and tr.dof == 2
    assert tr.waypoint_accelerations.shape == (2, 2) and tr.waypoint_velocities.shape == (2, 2)
    ts = np.linspace(0.0, tr.duration, 4001)
    p, v, a, j = tr.sample(ts)
    assert np.abs(j).max() <= 8.0 * (1 + 1e-9)
    assert np.abs(a).max() <= 2.0 * (1 + 1e-9) and np.abs(v).max() <= 1.0 * (1 + 1e-9)
    # the acceleration never steps: between samples it changes by at most jmax·dt
    dt = ts[1] - ts[0]
    assert np.abs(np.diff(a, axis=0)).max() <= 8.0 * dt * (1 + 1e-6)
    for k, t in enumerate(tr.waypoint_times):
        pk, vk, ak, _ = tr.at_time(t)
        assert np.allclose(pk, wps[k], atol=1e-9)
        assert np.allclose(vk, tr.waypoint_velocities[k], atol=1e-9) and np.allclose(ak, tr.waypoint_accelerations[k], atol=1e-9)
    pe, ve, ae, _ = tr.at_time(tr.duration)
    assert np.allclose(pe, target, atol=1e-9) and np.allclose(ve, 0.0, atol=1e-9) and np.allclose(ae, 0.0, atol=1e-9)
    # its sections are JerkTrajectories, back to back
    secs = tr.sections
    assert all(isinstance(s, armctl.JerkTrajectory) for _, s in secs)
    assert abs(secs[-1][0] + secs[-1][1].duration - tr.duration) < 1e-12
    # shorter than stopping at each waypoint (second order, too, is shorter than its stops)
    stop = sum(armctl.plan(a0, [0.0, 0.0], b0, [0.0, 0.0], vmax, amax, max_jerk=jmax, sync="exact").duration
               for a0, b0 in zip([start] + wps, wps + [target]))
    assert tr.duration < stop
    with pytest.raises(armctl.PlanError) as ei:
        armctl.plan_waypoints(start, target, wps, vmax, amax, shape="trapezoid", max_jerk=jmax)
    assert ei.value.setting == "shape"
    with pytest.raises(armctl.PlanError) as ei:
        armctl.plan_waypoints(start, target, wps, vmax, amax, acceleration=[0.5, 0.0])
    assert ei.value.setting == "acceleration"


def test_plan_takes_waypoints():
    # Catches `armctl.plan(..., waypoints=...)` planning a single move (the waypoints
    # dropped), a plan different from `plan_waypoints`' for the same problem, the third order
    # not reached with max_jerk, and options the sections cannot take accepted silently.
    args = ([0.0, 0.0], [0.0, 0.0], [1.0, -0.5], [0.0, 0.0], [1.0, 1.0], [2.0, 2.0])
    wps = [[0.4, 0.3], [0.8, -0.2]]
    tr = armctl.plan(*args, waypoints=wps)
    ref = armctl.plan_waypoints(args[0], args[2], wps, args[4], args[5])
    assert isinstance(tr, armctl.WaypointTrajectory)
    assert tr.duration == ref.duration and np.array_equal(tr.waypoint_velocities, ref.waypoint_velocities)
    tr3 = armctl.plan(*args, waypoints=wps, max_jerk=[8.0, 8.0], waypoint_velocities=[None, [0.3, -0.2]])
    assert isinstance(tr3, armctl.JerkWaypointTrajectory)
    assert np.allclose(tr3.waypoint_velocities[1], [0.3, -0.2])
    for kw, setting in [(dict(sync="paper"), "sync"), (dict(reject_illogical=True), "reject_illogical"), (dict(phase=True, max_jerk=[8.0, 8.0]), "phase")]:
        with pytest.raises(armctl.PlanError) as ei:
            armctl.plan(*args, waypoints=wps, **kw)
        assert ei.value.setting == setting
    with pytest.raises(armctl.PlanError) as ei:
        armctl.plan(*args, waypoint_velocities=[None])
    assert ei.value.setting == "waypoint_velocities"
    # a single move still refuses illogical calls by default (reject_illogical None: True)
    with pytest.raises(armctl.PlanError):
        armctl.plan([0.0], [0.0], [1.0], [-0.5], [1.0], [1.0])
