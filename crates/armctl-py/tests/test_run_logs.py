"""Python writes the run logs `armctl run` writes (issue 9, item 3): `armctl.run_scenario` runs a
scenario file as `armctl run` does and writes the same files, byte for byte; `Log.write_csv` and
`Log.write_mcap` write any `Log` (from `simulate`, `ExternalRun`) in the same format, and what
they write reads back, with Python's csv module and the `mcap` package's reader, to the Log's
own numbers bit for bit. Scenario and file errors are typed. Each test names the wrong code it
would catch."""

import csv
import errno
import json
import math
import subprocess

import numpy as np
import pytest
from mcap.reader import make_reader

import armctl
from conftest import REPO

SCENARIOS = REPO / "examples" / "scenarios"
FILES = ["ticks.csv", "events.csv", "run.mcap"]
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


def mcap_messages(path):
    """(topic, log_time, publish_time, sequence, data) of every message, the metadata records and
    the number of chunks."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        msgs = [(c.topic, m.log_time, m.publish_time, m.sequence, m.data) for _, c, m in reader.iter_messages(log_time_order=False)]
        meta = [(r.name, dict(r.metadata)) for r in reader.iter_metadata()]
    return msgs, meta, len(summary.chunk_indexes)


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
        assert float(t) == e.t and kind == e.kind
        assert log.time[int(tick)] == e.t, "an event written with another tick than the one it was raised in"
        assert move_id == ("" if e.move_id is None else str(e.move_id)) and joint == ("" if e.joint is None else str(e.joint))
        fields, d = json.loads(fields_json), e.to_dict()
        for k in fields.keys() & d.keys():
            assert np.array_equal(np.asarray(fields[k]), np.asarray(d[k])), (kind, k)


# ---------------------------------------------------------------------------------------------
# run_scenario: armctl run from Python


def cli_run(binary, scenario, out):
    done = subprocess.run([binary, "run", scenario, "--out", str(out), "--no-figures"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("name", ["paper.toml", "payload_drop.toml"])
def test_run_scenario_writes_the_files_armctl_run_writes(armctl_bin, tmp_path, name):
    # Catches a scenario read, built or run otherwise than by `armctl run` (another seed, start,
    # payload; the timed plant changes of payload_drop.toml not applied), a log header of its own
    # (the scenario, file and seed facts of the MCAP metadata), other file names, events written
    # with another tick, another flush policy; and a Log that is not what the files hold, or
    # whose `write_csv`/`write_mcap` would not write the same files again.
    scenario = str(SCENARIOS / name)  # the same path for both: the MCAP metadata names it
    cli, py = tmp_path / "cli", tmp_path / "py"
    cli_run(armctl_bin, scenario, cli)
    log = armctl.run_scenario(scenario, out=py)
    assert sorted(p.name for p in py.iterdir()) == sorted(FILES)
    # both flush every 100 ticks and never by wall time: the same bytes, MCAP chunks included
    for f in FILES:
        assert (py / f).read_bytes() == (cli / f).read_bytes(), f

    check_log_is_the_csv(log, py / "ticks.csv", py / "events.csv")
    assert log.sensor_side == "motor"
    _, meta, _ = mcap_messages(py / "run.mcap")
    assert meta[0][0] == "armctl.run" and meta[0][1]["scenario_file"] == scenario and meta[0][1]["seed"]

    again = tmp_path / "again"
    again.mkdir()
    log.write_csv(again / "ticks.csv", again / "events.csv")
    log.write_mcap(again / "run.mcap")
    for f in FILES:
        assert (again / f).read_bytes() == (py / f).read_bytes(), f
    # written from memory, flushed every 100 ticks only (never by wall time): one chunk per 100
    # ticks, after the first (the schemas and channels, flushed when the file is created)
    assert mcap_messages(again / "run.mcap")[2] == 1 + math.ceil(len(log) / 100)


def test_run_scenario_without_out_writes_nothing_and_is_the_same_run(tmp_path, monkeypatch):
    # Catches `out=None` writing a default folder (the CLI's out/<stem>) or running another run
    # than with `out` (the recorder changing what is simulated).
    monkeypatch.chdir(tmp_path)
    scenario = str(SCENARIOS / "paper.toml")
    bare = armctl.run_scenario(scenario)
    assert list(tmp_path.iterdir()) == []
    logged = armctl.run_scenario(scenario, out=tmp_path / "a" / "b")
    assert sorted(p.name for p in (tmp_path / "a" / "b").iterdir()) == sorted(FILES)
    for field in ("time", "measured_position", "command", "link_position", "drive_torque"):
        assert np.array_equal(bits(getattr(bare, field)), bits(getattr(logged, field))), field
    assert [e.kind for e in bare.events] == [e.kind for e in logged.events]


PAPER = (SCENARIOS / "paper.toml").read_text()


@pytest.mark.parametrize("edit, key, kind", [
    (("replan_latency", "replan_latncy"), "controller.supervisor.replan_latncy", "unknown_key"),
    (("max_duration = 4.0", "max_duration = -1.0"), "run.max_duration", "invalid_value"),
])
def test_a_refused_scenario_raises_scenario_error_as_armctl_run_refuses_it(armctl_bin, tmp_path, edit, key, kind):
    # Catches a scenario error mapped to another class (or left a bare ValueError), one without
    # the file, the place or the key, a message of its own instead of the reader's (what the
    # CLI prints), and a refused scenario that still makes its out folder.
    text = PAPER.replace(*edit, 1)
    assert text != PAPER
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(armctl.ScenarioError) as ei:
        armctl.run_scenario(str(path), out=tmp_path / "out")
    e = ei.value
    assert isinstance(e, armctl.Error) and isinstance(e, ValueError)
    assert e.file == str(path) and e.key == key and e.kind == kind
    assert e.line > 0 and e.column > 0 and text.splitlines()[e.line - 1].lstrip().startswith(key.split(".")[-1].split("[")[0])
    assert str(path) in str(e) and key in str(e)
    assert not (tmp_path / "out").exists()
    done = subprocess.run([armctl_bin, "run", str(path), "--check"], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.strip() == f"armctl: scenario refused: {e}"


def test_a_missing_scenario_file_is_a_file_error(tmp_path):
    # Catches an unreadable scenario raised as a panic, a plain ValueError or without the path.
    path = tmp_path / "nowhere.toml"
    with pytest.raises(armctl.FileError) as ei:
        armctl.run_scenario(path)
    e = ei.value
    assert isinstance(e, OSError) and isinstance(e, armctl.Error)
    assert e.errno == errno.ENOENT and e.filename == str(path) and str(path) in str(e)


# ---------------------------------------------------------------------------------------------
# Log.write_csv, Log.write_mcap: a Log of simulate in the CLI's files


@pytest.fixture(scope="module")
def simulated():
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=11, q0=Q0, payload=PAYLOAD)
    log = armctl.simulate(plant, armctl.Controller(arm, replan_latency=0.02), [{"position": TARGET}, {"position": Q0, "at": 1.0}])
    kinds = {e.kind for e in log.events}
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
        # the four tick channels, the events; the arm's link poses every 10th tick and its
        # description (test_foxglove.py)
        assert summary.statistics.channel_count == 7
        assert summary.statistics.message_count == 4 * n + len(simulated.events) + math.ceil(n / 10) + 1
        topics = {c.id: c.topic for c in summary.channels.values()}
        counts = {t: summary.statistics.channel_message_counts[i] for i, t in topics.items()}
        assert counts == {**{t: n for t in TOPICS}, "/events": len(simulated.events), "/tf": math.ceil(n / 10), "/robot_description": 1}
        by_topic = {t: [] for t in TOPICS + ["/events"]}
        for _, channel, message in reader.iter_messages(topics=TOPICS + ["/events"]):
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
    assert [d["kind"] for _, d in by_topic["/events"]] == [e.kind for e in simulated.events]
    assert meta[0].name == "armctl.run" and meta[0].metadata["arm"] == "vicarm" and meta[0].metadata["dt"] == "0.001 s"
    assert json.loads(meta[0].metadata["joint_names"]) == [j.name for j in armctl.Plant(armctl.Arm.vicarm()).describe().joints]


def test_an_external_run_writes_what_simulate_writes(simulated, tmp_path):
    # Catches the events of an ExternalRun's log (which knows each event's tick only from its
    # time) written with another tick than simulate's, by running armctl's own plant through it.
    arm = armctl.Arm.vicarm()
    p, ctl = armctl.Plant(arm, seed=11, q0=Q0, payload=PAYLOAD), armctl.Controller(arm, replan_latency=0.02)
    run = armctl.ExternalRun(ctl, [{"position": TARGET}, {"position": Q0, "at": 1.0}], sensor_side="motor")
    while not run.finished:
        s = p.state
        t, q, qd = p.measure_with_time()
        p.step(run.tick(p.t, q, qd, s.position, s.velocity, s.drive_torque, motor_position=s.motor_position, motor_velocity=s.motor_velocity, measurement_time=t))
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
    # a file where a folder should be: run_scenario makes `out`, but not through a file
    (tmp_path / "plain").write_text("")
    with pytest.raises(armctl.FileError) as ei:
        armctl.run_scenario(SCENARIOS / "paper.toml", out=tmp_path / "plain" / "out")
    assert isinstance(ei.value, OSError) and str(tmp_path / "plain" / "out") in str(ei.value)
    with pytest.raises(armctl.FileError) as ei:
        simulated.write_csv(tmp_path / "plain" / "ticks.csv", tmp_path / "events.csv")
    assert str(tmp_path / "plain" / "ticks.csv") in str(ei.value) and "not a folder" in str(ei.value)
