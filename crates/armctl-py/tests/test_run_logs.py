"""Python writes the run logs `armctl run` writes (issue 9, item 3): `Log.write_csv` and
`Log.write_mcap` write any `Log` (from `simulate`, `ExternalRun`) in the CLI's format, and what
they write reads back, with Python's csv module and the `mcap` package's reader, to the Log's
own numbers bit for bit. File errors are typed. Each test names the wrong code it would catch."""

import csv
import errno
import json

import numpy as np
import pytest
from mcap.reader import make_reader

import armctl

TOPICS = ["/joint_state", "/setpoint", "/tracking_error", "/command"]
Q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
TARGET = [0.175, 0.475, -0.225, 0.0, 0.0, 0.0]
# an unannounced payload: the run has alarms, a hover and replans besides the arrivals
PAYLOAD = (2.0, (0.0, 0.0, 0.0), (8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0))


def bits(a):
    """The float64 bit patterns of `a` (every NaN as one), for comparisons that tell -0.0 from
    0.0 and a last-bit difference from none."""
    a = np.asarray(a, dtype=np.float64)
    return np.where(np.isnan(a), np.float64("nan"), a).view(np.uint64)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def ticks_columns(path):
    """ticks.csv as {column name: float64 array}, every cell parsed by `float` (exact for the
    shortest round-trip text the log writes)."""
    header, rows = read_csv(path)
    return {name: np.array([float(r[i]) for r in rows]) for i, name in enumerate(header)}


def check_log_is_the_csv(log, ticks_path, events_path):
    """The Log's arrays are the CSV's columns bit for bit, and its events are the CSV's rows,
    each with the tick it was raised in."""
    cols = ticks_columns(ticks_path)
    n, dof = len(log), log.dof
    assert len(cols["tick"]) == n and np.array_equal(cols["tick"], np.arange(n))
    assert np.array_equal(bits(cols["t [s]"]), bits(log.time))
    assert np.array_equal(bits(cols["t_meas [s]"]), bits(log.measurement_time))
    assert np.array_equal(cols["state [0=idle 1=moving 2=hovering 3=holding 4=fault]"], log.state)
    assert np.array_equal(cols["switched [0/1]"], log.switched)
    fields = {"q_meas": ("rad", log.measured_position), "qd_meas": ("rad/s", log.measured_velocity),
              "q_plan": ("rad", log.planned_position), "qd_plan": ("rad/s", log.planned_velocity),
              "qdd_plan": ("rad/s^2", log.planned_acceleration), "e_pos": ("rad", log.planned_position - log.measured_position),
              "e_int": ("rad", log.integrated_error), "tau_cmd": ("N*m", log.command), "sat": ("1", log.saturation)}
    for stem, (unit, values) in fields.items():
        for j in range(dof):
            assert np.array_equal(bits(cols[f"{stem}_{j} [{unit}]"]), bits(values[:, j])), f"{stem}_{j}"
    header, rows = read_csv(events_path)
    assert header == ["t [s]", "tick", "kind", "move_id", "joint", "fields [JSON; SI units]"]
    assert len(rows) == len(log.events) and len(rows) > 0
    for (t, tick, kind, move_id, joint, fields_json), e in zip(rows, log.events):
        assert float(t) == e["t"] and kind == e["kind"]
        assert log.time[int(tick)] == e["t"], "an event written with another tick than the one it was raised in"
        assert move_id == str(e.get("move_id", "")) and joint == str(e.get("joint", ""))
        fields = json.loads(fields_json)
        for k in fields.keys() & e.keys():
            assert np.array_equal(np.asarray(fields[k]), np.asarray(e[k])), (kind, k)


# ---------------------------------------------------------------------------------------------
# Log.write_csv, Log.write_mcap: a Log of simulate in the CLI's files


@pytest.fixture(scope="module")
def simulated():
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=11, q0=Q0, payload=PAYLOAD)
    log = armctl.simulate(plant, armctl.Controller(arm, replan_latency=0.02), [{"position": TARGET}, {"position": Q0, "at": 1.0}])
    kinds = {e["kind"] for e in log.events}
    assert {"alarm", "hover", "replan", "arrival"} <= kinds and len(log) > 1000
    return log


def test_a_simulated_log_writes_csv_that_reads_back_bit_for_bit(simulated, tmp_path):
    # Catches columns in another order than their names say, a value formatted with fewer digits
    # than round-trip, a tick lost or doubled at a flush (every 100 ticks), an event written with
    # the wrong tick or fields, and a header without units.
    simulated.write_csv(tmp_path / "ticks.csv", tmp_path / "events.csv")
    check_log_is_the_csv(simulated, tmp_path / "ticks.csv", tmp_path / "events.csv")
    header, _ = read_csv(tmp_path / "ticks.csv")
    assert len(header) == 5 + 9 * simulated.dof and "qdd_plan_2 [rad/s^2]" in header
    # numpy reads it as the module doc says
    rows = np.loadtxt(tmp_path / "ticks.csv", delimiter=",", skiprows=1)
    assert np.array_equal(bits(rows[:, header.index("q_meas_1 [rad]")]), bits(simulated.measured_position[:, 1]))


def test_a_simulated_log_writes_mcap_that_the_mcap_reader_opens(simulated, tmp_path):
    # Catches a channel missing or with another message count than ticks, messages out of tick
    # order or with another log time, numbers that do not read back to the Log's, and metadata
    # without the arm or the period.
    path = tmp_path / "run.mcap"
    simulated.write_mcap(str(path))
    n = len(simulated)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary.statistics.channel_count == 5
        assert summary.statistics.message_count == 4 * n + len(simulated.events)
        topics = {c.id: c.topic for c in summary.channels.values()}
        counts = {t: summary.statistics.channel_message_counts[i] for i, t in topics.items()}
        assert counts == {**{t: n for t in TOPICS}, "/events": len(simulated.events)}
        by_topic = {t: [] for t in TOPICS + ["/events"]}
        for _, channel, message in reader.iter_messages():
            by_topic[channel.topic].append((message.log_time, json.loads(message.data)))
        meta = list(reader.iter_metadata())
    for t in TOPICS:
        assert [d["tick"] for _, d in by_topic[t]] == list(range(n)), t
        assert [lt for lt, _ in by_topic[t]] == [round(x * 1e9) for x in simulated.time], t
    pos = np.array([d["position"] for _, d in by_topic["/joint_state"]])
    effort = np.array([d["effort"] for _, d in by_topic["/command"]])
    integrated = np.array([d["integrated"] for _, d in by_topic["/tracking_error"]])
    assert np.array_equal(bits(pos), bits(simulated.measured_position))
    assert np.array_equal(bits(effort), bits(simulated.command))
    assert np.array_equal(bits(integrated), bits(simulated.integrated_error))
    assert [d["kind"] for _, d in by_topic["/events"]] == [e["kind"] for e in simulated.events]
    assert meta[0].name == "armctl.run" and meta[0].metadata["arm"] == "vicarm" and meta[0].metadata["dt"] == "0.001 s"
    assert json.loads(meta[0].metadata["joint_names"]) == [j["name"] for j in armctl.Plant(armctl.Arm.vicarm()).describe()["joints"]]


def test_an_external_run_writes_what_simulate_writes(simulated, tmp_path):
    # Catches the events of an ExternalRun's log (which knows each event's tick only from its
    # time) written with another tick than simulate's, by running armctl's own plant through it.
    arm = armctl.Arm.vicarm()
    p, ctl = armctl.Plant(arm, seed=11, q0=Q0, payload=PAYLOAD), armctl.Controller(arm, replan_latency=0.02)
    run = armctl.ExternalRun(ctl, [{"position": TARGET}, {"position": Q0, "at": 1.0}], sensor_side="motor")
    while not run.finished:
        s = p.state
        t, q, qd = p.measure(with_time=True)
        p.step(run.tick(p.t, q, qd, s["q"], s["qd"], s["drive_torque"], motor_position=s["motor_q"], motor_velocity=s["motor_qd"], measurement_time=t))
    run.log().write_csv(tmp_path / "ext.csv", tmp_path / "ext_events.csv")
    simulated.write_csv(tmp_path / "sim.csv", tmp_path / "sim_events.csv")
    assert (tmp_path / "ext.csv").read_bytes() == (tmp_path / "sim.csv").read_bytes()
    assert (tmp_path / "ext_events.csv").read_bytes() == (tmp_path / "sim_events.csv").read_bytes()


def test_bad_paths_raise_file_errors_naming_the_path(simulated, tmp_path):
    # Catches a missing folder made silently (a mistyped path becoming a tree of folders), a
    # write error raised as a panic or a bare ValueError, or an error that does not say which
    # path failed.
    missing = tmp_path / "no" / "such" / "ticks.csv"
    for write in (lambda: simulated.write_csv(missing, tmp_path / "events.csv"),
                  lambda: simulated.write_csv(tmp_path / "ticks.csv", missing),
                  lambda: simulated.write_mcap(missing)):
        with pytest.raises(armctl.FileError) as ei:
            write()
        e = ei.value
        assert isinstance(e, OSError) and isinstance(e, armctl.Error)
        assert e.errno == errno.ENOENT and e.filename == str(missing) and str(missing) in str(e)
    assert not (tmp_path / "no").exists()
    # a folder where the file should be
    with pytest.raises(armctl.FileError) as ei:
        simulated.write_mcap(tmp_path)
    assert ei.value.errno == errno.EISDIR and ei.value.filename == str(tmp_path)
    # a file where a folder should be
    (tmp_path / "plain").write_text("")
    with pytest.raises(armctl.FileError) as ei:
        simulated.write_csv(tmp_path / "plain" / "ticks.csv", tmp_path / "events.csv")
    assert str(tmp_path / "plain" / "ticks.csv") in str(ei.value) and "not a folder" in str(ei.value)
