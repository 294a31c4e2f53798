"""Per-direction limits (`min_velocity`, `min_acceleration`) from Python, with Ruckig (second
order, its own `min_velocity`/`min_acceleration`) as the oracle for the Exact durations."""

import math

import numpy as np
import pytest

import armctl


def integrate(tr, joint, p0, v0, t):
    """Where a joint's segments, integrated from (p0, v0) with only their accelerations and start
    times, put it at t (s), and the extreme velocities and accelerations on the way."""
    segs = tr.segments(joint)
    p, v = p0, v0
    vlo = vhi = v0
    alo = ahi = 0.0
    for k, (start, _, _, acc) in enumerate(segs):
        end = min(segs[k + 1][0] if k + 1 < len(segs) else t, t)
        dt = max(end - start, 0.0)
        p += dt * (v + 0.5 * acc * dt)
        v += acc * dt
        vlo, vhi = min(vlo, v), max(vhi, v)
        alo, ahi = min(alo, acc), max(ahi, acc)
    return p, v, (vlo, vhi), (alo, ahi)


def per_direction_problem(rng, n):
    """Ruckig's benchmark distribution, with lower limits −(U(0.1, 12) + |vf|) and −U(0.1, 12)
    drawn independently of the upper ones."""
    p = rng.normal(0.0, 4.0, n)
    pt = rng.normal(0.0, 4.0, n)
    v = np.where(rng.random(n) < 0.9, rng.normal(0.0, 0.8, n), 0.0)
    vt = np.where(rng.random(n) < 0.7, rng.normal(0.0, 0.8, n), 0.0)
    vm = rng.uniform(0.1, 12.0, n) + np.abs(vt)
    am = rng.uniform(0.1, 12.0, n)
    vmin = -(rng.uniform(0.1, 12.0, n) + np.abs(vt))
    amin = -rng.uniform(0.1, 12.0, n)
    return [list(map(float, x)) for x in (p, v, pt, vt, vm, am, vmin, amin)]


def test_closed_form_rest_to_rest():
    # forward: a+ = 1, a− = −4 (triangle peak √(2d/(1/1 + 1/4))); backward the same distance
    # starts at a− and stops at a+, coasting at vmin = −0.3. Catches keywords accepted but not
    # passed on (the symmetric time is another number).
    d = 0.5
    k = 1.0 / 1.0 + 1.0 / 4.0
    vp = math.sqrt(2 * d / k)
    want_fwd = vp * k
    want_back = 0.3 * k + (d - 0.5 * 0.3 * 0.3 * k) / 0.3
    for sync in ("paper", "exact"):
        for shape in ("spread", "trapezoid"):
            kw = dict(sync=sync, shape=shape, min_velocity=[-0.3], min_acceleration=[-4.0])
            fwd = armctl.plan([0.0], [0.0], [d], [0.0], [2.0], [1.0], **kw)
            back = armctl.plan([0.0], [0.0], [-d], [0.0], [2.0], [1.0], **kw)
            assert fwd.duration == pytest.approx(want_fwd, rel=1e-12)
            assert back.duration == pytest.approx(want_back, rel=1e-12)
            p, v, (vlo, vhi), (alo, ahi) = integrate(back, 0, 0.0, 0.0, back.duration)
            assert p == pytest.approx(-d, abs=1e-12) and v == pytest.approx(0.0, abs=1e-12)
            assert vlo >= -0.3 * (1 + 1e-12) and alo >= -4.0 * (1 + 1e-12) and ahi <= 1.0 * (1 + 1e-12)
    pl = armctl.Planner(sync="exact")
    assert pl.plan([0.0], [0.0], [-d], [0.0], [2.0], [1.0], min_velocity=[-0.3], min_acceleration=[-4.0]).duration == pytest.approx(want_back, rel=1e-12)


def test_none_is_symmetric():
    # Catches None read as zero limits, or explicit symmetric limits taking another path.
    args = ([0.0, 1.0], [0.3, -0.2], [1.0, -1.0], [0.5, 0.0], [1.0, 2.0], [1.0, 0.5])
    a = armctl.plan(*args, sync="exact")
    b = armctl.plan(*args, sync="exact", min_velocity=None, min_acceleration=None)
    c = armctl.plan(*args, sync="exact", min_velocity=[-1.0, -2.0], min_acceleration=[-1.0, -0.5])
    assert a.duration == b.duration == c.duration
    for j in range(2):
        assert (a.segments(j) == c.segments(j)).all()


def test_bad_lower_limits_raise():
    # Catches a lower limit that is not negative planned with (NaN or a division by zero).
    args = ([0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan(*args, min_velocity=[-1.0, 0.0])
    assert e.value.joint == 1 and e.value.kind == "invalid_input" and "min_velocity" in str(e.value)
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan(*args, min_acceleration=[float("nan"), -1.0])
    assert e.value.joint == 0 and "min_acceleration" in str(e.value)
    with pytest.raises(armctl.PlanError) as e:
        armctl.plan(*args[:3], [0.0, -0.5], *args[4:], min_velocity=[-1.0, -0.2], reject_illogical=False)
    assert e.value.joint == 1 and e.value.kind == "out_of_reach" and "-0.2" in str(e.value)
    with pytest.raises(armctl.PlanError):
        armctl.plan(*args, min_velocity=[-1.0])  # one entry for two joints


@pytest.mark.parametrize("n", [1, 3, 6])
def test_exact_durations_equal_ruckigs_per_direction(n):
    # Catches a wrong minimum time or blocked interval with a+ ≠ a− or vmin ≠ −vmax (the
    # synchronised duration is the smallest outside every joint's blocked interval).
    ruckig = pytest.importorskip("ruckig")
    rng = np.random.default_rng(40 + n)
    otg = ruckig.Ruckig(n)
    inp = ruckig.InputParameter(n)
    out = ruckig.Trajectory(n)
    planner = armctl.Planner(sync="exact", reject_illogical=False)
    compared = theirs_failed = 0
    for _ in range(3000):
        p, v, pt, vt, vm, am, vmin, amin = per_direction_problem(rng, n)
        inp.current_position, inp.current_velocity = p, v
        inp.target_position, inp.target_velocity = pt, vt
        inp.max_velocity, inp.max_acceleration = vm, am
        inp.min_velocity, inp.min_acceleration = vmin, amin
        try:
            ok = otg.calculate(inp, out) == ruckig.Result.Working
        except Exception:  # RuckigError
            ok = False
        tr = planner.plan(p, v, pt, vt, vm, am, min_velocity=vmin, min_acceleration=amin)
        for j in range(n):
            pe, ve, (vlo, vhi), (alo, ahi) = integrate(tr, j, p[j], v[j], tr.duration)
            scale = 1e-9 * (1 + abs(p[j]) + abs(pt[j]) + max(vm[j], -vmin[j]) * tr.duration)
            assert abs(pe - pt[j]) <= scale and abs(ve - vt[j]) <= 1e-9 * (1 + vm[j] - vmin[j])
            assert alo >= amin[j] * (1 + 1e-12) and ahi <= am[j] * (1 + 1e-12)
            assert vlo >= min(v[j], vmin[j]) - 1e-9 and vhi <= max(v[j], vm[j]) + 1e-9
        if not ok:
            theirs_failed += 1
            continue
        compared += 1
        rel = abs(tr.duration - out.duration) / max(out.duration, 1e-300)
        assert rel <= 1e-9, (p, v, pt, vt, vm, am, vmin, amin, tr.duration, out.duration)
        assert tr.min_durations == pytest.approx(list(out.independent_min_durations), rel=1e-9)
    # Ruckig finds a plan for every one of these problems
    assert theirs_failed == 0 and compared == 3000
