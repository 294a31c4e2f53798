"""Run logs read back with the readers users have: a run of `armctl run` killed with SIGKILL
leaves a CSV that numpy reads and an MCAP file that the `mcap` package reads, holding every tick
up to the last flush (the CLI flushes every 100 ticks = 0.1 s of plant time, never by wall
time), contiguous from tick 0, with no torn row and no torn message: the
same ticks, bit for bit, as a run of the same scenario left to finish."""

import csv
import io
import json
import os
import pathlib
import signal
import struct
import subprocess
import time

import numpy as np
import pytest
from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, make_reader

REPO = pathlib.Path(__file__).resolve().parents[3]
TOPICS = ["/joint_state", "/setpoint", "/tracking_error", "/command"]


@pytest.fixture(scope="module")
def armctl(armctl_bin):
    return armctl_bin


# 30 s of plant time: the VIC-ARM swinging its first three joints back and forth every 2 s.
LONG = """name = "long"
[arm]
model = "vicarm"
start = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]
[payload]
mass = 1.0
[plant]
seed = 4
[run]
max_duration = 30.0
stop_when_settled = false
""" + "".join(
    f"[[moves]]\nat = {2.0 * k}\ntarget = {[0.3, 0.6, -0.2, 0.0, 0.0, 0.0] if k % 2 == 0 else [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]}\n"
    for k in range(14)
)


def whole_lines(path):
    """The file's complete lines: a write cut short by the kill leaves at most a last line
    without its newline, which a reader of a live log drops."""
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    return data[:end], data[end:]


def read_ticks_csv(path):
    text, torn = whole_lines(path)
    header = text.split(b"\n", 1)[0].decode()
    rows = np.loadtxt(io.BytesIO(text), delimiter=",", skiprows=1, ndmin=2)
    return header.split(","), rows, torn


def read_mcap_linearly(path):
    """Every message of the file, front to back, without its summary (an unfinished file has
    none): the `mcap` reader's non-seeking mode, chunk CRCs checked, so that a chunk cut short
    is refused whole. It stops at the end of what was written."""
    msgs = {t: [] for t in TOPICS + ["/events"]}
    schemas = {}
    with open(path, "rb") as f:
        reader = NonSeekingReader(f, validate_crcs=True)
        try:
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                schemas[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
                msgs.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
            ended = "footer"
        except (McapError, struct.error, EOFError) as e:  # the end of an unfinished file
            ended = type(e).__name__
    return msgs, schemas, ended


def test_a_killed_run_reads_back_to_its_last_flush(armctl, tmp_path):
    scenario = tmp_path / "long.toml"
    scenario.write_text(LONG)
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    # paced at 10x real time, so that the kill comes partway (30 s of plant time in 3 s)
    proc = subprocess.Popen([armctl, "run", str(scenario), "--out", str(killed), "--speed", "10", "--progress"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    reported = 0
    deadline = time.monotonic() + 60
    while reported < 5000:
        line = proc.stderr.readline()
        assert line, f"armctl ended before the kill (code {proc.wait()})"
        if "logged" in line:
            reported = int(line.split("logged ")[1].split(" ")[0])
        assert time.monotonic() < deadline
    assert proc.poll() is None, "the run must still be going when it is killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL

    # the same scenario, left to finish
    done = subprocess.run([armctl, "run", str(scenario), "--out", str(whole)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    names, full, torn = read_ticks_csv(whole / "ticks.csv")
    assert torn == b"" and full.shape == (30000, len(names))
    assert names[:3] == ["tick", "t [s]", "t_meas [s]"] and "q_meas_0 [rad]" in names and "tau_cmd_5 [N*m]" in names

    # CSV: every tick reported flushed is there, contiguous from 0, every row whole and equal to
    # the finished run's
    names_k, rows, torn = read_ticks_csv(killed / "ticks.csv")
    assert names_k == names
    n = rows.shape[0]
    assert reported <= n < 30000, (reported, n)
    assert np.array_equal(rows[:, 0], np.arange(n))
    assert np.array_equal(rows, full[:n], equal_nan=True), "a row differs from the finished run's"

    # MCAP: the same, on each of the four tick channels; the messages are whole JSON
    msgs, schemas, ended = read_mcap_linearly(killed / "run.mcap")
    assert ended != "footer", "a killed run's file has no footer"
    counts = [len(msgs[t]) for t in TOPICS]
    m = counts[0]
    assert counts == [m] * 4, counts
    assert reported <= m < 30000, (reported, m)
    for t in TOPICS:
        assert [d["tick"] for _, d in msgs[t]] == list(range(m)), t
        assert [lt for lt, _ in msgs[t]] == [round(d["t"] * 1e9) for _, d in msgs[t]]
        assert schemas[t][1:] == ("jsonschema", "json") and schemas[t][0].startswith("armctl.")
    # the link poses of every 10th tick of those, none torn (they share the ticks' chunks)
    assert [d["transforms"][-1]["child_frame_id"] for _, d in msgs["/tf"]] == ["flange"] * (-(-m // 10))
    q = names.index("q_meas_0 [rad]")
    tau = names.index("tau_cmd_0 [N*m]")
    k = min(n, m)
    pos = np.array([d["position"] for _, d in msgs["/joint_state"][:k]])
    cmd = np.array([d["effort"] for _, d in msgs["/command"][:k]])
    assert np.array_equal(pos, full[:k, q:q + 6]), "MCAP and CSV disagree on the measured positions"
    assert np.array_equal(cmd, full[:k, tau:tau + 6])
    assert all(d["kind"] in ("accepted", "started", "alarm", "hover", "replan", "arrival", "stopping", "payload_estimate") for _, d in msgs["/events"])

    # events.csv: whole rows of time, tick, kind, move, joint and JSON fields
    text, _ = whole_lines(killed / "events.csv")
    events = list(csv.reader(io.StringIO(text.decode())))
    assert events[0][0] == "t [s]" and len(events) > 3
    for e in events[1:]:
        assert len(e) == 6 and isinstance(json.loads(e[5]), dict), e


def test_a_finished_log_opens_with_its_summary(armctl, tmp_path):
    """A run that ends writes the MCAP summary: the seeking reader (what Foxglove and
    PlotJuggler use) finds every message through the chunk indexes, with the statistics."""
    out = tmp_path / "paper"
    done = subprocess.run([armctl, "run", str(REPO / "examples/scenarios/paper.toml"), "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    ticks = np.loadtxt(out / "ticks.csv", delimiter=",", skiprows=1)
    with open(out / "run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count > 4 * len(ticks)
        assert len(summary.chunk_indexes) >= len(ticks) // 100
        per_topic = {}
        for _, channel, message in reader.iter_messages():
            per_topic[channel.topic] = per_topic.get(channel.topic, 0) + 1
        assert [per_topic[t] for t in TOPICS] == [len(ticks)] * 4
        assert per_topic["/events"] >= 8  # accepted, started, alarms, hovers, replans, arrivals
        meta = list(reader.iter_metadata())
        assert meta and meta[0].name == "armctl.run" and meta[0].metadata["arm"] == "vicarm"
