"""The controller from Python (issue 7, item 17): `Controller`, `simulate`, the `Log`, the events,
the errors, and the oracle. Each test names the wrong code it would catch."""

import math
import re

import numpy as np
import pytest

import armctl

Q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
TEN = math.radians(10.0)
TARGET = [Q0[0] + TEN, Q0[1] + TEN, Q0[2] + TEN, 0.0, 0.0, 0.0]
# 2 kg at the flange: over four times the VIC-ARM's rated pound
PAYLOAD = (2.0, (0.0, 0.0, 0.0), (8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0))


def paper_plant(seed=11, payload=PAYLOAD):
    # the default plant: 20 % tachometer noise, stiction, backlash, sensors on the motor side
    return armctl.Plant(armctl.Arm.vicarm(), seed=seed, q0=Q0, payload=payload)


def kinds(events):
    out = {}
    for e in events:
        out[e.kind] = out.get(e.kind, 0) + 1
    return out


@pytest.mark.parametrize("seed", [11, 13])
def test_the_paper_experiment_from_python(seed):
    # Catches a binding that drops the supervisor's settings (no alarm), loses the events of
    # simulate, gives the moves wrongly (no arrival at the target), or logs the wrong side or
    # the controller's own reference where the true motor positions belong.
    arm = armctl.Arm.vicarm()
    plant = paper_plant(seed)
    ctl = armctl.Controller(arm, scheme="paper", replan_latency=0.02)
    log = armctl.simulate(plant, ctl, [{"position": TARGET}])
    k = kinds(log.events)
    assert k.get("alarm", 0) >= 1 and k.get("replan", 0) >= 1, k
    assert k.get("hover", 0) == k["replan"], k
    assert k["arrival"] == 6 and k["accepted"] == 1
    alarm = next(e for e in log.events if e.kind == "alarm")
    assert alarm.joint in (0, 1, 2) and alarm.estimate_kind in ("slope", "speed") and alarm.eased > 0
    replan = next(e for e in log.events if e.kind == "replan")
    assert replan.max_acceleration.shape == (6,) and replan.new_time_to_go > 0
    # the truth, on the side the sensors see: every joint within 1 mrad, at rest
    assert np.all(np.abs(log.motor_position[-1] - TARGET) < 1e-3), log.motor_position[-1] - TARGET
    assert np.all(np.abs(log.motor_velocity[-1]) < 0.01)
    # the link positions are different numbers (behind the backlash), so the check above is of
    # the motor side and not of a copy of something else
    assert not np.array_equal(log.link_position, log.motor_position)
    assert not np.array_equal(log.motor_position, log.planned_position)
    assert ctl.state == "holding" and log.states()[-1] == "holding"
    # duration=None stops 0.3 s after the move is held: at least 300 holding ticks at the end
    held = np.flatnonzero(log.state != armctl.CONTROL_STATES.index("holding"))[-1]
    assert 300 <= len(log) - held - 1 <= 302
    # the controller's own list holds the same events
    assert [e.kind for e in ctl.events] == [e.kind for e in log.events]
    o = armctl.evaluate(log, TARGET, start=Q0)
    assert o.completed and o.final_error < 1e-3 and o.alarms == k["alarm"] and o.replans == k["replan"]


def test_the_torque_rate_limit_holds_every_step_from_python():
    # Catches `max_torque_rate` not reaching the core (the paper's run steps its commands by tens
    # of N·m a tick without it) or applied to some ticks only (switches, the hover, the start).
    arm = armctl.Arm.vicarm()
    free = armctl.simulate(paper_plant(), armctl.Controller(arm, scheme="paper", replan_latency=0.02), [{"position": TARGET}])
    assert np.abs(np.diff(free.command, axis=0)).max() > 5.0
    limited = armctl.simulate(paper_plant(), armctl.Controller(arm, scheme="paper", replan_latency=0.02, max_torque_rate=[2000.0] * 6), [{"position": TARGET}])
    steps = np.abs(np.diff(np.vstack([np.zeros(6), limited.command]), axis=0))
    assert steps.max() <= 2.0 * (1 + 1e-9), steps.max()
    assert armctl.evaluate(limited, TARGET, start=Q0).completed


def test_third_order_from_python():
    # Catches `max_jerk` not reaching the core (second-order plans: the reference's acceleration
    # steps), a move's plan handed back as a second-order Trajectory, the jerk limits misread,
    # and "second_order" not overriding the torque-rate limit's third order.
    arm = armctl.Arm.vicarm()
    jerk = [20.0, 20.0, 20.0, 200.0, 200.0, 200.0]
    ctl = armctl.Controller(arm, scheme="paper", replan_latency=0.02, max_jerk=jerk)
    assert ctl.third_order and list(ctl.max_jerk) == jerk
    log = armctl.simulate(paper_plant(), ctl, [{"position": TARGET}])
    assert isinstance(ctl.trajectory, armctl.Trajectory)  # holding: a stationary plan
    assert armctl.evaluate(log, TARGET, start=Q0).completed
    moving = log.state == armctl.CONTROL_STATES.index("moving")
    steps = np.abs(np.diff(log.planned_acceleration, axis=0))[moving[1:] & moving[:-1]]
    assert (steps <= np.array(jerk) * ctl.dt * (1 + 1e-6)).all(), steps.max(axis=0)
    probe = armctl.Controller(arm, max_jerk=jerk)
    probe.update(0.0, Q0, [0.0] * 6)
    plan = probe.move_to(TARGET).trajectory
    assert isinstance(plan, armctl.JerkTrajectory)
    # its jerk where it accelerates hardest is the limit (joint 0's, whose 10 degrees are slowest)
    _, _, _, j = plan.at_time(1e-3)
    assert abs(j[0]) <= jerk[0] * (1 + 1e-9)
    second = armctl.Controller(arm, scheme="paper", replan_latency=0.02, max_torque_rate=[2000.0] * 6, max_jerk="second_order")
    assert not second.third_order
    log2 = armctl.simulate(paper_plant(), second, [{"position": TARGET}])
    moving2 = log2.state == armctl.CONTROL_STATES.index("moving")
    steps2 = np.abs(np.diff(log2.planned_acceleration, axis=0))[moving2[1:] & moving2[:-1]]
    assert steps2.max() > 10 * max(jerk) * ctl.dt
    assert armctl.Controller(arm, max_torque_rate=[2000.0] * 6).third_order


def test_config_keywords_reach_the_core():
    # Catches a keyword that is parsed but not put into the core's ControllerConfig (each one
    # below changes what the paper experiment does in a way the events show).
    arm = armctl.Arm.vicarm()

    def run(**kw):
        return kinds(armctl.simulate(paper_plant(), armctl.Controller(arm, **kw), [{"position": TARGET}]).events)

    assert "alarm" not in run(supervisor=False)
    aborted = run(alarm_action="abort")
    assert aborted.get("aborted") == 1 and "replan" not in aborted
    assert "hover" not in run() and run(replan_latency=0.01).get("hover", 0) >= 1
    # a limit so high that nothing alarms
    assert "alarm" not in run(alarm_error=[1.0] * 6, saturation_ticks=0)


def test_gains_limits_and_period_are_the_ones_given():
    # Catches gains given in the wrong order ((kd, ki, kp)), limits not passed, dt ignored.
    arm = armctl.Arm.vicarm()
    taus = []
    for kp in (100.0, 200.0):
        c = armctl.Controller(arm, scheme="paper", gains=[(kp, 0.0, 0.0)] * 6)
        c.update(0.0, Q0, np.zeros(6))
        q = np.array(Q0)
        q[0] -= 1e-3
        taus.append(c.update(0.001, q, np.zeros(6)))
    assert taus[0][0] == pytest.approx(0.1, rel=1e-12) and taus[1][0] == pytest.approx(0.2, rel=1e-12)
    assert np.all(taus[0][1:] == 0.0)
    c = armctl.Controller(arm, dt=0.002, max_velocity=[0.5] * 6, max_acceleration=[2.0] * 6, max_torque=[5.0] * 6,
                          alarm_error=np.full(6, 0.02))
    assert c.dt == 0.002
    assert c.max_velocity.tolist() == [0.5] * 6 and c.max_acceleration.tolist() == [2.0] * 6
    assert c.max_torque.tolist() == [5.0] * 6 and c.alarm_error.tolist() == [0.02] * 6
    # the torque limit clamps the command (a reading the tachometer explains: a 0.5 rad jump
    # between two readings is an encoder glitch, which faults)
    c.update(0.0, Q0, np.zeros(6))
    tau = c.update(0.002, np.array(Q0) - 0.004, np.full(6, -2.0))
    assert np.max(np.abs(tau)) <= 5.0 and np.any(np.abs(tau) == 5.0)
    # None: from the arm (half the no-load speed; the stall torque)
    d = armctl.Controller(arm)
    assert np.all(d.max_velocity > 0) and np.all(d.max_torque > 0)
    assert np.all(d.max_acceleration == 0)  # until the first measurement
    d.update(0.0, Q0, np.zeros(6))
    assert np.all(d.max_acceleration > 0)


def test_per_move_acceleration_limits_differ_by_direction():
    # Catches acceleration_defaults parsed but not put into the core (the limits would be the
    # start pose's, the same both ways), and the two-way limits not exposed.
    arm = armctl.Arm.puma560()
    q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
    target = [0.0, 0.7, -0.6, 0.0, 0.0, 0.0]
    limits = {}
    for mode in ("start_pose", "per_move"):
        c = armctl.Controller(arm, acceleration_defaults=mode)
        c.update(0.0, q0, np.zeros(6))
        c.move_to(target)
        c.update(0.001, q0, np.zeros(6))
        limits[mode] = c.acceleration_limits_in_force
    up, down = limits["start_pose"]
    assert np.array_equal(up, down)
    up, down = limits["per_move"]
    assert abs(up[1] - down[1]) > 0.1 * max(up[1], down[1])


def test_coupled_feedback_reaches_the_core():
    # Catches coupled_feedback parsed but not put into the core: with joint 1 held back from
    # its plan, its correction reaches joint 2's command through the mass matrix only where the
    # option is on; joint 1's own command stays its own term (the matrix's diagonal is 1).
    arm = armctl.Arm.puma560()
    q0 = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
    target = [0.0, 0.7, -0.4, 0.0, 0.0, 0.0]
    commands = {}
    for coupled in (False, True):
        c = armctl.Controller(arm, coupled_feedback=coupled, supervisor=False)
        c.update(0.0, q0, np.zeros(6))
        c.move_to(target)
        for k in range(1, 101):
            u = c.update(0.001 * k, q0, np.zeros(6))
        commands[coupled] = np.asarray(u)
    d = commands[True] - commands[False]
    assert abs(d[2]) > 0.05 * abs(commands[False][1] - commands[False][2]) + 1e-3, d
    assert abs(d[1]) < 1e-9 * max(1.0, abs(commands[False][1])), d


def test_unknown_keyword_is_a_type_error_naming_it():
    # Catches **config swallowed silently (a typo would then change nothing, unnoticed).
    with pytest.raises(TypeError, match="'replan_latancy'"):
        armctl.Controller(armctl.Arm.vicarm(), replan_latancy=0.02)


BAD_SETTINGS = [
    (dict(ease=1.5), "ease", None),
    (dict(ease="a lot"), "ease", None),
    (dict(replan_latency=-0.1), "replan_latency", None),
    (dict(gains="best"), "gains", None),
    (dict(gains=[(1.0, 2.0, 3.0)] * 5), "gains", 5),
    (dict(gains=[(1.0, 0.0, 0.0)] * 3 + [(1.0, 0.0, float("nan"))] * 3), "gains", 3),
    (dict(integral=("averaged", 10.0)), "integral", None),
    (dict(integral="averaged"), "integral", None),
    (dict(smoothing=("velocity", 40)), "smoothing", None),
    (dict(smoothing=("sideways", 2)), "smoothing", None),
    (dict(velocity_source="sonar"), "velocity_source", None),
    (dict(alarm_action="panic"), "alarm_action", None),
    (dict(sync="fast"), "sync", None),
    (dict(shape="round"), "shape", None),
    (dict(alarm_error=[0.01] * 5), "alarm_error", 5),
    (dict(alarm_error=[0.01, 0.01, -1.0, 0.01, 0.01, 0.01]), "alarm_error", 2),
    (dict(max_velocity=[1.0, 1.0, 1.0, 0.0, 1.0, 1.0]), "max_velocity", 3),
    (dict(max_torque=[1.0] * 7), "max_torque", 6),
    (dict(max_replans=-1), "max_replans", None),
    (dict(integral_deadband=float("nan")), "integral_deadband", None),
    (dict(integral_closing_horizon=-0.1), "integral_closing_horizon", None),
    (dict(supervisor="yes"), "supervisor", None),
    (dict(dt=0.0), "dt", None),
    (dict(stale_after=float("inf")), "stale_after", None),
    (dict(min_samples=1), "min_samples", None),
    (dict(daring_fraction=-1.0), "daring_fraction", None),
    (dict(acceleration_margin=1.5), "acceleration_margin", None),
    (dict(max_torque_rate=[1000.0, 1000.0, 0.0, 1000.0, 1000.0, 1000.0]), "max_torque_rate", 2),
    (dict(max_torque_rate=[1000.0] * 5), "max_torque_rate", 5),
    (dict(stall_ticks=10**6), "stall_ticks", None),
    (dict(arrival_position=0.0), "arrival_position", None),
    (dict(arrival_velocity=float("nan")), "arrival_velocity", None),
    (dict(acceleration_defaults="sometimes"), "acceleration_defaults", None),
    (dict(coupled_feedback="yes"), "coupled_feedback", None),
    (dict(coupled_rate_limit=-1.0), "coupled_rate_limit", None),
    (dict(max_jerk=[100.0] * 5), "max_jerk", 5),
    (dict(max_jerk=[100.0, 100.0, 0.0, 100.0, 100.0, 100.0]), "max_jerk", 2),
    (dict(max_jerk="fast"), "max_jerk", None),
]


@pytest.mark.parametrize("kw,setting,joint", BAD_SETTINGS, ids=[next(iter(k)) + "=" + repr(next(iter(k.values())))[:20] for k, _, _ in BAD_SETTINGS])
def test_bad_setting_values_raise_control_error_naming_them(kw, setting, joint):
    # Catches a bad value accepted (NaN passed on), raised as a bare ValueError or TypeError,
    # or raised without naming the setting and joint.
    with pytest.raises(armctl.ControlError) as ei:
        armctl.Controller(armctl.Arm.vicarm(), **kw)
    assert ei.value.setting == setting and ei.value.joint == joint, ei.value
    assert setting in str(ei.value)


def test_move_to_before_the_first_update_is_refused():
    # Catches a controller that plans from a made-up start (the zero pose) before it has a
    # measurement, and a refusal that still records an event.
    ctl = armctl.Controller(armctl.Arm.vicarm())
    with pytest.raises(armctl.ControlError, match="no measurement yet"):
        ctl.move_to(TARGET)
    assert ctl.events == [] and ctl.state == "idle" and ctl.queued == 0


def test_update_before_any_move_holds_where_the_arm_is():
    # Catches a controller that, with no move, holds the zero pose (or lets the arm fall).
    arm = armctl.Arm.vicarm()
    plant = paper_plant(payload=None)
    ctl = armctl.Controller(arm)
    log = armctl.simulate(plant, ctl, [], duration=0.5)
    assert len(log) == 500 and set(log.states()) == {"idle"}
    assert np.allclose(log.planned_position[-1], log.measured_position[0], atol=1e-12)
    assert np.all(np.abs(log.motor_position[-1] - Q0) < 2e-3), log.motor_position[-1] - Q0


def started(arm):
    """A controller that has had two ticks and one queued move."""
    c = armctl.Controller(arm)
    c.update(0.0, Q0, np.zeros(6))
    c.update(0.001, Q0, np.zeros(6))
    c.move_to(TARGET)
    return c


def observable(c):
    return (c.state, [sorted(e.to_dict().items(), key=str) for e in c.events].__repr__(), c.queued,
            [r.tolist() for r in c.reference], c.integrated_error.tolist(), c.last_command.tolist())


def test_bad_input_raises_and_leaves_the_controller_as_it_was():
    # Catches a refused call that still queues a move, advances the clock, records an event or
    # moves the integrators: the controller fed the bad calls must then give, bit for bit, the
    # torques of one that never saw them.
    arm = armctl.Arm.vicarm()
    a, b = started(arm), started(arm)
    before = observable(a)
    nan = [0.0, float("nan"), 0.0, 0.0, 0.0, 0.0]
    out_of_range = list(TARGET)
    out_of_range[2] = 10.0
    bad = [
        (lambda: a.move_to(nan), armctl.ControlError, 1),
        (lambda: a.move_to(TARGET[:5]), armctl.ControlError, 5),
        (lambda: a.move_to(TARGET, velocity=[0.0] * 7), armctl.ControlError, 6),
        (lambda: a.move_to(out_of_range), armctl.PlanError, 2),
        (lambda: a.move_to(TARGET, velocity=[0.0, 0.0, 50.0, 0.0, 0.0, 0.0]), armctl.PlanError, 2),
        (lambda: a.update(0.002, Q0[:4], np.zeros(6)), armctl.ControlError, 4),
        (lambda: a.update(0.002, Q0, np.zeros(8)), armctl.ControlError, 6),
        (lambda: a.update(0.001, Q0, np.zeros(6)), armctl.ControlError, None),  # time does not advance
        (lambda: a.update(float("nan"), Q0, np.zeros(6)), armctl.ControlError, None),
        (lambda: a.move_to_pose(np.eye(3)), armctl.KinematicsError, None),
        (lambda: a.move_to_pose(np.diag([1.0, 1.0, -1.0, 1.0])), armctl.KinematicsError, None),
    ]
    for call, cls, joint in bad:
        with pytest.raises(cls) as ei:
            call()
        assert type(ei.value) is cls and ei.value.joint == joint, ei.value
        assert observable(a) == before, ei.value
    for k in range(2, 400):
        q = np.array(Q0) + (np.array(TARGET) - Q0) * min(1.0, k / 300)
        ta, tb = a.update(k * 1e-3, q, np.zeros(6)), b.update(k * 1e-3, q, np.zeros(6))
        assert np.array_equal(ta, tb), k
    assert observable(a) == observable(b)


def test_nan_measurement_faults_and_torques_stay_finite():
    # Catches a NaN reading raised as an error (the issue wants a fault), passed into the
    # servo (NaN torques), or a fault without its event.
    arm = armctl.Arm.vicarm()
    c = started(arm)
    c.update(0.002, Q0, np.zeros(6))
    tau = c.update(0.003, Q0, [0.0, 0.0, 0.0, float("nan"), 0.0, 0.0])
    assert c.state == "fault" and np.all(np.isfinite(tau))
    f = c.events[-1]
    assert f.kind == "fault" and f.joint == 3 and f.cause == "non_finite_measurement" and f.quantity == "velocity"
    assert f.cause in armctl.FAULT_CAUSES
    assert math.isnan(f.value)
    for k in range(4, 200):
        bad = [float("nan")] * 6 if k < 100 else Q0
        tau = c.update(k * 1e-3, bad, np.zeros(6))
        assert np.all(np.isfinite(tau)), k
    assert c.state == "fault" and sum(e.kind == "fault" for e in c.events) == 1
    with pytest.raises(armctl.ControlError, match="fault"):
        c.move_to(TARGET)
    c.clear_fault()
    assert c.state == "holding" and c.events[-1].kind == "cleared"
    c.move_to(TARGET)
    c.update(0.2, Q0, np.zeros(6))
    assert c.state == "moving"


def test_events_accumulate_past_the_cores_ring():
    # Catches a binding that reads the core's fixed ring (1024 events) instead of draining it
    # after every call: this loop makes over 1100 events through update and move_to alone.
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=2, q0=Q0, velocity_noise=0.0, encoder_counts=None, backlash=False, stiction=False)
    c = armctl.Controller(arm)
    moves = 0
    for k in range(140 * 60):
        t = k * 1e-3
        q, qd = plant.measure()
        tau = c.update(t, q, qd)
        if k % 60 == 1:
            target = np.array(Q0)
            target[0] += 2e-3 * (1 if moves % 2 == 0 else 0)
            c.move_to(target)
            moves += 1
        plant.step(tau)
    ev = c.events
    k = kinds(ev)
    assert len(ev) > 1024
    assert k["accepted"] == moves == 140 and k["started"] == moves and k["arrival"] == 6 * moves
    times = [e.t for e in ev]
    assert times == sorted(times)
    # each access is a new list: emptying it (catches handing out the internal list) leaves
    # the controller's record whole
    ev.clear()
    assert len(c.events) == sum(k.values())


def test_simulate_takes_dicts_and_tuples_with_times_and_velocities():
    # Catches `at` ignored (the second move would start at once), a final velocity dropped,
    # or `duration` not honoured.
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=3, q0=Q0)
    ctl = armctl.Controller(arm)
    mid = [Q0[0] + 0.05, Q0[1], Q0[2], 0.0, 0.0, 0.0]
    end = [Q0[0] + 0.1, Q0[1], Q0[2], 0.0, 0.0, 0.0]
    log = armctl.simulate(plant, ctl, [
        {"position": mid, "velocity": [0.2, 0, 0, 0, 0, 0], "at": 0.0},
        (np.array(end), None, 0.6),
    ], duration=1.5)
    assert len(log) == 1500 and log.time.shape == (1500,) and log.command.shape == (1500, 6)
    assert np.allclose(np.diff(log.time), 1e-3)
    acc = [e for e in log.events if e.kind == "accepted"]
    assert [e.move_id for e in acc] == [0, 1]
    assert acc[1].t == pytest.approx(0.6, abs=1.5e-3)
    # the first move ends moving at 0.2 rad/s: the reference passes through that speed
    assert np.max(log.planned_velocity[:, 0]) >= 0.2 - 1e-9
    # with nothing queued after it, the arm stops and holds before the second move is asked
    assert "stopping" in kinds(log.events)
    before = log.time < 0.6
    assert "holding" in [log.state_names[s] for s in log.state[before]]
    assert np.all(np.abs(log.motor_position[-1] - end) < 2e-3)
    with pytest.raises(TypeError, match="moves\\[0\\]"):
        armctl.simulate(armctl.Plant(arm), armctl.Controller(arm), [(0.1, 0.2, 0.3, 0.0, 0.0, 0.0)])
    with pytest.raises(armctl.ControlError, match="moves\\[1\\].position has 5 entries") as ei:
        armctl.simulate(armctl.Plant(arm), armctl.Controller(arm), [{"position": Q0}, {"position": Q0[:5]}])
    assert ei.value.joint == 5
    with pytest.raises(armctl.ControlError, match="period"):
        armctl.simulate(armctl.Plant(arm), armctl.Controller(arm, dt=0.002), [])
    with pytest.raises(armctl.SimError, match="duration"):
        armctl.simulate(armctl.Plant(arm), armctl.Controller(arm), [], duration=float("nan"))


def test_move_to_returns_the_checked_plan_and_move_to_pose_the_nearest_solution():
    # Catches move_to returning something other than the plan it queued (or a handle whose id,
    # duration or target is not the move's), and a pose read as (x, y, z, w) or solved far from
    # the present configuration.
    arm = armctl.Arm.vicarm()
    c = armctl.Controller(arm)
    c.update(0.0, Q0, np.zeros(6))
    m = c.move_to(TARGET)
    tr = m.trajectory
    assert isinstance(m, armctl.Move) and m.id == 0 and m.duration == tr.duration
    assert isinstance(tr, armctl.Trajectory) and np.allclose(tr.final_position, TARGET, atol=1e-12)
    assert m.target.tolist() == TARGET
    assert c.events[-1].kind == "accepted" and c.events[-1].time_to_go == tr.duration and c.events[-1].move_id == m.id
    goal = np.array(TARGET) + [0.0, 0.0, 0.0, 0.2, -0.3, 0.4]
    t = arm.fk(goal)
    m2 = c.move_to_pose(t)
    assert m2.id == 1 and np.allclose(m2.trajectory.final_position, goal, atol=1e-8)
    assert np.array_equal(m2.target, m2.trajectory.final_position)
    from test_api import rotation_to_quaternion

    w, x, y, z = rotation_to_quaternion(t[:3, :3])
    tr2 = c.move_to_pose((t[:3, 3], (w, x, y, z))).trajectory
    assert np.allclose(tr2.final_position, goal, atol=1e-8)
    far = np.eye(4)
    far[2, 3] = 5.0
    with pytest.raises(armctl.IkError):
        c.move_to_pose(far)
    assert c.queued == 3


def test_evaluate_and_the_oracle():
    # Catches the payload shape given as its mass or its inertia not scaled per kg, the oracle
    # fed the controller's nominal arm (k = 1 then) instead of the plant's true one.
    arm = armctl.Arm.vicarm()
    limits = armctl.Controller(arm)
    limits.update(0.0, Q0, np.zeros(6))
    traj = armctl.plan(Q0, [0.0] * 6, TARGET, [0.0] * 6, limits.max_velocity, limits.max_acceleration)
    light = paper_plant(payload=None)
    assert armctl.oracle_time_scale(light, traj) == 1.0
    k = armctl.oracle_time_scale(paper_plant(), traj)
    assert 1.05 < k < 3.0
    m = armctl.critical_payload(light, traj, inertia=(4e-4, 4e-4, 4e-4, 0.0, 0.0, 0.0))
    assert 0.1 < m < 2.0
    # m_crit is where the plan stops being feasible: just below it is feasible, just above not
    below = armctl.Plant(arm, q0=Q0, payload=(0.99 * m, (0, 0, 0), (4e-4 * 0.99 * m,) * 3 + (0, 0, 0)))
    above = armctl.Plant(arm, q0=Q0, payload=(1.01 * m, (0, 0, 0), (4e-4 * 1.01 * m,) * 3 + (0, 0, 0)))
    assert armctl.oracle_time_scale(below, traj) == 1.0 and armctl.oracle_time_scale(above, traj) > 1.0
    with pytest.raises(armctl.SimError):
        armctl.oracle_time_scale(light, armctl.plan([0.0], [0.0], [1.0], [0.0], [1.0], [1.0]))
    log = armctl.simulate(paper_plant(), armctl.Controller(arm), [{"position": TARGET}])
    o = armctl.evaluate(log, TARGET)
    assert o.completed and len(o.settle_time) == 6 and o.completion_time == max(o.settle_time)
    strict = armctl.evaluate(log, TARGET, position_tolerance=1e-9)
    assert not strict.completed and strict.completion_time is None
    with pytest.raises(armctl.SimError):
        armctl.evaluate(log, TARGET, sensor_side="elbow")


def test_the_default_scheme_is_the_model_based_one_and_the_paper_scheme_is_one_word_away():
    # Catches `scheme` not reaching the core (the two controllers would command the same), the
    # default left at the paper's scheme, or the model's feed-forward missing from the command.
    arm = armctl.Arm.puma560()
    q0 = np.zeros(6)
    model, paper = armctl.Controller(arm), armctl.Controller(arm, scheme="paper")
    for k in range(300):
        tau_m = model.update(k * 1e-3, q0, np.zeros(6))
        tau_p = paper.update(k * 1e-3, q0, np.zeros(6))
    # at rest on target: the model scheme holds the arm against gravity (faded in from the
    # first command over the 20 ms bumpless time constant), the paper's pure servo asks nothing
    assert np.allclose(tau_m, arm.gravity(q0), rtol=1e-5, atol=1e-6)
    assert np.all(tau_p == 0.0)
    assert model.payload_estimate is None and paper.payload_estimate is None


def test_model_scheme_settings_are_checked_by_name():
    # Catches a setting of the new scheme accepted unchecked, or refused without naming it.
    arm = armctl.Arm.puma560()
    for kwargs, setting in [
        ({"observer": {"bandwidth": -1.0}}, "observer.bandwidth"),
        ({"observer": {"velocity_bandwidth": 1e6}}, "observer.velocity_bandwidth"),
        ({"observer": {"compensation": 2.0}}, "observer.compensation"),
        ({"scheme": "fancy"}, "scheme"),
        ({"supervisor_mode": "maybe"}, "supervisor_mode"),
    ]:
        with pytest.raises(armctl.ControlError) as ei:
            armctl.Controller(arm, **kwargs)
        assert ei.value.setting == setting or setting in str(ei.value), (kwargs, ei.value, ei.value.setting)
    with pytest.raises(armctl.ControlError, match="observer has no setting"):
        armctl.Controller(arm, observer={"bandwith": 10.0})
    # payload identification reads the observer's load estimate: refused without it, by name
    with pytest.raises(armctl.ControlError, match="payload"):
        armctl.Controller(arm, observer=False, identify_payload=True)
    # the observer off, its velocity source falls back to the tachometer: a controller is built
    armctl.Controller(arm, observer=False, identify_payload=False)


def test_the_payload_estimate_comes_after_a_move_on_the_built_in_plant():
    # Catches an estimate reported before any motion, an estimate never reported, or its
    # fields out of order (mass where the standard deviation belongs).
    arm = armctl.Arm.puma560()
    plant = armctl.Plant(arm, seed=5, q0=Q0)
    plant.set_payload(2.0, [0.0, 0.0, 0.05], [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0])
    ctl = armctl.Controller(arm)
    assert ctl.payload_estimate is None
    log = armctl.simulate(plant, ctl, [{"position": [0.5, -0.2, 0.2, 0.0, 0.0, 0.0]}])
    e = ctl.payload_estimate
    assert isinstance(e, armctl.PayloadEstimate)
    assert abs(e.mass - 2.0) < 0.2 and 0 < e.mass_std < 0.2 and e.com.shape == (3,) and e.updates > 150
    reported = [ev for ev in log.events if ev.kind == "payload_estimate"]
    assert reported and reported[-1].mass == pytest.approx(e.mass, rel=1e-12)


def test_fault_causes_are_the_cores_names():
    # Catches a hand-kept list in the binding that falls behind the core's reasons (it once
    # listed 8 of 15) or names one twice.
    causes = armctl.FAULT_CAUSES
    assert len(causes) == len(set(causes)) == 15
    assert all(re.fullmatch(r"[a-z]+(_[a-z]+)*", c) for c in causes), causes
    for c in ("too_many_replans", "stale_measurement", "stalled", "no_torque_margin", "nominal_dynamics"):
        assert c in causes
