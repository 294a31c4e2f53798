"""The typed results the native module hands back: controller events, move handles, evaluations,
the plant's state and description, the gains in force, and the controller's states.

SI units throughout: rad (m for a prismatic joint), rad/s, rad/s², N·m (N), kg, m, s.

Each record is immutable, shows its content in its ``repr`` (floats rounded: times to 1e-6 s),
compares equal to another of its class with the same content (numpy arrays compared element by
element, NaN equal to NaN), and gives the plain dict the earlier releases returned with
``to_dict()`` (the same keys, the same values). ``record["key"]`` still works for one release and
warns (a ``DeprecationWarning`` naming the attribute to use).

The native module builds them (``armctl._native`` calls ``_from_dict``); they are not meant to be
made by hand.
"""

from __future__ import annotations

import enum
import math
import warnings
from typing import TYPE_CHECKING, Any, ClassVar, Generic, TypeVar, overload

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from armctl._native import JerkTrajectory, Trajectory

__all__ = [
    "ControlState",
    "Event",
    "Move",
    "Evaluation",
    "PlantState",
    "JointDescription",
    "PayloadDescription",
    "PlantDescription",
    "JointGains",
]

_F64 = NDArray[np.float64]
_Bool = NDArray[np.bool_]
T = TypeVar("T")


def _deprecated(old: str, new: str) -> None:
    warnings.warn(f"armctl: {old} is deprecated and goes in the next release: use {new}", DeprecationWarning, stacklevel=3)


# ---------------------------------------------------------------------------------------------
# the controller's states


class ControlState(str, enum.Enum):
    """The controller's states (``Controller.state``; the state of each tick of ``Log.time``, s).

    A ``str`` enum: each member equals its name as a string (``ControlState.HOLDING ==
    "holding"``), so comparisons with the names keep working, and ``str()`` / f-strings give the
    name. ``code`` is the member's code in ``Log.state`` (0 idle, 1 moving, 2 hovering, 3 holding,
    4 fault: the order of the members and of ``armctl.CONTROL_STATES``); ``ControlState.from_code``
    maps a code back.
    """

    IDLE = "idle"
    """No move yet: holding where the arm is."""
    MOVING = "moving"
    """Following a move's plan."""
    HOVERING = "hovering"
    """Holding each joint at its last measured velocity (rad/s) while a new plan is made."""
    HOLDING = "holding"
    """Holding the last target (rad)."""
    FAULT = "fault"
    """In fault: holding where the arm was last measured, or fading the commands (N·m) to zero."""

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)

    @property
    def code(self) -> int:
        """The member's code in ``Log.state`` (dimensionless): 0 idle … 4 fault."""
        return _STATE_CODES[self]

    @classmethod
    def from_code(cls, code: int) -> ControlState:
        """The member whose ``Log.state`` code is ``code`` (0 … 4, dimensionless); raises
        ``ValueError`` for another number."""
        members = list(cls)
        c = int(code)
        if not 0 <= c < len(members) or c != code:
            raise ValueError(f"{code!r} is not a controller state code (0 … {len(members) - 1})")
        return members[c]


_STATE_CODES: dict[ControlState, int] = {s: i for i, s in enumerate(ControlState)}


# ---------------------------------------------------------------------------------------------
# the records


def _fmt(v: Any, time: bool = False) -> str:
    """`v` for a repr: floats rounded (to 1e-6 where `time`, else to 6 significant digits below
    1e-3 and 1e-6 above), arrays and lists element by element."""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if not math.isfinite(f):
            return repr(f)
        if time or 1e-3 <= abs(f) < 1e6:
            return repr(round(f, 6))
        return f"{f:.6g}" if f != 0.0 else "0.0"
    if isinstance(v, np.ndarray):
        return "[" + ", ".join(_fmt(x, time) for x in v.tolist()) + "]" if v.ndim <= 1 else "[" + ", ".join(_fmt(r, time) for r in v) + "]"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x, time) for x in v) + "]"
    if isinstance(v, _Record):
        return repr(v)
    return repr(v)


def _same(a: Any, b: Any) -> bool:
    """Equality of two values of a record: arrays element by element, NaN equal to NaN."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        if a.dtype.kind == "f" or b.dtype.kind == "f":
            return bool(np.array_equal(a, b, equal_nan=True))
        return bool(np.array_equal(a, b))
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


class _Field(Generic[T]):
    """One attribute of a record: the value under the same key of its dict (None where absent)."""

    def __init__(self, doc: str, key: str | None = None) -> None:
        self.__doc__ = doc
        self.key = key
        self.name = key or ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name
        self.key = self.key or name

    @overload
    def __get__(self, obj: None, owner: type | None = None) -> _Field[T]: ...
    @overload
    def __get__(self, obj: _Record, owner: type | None = None) -> T: ...
    def __get__(self, obj: _Record | None, owner: type | None = None) -> Any:
        if obj is None:
            return self
        return obj._d.get(self.key or self.name)


_R = TypeVar("_R", bound="_Record")


class _Record:
    """An immutable view of one result dict (see the module doc)."""

    __slots__ = ("_d",)
    _d: dict[str, Any]
    # the attribute each of the dict's keys is read through, where not its own name
    _RENAMED: ClassVar[dict[str, str]] = {}
    # fields shown in the repr as times (rounded to 1e-6 s)
    _TIMES: ClassVar[frozenset[str]] = frozenset()

    def __init__(self) -> None:
        raise TypeError(f"armctl.{type(self).__name__} is made by armctl, not by hand")

    @classmethod
    def _from_dict(cls: type[_R], d: dict[str, Any]) -> _R:
        obj = object.__new__(cls)
        object.__setattr__(obj, "_d", d)
        obj._build()
        return obj

    def _build(self) -> None:
        """Make the nested records (none by default)."""

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"armctl.{type(self).__name__} is immutable")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"armctl.{type(self).__name__} is immutable")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self)._from_dict, (self.to_dict(),))

    def to_dict(self) -> dict[str, Any]:
        """The result as the plain dict the earlier releases returned (a new dict; the same keys
        and values, SI units as the attributes')."""
        return dict(self._d)

    def __getitem__(self, key: str) -> Any:
        """Deprecated: ``record[key]`` reads the attribute of the same name (one release)."""
        cls = type(self).__name__
        _deprecated(f"{cls}[{key!r}]", f"{cls}.{self._RENAMED.get(key, key)}")
        return self._d[key]

    # the rest of the earlier dict's reading interface, for the same release
    def get(self, key: str, default: Any = None) -> Any:
        """Deprecated: ``record.get(key)`` reads the attribute of the same name (one release)."""
        cls = type(self).__name__
        _deprecated(f"{cls}.get({key!r})", f"{cls}.{self._RENAMED.get(key, key)}")
        return self._d.get(key, default)

    def keys(self) -> Any:
        """Deprecated: the earlier dict's keys; use ``to_dict().keys()``."""
        _deprecated(f"{type(self).__name__}.keys()", "to_dict().keys()")
        return self._d.keys()

    def items(self) -> Any:
        """Deprecated: the earlier dict's items; use ``to_dict().items()``."""
        _deprecated(f"{type(self).__name__}.items()", "to_dict().items()")
        return self._d.items()

    def values(self) -> Any:
        """Deprecated: the earlier dict's values; use ``to_dict().values()``."""
        _deprecated(f"{type(self).__name__}.values()", "to_dict().values()")
        return self._d.values()

    def __contains__(self, key: object) -> bool:
        """Deprecated: ``key in record``, whether the earlier dict had ``key``; use the attribute (None where absent)."""
        _deprecated(f"{key!r} in {type(self).__name__}", "the attribute (None where absent) or to_dict()")
        return key in self._d

    def __iter__(self) -> Any:
        """Deprecated: iterating gives the earlier dict's keys; use ``to_dict()``."""
        _deprecated(f"iter({type(self).__name__})", "to_dict()")
        return iter(self._d)

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        assert isinstance(other, _Record)
        return _same(self._d, other._d)

    def __ne__(self, other: object) -> bool:
        eq = self.__eq__(other)
        return eq if eq is NotImplemented else not eq

    __hash__ = None  # type: ignore[assignment]  # holds arrays

    def _shown(self) -> list[tuple[str, Any]]:
        return [(self._RENAMED.get(k, k), v) for k, v in self._d.items()]

    def __repr__(self) -> str:
        parts = [f"{k}={_fmt(v, time=k in self._TIMES)}" for k, v in self._shown()]
        return f"{type(self).__name__}({', '.join(parts)})"


# ---------------------------------------------------------------------------------------------
# events


class Event(_Record):
    """One controller event (``Controller.events``, ``Log.events``).

    Every event has ``kind`` and ``t`` (controller time, s); ``joint`` (from 0) and ``move_id``
    where the event is about one joint or one move (the id ``Controller.move_to`` returned in
    ``Move.id``); the kind's own fields are attributes too, None where the kind has none:

    * "accepted": ``move_id``, ``time_to_go`` (s);
    * "started": ``move_id``, ``time_to_go`` (s), ``min_durations`` (s, array);
    * "alarm": ``move_id``, ``joint``, ``integrated_error`` (rad), ``limit`` (rad), ``early``,
      ``drive_saturated``, ``estimate_kind`` ("slope" rad/s², "speed" rad/s or "time_scale"),
      ``estimate``, ``estimate_used``, ``eased`` (the new limit, same unit);
    * "hover": ``duration`` (s);
    * "replan": ``move_id``, ``old_time_to_go``, ``new_time_to_go`` (s), ``max_velocity``
      (rad/s), ``max_acceleration`` (rad/s²), ``relaxed`` (bool), ``final_velocity`` (rad/s)
      (arrays);
    * "arrival" (one per joint): ``move_id``, ``joint``, ``position_error`` (target − measured,
      rad), ``velocity`` (rad/s);
    * "stopping": ``move_id``; "aborted": ``move_id``, ``joint``, ``path_error`` (rad);
    * "fault": ``cause`` (one of ``armctl.FAULT_CAUSES``, snake case), ``message`` (the text),
      ``joint`` where there is one, and the cause's values (``quantity``, ``value`` and
      ``bound`` rad or rad/s; ``jump``, ``expected``, ``tachometer``, ``encoder``, ``moved``
      rad; ``window``, ``gap``, ``age``, ``limit``, ``time``, ``last`` s; ``ticks``,
      ``pushed`` counts; ``command``, ``margin`` N·m; ``move_id``, ``plan_error_kind``;
      ``alarms``, ``max``; ``floor`` rad/s²; each attribute's docstring says which cause has
      it); ``reason`` is a deprecated name of ``message``;
    * "payload_estimate": ``move_id``, ``mass`` (kg), ``com`` (m, (3,)), ``mass_std`` (kg);
    * "cleared".

    ``to_dict()`` gives the earlier dict: the keys the kind has, the fault's text under
    ``"reason"``.
    """

    __slots__ = ()
    _RENAMED: ClassVar[dict[str, str]] = {"reason": "message"}
    _TIMES: ClassVar[frozenset[str]] = frozenset({"t", "time_to_go", "old_time_to_go", "new_time_to_go", "duration", "age", "time", "last",
                                                  "min_durations", "window", "gap"})

    kind: _Field[str] = _Field('What happened (its time `t` in s): "accepted", "started", "alarm", "hover", "replan", "arrival", "stopping", "aborted", "fault", "cleared" or "payload_estimate".')
    t: _Field[float] = _Field("Controller time of the tick (or call) that raised the event, s.")
    joint: _Field[int | None] = _Field("The joint the event is about (from 0; an index, dimensionless), or None.")
    move_id: _Field[int | None] = _Field("The id of the move the event is about (`Move.id`; a number, dimensionless), or None.")
    # accepted, started, replan
    time_to_go: _Field[float | None] = _Field("accepted, started: the plan's duration from now, s.")
    min_durations: _Field[_F64 | None] = _Field("started: each joint's shortest time for the move, s.")
    # alarm
    integrated_error: _Field[float | None] = _Field("alarm: the joint's integrated velocity error, rad.")
    limit: _Field[float | None] = _Field("alarm: the alarm limit, rad; stale_measurement: the oldest age allowed, s.")
    early: _Field[bool | None] = _Field("alarm: raised before the error reached the limit (dimensionless flag).")
    drive_saturated: _Field[bool | None] = _Field("alarm: the joint's drive was at its torque limit (N·m).")
    estimate_kind: _Field[str | None] = _Field('alarm: what `estimate` is: "slope" (rad/s²), "speed" (rad/s) or "time_scale" (dimensionless).')
    estimate: _Field[float | None] = _Field("alarm: the supervisor's estimate, in the unit `estimate_kind` names (rad/s², rad/s or dimensionless).")
    estimate_used: _Field[bool | None] = _Field("alarm: whether the replan used the estimate (dimensionless flag).")
    eased: _Field[float | None] = _Field("alarm: the eased limit, in the unit of `estimate` (rad/s² or rad/s).")
    # hover
    duration: _Field[float | None] = _Field("hover: how long the arm hovers while the new plan is made, s.")
    # replan
    old_time_to_go: _Field[float | None] = _Field("replan: the time to go of the plan replaced, s.")
    new_time_to_go: _Field[float | None] = _Field("replan: the time to go of the new plan, s.")
    max_velocity: _Field[_F64 | None] = _Field("replan: the velocity limits of the new plan, rad/s.")
    max_acceleration: _Field[_F64 | None] = _Field("replan: the acceleration limits of the new plan, rad/s².")
    relaxed: _Field[_Bool | None] = _Field("replan: per joint, whether its final velocity (rad/s) was relaxed.")
    final_velocity: _Field[_F64 | None] = _Field("replan: the final velocities of the new plan, rad/s.")
    # arrival, aborted
    position_error: _Field[float | None] = _Field("arrival: target minus measured position, rad.")
    velocity: _Field[float | None] = _Field("arrival: the joint's measured velocity, rad/s.")
    path_error: _Field[float | None] = _Field("aborted: the joint's error from the path, rad.")
    # fault
    cause: _Field[str | None] = _Field("fault: the cause's snake-case name, one of `armctl.FAULT_CAUSES` (e.g. \"stale_measurement\", times in s).")
    message: _Field[str | None] = _Field("fault: the cause in words (values in SI units: rad, rad/s, N·m, s).", key="reason")
    quantity: _Field[str | None] = _Field('non_finite_measurement, implausible_measurement: "position" (rad) or "velocity" (rad/s).')
    value: _Field[float | None] = _Field("non_finite_measurement, implausible_measurement: the value read, rad or rad/s.")
    bound: _Field[float | None] = _Field("implausible_measurement: the bound, rad or rad/s; missed_ticks: the longest gap allowed, s.")
    jump: _Field[float | None] = _Field("position_jump: the jump measured, rad.")
    expected: _Field[float | None] = _Field("position_jump: the largest jump expected, rad.")
    window: _Field[float | None] = _Field("tachometer_disagrees: the window compared over, s.")
    tachometer: _Field[float | None] = _Field("tachometer_disagrees: what the tachometer's readings integrate to over the window, rad.")
    encoder: _Field[float | None] = _Field("tachometer_disagrees: what the encoder moved over the window, rad.")
    gap: _Field[float | None] = _Field("missed_ticks: the time since the last update, s.")
    ticks: _Field[int | None] = _Field("stalled: ticks of the move the joint did not move (a count, each dt s).")
    pushed: _Field[int | None] = _Field("stalled: of them, the ticks its command was at the torque limit (a count, each dt s).")
    moved: _Field[float | None] = _Field("stalled: how far the joint moved meanwhile, rad.")
    command: _Field[float | None] = _Field("stalled: the command it was held at, N·m.")
    age: _Field[float | None] = _Field("stale_measurement: the measurement's age, s.")
    time: _Field[float | None] = _Field("time_not_advancing: the time given, s.")
    last: _Field[float | None] = _Field("time_not_advancing: the last time, s.")
    plan_error_kind: _Field[str | None] = _Field('move_plan_failed, replan_failed: the planner\'s refusal, a `PlanError.kind` ("out_of_reach", …; limits in rad, rad/s, s).')
    alarms: _Field[int | None] = _Field("too_many_replans: the alarms so far in the move (a count, dimensionless).")
    max: _Field[int | None] = _Field("too_many_replans: the most replans allowed (a count, dimensionless).")
    floor: _Field[float | None] = _Field("at_floor: the limit's floor, rad/s² (rad/s for a speed).")
    margin: _Field[float | None] = _Field("no_torque_margin: the torque left over gravity and friction, N·m (≤ 0).")
    # payload_estimate
    mass: _Field[float | None] = _Field("payload_estimate: the payload's mass, kg.")
    com: _Field[_F64 | None] = _Field("payload_estimate: the payload's centre of mass in the flange frame, (3,) m.")
    mass_std: _Field[float | None] = _Field("payload_estimate: the standard deviation of the mass, kg.")

    @property
    def reason(self) -> str | None:
        """Deprecated name of ``message`` (the fault in words, values in SI units: rad, rad/s, N·m, s)."""
        _deprecated("Event.reason", "Event.message (the text; Event.cause is the name)")
        return self._d.get("reason")

    def _shown(self) -> list[tuple[str, Any]]:
        first = [("kind", self._d["kind"]), ("t", self._d["t"])]
        return first + [(self._RENAMED.get(k, k), v) for k, v in self._d.items() if k not in ("kind", "t")]

    def __repr__(self) -> str:
        parts = [f"{k}={_fmt(v, time=k in self._TIMES)}" for k, v in self._shown()]
        return f"Event({', '.join(parts)})"


# ---------------------------------------------------------------------------------------------
# moves


class Move:
    """A move the controller accepted (``Controller.move_to``, ``Controller.move_to_pose``).

    ``id``: its number, from 0 in call order: the ``move_id`` of its events. ``trajectory``: the
    plan checked when it was queued, from the state the queue will be in when it starts (a
    ``Trajectory``, or a ``JerkTrajectory`` where the controller plans third order; its time 0 is
    the move's start). ``duration``: the plan's duration, s. ``target``: the joint positions it
    goes to, rad (for ``move_to_pose`` the inverse kinematics' solution).

    Until the next release the handle also forwards the trajectory's attributes
    (``move.at_time(t)``: the earlier return value was the trajectory), with a
    ``DeprecationWarning``; use ``move.trajectory``.
    """

    __slots__ = ("_id", "_trajectory", "_target")
    _id: int
    _trajectory: Trajectory | JerkTrajectory
    _target: _F64

    def __init__(self) -> None:
        raise TypeError("armctl.Move is made by Controller.move_to, not by hand")

    @classmethod
    def _create(cls, id: int, trajectory: Trajectory | JerkTrajectory, target: _F64) -> Move:
        m = object.__new__(cls)
        object.__setattr__(m, "_id", int(id))
        object.__setattr__(m, "_trajectory", trajectory)
        object.__setattr__(m, "_target", target)
        return m

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("armctl.Move is immutable")

    @property
    def id(self) -> int:
        """The move's number, from 0 in call order (dimensionless): its events' ``move_id``."""
        return self._id

    @property
    def trajectory(self) -> Trajectory | JerkTrajectory:
        """The plan checked when the move was queued (rad, rad/s, rad/s², s; time 0 is the move's start)."""
        return self._trajectory

    @property
    def duration(self) -> float:
        """The plan's duration, s."""
        return float(self.trajectory.duration)

    @property
    def target(self) -> _F64:
        """The joint positions the move goes to, rad (m for a prismatic joint)."""
        return self._target

    def __repr__(self) -> str:
        return f"Move(id={self.id}, duration={_fmt(self.duration, time=True)} s, target={_fmt(self.target)} rad)"

    if not TYPE_CHECKING:

        def __getattr__(self, name):
            # the earlier return value was the trajectory itself
            if name.startswith("_"):
                raise AttributeError(name)
            t = object.__getattribute__(self, "_trajectory")
            if not hasattr(t, name):
                raise AttributeError(f"'Move' object has no attribute {name!r}")
            _deprecated(f"Move.{name} (the trajectory's)", f"Move.trajectory.{name}")
            return getattr(t, name)


# ---------------------------------------------------------------------------------------------
# evaluations


class Evaluation(_Record):
    """What ``armctl.evaluate`` makes of a run (judged on the plant's true state): times in s
    from the first tick, errors in rad, speeds in rad/s, command steps in N·m per tick.

    ``to_dict()`` gives the earlier dict.
    """

    __slots__ = ()
    _TIMES: ClassVar[frozenset[str]] = frozenset({"settle_time", "completion_time", "arrival_spread"})

    completed: _Field[bool] = _Field("Whether every joint settled within the tolerances (rad, rad/s).")
    settle_time: _Field[list[float | None]] = _Field("Per joint, when it settled (s from the first tick), None where it did not.")
    completion_time: _Field[float | None] = _Field("When the last joint settled, s from the first tick; None if one did not.")
    arrival_spread: _Field[float | None] = _Field("The spread of the moving joints' settle times, s; None if one did not settle.")
    final_error: _Field[float] = _Field("Largest distance of a drive shaft from the target at the end, rad.")
    final_link_error: _Field[float] = _Field("Largest distance of a link from the target at the end, rad.")
    final_speed: _Field[float] = _Field("Largest joint speed at the end, rad/s.")
    worst_tracking_error: _Field[float] = _Field("Largest distance from the controller's reference, rad.")
    overshoot: _Field[float] = _Field("Largest overshoot past the target, rad.")
    alarms: _Field[int] = _Field("Alarms the supervisor raised (a count, dimensionless).")
    replans: _Field[int] = _Field("Replans made (a count, dimensionless).")
    largest_switch_step: _Field[float] = _Field("Largest command step at a switch of the reference, N·m per tick.")
    largest_ordinary_step: _Field[float] = _Field("Largest command step at any other tick, N·m per tick.")

    def to_dict(self) -> dict[str, Any]:
        """The earlier dict (a new one; `settle_time` a new list), SI units as the attributes' (s, rad, rad/s, N·m)."""
        d = dict(self._d)
        d["settle_time"] = list(d["settle_time"])
        return d


# ---------------------------------------------------------------------------------------------
# the plant


class PlantState(_Record):
    """The simulated arm's true state (``Plant.state``); arrays have one entry per joint (rad,
    rad/s, N·m, A; `t` in s).

    ``to_dict()`` gives the earlier dict (keys ``q``, ``qd``, ``motor_q``, ``motor_qd`` for
    ``position``, ``velocity``, ``motor_position``, ``motor_velocity``; the attributes ``q`` …
    are deprecated names).
    """

    __slots__ = ()
    _TIMES: ClassVar[frozenset[str]] = frozenset({"t"})

    # the dict keeps the earlier keys (q, qd, motor_q, motor_qd); the attributes say position
    # and velocity, as the controller and JointState do
    _RENAMED: ClassVar[dict[str, str]] = {"q": "position", "qd": "velocity", "motor_q": "motor_position", "motor_qd": "motor_velocity"}

    t: _Field[float] = _Field("Simulated time, s.")
    position: _Field[_F64] = _Field("Link positions, rad (m for a prismatic joint).", key="q")
    velocity: _Field[_F64] = _Field("Link velocities, rad/s (m/s).", key="qd")
    motor_position: _Field[_F64] = _Field("Rotor positions in joint units, rad.", key="motor_q")
    motor_velocity: _Field[_F64] = _Field("Rotor velocities in joint units, rad/s.", key="motor_qd")
    drive_torque: _Field[_F64] = _Field("Torque the drives deliver, N·m.")
    current: _Field[_F64] = _Field("Motor currents, A (the drive torque in N·m over the torque constant).")
    gear_torque: _Field[_F64] = _Field("Torque through the gears, N·m.")
    stop_torque: _Field[_F64] = _Field("The end stops' torque, N·m (zero within the range).")
    brake_engaged: _Field[_Bool] = _Field("Whether each brake is engaged (holding up to its torque, N·m).")
    stuck: _Field[_Bool] = _Field("Whether each joint is stuck (held by stiction, velocity 0 rad/s).")

    @property
    def q(self) -> _F64:
        """Deprecated name of ``position`` (rad, m)."""
        _deprecated("PlantState.q", "PlantState.position")
        out: _F64 = self._d["q"]
        return out

    @property
    def qd(self) -> _F64:
        """Deprecated name of ``velocity`` (rad/s, m/s)."""
        _deprecated("PlantState.qd", "PlantState.velocity")
        out: _F64 = self._d["qd"]
        return out

    @property
    def motor_q(self) -> _F64:
        """Deprecated name of ``motor_position`` (rad)."""
        _deprecated("PlantState.motor_q", "PlantState.motor_position")
        out: _F64 = self._d["motor_q"]
        return out

    @property
    def motor_qd(self) -> _F64:
        """Deprecated name of ``motor_velocity`` (rad/s)."""
        _deprecated("PlantState.motor_qd", "PlantState.motor_velocity")
        out: _F64 = self._d["motor_qd"]
        return out


class JointDescription(_Record):
    """One joint of ``PlantDescription.joints``: its placement (m), link (kg, m, kg·m²) and drive (N·m, rad/s, rad)."""

    __slots__ = ()

    name: _Field[str] = _Field("The joint's name (its unit follows `kind`: rad or m).")
    kind: _Field[str] = _Field('"revolute" (rad) or "prismatic" (m).')
    pos: _Field[_F64] = _Field("Placement from the parent frame: translation, (3,) m.")
    quat: _Field[_F64] = _Field("Placement from the parent frame: rotation as a quaternion (w, x, y, z), dimensionless.")
    axis: _Field[_F64] = _Field("The joint's unit axis in its frame, (3,) dimensionless.")
    mass: _Field[float] = _Field("The link's mass, kg.")
    com: _Field[_F64] = _Field("The link's centre of mass in the joint's moving frame, (3,) m.")
    inertia: _Field[_F64] = _Field("The link's inertia about its centre of mass, (3, 3) kg·m².")
    range: _Field[_F64] = _Field("The joint's range (min, max), rad.")
    armature: _Field[float] = _Field("The drive's rotor inertia seen at the joint, kg·m².")
    viscous: _Field[float] = _Field("Viscous friction at the joint, N·m·s/rad.")
    coulomb: _Field[_F64] = _Field("Coulomb friction (+, −), N·m.")
    stiction: _Field[_F64] = _Field("Stiction (+, −), N·m.")
    max_torque: _Field[float] = _Field("The drive's largest torque, N·m.")
    no_load_speed: _Field[float] = _Field("The drive's no-load speed, rad/s.")
    brake_torque: _Field[float] = _Field("The brake's holding torque, N·m.")
    backlash: _Field[float] = _Field("The gear's backlash, rad.")


class PayloadDescription(_Record):
    """The load at the flange in ``PlantDescription.payload`` (kg, m, kg·m²)."""

    __slots__ = ()

    mass: _Field[float] = _Field("Mass, kg.")
    com: _Field[_F64] = _Field("Centre of mass in the flange frame, (3,) m.")
    inertia: _Field[_F64] = _Field("Inertia about the centre of mass, (3, 3) kg·m².")


class PlantDescription(_Record):
    """The arm a plant simulates, as plain data (``Plant.describe()``, for exporting it, e.g. to
    MJCF): lengths in m, masses in kg, inertias in kg·m², limits in rad, rad/s and N·m. ``to_dict()`` gives the earlier nested dict (the joints and payload as dicts)."""

    __slots__ = ("_joints", "_payload")
    _joints: list[JointDescription]
    _payload: PayloadDescription

    def _build(self) -> None:
        object.__setattr__(self, "_joints", [JointDescription._from_dict(j) for j in self._d["joints"]])
        object.__setattr__(self, "_payload", PayloadDescription._from_dict(self._d["payload"]))

    @property
    def joints(self) -> list[JointDescription]:
        """The joints from the base out (placements in m, masses in kg, limits in rad, N·m, rad/s): a new list."""
        return list(self._joints)

    @property
    def payload(self) -> PayloadDescription:
        """The load at the flange (kg, m, kg·m²)."""
        return self._payload

    flange_pos: _Field[_F64] = _Field("The flange's placement from the last joint's frame: translation, (3,) m.")
    flange_quat: _Field[_F64] = _Field("The flange's placement: rotation as a quaternion (w, x, y, z), dimensionless.")
    gravity: _Field[_F64] = _Field("Gravity in the base frame, (3,) m/s².")

    def to_dict(self) -> dict[str, Any]:
        """The earlier nested dict (new dicts: the joints' and the payload's too), SI units as the attributes' (m, kg, kg·m², rad, N·m)."""
        d = dict(self._d)
        d["joints"] = [dict(j) for j in d["joints"]]
        d["payload"] = dict(d["payload"])
        return d

    def _shown(self) -> list[tuple[str, Any]]:
        return [("joints", [j.name for j in self._joints]), ("flange_pos", self._d["flange_pos"]), ("gravity", self._d["gravity"]),
                ("payload_mass", self._d["payload"]["mass"])]


# ---------------------------------------------------------------------------------------------
# gains


class JointGains:
    """The PID gains of one joint (``Controller.gains_in_force``): ``kp`` on the integrated
    velocity error (the position error), N·m/rad; ``ki`` on its integral, N·m/(rad·s); ``kd`` on
    the velocity error, N·m·s/rad. Immutable; equal to another with the same three gains."""

    __slots__ = ("_kp", "_ki", "_kd")
    _kp: float
    _ki: float
    _kd: float

    def __init__(self, kp: float, ki: float, kd: float) -> None:
        object.__setattr__(self, "_kp", float(kp))
        object.__setattr__(self, "_ki", float(ki))
        object.__setattr__(self, "_kd", float(kd))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("armctl.JointGains is immutable")

    @property
    def kp(self) -> float:
        """Proportional gain, on the integrated velocity error (the position error), N·m/rad."""
        return self._kp

    @property
    def ki(self) -> float:
        """Integral gain, on the double integral of the velocity error, N·m/(rad·s)."""
        return self._ki

    @property
    def kd(self) -> float:
        """Derivative gain, on the velocity error, N·m·s/rad."""
        return self._kd

    def to_dict(self) -> dict[str, float]:
        """``{"kp": N·m/rad, "ki": N·m/(rad·s), "kd": N·m·s/rad}``."""
        return {"kp": self.kp, "ki": self.ki, "kd": self.kd}

    def __reduce__(self) -> tuple[Any, ...]:
        return (JointGains, (self.kp, self.ki, self.kd))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, JointGains):
            return NotImplemented
        return (self.kp, self.ki, self.kd) == (other.kp, other.ki, other.kd)

    def __hash__(self) -> int:
        return hash((self.kp, self.ki, self.kd))

    def __repr__(self) -> str:
        return f"JointGains(kp={self.kp:.6g} N·m/rad, ki={self.ki:.6g} N·m/(rad·s), kd={self.kd:.6g} N·m·s/rad)"
