"""The Python examples run, write their figure, and show what they claim: each example's
`main(out_dir)` is called and what it returns is checked against an independent computation or
an invariant. Each check names the wrong code it catches."""
import pathlib
import runpy
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import armctl

DIR = pathlib.Path(__file__).resolve().parents[3] / "examples" / "python"
EXAMPLES = sorted(p for p in DIR.glob("[0-9]*.py"))


@pytest.fixture
def load(monkeypatch, tmp_path):
    """Run an example's module (not as __main__) and return its namespace; its helper module
    `_figure` is found next to it, as when it is run as a script."""
    monkeypatch.syspath_prepend(str(DIR))
    monkeypatch.chdir(tmp_path)

    def load(prefix):
        (path,) = [p for p in EXAMPLES if p.name.startswith(prefix)]
        return runpy.run_path(str(path), run_name="example")

    return load


def check_png(path):
    # catches an example that wrote no figure, another format, or an empty canvas (a blank
    # 800 × 500 PNG is ~2 kB)
    assert path is not None, "no figure"
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 10_000, f"{path}: {len(data)} bytes"


def integrate(segments, duration):
    """A joint's end state from its segments, integrated here (not with the plan's sampler);
    each segment must start where the one before ends."""
    for (t0, q0, v0, a0), (t1, q1, v1, _) in zip(segments[:-1], segments[1:]):
        dt = t1 - t0
        assert abs(q0 + v0 * dt + 0.5 * a0 * dt * dt - q1) < 1e-9 and abs(v0 + a0 * dt - v1) < 1e-9, "segments do not join"
    t0, q0, v0, a0 = segments[-1]
    dt = duration - t0
    return q0 + v0 * dt + 0.5 * a0 * dt * dt, v0 + a0 * dt


def min_time(d, v, a):
    """Rest-to-rest minimum time: a trapezoid or a triangle."""
    d = abs(d)
    return d / v + v / a if d >= v * v / a else 2.0 * np.sqrt(d / a)


def test_every_example_is_numbered_and_checked():
    # catches an example added without a check here
    numbers = sorted(p.name[:2] for p in EXAMPLES)
    assert numbers == ["01", "02", "03", "04", "05", "06", "07", "08", "09", "10"], numbers


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_as_a_script(path, capsys, tmp_path, monkeypatch):
    # run as a user runs it: argv[1] is the output folder, and the figure lands there
    if path.name.startswith("08"):
        pytest.importorskip("mujoco")
    monkeypatch.setattr("sys.argv", [str(path), str(tmp_path)])
    monkeypatch.syspath_prepend(str(DIR))
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(path), run_name="__main__")
    assert capsys.readouterr().out.strip()
    assert list(tmp_path.glob("*.png")), "no figure in the output folder"


def test_01_plan_one_joint(load, tmp_path):
    ns = load("01")
    r = ns["main"](tmp_path)
    # catches a planner off minimum time: 1 rad, 1 rad/s, 2 rad/s² is 0.5 s up, 0.5 s cruise, 0.5 s down
    assert abs(r["trajectory"].duration - 1.5) < 1e-9
    # catches segments that do not add up to the target, or break the limits
    q, v = integrate(r["segments"], r["trajectory"].duration)
    assert abs(q - 1.0) < 1e-9 and abs(v) < 1e-9
    assert np.all(np.abs(r["segments"][:, 3]) <= 2.0 + 1e-12) and np.all(np.abs(r["segments"][:, 2]) <= 1.0 + 1e-12)
    check_png(r["figure"])


def test_02_synchronise_six(load, tmp_path):
    ns = load("02")
    r = ns["main"](tmp_path)
    p, tr = ns["PROBLEM"], r["trajectory"]
    mins = [min_time(b - a, v, acc) for a, b, v, acc in zip(p["position"], p["target_position"], p["max_velocity"], p["max_acceleration"])]
    # catches a wrong minimum time per joint, and synchronising to anything but the slowest
    np.testing.assert_allclose(tr.min_durations, mins, atol=1e-9)
    assert abs(tr.duration - max(mins)) < 1e-9
    for j in range(6):
        # catches a joint that misses its target, or arrives early (not stretched)
        q, v = integrate(tr.segments(j), tr.duration)
        assert abs(q - p["target_position"][j]) < 1e-9 and abs(v) < 1e-9
        assert abs(tr.at_time(tr.duration - 0.02)[1][j]) > 1e-6, f"joint {j} still 20 ms before the end"
    check_png(r["figure"])


def test_03_chain_calls(load, tmp_path):
    ns = load("03")
    r = ns["main"](tmp_path)
    a, b, p = r["first"], r["second"], ns["FIRST"]
    for j in range(3):
        q, v = integrate(a.segments(j), a.duration)
        # catches a first call off its target or (where not relaxed) its final velocity
        assert abs(q - p["target_position"][j]) < 1e-9
        if not a.relaxed[j]:
            assert abs(v - p["target_velocity"][j]) < 1e-9
        # catches a second call that does not start from the first's end state
        end, start = a.at_time(a.duration), b.at_time(0.0)
        assert abs(end[0][j] - start[0][j]) < 1e-9 and abs(end[1][j] - start[1][j]) < 1e-9
        q2, v2 = integrate(b.segments(j), b.duration)
        assert abs(q2 - ns["SECOND_TARGET"][j]) < 1e-9 and abs(v2) < 1e-9
    assert np.any(np.abs(a.final_velocity) > 0.1), "nothing passes through moving"
    check_png(r["figure"])


def test_04_illegal_illogical_daring(load, tmp_path):
    r = load("04")["main"](tmp_path)
    # catches refusals of the wrong class, or blamed on the wrong joint
    assert (r["illegal"].kind, r["illegal"].joint) == ("out_of_reach", 0), str(r["illegal"])
    assert (r["illogical"].kind, r["illogical"].joint) == ("illogical", 1), str(r["illogical"])
    # allowed, the illogical call overshoots 0.5 rad and comes back at −0.3 rad/s
    o = r["overshoot"]
    assert o.position_extrema[1][1] > 0.5 + 1e-3
    q, v = integrate(o.segments(1), o.duration)
    assert abs(q - 0.5) < 1e-9 and abs(v + 0.3) < 1e-9
    # catches a wrong daring flag: joint 0's sampled peak speed is above 80 % of 1 rad/s, joint 1's not
    d = r["daring"]
    V = d.sample(np.linspace(0.0, d.duration, 1001))[1]
    peaks = np.abs(V).max(axis=0)
    assert peaks[0] > 0.8 and peaks[1] <= 0.8, peaks
    assert list(d.daring_joints) == [True, False]
    check_png(r["figure"])


def test_05_cartesian_move(load, tmp_path):
    ns = load("05")
    r = ns["main"](tmp_path)
    arm = armctl.Arm.puma560()
    # catches an IK solution that does not reach the asked pose
    assert len(r["solutions"]) >= 2
    for q in r["solutions"]:
        np.testing.assert_allclose(arm.fk(q), r["target"], atol=1e-9)
    # catches the controller taking another solution than the one nearest the start
    nearest = min(r["solutions"], key=lambda q: np.sum((q - ns["START"]) ** 2))
    np.testing.assert_allclose(r["chosen"], nearest, atol=1e-9)
    # catches a closed loop that does not get there: the flange within 1 mm
    assert r["holding"]
    assert np.linalg.norm(arm.fk(r["final_q"])[:3, 3] - r["target"][:3, 3]) < 1e-3
    check_png(r["figure"])


def test_06_closed_loop(load, tmp_path):
    ns = load("06")
    r = ns["main"](tmp_path)
    log = r["log"]
    # catches a supervisor that never notices the payload
    kinds = [e.kind for e in log.events]
    assert kinds.count("alarm") >= 1 and kinds.count("replan") >= 1, kinds
    # catches a loop that stops short: the final error recomputed from the log's true drive-shaft
    # positions (what the controller senses; the links differ by the gears' backlash) under 1 mrad
    err = np.abs(log.motor_position[-1] - ns["TARGET"]).max()
    assert err < 1e-3, err
    # and the example's printed figure is that one (evaluate judges the sensed, drive-shaft side)
    assert r["outcome"].completed and abs(r["outcome"].final_error - err) < 1e-9, (r["outcome"].final_error, err)
    check_png(r["figure"])


def test_07_water_tank(load, tmp_path):
    r = load("07")["main"](tmp_path)
    # catches a tank that does nothing (or is not applied): the water makes the move later
    assert r["water"].completion_time > r["air"].completion_time + 0.01, (r["air"].completion_time, r["water"].completion_time)
    # the load alone needs no replan; the load in water does
    assert r["air"].replans == 0 and r["water"].replans >= 1, (r["air"].replans, r["water"].replans)
    assert r["air"].completed and r["water"].completed
    check_png(r["figure"])


def test_08_mujoco(load, tmp_path):
    pytest.importorskip("mujoco")
    r = load("08")["main"](tmp_path)
    # catches a bridge that does not carry the controller to the target in MuJoCo
    m = r["mujoco"]
    assert m.completed and m.final_error < 1e-3, m
    # catches a payload lost on the way into MuJoCo: the supervisor must notice 2 kg there too
    assert m.alarms >= 1 and m.replans >= 1, m
    check_png(r["figure"])


def test_09_urdf(load, tmp_path):
    ns = load("09")
    r = ns["main"](tmp_path)
    arm = r["arm"]
    # catches a chain misread (fixed joints counted, joints lost) and links dropped as frames
    root = ET.parse(ns["URDF"]).getroot()
    moving = [j for j in root.iter("joint") if j.get("type") != "fixed"]
    assert arm.dof == len(moving) == 6
    links = {l.get("name") for l in root.iter("link")}
    assert links <= set(arm.frames), links - set(arm.frames)
    # catches frame poses that disagree with the URDF: tool0 is wrist_3_link times the fixed
    # joint's origin, read here from the XML
    (mount,) = [j for j in root.iter("joint") if j.find("child").get("link") == "tool0"]
    o = mount.find("origin")
    xyz = np.array([float(x) for x in (o.get("xyz") or "0 0 0").split()])
    roll, pitch, yaw = [float(x) for x in (o.get("rpy") or "0 0 0").split()]
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    R = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], [-sp, cp * sr, cp * cr]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, xyz
    parent = mount.find("parent").get("link")
    np.testing.assert_allclose(r["poses"]["tool0"], r["poses"][parent] @ T, atol=1e-12)
    np.testing.assert_allclose(r["poses"]["base_link"][:3, 3], np.zeros(3), atol=1e-12)
    check_png(r["figure"])


def test_10_arm_and_plant(load, tmp_path):
    r = load("10")["main"](tmp_path)
    # catches falling accelerations that do not solve M q̈ + g = 0 (τ = 0, q̇ = 0)
    np.testing.assert_allclose(r["mass_matrix"] @ r["falling"], -r["gravity"], atol=1e-8)
    np.testing.assert_allclose(r["mass_matrix"], r["mass_matrix"].T, atol=1e-12)
    # catches brakes that do not release, or a servo that never catches the arm
    assert r["fell"] > 1e-3 and abs(r["final_speed"]) < 1e-2, (r["fell"], r["final_speed"])
    check_png(r["figure"])
