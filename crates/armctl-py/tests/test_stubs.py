"""The type stubs (python/armctl/_native.pyi) against the runtime module (issue 9, item 3).

The stub is written by hand; these tests keep it honest. Each test names the wrong stub it
catches. The stub is read with `ast` (never imported), the runtime through `inspect`.
"""

import ast
import inspect
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import armctl
from armctl import _native

PACKAGE = Path(armctl.__file__).resolve().parent
# The committed stub when the source tree is here (what a change is made to), else the installed one.
SOURCE_STUB = Path(__file__).resolve().parents[1] / "python" / "armctl" / "_native.pyi"
STUB_PATH = SOURCE_STUB if SOURCE_STUB.exists() else PACKAGE / "_native.pyi"
TREE = ast.parse(STUB_PATH.read_text(encoding="utf-8"), filename=str(STUB_PATH))

# Dunders every class has, or that a stub leaves to `object`; any other dunder a class defines
# (`__len__`, `__iter__`, `__getitem__`, ...) must be in the stub.
IGNORED_DUNDERS = {
    "__doc__", "__module__", "__new__", "__init__", "__repr__", "__str__", "__dict__", "__weakref__",
    "__text_signature__", "__qualname__", "__firstlineno__", "__static_attributes__",
}
MODULE_PUBLIC_DUNDERS = {"__version__"}


# ---------------------------------------------------------------------------------------------
# the stub, as a table


class Member:
    """One name of the stub: its kind and its def nodes (several for an @overload)."""

    def __init__(self, kind, nodes=(), annotation=None, doc=None, cls=None):
        self.kind, self.nodes, self.annotation, self.doc, self.cls = kind, list(nodes), annotation, doc, cls


def _decorators(fn):
    return {d.id if isinstance(d, ast.Name) else d.attr if isinstance(d, ast.Attribute) else None for d in fn.decorator_list}


def _table(body, in_class):
    out = {}
    for node in body:
        if isinstance(node, ast.FunctionDef):
            decos = _decorators(node)
            if "property" in decos:
                kind = "property"
            elif "staticmethod" in decos:
                kind = "staticmethod"
            elif "classmethod" in decos:
                kind = "classmethod"
            else:
                kind = "method" if in_class else "function"
            m = out.setdefault(node.name, Member(kind))
            assert m.kind == kind, f"{node.name}: overloads of different kinds"
            m.nodes.append(node)
            m.doc = m.doc or ast.get_docstring(node)
        elif isinstance(node, ast.ClassDef):
            out[node.name] = Member("class", [node], doc=ast.get_docstring(node), cls=_table(node.body, True))
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = Member("attribute", annotation=node.annotation)
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                if isinstance(t, ast.Name):
                    out[t.id] = Member("alias", annotation=node.value)
    return out


STUB = _table(TREE.body, in_class=False)
# Classes the stub imports from the package's own Python modules (the typed results of
# armctl._results): name -> the runtime class, for checking values against them.
IMPORTED = {
    alias.asname or alias.name: getattr(__import__(node.module, fromlist=[alias.name]), alias.name)
    for node in TREE.body if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("armctl.")
    for alias in node.names
}


def _public(name, dunders=()):
    return not name.startswith("_") or name in dunders


def stub_public(table, in_class):
    if in_class:
        return {n for n in table if _public(n) or (n.startswith("__") and n.endswith("__") and n not in IGNORED_DUNDERS)}
    return {n for n, m in table.items() if _public(n, MODULE_PUBLIC_DUNDERS) and m.kind != "alias"}


# ---------------------------------------------------------------------------------------------
# the runtime, as a table


def runtime_kind(owner, name):
    v = inspect.getattr_static(owner, name)
    if isinstance(v, staticmethod):
        return "staticmethod"
    if isinstance(v, classmethod) or type(v).__name__ == "classmethod_descriptor":
        return "classmethod"
    if isinstance(v, property) or inspect.isgetsetdescriptor(v) or inspect.ismemberdescriptor(v):
        return "property"
    if inspect.isroutine(v):
        return "method"
    return "attribute"


def runtime_members(cls):
    return {
        n for n in vars(cls)
        if _public(n) or (n.startswith("__") and n.endswith("__") and n not in IGNORED_DUNDERS)
    }


def runtime_module_names():
    return {n for n in vars(_native) if _public(n, MODULE_PUBLIC_DUNDERS)}


# ---------------------------------------------------------------------------------------------
# 1. names: every public runtime name has a stub, and nothing in the stub is invented


def test_every_runtime_name_has_a_stub_and_vice_versa():
    # Catches a binding added in Rust (a function, class or constant) and not to the stub, or a
    # stub entry left behind after the binding was renamed or removed.
    runtime, stub = runtime_module_names(), stub_public(STUB, in_class=False)
    assert runtime - stub == set(), f"no stub for: {sorted(runtime - stub)}"
    assert stub - runtime == set(), f"in the stub but not at runtime: {sorted(stub - runtime)}"


def test_kinds_agree():
    # Catches a class stubbed as a function, a constant as a function, and (per member) a
    # property stubbed as a method (`arm.dof()` would type-check and fail), a method as a
    # property, a static constructor stubbed without @staticmethod.
    wrong = []
    for name in runtime_module_names():
        obj, m = getattr(_native, name), STUB[name]
        kind = "class" if isinstance(obj, type) else "function" if callable(obj) else "attribute"
        if kind != m.kind:
            wrong.append(f"{name}: runtime {kind}, stub {m.kind}")
    for cname, m in STUB.items():
        if m.kind != "class" or cname.startswith("_"):
            continue
        cls = getattr(_native, cname)
        for mname in runtime_members(cls) & stub_public(m.cls, in_class=True):
            rk, sk = runtime_kind(cls, mname), m.cls[mname].kind
            if rk != sk:
                wrong.append(f"{cname}.{mname}: runtime {rk}, stub {sk}")
    assert not wrong, wrong


def test_every_member_has_a_stub_and_vice_versa():
    # Catches a method or property added to a class in Rust (or `__len__`) and not to its stub,
    # or a stub member that the class does not have (a typo, a removed method).
    missing, extra = [], []
    for cname in runtime_module_names():
        cls = getattr(_native, cname)
        if not isinstance(cls, type):
            continue
        runtime, stub = runtime_members(cls), stub_public(STUB[cname].cls, in_class=True)
        missing += [f"{cname}.{n}" for n in sorted(runtime - stub)]
        extra += [f"{cname}.{n}" for n in sorted(stub - runtime)]
    assert not missing, f"no stub for: {missing}"
    assert not extra, f"in the stub but not at runtime: {extra}"


def test_exception_bases_agree():
    # Catches a stub that puts IkError under Error instead of KinematicsError, or an exception
    # stubbed as a subclass of Exception rather than ValueError (an `except ValueError` that a
    # type checker would then call unreachable).
    for name in runtime_module_names():
        obj = getattr(_native, name)
        if not (isinstance(obj, type) and issubclass(obj, BaseException)):
            continue
        bases = [b.id if isinstance(b, ast.Name) else ast.unparse(b) for b in STUB[name].nodes[0].bases]
        assert bases == [b.__name__ for b in obj.__bases__], name


# ---------------------------------------------------------------------------------------------
# 2. signatures: parameter names, kinds and defaults equal the runtime's


P = inspect.Parameter


def stub_params(fn, drop_first):
    a = fn.args
    positional = [(x, P.POSITIONAL_ONLY) for x in a.posonlyargs] + [(x, P.POSITIONAL_OR_KEYWORD) for x in a.args]
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    out = [(x.arg, k, d) for (x, k), d in zip(positional, defaults)]
    if drop_first:
        out = out[1:]
    if a.vararg:
        out.append((a.vararg.arg, P.VAR_POSITIONAL, None))
    out += [(x.arg, P.KEYWORD_ONLY, d) for x, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.kwarg:
        out.append((a.kwarg.arg, P.VAR_KEYWORD, None))
    return out


def runtime_params(obj, drop_first):
    params = list(inspect.signature(obj).parameters.values())
    if drop_first:
        params = params[1:]
    # pyo3 writes `$self` as a positional-only first parameter and every other as
    # positional-or-keyword unless after `*`; the stub writes them the same way
    return [(p.name, p.kind, p.default) for p in params]


def _kind(k):
    return {P.POSITIONAL_ONLY: P.POSITIONAL_OR_KEYWORD}.get(k, k)


def compare(label, stub_fns, runtime):
    """The differences between the stub's def(s) and the runtime's parameters."""
    problems = []
    shape = [(n, _kind(k)) for n, k, _ in runtime]
    has_default = {n for n, _, d in runtime if d is not P.empty}
    stub_defaulted = set()
    for fn, params in stub_fns:
        if [(n, _kind(k)) for n, k, _ in params] != shape:
            problems.append(f"{label}: stub ({', '.join(n for n, _, _ in params)}) vs runtime ({', '.join(n for n, _ in shape)})")
            continue
        for (n, _, sd), (_, _, rd) in zip(params, runtime):
            if sd is None:
                continue
            stub_defaulted.add(n)
            if rd is P.empty:
                problems.append(f"{label}: `{n}` has a default in the stub, none at runtime")
                continue
            try:
                value = ast.literal_eval(sd)
            except ValueError:
                continue
            # `...` at runtime: pyo3 could not write the Rust default as a literal (Some(4000))
            if rd is not Ellipsis and value is not Ellipsis and (type(value) is not type(rd) or value != rd):
                problems.append(f"{label}: `{n}` defaults to {value!r} in the stub, {rd!r} at runtime")
    if not problems and stub_defaulted != has_default:
        problems.append(f"{label}: defaults at runtime for {sorted(has_default)}, in the stub for {sorted(stub_defaulted)}")
    return problems


def callables():
    """(label, stub Member, runtime object, is_method) for every public callable."""
    for name in sorted(runtime_module_names()):
        obj, m = getattr(_native, name), STUB[name]
        if m.kind == "function":
            yield name, m, obj, False
        elif m.kind == "class" and not issubclass(obj, BaseException):
            for mname in sorted(runtime_members(obj)):
                sm = m.cls.get(mname)
                if sm is not None and sm.kind in ("method", "staticmethod", "classmethod"):
                    yield f"{name}.{mname}", sm, getattr(obj, mname), sm.kind == "method"


def test_parameters_match_the_runtime_signatures():
    # Catches a renamed parameter (`plan(..., synchronization=)` in the stub while the binding
    # takes `sync=`), a parameter missing or extra, one with a default in the stub and none in
    # Rust (or the reverse), a stale default value (`daring_fraction=0.8` changed in Rust), and
    # a keyword-only marker lost (`Plant(arm, *, dt=...)`).
    problems = []
    for label, m, obj, is_method in callables():
        fns = [(fn, stub_params(fn, drop_first=is_method)) for fn in m.nodes]
        problems += compare(label, fns, runtime_params(obj, drop_first=is_method))
    assert not problems, "\n".join(problems)


def test_constructors_match():
    # Catches a class whose constructor is missing from the stub (mypy would then accept
    # `Planner()` with any arguments... and refuse every keyword), an `__init__` stubbed on a class
    # Python cannot construct (`Trajectory()` raises TypeError), or constructor parameters that
    # differ from `#[new]`'s signature.
    problems = []
    for name in sorted(runtime_module_names()):
        cls, m = getattr(_native, name), STUB[name]
        if not isinstance(cls, type) or issubclass(cls, BaseException):
            continue
        init = m.cls.get("__init__")
        constructible = getattr(cls, "__text_signature__", None) is not None
        if not constructible:
            with pytest.raises(TypeError):
                cls()
            if init is not None:
                problems.append(f"{name}: the stub has __init__, the class cannot be constructed")
            continue
        if init is None:
            problems.append(f"{name}: no __init__ in the stub for a constructible class")
            continue
        fns = [(fn, stub_params(fn, drop_first=True)) for fn in init.nodes]
        problems += compare(f"{name}.__init__", fns, runtime_params(cls, drop_first=False))
    assert not problems, "\n".join(problems)


def test_controller_config_keys_are_the_runtime_settings():
    # Catches a `Controller(**config)` setting added to (or removed from) the binding's SETTINGS
    # and not to the stub's `_ControllerConfig`: mypy would refuse a valid keyword or accept a
    # dead one. The runtime names its settings in the TypeError for an unknown keyword.
    with pytest.raises(TypeError) as ei:
        armctl.Controller(armctl.Arm.vicarm(), not_a_setting=1)
    settings = set(re.search(r"the settings are: ([^)]*)", str(ei.value)).group(1).split(", "))
    stub = {n for n in STUB["_ControllerConfig"].cls}
    assert stub == settings, (sorted(stub - settings), sorted(settings - stub))


# ---------------------------------------------------------------------------------------------
# 3. docstrings: one per public stub entry, with a unit where the runtime's has one

UNIT = re.compile(r"(?<![\w'·/])(rad(/s²?)?|m(/s²?)?|s|kg(·m²)?|N·m(·s)?|N|J|dimensionless)(?![\w])")


def test_stub_docstrings_exist_and_keep_the_units():
    # Catches a stub entry without a docstring (editors show nothing on hover), or one whose
    # docstring dropped the unit the runtime docstring states (a `dt` with no "s").
    missing, unitless = [], []
    entries = []
    for name in sorted(runtime_module_names()):
        m, obj = STUB[name], getattr(_native, name)
        if m.kind in ("class", "function"):
            entries.append((name, m, obj))
        if m.kind == "class":
            for mname in sorted(runtime_members(obj) & set(m.cls)):
                if m.cls[mname].kind != "attribute":
                    entries.append((f"{name}.{mname}", m.cls[mname], inspect.getattr_static(obj, mname)))
    for label, m, obj in entries:
        doc = m.doc or ""
        if not doc.strip():
            missing.append(label)
            continue
        runtime_doc = getattr(obj, "__doc__", None) or ""
        if isinstance(obj, staticmethod):
            runtime_doc = obj.__func__.__doc__ or ""
        if UNIT.search(runtime_doc) and not UNIT.search(doc):
            unitless.append(label)
    assert not missing, f"no docstring in the stub: {missing}"
    assert not unitless, f"the runtime docstring gives a unit, the stub's does not: {unitless}"


# ---------------------------------------------------------------------------------------------
# 4. return types: real values checked against the stub's annotations

ALIASES = {n: m.annotation for n, m in STUB.items() if m.kind == "alias"}
STUB_CLASSES = {n: m for n, m in STUB.items() if m.kind == "class"}
DTYPES = {"float64": np.float64, "bool_": np.bool_, "uint8": np.uint8}


def _name(node):
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return f"{_name(node.value)}.{node.attr}"
    return None


def _typeddict(m):
    keys, required = {}, set()
    total = not any(k.arg == "total" and isinstance(k.value, ast.Constant) and k.value.value is False for k in m.nodes[0].keywords)
    for n, member in m.cls.items():
        ann = member.annotation
        if isinstance(ann, ast.Subscript) and _name(ann.value) in ("Required", "NotRequired"):
            (required.add(n) if _name(ann.value) == "Required" else None)
            ann = ann.slice
        elif total:
            required.add(n)
        keys[n] = ann
    return keys, required


def conforms(value, ann, where):
    """None if `value` is of the type the annotation `ann` (an ast node) names, else why not."""
    if isinstance(ann, ast.Constant) and ann.value is None:
        return None if value is None else f"{where}: {value!r} is not None"
    if isinstance(ann, ast.BinOp) and isinstance(ann.op, ast.BitOr):
        a, b = conforms(value, ann.left, where), conforms(value, ann.right, where)
        return None if a is None or b is None else a
    name = _name(ann)
    if name in ALIASES:
        return conforms(value, ALIASES[name], where)
    if name in ("Any", "object", "ArrayLike"):
        return None
    simple = {"int": int, "float": float, "bool": bool, "str": str}
    if name in simple:
        ok = isinstance(value, simple[name]) and not (name in ("int", "float") and isinstance(value, bool))
        return None if ok else f"{where}: {value!r} ({type(value).__name__}) is not {name}"
    if name in IMPORTED:
        return None if isinstance(value, IMPORTED[name]) else f"{where}: {type(value).__name__} is not {name}"
    if name in STUB_CLASSES:
        m = STUB_CLASSES[name]
        if any(_name(b) == "TypedDict" for b in m.nodes[0].bases):
            if not isinstance(value, dict):
                return f"{where}: {type(value).__name__} is not a dict"
            keys, required = _typeddict(m)
            if not (required <= set(value) <= set(keys)):
                return f"{where}: keys {sorted(value)}, the stub's {name} has {sorted(keys)} ({sorted(required)} required)"
            for k, v in value.items():
                why = conforms(v, keys[k], f"{where}[{k!r}]")
                if why:
                    return why
            return None
        return None if isinstance(value, getattr(_native, name)) else f"{where}: {type(value).__name__} is not {name}"
    if isinstance(ann, ast.Subscript):
        head, args = _name(ann.value), ann.slice
        items = args.elts if isinstance(args, ast.Tuple) else [args]
        if head == "Literal":
            allowed = [ast.literal_eval(i) for i in items]
            return None if value in allowed else f"{where}: {value!r} is not one of {allowed}"
        if head == "NDArray":
            dtype = DTYPES[_name(items[0]).split(".")[-1]]
            ok = isinstance(value, np.ndarray) and value.dtype == dtype
            return None if ok else f"{where}: {type(value).__name__} {getattr(value, 'dtype', '')} is not NDArray[{dtype.__name__}]"
        if head == "list":
            if not isinstance(value, list):
                return f"{where}: {type(value).__name__} is not a list"
            return next((w for i, v in enumerate(value) if (w := conforms(v, items[0], f"{where}[{i}]"))), None)
        if head == "tuple":
            if not isinstance(value, tuple):
                return f"{where}: {type(value).__name__} is not a tuple"
            if len(items) == 2 and isinstance(items[1], ast.Constant) and items[1].value is Ellipsis:
                items = [items[0]] * len(value)
            if len(items) != len(value):
                return f"{where}: a tuple of {len(value)}, the stub says {len(items)}"
            return next((w for i, (v, a) in enumerate(zip(value, items)) if (w := conforms(v, a, f"{where}[{i}]"))), None)
        if head == "dict":
            if not isinstance(value, dict):
                return f"{where}: {type(value).__name__} is not a dict"
            return next((w for k, v in value.items() if (w := conforms(k, items[0], where) or conforms(v, items[1], f"{where}[{k!r}]"))), None)
    raise AssertionError(f"{where}: the test cannot check the annotation {ast.unparse(ann)}")


def returns(m):
    return [fn.returns for fn in m.nodes]


def check(value, m, where):
    whys = [conforms(value, r, where) for r in returns(m)]
    return None if any(w is None for w in whys) else whys[0]


Q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
TARGET = [0.175, 0.475, -0.225, 0.0, 0.0, 0.0]
ARM6 = Path(__file__).resolve().parents[2] / "armctl" / "tests" / "data" / "arm6.urdf"
PAPER = Path(__file__).resolve().parents[3] / "examples" / "scenarios" / "paper.toml"


@pytest.fixture(scope="module")
def world():
    """One of each object, used: a controller that has moved, a log with events."""
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=3, q0=Q0)
    ctl = armctl.Controller(arm)
    log = armctl.simulate(plant, ctl, [{"position": TARGET}], duration=0.2)
    traj = armctl.plan([0.0, 0.0], [0.0, 0.0], [0.2, 0.1], [0.0, 0.3], [1.0, 1.0], [2.0, 2.0])
    ext = armctl.ExternalRun(armctl.Controller(arm), [{"position": TARGET}], duration=0.01)
    z = np.zeros(arm.dof)
    ext.tick(0.0, Q0, z, Q0, z, z)
    # a payload estimate: the PUMA 560 carrying 2 kg through a move
    puma = armctl.Arm.puma560()
    loaded = armctl.Plant(puma, seed=5, q0=Q0)
    loaded.set_payload(2.0, [0.0, 0.0, 0.05], [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0])
    identifying = armctl.Controller(puma)
    armctl.simulate(loaded, identifying, [{"position": [0.5, -0.2, 0.2, 0.0, 0.0, 0.0]}])
    assert identifying.payload_estimate is not None
    return {"Arm": arm, "Plant": plant, "Controller": ctl, "Log": log, "Trajectory": traj,
            "PlantSnapshot": plant.snapshot(), "Planner": armctl.Planner(sync="exact"), "ExternalRun": ext,
            "PayloadEstimate": identifying.payload_estimate,
            "WaypointTrajectory": armctl.plan_waypoints([0.0, 0.0], [1.0, 0.5], [[0.4, 0.3]], [1.0, 1.0], [2.0, 2.0]),
            "JerkWaypointTrajectory": armctl.plan_waypoints([0.0, 0.0], [1.0, 0.5], [[0.4, 0.3]], [1.0, 1.0], [2.0, 2.0], max_jerk=[8.0, 8.0], sweeps=1),
            "JerkTrajectory": _jerk_with_a_blocked_interval()}


def _jerk_with_a_blocked_interval():
    """A third-order plan whose second joint has a blocked interval (fast toward a near target,
    to arrive still moving), so `blocked_intervals` holds a tuple to check."""
    for d in (1.5, 1.8, 2.1, 2.5, 3.0, 4.0):
        tr = armctl.plan([0.0, 0.0], [0.0, 1.5], [0.3, d], [0.0, 1.0], [3.0, 3.0], [1.0, 1.0], sync="exact",
                         acceleration=[0.0, 0.0], target_acceleration=[0.0, 0.2], max_jerk=[5.0, 5.0])
        if tr.blocked_intervals[1]:
            return tr
    raise AssertionError("no blocked interval")


def calls(w, tmp):
    """Sample calls of every callable that needs arguments: label -> list of results (files
    written under `tmp`)."""
    arm, plant, ctl, traj, log = w["Arm"], w["Plant"], w["Controller"], w["Trajectory"], w["Log"]
    spare = armctl.Plant(armctl.Arm.vicarm(), q0=Q0)
    n = arm.dof
    z = np.zeros(n)
    return {
        "plan": [armctl.plan([0.0], [0.0], [1.0], [0.0], [1.0], [1.0], position_limits=[[-2, 2]], sync="exact"),
                 armctl.plan([0.0], [0.0], [1.0], [0.0], [1.0], [1.0], position_limits=[[-2, 2]], sync="exact",
                             acceleration=[0.5], target_acceleration=[0.0], max_jerk=[4.0])],
        "simulate": [armctl.simulate(spare, armctl.Controller(arm), [(TARGET,)], duration=0.01)],
        "run_scenario": [armctl.run_scenario(PAPER), armctl.run_scenario(str(PAPER), out=tmp / "run")],
        "Log.write_csv": [log.write_csv(tmp / "ticks.csv", str(tmp / "events.csv"))],
        "Log.write_mcap": [log.write_mcap(tmp / "run.mcap")],
        "evaluate": [armctl.evaluate(log, TARGET), armctl.evaluate(log, TARGET, start=Q0, sensor_side="link")],
        "oracle_time_scale": [armctl.oracle_time_scale(armctl.Plant(armctl.Arm.vicarm()), ctl.move_to(TARGET).trajectory)],
        "critical_payload": [armctl.critical_payload(armctl.Plant(armctl.Arm.vicarm()), ctl.trajectory, com=[0, 0, 0.05], max_mass=2.0)],
        "Arm.from_urdf": [armctl.Arm.from_urdf(ARM6), armctl.Arm.from_urdf(str(ARM6), tip_link="tool0")],
        "Arm.fk": [arm.fk(Q0)],
        "Arm.link_poses": [arm.link_poses(Q0)],
        "Arm.jacobian": [arm.jacobian(Q0)],
        "Arm.ik": [armctl.Arm.puma560().ik(armctl.Arm.puma560().fk(Q0), near=Q0), arm.ik(arm.fk(Q0))],
        "Arm.set_payload": [armctl.Arm.vicarm().set_payload(1.0, [0, 0, 0.1], [0.01, 0.01, 0.01, 0, 0, 0])],
        "Arm.inverse_dynamics": [arm.inverse_dynamics(Q0, z, z)],
        "Arm.mass_matrix": [arm.mass_matrix(Q0)],
        "Arm.gravity": [arm.gravity(Q0)],
        "Arm.coriolis": [arm.coriolis(Q0, z + 0.1)],
        "Arm.forward_dynamics": [arm.forward_dynamics(Q0, z, z), arm.forward_dynamics(Q0, z, z, armature=True)],
        "Trajectory.at_time": [traj.at_time(0.1)],
        "Trajectory.sample": [traj.sample([0.0, 0.1, 0.2])],
        "Trajectory.segments": [traj.segments(1)],
        "Planner.plan": [w["Planner"].plan([0.0], [0.0], [1.0], [0.0], [1.0], [1.0]),
                         w["Planner"].plan([0.0], [0.0], [1.0], [0.0], [1.0], [1.0], max_jerk=[4.0])],
        "JerkTrajectory.at_time": [w["JerkTrajectory"].at_time(0.1)],
        "JerkTrajectory.sample": [w["JerkTrajectory"].sample([0.0, 0.1, 0.2])],
        "JerkTrajectory.segments": [w["JerkTrajectory"].segments(1)],
        "plan_waypoints": [armctl.plan_waypoints([0.0], [1.0], [[0.5]], [1.0], [1.0], waypoint_velocities=[None], position_limits=[[-2, 2]]),
                           armctl.plan_waypoints([0.0], [1.0], [[0.5]], [1.0], [1.0], acceleration=[0.2], max_jerk=[5.0], sweeps=1)],
        "WaypointTrajectory.at_time": [w["WaypointTrajectory"].at_time(0.1)],
        "WaypointTrajectory.sample": [w["WaypointTrajectory"].sample([0.0, 0.1, 0.2])],
        "JerkWaypointTrajectory.at_time": [w["JerkWaypointTrajectory"].at_time(0.1)],
        "JerkWaypointTrajectory.sample": [w["JerkWaypointTrajectory"].sample([0.0, 0.1, 0.2])],
        "Plant.step": [spare.step(z)],
        "Plant.measure": [spare.measure()],
        "Plant.measure_with_time": [spare.measure_with_time()],
        "Plant.reset": [spare.reset(Q0), spare.reset(Q0, qd=z)],
        "Plant.set_payload": [spare.set_payload(1.0), spare.set_payload(1.0, [0, 0, 0.1], np.eye(3) * 0.01)],
        "Plant.set_tank": [spare.set_tank(((-1, -1, -1), (1, 1, 1), 2.0)), spare.set_tank(None)],
        "Plant.restore": [spare.restore(spare.snapshot())],
        "Controller.move_to": [ctl.move_to(Q0, velocity=None)],
        "Controller.events_since": [ctl.events_since(0), ctl.events_since(2), ctl.events_since(10**6)],
        "Controller.gains_in_force": [ctl.gains_in_force(0), ctl.gains_in_force(arm.dof)],
        "Controller.move_to_pose": [ctl.move_to_pose(arm.fk(TARGET))],
        "Controller.update": [armctl.Controller(arm).update(0.0, Q0, z)],
        "Arm.set_link": [armctl.Arm.vicarm().set_link(1, 2.0, [0.1, 0, 0], [0.01, 0.01, 0.01, 0, 0, 0])],
        "ExternalRun.tick": [w["ExternalRun"].tick(0.001, Q0, z, Q0, z, z, measurement_time=0.001)],
        "to_mjcf": [_native.to_mjcf(arm), _native.to_mjcf(arm, (2.0, [0, 0, 0], [8e-4, 8e-4, 8e-4, 0, 0, 0]), timestep=1e-3)],
        "sweep_plan": [plan_ := _native.sweep_plan("vicarm", list(Q0), [1], [0.0], ["air"], [0.2], ["e"], 1)],
        "sweep_point": [_native.sweep_point(*plan_[0])],
    }


def test_values_have_the_stubs_types(world, tmp_path):
    # Catches a return type the stub gets wrong: an int property typed float, a bool array
    # typed float64 (`relaxed`), `CONTROL_STATES` typed as a tuple when it is a list, a
    # controller state or joint kind outside the stub's Literal, a dict whose keys the stub's
    # TypedDict does not name (`Plant.state`, `describe()`, `evaluate`), `ik` solutions not
    # `(array, str)`. Every property and argument-free method is read on a used object; every
    # callable that needs arguments must have a sample call in `calls` (so a new one cannot go
    # unchecked).
    samples = calls(world, tmp_path)
    wrong, unchecked = [], []
    for name in sorted(runtime_module_names()):
        m, obj = STUB[name], getattr(_native, name)
        if m.kind == "attribute":
            why = conforms(obj, m.annotation, name)
            wrong += [why] if why else []
        elif m.kind == "function":
            if name not in samples:
                unchecked.append(name)
            wrong += [w for v in samples.get(name, []) if (w := check(v, m, f"{name}()"))]
        elif m.kind == "class" and not issubclass(obj, BaseException):
            inst = world[name]
            for mname in sorted(runtime_members(obj)):
                sm, label = m.cls[mname], f"{name}.{mname}"
                if sm.kind == "property":
                    why = conforms(getattr(inst, mname), sm.nodes[0].returns, label)
                    wrong += [why] if why else []
                    continue
                if label in samples:
                    wrong += [w for v in samples[label] if (w := check(v, sm, f"{label}()"))]
                elif all(p.default is not P.empty or p.kind in (P.VAR_KEYWORD, P.VAR_POSITIONAL)
                         for p in list(inspect.signature(getattr(obj, mname)).parameters.values())[sm.kind == "method":]):
                    target = inst if sm.kind == "method" else obj
                    if name == "Plant" and mname in ("drop_payload", "release_brakes", "engage_brakes", "set_tank"):
                        target = armctl.Plant(armctl.Arm.vicarm())  # leave the shared plant as it is
                    why = check(getattr(target, mname)(), sm, f"{label}()")
                    wrong += [why] if why else []
                else:
                    unchecked.append(label)
        elif m.kind == "class":
            for aname, am in m.cls.items():
                if am.kind == "attribute":
                    why = conforms(getattr(obj, aname), am.annotation, f"{name}.{aname}")
                    wrong += [why] if why else []
    assert not unchecked, f"no sample call in calls() for: {unchecked}"
    assert not wrong, "\n".join(wrong)


def _is_dict(ann):
    """Whether a return annotation is a dict (`dict`, `dict[...]`, `Dict[...]`), or a union with one."""
    if isinstance(ann, ast.BinOp) and isinstance(ann.op, ast.BitOr):
        return _is_dict(ann.left) or _is_dict(ann.right)
    if isinstance(ann, ast.Subscript):
        ann = ann.value
    name = _name(ann)
    if name in ALIASES:
        return _is_dict(ALIASES[name])
    return name in ("dict", "Dict", "typing.Dict", "Mapping") or (name in STUB_CLASSES and any(_name(b) == "TypedDict" for b in STUB_CLASSES[name].nodes[0].bases))


def test_no_public_callable_returns_a_dict():
    # Catches a result handed back as a plain dict (or a TypedDict) where the package gives a
    # typed class with attributes (`Event`, `Evaluation`, `PlantState`, `PlantDescription`):
    # a binding returning a dict again, with the stub annotated to match.
    found = []
    for name, m in STUB.items():
        if name.startswith("_"):
            continue
        if m.kind == "function":
            members = [(name, m)]
        elif m.kind == "class":
            members = [(f"{name}.{n}", sm) for n, sm in m.cls.items() if not n.startswith("_")]
        else:
            continue
        for label, sm in members:
            if sm.kind in ("function", "method", "property", "staticmethod", "classmethod"):
                found += [label for r in returns(sm) if r is not None and _is_dict(r)]
    assert not found, f"returns a dict: {found}"


def _result_annotations():
    """The typed results' attributes as `armctl/_results.py` annotates them: class name ->
    {attribute: annotation node} (the `_Field[T]` fields' T, the properties' return types)."""
    from armctl import _results

    tree = ast.parse(Path(_results.__file__).read_text(encoding="utf-8"))
    out = {}
    for node in tree.body:
        if not (isinstance(node, ast.ClassDef) and node.name in _results.__all__):
            continue
        fields = {}
        for item in node.body:
            if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name) and isinstance(item.annotation, ast.Subscript) \
                    and _name(item.annotation.value) == "_Field":
                fields[item.target.id] = item.annotation.slice
            elif isinstance(item, ast.FunctionDef) and "property" in _decorators(item) and not item.name.startswith("_"):
                fields[item.name] = item.returns
        out[node.name] = fields
    return out


def test_typed_results_have_their_annotated_types(world):
    # Catches an attribute of a typed result whose value is not what `_results.py` (which the
    # stub imports) says: a count annotated as seconds (`float`) given as an int or the reverse,
    # an array annotated where a list comes, a Move whose trajectory is not a Trajectory, a
    # PlantDescription whose joints are dicts. Every attribute with a value in the samples is
    # checked, and every attribute must have one somewhere.
    from armctl import _results

    names = {n: getattr(_results, n) for n in _results.__all__}
    IMPORTED.update(names)
    arm, ctl, log = world["Arm"], world["Controller"], world["Log"]
    paper = armctl.Controller(arm, scheme="paper", replan_latency=0.02)
    heavy = armctl.Plant(arm, seed=11, q0=Q0, payload=(2.0, (0.0, 0.0, 0.0), (8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0)))
    paper_log = armctl.simulate(heavy, paper, [{"position": TARGET}])
    faulted = armctl.Controller(arm)
    faulted.update(0.0, Q0, np.zeros(6))
    faulted.update(0.001, Q0, [0.0, 0.0, 0.0, float("nan"), 0.0, 0.0])
    late = armctl.Controller(arm)
    late.update(0.0, Q0, np.zeros(6))
    late.move_to(TARGET)
    late.update(0.001, Q0, np.zeros(6))
    late.update(0.5, Q0, np.zeros(6))  # ticks missed while moving
    desc = world["Plant"].describe()
    samples = {
        "Event": log.events + paper_log.events + faulted.events + late.events,
        "Move": [ctl.move_to(Q0), armctl.Controller(arm, max_jerk=[5.0] * 6)],
        "Evaluation": [armctl.evaluate(log, TARGET), armctl.evaluate(paper_log, TARGET, start=Q0)],
        "PlantState": [world["Plant"].state],
        "PlantDescription": [desc],
        "JointDescription": desc.joints,
        "PayloadDescription": [desc.payload],
        "JointGains": [ctl.gains_in_force(0)],
        "ControlState": list(armctl.ControlState),
    }
    jerk = samples["Move"][1]
    jerk.update(0.0, Q0, np.zeros(6))
    samples["Move"][1] = jerk.move_to(TARGET)
    assert {e.cause for e in samples["Event"] if e.kind == "fault"} >= {"non_finite_measurement", "missed_ticks"}
    wrong, unseen = [], []
    for cname, fields in _result_annotations().items():
        assert cname in samples, f"no samples of {cname}"
        for attr, ann in fields.items():
            if (cname, attr) in {("Event", "reason"), ("PlantState", "q"), ("PlantState", "qd"), ("PlantState", "motor_q"), ("PlantState", "motor_qd")}:
                continue  # deprecated: the same value as `message`, `position`, …
            values = [getattr(v, attr) for v in samples[cname]]
            if all(v is None for v in values) and not (isinstance(ann, ast.Constant) and ann.value is None):
                unseen.append(f"{cname}.{attr}")
            wrong += [w for v in values if (w := conforms(v, ann, f"{cname}.{attr}"))]
    assert not wrong, "\n".join(wrong)
    # the fields no sample has are those of the fault causes and kinds this run does not raise
    expected_unseen = {f"Event.{a}" for a in ("path_error", "bound", "jump", "expected", "window", "tachometer", "encoder",
                                               "ticks", "pushed", "moved", "command", "age", "time", "last",
                                               "plan_error_kind", "alarms", "max", "floor", "margin")}
    assert set(unseen) <= expected_unseen, sorted(set(unseen) - expected_unseen)


def test_error_attributes_have_the_stubs_types():
    # Catches `.joint` typed str, `.kind` typed with a Literal that misses a kind the planner
    # gives (here "out_of_reach" and "invalid_input").
    errors = []
    for args in ([[0.0], [0.0], [5.0], [0.0], [1.0], [1.0]], [[0.0], [0.0], [1.0], [0.0], [-1.0], [1.0]]):
        with pytest.raises(armctl.PlanError) as ei:
            armctl.plan(*args, position_limits=[[-1, 1]])
        errors.append(ei.value)
    for e in errors:
        for attr in ("joint", "setting", "kind"):
            ann = STUB["PlanError"].cls.get(attr) or STUB["Error"].cls[attr]
            why = conforms(getattr(e, attr), ann.annotation, f"PlanError.{attr}")
            assert why is None, why
    assert {e.kind for e in errors} == {"out_of_reach", "invalid_input"}


# ---------------------------------------------------------------------------------------------
# 5. packaging: the installed package carries the stub and the PEP 561 marker


def test_installed_package_ships_the_stub_and_py_typed():
    # Catches a wheel built without `py.typed` (type checkers then ignore the stub and treat
    # armctl as untyped) or without `_native.pyi`, and an installed stub older than the
    # committed one (a stale install: rebuild the package).
    assert (PACKAGE / "py.typed").is_file(), f"no py.typed in {PACKAGE}"
    installed = PACKAGE / "_native.pyi"
    assert installed.is_file(), f"no _native.pyi in {PACKAGE}"
    if SOURCE_STUB.exists():
        assert installed.read_text(encoding="utf-8") == SOURCE_STUB.read_text(encoding="utf-8"), "the installed stub is stale"


# ---------------------------------------------------------------------------------------------
# 6. a type checker on real code: typed usage passes `mypy --strict`, wrong usage does not

GOOD = '''
import numpy as np
from numpy.typing import NDArray
import armctl

arm: armctl.Arm = armctl.Arm.vicarm()
n: int = arm.dof
t: NDArray[np.float64] = arm.fk([0.0] * n)
sols: list[tuple[NDArray[np.float64], str]] = arm.ik(t, near=[0.0] * n)
traj: armctl.Trajectory = armctl.plan([0, 0], [0, 0], [0.2, -0.1], [0, 0], max_velocity=[1, 1], max_acceleration=[2, 2], sync="exact", shape="trapezoid")
p, v, a = traj.at_time(0.1)
d: float = traj.duration
relaxed: NDArray[np.bool_] = traj.relaxed
blocked: list[tuple[float, float] | None] = traj.blocked_intervals
planner = armctl.Planner(sync="paper", daring_fraction=0.9)
jerk: armctl.JerkTrajectory = armctl.plan([0, 0], [0, 0], [0.2, -0.1], [0, 0], [1, 1], [2, 2], acceleration=[0.5, 0], max_jerk=[10, 10], sync="exact")
pj, vj, aj, jj = jerk.at_time(0.1)
af: NDArray[np.float64] = jerk.final_acceleration
bj: list[list[tuple[float, float]]] = jerk.blocked_intervals
jerk2: armctl.JerkTrajectory = armctl.Planner(sync="exact").plan([0], [0], [1], [0], [1], [1], max_jerk=[5])
plant = armctl.Plant(arm, dt=1e-3, seed=1, payload=(2.0, (0.0, 0.0, 0.1)), tank=((-1, -1, -1), (1, 1, 1), 2.0))
q, qd = plant.measure()
when, q2, qd2 = plant.measure_with_time()
state = plant.state
brakes: NDArray[np.bool_] = state.brake_engaged
moved: NDArray[np.float64] = plant.describe().joints[0].com
ctl = armctl.Controller(arm, replan_latency=0.02, gains="paper", integral=("averaged", 0.05), smoothing=("velocity", 4))
tuned = armctl.Controller(arm, gains=[(100.0, 10.0, 5.0)] * n, alarm_error=None, sync="exact")
tau: NDArray[np.float64] = tuned.update(0.0, q, qd)
mode: str = ctl.state
held: bool = ctl.state == "idle"
state_code: int = ctl.state.code
log = armctl.simulate(plant, ctl, [{"position": [0.1] * n}, ([0.2] * n, None, 0.5)], duration=1.0)
ticks: int = len(log)
codes: NDArray[np.uint8] = log.state
ok: bool = armctl.evaluate(log, [0.2] * n).completed
first: armctl.Event = log.events[0]
when_s: float = first.t
new: list[armctl.Event] = ctl.events_since(len(log.events))
g = ctl.gains_in_force(0)
kp: float = g.kp if g is not None else 0.0
mv: armctl.Move = ctl.move_to([0.1] * n)
mv_id: int = mv.id
mv_plan = mv.trajectory
followed = ctl.trajectory  # a JerkTrajectory where the controller plans third order
assert isinstance(followed, armctl.Trajectory)
k: float | None = armctl.oracle_time_scale(plant, followed)
try:
    armctl.plan([0], [0], [1], [0], [1], [1])
except armctl.PlanError as e:
    joint: int | None = e.joint
try:
    log.write_mcap("no/such/folder/run.mcap")
except armctl.FileError as fe:
    code: int | None = fe.errno
    caught: OSError = fe
try:
    armctl.run_scenario("no/such/scenario.toml", out=None)
except armctl.ScenarioError as se:
    key: str = se.key
except armctl.FileError:
    pass
'''

# Each line marked `# E` must be an error under `mypy --strict`, and no other line.
BAD = '''
import armctl

arm = armctl.Arm.vicarm()
arm.dof()  # E: a property, not a method
armctl.plan([0], [0], [1], [0], [1], [1], sync="papr")  # E: not a sync policy
armctl.Plant(arm, 1e-3)  # E: dt is keyword-only
armctl.Controller(arm, gain="paper")  # E: no such setting
armctl.Controller(arm, alarm_action="stop")  # E: not an alarm action
armctl.Controller(arm, gains="papr")  # E: neither a gain set's name nor gains per joint
name: int = arm.name  # E: a str
solutions: int = arm.ik(arm.fk([0] * 6))  # E: a list
armctl.simulate(armctl.Plant(arm), armctl.Controller(arm), [{"velocity": [0] * 6}])  # E: a move needs a position
armctl.simulate(armctl.Plant(arm), armctl.Controller(arm), []).write_mcap(1)  # E: a path, not a number
armctl.run_scenario("s.toml", out=1)  # E: a folder's path, not a number
second: armctl.Trajectory = armctl.plan([0], [0], [1], [0], [1], [1], max_jerk=[5])  # E: max_jerk gives a JerkTrajectory
armctl.plan([0], [0], [1], [0], [1], [1], shape="trapezoid", max_jerk=[5])  # E: third order has no shape
p3, v3, a3 = armctl.plan([0], [0], [1], [0], [1], [1], max_jerk=[5]).at_time(0.1)  # E: four arrays, jerk included
armctl.evaluate(armctl.simulate(armctl.Plant(arm), armctl.Controller(arm), []), [0] * 6).complete  # E: no such attribute (completed)
gain: float = armctl.Controller(arm).gains_in_force(0).kp  # E: None for a joint past the last
tid: str = armctl.Controller(arm).move_to([0] * 6).id  # E: an int
'''


def test_typed_usage_runs():
    # Catches a GOOD snippet that type-checks but does not run (a stub that accepts what the
    # binding refuses, e.g. gains as a list of tuples, a move as a tuple of one).
    exec(compile(textwrap.dedent(GOOD), "good.py", "exec"), {})


def test_mypy_strict_accepts_typed_use_and_refuses_wrong_use(tmp_path, request):
    # Catches a stub mypy cannot read (a syntax or name error in it), an installed package mypy
    # treats as untyped (run without the source tree, no py.typed: every line of GOOD would be
    # an error under --strict), an untyped
    # function in the package's own Python (`plot`, its helpers), stub types
    # too loose to catch a wrong call (a plain `str` for `sync`, `**config: Any`, `dof` typed
    # as a method) and stub types too tight for real use (GOOD would fail).
    pytest.importorskip("mypy")
    (tmp_path / "good.py").write_text(textwrap.dedent(GOOD))
    (tmp_path / "bad.py").write_text(textwrap.dedent(BAD))
    # numpy's stubs take most of mypy's time: keep its cache between runs (mypy checks it is current)
    pytest_cache = getattr(request.config, "cache", None)  # absent under -p no:cacheprovider
    cache = pytest_cache.mkdir("mypy") if pytest_cache is not None else tmp_path / "mypy-cache"
    env = dict(os.environ)
    # the committed stub where the source tree is here (as the tests above), else the installed
    # package (found through the interpreter; mypy refuses site-packages in MYPYPATH)
    if SOURCE_STUB.exists():
        env["MYPYPATH"] = str(SOURCE_STUB.parents[1])
    elif "site-packages" not in str(PACKAGE):
        env["MYPYPATH"] = str(PACKAGE.parent)
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(cache), "--python-executable", sys.executable,
         "--show-error-codes", "--no-error-summary", "good.py", "bad.py"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )
    lines = [ln for ln in out.stdout.splitlines() if ": error:" in ln]
    # errors anywhere but bad.py: in good.py, or in the package itself (its stub, __init__.py,
    # _plotting.py, checked as well when they come from the source tree)
    elsewhere = [ln for ln in lines if not ln.startswith("bad.py")]
    assert not elsewhere, "\n".join(elsewhere)
    flagged = {int(ln.split(":")[1]) for ln in lines if ln.startswith("bad.py")}
    expected = {i for i, ln in enumerate(textwrap.dedent(BAD).splitlines(), 1) if "# E" in ln}
    assert flagged == expected, f"mypy flagged lines {sorted(flagged)}, expected {sorted(expected)}:\n{out.stdout}{out.stderr}"


def test_no_signature_shows_ellipsis():
    # Catches a default pyo3 cannot print (`encoder_counts=Some(4000)` showed as
    # `encoder_counts=Ellipsis` in `help(Plant)`) left without a text signature that says it.
    shown = []
    for label, _, obj, _ in callables():
        try:
            shown.append((label, str(inspect.signature(obj))))
        except (TypeError, ValueError):
            pass
    for name in sorted(runtime_module_names()):
        cls = getattr(_native, name)
        if isinstance(cls, type) and getattr(cls, "__text_signature__", None) is not None:
            shown.append((name, str(inspect.signature(cls))))
    assert len(shown) > 50
    bad = [f"{label}{sig}" for label, sig in shown if "Ellipsis" in sig]
    assert not bad, "\n".join(bad)
