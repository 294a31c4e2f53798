"""The typed results: `Event`, `Move`, `ControlState`, `JointGains`, `Evaluation`, `PlantState`,
`PlantDescription`, `Controller.events_since`, `Controller.gains_in_force`, and the sweep table's
text and pandas forms. Each test names the wrong code it would catch."""

import math
import pathlib
import pickle
import re
import sys

import numpy as np
import pytest

import armctl
from armctl import ControlState, Event

Q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
TEN = math.radians(10.0)
TARGET = [Q0[0] + TEN, Q0[1] + TEN, Q0[2] + TEN, 0.0, 0.0, 0.0]
PAYLOAD = (2.0, (0.0, 0.0, 0.0), (8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0))
# every attribute an event can have (the stub's and the class's fields)
EVENT_FIELDS = [n for n, v in vars(Event).items() if type(v).__name__ == "_Field"]


def same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=np.asarray(a).dtype.kind == "f")
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


@pytest.fixture(scope="module")
def paper_run():
    """The paper's experiment (2 kg the controller was not told of): alarms, hovers, replans,
    arrivals, a payload-free controller. Returns (controller, log)."""
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=11, q0=Q0, payload=PAYLOAD)
    ctl = armctl.Controller(arm, scheme="paper", replan_latency=0.02)
    log = armctl.simulate(plant, ctl, [{"position": TARGET}])
    return ctl, log


def faulted_events():
    """A controller put in fault by a NaN velocity on joint 3, then cleared."""
    c = armctl.Controller(armctl.Arm.vicarm())
    c.update(0.0, Q0, np.zeros(6))
    v = np.zeros(6)
    v[3] = float("nan")
    c.update(0.001, Q0, v)
    c.clear_fault()
    return c


# ---------------------------------------------------------------------------------------------
# events


def test_event_attributes_are_the_dict_s_values_and_none_elsewhere(paper_run):
    # Catches an attribute that reads another key (or none), a to_dict() that drops or renames a
    # key of the earlier dict, and a field present in the dict but not readable as an attribute.
    ctl, log = paper_run
    events = log.events + faulted_events().events
    kinds = {e.kind for e in events}
    assert {"accepted", "started", "alarm", "hover", "replan", "arrival", "fault", "cleared"} <= kinds, kinds
    for e in events:
        assert isinstance(e, Event)
        d = e.to_dict()
        assert isinstance(d, dict) and d["kind"] == e.kind and d["t"] == e.t
        for k, v in d.items():
            attr = "message" if k == "reason" else k
            assert attr in EVENT_FIELDS, (e.kind, k)
            assert same(getattr(e, attr), v), (e.kind, k)
        for name in EVENT_FIELDS:
            key = "reason" if name == "message" else name
            if key not in d:
                assert getattr(e, name) is None, (e.kind, name)


def test_every_key_the_binding_writes_is_an_event_attribute():
    # Catches a field added to an event (or a fault cause) in the binding with no attribute to
    # read it by: the binding's dict keys, read from its source, against the class's fields.
    src = pathlib.Path(__file__).resolve().parents[1] / "src" / "control.rs"
    if not src.exists():
        pytest.skip("the binding's source is not here")
    text = src.read_text(encoding="utf-8")
    body = text[text.index("fn fault_fields"):text.index("fn event_object")]
    keys = set(re.findall(r'd\.set_item\("(\w+)"', body))
    assert {"t", "kind", "move_id", "joint", "reason", "cause", "plan_error_kind", "mass_std"} <= keys
    missing = {k for k in keys if ("message" if k == "reason" else k) not in EVENT_FIELDS}
    assert not missing, missing


def test_event_to_dict_has_the_earlier_keys(paper_run):
    # Catches to_dict() adding the attributes' None values, or losing the fault's text under
    # "reason" (the earlier key).
    ctl, log = paper_run
    arrival = next(e for e in log.events if e.kind == "arrival")
    assert set(arrival.to_dict()) == {"t", "kind", "move_id", "joint", "position_error", "velocity"}
    hover = next(e for e in log.events if e.kind == "hover")
    assert set(hover.to_dict()) == {"t", "kind", "duration"}
    fault = next(e for e in faulted_events().events if e.kind == "fault")
    d = fault.to_dict()
    assert set(d) == {"t", "kind", "reason", "cause", "joint", "quantity", "value"}
    assert fault.message == d["reason"] and "velocity" in fault.message and fault.cause == "non_finite_measurement"
    assert fault.joint == 3 and fault.quantity == "velocity" and math.isnan(fault.value)
    # a new dict each time: changing it changes nothing
    d["kind"] = "x"
    assert fault.kind == "fault" and fault.to_dict()["kind"] == "fault"


def test_the_old_dict_access_warns_naming_the_attribute(paper_run):
    # Catches `event["key"]` removed before its release (or warning with the wrong name), and
    # `reason` no longer the text.
    ctl, log = paper_run
    e = log.events[0]
    with pytest.warns(DeprecationWarning, match=r"use Event\.kind"):
        assert e["kind"] == e.kind
    with pytest.warns(DeprecationWarning, match=r"use Event\.move_id"):
        assert e.get("move_id") == e.move_id
    fault = next(e for e in faulted_events().events if e.kind == "fault")
    with pytest.warns(DeprecationWarning, match=r"use Event\.message"):
        assert fault["reason"] == fault.message
    with pytest.warns(DeprecationWarning, match=r"Event\.message"):
        assert fault.reason == fault.message
    s = armctl.Plant(armctl.Arm.vicarm()).state
    with pytest.warns(DeprecationWarning, match=r"use PlantState\.position"):
        assert np.array_equal(s["q"], s.position)


def test_events_are_immutable_and_compare_by_content(paper_run):
    # Catches an event whose attribute can be overwritten, equality by identity (two runs of the
    # same seed would differ), equality that ignores a field, and a NaN value unequal to itself
    # (a fault event not equal to its own copy).
    ctl, log = paper_run
    e = log.events[1]
    with pytest.raises(AttributeError):
        e.t = 0.0
    arm = armctl.Arm.vicarm()
    again = armctl.simulate(armctl.Plant(arm, seed=11, q0=Q0, payload=PAYLOAD),
                            armctl.Controller(arm, scheme="paper", replan_latency=0.02), [{"position": TARGET}])
    assert again.events == log.events and again.events[1] is not e
    assert log.events[0] != log.events[1]
    arrivals = [x for x in log.events if x.kind == "arrival"]
    assert arrivals[0] != arrivals[1]  # another joint, the same time
    fault = next(x for x in faulted_events().events if x.kind == "fault")
    assert fault == pickle.loads(pickle.dumps(fault))
    assert fault != e and (fault == "fault") is False


def test_event_repr_rounds_its_floats(paper_run):
    # Catches a repr that prints floats at full precision (0.058000000000000045), drops the kind
    # or the time, or rounds a small value to zero.
    hover = Event._from_dict({"t": 0.058000000000000045, "kind": "hover", "duration": 0.020000000000000018})
    assert repr(hover) == "Event(kind='hover', t=0.058, duration=0.02)"
    tiny = Event._from_dict({"t": 1.0, "kind": "arrival", "move_id": 0, "joint": 2, "position_error": 1.234567891e-7, "velocity": -0.0012345678})
    assert repr(tiny) == "Event(kind='arrival', t=1.0, move_id=0, joint=2, position_error=1.23457e-07, velocity=-0.001235)"
    ctl, log = paper_run
    for e in log.events:
        r = repr(e)
        assert r.startswith(f"Event(kind='{e.kind}', t=")
        assert not re.search(r"\.\d{10,}", r), r


def test_events_since_is_the_tail_of_events_without_rebuilding_it():
    # Catches events_since(k) returning the whole list or off by one, events converted anew on
    # each call (new objects for the same events), and a negative k taken from the end.
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=3, q0=Q0)
    c = armctl.Controller(arm)
    seen = 0
    polled = []
    for tick in range(700):
        q, qd = plant.measure()
        tau = c.update(tick * c.dt, q, qd)
        if tick == 0:
            c.move_to(TARGET)
        plant.step(tau)
        if tick % 50 == 0:
            k = len(c.events)
            new = c.events_since(seen)
            assert new == c.events[seen:] and len(new) == k - seen
            assert all(a is b for a, b in zip(new, c.events[seen:]))
            polled += new
            seen += len(new)
    polled += c.events_since(seen)
    assert polled == c.events and len(polled) > 8
    all_events = c.events
    assert all(a is b for a, b in zip(all_events, c.events))
    assert c.events_since(0) == all_events and c.events_since(len(all_events)) == []
    assert c.events_since(len(all_events) + 5) == []
    assert c.events_since(3) == all_events[3:]
    with pytest.raises(armctl.ControlError, match="negative"):
        c.events_since(-1)


# ---------------------------------------------------------------------------------------------
# moves


def test_move_ids_are_the_ids_of_the_move_s_events():
    # Catches a Move whose id is not the one its events carry (a counter of its own, off by
    # one), a target that is not the move's, or a duration that is not its plan's.
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=3, q0=Q0)
    c = armctl.Controller(arm)
    first_target = [Q0[0] + 0.05, Q0[1], Q0[2], 0.0, 0.0, 0.0]
    moves = []
    for tick in range(3000):
        q, qd = plant.measure()
        tau = c.update(tick * c.dt, q, qd)
        if tick == 0:
            moves.append(c.move_to(first_target))
        if tick == 400:
            moves.append(c.move_to(TARGET))
        plant.step(tau)
        if tick > 400 and c.state == "holding":
            break
    a, b = moves
    assert isinstance(a, armctl.Move) and (a.id, b.id) == (0, 1)
    assert a.target.tolist() == first_target and b.target.tolist() == TARGET
    assert a.duration == a.trajectory.duration > 0 and np.allclose(b.trajectory.final_position, TARGET, atol=1e-12)
    for m in moves:
        arrivals = [e for e in c.events if e.kind == "arrival" and e.move_id == m.id]
        assert sorted(e.joint for e in arrivals) == list(range(6)), m
        accepted = [e for e in c.events if e.kind == "accepted" and e.move_id == m.id]
        assert len(accepted) == 1 and accepted[0].time_to_go == m.duration
    assert re.fullmatch(r"Move\(id=1, duration=\d+\.\d{1,6} s, target=\[.*\] rad\)", repr(b)), repr(b)


def test_a_move_forwards_the_trajectory_with_a_warning():
    # Catches the earlier return value's use (`c.move_to(x).at_time(t)`) broken without a
    # release's warning, or forwarded silently.
    c = armctl.Controller(armctl.Arm.vicarm())
    c.update(0.0, Q0, np.zeros(6))
    m = c.move_to(TARGET)
    with pytest.warns(DeprecationWarning, match=r"Move\.trajectory\.at_time"):
        p, v, a = m.at_time(0.1)
    assert np.array_equal(p, m.trajectory.at_time(0.1)[0])
    with pytest.raises(AttributeError):
        m.no_such_attribute
    with pytest.raises(AttributeError):
        m.id = 3


# ---------------------------------------------------------------------------------------------
# the controller's states


def test_state_is_the_enum_member_and_equals_its_name(paper_run):
    # Catches Controller.state returned as a bare str (not the member) or as an IntEnum (unequal
    # to "holding"), str()/f-strings giving "ControlState.HOLDING", and Log.state codes that are
    # not the members' codes.
    ctl, log = paper_run
    assert ctl.state is ControlState.HOLDING
    assert ctl.state == "holding" and isinstance(ctl.state, str) and ctl.state != "moving"
    assert f"{ctl.state}" == "holding" and str(ctl.state) == "holding"
    assert [m.value for m in ControlState] == armctl.CONTROL_STATES == log.state_names
    for m in ControlState:
        assert armctl.CONTROL_STATES[m.code] == m and ControlState.from_code(m.code) is m
    states = log.states()
    assert [ControlState.from_code(int(k)) for k in log.state] == states
    assert all(isinstance(s, ControlState) for s in states)
    assert {ControlState.MOVING, ControlState.HOVERING, ControlState.HOLDING} <= set(states)
    assert (log.state == ControlState.HOLDING.code).sum() == states.count("holding") > 0
    with pytest.raises(ValueError):
        ControlState.from_code(5)
    assert armctl.Controller(armctl.Arm.vicarm()).state is ControlState.IDLE
    assert faulted_events().state is ControlState.HOLDING


# ---------------------------------------------------------------------------------------------
# gains


def test_gains_in_force_are_the_ones_the_servo_applies():
    # Catches gains read in the wrong order ((kd, ki, kp)), the configured gains where the servo
    # applies others (the paper preset's ratios to K_d), and a joint past the last read anyway.
    arm = armctl.Arm.vicarm()
    given = [(100.0 + j, 2.0 + j, 3.0 + j) for j in range(6)]
    c = armctl.Controller(arm, scheme="paper", gains=given)
    c.update(0.0, Q0, np.zeros(6))
    for j, (kp, ki, kd) in enumerate(given):
        assert c.gains_in_force(j) == armctl.JointGains(kp, ki, kd)
    # the paper preset: K_p = K_d·5/(8·dt), K_i = K_d·3/(128·dt²) (the Rust core's paper_gains)
    p = armctl.Controller(arm, scheme="paper", gains="paper")
    p.update(0.0, Q0, np.zeros(6))
    dt = p.dt
    for j in range(6):
        g = p.gains_in_force(j)
        assert g.kd > 0 and g.kp == pytest.approx(g.kd * 5.0 / (8.0 * dt), rel=1e-12)
        assert g.ki == pytest.approx(g.kd * 3.0 / (128.0 * dt * dt), rel=1e-12)
    # and the command is what those gains make of the errors: a 0.1 mrad error on joint 0
    q = np.array(Q0)
    q[0] -= 1e-4
    tau = p.update(0.001, q, np.zeros(6))
    g = p.gains_in_force(0)
    assert 0.0 < abs(tau[0]) < p.max_torque[0]
    assert tau[0] == pytest.approx(g.kp * p.integrated_error[0] + g.ki * p.double_integral[0], rel=1e-9)
    assert p.gains_in_force(6) is None
    with pytest.raises(armctl.ControlError):
        p.gains_in_force(-1)
    assert "N·m/rad" in repr(g) and g.to_dict() == {"kp": g.kp, "ki": g.ki, "kd": g.kd}


# ---------------------------------------------------------------------------------------------
# evaluations and the plant


def test_evaluation_plant_state_and_description_are_their_dicts(paper_run):
    # Catches an attribute reading another key, a to_dict() that is not the earlier dict (the
    # nested joints and payload as dicts), and equality by identity.
    ctl, log = paper_run
    o = armctl.evaluate(log, TARGET, start=Q0)
    assert isinstance(o, armctl.Evaluation)
    d = o.to_dict()
    assert set(d) == {"completed", "settle_time", "completion_time", "arrival_spread", "final_error", "final_link_error",
                      "final_speed", "worst_tracking_error", "overshoot", "alarms", "replans", "largest_switch_step",
                      "largest_ordinary_step"}
    for k, v in d.items():
        assert same(getattr(o, k), v), k
    assert o.completed and o.alarms >= 1 and o == armctl.evaluate(log, TARGET, start=Q0)
    assert o != armctl.evaluate(log, TARGET, start=Q0, position_tolerance=1e-6)
    assert "completion_time=" in repr(o) and not re.search(r"\.\d{10,}", repr(o))

    plant = armctl.Plant(armctl.Arm.vicarm(), q0=Q0)
    s = plant.state
    assert isinstance(s, armctl.PlantState)
    renamed = {"q": "position", "qd": "velocity", "motor_q": "motor_position", "motor_qd": "motor_velocity"}
    for k, v in s.to_dict().items():
        assert same(getattr(s, renamed.get(k, k)), v), k
    assert s == plant.state
    plant.step(np.full(6, 5.0))
    assert s != plant.state and plant.state.t == pytest.approx(plant.t)

    desc = plant.describe()
    dd = desc.to_dict()
    assert set(dd) == {"joints", "flange_pos", "flange_quat", "gravity", "payload"}
    assert all(type(j) is dict for j in dd["joints"]) and type(dd["payload"]) is dict
    assert len(desc.joints) == 6 and all(isinstance(j, armctl.JointDescription) for j in desc.joints)
    for j, jd in zip(desc.joints, dd["joints"]):
        for k, v in jd.items():
            assert same(getattr(j, k), v), k
    assert desc.payload.mass == dd["payload"]["mass"] and same(desc.gravity, dd["gravity"])
    assert desc == plant.describe()


# ---------------------------------------------------------------------------------------------
# the sweep table


@pytest.fixture(scope="module")
def table():
    from test_sweep import GRID, Serial

    return armctl.sweep({**GRID, "payloads": [2.5]}, executor=Serial())


def test_the_sweep_table_prints_aligned_rows_with_their_values(table):
    # Catches a table printed as its dicts, a row left out, a column whose values are not its
    # rows', and columns that do not line up.
    from armctl.sweep import COLUMNS

    text = str(table)
    assert "{" not in text
    lines = text.splitlines()
    header, rule, rows = lines[0], lines[1], lines[2:2 + len(table)]
    assert header.split() == list(COLUMNS)
    assert len(rows) == len(table) == 4
    assert lines[2 + len(table)] == "(4 runs)"
    # the columns lie where the rule under the header has its dashes, two spaces apart
    spans = [m.span() for m in re.finditer(r"-+", rule)]
    assert len(spans) == len(COLUMNS) and all(b[0] - a[1] == 2 for a, b in zip(spans, spans[1:]))
    for line in [header] + rows:
        assert all(line[a - 2:a] == "  " for a, _ in spans[1:]), line
    for line, row in zip(rows, table):
        cells = [line[a:b].strip() for a, b in spans]
        for c, cell in zip(COLUMNS, cells):
            v = row[c]
            if isinstance(v, float):
                assert (math.isnan(v) and cell == "nan") or float(cell) == pytest.approx(v, rel=1e-3, abs=1e-12), (c, cell, v)
            else:
                assert cell == str(v), (c, cell, v)
    assert len(table) == 4 and table[0] == list(table)[0]


def test_the_sweep_table_as_a_data_frame(table, monkeypatch):
    # Catches a frame whose rows or columns are not the table's, and a missing pandas reported
    # as a bare ModuleNotFoundError without the way to install it.
    from armctl.sweep import COLUMNS

    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        table.to_pandas()
    monkeypatch.undo()
    pd = pytest.importorskip("pandas")
    df = table.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == list(COLUMNS) and len(df) == len(table)
    for i, row in enumerate(table):
        for c in COLUMNS:
            assert same(df[c].iloc[i].item() if hasattr(df[c].iloc[i], "item") else df[c].iloc[i], row[c]), (i, c)
