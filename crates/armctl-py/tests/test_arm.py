"""Arm bindings: FK against Pinocchio on the URDF test arm, IK round trips, errors."""

import errno
from pathlib import Path

import numpy as np
import pytest

import armctl

ARM6 = Path(__file__).resolve().parents[2] / "armctl" / "tests" / "data" / "arm6.urdf"


def test_models_and_properties():
    for make, dof in [(armctl.Arm.puma560, 6), (armctl.Arm.vicarm, 6), (armctl.Arm.stanford, 6)]:
        arm = make()
        assert arm.dof == dof
        lim = arm.joint_limits
        assert lim.shape == (dof, 2) and np.all(lim[:, 0] <= lim[:, 1])
    assert armctl.Arm.vicarm().name == "vicarm"


def test_fk_matches_pinocchio_on_the_urdf_arm():
    pin = pytest.importorskip("pinocchio")
    arm = armctl.Arm.from_urdf(str(ARM6))
    model = pin.buildModelFromUrdf(str(ARM6))
    data = model.createData()
    frame = model.getFrameId("tool0")
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 6)
        # Pinocchio stores a continuous joint as (cos, sin).
        qp = []
        for i, qi in enumerate(q):
            qp += [qi] if model.joints[i + 1].nq == 1 else [np.cos(qi), np.sin(qi)]
        qp = np.array(qp)
        pin.framesForwardKinematics(model, data, qp)
        expected = data.oMf[frame].homogeneous
        assert np.allclose(arm.fk(q), expected, atol=1e-12)
        poses = arm.link_poses(q)
        assert poses.shape == (6, 4, 4)
        for i in range(6):
            assert np.allclose(poses[i], data.oMi[i + 1].homogeneous, atol=1e-12)
        # Jacobian: Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian is the same quantity
        # (flange-origin velocity and angular velocity in base axes), linear rows first.
        pin.computeJointJacobians(model, data, qp)
        jp = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        assert np.allclose(arm.jacobian(q), jp, atol=1e-12)


@pytest.mark.parametrize("make", [armctl.Arm.puma560, armctl.Arm.vicarm])
def test_ik_round_trip(make):
    arm = make()
    lim = np.clip(arm.joint_limits, -np.pi, np.pi)
    rng = np.random.default_rng(2)
    for _ in range(200):
        q = rng.uniform(lim[:, 0], lim[:, 1])
        t = arm.fk(q)
        sols = arm.ik(t, near=q)
        assert 1 <= len(sols) <= 8
        assert np.allclose(sols[0][0], q, atol=1e-8)
        labels = {label for _, label in sols}
        assert len(labels) == len(sols)
        for qs, label in sols:
            assert np.allclose(arm.fk(qs), t, atol=1e-10), label


def test_ik_takes_the_pose_as_pose():
    # `pose=` is the keyword; `t=` (time everywhere else) still works with a warning. Catches
    # the keyword left `t`, the old one dropped, a silent old spelling, and a pose given twice
    # or not at all taken as anything but a TypeError.
    arm = armctl.Arm.puma560()
    q = np.array([0.2, -0.4, 0.3, 0.1, 0.5, -0.2])
    want = arm.ik(arm.fk(q), near=q)
    got = arm.ik(pose=arm.fk(q), near=q)
    assert [label for _, label in got] == [label for _, label in want]
    assert all(np.array_equal(a, b) for (a, _), (b, _) in zip(got, want))
    with pytest.warns(DeprecationWarning, match="pose="):
        old = arm.ik(t=arm.fk(q), near=q)
    assert all(np.array_equal(a, b) for (a, _), (b, _) in zip(old, want))
    with pytest.raises(TypeError, match="once"):
        arm.ik(arm.fk(q), t=arm.fk(q))
    with pytest.raises(TypeError, match="needs the pose"):
        arm.ik()
    with pytest.raises(armctl.KinematicsError, match="pose"):
        arm.ik(pose=np.eye(3))


def test_ik_dls_for_the_stanford_arm():
    arm = armctl.Arm.stanford()
    q = np.array([0.3, -0.5, 0.6, 0.2, 0.4, -0.3])
    t = arm.fk(q)
    (qs, label), = arm.ik(t, near=q + 0.05)
    assert label == "dls"
    assert np.allclose(arm.fk(qs), t, atol=1e-10)


def test_errors_are_typed():
    arm = armctl.Arm.vicarm()
    far = np.eye(4)
    far[2, 3] = 5.0
    with pytest.raises(armctl.IkError, match="out of reach"):
        arm.ik(far)
    assert issubclass(armctl.IkError, ValueError) and issubclass(armctl.ModelError, ValueError)
    with pytest.raises(ValueError):
        arm.fk([0.0] * 5)
    with pytest.raises(ValueError):
        arm.ik(np.eye(3))
    # a missing file is a FileError, as run_scenario's is (catches the ModelError it was)
    with pytest.raises(armctl.FileError) as ei:
        armctl.Arm.from_urdf("does_not_exist.urdf")
    assert isinstance(ei.value, OSError) and ei.value.errno == errno.ENOENT and ei.value.filename == "does_not_exist.urdf"
    with pytest.raises(armctl.ModelError, match="mass"):
        arm.set_payload(-1.0, [0, 0, 0], np.eye(3) * 1e-3)
    arm.set_payload(0.45, [0, 0, 0.02], np.eye(3) * 1e-4)


# A published-style URDF: a base frame, two joints, then a flange and a tool0 on fixed joints
# and a camera on the first link (the same arm as the Rust test kinematics_urdf.rs).
PUBLISHED = """<robot name="pub">
  <link name="base_link"/><link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="flange"/><link name="tool0"/><link name="camera"/>
  <joint name="base_link-base" type="fixed"><parent link="base_link"/><child link="base"/></joint>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="40" velocity="2.5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="20" velocity="3"/></joint>
  <joint name="l1-camera" type="fixed"><parent link="l1"/><child link="camera"/><origin xyz="0.05 0 0.3"/></joint>
  <joint name="l2-flange" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0.4 0 0"/></joint>
  <joint name="flange-tool0" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0 0 0.1" rpy="0 1.5707963267948966 0"/></joint>
</robot>"""


def test_urdf_frames_from_python(tmp_path):
    """Frames by name from Python: fk of the camera turns with joint 0 only (by hand: (0.05, 0,
    0.3) turned π/2 about z), the flange is tool0, the frame Jacobian matches differences of fk,
    and an unknown frame is a KinematicsError with .setting "frame" (catches the frame argument
    ignored, and frames not exposed)."""
    path = tmp_path / "pub.urdf"
    path.write_text(PUBLISHED)
    arm = armctl.Arm.from_urdf(str(path))
    assert {"base", "camera", "flange", "tool0", "l1", "l2"} <= set(arm.frames)
    assert arm.locked_joints == []
    q = np.array([np.pi / 2, -np.pi / 2])
    np.testing.assert_allclose(arm.fk(q, frame="camera")[:3, 3], [0.0, 0.05, 0.3], atol=1e-12)
    np.testing.assert_allclose(arm.fk(q), arm.fk(q, frame="tool0"), atol=1e-12)
    np.testing.assert_allclose(arm.fk(q)[:3, 3], [0.0, -0.1, 0.9], atol=1e-12)
    j = arm.jacobian(q, frame="camera")
    h = 1e-6
    for c in range(2):
        dq = np.zeros(2)
        dq[c] = h
        v = (arm.fk(q + dq, frame="camera")[:3, 3] - arm.fk(q - dq, frame="camera")[:3, 3]) / (2 * h)
        np.testing.assert_allclose(j[:3, c], v, atol=1e-8)
    assert np.all(j[:, 1] == 0.0)
    with pytest.raises(armctl.KinematicsError) as e:
        arm.fk(q, frame="gripper")
    assert e.value.setting == "frame" and "tool0" in str(e.value)
    # URDF limits are the controller's defaults
    ctl = armctl.Controller(arm)
    np.testing.assert_array_equal(ctl.max_velocity, [2.5, 3.0])
