"""The benchmark on independent arms in MuJoCo: five published arms, with what their URDFs do
not say drawn per seed, carrying payloads the controller is not told of over moves drawn across
their workspaces, each run judged against the oracle (the best uniform slow-down of the nominal
plan the true arm can follow). ``bench/arms_mujoco.py`` runs the grid and prints the tables;
this module is its harness, importable so that the tests check the very code the script runs.

SI units throughout: rad, rad/s, rad/s², N·m, N·m·s/rad, kg, kg·m², m, s.

**Arms** (:data:`ARMS`): the URDFs of example-robot-data (``pip install example-robot-data``;
:func:`robots_dir` finds them), loaded with :meth:`armctl.Arm.from_urdf` for the chain from
the root to a named tip link, so that a gripper is locked and lumped into the last link:

* ``panda``: Franka Emika Panda, 7 joints, tip ``panda_hand`` (the fingers locked);
* ``ur10``: Universal Robots UR10, 6 joints, tip ``tool0``;
* ``kinova``: Kinova Jaco 2 (j2s6s200), 6 joints, tip ``j2s6s200_end_effector`` (joints 1, 4
  and 6 continuous: their range is taken as ±π rad where one is needed);
* ``z1``: Unitree Z1, 6 joints, tip ``gripperStator`` (the gripper joint locked);
* ``so101``: SO-101, 5 joints, tip ``gripper_frame_link`` (the gripper joint locked).

The torque limits are the URDFs' ``<limit effort>``: the drives of :meth:`Arm.from_urdf` have
them as stall torques and :func:`armctl.mujoco.to_mjcf` writes them as the motors'
``forcerange`` and ``ctrlrange``.

**What the controller is not told** (:func:`draw_imperfections`, drawn per arm and move set,
the same for every payload and every contender), set in the compiled MuJoCo model in place of
the URDF's own ``<dynamics>`` (the controller's model keeps the URDF's):

* armature (rotor inertia seen at the joint), kg·m²: ``u·M_jj(q_ref)``, the mass matrix's
  diagonal (the inertia of everything beyond joint j about its axis) at ``q_ref``, the middle
  of the joints' ranges, with ``u`` log-uniform in [0.1, 0.5] for joints 0–2 (large geared
  joints, whose load dominates) and in [0.5, 3] for the wrist joints 3… (several times the
  wrist links' own inertia, as small links behind geared motors have);
* viscous damping (``dof_damping``), N·m·s/rad: ``u·τ_max/v_max`` with ``u`` uniform in
  [0.01, 0.05] (1–5 % of the effort limit at the velocity limit);
* Coulomb friction (``dof_frictionloss``), N·m: ``u·τ_max`` with ``u`` uniform in [0.01, 0.05];
* a payload: a point mass at the flange with the inertia of a small solid, 4e-4 kg·m² per kg
  about each axis (the built-in benchmark's unit of load), written into the MuJoCo model by
  :func:`armctl.mujoco.load`.

Sensors (:class:`Sensors`): the tachometer reads ``v + σ·N(0, 1)``, ``σ = max(noise_floor,
velocity_noise·|v|)`` (default 5 % of the speed, floor 1e-3 rad/s), the encoder rounds the
position to whole counts (default 2¹⁶ counts per revolution; :func:`armctl.mujoco.drive`'s
``encoder_resolution``).

**Moves** (:func:`draw_move_set`): per set, one sign per joint (moves with and against
gravity), per leg a step of 0.3–0.8 rad on joints 0–2 and 0.05–0.2 rad on the wrist joints, in
that sign (the steps of a joint shrunk where its range cannot hold them all); 1 leg ("single") or 2–3 legs ("chained"), the intermediate targets passed at a third
of the velocity limit on joints 0–2 and at rest on the wrist; the start pose drawn so that every
target lies inside the joint ranges by :data:`RANGE_MARGIN`. A set is drawn again until every
nominal plan stays inside the ranges and the true arm, unloaded, can follow them as planned
(``m_crit > 0``: λ then means something), as the built-in benchmark keeps only sets whose
payloads it can scale.

**Payload**: λ = m/m_crit per arm and move set, as the built-in benchmark has it: ``m_crit``
(:func:`critical_mass`) is the lightest payload for which some nominal plan needs more torque
than some joint's effort limit at some sample, the torque being the true arm's (payload, drawn
armature, damping and friction). The payload of a run is ``min(λ·m_crit, 0.9·m_hold)``, with
``m_hold`` (:func:`holding_mass`) the heaviest the arm can carry along the move at vanishing
speed (gravity plus Coulomb friction within effort at every sampled pose): every λ stays a load
the true arm can carry, so the oracle exists.

**Nominal plans** (:func:`nominal_plans`): what ``armctl.Controller(arm)`` with its defaults
plans after one ``update`` at the start, at rest: ``move_to`` of each leg in turn.

**The torque a plan needs** (:func:`plan_torques`): sampled every :data:`SAMPLE_PERIOD` s of
plan time and at the end, ``τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q) + a·q̈ + b·q̇ + f·sign(q̇)`` (at rest,
``f·sign(q̈)``), rigid-body terms from :meth:`Arm.inverse_dynamics` of the arm with and without
a 1 kg payload: the torque is affine in the payload's mass, so ``m_crit`` and ``m_hold`` are
exact, not bisected. Run ``k`` times slower, ``τ(k) = (M·q̈ + C·q̇ + a·q̈)/k² + b·q̇/k + g +
f·sign(q̇)``.

**Oracle** (:func:`time_scale`): the smallest ``k ≥ 1`` (to 1e-6 relative, by bisection after
doubling, as the built-in oracle) for which every sample of every leg, run ``k`` times slower,
is within the effort limits; the oracle's time is ``k`` times the plans' total duration.

**Metrics** (:func:`run_case`), judged on MuJoCo's true state by :func:`armctl.evaluate`:
completed (every joint within 1 mrad and 0.01 rad/s of the final target until the end, and no
fault), alarms (the supervisor's alarms, and the moves it aborted at one) and replans,
completion time ÷ oracle time, arrival spread (latest minus earliest time a joint entered
tolerance for good), overshoot (past the final target in the direction of travel), and the
largest per-tick command step of the ticks that neither switched the reference nor followed a
switch, as a fraction of that joint's torque limit; beside them ``arrived``, the controller's own
word (an ``arrival`` event of every joint for the last move, and no fault), which
:func:`summarise` counts where it differs from completed.

**Contenders** (:data:`CONTENDERS`): a name and the keyword settings given to
``armctl.Controller(arm, **settings)``; add one by adding an entry.
"""

from __future__ import annotations

import dataclasses
import datetime
import importlib.metadata
import math
import os
import pathlib
import platform
import site
import statistics
import sys
import zlib
from collections.abc import Mapping, Sequence
from typing import Any, Optional

import numpy as np

from armctl import _native
from armctl import mujoco as amj
from armctl._native import Arm, ControlError, Controller, Error, FileError, ModelError, PlanError, SimError, Trajectory

__all__ = [
    "ARMS",
    "CONTENDERS",
    "LAMBDAS",
    "KINDS",
    "ArmSpec",
    "Imperfections",
    "Sensors",
    "MoveSet",
    "PlanTorques",
    "Case",
    "robots_dir",
    "urdf_path",
    "load_arm",
    "torque_limits",
    "velocity_limits",
    "reference_pose",
    "draw_imperfections",
    "apply_imperfections",
    "build_model",
    "point_payload",
    "nominal_plans",
    "draw_move_set",
    "plan_torques",
    "critical_mass",
    "holding_mass",
    "time_scale",
    "case_rng",
    "noise_seed",
    "Prepared",
    "prepare",
    "run_case",
    "grid",
    "summarise",
    "format_table",
    "machine",
    "CSV_COLUMNS",
]


@dataclasses.dataclass(frozen=True)
class ArmSpec:
    """One arm of the benchmark: its URDF, a path under example-robot-data's ``robots`` folder,
    and the tip link of the chain (``None``: the URDF's single leaf)."""

    urdf: str
    tip_link: Optional[str]


#: The arms, by name.
ARMS: dict[str, ArmSpec] = {
    "panda": ArmSpec("panda_description/urdf/panda.urdf", "panda_hand"),
    "ur10": ArmSpec("ur_description/urdf/ur10_robot.urdf", "tool0"),
    "kinova": ArmSpec("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
    "z1": ArmSpec("z1_description/urdf/z1.urdf", "gripperStator"),
    "so101": ArmSpec("so_arm_description/urdf/so101.urdf", "gripper_frame_link"),
}

#: The contenders: a name and the keyword settings of ``armctl.Controller(arm, **settings)``.
#: ``default`` is the controller as it comes; ``paper`` the paper's gain structure (ratios
#: 5, 3/16, 8 on the tuned derivative gain) and its 20 ms of replanning;
#: ``gravity-ff`` adds the model's gravity to the servo's command; ``abort`` holds the arm
#: at an alarm instead of replanning; ``fixed-plan`` runs without the supervisor;
#: ``payload-ff`` feeds the identified payload forward.
CONTENDERS: dict[str, dict[str, Any]] = {
    # the default (the model-based scheme): model feed-forward, torque-scaled gains, the
    # observer, the feasibility supervisor
    "default": {},
    # the paper's scheme: a pure servo and the integrated-error supervisor with its 20 % easing
    "paper": {"scheme": "paper"},
    # the paper's servo and supervisor with the paper's own gain ratios and 20 ms replanning
    "paper-gains": {"scheme": "paper", "gains": "paper", "replan_latency": 0.02},
    "gravity-ff": {"scheme": "paper", "gravity_feedforward": True},
    "abort": {"scheme": "paper", "alarm_action": "abort"},
    # the default servo on the fixed plan, no supervisor
    "fixed-plan": {"supervisor": False},
    # the default with the identified payload added to the feed-forward
    "payload-ff": {"payload_feedforward": True},
    # the default with acceleration limits per move and per direction (gravity's help and
    # hindrance at the move's start, middle and target poses)
    "per-move": {"acceleration_defaults": "per_move"},
    # the default with the PID terms mapped to torques through the nominal mass matrix
    "coupled": {"coupled_feedback": True},
    # the default with every error integrated while holding (before the closing horizon)
    "no-closing": {"integral_closing_horizon": 0.0},
    # the default with the derivative loop's coupled modes held to 2.5 times the control rate
    "rate-limit": {"coupled_rate_limit": 2.5},
}

#: The payloads, λ = m/m_crit (dimensionless).
LAMBDAS: tuple[float, ...] = (0.0, 0.5, 0.9, 1.5, 2.5)

#: The kinds of move set: one leg, or 2–3 legs chained.
KINDS: tuple[str, ...] = ("single", "chained")

#: How far inside the joint ranges every target lies, rad.
RANGE_MARGIN: float = 0.15

#: The plan-time spacing of the samples of the torque a plan needs, s.
SAMPLE_PERIOD: float = 1e-3

#: The payload's inertia per kg about each axis through its centre, kg·m²/kg.
PAYLOAD_INERTIA_PER_KG: float = 4e-4

#: The share of ``m_hold`` a run's payload is capped at (dimensionless).
HOLD_SHARE: float = 0.9

#: The range a continuous joint is taken to have where one is needed, rad.
CONTINUOUS_RANGE: tuple[float, float] = (-math.pi, math.pi)

_ROBOTS_SUBDIR = ("share", "example-robot-data", "robots")


def _error(cls: type[Error], msg: str, setting: Optional[str] = None, joint: Optional[int] = None) -> Error:
    e = cls(msg)
    e.setting = setting
    e.joint = joint
    return e


# ---------------------------------------------------------------------------------------------
# arms


def robots_dir() -> pathlib.Path:
    """The ``robots`` folder of example-robot-data: ``$EXAMPLE_ROBOT_DATA_MODEL_DIR`` if set,
    else where the ``example-robot-data`` distribution installed it (the PyPI package puts it
    under ``cmeel.prefix/share/example-robot-data/robots`` in site-packages), else any
    site-packages folder on the path, else ``/opt/openrobots`` (the robotpkg install).

    Raises ``FileError`` (an ``OSError``) naming the places looked in when none holds it.
    """
    candidates: list[pathlib.Path] = []
    env = os.environ.get("EXAMPLE_ROBOT_DATA_MODEL_DIR")
    if env:
        candidates.append(pathlib.Path(env))
    try:
        dist = importlib.metadata.distribution("example-robot-data")
        candidates.append(pathlib.Path(str(dist.locate_file(pathlib.Path("cmeel.prefix", *_ROBOTS_SUBDIR)))))
    except importlib.metadata.PackageNotFoundError:
        pass
    roots: list[str] = []
    try:
        roots += site.getsitepackages()
    except AttributeError:  # pragma: no cover - some virtualenv layouts lack it
        pass
    roots.append(site.getusersitepackages())
    roots += [p for p in sys.path if p]
    candidates += [pathlib.Path(r, "cmeel.prefix", *_ROBOTS_SUBDIR) for r in roots]
    candidates.append(pathlib.Path("/opt/openrobots", *_ROBOTS_SUBDIR))
    for c in candidates:
        if c.is_dir() and any((c / ARMS[a].urdf).is_file() for a in ARMS):
            return c
    looked = ", ".join(dict.fromkeys(str(c) for c in candidates))
    raise FileError(2, f"example-robot-data's robot descriptions were not found (pip install example-robot-data==6.0.0); looked in {looked}", looked)


def urdf_path(name: str) -> pathlib.Path:
    """The URDF file of the arm ``name`` (a key of :data:`ARMS`); ``ModelError`` (``.setting`` =
    "arm") for another name, ``FileError`` where the file is missing."""
    spec = _spec(name)
    path = robots_dir() / spec.urdf
    if not path.is_file():
        raise FileError(2, f"the URDF of {name} is missing", str(path))
    return path


def _spec(name: str) -> ArmSpec:
    if name not in ARMS:
        raise _error(ModelError, f"unknown arm {name!r}; the benchmark's arms are {', '.join(ARMS)}", setting="arm")
    return ARMS[name]


def load_arm(name: str) -> Arm:
    """The arm ``name`` as :meth:`armctl.Arm.from_urdf` loads it, tip link as in :data:`ARMS`."""
    return Arm.from_urdf(urdf_path(name), tip_link=_spec(name).tip_link)


def torque_limits(arm: Arm) -> np.ndarray:
    """Each drive's torque limit, N·m (the URDF's effort): ``(dof,)``."""
    return np.array([j.max_torque for j in _native.Plant(arm).describe().joints], dtype=float)


def velocity_limits(arm: Arm) -> np.ndarray:
    """The velocity limits the controller takes by default, rad/s (the URDF's): ``(dof,)``."""
    return np.asarray(Controller(arm).max_velocity, dtype=float)


def _ranges(arm: Arm) -> tuple[np.ndarray, np.ndarray]:
    lim = arm.joint_limits
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], CONTINUOUS_RANGE[0])
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], CONTINUOUS_RANGE[1])
    return lo, hi


def reference_pose(arm: Arm) -> np.ndarray:
    """The middle of each joint's range, rad (a continuous joint's: 0): the pose the armature
    is scaled at."""
    lo, hi = _ranges(arm)
    mid: np.ndarray = 0.5 * (lo + hi)
    return mid


# ---------------------------------------------------------------------------------------------
# what the controller is not told


@dataclasses.dataclass(frozen=True)
class Imperfections:
    """The true arm's joint terms the controller is not told of, one entry per joint:
    ``armature`` kg·m², ``damping`` N·m·s/rad, ``frictionloss`` N·m."""

    armature: np.ndarray
    damping: np.ndarray
    frictionloss: np.ndarray

    @staticmethod
    def none(dof: int) -> "Imperfections":
        """No armature, damping or friction on ``dof`` joints."""
        z = np.zeros(dof)
        return Imperfections(z, z.copy(), z.copy())


#: Armature factor ranges (log-uniform, times M_jj): joints 0–2, then the wrist joints.
ARMATURE_FACTORS: tuple[tuple[float, float], tuple[float, float]] = ((0.1, 0.5), (0.5, 3.0))
#: Damping: a uniform fraction of τ_max/v_max (N·m·s/rad).
DAMPING_FRACTION: tuple[float, float] = (0.01, 0.05)
#: Coulomb friction: a uniform fraction of τ_max (N·m).
FRICTION_FRACTION: tuple[float, float] = (0.01, 0.05)


def draw_imperfections(arm: Arm, rng: np.random.Generator) -> Imperfections:
    """Draw armature (kg·m²), damping (N·m·s/rad) and Coulomb friction (N·m) for ``arm`` from
    ``rng``, as the module's docstring says. ``ModelError`` for a joint without a finite torque
    or velocity limit (the draw is scaled by them)."""
    n = arm.dof
    tmax = torque_limits(arm)
    vmax = velocity_limits(arm)
    for j in range(n):
        if not (math.isfinite(tmax[j]) and math.isfinite(vmax[j])):
            raise _error(ModelError, f"joint {j} has no finite effort or velocity limit; the benchmark scales its draws by them", setting="arm", joint=j)
    mjj = np.diag(arm.mass_matrix(reference_pose(arm))).copy()
    lo = np.array([ARMATURE_FACTORS[0 if j < 3 else 1][0] for j in range(n)])
    hi = np.array([ARMATURE_FACTORS[0 if j < 3 else 1][1] for j in range(n)])
    armature = mjj * np.exp(rng.uniform(np.log(lo), np.log(hi)))
    damping = rng.uniform(*DAMPING_FRACTION, n) * tmax / vmax
    friction = rng.uniform(*FRICTION_FRACTION, n) * tmax
    return Imperfections(armature, damping, friction)


def apply_imperfections(model: Any, imperfections: Imperfections) -> None:
    """Set ``imperfections`` in the compiled MuJoCo model (``dof_armature``, ``dof_damping``,
    ``dof_frictionloss`` of the arm's joints, in order), replacing what was there, and let
    MuJoCo recompute what it derives from them."""
    import mujoco

    n = len(imperfections.armature)
    if model.njnt != n:
        raise _error(ModelError, f"the MuJoCo model has {model.njnt} joints, the draw {n}", setting="model")
    for name in ("armature", "damping", "frictionloss"):
        v = np.asarray(getattr(imperfections, name), dtype=float)
        if v.shape != (n,) or not np.all(np.isfinite(v) & (v >= 0)):
            raise _error(ModelError, f"{name} must be {n} finite, non-negative values, not {v}", setting=name)
    dofs = model.jnt_dofadr[:n]
    model.dof_armature[dofs] = imperfections.armature
    model.dof_damping[dofs] = imperfections.damping
    model.dof_frictionloss[dofs] = imperfections.frictionloss
    mujoco.mj_setConst(model, mujoco.MjData(model))


def point_payload(mass: float) -> Optional[tuple[float, tuple[float, float, float], tuple[float, ...]]]:
    """The benchmark's payload of ``mass`` kg at the flange (inertia
    :data:`PAYLOAD_INERTIA_PER_KG` per kg about each axis), as :func:`armctl.mujoco.load` takes
    it; ``None`` for no mass."""
    if mass <= 0:
        return None
    i = PAYLOAD_INERTIA_PER_KG * mass
    return (float(mass), (0.0, 0.0, 0.0), (i, i, i, 0.0, 0.0, 0.0))


def build_model(arm: Arm, imperfections: Imperfections, payload_mass: float, q0: Any) -> tuple[Any, Any]:
    """The true arm in MuJoCo: ``armctl.mujoco.load(arm, payload)`` with the point payload of
    ``payload_mass`` kg, the imperfections set, at ``q0`` (rad) at rest."""
    import mujoco

    model, data = amj.load(arm, point_payload(payload_mass), q0=q0)
    apply_imperfections(model, imperfections)
    data = mujoco.MjData(model)
    data.qpos[:] = np.asarray(q0, dtype=float)
    mujoco.mj_forward(model, data)
    return model, data


# ---------------------------------------------------------------------------------------------
# moves and plans


@dataclasses.dataclass(frozen=True)
class MoveSet:
    """A start pose (rad) and the moves from it: ``moves`` as :func:`armctl.mujoco.drive` takes
    them (``position`` rad, ``velocity`` rad/s or None)."""

    start: np.ndarray
    moves: tuple[dict[str, Any], ...]

    @property
    def target(self) -> np.ndarray:
        """The final target, rad."""
        return np.asarray(self.moves[-1]["position"], dtype=float)


def nominal_plans(arm: Arm, start: Any, moves: Sequence[Mapping[str, Any]]) -> list[Trajectory]:
    """The plans ``armctl.Controller(arm)`` with its defaults makes of ``moves`` from ``start``
    (rad) at rest, after one update there: one per leg. Raises what the controller raises
    (``ControlError``, ``PlanError``)."""
    c = Controller(arm)
    start = np.asarray(start, dtype=float)
    c.update(0.0, start, np.zeros(arm.dof))
    return [c.move_to(m["position"], m.get("velocity")).trajectory for m in moves]


#: Step per leg on joints 0–2, rad; on the wrist joints, rad.
LARGE_STEP: tuple[float, float] = (0.3, 0.8)
SMALL_STEP: tuple[float, float] = (0.05, 0.2)


def draw_move_set(arm: Arm, rng: np.random.Generator, legs: int, attempts: int = 100, accept: Any = None) -> MoveSet:
    """A move set of ``legs`` legs for ``arm`` drawn from ``rng`` (see the module's docstring);
    ``accept``, if given, a function of the set and its nominal plans that says whether to keep
    it (else the set is drawn again).

    Raises ``PlanError`` (``.setting`` = "legs") for fewer than 1 leg, or when no set drawn in
    ``attempts`` tries has every nominal plan inside the joint ranges and is accepted."""
    if isinstance(legs, bool) or not isinstance(legs, int) or legs < 1:
        raise _error(PlanError, f"legs = {legs!r}: a move set has at least one leg", setting="legs")
    n = arm.dof
    lo, hi = _ranges(arm)
    lo_m, hi_m = lo + RANGE_MARGIN, hi - RANGE_MARGIN
    vmax = velocity_limits(arm)
    limits = arm.joint_limits
    why = ""
    for _ in range(attempts):
        sign = np.where(rng.random(n) < 0.5, -1.0, 1.0)
        steps = np.array([[rng.uniform(*(LARGE_STEP if j < 3 else SMALL_STEP)) for j in range(n)] for _ in range(legs)])
        total = steps.sum(axis=0)
        span = hi_m - lo_m
        shrink = np.minimum(1.0, 0.95 * span / total)
        steps *= shrink
        total *= shrink
        start_lo = np.where(sign > 0, lo_m, lo_m + total)
        start_hi = np.where(sign > 0, hi_m - total, hi_m)
        start = rng.uniform(start_lo, start_hi)
        moves = []
        p = start.copy()
        for leg in range(legs):
            p = p + sign * steps[leg]
            last = leg == legs - 1
            v = None if last else [float(sign[j] * vmax[j] / 3.0) if j < 3 else 0.0 for j in range(n)]
            moves.append({"position": p.tolist(), "velocity": v})
        try:
            plans = nominal_plans(arm, start, moves)
        except PlanError as e:
            why = str(e)
            continue
        inside = all(
            np.all(pl.position_extrema[:, 0] >= limits[:, 0]) and np.all(pl.position_extrema[:, 1] <= limits[:, 1]) for pl in plans
        )
        if not inside:
            why = "a nominal plan leaves the joint ranges"
            continue
        ms = MoveSet(start, tuple(moves))
        if accept is None or accept(ms, plans):
            return ms
        why = "none accepted"
    raise _error(PlanError, f"no move set of {legs} legs for {arm.name} in {attempts} draws ({why})", setting="legs")


# ---------------------------------------------------------------------------------------------
# the torque a plan needs, m_crit, m_hold, the oracle


@dataclasses.dataclass(frozen=True)
class PlanTorques:
    """The torque (N·m) the true arm needs to follow plans, by parts, at each sample (rows) and
    joint (columns), so that the torque at any payload mass ``m`` (kg) and slow-down ``k`` is

    ``τ = (inertial + m·inertial_per_kg)/k² + viscous/k + gravity + m·gravity_per_kg + coulomb``

    * ``inertial``: ``M·q̈ + C·q̇ + a·q̈`` of the arm without payload; ``inertial_per_kg`` what 1 kg
      of the benchmark's payload adds to ``M·q̈ + C·q̇`` (N·m/kg);
    * ``gravity``: ``g(q)`` without payload; ``gravity_per_kg`` what 1 kg adds (N·m/kg);
    * ``viscous``: ``b·q̇``; ``coulomb``: ``f·sign(q̇)`` (at rest ``f·sign(q̈)``);
    * ``limit``: each joint's torque limit.
    """

    inertial: np.ndarray
    inertial_per_kg: np.ndarray
    gravity: np.ndarray
    gravity_per_kg: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    limit: np.ndarray

    def torque(self, mass: float = 0.0, k: float = 1.0) -> np.ndarray:
        """The torque the plans need with ``mass`` kg at the flange, run ``k`` times slower, N·m:
        ``(samples, dof)``."""
        x = 1.0 / k
        tau: np.ndarray = x * x * (self.inertial + mass * self.inertial_per_kg) + x * self.viscous + self.gravity + mass * self.gravity_per_kg + self.coulomb
        return tau

    def fits(self, mass: float = 0.0, k: float = 1.0) -> bool:
        """Whether every sample is within every joint's torque limit."""
        return bool(np.all(np.abs(self.torque(mass, k)) <= self.limit))


def _samples(plan: Trajectory, period: float) -> np.ndarray:
    d = plan.duration
    ts = np.arange(0.0, d, period)
    return np.append(ts, d)


def plan_torques(arm: Arm, imperfections: Imperfections, plans: Sequence[Trajectory], limit: Any = None, period: float = SAMPLE_PERIOD) -> PlanTorques:
    """The torque ``arm`` (its own payload replaced by none, then by 1 kg of the benchmark's
    payload, and put back) with ``imperfections`` needs to follow ``plans``, sampled every
    ``period`` s of plan time and at each plan's end. ``limit``: the torque limits, N·m (default
    :func:`torque_limits`)."""
    if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
        raise _error(SimError, f"period = {period!r} s must be positive and finite", setting="period")
    n = arm.dof
    lim = torque_limits(arm) if limit is None else np.asarray(limit, dtype=float)
    if lim.shape != (n,):
        raise _error(ModelError, f"limit has shape {lim.shape}, the arm has {n} joints", setting="limit")
    P, V, A = [], [], []
    for pl in plans:
        p, v, a = pl.sample(_samples(pl, period))
        P.append(p)
        V.append(v)
        A.append(a)
    q, qd, qdd = np.vstack(P), np.vstack(V), np.vstack(A)
    own = arm.payload()
    zero = np.zeros(3)

    def parts(mass: float) -> tuple[np.ndarray, np.ndarray]:
        arm.set_payload(mass, zero, np.eye(3) * PAYLOAD_INERTIA_PER_KG * mass)
        ident = np.array([arm.inverse_dynamics(q[i], qd[i], qdd[i]) for i in range(len(q))])
        grav = np.array([arm.gravity(q[i]) for i in range(len(q))])
        return ident - grav, grav

    try:
        rigid0, g0 = parts(0.0)
        rigid1, g1 = parts(1.0)
    finally:
        arm.set_payload(*own)
    s = np.where(qd != 0.0, np.sign(qd), np.sign(qdd))
    return PlanTorques(
        inertial=rigid0 + imperfections.armature * qdd,
        inertial_per_kg=rigid1 - rigid0,
        gravity=g0,
        gravity_per_kg=g1 - g0,
        viscous=imperfections.damping * qd,
        coulomb=imperfections.frictionloss * s,
        limit=lim,
    )


def _lightest_breaking_mass(base: np.ndarray, per_kg: np.ndarray, limit: np.ndarray) -> float:
    """The smallest m ≥ 0 with |base + m·per_kg| > limit somewhere (inf if none; 0 if already)."""
    if np.any(np.abs(base) > limit):
        return 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        up = np.where(per_kg > 0, (limit - base) / per_kg, np.inf)
        down = np.where(per_kg < 0, (-limit - base) / per_kg, np.inf)
    return float(min(np.min(up), np.min(down)))


def critical_mass(torques: PlanTorques) -> float:
    """``m_crit``, kg: the lightest payload for which the plans need more than some joint's
    torque limit at some sample (run as planned, ``k = 1``); 0 when they do already without
    payload, ``inf`` when no mass does."""
    base = torques.inertial + torques.viscous + torques.gravity + torques.coulomb
    per_kg = torques.inertial_per_kg + torques.gravity_per_kg
    return _lightest_breaking_mass(base, per_kg, torques.limit)


def holding_mass(torques: PlanTorques) -> float:
    """``m_hold``, kg: the lightest payload the arm cannot carry along the plans' path at
    vanishing speed (gravity plus Coulomb friction beyond some joint's limit at some sampled
    pose); 0 when it cannot carry itself, ``inf`` when no mass is too heavy."""
    return _lightest_breaking_mass(torques.gravity + torques.coulomb, torques.gravity_per_kg, torques.limit)


#: The largest slow-down the oracle looks at (dimensionless).
MAX_TIME_SCALE: float = 1000.0


def time_scale(torques: PlanTorques, mass: float = 0.0, tolerance: float = 1e-6) -> Optional[float]:
    """The oracle's slow-down: the smallest ``k ≥ 1`` (to ``tolerance`` relative) for which the
    plans, run ``k`` times slower with ``mass`` kg at the flange, fit every torque limit at every
    sample; ``None`` if not even :data:`MAX_TIME_SCALE` does (the arm cannot carry the load)."""
    if torques.fits(mass, 1.0):
        return 1.0
    lo, hi = 1.0, 2.0
    while not torques.fits(mass, hi):
        lo, hi = hi, 2.0 * hi
        if hi > MAX_TIME_SCALE:
            return None
    while hi - lo > tolerance * lo:
        mid = 0.5 * (lo + hi)
        if torques.fits(mass, mid):
            hi = mid
        else:
            lo = mid
    return hi


# ---------------------------------------------------------------------------------------------
# runs


@dataclasses.dataclass(frozen=True)
class Sensors:
    """What the controller reads: tachometer noise ``velocity_noise`` (a fraction of the speed)
    with a floor ``noise_floor`` (rad/s), and an encoder of ``encoder_counts`` counts per
    revolution (0: exact positions)."""

    velocity_noise: float = 0.05
    noise_floor: float = 1e-3
    encoder_counts: int = 2**16

    @property
    def encoder_resolution(self) -> float:
        """rad per count (0: exact)."""
        return 2.0 * math.pi / self.encoder_counts if self.encoder_counts else 0.0


@dataclasses.dataclass(frozen=True)
class Case:
    """One cell entry of the grid: ``arm`` (a key of :data:`ARMS`), ``kind`` ("single" or
    "chained"), ``index`` (the move set's number in its cell), ``lam`` (λ, dimensionless) and
    the grid's ``seed``. The move set and the imperfections depend on all but ``lam``."""

    arm: str
    kind: str
    index: int
    lam: float
    seed: int


def case_rng(arm: str, kind: str, index: int, seed: int, *extra: int) -> np.random.Generator:
    """The generator of a move set's draws (imperfections, then moves), from the grid's seed,
    the arm's name, the kind and the set's number; ``extra`` entries give other streams (the
    sensor noise of a run)."""
    if kind not in KINDS:
        raise _error(PlanError, f"kind {kind!r}: one of {', '.join(KINDS)}", setting="kind")
    return np.random.default_rng([int(seed), zlib.crc32(arm.encode()), KINDS.index(kind), int(index), *(int(e) for e in extra)])


def noise_seed(case: Case) -> int:
    """The seed of the sensor noise of ``case``'s runs (the same for every contender)."""
    return int(case_rng(case.arm, case.kind, case.index, case.seed, 1, round(1e6 * case.lam)).integers(2**63))


@dataclasses.dataclass(frozen=True)
class Prepared:
    """What a case needs before any controller runs: the arm's draws, the move set, m_crit (kg),
    m_hold (kg), the payload (kg), the oracle's slow-down and time (s, ``None``: no oracle)."""

    imperfections: Imperfections
    move_set: MoveSet
    m_crit: float
    m_hold: float
    payload: float
    oracle_k: Optional[float]
    oracle_time: Optional[float]
    plan_time: float


def prepare(case: Case) -> Prepared:
    """Draw the case's imperfections and move set and compute its payload and oracle."""
    arm = load_arm(case.arm)
    rng = case_rng(case.arm, case.kind, case.index, case.seed)
    imp = draw_imperfections(arm, rng)
    legs = 1 if case.kind == "single" else int(rng.integers(2, 4))
    found: dict[str, Any] = {}

    def followable(ms: MoveSet, plans: list[Trajectory]) -> bool:
        pt = plan_torques(arm, imp, plans)
        m_crit, m_hold = critical_mass(pt), holding_mass(pt)
        found.update(plans=plans, pt=pt, m_crit=m_crit, m_hold=m_hold)
        return 0.0 < m_crit < math.inf and 0.0 < m_hold < math.inf

    ms = draw_move_set(arm, rng, legs, accept=followable)
    plans, pt, m_crit, m_hold = found["plans"], found["pt"], found["m_crit"], found["m_hold"]
    mass = min(case.lam * m_crit, HOLD_SHARE * m_hold)
    k = time_scale(pt, mass)
    plan_time = float(sum(p.duration for p in plans))
    return Prepared(imp, ms, m_crit, m_hold, mass, k, None if k is None else k * plan_time, plan_time)


#: The columns of a row, in the CSV's order (units in the names).
CSV_COLUMNS: tuple[str, ...] = (
    "arm", "kind", "index", "lambda", "contender", "legs", "m_crit_kg", "m_hold_kg", "payload_kg",
    "oracle_k", "oracle_s", "completed", "fault", "completion_s", "completion_over_oracle",
    "arrival_spread_s", "overshoot_rad", "final_error_rad", "alarms", "replans", "torque_step_fraction", "arrived", "error",
)


def _torque_step(log: Any, limit: np.ndarray) -> float:
    cmd = np.asarray(log.command)
    if len(cmd) < 2:
        return 0.0
    sw = np.asarray(log.switched, dtype=bool)
    ordinary = ~(sw[1:] | sw[:-1])
    if not ordinary.any():
        return 0.0
    step = np.abs(np.diff(cmd, axis=0))[ordinary] / limit
    return float(step.max())


def run_case(case: Case, contenders: Mapping[str, Mapping[str, Any]], sensors: Sensors = Sensors(), duration: Optional[float] = None) -> list[dict[str, Any]]:
    """Run every contender (name → ``Controller`` settings) on ``case``, each from the same
    MuJoCo state with the same sensor noise, for ``duration`` s (``None``: twice the oracle's
    time plus 1 s, as the built-in benchmark runs). One row per contender, keys :data:`CSV_COLUMNS` (SI units;
    ``completion_s`` and the ratios NaN where the run did not complete; ``error`` the message of
    an armctl error that ended the run, else "")."""
    import mujoco

    prep = prepare(case)
    arm = load_arm(case.arm)
    limit = torque_limits(arm)
    ms = prep.move_set
    target = ms.target
    seed = noise_seed(case)
    rows = []
    model, _ = build_model(arm, prep.imperfections, prep.payload, ms.start)
    if duration is None:
        # as the built-in benchmark: twice the oracle's time and a second to settle
        duration = 2.0 * (prep.oracle_time if prep.oracle_time else prep.plan_time) + 1.0
    for name, settings in contenders.items():
        row: dict[str, Any] = {
            "arm": case.arm, "kind": case.kind, "index": case.index, "lambda": case.lam, "contender": name,
            "legs": len(ms.moves), "m_crit_kg": prep.m_crit, "m_hold_kg": prep.m_hold, "payload_kg": prep.payload,
            "oracle_k": prep.oracle_k if prep.oracle_k is not None else math.nan,
            "oracle_s": prep.oracle_time if prep.oracle_time is not None else math.nan,
            "completed": False, "fault": False, "completion_s": math.nan, "completion_over_oracle": math.nan,
            "arrival_spread_s": math.nan, "overshoot_rad": math.nan, "final_error_rad": math.nan,
            "alarms": 0, "replans": 0, "torque_step_fraction": math.nan, "arrived": False, "error": "",
        }
        data = mujoco.MjData(model)
        data.qpos[:] = ms.start
        mujoco.mj_forward(model, data)
        try:
            ctl = Controller(arm, **dict(settings))
            log = amj.drive(model, data, ctl, list(ms.moves), duration=duration, velocity_noise=sensors.velocity_noise,
                            seed=seed, noise_floor=sensors.noise_floor, encoder_resolution=sensors.encoder_resolution)
        except (ControlError, PlanError, SimError, ModelError, TypeError) as e:
            bad = int(data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number)
            why = f"{type(e).__name__}: {e}".replace("\n", " ")
            row["error"] = f"MuJoCo's state diverged and was reset ({why})" if bad else why
            rows.append(row)
            continue
        o = _native.evaluate(log, target, start=ms.start)
        fault = any(e.kind == "fault" for e in log.events)
        completed = bool(o.completed) and not fault
        aborted = sum(1 for e in log.events if e.kind == "aborted")
        # the controller's own word: every joint reported arrived at the last move's target
        last = max((e.move_id for e in log.events if e.kind == "started" and e.move_id is not None), default=None)
        arrived = {e.joint for e in log.events if e.kind == "arrival" and e.move_id == last}
        row.update(
            completed=completed,
            fault=fault,
            alarms=int(o.alarms) + aborted,
            replans=int(o.replans),
            overshoot_rad=float(o.overshoot),
            final_error_rad=float(o.final_error),
            torque_step_fraction=_torque_step(log, limit),
            arrived=last is not None and len(arrived) == len(target) and not fault,
        )
        done_at = o.completion_time
        if completed and done_at is not None:
            row["completion_s"] = float(done_at)
            if prep.oracle_time:
                row["completion_over_oracle"] = float(done_at) / prep.oracle_time
            spread = o.arrival_spread
            row["arrival_spread_s"] = float(spread) if spread is not None else 0.0
        rows.append(row)
    return rows


def grid(arms: Sequence[str], lambdas: Sequence[float], kinds: Sequence[str], moves_per_cell: int, seed: int) -> list[Case]:
    """The grid's cases in canonical order (arm, λ, kind, index). ``ModelError`` for an unknown
    arm, ``PlanError`` for an unknown kind or a bad count."""
    for a in arms:
        _spec(a)
    for k in kinds:
        if k not in KINDS:
            raise _error(PlanError, f"kind {k!r}: one of {', '.join(KINDS)}", setting="kinds")
    if isinstance(moves_per_cell, bool) or not isinstance(moves_per_cell, int) or moves_per_cell < 1:
        raise _error(PlanError, f"moves per cell = {moves_per_cell!r}: at least 1", setting="moves")
    for lam in lambdas:
        if not (isinstance(lam, (int, float)) and math.isfinite(lam) and lam >= 0):
            raise _error(PlanError, f"λ = {lam!r}: must be finite and non-negative", setting="lambdas")
    return [Case(a, k, i, float(lam), int(seed)) for a in arms for lam in lambdas for k in kinds for i in range(moves_per_cell)]


# ---------------------------------------------------------------------------------------------
# the tables


def summarise(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """One table line from runs: ``runs``, ``completed`` (%), ``alarms`` and ``replans`` per
    move, ``median_ratio`` and ``worst_ratio`` (completion ÷ oracle, completed runs),
    ``worst_spread_ms``, ``worst_overshoot_mrad``, ``worst_step_pct`` (% of the torque limit),
    ``disagree`` (runs whose arrival events, every joint arrived at the last target, say
    otherwise than :func:`armctl.evaluate` on the true state)."""
    n = len(rows)
    done = [r for r in rows if r["completed"]]
    ratios = [r["completion_over_oracle"] for r in done if math.isfinite(r["completion_over_oracle"])]
    spreads = [r["arrival_spread_s"] for r in done if math.isfinite(r["arrival_spread_s"])]
    over = [r["overshoot_rad"] for r in rows if math.isfinite(r["overshoot_rad"])]
    steps = [r["torque_step_fraction"] for r in rows if math.isfinite(r["torque_step_fraction"])]
    return {
        "runs": n,
        "completed": 100.0 * len(done) / n if n else math.nan,
        "alarms": sum(r["alarms"] for r in rows) / n if n else math.nan,
        "replans": sum(r["replans"] for r in rows) / n if n else math.nan,
        "median_ratio": statistics.median(ratios) if ratios else math.nan,
        "worst_ratio": max(ratios) if ratios else math.nan,
        "worst_spread_ms": 1e3 * max(spreads) if spreads else math.nan,
        "worst_overshoot_mrad": 1e3 * max(over) if over else math.nan,
        "worst_step_pct": 100.0 * max(steps) if steps else math.nan,
        "disagree": sum(1 for r in rows if bool(r["arrived"]) != bool(r["completed"])),
        "errors": sum(1 for r in rows if r["error"]),
    }


_TABLE_COLUMNS = (
    ("completed %", "completed", ".0f"),
    ("alarms/move", "alarms", ".2f"),
    ("replans/move", "replans", ".2f"),
    ("median ÷ oracle", "median_ratio", ".2f"),
    ("worst ÷ oracle", "worst_ratio", ".2f"),
    ("worst spread ms", "worst_spread_ms", ".0f"),
    ("worst overshoot mrad", "worst_overshoot_mrad", ".1f"),
    ("worst step % of limit", "worst_step_pct", ".1f"),
    ("arrival ≠ evaluate", "disagree", "d"),
)


def _fmt(v: float, fmt: str) -> str:
    return "—" if not math.isfinite(v) else format(v, fmt)


def format_table(rows: Sequence[Mapping[str, Any]], contender: str) -> str:
    """The Markdown table of one contender: a line per arm × λ (in the order the rows come), the
    columns of :func:`summarise`."""
    mine = [r for r in rows if r["contender"] == contender]
    keys = list(dict.fromkeys((r["arm"], r["lambda"]) for r in mine))
    settings = ", ".join(f"{k}={v!r}" for k, v in CONTENDERS.get(contender, {}).items())
    out = [f"contender {contender}: Controller(arm{', ' + settings if settings else ''})",
           "",
           "| arm | λ | runs | " + " | ".join(c[0] for c in _TABLE_COLUMNS) + " |",
           "|---|---:|---:|" + "---:|" * len(_TABLE_COLUMNS)]
    for arm, lam in keys:
        s = summarise([r for r in mine if r["arm"] == arm and r["lambda"] == lam])
        cells = [_fmt(s[key], fmt) for _, key, fmt in _TABLE_COLUMNS]
        runs = f"{s['runs']}" + (f" ({s['errors']} errors)" if s["errors"] else "")
        out.append(f"| {arm} | {lam:g} | {runs} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def machine() -> str:
    """The machine, the software and the date, one line."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            names = [line.split(":", 1)[1].strip() for line in f if line.startswith("model name")]
        if names:
            cpu = names[0]
    except OSError:
        pass
    try:
        import mujoco

        mj = mujoco.__version__
    except ImportError:  # pragma: no cover - the benchmark needs MuJoCo
        mj = "absent"
    return (f"{platform.platform()} · {cpu} · {os.cpu_count()} CPUs · Python {platform.python_version()} · "
            f"armctl {_native.__version__} · mujoco {mj} · {datetime.date.today().isoformat()}")
