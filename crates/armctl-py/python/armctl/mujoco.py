"""The MuJoCo bridge: an armctl arm as a MuJoCo model, and armctl's controller driving it.

* :func:`to_mjcf` writes any :class:`armctl.Arm` as MJCF (MuJoCo's XML): bodies with the links'
  mass properties, hinge and slide joints with the drives' viscous friction (``damping``), rotor
  inertia (``armature``) and Coulomb friction (``frictionloss``), torque motors limited to the
  stall torques, the joint ranges, the arm's gravity, and a payload at the flange.
* :func:`load` compiles it into a ``(mujoco.MjModel, mujoco.MjData)`` pair, optionally at a
  start configuration.
* :func:`drive` runs an :class:`armctl.Controller` against a MuJoCo model tick by tick, as
  :func:`armctl.simulate` runs it against armctl's own plant (a noisy tachometer, an encoder
  of finite resolution), and returns the same :class:`armctl.Log`.

SI units throughout: m, rad, kg, kg·m², N·m, s.

MuJoCo (``pip install mujoco``) is needed by :func:`load` and :func:`drive` only, and is
imported when they are called; :func:`to_mjcf` needs nothing but armctl.
"""

import math
import numbers
from collections.abc import Iterable
from typing import Any, Optional, Union

import numpy as np

from armctl import _native
from armctl._native import Arm, ControlError, Controller, Error, ExternalRun, Log, ModelError, SimError

# a payload: a bare mass (kg), or (mass kg, centre of mass (3,) m, inertia (6,) or (3, 3) kg·m²)
Payload = Union[float, tuple[float, Any, Any], None]

__all__ = ["to_mjcf", "load", "drive"]


def _mujoco() -> Any:
    try:
        import mujoco  # type: ignore[import-untyped]
    except ImportError as e:  # pragma: no cover - exercised only without mujoco installed
        raise ImportError(
            "armctl.mujoco.load and armctl.mujoco.drive need MuJoCo: pip install mujoco "
            "(armctl.mujoco.to_mjcf works without it)"
        ) from e
    return mujoco


def _error(cls: type[Error], msg: str, setting: Optional[str] = None, joint: Optional[int] = None) -> Error:
    e = cls(msg)
    e.setting = setting
    e.joint = joint
    return e


def to_mjcf(arm: Arm, payload: Payload = None, *, repair_inertia: bool = False, timestep: float = 1e-3) -> str:
    """The MJCF document (a ``str``) of ``arm``: see the Rust docs of ``armctl::arm::mjcf``.

    * One body per joint (``link1`` … ``linkN``), placed where the arm's joint frames are, with
      the link's mass (kg), centre of mass (m) and principal moments of inertia (kg·m²) in the
      joint's moving frame; a ``flange`` site; joints named as the arm's, ``hinge`` (revolute) or
      ``slide`` (prismatic), with ``range`` the position limits (rad, m), ``damping`` the
      viscous friction at the joint B·G² (N·m·s/rad), ``armature`` the rotor inertia at the
      joint J_m·G² (kg·m²) and ``frictionloss`` the mean Coulomb friction at the joint (N·m);
      one torque ``motor`` per joint (named as the joint) limited to ± the stall torque (N·m);
      the arm's gravity (m/s²); ``timestep`` (s).
    * ``payload``: the load at the flange, ``(mass kg, (cx, cy, cz) m, inertia)`` in the flange
      frame with the inertia about the centre of mass as ``(Ixx, Iyy, Izz, Ixy, Iyz, Ixz)`` or a
      3×3 matrix (kg·m²), or a bare mass (kg, a point at the flange): a body ``payload`` welded
      to the last link. ``None`` writes the arm's own payload (``arm.set_payload``), if any.
    * A link MuJoCo would refuse (massless, or with principal moments breaking A + B ≥ C, as in
      Corke's PUMA 560 and Stanford tables) is changed only where its joint-space dynamics stay
      the same, and a comment in the MJCF says how; where no equivalent body exists,
      ``ModelError`` (``.joint`` names it) unless ``repair_inertia=True``, which raises its
      smallest principal moment just enough (changing the arm's dynamics; see :func:`load` for
      a model with the table's own numbers).

    Raises ``ModelError`` (``.setting`` = "payload" for a bad payload, "timestep" for a bad
    timestep).
    """
    return _native.to_mjcf(arm, payload, repair_inertia=repair_inertia, timestep=timestep)


def _payload_inertia(payload: Payload) -> Optional[tuple[float, Any, Any]]:
    """The payload as (mass kg, com (3,) m, inertia (3, 3) kg·m²), or None."""
    if payload is None:
        return None
    if isinstance(payload, numbers.Real) and not isinstance(payload, bool):
        return float(payload), np.zeros(3), np.zeros((3, 3))
    p: Any = payload
    mass, com = float(p[0]), np.asarray(p[1], dtype=float)
    i: Any = np.asarray(p[2], dtype=float) if len(p) > 2 else np.zeros(6)
    if i.shape == (6,):
        ixx, iyy, izz, ixy, iyz, ixz = i
        i = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return mass, com, i


def load(arm: Arm, payload: Payload = None, *, q0: Any = None, inertia: str = "exact", timestep: float = 1e-3) -> tuple[Any, Any]:
    """The arm as a compiled MuJoCo model: ``(mujoco.MjModel, mujoco.MjData)``, the data at
    ``q0`` (rad, m; default zeros) at rest, forward kinematics done.

    ``payload`` and ``timestep`` (s) as :func:`to_mjcf`. ``inertia`` says what to do with a
    link (or payload) whose inertia MuJoCo's compiler refuses and no equivalent body replaces
    (a table's principal moments breaking A + B ≥ C on a link that turns about several axes):

    * ``"exact"`` (default): compile it repaired (``repair_inertia=True``), then put the
      table's own principal moments back into the compiled model (``model.body_inertia``),
      which MuJoCo's dynamics take though its compiler does not: the model then has armctl's
      dynamics exactly (the repaired body's principal axes are the table's);
    * ``"repair"``: keep the repaired, physical inertia (the arm's dynamics change);
    * ``"refuse"``: raise ``ModelError`` as :func:`to_mjcf` does.

    Raises ``ModelError`` for a bad payload, option or inertia, ``ImportError`` without MuJoCo.
    """
    mujoco = _mujoco()
    if inertia not in ("exact", "repair", "refuse"):
        raise _error(ModelError, f'inertia must be "exact", "repair" or "refuse", not {inertia!r}', setting="inertia")
    xml = to_mjcf(arm, payload, repair_inertia=inertia != "refuse", timestep=timestep)
    model = mujoco.MjModel.from_xml_string(xml)
    if inertia == "exact":
        bodies = [(f"link{k + 1}", *arm.link_inertias()[k]) for k in range(arm.dof)]
        load_ = _payload_inertia(payload)
        if load_ is None:
            load_ = arm.payload()
        bodies.append(("payload", *load_))
        changed = False
        for name, _mass, _com, table in bodies:
            b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            if b < 0:
                continue
            r: Any = np.zeros(9)
            mujoco.mju_quat2Mat(r, model.body_iquat[b])
            r = r.reshape(3, 3)
            d = r.T @ np.asarray(table, dtype=float) @ r
            scale = max(np.abs(d).max(), 1e-300)
            off = np.abs(d - np.diag(np.diag(d))).max()
            # Where the written body has the table's principal axes, the table's moments go back
            # in; elsewhere the body was replaced by an equivalent one (the same joint-space
            # dynamics, see to_mjcf) and is left as written.
            if off <= 1e-12 * scale and np.abs(np.diag(d) - model.body_inertia[b]).max() > 1e-12 * scale:
                model.body_inertia[b] = np.diag(d)
                changed = True
        if changed:
            data = mujoco.MjData(model)
            mujoco.mj_setConst(model, data)
    data = mujoco.MjData(model)
    if q0 is not None:
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (arm.dof,):
            raise _error(ModelError, f"q0 has shape {q0.shape}, the arm has {arm.dof} joints", setting="q0")
        data.qpos[:] = q0
    mujoco.mj_forward(model, data)
    return model, data


def _joint_map(mujoco: Any, model: Any, n: int) -> tuple[Any, Any, Any, Any]:
    """qpos and qvel indices, actuator indices and gears of the model's joints, in order."""
    if model.njnt != n:
        raise _error(ControlError, f"the MuJoCo model has {model.njnt} joints, the controller {n}", setting="model")
    hinge, slide = int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)
    qadr: list[int] = []
    dadr: list[int] = []
    act: list[int] = []
    gear: list[float] = []
    for j in range(n):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"#{j}"
        if int(model.jnt_type[j]) not in (hinge, slide):
            raise _error(ControlError, f"joint {j} ({name}) of the MuJoCo model is neither a hinge nor a slide", setting="model", joint=j)
        mine = [
            a
            for a in range(model.nu)
            if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) and model.actuator_trnid[a, 0] == j
        ]
        if len(mine) != 1:
            raise _error(ControlError, f"joint {j} ({name}) has {len(mine)} actuators in the MuJoCo model; drive needs one torque motor per joint", setting="model", joint=j)
        a = mine[0]
        motor = (
            int(model.actuator_dyntype[a]) == int(mujoco.mjtDyn.mjDYN_NONE)
            and int(model.actuator_gaintype[a]) == int(mujoco.mjtGain.mjGAIN_FIXED)
            and int(model.actuator_biastype[a]) == int(mujoco.mjtBias.mjBIAS_NONE)
            and model.actuator_gainprm[a, 0] == 1.0
            and model.actuator_gear[a, 0] != 0.0
        )
        if not motor:
            raise _error(ControlError, f"the actuator of joint {j} ({name}) is not a torque motor (<motor>, unit gain, no bias, no dynamics)", setting="model", joint=j)
        qadr.append(model.jnt_qposadr[j])
        dadr.append(model.jnt_dofadr[j])
        act.append(a)
        gear.append(model.actuator_gear[a, 0])
    return np.array(qadr), np.array(dadr), np.array(act), np.array(gear)


def drive(model: Any, data: Any, controller: Controller, moves: Iterable[Any], duration: Optional[float] = None, velocity_noise: float = 0.0, seed: int = 0, *, noise_floor: float = 0.0, encoder_resolution: float = 0.0) -> Log:
    """Run ``controller`` (an :class:`armctl.Controller`) against the MuJoCo model ``model`` /
    ``data`` from the state ``data`` holds, as :func:`armctl.simulate` runs it against armctl's
    plant, and return the run as the same :class:`armctl.Log`.

    Each controller period ``controller.dt`` (s), at MuJoCo's time ``t = data.time`` (s): the
    joints' ``data.qpos`` (rad, m) and ``data.qvel`` (rad/s, m/s) are read, the velocity with
    the tachometer noise of armctl's plant added, ``v + σ·N(0, 1)`` with ``σ = max(noise_floor,
    velocity_noise·|v|)`` (``velocity_noise`` a fraction of the speed, 0.2 = the paper's 20 %;
    ``noise_floor`` rad/s), drawn from ``numpy.random.default_rng(seed)``; the controller's own
    ``update`` turns the reading into torques (N·m), which go to ``data.ctrl`` (divided by each
    motor's gear); and MuJoCo steps ``controller.dt / model.opt.timestep`` times (a whole
    number: 1 for the MJCF of :func:`to_mjcf`). Positions are read through an encoder of
    ``encoder_resolution`` rad (m for a slide joint) per count: each reading is the true
    position rounded to the nearest whole number of counts, ``r·round(q / r)``; 0 (default)
    reads them exactly.

    ``moves`` and ``duration`` as :func:`armctl.simulate` takes them: moves as dicts
    ``{"position": rad, "velocity": rad/s or None, "at": s of MuJoCo time}`` or tuples;
    ``duration=None`` runs until every move has been given and held for 0.3 s (the controller
    holding, or in fault), at most 30 s; a number runs that long (s).

    The log's true state is MuJoCo's: ``link_position``, ``link_velocity`` (and the motor
    fields, equal to them: MuJoCo has no gear train), ``drive_torque`` = ``data.qfrc_actuator``
    over the last step (N·m); its ``sensor_side`` is "link". The controller's events of the run
    are in ``log.events`` and ``controller.events``.

    The model needs one hinge or slide joint per controller joint (in order) and one torque
    motor on each (``ControlError`` naming the joint otherwise); ``SimError`` for a timestep that
    does not divide the period, a bad noise level, encoder resolution or duration (``.setting``
    names it), or a MuJoCo state that is no longer finite; ``PlanError`` for a move the planner
    refuses.
    """
    mujoco = _mujoco()
    n = controller.dof
    qadr, dadr, act, gear = _joint_map(mujoco, model, n)
    dt = controller.dt
    h = float(model.opt.timestep)
    substeps = round(dt / h) if h > 0 else 0
    if substeps < 1 or abs(substeps * h - dt) > 1e-9 * dt:
        raise _error(SimError, f"MuJoCo's timestep {h} s does not divide the controller's period {dt} s", setting="timestep")
    for name, v in (("velocity_noise", velocity_noise), ("noise_floor", noise_floor), ("encoder_resolution", encoder_resolution)):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(float(v)) and float(v) >= 0):
            raise _error(SimError, f"{name} = {v!r} is invalid: must be finite and non-negative", setting=name)
    noisy = velocity_noise > 0 or noise_floor > 0
    resolution = float(encoder_resolution)
    rng = np.random.default_rng(seed)
    run = ExternalRun(controller, moves, duration, "link")
    drive_torque = data.qfrc_actuator[dadr].copy()
    while not run.finished:
        t = data.time
        q = data.qpos[qadr].copy()
        qd = data.qvel[dadr].copy()
        reading = resolution * np.rint(q / resolution) if resolution > 0 else q
        if noisy:
            sigma = np.maximum(noise_floor, velocity_noise * np.abs(qd))
            v = qd + sigma * rng.standard_normal(n)
        else:
            v = qd
        tau = run.tick(t, reading, v, q, qd, drive_torque)
        data.ctrl[act] = tau / gear
        for _ in range(substeps):
            mujoco.mj_step(model, data)
        drive_torque = data.qfrc_actuator[dadr].copy()
        if not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
            raise _error(SimError, f"the MuJoCo state is no longer finite after t = {t} s")
    return run.log()
