"""The benchmark on independent arms in MuJoCo (`armctl.bench_arms`, `bench/arms_mujoco.py`)
and the encoder of `armctl.mujoco.drive`.

Every check is against a computation the harness does not make: the URDF read with
xml.etree, MuJoCo's compiled model read back, the torques recomputed sample by sample with
`Arm.set_payload` and `Arm.inverse_dynamics`, a closed form for a one-joint arm. Each test
names the wrong code it would catch.
"""

import math
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import armctl
from armctl import mujoco as amj

mujoco = pytest.importorskip("mujoco")

from armctl import bench_arms as B  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[3]

try:
    B.robots_dir()
    HAVE_ROBOTS = True
except armctl.FileError:
    HAVE_ROBOTS = False

needs_robots = pytest.mark.skipif(not HAVE_ROBOTS, reason="example-robot-data is not installed (pip install example-robot-data==6.0.0)")

DOF = {"panda": 7, "ur10": 6, "kinova": 6, "z1": 6, "so101": 5}


def urdf_efforts(path):
    """Each joint's <limit effort> in the URDF, by joint name, N·m (read with xml.etree)."""
    root = ET.parse(path).getroot()
    return {j.get("name"): float(j.find("limit").get("effort")) for j in root.findall("joint") if j.find("limit") is not None}


def direct_torque(arm, imp, plans, mass, k, period=B.SAMPLE_PERIOD):
    """The torque the plans need, run k times slower with `mass` kg at the flange, recomputed
    sample by sample from the arm's own inverse dynamics with the payload set (N·m)."""
    own = arm.payload()
    arm.set_payload(mass, np.zeros(3), np.eye(3) * B.PAYLOAD_INERTIA_PER_KG * mass)
    out = []
    try:
        for pl in plans:
            ts = np.append(np.arange(0.0, pl.duration, period), pl.duration)
            for t in ts:
                q, qd, qdd = pl.at_time(t)
                qd, qdd = qd / k, qdd / (k * k)
                s = np.where(qd != 0.0, np.sign(qd), np.sign(qdd))
                out.append(arm.inverse_dynamics(q, qd, qdd) + imp.armature * qdd + imp.damping * qd + imp.frictionloss * s)
    finally:
        arm.set_payload(*own)
    return np.array(out)


def worst_ratio(tau, limit):
    return float((np.abs(tau) / limit).max())


@needs_robots
@pytest.mark.parametrize("name", list(B.ARMS))
def test_each_arm_loads_with_its_draws_applied_and_the_urdfs_efforts(name):
    # Catches a URDF path or tip link that no longer loads (or keeps a gripper joint), the
    # drawn armature, damping or friction not set in the compiled model (or set on the wrong
    # joints), a draw outside the documented ranges, a payload left out of the model, and
    # torque limits that are not the URDF's efforts.
    arm = B.load_arm(name)
    assert arm.dof == DOF[name]
    imp = B.draw_imperfections(arm, B.case_rng(name, "single", 0, 7))
    start = B.reference_pose(arm)
    model, data = B.build_model(arm, imp, 0.25, start)
    assert model.njnt == arm.dof and model.nu == arm.dof
    dofs = model.jnt_dofadr
    assert np.array_equal(model.dof_armature[dofs], imp.armature)
    assert np.array_equal(model.dof_damping[dofs], imp.damping)
    assert np.array_equal(model.dof_frictionloss[dofs], imp.frictionloss)
    assert np.all(imp.armature > 0) and np.all(imp.damping > 0) and np.all(imp.frictionloss > 0)
    # the draws are in their documented ranges
    efforts = urdf_efforts(B.urdf_path(name))
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
    tmax = np.array([efforts[n] for n in names])
    vmax = armctl.Controller(arm).max_velocity
    mjj = np.diag(arm.mass_matrix(start))
    factor = imp.armature / mjj
    assert np.all((factor[:3] >= 0.1) & (factor[:3] <= 0.5)) and np.all((factor[3:] >= 0.5) & (factor[3:] <= 3.0)), factor
    assert np.all((imp.damping * vmax / tmax >= 0.01) & (imp.damping * vmax / tmax <= 0.05))
    assert np.all((imp.frictionloss / tmax >= 0.01) & (imp.frictionloss / tmax <= 0.05))
    # the MuJoCo mass matrix holds the armature: M_mujoco = M_armctl + diag(armature) (+ payload)
    bare, _ = B.build_model(arm, imp, 0.0, start)
    d = mujoco.MjData(bare)
    d.qpos[:] = start
    mujoco.mj_forward(bare, d)
    m = np.zeros((arm.dof, arm.dof))
    mujoco.mj_fullM(bare, d, m)
    assert np.allclose(m, arm.mass_matrix(start) + np.diag(imp.armature), rtol=1e-9, atol=1e-12)
    # the payload is in the model
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "payload")
    assert b >= 0 and model.body_mass[b] == pytest.approx(0.25)
    assert mujoco.mj_name2id(bare, mujoco.mjtObj.mjOBJ_BODY, "payload") < 0
    # the torque limits are the URDF's efforts, in MuJoCo and in the harness
    assert np.all(model.actuator_forcelimited) and np.all(model.actuator_ctrllimited)
    act = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
    assert np.array_equal(model.actuator_forcerange[act], np.stack([-tmax, tmax], axis=1))
    assert np.array_equal(model.actuator_ctrlrange[act], np.stack([-tmax, tmax], axis=1))
    assert np.array_equal(B.torque_limits(arm), tmax)
    # the same seed draws the same, another seed something else
    again = B.draw_imperfections(arm, B.case_rng(name, "single", 0, 7))
    other = B.draw_imperfections(arm, B.case_rng(name, "single", 1, 7))
    assert np.array_equal(again.armature, imp.armature) and not np.array_equal(other.armature, imp.armature)


@needs_robots
@pytest.mark.parametrize("name", ["panda", "z1"])
def test_the_oracles_torque_is_mujocos(name):
    # Catches the oracle and m_crit computed for another arm than the one MuJoCo simulates: an
    # armature, damping or payload that MuJoCo has and the torque model lacks (or with another
    # value or sign), measured by MuJoCo's own inverse dynamics of the benchmark's model along a
    # nominal plan (dry friction, a constraint in MuJoCo, switched off and compared apart).
    prep = B.prepare(B.Case(name, "chained", 0, 0.9, 2))
    arm = B.load_arm(name)
    plans = B.nominal_plans(arm, prep.move_set.start, prep.move_set.moves)
    pt = B.plan_torques(arm, prep.imperfections, plans)
    model, data = B.build_model(arm, prep.imperfections, prep.payload, prep.move_set.start)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)
    expected = pt.torque(prep.payload) - pt.coulomb
    rows = 0
    for pl in plans:
        ts = np.append(np.arange(0.0, pl.duration, B.SAMPLE_PERIOD), pl.duration)
        p, v, a = pl.sample(ts)
        for i in range(0, len(ts), 25):
            data.qpos[:], data.qvel[:], data.qacc[:] = p[i], v[i], a[i]
            mujoco.mj_inverse(model, data)
            want = expected[rows + i]
            assert np.allclose(data.qfrc_inverse, want, rtol=1e-9, atol=1e-9 * np.abs(want).max()), (i, data.qfrc_inverse, want)
        rows += len(ts)
    assert rows == len(expected)
    assert np.array_equal(np.abs(pt.coulomb).max(axis=0), prep.imperfections.frictionloss)


def test_drive_reads_positions_through_the_encoder():
    # Catches the encoder_resolution option ignored, readings truncated instead of rounded,
    # the truth quantised too, or a bad resolution accepted.
    arm = armctl.Arm.vicarm()
    q0 = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
    moves = [{"position": q0 + np.radians([10.0, 10.0, 10.0, 0.0, 0.0, 0.0])}]
    r = 2 * math.pi / 4096
    model, data = amj.load(arm, q0=q0)
    log = amj.drive(model, data, armctl.Controller(arm), moves, duration=0.3, encoder_resolution=r)
    counts = log.measured_position / r
    assert np.abs(counts - np.round(counts)).max() < 1e-6
    err = log.measured_position - log.link_position
    assert np.abs(err).max() <= 0.5 * r * (1 + 1e-9)
    assert np.abs(err).max() > 0.25 * r  # not exact: the reading is rounded
    assert not np.all(np.abs(log.link_position / r - np.round(log.link_position / r)) < 1e-6)
    model, data = amj.load(arm, q0=q0)
    exact = amj.drive(model, data, armctl.Controller(arm), moves, duration=0.3)
    assert np.array_equal(exact.measured_position, exact.link_position)
    model, data = amj.load(arm, q0=q0)
    zero = amj.drive(model, data, armctl.Controller(arm), moves, duration=0.3, encoder_resolution=0.0)
    assert np.array_equal(zero.measured_position, exact.measured_position)
    for bad in (-1e-3, math.nan, math.inf, True, "fine"):
        with pytest.raises(armctl.SimError) as e:
            amj.drive(model, data, armctl.Controller(arm), [], duration=0.01, encoder_resolution=bad)
        assert e.value.setting == "encoder_resolution"


ONE_JOINT = """<robot name="one">
  <link name="base"/>
  <link name="rotor"><inertial><origin xyz="0 0 0"/><mass value="2.0"/>
    <inertia ixx="0.08" iyy="0.08" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="rotor"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="{effort}" velocity="2"/></joint>
</robot>
"""


def test_oracle_time_scale_has_the_closed_form_of_a_one_joint_arm(tmp_path):
    # Catches velocities or accelerations not scaled by 1/k and 1/k² (or the armature scaled
    # with the velocity), the friction left out or given the wrong sign, or a bisection that
    # stops short: a vertical-axis rotor needs τ = (J + a)·q̈/k² + f in its accelerating phase.
    izz, effort, a, f = 0.05, 5.0, 0.1, 0.2
    path = tmp_path / "one.urdf"
    path.write_text(ONE_JOINT.format(izz=izz, effort=effort))
    arm = armctl.Arm.from_urdf(path)
    traj = armctl.plan([0.0], [0.0], [1.0], [0.0], max_velocity=[2.0], max_acceleration=[100.0])
    peak = traj.segments(0)[:, 3].max()
    imp = B.Imperfections(np.array([a]), np.array([0.0]), np.array([f]))
    pt = B.plan_torques(arm, imp, [traj])
    k = B.time_scale(pt)
    expected = math.sqrt((izz + a) * peak / (effort - f))
    assert expected > 1.2
    assert k == pytest.approx(expected, rel=1e-5)
    # a plan already within the limit is not slowed
    easy = armctl.plan([0.0], [0.0], [0.1], [0.0], max_velocity=[2.0], max_acceleration=[10.0])
    assert B.time_scale(B.plan_torques(arm, imp, [easy])) == 1.0
    # a load the rotor cannot turn against its friction at any speed: no oracle
    stuck = B.Imperfections(np.array([a]), np.array([0.0]), np.array([effort * 1.01]))
    assert B.time_scale(B.plan_torques(arm, stuck, [traj])) is None


@needs_robots
def test_oracle_at_k_touches_a_limit_on_a_real_arm():
    # Catches the decomposition of PlanTorques (inertial / viscous / gravity parts, the payload
    # part) disagreeing with the arm's own inverse dynamics, so that the oracle's k is not the
    # slow-down at which the true arm, loaded, just fits.
    case = B.Case("ur10", "chained", 0, 2.5, 3)
    prep = B.prepare(case)
    arm = B.load_arm("ur10")
    plans = B.nominal_plans(arm, prep.move_set.start, prep.move_set.moves)
    k = prep.oracle_k
    assert k is not None and k > 1.05
    limit = B.torque_limits(arm)
    at_k = worst_ratio(direct_torque(arm, prep.imperfections, plans, prep.payload, k), limit)
    faster = worst_ratio(direct_torque(arm, prep.imperfections, plans, prep.payload, 0.99 * k), limit)
    assert 1 - 1e-3 <= at_k <= 1.0 + 1e-9, at_k
    assert faster > 1.0, faster
    assert prep.oracle_time == pytest.approx(k * sum(p.duration for p in plans), rel=1e-12)


@needs_robots
@pytest.mark.parametrize("name,index,capped", [("panda", 0, True), ("so101", 1, False)])
def test_critical_and_holding_masses_are_where_a_joint_reaches_its_limit(name, index, capped):
    # Catches m_crit found without the drawn armature, damping or friction, a payload of another
    # shape than the one loaded into MuJoCo, a search that stops short, a payload not capped at
    # 0.9 m_hold (panda's set 0: 2.5 m_crit is more than that), or m_hold not the load at which
    # gravity and friction reach a limit.
    arm = B.load_arm(name)
    prep = B.prepare(B.Case(name, "single", index, 2.5, 5))
    plans = B.nominal_plans(arm, prep.move_set.start, prep.move_set.moves)
    limit = B.torque_limits(arm)
    imp = prep.imperfections
    m = prep.m_crit
    assert 0 < m < prep.m_hold
    assert worst_ratio(direct_torque(arm, imp, plans, m, 1.0), limit) == pytest.approx(1.0, rel=1e-9)
    assert worst_ratio(direct_torque(arm, imp, plans, 0.99 * m, 1.0), limit) < 1.0
    assert worst_ratio(direct_torque(arm, imp, plans, 1.01 * m, 1.0), limit) > 1.0
    # at vanishing speed (k huge) the torque is gravity plus friction: m_hold is where it fits no more
    slow = 1e9
    assert worst_ratio(direct_torque(arm, imp, plans, prep.m_hold, slow), limit) == pytest.approx(1.0, rel=1e-7)
    assert worst_ratio(direct_torque(arm, imp, plans, 1.01 * prep.m_hold, slow), limit) > 1.0
    assert (2.5 * m > 0.9 * prep.m_hold) == capped
    assert prep.payload == pytest.approx(0.9 * prep.m_hold if capped else 2.5 * m, rel=1e-12)
    # without the draws the same plans carry another mass
    bare = B.critical_mass(B.plan_torques(arm, B.Imperfections.none(arm.dof), plans))
    assert bare != pytest.approx(m, rel=1e-3)


@needs_robots
def test_cases_are_deterministic_for_a_seed():
    # Catches draws taken from a global generator, from the process or from the payload (the
    # same move set must be run at every λ and by every contender), and runs that depend on
    # anything but the case.
    a = B.prepare(B.Case("so101", "chained", 2, 0.0, 11))
    b = B.prepare(B.Case("so101", "chained", 2, 0.9, 11))
    c = B.prepare(B.Case("so101", "chained", 3, 0.9, 11))
    assert np.array_equal(a.move_set.start, b.move_set.start) and a.move_set.moves == b.move_set.moves
    assert np.array_equal(a.imperfections.armature, b.imperfections.armature) and a.m_crit == b.m_crit
    assert not np.array_equal(a.move_set.start, c.move_set.start)
    assert 2 <= len(a.move_set.moves) <= 3
    # every target inside the ranges by the margin, wrist steps small, joints 0–2 large
    arm = B.load_arm("so101")
    lim = arm.joint_limits
    p = np.array([m["position"] for m in a.move_set.moves])
    assert np.all(p >= lim[:, 0] + B.RANGE_MARGIN - 1e-12) and np.all(p <= lim[:, 1] - B.RANGE_MARGIN + 1e-12)
    steps = np.abs(np.diff(np.vstack([a.move_set.start, p]), axis=0))
    assert np.all(steps[:, :3] <= 0.8 + 1e-12) and np.all(steps[:, 3:] <= 0.2 + 1e-12)
    contenders = {"default": {}, "paper": {"replan_latency": 0.02}}
    one = B.run_case(B.Case("so101", "single", 0, 0.5, 11), contenders)
    two = B.run_case(B.Case("so101", "single", 0, 0.5, 11), contenders)
    assert [r["contender"] for r in one] == ["default", "paper"]
    assert [{k: (str(v) if isinstance(v, float) else v) for k, v in r.items()} for r in one] == \
           [{k: (str(v) if isinstance(v, float) else v) for k, v in r.items()} for r in two]
    with pytest.raises(armctl.ModelError) as e:
        B.grid(["puma"], [0.0], ["single"], 1, 0)
    assert e.value.setting == "arm"
    with pytest.raises(armctl.PlanError) as e:
        B.grid(["so101"], [0.0], ["zigzag"], 1, 0)
    assert e.value.setting == "kinds"


@needs_robots
def test_the_script_prints_a_table():
    # Catches the script failing to parse its flags, to run a point or to print its table and
    # the machine it ran on.
    done = subprocess.run(
        [sys.executable, str(REPO / "bench" / "arms_mujoco.py"), "--quick", "--arms", "so101", "--lambdas", "0",
         "--kinds", "single", "--moves", "1", "--contenders", "default", "--jobs", "1"],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "CPUs" in out and "mujoco" in out
    assert "| arm | λ | runs | completed % |" in out
    assert "| so101 | 0 | 1 |" in out
    assert "1 runs in" in out


def user_path(name, seed=0):
    """A new user's first run: the URDF, MuJoCo with what the URDF does not say and a payload of
    half m_crit the controller is not told of, the controller as it comes, joints 0–2 by +0.3 rad."""
    arm = armctl.Arm.from_urdf(B.urdf_path(name), tip_link=B.ARMS[name].tip_link)
    imp = B.draw_imperfections(arm, np.random.default_rng(seed))
    lim = arm.joint_limits
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], -math.pi) + B.RANGE_MARGIN
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], math.pi) - B.RANGE_MARGIN
    start = B.reference_pose(arm)
    start[:3] = np.clip(start[:3], lo[:3], hi[:3] - 0.3)
    target = start.copy()
    target[:3] += 0.3
    moves = [{"position": target}]
    plans = B.nominal_plans(arm, start, moves)
    pt = B.plan_torques(arm, imp, plans)
    mass = min(0.5 * B.critical_mass(pt), B.HOLD_SHARE * B.holding_mass(pt))
    oracle = B.time_scale(pt, mass) * plans[0].duration
    model, data = amj.load(arm, B.point_payload(mass), q0=start)
    B.apply_imperfections(model, imp)
    data = mujoco.MjData(model)
    data.qpos[:] = start
    mujoco.mj_forward(model, data)
    ctl = armctl.Controller(arm)
    log = amj.drive(model, data, ctl, moves, duration=1.0 + 4.0 * oracle, velocity_noise=0.05, seed=seed,
                    noise_floor=1e-3, encoder_resolution=2 * math.pi / 2**16)
    return armctl.evaluate(log, target, start=start), log


@needs_robots
@pytest.mark.xfail(strict=False, reason="the controller's defaults do not yet carry a published arm with unmodelled armature, friction and payload")
@pytest.mark.parametrize("name", list(B.ARMS))
def test_a_new_users_first_move_completes(name):
    # Catches a controller whose defaults, built from a published URDF alone, cannot move the
    # arm 0.3 rad on joints 0–2 with the joint terms the URDF leaves out and half its m_crit.
    o, log = user_path(name)
    kinds = [e.kind for e in log.events]
    assert "fault" not in kinds, [e for e in log.events if e["kind"] == "fault"][:1]
    assert o.completed, o


def case_run(arm, lam, kind, index, settings=None):
    """One benchmark case run by a controller with `settings` (the defaults where None): its
    row and its log."""
    logs = []
    drive = B.amj.drive

    def keep(*a, **k):
        log = drive(*a, **k)
        logs.append(log)
        return log

    B.amj.drive = keep
    try:
        rows = B.run_case(B.Case(arm, kind, index, lam, 20261214), {"x": settings or {}})
    finally:
        B.amj.drive = drive
    return rows[0], logs[0]


def replan_faults(arm, lam, kind, index):
    """The `replan_failed` faults of the default controller on one benchmark case, with the
    planner's error kind."""
    _, log = case_run(arm, lam, kind, index)
    return [(e.message, e.plan_error_kind) for e in log.events if e.kind == "fault" and e.cause == "replan_failed"]


def hold_reversals(log, limit):
    """Sign reversals of commands beyond 30 % of the torque limit (N·m) over the run's last
    0.5 s, per joint: a hold that chatters between the limits."""
    tail = np.asarray(log.command)[-500:]
    return ((np.diff(np.sign(tail), axis=0) != 0) & (np.abs(tail[1:]) > 0.3 * np.asarray(limit))).sum(axis=0)


def triple_pole_gains(name):
    """The torque-scaled gains as a plain triple pole on each joint's zero-pose inertia (no
    payload bound on the integral), N·m/rad, N·m/(rad·s), N·m·s/rad."""
    arm = B.load_arm(name)
    lo, hi = B._ranges(arm)
    q = np.clip(np.zeros(arm.dof), lo, hi)
    j = np.diag(np.asarray(arm.mass_matrix(q)))
    w = np.clip(np.sqrt(B.torque_limits(arm) / (3 * j * 0.1)), 25.0, 150.0)
    return [(3 * a * x * x, a * x**3, 3 * a * x) for a, x in zip(j, w)]


def hold_swing(log, target):
    """The largest position error (rad) of any joint over the run's last 0.3 s."""
    q = np.asarray(log.link_position)[-300:]
    return float(np.abs(q - np.asarray(target)).max())


@needs_robots
@pytest.mark.parametrize("case", [("kinova", 0.9, "single", 7), ("kinova", 1.5, "single", 2), ("kinova", 2.5, "single", 2)])
def test_an_unknown_payload_on_a_light_wrist_does_not_make_the_hold_swing(case):
    # Catches an integral gain left at the triple pole where a payload the controller was not
    # told of makes the joint's inertia more than nine times its own (Routh: K_d·K_p > J·K_i):
    # the Kinova's hold then swings by tens of milliradians on joints 0–4 (joint 4 at its
    # 20 N·m limit) until the run ends. The same case with the plain triple pole still swings
    # where every error is integrated while holding (the closing horizon off: with it, that
    # integral no longer grows while the joint swings back towards the target, and the swing
    # dies down too), so the measure can see it.
    row, log = case_run(*case)
    target = B.prepare(B.Case(case[0], case[2], case[3], case[1], 20261214)).move_set.target
    assert row["completed"], row
    assert hold_swing(log, target) < 1e-3
    _, plain = case_run(*case, settings={"gains": triple_pole_gains(case[0]), "integral_closing_horizon": 0.0})
    assert hold_swing(plain, target) > 1e-2


@needs_robots
@pytest.mark.parametrize("case", [("panda", 0.0, "single", 3), ("panda", 0.5, "single", 5), ("panda", 0.9, "chained", 2)])
def test_the_panda_hold_does_not_chatter_at_the_torque_limits(case):
    # Catches a D term whose velocity estimate lags too much for the loop it closes: at 150 rad/s
    # the Panda's joints 0 and 2 (near-parallel axes at these poses) hold in a 50 Hz limit cycle
    # between ±87 N·m, 3 mrad either side of the target, and the move never settles (24 of the
    # 27 Panda runs that ended unsettled in the benchmark). The same case with the old bandwidth
    # shows the limit cycle, so the measure can see it.
    limit = B.torque_limits(B.load_arm("panda"))
    row, log = case_run(*case)
    assert hold_reversals(log, limit).sum() == 0, hold_reversals(log, limit)
    assert row["completed"], row
    _, slow = case_run(*case, settings={"observer": {"velocity_bandwidth": 150.0}})
    assert hold_reversals(slow, limit).sum() > 10, hold_reversals(slow, limit)


@needs_robots
@pytest.mark.parametrize("case", [("so101", 1.5, "chained", 2), ("ur10", 1.5, "chained", 7)])
def test_a_replan_from_an_overshot_state_is_not_refused_as_illogical(case):
    # Catches a replan held to the caller's rule against illogical calls: from the measured state
    # a joint that overshot a chained move's waypoint has its distance against the final
    # velocity, and the replan faulted the move ("replanning move 0: joint 1: illogical call").
    assert not [f for f in replan_faults(*case) if f[1] == "illogical"]


@needs_robots
@pytest.mark.parametrize("case", [("z1", 1.5, "single", 0), ("z1", 1.5, "single", 2), ("panda", 1.5, "single", 2)])
def test_a_replan_with_eased_limits_that_would_leave_the_range_takes_the_joints_own(case):
    # Catches a replan that faults because the eased acceleration would brake the joint past its
    # range ("the motion reaches position 2.86, beyond the bound 0") where its own limit stops it
    # within: the joint gets its limits back.
    assert not [f for f in replan_faults(*case) if f[1] == "out_of_reach"]
