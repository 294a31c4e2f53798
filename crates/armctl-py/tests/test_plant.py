"""The simulated plant from Python: construction options, stepping, sensors, errors."""

import math

import numpy as np
import pytest

import armctl


def quiet_plant(**kw):
    opts = dict(velocity_noise=0.0, noise_floor=0.0, encoder_counts=None, sensor_side="link")
    opts.update(kw)
    return armctl.Plant(armctl.Arm.puma560(), **opts)


def test_step_measure_and_state():
    p = armctl.Plant(armctl.Arm.puma560(), seed=3, q0=[0.0, 0.4, -0.3, 0.0, 0.5, 0.0])
    assert p.dof == 6
    q, qd = p.measure()
    assert q.shape == (6,) and qd.shape == (6,)
    for _ in range(50):
        p.step(np.array([0.0, 40.0, 5.0, 0.0, 0.0, 0.0]))
    s = p.state
    assert s.t == pytest.approx(0.05)
    assert set(s.to_dict()) >= {"q", "qd", "motor_q", "motor_qd", "t", "brake_engaged", "stuck"}
    assert not s.brake_engaged[1], "a command above the threshold releases the brake"
    assert s.brake_engaged[0], "joint 1 was not commanded: its brake holds"


def test_brakes_hold_and_release_lets_the_arm_fall():
    q0 = [0.0, 0.4, -0.3, 0.0, 0.5, 0.0]
    p = quiet_plant(q0=q0, brake_release_threshold=None, stiction=False, friction=False)
    for _ in range(100):
        p.step([0.0] * 6)
    assert np.array_equal(p.state.position, q0)
    p.release_brakes()
    for _ in range(100):
        p.step([0.0] * 6)
    assert abs(p.state.position[1] - q0[1]) > 1e-3


def test_same_seed_same_readings():
    def run(seed):
        p = armctl.Plant(armctl.Arm.puma560(), seed=seed, backlash=0.002)
        out = []
        for k in range(300):
            p.step([20 * math.sin(k * 1e-3), 50.0, 0.0, 1.0, 0.0, 0.0])
            out.append(np.concatenate(p.measure()))
        return np.array(out)

    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_payload_and_tank_options():
    q0 = [0.0, 0.4, -0.3, 0.0, 0.5, 0.0]
    light = quiet_plant(q0=q0, brakes=False)
    heavy = quiet_plant(q0=q0, brakes=False, payload=(10.0, (0.0, 0.0, 0.1), (0.02, 0.02, 0.02, 0, 0, 0)))
    wet = quiet_plant(q0=q0, brakes=False, tank=((-2, -2, 0), (2, 2, 2), 50.0))
    for p in (light, heavy, wet):
        for _ in range(200):
            p.step([0.0] * 6)
    fall = lambda p: abs(p.state.position[1] - q0[1])
    assert fall(heavy) != fall(light)
    assert fall(wet) < fall(light)
    heavy.drop_payload()
    heavy.set_payload(1.0)
    heavy.set_payload(2.0, (0, 0, 0.1), np.diag([0.01, 0.01, 0.02]))
    with pytest.raises(ValueError, match="symmetric"):
        heavy.set_payload(2.0, (0, 0, 0.1), [[0.01, 0.001, 0], [0, 0.01, 0], [0, 0, 0.01]])
    wet.set_tank(None)


def test_noise_grows_with_speed():
    p = armctl.Plant(armctl.Arm.puma560(), seed=5, sensor_side="link", encoder_counts=None, brakes=False,
                     friction=False, stiction=False, drives=False, velocity_noise=0.2, noise_floor=1e-4)
    p.reset([0.0] * 6, [1.0, 0, 0, 0, 0, 0])
    errs = []
    for _ in range(3000):
        p.step([0.0] * 6)
        _, qd = p.measure()
        errs.append((qd[0] - p.state.velocity[0]) / p.state.velocity[0])
    assert np.std(errs) == pytest.approx(0.2, rel=0.08)


def test_bad_input_raises():
    p = armctl.Plant(armctl.Arm.puma560())
    with pytest.raises(ValueError, match="6 joints"):
        p.step([0.0] * 5)
    with pytest.raises(ValueError, match="joint 2"):
        p.step([0.0, 0.0, float("nan"), 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="dt"):
        armctl.Plant(armctl.Arm.puma560(), dt=float("nan"))
    with pytest.raises(ValueError):
        armctl.Plant(armctl.Arm.puma560(), sensor_side="elbow")
    with pytest.raises(ValueError):
        p.set_payload(float("inf"))


def test_snapshot_and_restore_replay_a_run_bit_for_bit():
    p = armctl.Plant(armctl.Arm.vicarm(), seed=4, delay_ticks=2, tank=((-2, -2, 0), (2, 2, 0.9), 5.0))

    def run(gain):
        out = []
        for k in range(300):
            p.step([gain * 5 * math.sin(k * 5e-3), 6.0, 2.0, 0.5, -0.5, 0.2])
            if k == 100:
                p.set_payload(0.5, (0, 0, 0.03), (1e-4, 1e-4, 1e-4, 0, 0, 0))
            if k == 200:
                p.set_tank(None)
            out.append(np.concatenate(p.measure() + (p.state.position, p.state.motor_position)))
        return np.array(out)

    for _ in range(100):
        p.step([1.0, 6.0, 2.0, 0.0, 0.0, 0.0])
    snap = p.snapshot()
    assert snap.t == pytest.approx(0.1)
    first = run(1.0)
    p.restore(snap)
    other = run(2.0)
    p.restore(snap)
    again = run(1.0)
    assert np.array_equal(first.view(np.uint64), again.view(np.uint64))
    assert not np.array_equal(first, other)
    with pytest.raises(ValueError, match="another plant"):
        p.restore(armctl.Plant(armctl.Arm.puma560()).snapshot())


def test_end_stops_hold_a_joint_at_its_range_and_can_be_turned_off():
    # Catches keyword arguments not passed on to the core (the stop would not be there, or not
    # turn off, or keep its default frequency), a state without `stop_torque`, and a refusal
    # that does not name its setting. The PUMA's base joint driven at 50 N·m from 0.05 rad
    # inside its upper end (no friction, no brakes): held a fraction of a milliradian past it,
    # or run on by radians without the stops.
    arm = armctl.Arm.puma560()
    end = arm.joint_limits[0, 1]
    q0 = [end - 0.05, 0.3, -0.4, 0.0, 0.0, 0.0]

    def pushed(**kw):
        p = quiet_plant(q0=q0, friction=False, brakes=False, **kw)
        for _ in range(2000):
            # the other joints held against gravity by a stiff servo on the true state
            s = p.state
            g = arm.gravity(s.position)
            cmd = g + 2000.0 * (np.array(q0) - s.position) - 100.0 * s.velocity
            cmd[0] = 50.0
            p.step(cmd)
        return p.state

    s = pushed()
    assert 0.0 < s.position[0] - end < 1e-3 and s.stop_torque[0] < 0.0
    assert s.stop_torque[0] == pytest.approx(-50.0, rel=1e-3)
    soft = pushed(end_stop_frequency=25.0)  # a quarter of the stiffness: four times as deep
    assert soft.position[0] - end == pytest.approx(4.0 * (s.position[0] - end), rel=0.02)
    off = pushed(end_stops=False)
    assert off.position[0] - end > 1.0 and not off.stop_torque.any()
    for kw in (dict(end_stop_frequency=float("nan")), dict(end_stop_frequency=100.0), dict(end_stop_damping_ratio=-1.0)):
        with pytest.raises(armctl.SimError) as e:
            armctl.Plant(arm, **kw)
        assert e.value.setting == next(iter(kw))
    armctl.Plant(arm, end_stop_frequency=100.0, substeps=2)


def test_a_start_outside_a_joints_range_is_refused_naming_it():
    # Catches q0 outside the range accepted silently (the end stop then throws the joint back
    # at the first step), the wrong joint named, or a start on the range's edge refused.
    arm = armctl.Arm.puma560()
    lim = arm.joint_limits
    q0 = [0.0, 0.4, -0.3, 0.0, 0.5, 0.0]
    q0[2] = lim[2, 1] + 0.5
    with pytest.raises(armctl.SimError) as ei:
        armctl.Plant(arm, q0=q0)
    assert ei.value.joint == 2 and ei.value.setting == "q0" and "outside the joint's range" in str(ei.value)
    q0[2] = lim[2, 1]
    p = armctl.Plant(arm, q0=q0)
    assert p.state.position[2] == lim[2, 1]


def test_the_state_says_position_and_velocity():
    # as the controller and JointState do; the earlier names q, qd, motor_q, motor_qd still read
    # the same arrays with a DeprecationWarning, and to_dict() keeps the earlier keys. Catches an
    # attribute reading another key, an old name dropped or silent.
    arm = armctl.Arm.vicarm()
    p = armctl.Plant(arm, seed=1, q0=[0.1, 0.2, -0.3, 0.0, 0.1, 0.0])
    p.step(np.zeros(6))
    s = p.state
    d = s.to_dict()
    for new, old in [("position", "q"), ("velocity", "qd"), ("motor_position", "motor_q"), ("motor_velocity", "motor_qd")]:
        assert np.array_equal(getattr(s, new), d[old]), new
        with pytest.warns(DeprecationWarning, match=new):
            assert np.array_equal(getattr(s, old), d[old])
    assert not np.array_equal(s.position, s.velocity)


def test_measure_keeps_its_shape_and_the_time_has_its_own_call():
    # measure() is (position, velocity) always; measure_with_time() adds the reading's time,
    # `delay_ticks` periods before the plant's. Catches the time taken from the plant's clock,
    # the arrays of another reading, and the deprecated flag silent or gone.
    arm = armctl.Arm.vicarm()
    p = armctl.Plant(arm, seed=2, delay_ticks=2, q0=[0.1, 0.2, -0.3, 0.0, 0.1, 0.0])
    for _ in range(5):
        p.step(np.full(6, 3.0))
    q, qd = p.measure()
    t, q2, qd2 = p.measure_with_time()
    assert t == pytest.approx(p.t - 2 * 1e-3, abs=1e-12) and t < p.t
    assert np.array_equal(q, q2) and np.array_equal(qd, qd2)
    with pytest.warns(DeprecationWarning, match="measure_with_time"):
        t3, q3, _ = p.measure(with_time=True)
    assert t3 == t and np.array_equal(q3, q)
