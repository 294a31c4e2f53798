# Type stubs of the native module `armctl._native` (crates/armctl-py/src/*.rs), for mypy,
# pyright and editors. Written by hand from the Rust bindings; tests/test_stubs.py checks that
# every public name and member of the runtime module is here (and nothing else), that each
# callable's parameter names and defaults match the runtime signature, that real values have the
# annotated types, and that `mypy --strict` accepts typed use and refuses wrong use.
#
# SI units throughout: rad (m for a prismatic joint), rad/s, rad/s², rad/s³ (jerk), N·m (N), kg, m, s.
# Vectors in: any array-like (list, tuple, numpy array of any real dtype). Arrays out: float64
# numpy arrays unless stated.

import os
import sys
from collections.abc import Iterable, Sequence
from typing import Any, Literal, TypedDict, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from armctl._results import (
    ControlState,
    Evaluation,
    Event,
    JointGains,
    Move,
    PlantDescription,
    PlantState,
)

if sys.version_info >= (3, 11):
    from typing import Required, Unpack
else:
    from typing_extensions import Required, Unpack

_F64 = NDArray[np.float64]
_Bool = NDArray[np.bool_]

_Sync = Literal["paper", "exact"]
_Shape = Literal["spread", "trapezoid"]
_SensorSide = Literal["motor", "link"]
_ControlState = Literal["idle", "moving", "hovering", "holding", "fault"]
_JointKind = Literal["revolute", "prismatic"]
_PlanErrorKind = Literal["invalid_input", "out_of_reach", "illogical", "infeasible_duration"]
_ScenarioErrorKind = Literal["io", "syntax", "unknown_key", "wrong_type", "missing_key", "invalid_value", "illegal_move"]
_Path = str | os.PathLike[str]

# A flange pose: a 4×4 homogeneous matrix (translation in m), or (position (3,) m, quaternion (w, x, y, z)).
_Pose = ArrayLike | tuple[ArrayLike, ArrayLike]
# A payload for Plant(payload=...): (mass kg, com (3,) m) or with an inertia (6 components or 3×3, kg·m²).
_Payload = tuple[float, ArrayLike] | tuple[float, ArrayLike, ArrayLike]
# A water tank: ((xmin, ymin, zmin) m, (xmax, ymax, zmax) m, linear_drag N·s/m[, quadratic_drag N·s²/m²]).
_Tank = tuple[ArrayLike, ArrayLike, float] | tuple[ArrayLike, ArrayLike, float, float]
# Mass properties: (mass kg, centre of mass (3,) m, inertia about the centre of mass (3, 3) kg·m²).
_Inertia = tuple[float, _F64, _F64]

__version__: str
CONTROL_STATES: list[_ControlState]
# Every fault event's "cause" (the run log's fault "reason" names the same), in the core's order.
FAULT_CAUSES: list[str]

# ---------------------------------------------------------------------------------------------
# errors

class Error(ValueError):
    """The base of every error armctl raises (a ValueError), with `.joint` and `.setting`."""

    joint: int | None
    setting: str | None

class PlanError(Error):
    """A refused plan: `.joint` (None for an option out of range) and `.kind`."""

    kind: _PlanErrorKind | None

class ModelError(Error):
    """An arm model could not be built or changed (bad URDF, bad parameter, bad payload)."""

class KinematicsError(Error):
    """Forward or inverse kinematics refused its input or has no answer."""

class IkError(KinematicsError):
    """Inverse kinematics has no answer (out of reach, out of range, no convergence)."""

class DynamicsError(Error):
    """The rigid-body dynamics refused its input or has no answer (a singular mass matrix)."""

class SimError(Error):
    """The simulated plant refused a call or its step diverged (the state was kept)."""

class ControlError(Error):
    """The controller refused a call or a setting; the controller is left as it was."""

class ScenarioError(Error):
    """A scenario file was refused, with the message `armctl run` prints: `.file`, `.line` and `.column` (from 1; 0: no place), `.key` ("" for none), `.kind`."""

    file: str
    line: int
    column: int
    key: str
    kind: _ScenarioErrorKind | None

class FileError(OSError, Error):
    """A file armctl was to read or write could not be (a scenario file, a run log, its folder): an OSError too, naming the path."""

# ---------------------------------------------------------------------------------------------
# planning

class Trajectory:
    """A synchronised plan of up to 12 joints (rad or m, rad/s, rad/s², s)."""

    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def duration(self) -> float:
        """Common duration, s."""
    @property
    def min_durations(self) -> _F64:
        """Each joint's own minimum time, s: `dof` entries."""
    @property
    def blocked_intervals(self) -> list[tuple[float, float] | None]:
        """Each joint's blocked interval of durations `(start s, end s)`, or None."""
    @property
    def final_position(self) -> _F64:
        """Final positions, rad (m)."""
    @property
    def final_velocity(self) -> _F64:
        """Final velocities each joint really ends with, rad/s (m/s)."""
    @property
    def relaxed(self) -> _Bool:
        """Which joints gave up final velocity."""
    @property
    def daring(self) -> bool:
        """Whether any joint moves faster than `daring_fraction` of its velocity limit."""
    @property
    def daring_joints(self) -> _Bool:
        """Per joint: moves faster than `daring_fraction` of its velocity limit."""
    @property
    def overspeed_joints(self) -> _Bool:
        """Per joint: faster than both its start and final velocities (`forbid_overspeed` could not keep the band)."""
    @property
    def extended(self) -> bool:
        """Whether the paper policy had to lengthen the time-to-go."""
    @property
    def position_extrema(self) -> _F64:
        """Lowest and highest position of each joint during the motion, rad (m): `(dof, 2)`."""
    def at_time(self, t: float) -> tuple[_F64, _F64, _F64]:
        """State at time `t` (s): (position rad, velocity rad/s, acceleration rad/s²); raises PlanError for NaN."""
    def sample(self, ts: ArrayLike) -> tuple[_F64, _F64, _F64]:
        """States at the times `ts` (s): (P rad, V rad/s, A rad/s²), each `(len(ts), dof)`."""
    def segments(self, joint: int) -> _F64:
        """One joint's constant-acceleration segments: `(k, 4)` rows [start s, position rad, velocity rad/s, acceleration rad/s²]."""

class Planner:
    """A reusable planner: the options of `armctl.plan` parsed once, then `plan(...)` per call."""

    def __init__(
        self,
        sync: _Sync = "paper",
        shape: _Shape = "spread",
        daring_fraction: float = 0.8,
        reject_illogical: bool = True,
        forbid_overspeed: bool = False,
    ) -> None:
        """Options as `armctl.plan`; a bad `sync` or `shape` raises PlanError."""
    @overload
    def plan(
        self,
        position: ArrayLike,
        velocity: ArrayLike,
        target_position: ArrayLike,
        target_velocity: ArrayLike,
        max_velocity: ArrayLike,
        max_acceleration: ArrayLike,
        position_limits: ArrayLike | None = None,
        min_velocity: ArrayLike | None = None,
        min_acceleration: ArrayLike | None = None,
        *,
        acceleration: ArrayLike | None = None,
        target_acceleration: ArrayLike | None = None,
        max_jerk: None = None,
        phase: Literal[False] = False,
    ) -> Trajectory:
        """Plans one motion with this planner's options (rad, rad/s, rad/s²; `min_velocity` rad/s and `min_acceleration` rad/s²: negative per-direction lower limits, None = symmetric); with `max_jerk` (rad/s³) third order, a JerkTrajectory (`acceleration`, `target_acceleration` rad/s²; the planner's shape, daring_fraction and forbid_overspeed must be their defaults); without it a non-zero acceleration is refused; raises PlanError."""
    @overload
    def plan(
        self,
        position: ArrayLike,
        velocity: ArrayLike,
        target_position: ArrayLike,
        target_velocity: ArrayLike,
        max_velocity: ArrayLike,
        max_acceleration: ArrayLike,
        position_limits: ArrayLike | None = None,
        min_velocity: ArrayLike | None = None,
        min_acceleration: ArrayLike | None = None,
        *,
        acceleration: ArrayLike | None = None,
        target_acceleration: ArrayLike | None = None,
        max_jerk: ArrayLike,
        phase: bool = False,
    ) -> JerkTrajectory:
        """Plans one third-order motion with this planner's sync and reject_illogical (rad, rad/s, `acceleration` and `target_acceleration` rad/s², `max_jerk` rad/s³): a JerkTrajectory; raises PlanError."""

@overload
def plan(
    position: ArrayLike,
    velocity: ArrayLike,
    target_position: ArrayLike,
    target_velocity: ArrayLike,
    max_velocity: ArrayLike,
    max_acceleration: ArrayLike,
    position_limits: ArrayLike | None = None,
    sync: _Sync | None = None,
    shape: _Shape = "spread",
    daring_fraction: float = 0.8,
    reject_illogical: bool | None = None,
    forbid_overspeed: bool = False,
    min_velocity: ArrayLike | None = None,
    min_acceleration: ArrayLike | None = None,
    *,
    acceleration: ArrayLike | None = None,
    target_acceleration: ArrayLike | None = None,
    max_jerk: None = None,
    phase: Literal[False] = False,
    waypoints: None = None,
    waypoint_velocities: None = None,
) -> Trajectory:
    """Plans a synchronised motion of 1 to 12 joints (rad, rad/s, rad/s²; limits `(dof, 2)` rad; `min_velocity` rad/s and `min_acceleration` rad/s²: negative per-direction lower limits, None = symmetric); with `max_jerk` (rad/s³) third order, a JerkTrajectory; with `waypoints` (rad) a movement through them; without `max_jerk` a non-zero `acceleration` or `target_acceleration` (rad/s²) is refused; raises PlanError."""
@overload
def plan(
    position: ArrayLike,
    velocity: ArrayLike,
    target_position: ArrayLike,
    target_velocity: ArrayLike,
    max_velocity: ArrayLike,
    max_acceleration: ArrayLike,
    position_limits: ArrayLike | None = None,
    sync: _Sync | None = None,
    shape: Literal["spread"] = "spread",
    daring_fraction: float = 0.8,
    reject_illogical: bool | None = None,
    forbid_overspeed: Literal[False] = False,
    min_velocity: ArrayLike | None = None,
    min_acceleration: ArrayLike | None = None,
    *,
    acceleration: ArrayLike | None = None,
    target_acceleration: ArrayLike | None = None,
    max_jerk: ArrayLike,
    phase: bool = False,
    waypoints: None = None,
    waypoint_velocities: None = None,
) -> JerkTrajectory:
    """Plans a synchronised third-order (jerk-limited) motion of 1 to 12 joints from (`position` rad, `velocity` rad/s, `acceleration` rad/s²) to (`target_position`, `target_velocity`, `target_acceleration`) within the velocity (rad/s), acceleration (rad/s²) and jerk (`max_jerk`, rad/s³) limits: a JerkTrajectory; `phase=True`: on the straight line through joint space where the start and target states lie along it. No shape, daring or overspeed in third order: `shape`, `daring_fraction` and `forbid_overspeed` other than their defaults raise PlanError; so do refused inputs (naming the joint)."""
@overload
def plan(
    position: ArrayLike,
    velocity: ArrayLike,
    target_position: ArrayLike,
    target_velocity: ArrayLike,
    max_velocity: ArrayLike,
    max_acceleration: ArrayLike,
    position_limits: ArrayLike | None = None,
    sync: Literal["exact"] | None = None,
    shape: _Shape = "spread",
    daring_fraction: float = 0.8,
    reject_illogical: Literal[False] | None = None,
    forbid_overspeed: bool = False,
    min_velocity: ArrayLike | None = None,
    min_acceleration: ArrayLike | None = None,
    *,
    acceleration: None = None,
    target_acceleration: None = None,
    max_jerk: None = None,
    phase: Literal[False] = False,
    waypoints: ArrayLike,
    waypoint_velocities: Sequence[ArrayLike | None] | None = None,
) -> WaypointTrajectory:
    """A movement through `waypoints` (rad), as `plan_waypoints` makes it (velocities rad/s, accelerations rad/s²): a WaypointTrajectory."""
@overload
def plan(
    position: ArrayLike,
    velocity: ArrayLike,
    target_position: ArrayLike,
    target_velocity: ArrayLike,
    max_velocity: ArrayLike,
    max_acceleration: ArrayLike,
    position_limits: ArrayLike | None = None,
    sync: Literal["exact"] | None = None,
    shape: Literal["spread"] = "spread",
    daring_fraction: float = 0.8,
    reject_illogical: Literal[False] | None = None,
    forbid_overspeed: Literal[False] = False,
    min_velocity: ArrayLike | None = None,
    min_acceleration: ArrayLike | None = None,
    *,
    acceleration: ArrayLike | None = None,
    target_acceleration: ArrayLike | None = None,
    max_jerk: ArrayLike,
    phase: Literal[False] = False,
    waypoints: ArrayLike,
    waypoint_velocities: Sequence[ArrayLike | None] | None = None,
) -> JerkWaypointTrajectory:
    """A third-order movement through `waypoints` (rad) within the velocity (rad/s), acceleration (rad/s²) and jerk (rad/s³) limits, as `plan_waypoints(..., max_jerk=...)` makes it: a JerkWaypointTrajectory."""

class JerkTrajectory:
    """A synchronised third-order (jerk-limited) plan of up to 12 joints (rad or m, rad/s, rad/s², rad/s³, s): continuous acceleration, bounded jerk."""

    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def duration(self) -> float:
        """Common duration, s."""
    @property
    def min_durations(self) -> _F64:
        """Each joint's own minimum time, s: `dof` entries."""
    @property
    def blocked_intervals(self) -> list[list[tuple[float, float]]]:
        """Per joint, 0 to 2 blocked intervals of durations `(start s, end s)` it cannot take."""
    @property
    def final_position(self) -> _F64:
        """Final positions each joint really ends at, rad (m)."""
    @property
    def final_velocity(self) -> _F64:
        """Final velocities each joint really ends with, rad/s (m/s)."""
    @property
    def final_acceleration(self) -> _F64:
        """Final accelerations each joint really ends with, rad/s² (m/s²)."""
    @property
    def relaxed(self) -> _Bool:
        """Which joints gave up part of their final velocity and acceleration (sync "paper")."""
    @property
    def extended(self) -> bool:
        """Whether the paper policy had to take a duration beyond the slowest joint's minimum time."""
    @property
    def phase_synchronized(self) -> bool:
        """Whether every joint follows the straight line from its start to its target in joint space (rad; `phase=True`)."""
    @property
    def sync(self) -> _Sync:
        """The synchronisation it was planned with: "exact" (every joint on its target at `duration`, s) or "paper"."""
    @property
    def position_extrema(self) -> _F64:
        """Lowest and highest position of each joint during the motion, rad (m): `(dof, 2)`."""
    def at_time(self, t: float) -> tuple[_F64, _F64, _F64, _F64]:
        """State at time `t` (s): (position rad, velocity rad/s, acceleration rad/s², jerk rad/s³); raises PlanError for NaN."""
    def sample(self, ts: ArrayLike) -> tuple[_F64, _F64, _F64, _F64]:
        """States at the times `ts` (s): (P rad, V rad/s, A rad/s², J rad/s³), each `(len(ts), dof)`."""
    def segments(self, joint: int) -> _F64:
        """One joint's constant-jerk segments: `(k, 5)` rows [start s, position rad, velocity rad/s, acceleration rad/s², jerk rad/s³]."""

# ---------------------------------------------------------------------------------------------
# the arm

class Arm:
    """An arm model: kinematics and rigid-body dynamics (m, rad, kg, N·m)."""

    @staticmethod
    def puma560() -> Arm:
        """The PUMA 560 (Corke's toolbox parameters, standard DH)."""
    @staticmethod
    def puma560_modified() -> Arm:
        """The PUMA 560 in modified DH (Armstrong, Khatib & Burdick 1986)."""
    @staticmethod
    def vicarm() -> Arm:
        """The paper's arm, Scheinman's MIT-AI VICARM, as reconstructed."""
    @staticmethod
    def stanford() -> Arm:
        """Scheinman's Stanford arm (RRPRRR; Corke's toolbox parameters)."""
    @staticmethod
    def from_urdf(path: str | os.PathLike[str], tip_link: str | None = None) -> Arm:
        """Load a URDF file: the chain from the root link to `tip_link` (the single leaf if None); raises FileError where the file cannot be read, ModelError naming the element at fault."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def name(self) -> str:
        """The model's name."""
    @property
    def joint_limits(self) -> _F64:
        """Joint ranges, `(dof, 2)` rows [min, max], rad (m); ±inf for none."""
    def fk(self, q: ArrayLike, frame: str | None = None) -> _F64:
        """Flange (or named `frame`) pose in the base frame at positions `q` (rad, m): 4×4 homogeneous (translation in m)."""
    @property
    def frames(self) -> list[str]:
        """The named frames fixed to the arm (a URDF's links); `"flange"` always names the flange."""
    @property
    def locked_joints(self) -> list[str]:
        """URDF joints off the chain, locked at zero and their links lumped (a gripper's fingers)."""
    def link_poses(self, q: ArrayLike) -> _F64:
        """Every joint's moving frame in the base frame at `q` (rad, m): `(dof, 4, 4)` (translations in m)."""
    def jacobian(self, q: ArrayLike, frame: str | None = None) -> _F64:
        """Geometric Jacobian of the flange (or named `frame`) at `q` (rad, m): `(6, dof)`, rows v (m/s) then ω (rad/s) per unit joint velocity."""
    def ik(self, pose: _Pose | None = None, near: ArrayLike | None = None, *, t: _Pose | None = None) -> list[tuple[_F64, str]]:
        """Inverse kinematics for the flange pose `pose` (m): solutions `(q rad, label)`, nearest `near` (rad) first; raises IkError. `t=` is the deprecated name of `pose`."""
    def set_payload(self, mass: float, com: ArrayLike, inertia: ArrayLike) -> None:
        """Attach a load at the flange: `mass` (kg), `com` (m), `inertia` about the COM (6 components or 3×3, kg·m²)."""
    def set_link(self, joint: int, mass: float, com: ArrayLike, inertia: ArrayLike) -> None:
        """Replace joint `joint`'s link: `mass` (kg), `com` (m), `inertia` about the COM (kg·m²), in its moving frame."""
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> _F64:
        """Joint efforts τ = M·q̈ + C·q̇ + g (N·m, N) at `q` (rad, m), `qd` (rad/s, m/s), `qdd` (rad/s², m/s²)."""
    def mass_matrix(self, q: ArrayLike) -> _F64:
        """Joint-space mass matrix M(q) (kg·m², kg·m, kg) at `q` (rad, m): `(dof, dof)`, no rotor inertia."""
    def gravity(self, q: ArrayLike) -> _F64:
        """Gravity efforts g(q) (N·m, N) at positions `q` (rad, m)."""
    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> _F64:
        """Coriolis and centrifugal efforts C(q, q̇)·q̇ (N·m, N) at `q` (rad, m) and `qd` (rad/s, m/s)."""
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, armature: ArrayLike | bool | None = None) -> _F64:
        """Joint accelerations q̈ (rad/s², m/s²) under `tau` (N·m, N); `armature` (kg·m², kg) or True for the model's rotors."""
    def armature(self) -> _F64:
        """Each drive's rotor inertia seen at its joint, Jm·G² (kg·m², kg)."""
    def joint_placements(self) -> _F64:
        """Each joint's placement from the previous joint's frame at zero position: `(dof, 4, 4)` (m)."""
    def joint_axes(self) -> _F64:
        """Each joint's unit axis in its own frame (dimensionless): `(dof, 3)`."""
    def joint_kinds(self) -> list[_JointKind]:
        """Each joint's kind, "revolute" or "prismatic"."""
    def link_inertias(self) -> list[_Inertia]:
        """Each link's `(mass kg, com (3,) m, inertia about the COM (3, 3) kg·m²)` in its joint's moving frame."""
    def payload(self) -> _Inertia:
        """The payload at the flange: `(mass kg, com (3,) m, inertia about the COM (3, 3) kg·m²)`."""
    def flange_placement(self) -> _F64:
        """The fixed 4×4 transform (m) from the last joint's moving frame to the flange."""
    def gravity_vector(self) -> _F64:
        """The model's gravity acceleration in the base frame, m/s² (3,)."""

# ---------------------------------------------------------------------------------------------
# the simulated arm

class Plant:
    """The simulated arm (rad, m, s, N·m); it owns a copy of the arm model and its own payload."""

    def __init__(
        self,
        arm: Arm,
        *,
        dt: float = 1e-3,
        seed: int = 0,
        velocity_noise: float = 0.2,
        noise_floor: float = 1e-3,
        encoder_counts: int | None = 4000,
        sensor_side: _SensorSide = "motor",
        delay_ticks: int = 0,
        payload: _Payload | None = None,
        backlash: bool | float | None = None,
        stiction: bool = True,
        friction: bool = True,
        drives: bool = True,
        brakes: bool = True,
        brakes_engaged: bool = True,
        brake_release_threshold: float | None = 0.5,
        tank: _Tank | None = None,
        q0: ArrayLike | None = None,
        qd0: ArrayLike | None = None,
        substeps: int = 1,
        backlash_substeps: int = 5,
        end_stops: bool = True,
        end_stop_frequency: float = 50.0,
        end_stop_damping_ratio: float = 1.0,
    ) -> None:
        """`dt` s, noise (fraction, rad/s), encoder counts per rev, payload (kg, m, kg·m²), backlash rad, tank (m, N·s/m), q0 rad, qd0 rad/s, end_stop_frequency Hz."""
    def step(self, torque: ArrayLike) -> None:
        """Advance one period (`dt` s) under `torque` (N·m, N; one per joint); raises SimError."""
    @overload
    def measure(self, with_time: Literal[False] = False) -> tuple[_F64, _F64]:
        """What the sensors read: `(position rad, velocity rad/s)`."""
    @overload
    def measure(self, with_time: Literal[True]) -> tuple[float, _F64, _F64]:
        """Deprecated (warns): `measure_with_time()`."""
    @overload
    def measure(self, with_time: bool = False) -> tuple[_F64, _F64] | tuple[float, _F64, _F64]:
        """`(position rad, velocity rad/s)`; `with_time=True` is deprecated: `measure_with_time()`."""
    def measure_with_time(self) -> tuple[float, _F64, _F64]:
        """What the sensors read and when: `(time s, position rad, velocity rad/s)`."""
    @property
    def state(self) -> PlantState:
        """The true state: position, velocity, motor_position, motor_velocity (rad, rad/s), drive_torque, gear_torque, stop_torque (N·m), current (A), brake_engaged, stuck, t (s)."""
    @property
    def t(self) -> float:
        """Simulated time, s."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    def reset(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Put the arm at `q` (rad) with velocities `qd` (rad/s, default zero); time restarts at 0 s."""
    def set_payload(self, mass: float, com: ArrayLike | None = None, inertia: ArrayLike | None = None) -> None:
        """Attach a load at the flange: `mass` (kg), `com` (m), `inertia` about it (6 components or 3×3, kg·m²)."""
    def drop_payload(self) -> None:
        """Let go of the load."""
    def release_brakes(self) -> None:
        """Release every brake."""
    def engage_brakes(self) -> None:
        """Engage every brake."""
    def set_tank(self, tank: _Tank | None = None) -> None:
        """Put the arm in a tank (base frame, m; N·s/m, N·s²/m²), or take it out (None)."""
    def describe(self) -> PlantDescription:
        """The simulated arm as plain data (m, rad, kg, kg·m², N·m, rad/s, m/s²), e.g. for exporting it to MJCF."""
    def snapshot(self) -> PlantSnapshot:
        """Everything that changes as the plant runs, to put back with `restore`."""
    def restore(self, snapshot: PlantSnapshot) -> None:
        """Put the plant back exactly as it was at `snapshot`; raises SimError for another arm's."""
    def mechanical_energy(self) -> float:
        """Kinetic plus gravitational energy of links, rotors and payload, J."""

class PlantSnapshot:
    """A plant's whole changing state at one instant, from `Plant.snapshot()`; opaque but for its time `t` (s)."""

    @property
    def t(self) -> float:
        """Simulated time when the snapshot was taken, s."""

# ---------------------------------------------------------------------------------------------
# control and the experiment loop

class _ObserverOptions(TypedDict, total=False):
    bandwidth: float  # rad/s, the load estimate's
    velocity_bandwidth: float  # rad/s, the velocity estimate's
    tachometer_gain: float  # 1/s
    compensation: float  # 0..1 of the load estimate added to the command

class _ControllerConfig(TypedDict, total=False):
    # the scheme the other settings change: "model" (the default) or "paper"
    scheme: Literal["model", "paper"]
    predict: bool
    observer: bool | _ObserverOptions | None
    identify_payload: bool
    model_feedforward: bool
    # the identified payload's torque (N·m) added to the feed-forward once its estimate is ready
    payload_feedforward: bool
    gain_schedule: bool
    # the PID terms, over each joint's inertia, mapped to torques by the nominal mass matrix
    coupled_feedback: bool
    coupled_rate_limit: float  # fraction of the control rate; 0: no limit
    supervisor_mode: Literal["feasibility", "paper"]
    # servo
    gains: Literal["tuned", "paper", "torque"] | Sequence[Sequence[float]] | NDArray[Any]  # or one (kp N·m/rad, ki N·m/(rad·s), kd N·m·s/rad) per joint
    integral: Literal["strict"] | tuple[Literal["averaged"], float]  # horizon s
    strict_integral_when_holding: bool
    smoothing: Literal["off"] | tuple[Literal["velocity", "command"], int] | None  # memory length ≤ 32
    velocity_source: Literal["tachometer", "encoder", "observer"]
    gravity_feedforward: bool
    acceleration_feedforward: bool
    bumpless_time_constant: float  # s
    integral_deadband: float  # rad
    integral_closing_horizon: float  # s
    # supervisor
    supervisor: bool
    alarm_action: Literal["replan", "abort"]
    ease: float
    min_fraction: float
    max_replans: int
    replan_latency: float  # s
    forbid_overspeed: bool
    min_samples: int
    state_samples: int
    alarm_error: ArrayLike | None  # rad per joint
    saturation_ticks: int
    # planner
    sync: _Sync
    shape: _Shape
    daring_fraction: float
    reject_illogical: bool
    plan_forbid_overspeed: bool
    # limits
    acceleration_margin: float
    acceleration_defaults: Literal["start_pose", "per_move"]
    stale_after: float  # s
    max_torque_rate: ArrayLike  # N·m/s, one per joint
    max_jerk: ArrayLike | Literal["second_order"] | None  # rad/s³, one per joint
    stall_ticks: int
    arrival_position: float  # rad
    arrival_velocity: float  # rad/s

class PayloadEstimate:
    """What the payload identification makes of the load at the flange (kg, m, kg·m²)."""
    @property
    def mass(self) -> float:
        """Mass, kg."""
    @property
    def com(self) -> _F64:
        """Centre of mass in the flange frame, (3,) m."""
    @property
    def inertia(self) -> _F64 | None:
        """Inertia about the centre of mass, (6,) kg·m², or None."""
    @property
    def mass_std(self) -> float:
        """Standard deviation of the mass, kg."""
    @property
    def com_std(self) -> _F64:
        """Standard deviations of the centre of mass, (3,) m."""
    @property
    def updates(self) -> int:
        """Ticks of data the estimate was made from (a count, dimensionless; at 1 kHz each is 1e-3 s of motion)."""

class Controller:
    """The paper's controller for one arm: servo, tracking supervisor and motion queue (rad, rad/s, rad/s², N·m, s)."""

    def __init__(
        self,
        arm: Arm,
        dt: float = 0.001,
        max_velocity: ArrayLike | None = None,
        max_acceleration: ArrayLike | None = None,
        max_torque: ArrayLike | None = None,
        **config: Unpack[_ControllerConfig],
    ) -> None:
        """`dt` s; limits per joint (rad/s, rad/s², N·m; None: from the arm); `**config`: the core's ControllerConfig."""
    def move_to(self, position: ArrayLike, velocity: ArrayLike | None = None) -> Move:
        """Queue a move to `position` (rad) arriving with `velocity` (rad/s; None: at rest); returns its `Move` (`id`, `trajectory`, `duration` s, `target` rad)."""
    def move_to_pose(self, pose: _Pose, frame: str | None = None) -> Move:
        """Queue a move of the flange (or named `frame` on the last link) to `pose` (base frame, m) through inverse kinematics, arriving at rest; returns its `Move` (`target` the solution, rad)."""
    def update(self, t: float, position: ArrayLike, velocity: ArrayLike, measurement_time: float | None = None) -> _F64:
        """One tick at time `t` (s) with the measured `position` (rad), `velocity` (rad/s): the torque command (N·m)."""
    def clear_fault(self) -> None:
        """Leave a fault: forget the queue and hold where the arm was last measured."""
    @property
    def state(self) -> ControlState:
        """The state after the last call, a `ControlState` (a str enum equal to its name: "idle", "moving", "hovering", "holding" or "fault"; rad, rad/s)."""
    @property
    def events(self) -> list[Event]:
        """Every event since construction, oldest first (`Event`s with `t` s, `kind`, …): a new list."""
    def events_since(self, k: int) -> list[Event]:
        """The events after the first `k` (a count, dimensionless): `events[k:]` without copying the rest (times in s); raises ControlError for a negative `k`."""
    def gains_in_force(self, joint: int) -> JointGains | None:
        """The gains the servo applied to `joint` at the last tick: `kp` N·m/rad, `ki` N·m/(rad·s), `kd` N·m·s/rad; None for a joint not below `dof`."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def dt(self) -> float:
        """Control period, s."""
    @property
    def max_velocity(self) -> _F64:
        """Velocity limits each move starts with, rad/s."""
    @property
    def max_acceleration(self) -> _F64:
        """Acceleration limits each move starts with, rad/s² (zeros until the first `update` when from the model)."""
    @property
    def max_torque(self) -> _F64:
        """Torque limits, N·m."""
    @property
    def limits_in_force(self) -> tuple[_F64, _F64]:
        """The limits in force for the move now followed: `(velocity rad/s, acceleration rad/s²)`."""
    @property
    def acceleration_limits_in_force(self) -> tuple[_F64, _F64]:
        """The acceleration limits in force towards + and towards − (rad/s², both positive)."""
    @property
    def alarm_error(self) -> _F64:
        """The alarm limits on the integrated error, rad."""
    @property
    def reference(self) -> tuple[_F64, _F64, _F64]:
        """The reference of the last tick: `(position rad, velocity rad/s, acceleration rad/s²)`."""
    @property
    def integrated_error(self) -> _F64:
        """Each joint's integrated velocity error (planned minus measured position) at the last tick, rad."""
    @property
    def double_integral(self) -> _F64:
        """Each joint's double integral of the velocity error at the last tick, rad·s."""
    @property
    def saturation(self) -> _F64:
        """Whether each joint's last command was clamped: +1 upper limit, −1 lower, 0 inside."""
    @property
    def last_command(self) -> _F64:
        """The last torque command, N·m."""
    @property
    def switched(self) -> bool:
        """Whether the last tick replaced the reference."""
    @property
    def wants_brakes(self) -> bool:
        """Whether the controller asks for the brakes (measurements lost, commands fading to zero)."""
    @property
    def queued(self) -> int:
        """Moves waiting behind the one followed."""
    @property
    def payload_estimate(self) -> PayloadEstimate | None:
        """The payload identification's estimate (mass kg, centre of mass m), or None before the data tell the mass."""
    @property
    def trajectory(self) -> Trajectory | JerkTrajectory:
        """The plan now followed (time 0 is when it started)."""
    @property
    def third_order(self) -> bool:
        """Whether moves are planned third order (jerk-limited, rad/s³ bounded): `max_jerk` given, or `max_torque_rate` (N·m/s)."""
    @property
    def max_jerk(self) -> _F64:
        """The jerk limits moves are planned with, rad/s³ (zeros in second order, and before the first `update` where derived)."""

class Log:
    """What `simulate` recorded, one row per tick: `(ticks,)` or `(ticks, dof)` arrays (s, rad, rad/s, rad/s², N·m)."""

    @property
    def time(self) -> _F64:
        """Plant time at which each command was computed, s: `(ticks,)`."""
    @property
    def measurement_time(self) -> _F64:
        """Time of the reading the controller used, s: `(ticks,)`."""
    @property
    def measured_position(self) -> _F64:
        """Measured joint positions the controller read, rad: `(ticks, dof)`."""
    @property
    def measured_velocity(self) -> _F64:
        """Measured joint velocities the controller read, rad/s: `(ticks, dof)`."""
    @property
    def planned_position(self) -> _F64:
        """The controller's reference position, rad: `(ticks, dof)`."""
    @property
    def planned_velocity(self) -> _F64:
        """The controller's reference velocity, rad/s: `(ticks, dof)`."""
    @property
    def planned_acceleration(self) -> _F64:
        """The controller's reference acceleration, rad/s²: `(ticks, dof)`."""
    @property
    def integrated_error(self) -> _F64:
        """Integrated velocity error (planned minus measured position), rad: `(ticks, dof)`."""
    @property
    def command(self) -> _F64:
        """Torque commands, N·m: `(ticks, dof)`."""
    @property
    def saturation(self) -> _F64:
        """Whether each command was clamped at the drive's limit in N·m (+1 upper, −1 lower, 0 inside): `(ticks, dof)`."""
    @property
    def state(self) -> NDArray[np.uint8]:
        """The controller's state after each tick as codes (dimensionless): `ControlState.code` (0 idle … 4 fault), indices into `state_names`: `(ticks,)`."""
    @property
    def switched(self) -> _Bool:
        """Whether each tick replaced the reference: `(ticks,)`."""
    @property
    def link_position(self) -> _F64:
        """True link positions at the command, rad: `(ticks, dof)`."""
    @property
    def link_velocity(self) -> _F64:
        """True link velocities at the command, rad/s: `(ticks, dof)`."""
    @property
    def motor_position(self) -> _F64:
        """True rotor positions in joint units, rad: `(ticks, dof)`."""
    @property
    def motor_velocity(self) -> _F64:
        """True rotor velocities in joint units, rad/s: `(ticks, dof)`."""
    @property
    def drive_torque(self) -> _F64:
        """Torque the drives delivered over each period's last sub-step, N·m: `(ticks, dof)`."""
    @property
    def events(self) -> list[Event]:
        """The run's events, as `Controller.events` (`Event`s with `t` s, `kind`, …)."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def state_names(self) -> list[_ControlState]:
        """The names of the codes in `state`: idle, moving, hovering, holding, fault."""
    def states(self) -> list[ControlState]:
        """The state of each tick (one per `time`, s) as `ControlState` members (each equal to its name)."""
    @property
    def sensor_side(self) -> _SensorSide:
        """The side the plant's sensors are on: "motor" or "link"."""
    def __len__(self) -> int:
        """Number of ticks."""
    def write_csv(self, ticks: _Path, events: _Path) -> None:
        """Write the ticks and events as the CSV files `armctl run` writes (units in the header: s, rad, rad/s, rad/s², N·m); the folder must exist; raises FileError."""
    def write_mcap(self, path: _Path) -> None:
        """Write the MCAP file `armctl run` writes (log time the tick's time in ns; rad, rad/s, N·m; metadata with dt in s); the folder must exist; raises FileError."""

# A move for simulate: a dict, or a tuple (position, velocity, at) with the last two optional.
class _Move(TypedDict, total=False):
    position: Required[ArrayLike]  # rad
    velocity: ArrayLike | None  # rad/s; None: at rest
    at: float  # s of plant time; default 0

def simulate(
    plant: Plant,
    controller: Controller,
    moves: Iterable[_Move | tuple[ArrayLike] | tuple[ArrayLike, ArrayLike | None] | tuple[ArrayLike, ArrayLike | None, float]],
    duration: float | None = None,
) -> Log:
    """Run `controller` against `plant` tick by tick, the moves (rad, rad/s) at their times (s), for `duration` s (None: until settled)."""

def run_scenario(path: _Path, out: _Path | None = None) -> Log:
    """Run a scenario file as `armctl run` does and return its Log (s, rad, rad/s, N·m); with `out`, write ticks.csv, events.csv, run.mcap there; raises ScenarioError, FileError."""

def evaluate(
    log: Log,
    target: ArrayLike,
    start: ArrayLike | None = None,
    sensor_side: _SensorSide | None = None,
    position_tolerance: float = 1e-3,
    velocity_tolerance: float = 0.01,
) -> Evaluation:
    """Judge a `Log` on the plant's true state against `target` (rad) within `position_tolerance` (rad) and `velocity_tolerance` (rad/s)."""

def oracle_time_scale(plant: Plant, trajectory: Trajectory) -> float | None:
    """The smallest uniform slow-down k ≥ 1 (dimensionless) the plant's true arm can follow `trajectory` at; None past 1000."""

def critical_payload(
    plant: Plant,
    trajectory: Trajectory,
    com: ArrayLike | None = None,
    inertia: ArrayLike | None = None,
    max_mass: float = 100.0,
) -> float | None:
    """The smallest payload mass (kg) at `com` (m) with `inertia` per kg (kg·m²/kg) that makes `trajectory` infeasible; None up to `max_mass` kg."""

# ---------------------------------------------------------------------------------------------
# plants armctl does not simulate (MuJoCo, hardware), and the MJCF writer

class ExternalRun:
    """The experiment loop for a plant the caller steps, recorded as `simulate` records (s, rad, rad/s, N·m)."""

    def __init__(
        self,
        controller: Controller,
        moves: Iterable[_Move | tuple[ArrayLike] | tuple[ArrayLike, ArrayLike | None] | tuple[ArrayLike, ArrayLike | None, float]],
        duration: float | None = None,
        sensor_side: _SensorSide = "link",
    ) -> None:
        """`moves` as `simulate` takes them (`at` in s), `duration` s (None: until settled, at most 30 s)."""
    @property
    def dt(self) -> float:
        """The control period, s."""
    @property
    def finished(self) -> bool:
        """Whether the run has ended (every move held 0.3 s, or `duration` s reached)."""
    def log(self) -> Log:
        """The run so far as a `Log` (s, rad, rad/s, N·m)."""
    def tick(
        self,
        t: float,
        position: ArrayLike,
        velocity: ArrayLike,
        link_position: ArrayLike,
        link_velocity: ArrayLike,
        drive_torque: ArrayLike,
        *,
        motor_position: ArrayLike | None = None,
        motor_velocity: ArrayLike | None = None,
        measurement_time: float | None = None,
    ) -> _F64:
        """One period at plant time `t` (s) on the reading (rad, rad/s) and true state (rad, rad/s, N·m): the torques (N·m)."""
    def __len__(self) -> int:
        """Ticks recorded."""

def to_mjcf(
    arm: Arm,
    payload: float | tuple[float, ArrayLike, ArrayLike] | None = None,
    *,
    repair_inertia: bool = False,
    timestep: float = 1e-3,
) -> str:
    """MJCF text of `arm` with `payload` (kg, m, kg·m²) at the flange; MuJoCo's `timestep` s; raises ModelError."""

# ---------------------------------------------------------------------------------------------
# the benchmark grid (armctl.sweep)

class SweepError(Error):
    """A benchmark grid was refused; `.setting` names the grid's setting at fault."""

SWEEP_CSV_HEADER: str

# (arm, start rad, move sets as (position rad, velocity rad/s) lists, set, λ, medium, noise, controllers)
_MoveSets = list[list[tuple[list[float], list[float] | None]]]
_SweepPoint = tuple[str, list[float], _MoveSets, int, float, str, float, list[str]]

def sweep_plan(
    arm: str,
    start: Sequence[float],
    sets: Sequence[int],
    payloads: Sequence[float],
    media: Sequence[str],
    noise: Sequence[float],
    controllers: Sequence[str],
    seed: int,
) -> list[_SweepPoint]:
    """The grid's points in canonical order (λ dimensionless, noise a fraction of speed, start rad); raises SweepError."""

def sweep_point(
    arm: str,
    start: Sequence[float],
    move_sets: _MoveSets,
    set: int,
    lam: float,
    medium: str,
    noise: float,
    controllers: Sequence[str],
) -> tuple[list[dict[str, Any]], list[str], str | None]:
    """Run one grid point: rows (SI units: kg, s, rad, N·m), their CSV lines, or why it was skipped."""

# --- waypoints (armctl.plan_waypoints) ---------------------------------------------------------

class WaypointTrajectory:
    """A movement through waypoints: sections of synchronised plans, continuous in position and velocity (rad or m, rad/s, rad/s², s)."""

    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def duration(self) -> float:
        """Total duration, s."""
    @property
    def sections(self) -> list[tuple[float, Trajectory]]:
        """The sections in order as `(start_time s, Trajectory)`; each Trajectory runs on its own clock from 0."""
    @property
    def waypoint_times(self) -> _F64:
        """When each waypoint is passed, s."""
    @property
    def waypoint_velocities(self) -> _F64:
        """The velocities each waypoint is passed with (given or chosen), rad/s: `(waypoints, dof)`."""
    @property
    def evaluations(self) -> int:
        """Planner calls the choice of the pass-through velocities made (a count, dimensionless)."""
    def at_time(self, t: float) -> tuple[_F64, _F64, _F64]:
        """State at time `t` (s): (position rad, velocity rad/s, acceleration rad/s²); raises PlanError for NaN."""
    def sample(self, ts: ArrayLike) -> tuple[_F64, _F64, _F64]:
        """States at the times `ts` (s): (P rad, V rad/s, A rad/s²), each `(len(ts), dof)`."""

class JerkWaypointTrajectory:
    """A third-order movement through waypoints: sections of jerk-limited plans, continuous in position, velocity and acceleration (rad or m, rad/s, rad/s², rad/s³, s)."""

    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def duration(self) -> float:
        """Total duration, s."""
    @property
    def sections(self) -> list[tuple[float, JerkTrajectory]]:
        """The sections in order as `(start_time s, JerkTrajectory)`; each runs on its own clock from 0."""
    @property
    def waypoint_times(self) -> _F64:
        """When each waypoint is passed, s."""
    @property
    def waypoint_velocities(self) -> _F64:
        """The velocities each waypoint is passed with (given or chosen), rad/s: `(waypoints, dof)`."""
    @property
    def waypoint_accelerations(self) -> _F64:
        """The accelerations each waypoint is passed with (chosen), rad/s²: `(waypoints, dof)`."""
    @property
    def evaluations(self) -> int:
        """Planner calls the choice of the pass-through states made (a count, dimensionless)."""
    def at_time(self, t: float) -> tuple[_F64, _F64, _F64, _F64]:
        """State at time `t` (s): (position rad, velocity rad/s, acceleration rad/s², jerk rad/s³); raises PlanError for NaN."""
    def sample(self, ts: ArrayLike) -> tuple[_F64, _F64, _F64, _F64]:
        """States at the times `ts` (s): (P rad, V rad/s, A rad/s², J rad/s³), each `(len(ts), dof)`."""

@overload
def plan_waypoints(
    position: ArrayLike,
    target_position: ArrayLike,
    waypoints: ArrayLike,
    max_velocity: ArrayLike,
    max_acceleration: ArrayLike,
    velocity: ArrayLike | None = None,
    target_velocity: ArrayLike | None = None,
    waypoint_velocities: Sequence[ArrayLike | None] | None = None,
    min_velocity: ArrayLike | None = None,
    min_acceleration: ArrayLike | None = None,
    position_limits: ArrayLike | None = None,
    shape: _Shape = "spread",
    sweeps: int = 4,
    *,
    acceleration: ArrayLike | None = None,
    target_acceleration: ArrayLike | None = None,
    max_jerk: None = None,
) -> WaypointTrajectory:
    """Plans one movement through up to 32 waypoints (rad), each passed exactly, the pass-through velocities (rad/s) chosen for the least total time unless given; raises PlanError (with `.waypoint` and `.setting` for a bad waypoint)."""
@overload
def plan_waypoints(
    position: ArrayLike,
    target_position: ArrayLike,
    waypoints: ArrayLike,
    max_velocity: ArrayLike,
    max_acceleration: ArrayLike,
    velocity: ArrayLike | None = None,
    target_velocity: ArrayLike | None = None,
    waypoint_velocities: Sequence[ArrayLike | None] | None = None,
    min_velocity: ArrayLike | None = None,
    min_acceleration: ArrayLike | None = None,
    position_limits: ArrayLike | None = None,
    shape: Literal["spread"] = "spread",
    sweeps: int = 4,
    *,
    acceleration: ArrayLike | None = None,
    target_acceleration: ArrayLike | None = None,
    max_jerk: ArrayLike,
) -> JerkWaypointTrajectory:
    """Plans one third-order movement through up to 32 waypoints (rad) within the velocity (rad/s), acceleration (rad/s²) and jerk (`max_jerk`, rad/s³) limits, from `acceleration` to `target_acceleration` (rad/s²), the pass-through velocities and accelerations chosen for the least total time; raises PlanError."""
