"""armctl: motion control for robot manipulators, after D. C. Blanchard's *Digital Control of a
Six-Axis Manipulator* (MIT AI Lab, 1976).

SI units throughout: positions in rad (m for a prismatic joint), velocities in rad/s, accelerations
in rad/s², efforts in N·m (N), masses in kg, lengths in m, times in s.

* Planning: :func:`plan`, :class:`Planner`, :class:`Trajectory`; with ``max_jerk`` (rad/s³) :func:`plan`
  plans third order (continuous acceleration, bounded jerk) and returns a :class:`JerkTrajectory`.
* The arm: :class:`Arm` (models, kinematics, rigid-body dynamics).
* The simulated arm: :class:`Plant`, :class:`PlantSnapshot`.
* Control: :class:`Controller` (servo, tracking supervisor, motion queue), :func:`simulate` (the
  closed loop against a plant, recorded in a :class:`Log`), :func:`evaluate`, and the oracle's
  :func:`oracle_time_scale` and :func:`critical_payload`.
* Typed results: :class:`Event` (``Controller.events``, ``Log.events``), :class:`Move`
  (``Controller.move_to``), :class:`ControlState` (``Controller.state``; a ``str`` enum equal to
  the state's name; ``Log.state`` holds its ``code``), :class:`JointGains`
  (``Controller.gains_in_force``), :class:`Evaluation` (:func:`evaluate`), :class:`PlantState`
  (``Plant.state``) and :class:`PlantDescription` (``Plant.describe()``). Each has attributes,
  a readable ``repr`` and ``to_dict()`` (the plain dict earlier releases returned);
  ``result["key"]`` still works for one release with a ``DeprecationWarning``.
* Scenarios and logs: :func:`run_scenario` runs a scenario file as ``armctl run`` does (the CLI's
  own reader; with ``out``, the same ``ticks.csv``, ``events.csv`` and ``run.mcap``, byte for
  byte); ``Log.write_csv`` and ``Log.write_mcap`` write any :class:`Log` in those formats.
* Other plants: :class:`ExternalRun` runs the controller against a plant the caller steps
  (hardware, another simulator), recorded in the same :class:`Log`; :mod:`armctl.mujoco` writes
  an arm as a MuJoCo model (``to_mjcf``, ``load``) and drives it with the controller
  (``drive``); MuJoCo is an optional dependency, imported only by ``load`` and ``drive``.
* Figures: :func:`plot` draws a :class:`Log` with matplotlib (an optional dependency).

Inputs: every vector argument takes a list, a tuple or a 1-D numpy array of any real dtype
(strided or not); its length is checked against the arm. Outputs: numeric results are numpy
arrays.

Errors: every error armctl raises is an :class:`Error`, itself a ``ValueError``, with ``.joint``
(the joint at fault, from 0, or None) and ``.setting`` (the keyword argument at fault, or None)::

    Error(ValueError)
    ├── PlanError        .kind: "invalid_input" | "out_of_reach" | "illogical" | "infeasible_duration"
    ├── ModelError
    ├── KinematicsError
    │   └── IkError
    ├── DynamicsError
    ├── SimError
    ├── ControlError
    ├── ScenarioError    .file, .line, .column, .key, .kind: a refused scenario file
    └── FileError        also an OSError (.errno, .strerror, .filename): a file that cannot be read or written

A value that is not a number at all (a string where a vector belongs) raises ``TypeError``.
"""

from armctl import _native
from armctl._native import (
    CONTROL_STATES,
    FAULT_CAUSES,
    Arm,
    ControlError,
    Controller,
    DynamicsError,
    PayloadEstimate,
    Error,
    ExternalRun,
    FileError,
    IkError,
    JerkTrajectory,
    JerkWaypointTrajectory,
    KinematicsError,
    Log,
    ModelError,
    PlanError,
    Planner,
    Plant,
    PlantSnapshot,
    ScenarioError,
    SimError,
    Trajectory,
    WaypointTrajectory,
    critical_payload,
    evaluate,
    oracle_time_scale,
    plan,
    plan_waypoints,
    run_scenario,
    simulate,
)

from armctl._results import (
    ControlState,
    Evaluation,
    Event,
    JointDescription,
    JointGains,
    Move,
    PayloadDescription,
    PlantDescription,
    PlantState,
)
from armctl._plotting import plot
from armctl import mujoco  # noqa: E402  (the MuJoCo bridge; MuJoCo itself is imported on use)

__version__ = _native.__version__

__all__ = [
    # planning
    "plan",
    "Planner",
    "Trajectory",
    "JerkTrajectory",
    "JerkWaypointTrajectory",
    "plan_waypoints",
    "WaypointTrajectory",
    # the arm
    "Arm",
    # the simulated arm
    "Plant",
    "PlantSnapshot",
    # control and the experiment loop
    "Controller",
    "PayloadEstimate",
    "simulate",
    "Log",
    "ExternalRun",
    "evaluate",
    "oracle_time_scale",
    "critical_payload",
    "CONTROL_STATES",
    # typed results
    "ControlState",
    "Event",
    "Move",
    "JointGains",
    "Evaluation",
    "PlantState",
    "PlantDescription",
    "JointDescription",
    "PayloadDescription",
    "FAULT_CAUSES",
    # scenario files and run logs (armctl run)
    "run_scenario",
    # figures (matplotlib, optional)
    "plot",
    # errors
    "Error",
    "PlanError",
    "ModelError",
    "KinematicsError",
    "IkError",
    "DynamicsError",
    "SimError",
    "ControlError",
    "ScenarioError",
    "FileError",
    "__version__",
]

from armctl.sweep import SweepError, SweepGrid, SweepTable, sweep  # noqa: E402  (the benchmark grid on any Executor)
__all__ += ["sweep", "SweepGrid", "SweepTable", "SweepError"]
