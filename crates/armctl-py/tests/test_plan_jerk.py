"""Third-order planning from Python: `armctl.plan(..., max_jerk=...)` and `JerkTrajectory`.

Each result is checked against a computation that is not the planner's: the `ruckig` package's
durations (Ruckig's `Time` synchronisation), an integration written here of the jerk the plan
samples, the limits, a closed form. Each test names the wrong code it would catch.
Units: rad, rad/s, rad/s², rad/s³, s.
"""

import numpy as np
import pytest

import armctl

# ---------------------------------------------------------------------------------------------
# problems


def draw(rng, n, per_direction=False):
    """A random problem of `n` joints whose start and target lie inside the limits: |v|, |a|
    within them, and the velocity the start heads for while its acceleration is brought back to
    zero at the jerk limit (and the one the target is reached from) within them too. Start and
    target velocities and accelerations are non-zero; displacements of either sign (so some
    calls are "illogical": they need reject_illogical=False)."""
    keys = ("position", "velocity", "acceleration", "target_position", "target_velocity", "target_acceleration",
            "max_velocity", "max_acceleration", "max_jerk", "min_velocity", "min_acceleration")
    pr = {k: np.zeros(n) for k in keys}
    for i in range(n):
        while True:
            vmax, amax, jmax = rng.uniform(0.5, 5.0), rng.uniform(0.5, 10.0), rng.uniform(1.0, 50.0)
            vmin = -rng.uniform(0.5, 5.0) if per_direction else -vmax
            amin = -rng.uniform(0.5, 10.0) if per_direction else -amax
            v0, vf = rng.uniform(0.8 * vmin, 0.8 * vmax, 2)
            a0, af = rng.uniform(0.8 * amin, 0.8 * amax, 2)
            after = v0 + a0 * abs(a0) / (2 * jmax)
            before = vf - af * abs(af) / (2 * jmax)
            if vmin <= after <= vmax and vmin <= before <= vmax:
                break
        row = dict(position=rng.normal(0.0, 2.0), velocity=v0, acceleration=a0, target_position=rng.normal(0.0, 2.0),
                   target_velocity=vf, target_acceleration=af, max_velocity=vmax, max_acceleration=amax,
                   max_jerk=jmax, min_velocity=vmin, min_acceleration=amin)
        for k in keys:
            pr[k][i] = row[k]
    if not per_direction:
        del pr["min_velocity"], pr["min_acceleration"]
    return {k: [float(x) for x in v] for k, v in pr.items()}


def plan3(pr, sync="exact", reject_illogical=False, **kw):
    """`armctl.plan` of a problem dict (third order: it has `max_jerk`)."""
    pr = dict(pr)
    args = [pr.pop(k) for k in ("position", "velocity", "target_position", "target_velocity", "max_velocity", "max_acceleration")]
    return armctl.plan(*args, sync=sync, reject_illogical=reject_illogical, **pr, **kw)


def limits(pr, i):
    """Joint i's (vmin, vmax, amin, amax, jmax)."""
    vmax, amax = pr["max_velocity"][i], pr["max_acceleration"][i]
    return (pr.get("min_velocity", [-v for v in pr["max_velocity"]])[i], vmax,
            pr.get("min_acceleration", [-a for a in pr["max_acceleration"]])[i], amax, pr["max_jerk"][i])


def ruckig_solve(pr):
    """Ruckig's (duration, independent minimum durations) for the problem, in its `Time`
    synchronisation; fails the test where Ruckig refuses it (every problem drawn here is valid)."""
    ruckig = pytest.importorskip("ruckig")
    n = len(pr["position"])
    otg, inp, out = ruckig.Ruckig(n), ruckig.InputParameter(n), ruckig.Trajectory(n)
    inp.current_position, inp.current_velocity, inp.current_acceleration = pr["position"], pr["velocity"], pr["acceleration"]
    inp.target_position, inp.target_velocity = pr["target_position"], pr["target_velocity"]
    inp.target_acceleration = pr["target_acceleration"]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = pr["max_velocity"], pr["max_acceleration"], pr["max_jerk"]
    if "min_velocity" in pr:
        inp.min_velocity, inp.min_acceleration = pr["min_velocity"], pr["min_acceleration"]
    inp.synchronization = ruckig.Synchronization.Time
    res = otg.calculate(inp, out)
    assert res in (ruckig.Result.Working, ruckig.Result.Finished), (res, pr)
    return out.duration, list(out.independent_min_durations)


# ---------------------------------------------------------------------------------------------
# (a), (g): durations against Ruckig's


@pytest.mark.parametrize("n,count", [(1, 80), (3, 70), (6, 50)])
@pytest.mark.parametrize("per_direction", [False, True], ids=["symmetric", "per_direction"])
def test_exact_durations_equal_ruckigs(n, count, per_direction):
    # Catches a third-order step one or synchronisation that is not time-optimal (a longer
    # minimum time than Ruckig's), one that is infeasible (shorter), a missed blocked interval
    # (Exact would then take a duration Ruckig cannot), a start or target acceleration dropped on
    # the way to the core (the durations change), and per-direction limits that do not reach the
    # core (`min_velocity`, `min_acceleration` ignored or swapped: the durations change). Paper:
    # the slowest joint's minimum time unless it had to be extended to Exact's.
    rng = np.random.default_rng(1000 * n + 7 + per_direction)
    for _ in range(count):
        pr = draw(rng, n, per_direction)
        theirs, theirs_min = ruckig_solve(pr)
        tr = plan3(pr, sync="exact")
        assert isinstance(tr, armctl.JerkTrajectory)
        assert tr.duration == pytest.approx(theirs, rel=1e-9, abs=0), (pr, tr.duration, theirs)
        assert tr.min_durations == pytest.approx(theirs_min, rel=1e-9, abs=0), (pr, list(tr.min_durations), theirs_min)
        assert not tr.relaxed.any() and not tr.extended
        paper = plan3(pr, sync="paper")
        expect = theirs if paper.extended else max(theirs_min)
        assert paper.duration == pytest.approx(expect, rel=1e-9, abs=0), (pr, paper.duration, expect)


def test_durations_follow_the_start_and_target_accelerations():
    # Catches `acceleration` or `target_acceleration` read from the wrong argument (or one of
    # them left at zero): each changes Ruckig's duration, so each must change ours the same way.
    base = dict(position=[0.0], velocity=[0.3], acceleration=[0.0], target_position=[1.0], target_velocity=[0.2],
                target_acceleration=[0.0], max_velocity=[1.0], max_acceleration=[2.0], max_jerk=[5.0])
    seen = set()
    for a0, af in [(0.0, 0.0), (1.5, 0.0), (-1.5, 0.0), (0.0, 0.5), (0.0, -0.5), (1.0, -0.5)]:
        pr = dict(base, acceleration=[a0], target_acceleration=[af])
        tr = plan3(pr)
        theirs, _ = ruckig_solve(pr)
        assert tr.duration == pytest.approx(theirs, rel=1e-9, abs=0), (a0, af)
        seen.add(round(tr.duration, 9))
    assert len(seen) == 6


# ---------------------------------------------------------------------------------------------
# (b), (c): the samples integrate, end on the target and keep the limits


def grid(tr, step=2e-3):
    """Sample times over [0, duration]: a regular grid with every joint's segment start times
    added, so that each cell lies inside one constant-jerk piece of every joint."""
    ts = [np.linspace(0.0, tr.duration, max(2, int(tr.duration / step) + 1))]
    ts += [tr.segments(i)[:, 0] for i in range(tr.dof)]
    ts = np.unique(np.concatenate(ts))
    return ts[(ts >= 0.0) & (ts <= tr.duration)]


def integrate_jerk(ts, jerk, p0, v0, a0):
    """The exact integral of a jerk held constant over each cell at its left sample (the plan's
    jerk is right-continuous at a segment start), from the start state: (P, V, A) at `ts`."""
    m = len(ts)
    p, v, a = np.empty(m), np.empty(m), np.empty(m)
    p[0], v[0], a[0] = p0, v0, a0
    for k in range(m - 1):
        h, j = ts[k + 1] - ts[k], jerk[k]
        p[k + 1] = p[k] + h * (v[k] + h * (a[k] / 2 + h * j / 6))
        v[k + 1] = v[k] + h * (a[k] + h * j / 2)
        a[k + 1] = a[k] + h * j
    return p, v, a


def integration_cases():
    rng = np.random.default_rng(77)
    cases = [(draw(rng, 3), "exact") for _ in range(12)]
    cases += [(draw(rng, 2, per_direction=True), "exact") for _ in range(6)]
    cases += [(draw(rng, 3), "paper") for _ in range(6)]
    cases.append((relax_case()[0], "paper"))
    return cases


def test_sampled_jerk_integrates_to_the_samples_and_ends_on_the_target():
    # Catches `sample` or `at_time` returning a jerk that is not the derivative of the
    # acceleration it returns (a wrong sign, the jerk of the next piece, zero), states that do
    # not follow from the start (a profile built from the wrong start acceleration), a final
    # state that is the stored target rather than where the motion goes (the integral lands
    # elsewhere), a relaxed joint whose final velocity is reported but not reached, and `segments`
    # rows whose state is not the trajectory's at their start time.
    worst_end = 0.0
    for pr, sync in integration_cases():
        tr = plan3(pr, sync=sync)
        ts = grid(tr)
        P, V, A, J = tr.sample(ts)
        assert P.shape == V.shape == A.shape == J.shape == (len(ts), tr.dof)
        T = tr.duration
        for i in range(tr.dof):
            p, v, a = integrate_jerk(ts, J[:, i], pr["position"][i], pr["velocity"][i], pr["acceleration"][i])
            scale = 1.0 + np.abs(P[:, i]).max() + T * (np.abs(V[:, i]).max() + T * np.abs(A[:, i]).max())
            np.testing.assert_allclose(A[:, i], a, rtol=0, atol=1e-9 * (1 + np.abs(A[:, i]).max() + T * pr["max_jerk"][i]))
            np.testing.assert_allclose(V[:, i], v, rtol=0, atol=1e-9 * (1 + np.abs(V[:, i]).max() + T * np.abs(A[:, i]).max()))
            np.testing.assert_allclose(P[:, i], p, rtol=0, atol=1e-9 * scale)
            # where the motion ends: on the target (all of it, unless relaxed), and what
            # final_* report
            ends = (p[-1], v[-1], a[-1])
            reported = (tr.final_position[i], tr.final_velocity[i], tr.final_acceleration[i])
            np.testing.assert_allclose(ends, reported, rtol=0, atol=1e-8 * scale)
            assert ends[0] == pytest.approx(pr["target_position"][i], abs=1e-8 * scale)
            if not tr.relaxed[i]:
                np.testing.assert_allclose(ends[1:], [pr["target_velocity"][i], pr["target_acceleration"][i]],
                                           rtol=0, atol=1e-8 * scale)
            worst_end = max(worst_end, abs(ends[0] - pr["target_position"][i]) / scale)
            # the segment table: rows at the trajectory's state at their start, jerk within the limit
            seg = tr.segments(i)
            assert seg.shape[1] == 5 and len(seg) >= 1
            assert seg[0, 0] == 0.0 and np.all(np.diff(seg[:, 0]) > 0) and seg[-1, 0] < T
            for row in seg:
                at = [x[i] for x in tr.at_time(row[0])]
                np.testing.assert_allclose(row[1:], at, rtol=0, atol=1e-9 * scale)
    assert worst_end < 1e-8


def test_samples_keep_the_limits():
    # Catches a profile that breaks a velocity, acceleration or jerk limit (a blend of extremes
    # that overshoots, a brake that is not applied, per-direction limits read as symmetric ones
    # so that the smaller side is exceeded). Checked on a fine grid, at every segment start and
    # at each piece's velocity turning point (where a = 0 inside it), to 1e-9.
    rng = np.random.default_rng(5)
    cases = [(draw(rng, 3, per_direction=d), s) for d in (False, True) for s in ("exact", "paper") for _ in range(10)]
    cases.append((relax_case()[0], "paper"))
    for pr, sync in cases:
        tr = plan3(pr, sync=sync)
        for i in range(tr.dof):
            ts = list(grid(tr, step=1e-3))
            seg = tr.segments(i)
            bounds = np.append(seg[:, 0], tr.duration)
            for (t0, _, _, a, j), t1 in zip(seg, bounds[1:]):
                if j != 0 and 0 < -a / j < t1 - t0:
                    ts.append(t0 - a / j)
            P, V, A, J = tr.sample(np.array(ts))
            vmin, vmax, amin, amax, jmax = limits(pr, i)
            v, a, j = V[:, i], A[:, i], J[:, i]
            assert v.max() <= vmax + 1e-9 * (1 + vmax) and v.min() >= vmin - 1e-9 * (1 - vmin), (pr, i, v.min(), v.max())
            assert a.max() <= amax + 1e-9 * (1 + amax) and a.min() >= amin - 1e-9 * (1 - amin), (pr, i, a.min(), a.max())
            assert np.abs(j).max() <= jmax * (1 + 1e-9), (pr, i, np.abs(j).max())
            assert np.abs(seg[:, 4]).max() <= jmax * (1 + 1e-9)
            # position_extrema: the samples lie within it and reach it
            lo, hi = tr.position_extrema[i]
            assert P[:, i].min() >= lo - 1e-9 * (1 + abs(lo)) and P[:, i].max() <= hi + 1e-9 * (1 + abs(hi))
            assert P[:, i].min() == pytest.approx(lo, abs=1e-6 * (1 + abs(lo)))
            assert P[:, i].max() == pytest.approx(hi, abs=1e-6 * (1 + abs(hi)))


def test_rest_to_rest_closed_form_and_state_outside_the_motion():
    # Catches a wrong time-optimal shape (rest to rest with neither the velocity nor the
    # acceleration limit reached: four pieces of T/4, jerk +j, -j, -j, +j, distance 2j(T/4)^3),
    # and `at_time` before the start or after the end that does not hold the start state / the
    # final acceleration with jerk 0.
    d, j = 0.3, 2.0
    tr = armctl.plan([0.0], [0.0], [d], [0.0], [100.0], [100.0], sync="exact", max_jerk=[j])
    T = 4.0 * (d / (2 * j)) ** (1 / 3)
    assert tr.duration == pytest.approx(T, rel=1e-12)
    # (the two middle pieces of equal jerk are one segment)
    np.testing.assert_allclose(tr.segments(0)[:, 4], [j, -j, j])
    np.testing.assert_allclose(tr.segments(0)[:, 0], [0, T / 4, 3 * T / 4], rtol=1e-12)
    assert [x[0] for x in tr.at_time(-1.0)] == [0.0, 0.0, 0.0, 0.0]
    # moving at the end with an acceleration: held after it
    tr = armctl.plan([0.0], [0.0], [1.0], [0.5], [1.0], [2.0], max_jerk=[5.0], target_acceleration=[0.3])
    p, v, a, jj = (x[0] for x in tr.at_time(tr.duration + 0.5))
    assert (v, a, jj) == pytest.approx((0.5 + 0.3 * 0.5, 0.3, 0.0))
    assert p == pytest.approx(1.0 + 0.5 * 0.5 + 0.3 * 0.25 / 2)


# ---------------------------------------------------------------------------------------------
# (f): synchronisation


def relax_case():
    """The core's Paper relax case (crates/armctl/tests/plan_jerk.rs): joint 1, fast toward a
    target it can stop short of, to arrive still moving, has a blocked interval (lo, hi); joint
    0, rest to rest with limits that are never reached, has its minimum time t0 inside it
    (closed form: d = 2j(t0/4)^3). Returns (problem, t0, (lo, hi), d1)."""
    def one(d):
        return armctl.plan([0.0], [1.5], [d], [1.0], [3.0], [1.0], sync="exact", acceleration=[0.0],
                           target_acceleration=[0.2], max_jerk=[5.0])
    for d1 in (1.5, 1.8, 2.1, 2.5, 3.0, 4.0):
        blocked = one(d1).blocked_intervals[0]
        if blocked:
            break
    else:
        raise AssertionError("no blocked interval")
    lo, hi = blocked[0]
    t0, j0 = 0.5 * (lo + hi), 2.0
    d0 = 2.0 * j0 * (t0 / 4) ** 3
    pr = dict(position=[0.0, 0.0], velocity=[0.0, 1.5], acceleration=[0.0, 0.0], target_position=[d0, d1],
              target_velocity=[0.0, 1.0], target_acceleration=[0.0, 0.2], max_velocity=[100.0, 3.0],
              max_acceleration=[100.0, 1.0], max_jerk=[j0, 5.0])
    return pr, t0, (lo, hi), d1


def test_exact_waits_past_the_blocked_interval_and_paper_relaxes():
    # Catches an Exact policy that takes a duration inside a joint's blocked interval (that
    # joint could not arrive: the at-end state check fails) or not Ruckig's; a Paper policy
    # that lengthens the time instead of relaxing, relaxes the wrong joint (or one that could
    # arrive), scales the final velocity and acceleration by different factors, reports
    # `extended` wrongly, or misses the position.
    pr, t0, (lo, hi), d1 = relax_case()
    ex = plan3(pr, sync="exact", reject_illogical=True)
    assert ex.duration == pytest.approx(hi, rel=1e-9)
    assert ex.duration == pytest.approx(ruckig_solve(pr)[0], rel=1e-9)
    assert ex.min_durations[0] == pytest.approx(t0, rel=1e-9)
    assert ex.sync == "exact" and not ex.relaxed.any() and not ex.extended
    assert ex.blocked_intervals[1] and ex.blocked_intervals[1][0] == pytest.approx((lo, hi), rel=1e-12)
    paper = plan3(pr, sync="paper", reject_illogical=True)
    assert paper.sync == "paper"
    assert paper.duration == pytest.approx(t0, rel=1e-9)
    assert paper.relaxed.tolist() == [False, True]
    assert not paper.extended
    s = paper.final_velocity[1] / 1.0
    assert 0.0 <= s < 1.0
    assert paper.final_acceleration[1] == pytest.approx(s * 0.2, abs=1e-12)
    p, v, a, _ = paper.at_time(paper.duration)
    assert p[1] == pytest.approx(d1, abs=1e-9)
    assert (p[0], v[0], a[0]) == pytest.approx((pr["target_position"][0], 0.0, 0.0), abs=1e-9)
    r = repr(paper)
    assert r == f"JerkTrajectory(dof=2, duration={paper.duration!r}, sync='paper', extended=False, relaxed=[False, True])", r


def test_exact_every_joint_ends_with_the_slowest():
    # Catches a synchronisation that lets the faster joints finish early (each on its own
    # minimum time): every joint's pieces must cover the common duration, ending on its target
    # there, the last piece's jerk carrying it to the target at that time, not before.
    rng = np.random.default_rng(3)
    for _ in range(15):
        pr = draw(rng, 4)
        tr = plan3(pr, sync="exact")
        T = tr.duration
        assert T >= max(tr.min_durations) * (1 - 1e-12)
        assert T == pytest.approx(ruckig_solve(pr)[0], rel=1e-9)
        for i in range(tr.dof):
            seg = tr.segments(i)
            # the last piece, integrated here to T with its own jerk, lands on the target
            t0, p, v, a, j = seg[-1]
            h = T - t0
            assert h > 0
            end = (p + h * (v + h * (a / 2 + h * j / 6)), v + h * (a + h * j / 2), a + h * j)
            scale = 1 + abs(p) + T * (abs(v) + T * abs(a))
            target = (pr["target_position"][i], pr["target_velocity"][i], pr["target_acceleration"][i])
            np.testing.assert_allclose(end, target, rtol=0, atol=1e-8 * scale)


# ---------------------------------------------------------------------------------------------
# (d), (e): refusals


BASE = dict(position=[0.0, 0.0, 0.0], velocity=[0.0, 0.0, 0.0], target_position=[1.0, -1.0, 0.5],
            target_velocity=[0.0, 0.0, 0.0], max_velocity=[1.0, 1.0, 1.0], max_acceleration=[2.0, 2.0, 2.0],
            max_jerk=[5.0, 5.0, 5.0])


def refused(**change):
    pr = dict(BASE, **change)
    with pytest.raises(armctl.PlanError) as ei:
        plan3(pr, reject_illogical=True)
    return ei.value


@pytest.mark.parametrize("key,value,joint,kind,words", [
    ("position", [0.0, float("nan"), 0.0], 1, "invalid_input", "position"),
    ("acceleration", [0.0, 0.0, float("nan")], 2, "invalid_input", "acceleration"),
    ("max_jerk", [5.0, 5.0, -1.0], 2, "invalid_input", "max_jerk"),
    ("max_jerk", [0.0, 5.0, 5.0], 0, "invalid_input", "max_jerk"),
    ("max_jerk", [5.0, float("inf"), 5.0], 1, "invalid_input", "max_jerk"),
    ("max_jerk", [5.0, 5.0], 2, "invalid_input", "max_jerk"),
    ("acceleration", [0.0, 0.0, 0.0, 0.0], 3, "invalid_input", "acceleration"),
    ("target_acceleration", [0.0], 1, "invalid_input", "target_acceleration"),
    ("target_acceleration", [0.0, 2.5, 0.0], 1, "out_of_reach", "target_acceleration"),
    ("target_acceleration", [0.0, 0.0, -2.5], 2, "out_of_reach", "target_acceleration"),
    ("min_acceleration", [-1.0, 1.0, -1.0], 1, "invalid_input", "min_acceleration"),
    ("min_velocity", [-1.0, -1.0], 2, "invalid_input", "min_velocity"),
])
def test_bad_input_raises_plan_error_naming_the_joint(key, value, joint, kind, words):
    # Catches a refusal that escapes as a panic or a plain exception, names another joint (or
    # none), has the wrong kind, or does not say which quantity is wrong; and a wrong-length
    # third-order vector that is padded or cut instead of refused.
    change = {key: value}
    if key in ("min_velocity", "min_acceleration"):
        change = {"min_velocity": [-1.0] * 3, "min_acceleration": [-2.0] * 3, **change}
    e = refused(**change)
    assert isinstance(e, ValueError) and isinstance(e, armctl.Error)
    assert e.joint == joint, (e.joint, str(e))
    assert e.kind == kind, (e.kind, str(e))
    assert words in str(e), str(e)


def test_target_state_the_jerk_limit_cannot_reach_is_refused():
    # Catches a target whose acceleration, brought to zero at the jerk limit, is beyond the
    # velocity limit: the core refuses it naming the joint; it must not come back as a plan.
    e = refused(target_velocity=[0.0, 0.95, 0.0], target_acceleration=[0.0, -1.5, 0.0])
    assert e.joint == 1 and e.kind == "out_of_reach" and "velocity before the target" in str(e), str(e)


@pytest.mark.parametrize("option,value", [("shape", "trapezoid"), ("daring_fraction", 0.5), ("forbid_overspeed", True)])
def test_second_order_options_are_refused_with_max_jerk(option, value):
    # Catches an option third order cannot honour silently ignored (the call would look as if
    # it had a trapezoid shape, daring flags or an overspeed band): refused, naming the option,
    # from the function and from a Planner made with it.
    with pytest.raises(armctl.PlanError) as ei:
        plan3(BASE, **{option: value})
    assert ei.value.setting == option and ei.value.joint is None and option in str(ei.value)
    planner = armctl.Planner(**{option: value})
    args = [BASE[k] for k in ("position", "velocity", "target_position", "target_velocity", "max_velocity", "max_acceleration")]
    with pytest.raises(armctl.PlanError) as ei:
        planner.plan(*args, max_jerk=BASE["max_jerk"])
    assert ei.value.setting == option
    # the defaults spelt out are accepted
    plan3(BASE, shape="spread", daring_fraction=0.8, forbid_overspeed=False)


@pytest.mark.parametrize("key", ["acceleration", "target_acceleration"])
def test_an_acceleration_without_max_jerk_is_refused(key):
    # Catches a second-order call that drops a start or target acceleration it cannot honour:
    # a ValueError (PlanError) naming the argument (`.setting`) and the first joint with a
    # non-zero entry; from the function and from Planner.plan. Zeros (and None) are what second
    # order assumes and give the plan the call without them gives.
    args = [BASE[k] for k in ("position", "velocity", "target_position", "target_velocity", "max_velocity", "max_acceleration")]
    for call in (armctl.plan, armctl.Planner().plan):
        with pytest.raises(armctl.PlanError) as ei:
            call(*args, **{key: [0.0, 0.0, 0.4]})
        e = ei.value
        assert isinstance(e, ValueError) and e.setting == key and e.joint == 2 and e.kind == "invalid_input"
        assert key in str(e) and "max_jerk" in str(e)
        with pytest.raises(armctl.PlanError) as ei:
            call(*args, **{key: [float("nan"), 0.0, 0.0]})
        assert ei.value.joint == 0 and ei.value.setting == key
        with pytest.raises(armctl.PlanError):
            call(*args, **{key: [0.0, 0.0]})   # wrong length: refused, not ignored
        plain = call(*args)
        zeros = call(*args, **{key: [0.0, 0.0, 0.0]})
        none = call(*args, **{key: None})
        assert type(zeros) is type(none) is armctl.Trajectory
        assert zeros.duration == none.duration == plain.duration


def test_nan_time_and_missing_joint_are_refused():
    # Catches a NaN time that samples garbage, and `segments` of a joint past dof that panics
    # (or returns another joint's table).
    tr = plan3(BASE)
    for call in (lambda: tr.at_time(float("nan")), lambda: tr.sample([0.0, float("nan")]), lambda: tr.segments(3)):
        with pytest.raises(armctl.PlanError) as ei:
            call()
        assert ei.value.kind == "invalid_input"


# ---------------------------------------------------------------------------------------------
# the object


def test_planner_and_function_give_the_same_plan_and_positions_limits_apply():
    # Catches Planner.plan passing its options (sync, reject_illogical) or the third-order
    # arguments differently from armctl.plan, and position limits that do not reach the
    # third-order core (a path beyond them must be refused naming the joint).
    rng = np.random.default_rng(11)
    pr = draw(rng, 3)
    args = [pr[k] for k in ("position", "velocity", "target_position", "target_velocity", "max_velocity", "max_acceleration")]
    kw = dict(acceleration=pr["acceleration"], target_acceleration=pr["target_acceleration"], max_jerk=pr["max_jerk"])
    for sync in ("exact", "paper"):
        a = armctl.Planner(sync=sync, reject_illogical=False).plan(*args, **kw)
        b = armctl.plan(*args, sync=sync, reject_illogical=False, **kw)
        assert a.duration == b.duration and a.sync == b.sync == sync
        for i in range(3):
            np.testing.assert_array_equal(a.segments(i), b.segments(i))
    tr = armctl.plan(*args, reject_illogical=False, **kw)
    ext = tr.position_extrema
    lim = [[lo - 1.0, hi + 1.0] for lo, hi in ext]
    assert armctl.plan(*args, reject_illogical=False, position_limits=lim, **kw).duration == tr.duration
    lim[2][1] = ext[2][1] - 1e-3 if ext[2][1] - 1e-3 >= pr["target_position"][2] else lim[2][1]
    lim[2][0] = ext[2][0] + 1e-3 if ext[2][0] + 1e-3 <= pr["target_position"][2] else lim[2][0]
    if lim[2] != [ext[2][0] - 1.0, ext[2][1] + 1.0]:
        with pytest.raises(armctl.PlanError) as ei:
            armctl.plan(*args, reject_illogical=False, position_limits=lim, **kw)
        assert ei.value.joint == 2 and ei.value.kind == "out_of_reach"


def test_types_and_repr():
    # Catches properties of the wrong type or shape, and a repr that shows stale or constant
    # values (compared with the properties, as Python writes them).
    tr = plan3(dict(BASE, acceleration=[0.5, 0.0, 0.0]), sync="exact")
    assert tr.dof == 3 and isinstance(tr.duration, float)
    for name, dtype, shape in [("min_durations", np.float64, (3,)), ("final_position", np.float64, (3,)),
                               ("final_velocity", np.float64, (3,)), ("final_acceleration", np.float64, (3,)),
                               ("relaxed", np.bool_, (3,)), ("position_extrema", np.float64, (3, 2))]:
        v = getattr(tr, name)
        assert isinstance(v, np.ndarray) and v.dtype == dtype and v.shape == shape, name
    assert tr.blocked_intervals == [[], [], []]
    out = tr.at_time(0.1)
    assert len(out) == 4 and all(x.shape == (3,) for x in out)
    assert repr(tr) == f"JerkTrajectory(dof=3, duration={tr.duration!r}, sync='exact', extended=False, relaxed=[False, False, False])"
    with pytest.raises(TypeError):
        armctl.JerkTrajectory()


# ---------------------------------------------------------------------------------------------
# phase synchronisation


def test_phase_synchronisation_follows_the_line_and_matches_ruckigs():
    # Catches `phase=True` not reaching the core (time synchronisation: the joints leave the
    # line), the flag misreported, a line slower than Ruckig's `Phase` synchronisation where
    # Ruckig finds the line, and phase accepted in second order.
    ruckig = pytest.importorskip("ruckig")
    rng = np.random.default_rng(15)
    compared = 0
    for _ in range(60):
        n = 3
        p0, pf = rng.normal(0.0, 2.0, n), rng.normal(0.0, 2.0, n)
        vmax, amax, jmax = rng.uniform(0.5, 5.0, n), rng.uniform(0.5, 10.0, n), rng.uniform(1.0, 50.0, n)
        zero = [0.0] * n
        tr = armctl.plan(list(p0), zero, list(pf), zero, list(vmax), list(amax), sync="exact", max_jerk=list(jmax), phase=True)
        assert tr.phase_synchronized
        d = pf - p0
        r = int(np.argmax(np.abs(d)))
        for t in np.linspace(0.0, tr.duration, 17):
            p, _, _, _ = tr.at_time(t)
            s = (p[r] - p0[r]) / d[r]
            assert np.abs(p - (p0 + s * d)).max() < 1e-9, (t, p)
        # the same without phase: time synchronisation, off the line somewhere
        plain = armctl.plan(list(p0), zero, list(pf), zero, list(vmax), list(amax), sync="exact", max_jerk=list(jmax))
        assert not plain.phase_synchronized
        otg, inp, out = ruckig.Ruckig(n), ruckig.InputParameter(n), ruckig.Trajectory(n)
        inp.current_position, inp.target_position = list(p0), list(pf)
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(vmax), list(amax), list(jmax)
        inp.synchronization = ruckig.Synchronization.Phase
        assert otg.calculate(inp, out) in (ruckig.Result.Working, ruckig.Result.Finished)
        q = np.array([out.at_time(t)[0] for t in np.linspace(0.0, out.duration, 9)[1:-1]])
        s = (q[:, r] - p0[r]) / d[r]
        if np.abs(q - (p0 + np.outer(s, d))).max() < 1e-7:
            compared += 1
            assert abs(tr.duration - out.duration) <= 1e-9 * max(1.0, out.duration), (tr.duration, out.duration)
        else:
            # Ruckig fell back to time synchronisation: the line takes longer
            assert tr.duration >= out.duration * (1 - 1e-12)
    assert compared >= 10, compared
    with pytest.raises(armctl.PlanError) as ei:
        armctl.plan([0.0], [0.0], [1.0], [0.0], [1.0], [1.0], phase=True)
    assert ei.value.setting == "phase"
