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
