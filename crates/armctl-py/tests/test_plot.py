"""armctl.plot: the run's figures for notebooks (matplotlib, Agg)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import armctl


def paper_log():
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=11)
    q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
    plant.reset(q0, [0.0] * 6)
    plant.set_payload(2.0, [0.0, 0.0, 0.0], [8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0])
    ctl = armctl.Controller(arm, replan_latency=0.02)
    target = list(q0)
    for j in range(3):
        target[j] += np.radians(10.0)
    return armctl.simulate(plant, ctl, [{"position": target}])


def test_overview_tells_the_run():
    # catches panels without titles or units, a time axis padded past the data, alarms or
    # hovers left unmarked, or the wrong joints drawn
    log = paper_log()
    fig = armctl.plot(log)
    axes = fig.axes
    assert len(axes) == 4
    alarms = [e for e in log.events if e.kind == "alarm"]
    hovers = [e for e in log.events if e.kind == "hover"]
    assert alarms and hovers
    for ax in axes:
        assert ax.get_title()
        assert "(s)" in ax.get_xlabel()
        assert "(" in ax.get_ylabel()
        assert ax.get_xlim()[1] == pytest.approx(log.time[-1])
        assert ax.get_legend() is not None
        vertical = [ln for ln in ax.get_lines() if len(set(ln.get_xdata())) == 1 and ln.get_color() == "k"]
        assert len(vertical) == len(alarms)
        assert len(ax.patches) == len(hovers)
    # the joints that move: 0, 1 and 2, each a solid and a dashed curve in the position panel
    assert len([ln for ln in axes[0].get_lines() if ln.get_linestyle() == "--"]) == 3
    # the alarm limit on the error panel, in mrad
    assert any(np.allclose(ln.get_ydata(), 1e3 * alarms[0].limit) for ln in axes[2].get_lines())


def test_per_joint_kinds_and_bad_calls():
    log = paper_log()
    fig = armctl.plot(log, joints=[0, 1], kind="velocity")
    assert len(fig.axes) == 2
    assert [ax.get_title() for ax in fig.axes] == ["velocity of joint 0", "velocity of joint 1"]
    fig = armctl.plot(log, joints=[1], kind="error")
    assert len(fig.axes) == 1
    with pytest.raises(ValueError, match="kind"):
        armctl.plot(log, kind="pie")
    with pytest.raises(ValueError, match="joint 7"):
        armctl.plot(log, joints=[7])
