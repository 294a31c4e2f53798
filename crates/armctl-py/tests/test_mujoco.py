"""The MuJoCo bridge (issue 9, item 1): `armctl.mujoco.to_mjcf`, `load` and `drive`.

Every check is against a computation armctl does not make: MuJoCo's own forward kinematics,
mass matrix, bias forces and inverse dynamics of the MJCF armctl writes, against armctl's
kinematics and dynamics of the arm; MuJoCo's compiled drive parameters against the plant's own
description of the arm; and the closed loop run in MuJoCo. Each test names the wrong code it
would catch.

Agreement criterion for the dynamics: |MuJoCo − armctl| ≤ 1e-9 · max(1, ‖armctl‖∞) per
quantity and state (measured: below 3e-15 for every built-in arm).
"""

import math
import sys

import numpy as np
import pytest

import armctl
from armctl import mujoco as amj

mujoco = pytest.importorskip("mujoco")

TOL = 1e-9
Q0 = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
TARGET = Q0 + np.radians([10.0, 10.0, 10.0, 0.0, 0.0, 0.0])
# the paper's 2 kg at the flange, with the inertia of a small dense block (kg, m, kg·m²)
PAYLOAD = (2.0, (0.0, 0.0, 0.0), (8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0))
# an off-centre load with products of inertia, so that every term of the payload matters
ODD_PAYLOAD = (1.3, (0.02, -0.01, 0.05), (2e-3, 3e-3, 2.5e-3, 1e-4, -2e-4, 3e-4))
ARMS = ["vicarm", "puma560", "puma560_modified", "stanford"]


def close(a, b, what):
    a, b = np.asarray(a, float), np.asarray(b, float)
    err = np.abs(a - b).max()
    assert err <= TOL * max(1.0, np.abs(b).max()), f"{what}: |MuJoCo - armctl| = {err:.3e}\nMuJoCo {a}\narmctl {b}"


def random_states(arm, rng, count=6):
    lim = arm.joint_limits
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], -math.pi)
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], math.pi)
    for _ in range(count):
        yield rng.uniform(lo, hi), rng.normal(0.0, 1.5, arm.dof), rng.normal(0.0, 4.0, arm.dof)


def with_payload(name, payload):
    arm = getattr(armctl.Arm, name)()
    if payload is not None:
        arm.set_payload(*payload)
    return arm


def check_against_armctl(model, arm, seed):
    """MuJoCo's kinematics and dynamics of `model` against armctl's of `arm`, at random states."""
    data = mujoco.MjData(model)
    n = arm.dof
    desc = armctl.Plant(arm).describe()
    viscous = np.array([j.viscous for j in desc.joints])
    armature = arm.armature()
    rng = np.random.default_rng(seed)
    for q, qd, qdd in random_states(arm, rng):
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        # forward kinematics: every link frame and the flange
        poses = arm.link_poses(q)
        for k in range(n):
            b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"link{k + 1}")
            close(data.xpos[b], poses[k][:3, 3], f"link {k} position")
            close(data.xmat[b].reshape(3, 3), poses[k][:3, :3], f"link {k} orientation")
        s = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "flange")
        t = arm.fk(q)
        close(data.site_xpos[s], t[:3, 3], "flange position")
        close(data.site_xmat[s].reshape(3, 3), t[:3, :3], "flange orientation")
        # the mass matrix: MuJoCo's includes the armature on its diagonal, armctl's does not
        m = np.zeros((n, n))
        mujoco.mj_fullM(model, data, m)
        close(m, arm.mass_matrix(q) + np.diag(armature), "mass matrix + armature")
        # Coriolis, centrifugal and gravity: MuJoCo's bias forces
        close(data.qfrc_bias, arm.inverse_dynamics(q, qd, np.zeros(n)), "bias forces")
        close(data.qfrc_bias - mujoco_coriolis(model, data, q, qd), arm.gravity(q), "gravity")
        # inverse dynamics with the joint damping, dry friction (a constraint in MuJoCo) off
        flags = model.opt.disableflags
        model.opt.disableflags = flags | int(mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)
        data.qpos[:], data.qvel[:], data.qacc[:] = q, qd, qdd
        mujoco.mj_inverse(model, data)
        model.opt.disableflags = flags
        expected = arm.inverse_dynamics(q, qd, qdd) + armature * qdd + viscous * qd
        close(data.qfrc_inverse, expected, "inverse dynamics with armature and damping")


def mujoco_coriolis(model, data, q, qd):
    """MuJoCo's bias forces at (q, qd) without gravity (a second evaluation)."""
    g = model.opt.gravity.copy()
    model.opt.gravity[:] = 0.0
    d = mujoco.MjData(model)
    d.qpos[:], d.qvel[:] = q, qd
    mujoco.mj_forward(model, d)
    model.opt.gravity[:] = g
    return d.qfrc_bias.copy()


@pytest.mark.parametrize("payload", [None, ODD_PAYLOAD], ids=["bare", "payload"])
@pytest.mark.parametrize("name", ["vicarm", "puma560_modified"])
def test_the_mjcf_alone_has_armctls_kinematics_and_dynamics(name, payload):
    # Catches a body placed or turned wrongly (DH to MJCF frames), an axis or inertia in the
    # wrong frame, products of inertia or a principal-axis quaternion written wrongly, the
    # armature not G²·J_m, the damping not B·G², gravity or a payload left out or misplaced.
    arm = getattr(armctl.Arm, name)()
    xml = amj.to_mjcf(arm, payload)
    assert isinstance(xml, str) and xml.startswith(f'<mujoco model="{arm.name}">')
    model = mujoco.MjModel.from_xml_string(xml)
    check_against_armctl(model, with_payload(name, payload), seed=len(name))


@pytest.mark.parametrize("payload", [None, ODD_PAYLOAD], ids=["bare", "payload"])
@pytest.mark.parametrize("name", ARMS)
def test_load_exact_has_armctls_dynamics_for_every_built_in_arm(name, payload):
    # Catches the tables MuJoCo's compiler refuses (Corke's PUMA 560 link 3 and Stanford link
    # 5 break A + B >= C) being changed in the model `load` gives, or the exact replacements of
    # the massless PUMA link 1 not being exact.
    arm = getattr(armctl.Arm, name)()
    model, data = amj.load(arm, payload)
    check_against_armctl(model, with_payload(name, payload), seed=7 + len(name))


@pytest.mark.parametrize("name,joint,deficit", [("puma560", 2, 0.0075), ("stanford", 4, 0.0026)])
def test_non_physical_tables_are_refused_or_repaired_as_said(name, joint, deficit):
    # Catches a silent change of the arm's dynamics (MuJoCo's balanceinertia, a floor), a
    # refusal that does not name the joint, or a repair that is not the smallest raised by the
    # deficit with the table's principal axes kept.
    arm = getattr(armctl.Arm, name)()
    with pytest.raises(armctl.ModelError) as e:
        amj.to_mjcf(arm)
    assert e.value.joint == joint and f"joint {joint} (joint{joint + 1})" in str(e.value) and "A + B ≥ C" in str(e.value)
    with pytest.raises(armctl.ModelError):
        amj.load(arm, inertia="refuse")
    xml = amj.to_mjcf(arm, repair_inertia=True)
    assert f"link{joint + 1} (joint{joint + 1}): principal moments" in xml and "repaired" in xml
    model = mujoco.MjModel.from_xml_string(xml)
    b = joint + 1
    table = arm.link_inertias()[joint][2]
    r = np.zeros(9)
    mujoco.mju_quat2Mat(r, model.body_iquat[b])
    r = r.reshape(3, 3)
    written = r @ np.diag(model.body_inertia[b]) @ r.T
    before, after = np.sort(np.linalg.eigvalsh(table)), np.sort(model.body_inertia[b])
    assert before[2] - before[1] - before[0] == pytest.approx(deficit, abs=1e-12)
    assert after == pytest.approx(np.sort([before[2] - before[1], before[1], before[2]]), rel=1e-12)
    # same principal axes: the repair only adds along the smallest moment's axis
    diff = np.linalg.eigvalsh(written - table)
    assert diff[:2] == pytest.approx([0.0, 0.0], abs=1e-12) and diff[2] == pytest.approx(deficit, abs=1e-12)
    # the repaired MJCF is exactly the arm with that link repaired (and nothing else changed)
    repaired = getattr(armctl.Arm, name)()
    mass, com, _ = arm.link_inertias()[joint]
    repaired.set_link(joint, mass, com, 0.5 * (written + written.T))
    check_against_armctl(model, repaired, seed=3)
    # load(inertia="repair") is that model
    m2, _ = amj.load(arm, inertia="repair")
    assert np.array_equal(m2.body_inertia, model.body_inertia)


def test_drive_parameters_are_the_plants():
    # Catches damping, armature or friction taken motor-side (not referred through the gear),
    # a torque limit that is not the stall torque, ranges in degrees, or another gravity.
    for name in ARMS:
        arm = getattr(armctl.Arm, name)()
        model, _ = amj.load(arm)
        desc = armctl.Plant(arm).describe()
        for j, d in enumerate(desc.joints):
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, d.name)
            assert jid == j, (name, d.name)
            dof = model.jnt_dofadr[jid]
            assert model.dof_damping[dof] == pytest.approx(d.viscous, rel=1e-15)
            assert model.dof_armature[dof] == pytest.approx(d.armature, rel=1e-15)
            assert model.dof_frictionloss[dof] == pytest.approx(np.mean(d.coulomb), rel=1e-15)
            assert model.jnt_range[jid] == pytest.approx(d.range, rel=1e-15)
            a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, d.name)
            if math.isfinite(d.max_torque):
                assert model.actuator_forcerange[a] == pytest.approx([-d.max_torque, d.max_torque], rel=1e-15)
                assert model.actuator_ctrlrange[a] == pytest.approx([-d.max_torque, d.max_torque], rel=1e-15)
            else:
                assert not model.actuator_forcelimited[a] and not model.actuator_ctrllimited[a]
        assert model.opt.gravity == pytest.approx(desc.gravity) and model.opt.timestep == 1e-3


def test_payload_argument_replaces_the_arms_own_and_bad_input_is_named():
    # Catches a payload given being added to the arm's own (two loads), the arm's own payload
    # left out, or a bad payload or option raising something that names nothing.
    arm = armctl.Arm.vicarm()
    bare = amj.to_mjcf(arm)
    assert "payload" not in bare
    loaded = armctl.Arm.vicarm()
    loaded.set_payload(*PAYLOAD)
    assert amj.to_mjcf(loaded) == amj.to_mjcf(arm, PAYLOAD)
    assert amj.to_mjcf(loaded, ODD_PAYLOAD) == amj.to_mjcf(arm, ODD_PAYLOAD)
    point = mujoco.MjModel.from_xml_string(amj.to_mjcf(arm, 2.0))
    b = mujoco.mj_name2id(point, mujoco.mjtObj.mjOBJ_BODY, "payload")
    assert point.body_mass[b] == 2.0 and not point.body_inertia[b].any()
    with pytest.raises(armctl.ModelError) as e:
        amj.to_mjcf(arm, (-1.0, (0, 0, 0), (0, 0, 0, 0, 0, 0)))
    assert e.value.setting == "payload" and "mass" in str(e.value)
    with pytest.raises(armctl.ModelError) as e:
        amj.to_mjcf(arm, ("two kg", (0, 0, 0)))
    assert e.value.setting == "payload"
    # a payload MuJoCo's compiler refuses (moments 0, 0, 1e-3 kg·m²: A + B < C) is refused,
    # and `load` gives MuJoCo its dynamics all the same
    flat = (1.0, (0.0, 0.01, 0.02), (1e-3, 0.0, 0.0, 0.0, 0.0, 0.0))
    with pytest.raises(armctl.ModelError) as e:
        amj.to_mjcf(arm, flat)
    assert e.value.setting == "payload" and e.value.joint is None and str(e.value).startswith("payload: principal moments")
    model, _ = amj.load(arm, flat)
    check_against_armctl(model, with_payload("vicarm", flat), seed=2)
    with pytest.raises(armctl.ModelError) as e:
        amj.to_mjcf(arm, timestep=-1e-3)
    assert e.value.setting == "timestep"
    with pytest.raises(armctl.ModelError) as e:
        amj.load(arm, inertia="balanced")
    assert e.value.setting == "inertia"
    with pytest.raises(armctl.ModelError) as e:
        arm.set_link(7, 1.0, (0, 0, 0), np.eye(3))
    with pytest.raises(armctl.ModelError) as e:
        arm.set_link(2, -1.0, (0, 0, 0), np.eye(3))
    assert e.value.joint == 2


def test_mujoco_is_optional(monkeypatch):
    # Catches `import mujoco` at the top of armctl.mujoco (armctl would not import without it)
    # or an ImportError that does not say what to install.
    monkeypatch.setitem(sys.modules, "mujoco", None)
    assert amj.to_mjcf(armctl.Arm.vicarm()).startswith("<mujoco")
    with pytest.raises(ImportError, match="pip install mujoco"):
        amj.load(armctl.Arm.vicarm())


def paper_in_mujoco(seed=11, noise=0.2, duration=None):
    """The paper's experiment in MuJoCo: the payload in the MuJoCo model only."""
    arm = armctl.Arm.vicarm()
    model, data = amj.load(arm, PAYLOAD, q0=Q0)
    ctl = armctl.Controller(arm, replan_latency=0.02)
    log = amj.drive(model, data, ctl, [{"position": TARGET}], duration=duration, velocity_noise=noise, seed=seed, noise_floor=1e-3 if noise else 0.0)
    return log, ctl, model, data


@pytest.mark.parametrize("seed", [11, 12])
def test_the_adaptive_controller_completes_the_paper_experiment_in_mujoco(seed):
    # Catches torques sent to the wrong joints or with the wrong sign (no arrival), a loop at
    # another period than the controller's, moves not given, a log that is not simulate's, or
    # a supervisor that does not see the payload it was not told of.
    log, ctl, model, data = paper_in_mujoco(seed)
    assert isinstance(log, armctl.Log) and log.sensor_side == "link" and log.dof == 6
    o = armctl.evaluate(log, TARGET, start=Q0)
    kinds = [e.kind for e in log.events]
    # every joint settled within 1 mrad and 0.01 rad/s and stayed there to the end
    assert o.completed, o
    assert o.final_error < 1e-3 and o.final_speed < 0.01, o
    # one arrival per joint, each within the controller's own tolerance when it was declared
    arrivals = [e for e in log.events if e.kind == "arrival"]
    assert sorted(e.joint for e in arrivals) == list(range(6))
    assert all(abs(e.position_error) < 1e-3 for e in arrivals), arrivals
    # the 2 kg the controller was not told of made it alarm and replan at least once
    assert kinds.count("alarm") >= 1 and kinds.count("replan") >= 1, kinds
    assert "fault" not in kinds
    # the log is MuJoCo's truth: its last row is MuJoCo's state one step (at rest) before the end
    assert np.allclose(log.link_position[-1], data.qpos, rtol=0.0, atol=1e-5)
    assert np.array_equal(log.link_position, log.motor_position)
    # ticks 1 ms apart from MuJoCo time 0, stopping 0.3 s after the move is held
    assert np.allclose(np.diff(log.time), 1e-3) and log.time[0] == 0.0
    held = np.flatnonzero(log.state != armctl.CONTROL_STATES.index("holding"))[-1]
    assert 300 <= len(log) - held - 1 <= 302
    # the controller's own list has the same events
    assert [e.kind for e in ctl.events] == kinds
    # the drive torque is what MuJoCo applied, within the stall torques
    stall = np.array([12.0, 20.0, 12.0, 2.0, 2.0, 1.0])
    assert np.all(np.abs(log.drive_torque) <= stall + 1e-9) and np.abs(log.drive_torque).max() > 1.0


def test_drive_adds_the_plants_tachometer_noise_seeded():
    # Catches noise that does not grow with speed, a seed that is ignored, or noise in the
    # recorded truth.
    a, _, _, _ = paper_in_mujoco(seed=5, duration=0.6)
    b, _, _, _ = paper_in_mujoco(seed=5, duration=0.6)
    c, _, _, _ = paper_in_mujoco(seed=6, duration=0.6)
    quiet, _, _, _ = paper_in_mujoco(noise=0.0, duration=0.6)
    assert np.array_equal(a.measured_velocity, b.measured_velocity) and np.array_equal(a.command, b.command)
    assert not np.array_equal(a.measured_velocity, c.measured_velocity)
    assert np.array_equal(quiet.measured_velocity, quiet.link_velocity)
    err = a.measured_velocity - a.link_velocity
    fast = np.abs(a.link_velocity) > 0.05
    assert fast.sum() > 500
    ratio = np.std(err[fast] / np.abs(a.link_velocity[fast]))
    assert 0.18 < ratio < 0.22, ratio
    slow = np.abs(a.link_velocity) < 1e-4
    assert slow.sum() > 300 and 0.8e-3 < np.std(err[slow]) < 1.2e-3
    assert len(a) == 600


def test_external_run_with_the_built_in_plant_is_simulate():
    # Catches an ExternalRun that records other fields, other events or another stop than
    # simulate (the MuJoCo log would not be simulate's), by running armctl's own plant through it.
    arm = armctl.Arm.vicarm()
    moves = [{"position": TARGET}, {"position": Q0, "at": 1.0}]

    def plant():
        return armctl.Plant(arm, seed=11, q0=Q0, payload=PAYLOAD)

    ref_ctl = armctl.Controller(arm, replan_latency=0.02)
    ref = armctl.simulate(plant(), ref_ctl, moves)
    p, ctl = plant(), armctl.Controller(arm, replan_latency=0.02)
    run = armctl.ExternalRun(ctl, moves, sensor_side="motor")
    while not run.finished:
        s = p.state
        t, q, qd = p.measure_with_time()
        tau = run.tick(p.t, q, qd, s.position, s.velocity, s.drive_torque, motor_position=s.motor_position, motor_velocity=s.motor_velocity, measurement_time=t)
        p.step(tau)
    log = run.log()
    assert len(log) == len(ref) and len(run) == len(ref)
    for field in ("time", "measurement_time", "measured_position", "measured_velocity", "planned_position", "planned_velocity",
                  "planned_acceleration", "integrated_error", "command", "saturation", "state", "switched", "link_position",
                  "link_velocity", "motor_position", "motor_velocity", "drive_torque"):
        assert np.array_equal(getattr(log, field), getattr(ref, field)), field
    assert [e.kind for e in log.events] == [e.kind for e in ref.events]
    assert [e.t for e in log.events] == [e.t for e in ref.events]
    assert [e.kind for e in ctl.events] == [e.kind for e in ref_ctl.events]
    assert log.sensor_side == "motor"
    assert armctl.evaluate(log, Q0) == armctl.evaluate(ref, Q0)


def test_drive_refuses_what_it_cannot_drive():
    # Catches a model of another joint count, a timestep that does not divide the period, a position
    # actuator taken for a torque motor, or bad noise levels being accepted.
    arm = armctl.Arm.vicarm()
    ctl = armctl.Controller(arm)
    model, data = amj.load(arm)
    model.opt.timestep = 7e-4
    with pytest.raises(armctl.SimError) as e:
        amj.drive(model, data, ctl, [])
    assert e.value.setting == "timestep"
    model.opt.timestep = 2.5e-4  # four sub-steps a period are fine
    log = amj.drive(model, data, ctl, [], duration=0.01)
    assert len(log) == 10 and data.time == pytest.approx(0.01)
    model, data = amj.load(arm)
    with pytest.raises(armctl.SimError) as e:
        amj.drive(model, data, armctl.Controller(arm), [], velocity_noise=-0.1)
    assert e.value.setting == "velocity_noise"
    with pytest.raises(armctl.SimError) as e:
        amj.drive(model, data, armctl.Controller(arm), [], duration=0.0)
    assert e.value.setting == "duration"
    one = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint name="j" type="hinge"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'
        '</worldbody><actuator><motor joint="j"/></actuator></mujoco>'
    )
    with pytest.raises(armctl.ControlError) as e:
        amj.drive(one, mujoco.MjData(one), armctl.Controller(arm), [], duration=0.01)
    assert "1 joints, the controller 6" in str(e.value)
    xml = amj.to_mjcf(arm).replace('<motor name="joint3" joint="joint3" gear="1"', '<position name="joint3" joint="joint3" kp="10"')
    pos = mujoco.MjModel.from_xml_string(xml)
    with pytest.raises(armctl.ControlError) as e:
        amj.drive(pos, mujoco.MjData(pos), armctl.Controller(arm), [], duration=0.01)
    assert e.value.joint == 2 and "not a torque motor" in str(e.value)
    with pytest.raises(armctl.ControlError) as e:
        amj.drive(model, data, armctl.Controller(arm), [{"position": [0.0] * 5}])
    assert "moves[0].position" in str(e.value)
