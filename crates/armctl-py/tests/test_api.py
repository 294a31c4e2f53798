"""Python, one way everywhere (issue 6, item 12): one vector reader, one exception tree, numpy
arrays out, `__all__`, docstrings with units. Each test names the wrong code it would catch."""

import inspect
import re

import numpy as np
import pytest

import armctl

Q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
SUBCLASSES = ["PlanError", "ModelError", "KinematicsError", "IkError", "DynamicsError", "SimError", "ControlError", "ScenarioError",
              "FileError"]


def test_exception_tree():
    # Catches an exception class made straight from ValueError (not under armctl.Error), a
    # class that is missing, or IkError taken out from under KinematicsError.
    assert issubclass(armctl.Error, ValueError)
    for name in SUBCLASSES:
        cls = getattr(armctl, name)
        assert issubclass(cls, armctl.Error) and issubclass(cls, ValueError), name
        assert cls.__module__ == "armctl", name
        assert cls.__doc__, name
    assert issubclass(armctl.IkError, armctl.KinematicsError)
    # a file that cannot be read or written is caught as an OSError too (with its errno)
    assert issubclass(armctl.FileError, OSError) and not issubclass(armctl.ScenarioError, OSError)
    # the class-level defaults: an error that names no joint says None, not AttributeError
    assert armctl.Error.joint is None and armctl.Error.setting is None and armctl.PlanError.kind is None
    assert armctl.ScenarioError.kind is None and armctl.ScenarioError.key == "" and armctl.ScenarioError.line == 0


def raised(f, *args, **kwargs):
    with pytest.raises(armctl.Error) as ei:
        f(*args, **kwargs)
    return ei.value


def test_each_module_raises_its_class_with_the_joint():
    # Catches a core error mapped to the wrong class, or to the right class without `.joint`
    # (each call below has its joint at a different index, so a constant would not pass).
    arm = armctl.Arm.puma560()
    e = raised(armctl.plan, [0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [0.0, -0.5], [1.0, 1.0], [1.0, 1.0])
    assert type(e) is armctl.PlanError and e.joint == 1 and e.kind == "illogical" and isinstance(e.kind, str)
    e = raised(arm.fk, [0.0, 0.0, 0.0, float("nan"), 0.0, 0.0])
    assert type(e) is armctl.KinematicsError and e.joint == 3
    far = np.eye(4)
    far[2, 3] = 5.0
    e = raised(arm.ik, far)
    assert type(e) is armctl.IkError and isinstance(e, armctl.KinematicsError)
    e = raised(arm.gravity, [0.0, float("inf"), 0.0, 0.0, 0.0, 0.0])
    assert type(e) is armctl.DynamicsError and e.joint == 1
    e = raised(arm.set_payload, -1.0, [0, 0, 0], np.eye(3) * 1e-3)
    assert type(e) is armctl.ModelError and "mass" in str(e)
    plant = armctl.Plant(arm)
    e = raised(plant.step, [0.0, 0.0, float("nan"), 0.0, 0.0, 0.0])
    assert type(e) is armctl.SimError and e.joint == 2
    e = raised(armctl.Plant, arm, sensor_side="elbow")
    assert type(e) is armctl.SimError and e.setting == "sensor_side"
    ctl = armctl.Controller(armctl.Arm.vicarm())
    e = raised(ctl.update, 0.0, Q0, [0.0] * 4)
    assert type(e) is armctl.ControlError and e.joint == 4 and "velocity has 4 entries" in str(e)
    e = raised(armctl.Planner, sync="fast")
    assert type(e) is armctl.PlanError and e.setting == "sync" and e.kind == "invalid_input" and e.joint is None


def strided(values, dtype=float):
    """`values` as a non-contiguous view (every other entry of a bigger array)."""
    big = np.zeros(2 * len(values), dtype=dtype)
    big[::2] = values
    view = big[::2]
    assert not view.flags["C_CONTIGUOUS"]
    return view


def reversed_view(values):
    """`values` as a view with a negative stride."""
    a = np.array(values[::-1], dtype=float)[::-1]
    assert a.strides[0] < 0
    return a


def column(values):
    """`values` as a column of a row-major 2-D array (a stride of a whole row)."""
    m = np.zeros((len(values), 3))
    m[:, 1] = values
    return m[:, 1]


FORMS = {
    "list of floats": lambda v: [float(x) for x in v],
    "tuple": tuple,
    "list of ints": lambda v: [int(x) for x in v],
    "int64 array": lambda v: np.array(v, dtype=np.int64),
    "int32 array": lambda v: np.array(v, dtype=np.int32),
    "float32 array": lambda v: np.array(v, dtype=np.float32),
    "strided array": strided,
    "strided int array": lambda v: strided(v, np.int64),
    "negative stride": reversed_view,
    "column of a 2-D array": column,
    "big-endian array": lambda v: np.array(v, dtype=">f8"),
    "generator": lambda v: (float(x) for x in v),
}


@pytest.mark.parametrize("form", FORMS, ids=list(FORMS))
def test_every_function_reads_every_form_of_vector(form):
    # Catches a reader that needs a contiguous float64 array (`as_slice` fails on views, a
    # float64-only cast refuses integer dtypes) or a function that kept its own reader. Integer
    # values so that every dtype holds them exactly: the answers must be bit-identical.
    make = FORMS[form]
    q, ones = [0, 1, -1, 0, 2, 0], [1, 1, 1, 1, 1, 1]
    arm = armctl.Arm.puma560()
    assert np.array_equal(arm.fk(make(q)), arm.fk(np.array(q, float)))
    assert np.array_equal(arm.jacobian(make(q)), arm.jacobian(np.array(q, float)))
    assert np.array_equal(arm.gravity(make(q)), arm.gravity(np.array(q, float)))
    assert np.array_equal(arm.inverse_dynamics(make(q), make(ones), make(ones)), arm.inverse_dynamics(q, ones, ones))
    tr = armctl.plan(make([0, 0]), make([0, 0]), make([1, 2]), make([0, 0]), make([1, 1]), make([1, 1]))
    assert tr.duration == armctl.plan([0.0, 0.0], [0.0, 0.0], [1.0, 2.0], [0.0, 0.0], [1.0, 1.0], [1.0, 1.0]).duration
    a, b = armctl.Plant(arm, seed=1), armctl.Plant(arm, seed=1)
    a.step(make([0, 40, 5, 0, 0, 0]))
    b.step([0.0, 40.0, 5.0, 0.0, 0.0, 0.0])
    assert np.array_equal(a.state.position, b.state.position)
    vic = armctl.Arm.vicarm()
    c1, c2 = armctl.Controller(vic), armctl.Controller(vic)
    p = [0, 0, -1, 0, 0, 0]
    for k, c in enumerate((c1, c2)):
        c.update(0.0, make(p) if k == 0 else np.array(p, float), np.zeros(6))
        # (where it was, turning at 1 rad/s: integer values, and no 1 rad jump in a tick, which
        # would be an encoder glitch)
        tau = c.update(0.001, make(p) if k == 0 else np.array(p, float), make(ones) if k == 0 else np.ones(6))
        if k == 0:
            first = tau
    assert np.array_equal(first, tau) and np.any(first != 0)


def test_vector_errors_name_the_argument_and_the_joint():
    # Catches length checks left to the core (its messages do not name the Python argument
    # nor, for kinematics, the joint), a 2-D array silently flattened, strings read as numbers.
    arm = armctl.Arm.puma560()
    e = raised(arm.fk, [0.0] * 5)
    assert type(e) is armctl.KinematicsError and e.joint == 5 and "q has 5 entries, the arm has 6 joints" in str(e)
    e = raised(armctl.Plant(arm).step, np.zeros(7))
    assert type(e) is armctl.SimError and e.joint == 6 and "torque has 7 entries" in str(e)
    e = raised(arm.mass_matrix, np.zeros((2, 6)))
    assert type(e) is armctl.DynamicsError and "one-dimensional" in str(e) and "shape (2, 6)" in str(e)
    e = raised(armctl.plan, [0.0] * 3, [0.0] * 3, [1.0] * 2, [0.0] * 3, [1.0] * 3, [1.0] * 3)
    assert e.joint == 2 and "target_position has 2 joints, position has 3" in str(e)
    e = raised(armctl.plan, *([np.zeros(13)] * 6))
    assert type(e) is armctl.PlanError and e.joint == 12 and "at most 12 joints" in str(e)
    with pytest.raises(TypeError, match=r"q\[2\]: expected a number, got str"):
        arm.gravity([0.0, 0.0, "x", 0.0, 0.0, 0.0])
    with pytest.raises(TypeError, match="q: expected a sequence of numbers"):
        arm.gravity(0.5)
    with pytest.raises(TypeError, match="complex|dtype"):
        arm.gravity(np.zeros(6, dtype=complex))
    with pytest.raises(TypeError, match="dtype"):
        arm.gravity(np.zeros(6, dtype=bool))


def test_matrices_and_poses_accept_arrays_and_sequences():
    # Catches a pose reader that only takes nested lists, or reads a (position, quaternion)
    # pair as (x, y, z, w) instead of (w, x, y, z).
    arm = armctl.Arm.puma560()
    q = np.array([0.1, 0.7, -2.4, 0.3, 0.6, -0.2])
    t = arm.fk(q)
    as_fortran = np.asfortranarray(t)
    nested = t.tolist()
    for form in (t, as_fortran, nested, tuple(map(tuple, nested))):
        sols = arm.ik(form, near=q)
        assert np.allclose(sols[0][0], q, atol=1e-8)
    w, x, y, z = rotation_to_quaternion(t[:3, :3])
    sols = arm.ik((t[:3, 3], [w, x, y, z]), near=q)
    assert np.allclose(sols[0][0], q, atol=1e-8)
    with pytest.raises(armctl.KinematicsError, match="norm"):
        arm.ik((t[:3, 3], [2 * w, 2 * x, 2 * y, 2 * z]))
    lim = np.array([[-1.0, 2.0], [-1.0, 2.0]])
    tr = armctl.plan([0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [1.0, 1.0], [1.0, 1.0], position_limits=lim.T.copy().T)
    assert tr.duration == pytest.approx(2.0)
    e = raised(armctl.plan, [0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [1.0, 1.0], [1.0, 1.0], position_limits=[(-1, 2)] * 3)
    assert e.joint == 2


def rotation_to_quaternion(r):
    w = np.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return w, x, y, z


def test_numeric_results_are_numpy_arrays():
    # Catches a getter left returning a Python list (min_durations did).
    tr = armctl.plan([0.0, 0.0], [1.0, 0.0], [0.5, 0.2], [1.0, 0.0], [1.0, 1.0], [1.0, 1.0])
    for name, dtype, shape in [
        ("min_durations", np.float64, (2,)),
        ("final_position", np.float64, (2,)),
        ("final_velocity", np.float64, (2,)),
        ("relaxed", np.bool_, (2,)),
        ("daring_joints", np.bool_, (2,)),
        ("overspeed_joints", np.bool_, (2,)),
        ("position_extrema", np.float64, (2, 2)),
    ]:
        v = getattr(tr, name)
        assert isinstance(v, np.ndarray) and v.dtype == dtype and v.shape == shape, name
    seg = tr.segments(0)
    assert isinstance(seg, np.ndarray) and seg.shape[1] == 4
    plant = armctl.Plant(armctl.Arm.puma560())
    s = plant.state
    for key in ("position", "velocity", "motor_position", "motor_velocity", "drive_torque", "current", "gear_torque", "brake_engaged", "stuck"):
        assert isinstance(getattr(s, key), np.ndarray) and getattr(s, key).shape == (6,), key
    d = plant.describe()
    assert isinstance(d.joints[0].inertia, np.ndarray) and d.joints[0].inertia.shape == (3, 3)
    assert isinstance(d.gravity, np.ndarray)
    ctl = armctl.Controller(armctl.Arm.vicarm())
    ctl.update(0.0, Q0, np.zeros(6))
    for name in ("max_velocity", "max_acceleration", "max_torque", "integrated_error", "alarm_error", "saturation", "last_command"):
        v = getattr(ctl, name)
        assert isinstance(v, np.ndarray) and v.shape == (6,), name
    assert all(isinstance(v, np.ndarray) for v in ctl.reference)


def test_all_is_the_public_api():
    # Catches a public name missing from __all__, or a name in __all__ that does not exist.
    names = [n for n in dir(armctl) if not n.startswith("_")]
    public = {n for n in names if n != "armctl" and not inspect.ismodule(getattr(armctl, n))}
    assert set(armctl.__all__) - {"__version__"} == public
    ns = {}
    exec("from armctl import *", ns)
    assert set(armctl.__all__) <= set(ns)


# Members that carry no physical quantity, so their docstrings need no unit.
UNITLESS = {
    "dof", "name", "__version__", "CONTROL_STATES", "FAULT_CAUSES", "state", "state_names", "states", "sensor_side",
    "daring", "extended", "relaxed", "daring_joints", "overspeed_joints", "switched", "wants_brakes",
    "queued", "clear_fault", "release_brakes", "engage_brakes", "drop_payload", "joint_kinds",
    "snapshot", "puma560", "puma560_modified", "vicarm", "stanford", "from_urdf", "blocked_intervals",
    "events", "saturation", "trajectory", "Planner", "Error", "describe", "restore", "frames", "locked_joints",
}
# A unit as a word of its own: rad, rad/s, rad/s², m, m/s, s, kg, kg·m², N·m, N, J, or
# "dimensionless" said outright.
UNIT = re.compile(r"(?<![\w'·/])(rad(/s²?)?|m(/s²?)?|s|kg(·m²)?|N·m(·s)?|N|J|dimensionless)(?![\w])")


def public_members(obj):
    for name, value in vars(obj).items():
        if name.startswith("_"):
            continue
        yield name, value


def test_every_public_name_has_a_docstring_with_units():
    # Catches a binding added without a docstring, or with one that gives no unit for the
    # numbers it takes or returns.
    missing, unitless = [], []
    for name in armctl.__all__:
        obj = getattr(armctl, name)
        if name in ("__version__", "CONTROL_STATES", "FAULT_CAUSES") or (isinstance(obj, type) and issubclass(obj, Exception)):
            continue
        doc = (obj.__doc__ or "").strip()
        if not doc:
            missing.append(name)
        elif name not in UNITLESS and not UNIT.search(doc):
            unitless.append(name)
        if isinstance(obj, type):
            for mname, member in public_members(obj):
                mdoc = (getattr(member, "__doc__", None) or "").strip()
                if not mdoc:
                    missing.append(f"{name}.{mname}")
                elif mname not in UNITLESS and not UNIT.search(mdoc):
                    unitless.append(f"{name}.{mname}")
    assert not missing, f"no docstring: {missing}"
    assert not unitless, f"no unit in the docstring: {unitless}"
