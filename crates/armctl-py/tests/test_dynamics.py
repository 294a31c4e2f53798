"""armctl's rigid-body dynamics against Pinocchio (PyPI `pin` 4.1.0) on the same arms.

The Pinocchio model is built from armctl's own description of the arm (joint placements, axes,
link inertias, flange and payload) for the built-in models, and read straight from the file by
Pinocchio's own parser for URDF arms, so there it is an independent oracle of the loader too.
Rotor inertia is left out on both sides (``model.armature = 0``) except in the armature test.

Agreement criterion: |armctl − pin| ≤ 1e-9 · max(1, ‖pin‖∞) per quantity and state, i.e.
absolute below unit magnitude and relative above it. Run this file as a script to print the
largest absolute and relative differences per model and quantity.
"""

import glob
import os

import numpy as np
import pytest

import armctl

pin = pytest.importorskip("pinocchio")

TOL = 1e-9
STATES = 1000
HERE = os.path.dirname(os.path.abspath(__file__))
URDF_DIR = os.path.normpath(os.path.join(HERE, "..", "..", "armctl", "tests", "data"))
URDFS = sorted(glob.glob(os.path.join(URDF_DIR, "*.urdf")))


def se3(t):
    t = np.asarray(t)
    return pin.SE3(t[:3, :3].copy(), t[:3, 3].copy())


def pin_model_from_arm(arm):
    """The arm rebuilt joint by joint in Pinocchio from armctl's description."""
    model = pin.Model()
    parent = 0
    places, axes, kinds, links = arm.joint_placements(), arm.joint_axes(), arm.joint_kinds(), arm.link_inertias()
    for i in range(arm.dof):
        axis = np.asarray(axes[i], dtype=float)
        z = np.array_equal(axis, [0.0, 0.0, 1.0])
        if kinds[i] == "revolute":
            joint = pin.JointModelRZ() if z else pin.JointModelRevoluteUnaligned(axis)
        else:
            joint = pin.JointModelPZ() if z else pin.JointModelPrismaticUnaligned(axis)
        parent = model.addJoint(parent, joint, se3(places[i]), f"joint{i + 1}")
        mass, com, inertia = links[i]
        model.appendBodyToJoint(parent, pin.Inertia(mass, np.asarray(com), np.asarray(inertia)), pin.SE3.Identity())
    mass, com, inertia = arm.payload()
    if mass > 0 or np.any(np.asarray(inertia) != 0):
        model.appendBodyToJoint(parent, pin.Inertia(mass, np.asarray(com), np.asarray(inertia)), se3(arm.flange_placement()))
    model.gravity.linear = np.asarray(arm.gravity_vector())
    model.armature[:] = 0.0
    return model


class Pin:
    """Pinocchio's answers in joint space, whatever its configuration layout (a continuous URDF
    joint takes (cos q, sin q) in Pinocchio)."""

    def __init__(self, model):
        self.model = model
        self.data = model.createData()
        assert model.nv > 0

    def config(self, q):
        out = np.zeros(self.model.nq)
        for j, jm in enumerate(self.model.joints[1:]):
            if jm.nq == 1:
                out[jm.idx_q] = q[jm.idx_v]
            elif jm.nq == 2 and jm.nv == 1:
                out[jm.idx_q : jm.idx_q + 2] = np.cos(q[jm.idx_v]), np.sin(q[jm.idx_v])
            else:
                raise ValueError(f"joint {j} has nq={jm.nq}, nv={jm.nv}")
        return out

    def rnea(self, q, qd, qdd):
        return pin.rnea(self.model, self.data, self.config(q), qd, qdd).copy()

    def crba(self, q):
        return pin.crba(self.model, self.data, self.config(q)).copy()  # full symmetric in Python

    def gravity(self, q):
        return pin.computeGeneralizedGravity(self.model, self.data, self.config(q)).copy()

    def coriolis(self, q, qd):
        return pin.nonLinearEffects(self.model, self.data, self.config(q), qd).copy() - self.gravity(q)

    def aba(self, q, qd, tau):
        return pin.aba(self.model, self.data, self.config(q), qd, tau).copy()


def models():
    """(name, armctl arm, Pinocchio model, how to skip) for every arm compared."""
    cases = []
    puma = armctl.Arm.puma560()
    cases.append(pytest.param(lambda: (puma, pin_model_from_arm(puma)), id="puma560"))

    def puma_with_payload():
        arm = armctl.Arm.puma560()
        arm.set_payload(2.5, [0.01, -0.02, 0.08], [0.01, 0.012, 0.008, 0.001, 0.0, -0.002])
        return arm, pin_model_from_arm(arm)

    cases.append(pytest.param(puma_with_payload, id="puma560+payload"))
    has_stanford = hasattr(armctl.Arm, "stanford")
    cases.append(
        pytest.param(
            lambda: (armctl.Arm.stanford(), pin_model_from_arm(armctl.Arm.stanford())),
            id="stanford",
            marks=pytest.mark.skipif(not has_stanford, reason="Arm.stanford() is not in this build yet"),
        )
    )
    has_urdf = hasattr(armctl.Arm, "from_urdf")
    if URDFS:
        for path in URDFS:
            cases.append(
                pytest.param(
                    (lambda p: lambda: (armctl.Arm.from_urdf(p), pin.buildModelFromUrdf(p)))(path),
                    id=os.path.basename(path),
                    marks=pytest.mark.skipif(not has_urdf, reason="Arm.from_urdf() is not in this build yet"),
                )
            )
    else:
        cases.append(
            pytest.param(None, id="urdf", marks=pytest.mark.skip(reason=f"no *.urdf in {URDF_DIR} yet"))
        )
    return cases


def random_states(dof, count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, dof), rng.uniform(-2, 2, dof), rng.uniform(-5, 5, dof)


def compare(make, count=STATES, seed=0):
    """Largest (absolute, relative) difference per quantity over `count` random states."""
    arm, model = make()
    p = Pin(model)
    assert model.nv == arm.dof
    worst = {k: [0.0, 0.0] for k in ("inverse_dynamics", "mass_matrix", "gravity", "coriolis", "forward_dynamics")}

    def record(name, got, want):
        got, want = np.asarray(got), np.asarray(want)
        assert got.shape == want.shape, name
        err = float(np.max(np.abs(got - want)))
        scale = max(1.0, float(np.max(np.abs(want))))
        w = worst[name]
        w[0] = max(w[0], err)
        w[1] = max(w[1], err / max(float(np.max(np.abs(want))), 1e-300))
        assert err <= TOL * scale, f"{name}: {got} vs {want} (diff {err:.3e})"

    for q, qd, qdd in random_states(arm.dof, count, seed):
        record("inverse_dynamics", arm.inverse_dynamics(q, qd, qdd), p.rnea(q, qd, qdd))
        record("mass_matrix", arm.mass_matrix(q), p.crba(q))
        record("gravity", arm.gravity(q), p.gravity(q))
        record("coriolis", arm.coriolis(q, qd), p.coriolis(q, qd))
        tau = p.rnea(q, qd, qdd)
        record("forward_dynamics", arm.forward_dynamics(q, qd, tau), p.aba(q, qd, tau))
    return worst


@pytest.mark.parametrize("make", models())
def test_agrees_with_pinocchio(make):
    compare(make)


def test_armature_agrees_with_pinocchio():
    arm = armctl.Arm.puma560()
    model = pin_model_from_arm(arm)
    model.armature[:] = arm.armature()
    p = Pin(model)
    for q, qd, qdd in random_states(arm.dof, 200, 1):
        tau = p.rnea(q, qd, qdd)  # includes armature·q̈
        got = arm.forward_dynamics(q, qd, tau, armature=True)
        assert np.max(np.abs(got - qdd)) <= TOL * max(1.0, np.max(np.abs(qdd)))
        assert np.allclose(arm.forward_dynamics(q, qd, tau, armature=arm.armature()), got, rtol=0, atol=1e-12)


def test_the_comparison_can_fail():
    # A slightly different gravity in the oracle must be caught.
    arm = armctl.Arm.puma560()
    model = pin_model_from_arm(arm)
    model.gravity.linear = np.array([0.0, 0.0, -9.80665])
    with pytest.raises(AssertionError):
        compare(lambda: (arm, model), count=5)


def test_bad_input_raises_dynamics_error_naming_argument_and_joint():
    # Catches a reader that does not check the length against the arm, or a core error mapped
    # to a bare ValueError without `.joint`.
    arm = armctl.Arm.puma560()
    with pytest.raises(armctl.DynamicsError, match="q has 5 entries, the arm has 6 joints") as ei:
        arm.gravity([0.0] * 5)
    assert ei.value.joint == 5
    with pytest.raises(armctl.DynamicsError, match=r"joint 2: qd is NaN, not a finite number") as ei:
        arm.inverse_dynamics(np.zeros(6), [0, 0, np.nan, 0, 0, 0], np.zeros(6))
    assert ei.value.joint == 2 and isinstance(ei.value, ValueError)
    # Lists and arrays both work.
    assert np.array_equal(arm.gravity([0.0] * 6), arm.gravity(np.zeros(6)))


if __name__ == "__main__":
    print(f"{'model':<18} {'quantity':<18} {'max abs':>10} {'max rel':>10}")
    for case in models():
        if case.values[0] is None or any(getattr(m, "args", [False])[0] for m in case.marks if m.name == "skipif"):
            print(f"{case.id:<18} skipped")
            continue
        for name, (a, r) in compare(case.values[0]).items():
            print(f"{case.id:<18} {name:<18} {a:10.2e} {r:10.2e}")
