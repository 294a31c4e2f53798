"""The arm in Foxglove's 3-D panel: every `run.mcap` (`Log.write_mcap`, `run_scenario`, `armctl
run`) carries the arm's URDF (the attachment `robot_description.urdf` and one
`/robot_description` message) — the user's own file for an arm read from one, a generated one
for the built-in arms — and its link poses on `/tf` (`foxglove.FrameTransforms`, every 10th
tick), read here with the `mcap` package as Foxglove reads them: the frames form one tree whose
links are the URDF's, and composed from the root to each link they are `Arm.fk` at the tick's
true link positions. Each test names the wrong code it would catch."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from mcap.reader import make_reader

import armctl
from conftest import REPO

SCENARIOS = REPO / "examples" / "scenarios"
ARM6 = REPO / "crates" / "armctl" / "tests" / "data" / "arm6.urdf"
EVERY = 10  # ticks between two /tf messages, the default


def read(path):
    """(schemas by topic, /tf messages as (log_time, sequence, data), /robot_description's
    messages, the attachments as {name: (media type, bytes)})."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {c.topic: (summary.schemas[c.schema_id].name, summary.schemas[c.schema_id].encoding, c.message_encoding) for c in summary.channels.values()}
        tf, desc = [], []
        for _, channel, m in reader.iter_messages(topics=["/tf", "/robot_description"], log_time_order=False):
            (tf if channel.topic == "/tf" else desc).append((m.log_time, m.sequence, json.loads(m.data)))
        attachments = {a.name: (a.media_type, a.data) for a in reader.iter_attachments()}
    return schemas, tf, desc, attachments


def matrix(t):
    """The 4×4 pose of one FrameTransform (translation m, rotation quaternion x, y, z, w)."""
    x, y, z, w = (t["rotation"][k] for k in "xyzw")
    r = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    out = np.eye(4)
    out[:3, :3] = r
    out[:3, 3] = [t["translation"][k] for k in "xyz"]
    return out


def tree(message):
    """{child: (parent, 4×4 pose in the parent)} of one /tf message; its one root."""
    frames = {t["child_frame_id"]: (t["parent_frame_id"], matrix(t)) for t in message["transforms"]}
    assert len(frames) == len(message["transforms"]), "a frame given twice"
    roots = {p for p, _ in frames.values()} - frames.keys()
    assert len(roots) == 1, f"every parent is a frame of the message, but for one root: {roots}"
    return frames, roots.pop()


def pose_in_root(frames, root, frame):
    """The pose of `frame` in `root`, composed from the root down (parent · child)."""
    chain = []
    while frame != root:
        parent, t = frames[frame]
        chain.append(t)
        frame = parent
        assert len(chain) <= len(frames), "the frames form a loop"
    out = np.eye(4)
    for t in reversed(chain):
        out = out @ t
    return out


def link_pose(arm, q, link):
    """The pose of `link` at `q`: one of the arm's frames (a URDF's links), or a link of the
    generated description (`base` the base, `link_j` joint j's moving frame)."""
    if link in arm.frames:
        return arm.fk(q, frame=link)
    if link == "base":
        return np.eye(4)
    if link.startswith("link_"):
        return arm.link_poses(q)[int(link[5:])]
    return arm.fk(q) if link == "flange" else None


def check_poses(tf, arm, log, links, root_name="world"):
    """The /tf messages against the run: catches another decimation, a log time or timestamp
    other than the tick's, the transforms composed child-first, a quaternion read w-first, and
    the measured positions used where the true ones are logged. Each link's pose composed from
    the root is `Arm.fk` at the tick's true positions (`"flange"` the flange)."""
    n = len(log)
    assert [s for _, s, _ in tf] == list(range(0, n, EVERY))
    measured_differs = False
    for log_time, k, message in tf:
        ns = round(log.time[k] * 1e9)
        assert log_time == ns
        assert all(t["timestamp"]["sec"] * 10**9 + t["timestamp"]["nsec"] == ns for t in message["transforms"])
        frames, root = tree(message)
        assert root == root_name
        assert set(frames) | {root} == set(links) | {"world"}, "a /tf frame that is not a URDF link, or a link without a pose"
        for link in links:
            got = pose_in_root(frames, root, link)
            want = link_pose(arm, log.link_position[k], link)
            assert np.max(np.abs(got - want)) < 1e-9, (k, link, got, want)
        want = arm.fk(log.link_position[k])
        measured_differs |= np.max(np.abs(arm.fk(log.measured_position[k]) - want)) > 1e-9
    assert measured_differs, "true and measured poses never differ: the test would not tell them apart"


def check_users_urdf(path, arm, log, source):
    """An arm read from the URDF file `source`: the file carries that file, byte for byte, and
    /tf hangs each of its links on its URDF parent (catches the generated description or its
    link names used for a URDF arm, and a fixed or off-chain link left out or re-parented)."""
    schemas, tf, desc, attachments = read(path)
    assert schemas["/tf"] == ("foxglove.FrameTransforms", "jsonschema", "json")
    media, urdf = attachments["robot_description.urdf"]
    assert media == "application/xml" and urdf == source.read_bytes()
    assert len(desc) == 1 and desc[0][0] == 0 and desc[0][2]["data"] == source.read_text()
    robot = ET.fromstring(urdf)
    links = [link.get("name") for link in robot.iter("link")]
    parent = {j.find("child").get("link"): j.find("parent").get("link") for j in robot.iter("joint")}
    for _, _, message in tf[:3]:
        got = {t["child_frame_id"]: t["parent_frame_id"] for t in message["transforms"]}
        roots = [link for link in links if link not in parent]
        assert got == {**parent, **{r: "world" for r in roots if r != "world"}}
    check_poses(tf, arm, log, links)


def check_arm(path, arm, log, tmp_path):
    """What Foxglove needs of the file at `path`, for the run `log` of `arm`, a built-in arm."""
    schemas, tf, desc, attachments = read(path)
    # catches another schema name, encoding, or a channel left out
    assert schemas["/tf"] == ("foxglove.FrameTransforms", "jsonschema", "json")
    assert schemas["/robot_description"] == ("std_msgs/String", "jsonschema", "json")

    # the description: catches a missing attachment, another name or media type, text that is
    # not XML, and link names that are not the frame ids of /tf (the URDF layer would then draw
    # nothing where the links are)
    media, urdf = attachments["robot_description.urdf"]
    assert media == "application/xml"
    robot = ET.fromstring(urdf)
    links = [link.get("name") for link in robot.iter("link")]
    assert links == ["base"] + [f"link_{j}" for j in range(arm.dof)] + ["flange"]
    moving = [j for j in robot.iter("joint") if j.get("type") != "fixed"]
    assert [j.get("name") for j in moving] == [j.name for j in armctl.Plant(arm).describe().joints]
    assert len(desc) == 1 and desc[0][0] == 0 and desc[0][2]["data"] == urdf.decode()
    # read back as an arm, it is the arm (catches a wrong origin or axis in the text)
    (tmp_path / "described.urdf").write_bytes(urdf)
    described = armctl.Arm.from_urdf(str(tmp_path / "described.urdf"))
    for q in np.random.default_rng(5).uniform(-1.0, 1.0, (20, arm.dof)):
        q = np.clip(q, arm.joint_limits[:, 0], arm.joint_limits[:, 1])
        assert np.max(np.abs(described.fk(q) - arm.fk(q))) < 1e-9

    check_poses(tf, arm, log, links)


def run_of(arm):
    """A short simulated move of `arm` (0.2 rad on every joint, within its range)."""
    q0 = np.clip(np.zeros(arm.dof), arm.joint_limits[:, 0], arm.joint_limits[:, 1])
    target = np.clip(q0 + 0.2, arm.joint_limits[:, 0], arm.joint_limits[:, 1])
    controller = armctl.Controller(arm)
    log = armctl.simulate(armctl.Plant(arm, seed=3, q0=q0), controller, [{"position": target}], duration=0.6)
    assert len(log) > 100
    return log


def test_write_mcap_carries_the_users_urdf(tmp_path):
    arm = armctl.Arm.from_urdf(str(ARM6))
    log = run_of(arm)
    log.write_mcap(tmp_path / "run.mcap")
    check_users_urdf(tmp_path / "run.mcap", arm, log, ARM6)


def test_a_published_arm_with_a_gripper(tmp_path):
    # the Panda's fingers hang off the hand on prismatic joints, locked with the tip named:
    # catches the locked links left off /tf or posed anywhere but at their zero position
    bench_arms = pytest.importorskip("armctl.bench_arms")
    try:
        source = bench_arms.robots_dir() / "panda_description" / "urdf" / "panda.urdf"
    except armctl.FileError:
        pytest.skip("example-robot-data is not installed")
    arm = armctl.Arm.from_urdf(str(source), tip_link="panda_hand")
    log = run_of(arm)
    log.write_mcap(tmp_path / "run.mcap")
    check_users_urdf(tmp_path / "run.mcap", arm, log, source)


@pytest.mark.parametrize("arm_of", [armctl.Arm.vicarm, armctl.Arm.stanford], ids=["vicarm", "stanford"])
def test_write_mcap_carries_the_arm(arm_of, tmp_path):
    arm = arm_of()
    q0 = np.clip(np.zeros(arm.dof), arm.joint_limits[:, 0], arm.joint_limits[:, 1])
    target = np.clip(q0 + 0.2, arm.joint_limits[:, 0], arm.joint_limits[:, 1])
    # the Stanford arm's drives give no top speed or torque: the controller is given them
    controller = armctl.Controller(arm, max_velocity=[1.0] * arm.dof, max_torque=[200.0] * arm.dof) if arm.name == "stanford" else armctl.Controller(arm)
    log = armctl.simulate(armctl.Plant(arm, seed=3, q0=q0), controller, [{"position": target}], duration=0.6)
    assert len(log) > 100
    log.write_mcap(tmp_path / "run.mcap")
    check_arm(tmp_path / "run.mcap", arm, log, tmp_path)


def test_run_scenario_carries_the_arm(tmp_path):
    # pick_and_place drives the PUMA 560, whose DH frames turn by ±90° about x: catches an
    # rpy in the URDF or a quaternion on /tf that loses precision there
    log = armctl.run_scenario(str(SCENARIOS / "pick_and_place.toml"), out=tmp_path)
    check_arm(tmp_path / "run.mcap", armctl.Arm.puma560(), log, tmp_path)
