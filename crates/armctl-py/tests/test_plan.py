"""Tests of armctl.plan from Python, with Ruckig (second order) as the oracle for durations."""

import math

import numpy as np
import pytest

import armctl


def integrate(tr, joint, p0, v0, t):
    """Where a joint's segments, integrated from (p0, v0) with only their accelerations and start
    times, put it at t (s): independent of the stored target that at_time returns at the end."""
    segs = tr.segments(joint)
    p, v = p0, v0
    for k, (start, _, _, acc) in enumerate(segs):
        end = min(segs[k + 1][0] if k + 1 < len(segs) else t, t)
        dt = max(end - start, 0.0)
        p += dt * (v + 0.5 * acc * dt)
        v += acc * dt
    return p, v


def test_worked_example_exact_and_paper():
    args = ([0.0, 0.0], [1.0, 0.0], [0.5, 0.2], [1.0, 0.0], [1.0, 1.0], [1.0, 1.0])
    ex = armctl.plan(*args, sync="exact")
    assert ex.duration == pytest.approx(2 + math.sqrt(2), rel=1e-12)
    assert ex.min_durations == pytest.approx([0.5, 2 * math.sqrt(0.2)], rel=1e-12)
    lo, hi = ex.blocked_intervals[0]
    assert lo == pytest.approx(2 - math.sqrt(2)) and hi == pytest.approx(2 + math.sqrt(2))
    assert ex.relaxed.tolist() == [False, False]
    pa = armctl.plan(*args)  # sync="paper" is the default
    assert pa.duration == pytest.approx(2 * math.sqrt(0.2), rel=1e-12)
    assert pa.relaxed.tolist() == [True, False]
    assert 0.0 <= pa.final_velocity[0] < 1.0
    p, v, a = pa.at_time(pa.duration)
    assert isinstance(p, np.ndarray) and p.shape == (2,)
    for tr in (ex, pa):
        for j, (p0, v0, pf) in enumerate([(0.0, 1.0, 0.5), (0.0, 0.0, 0.2)]):
            end, vend = integrate(tr, j, p0, v0, tr.duration)
            assert end == pytest.approx(pf, abs=1e-12)
            assert vend == pytest.approx(tr.final_velocity[j], abs=1e-12)


def test_sample_shapes_and_continuity():
    tr = armctl.plan([0.0, 1.0, -1.0], [0.0, 0.5, 0.0], [1.0, 2.0, -2.0], [0.2, 0.0, -0.3],
                     [1.0, 2.0, 1.5], [2.0, 1.0, 3.0], shape="trapezoid")
    ts = np.linspace(-0.5, tr.duration + 0.5, 2001)
    P, V, A = tr.sample(ts)
    assert P.shape == V.shape == A.shape == (len(ts), 3)
    dt = ts[1] - ts[0]
    assert np.all(np.abs(np.diff(V, axis=0)) <= np.array([2.0, 1.0, 3.0]) * dt * (1 + 1e-9) + 1e-12)
    assert P[0] == pytest.approx([0.0, 1.0, -1.0])
    # after the end: final velocity, zero acceleration, position extrapolates
    assert A[-1] == pytest.approx([0.0, 0.0, 0.0])
    assert V[-1] == pytest.approx([0.2, 0.0, -0.3])
    assert P[-1] == pytest.approx(np.array([1.0, 2.0, -2.0]) + 0.5 * np.array([0.2, 0.0, -0.3]), abs=1e-9)
    lo = [e[0] for e in tr.position_extrema]
    assert np.all(P.min(axis=0)[: 3] >= np.array(lo) - 1e-9 - 0.5 * 0.3)


def test_errors_raise_plan_error_with_joint_and_kind():
    good = dict(position=[0.0, 0.0], velocity=[0.0, 0.0], target_position=[1.0, 1.0],
                target_velocity=[0.0, 0.0], max_velocity=[1.0, 1.0], max_acceleration=[1.0, 1.0])
    cases = [
        (dict(target_velocity=[0.0, -0.5]), 1, "illogical"),
        (dict(max_acceleration=[1.0, 0.0]), 1, "invalid_input"),
        (dict(target_position=[float("nan"), 1.0]), 0, "invalid_input"),
        (dict(target_velocity=[0.0, 2.0]), 1, "out_of_reach"),
        (dict(position_limits=[(-1.0, 0.5), (-1.0, 2.0)]), 0, "out_of_reach"),
        (dict(velocity=[0.0, 1.0], position_limits=[(-1.0, 2.0), (-1.0, 1.2)],
              max_acceleration=[1.0, 0.3]), 1, "out_of_reach"),
    ]
    for change, joint, kind in cases:
        kw = {**good, **change}
        with pytest.raises(armctl.PlanError) as ei:
            armctl.plan(**kw)
        assert isinstance(ei.value, ValueError)
        assert ei.value.joint == joint and ei.value.kind == kind, (change, ei.value)
    with pytest.raises(armctl.PlanError):
        armctl.plan([], [], [], [], [], [])
    with pytest.raises(ValueError):
        armctl.plan(**good, sync="fast")


def test_inputs_accept_lists_tuples_and_arrays_up_to_12_joints():
    for n in (1, 6, 12):
        x = np.linspace(0.1, 1.0, n)
        a = armctl.plan(x, np.zeros(n), 2 * x, np.zeros(n), np.ones(n), np.ones(n))
        b = armctl.plan(list(x), tuple(np.zeros(n)), list(2 * x), [0.0] * n, [1.0] * n, [1.0] * n)
        assert a.duration == b.duration and a.dof == n
        # rest to rest over x at unit limits: the farthest joint takes 2·sqrt(max x) s
        assert a.duration == pytest.approx(2.0 * math.sqrt(x.max()), rel=1e-12)
    for make in (list, tuple, np.array):
        with pytest.raises(armctl.PlanError) as ei:
            armctl.plan(make([0.0] * 13), [0.0] * 13, [1.0] * 13, [0.0] * 13, [1.0] * 13, [1.0] * 13)
        assert ei.value.kind == "invalid_input" and ei.value.joint == 12
        assert "at most 12 joints" in str(ei.value)


def test_mismatched_lengths_name_the_joint():
    good = ([0.0, 0.0, 0.0], [0.0] * 3, [1.0, 1.0, 1.0], [0.0] * 3, [1.0] * 3, [1.0] * 3)
    for k in range(1, 6):
        args = list(good)
        args[k] = args[k][:2]
        with pytest.raises(armctl.PlanError) as ei:
            armctl.plan(*args)
        assert ei.value.kind == "invalid_input" and ei.value.joint == 2, (k, ei.value)
        assert "has 2 joints, position has 3" in str(ei.value)
    with pytest.raises(armctl.PlanError) as ei:
        armctl.plan(*good, position_limits=[(-1.0, 2.0)] * 4)
    assert ei.value.kind == "invalid_input" and ei.value.joint == 3


def test_daring_flags_joints_near_their_velocity_limit():
    # joint 0 cruises at its limit for 9 s; joint 1 covers 0.01 rad in the 11 s, peaking at
    # 2·0.01/11 ≈ 0.0018 of its limit
    args = ([0.0, 0.0], [0.0, 0.0], [10.0, 0.01], [0.0, 0.0], [1.0, 1.0], [1.0, 1.0])
    tr = armctl.plan(*args)
    assert tr.daring is True and tr.daring_joints.tolist() == [True, False]
    tr = armctl.plan(*args, daring_fraction=1.0)
    assert tr.daring is False and tr.daring_joints.tolist() == [False, False]
    tr = armctl.plan(*args, daring_fraction=0.001)
    assert tr.daring_joints.tolist() == [True, True]
    for bad in (float("nan"), -0.5, 0.0):
        with pytest.raises(armctl.PlanError) as ei:
            armctl.plan(*args, daring_fraction=bad)
        assert ei.value.kind == "invalid_input" and ei.value.joint is None


def test_forbid_overspeed_keeps_the_band_or_says_so():
    # moving at 1 rad/s, to arrive at 0.5 rad/s in 2 s (set by joint 1): 1.2 rad fits the band
    # [0.5, 1] rad/s, 2.5 rad does not
    for dist, flagged in ((1.2, False), (2.5, True)):
        args = ([0.0, 0.0], [1.0, 0.0], [dist, 2.0], [0.5, 0.0], [3.0, 2.0], [2.0, 2.0])
        tr = armctl.plan(*args, forbid_overspeed=True)
        assert tr.overspeed_joints.tolist() == [flagged, True]
        _, v, _ = tr.sample(np.linspace(0.0, tr.duration, 401))
        assert (v[:, 0].max() <= 1.0 + 1e-12) == (not flagged)
        assert armctl.plan(*args).overspeed_joints.tolist() == [False, False]


def test_nan_time_is_refused():
    tr = armctl.plan([0.0], [0.0], [1.0], [0.0], [1.0], [1.0])
    with pytest.raises(armctl.PlanError) as ei:
        tr.at_time(float("nan"))
    assert ei.value.kind == "invalid_input"
    with pytest.raises(armctl.PlanError):
        tr.sample([0.0, float("nan")])
    p, v, a = tr.at_time(float("inf"))
    assert (p[0], v[0], a[0]) == (1.0, 0.0, 0.0)


def test_planner_object_matches_function():
    pl = armctl.Planner(sync="exact", shape="trapezoid")
    args = ([0.0, 1.0], [0.3, -0.2], [1.0, -1.0], [0.5, 0.0], [1.0, 2.0], [1.0, 0.5])
    assert pl.plan(*args).duration == armctl.plan(*args, sync="exact", shape="trapezoid").duration


def ruckig_problem(rng, n):
    p = rng.normal(0.0, 4.0, n)
    pt = rng.normal(0.0, 4.0, n)
    v = np.where(rng.random(n) < 0.9, rng.normal(0.0, 0.8, n), 0.0)
    vt = np.where(rng.random(n) < 0.7, rng.normal(0.0, 0.8, n), 0.0)
    vm = rng.uniform(0.1, 12.0, n) + np.abs(vt)
    am = rng.uniform(0.1, 12.0, n)
    return [list(map(float, x)) for x in (p, v, pt, vt, vm, am)]


@pytest.mark.parametrize("n", [1, 3, 6])
def test_exact_durations_equal_ruckigs(n):
    ruckig = pytest.importorskip("ruckig")
    rng = np.random.default_rng(20 + n)
    otg = ruckig.Ruckig(n)
    inp = ruckig.InputParameter(n)
    out = ruckig.Trajectory(n)
    planner = armctl.Planner(sync="exact", reject_illogical=False)
    worst = 0.0
    lengthened = 0
    for _ in range(3000):
        p, v, pt, vt, vm, am = ruckig_problem(rng, n)
        inp.current_position, inp.current_velocity = p, v
        inp.target_position, inp.target_velocity = pt, vt
        inp.max_velocity, inp.max_acceleration = vm, am
        otg.calculate(inp, out)
        tr = planner.plan(p, v, pt, vt, vm, am)
        rel = abs(tr.duration - out.duration) / max(out.duration, 1e-300)
        worst = max(worst, rel)
        assert rel <= 1e-9, (p, v, pt, vt, vm, am, tr.duration, out.duration)
        assert tr.min_durations == pytest.approx(list(out.independent_min_durations), rel=1e-9)
        # lengthened past a blocked interval exactly where Ruckig lengthens its move
        mine = tr.duration > max(tr.min_durations) * (1 + 1e-12)
        theirs = out.duration > max(out.independent_min_durations) * (1 + 1e-12)
        assert mine == theirs, (p, v, pt, vt, vm, am)
        lengthened += mine
    assert worst <= 1e-9
    # the distribution does exercise blocked intervals (~0.25 % of 6-joint problems)
    assert lengthened >= {1: 0, 3: 1, 6: 2}[n], lengthened


def test_before_the_start_the_start_state_is_held_acceleration_included():
    # Catches the first segment's acceleration handed out before the start (at_time(-1) gave
    # 2 rad/s² for a start at rest, sample() the same), and a state after the end other than the
    # final one carried on at its velocity. The expected states are the call's own inputs.
    p0, v0, pf, vf = [0.1, -0.3], [0.5, 0.0], [1.0, 0.4], [0.2, 0.0]
    t = armctl.plan(p0, v0, pf, vf, max_velocity=[1.0, 1.0], max_acceleration=[2.0, 3.0])
    p, v, a = t.at_time(-1.0)
    assert np.array_equal(p, p0) and np.array_equal(v, v0) and np.array_equal(a, [0.0, 0.0])
    assert np.all(np.abs(t.at_time(0.0)[2]) > 0), "the first segment accelerates both joints"
    p, v, a = t.at_time(t.duration + 1.0)
    assert np.allclose(p, np.add(pf, vf), atol=1e-12) and np.allclose(v, vf, atol=1e-12) and np.array_equal(a, [0.0, 0.0])
    P, V, A = t.sample([-0.5, -1e-9, t.duration + 1.0])
    assert np.array_equal(A[:2], np.zeros((2, 2))) and np.array_equal(P[0], p0) and np.array_equal(V[1], v0)
