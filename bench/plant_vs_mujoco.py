"""One 1 ms step of armctl's plant against MuJoCo's mj_step on the same arm.

The MJCF is generated here from armctl's own PUMA 560 model (`Plant.describe()`): nested
bodies at the joint placements, hinge joints about the model's axes, link mass, centre of
mass and full inertia, and per joint MuJoCo's nearest equivalents of the drive: `armature`
(rotor inertia at the joint), `damping` (viscous), `frictionloss` (the mean Coulomb level;
MuJoCo has one level and no breakaway), a motor actuator with the stall torque as force
range, jointpos + jointvel sensors, and the same payload as a body at the flange. MuJoCo has
no backlash, brakes, quantisation or sensor noise, and its fluid model is not a box; armctl
has no joint end stops, so the MJCF joints are unlimited too. The table shows armctl with and
without backlash and MuJoCo with and without a fluid medium.

Usage: python bench/plant_vs_mujoco.py [--native-us X]  (X: criterion median of
`plant_step_all_effects`, µs, to print alongside).
"""

import argparse
import statistics
import time

import mujoco
import numpy as np

import armctl

PAYLOAD = (5.0, (0.0, 0.0, 0.05), (0.01, 0.01, 0.01, 0.0, 0.0, 0.0))
TANK = ((-2.0, -2.0, 0.0), (2.0, 2.0, 2.0), 5.0, 1.0)
Q0 = [0.2, 0.5, -0.6, 0.3, 0.4, 0.1]


def fmt(v):
    return " ".join(f"{x:.9g}" for x in v)


def mjcf(desc, fluid):
    js = desc["joints"]
    parts = []
    indent = "    "
    for i, j in enumerate(js):
        inertia = np.array(j["inertia"])
        if np.linalg.eigvalsh(inertia).min() <= 0.0:
            # MuJoCo needs a positive-definite inertia; the PUMA's link 1 has inertia about its
            # joint axis only, and a link that turns about one axis feels no other component.
            inertia = inertia + 1e-6 * np.eye(3)
        full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        # A massless link (the PUMA's link 1, centre of mass on its axis) gets 1 kg on its axis:
        # it turns about a fixed axis, so a mass there changes neither inertia nor gravity
        # torques, and MuJoCo's fluid model needs a body with a sensible mass.
        mass = j["mass"] if j["mass"] > 0.0 else 1.0
        cp, cn = j["coulomb"]
        parts.append(
            f'{indent * (i + 2)}<body name="link{i + 1}" pos="{fmt(j["pos"])}" quat="{fmt(j["quat"])}">\n'
            f'{indent * (i + 3)}<joint name="{j["name"]}" type="hinge" axis="{fmt(j["axis"])}" limited="false" '
            f'armature="{j["armature"]}" damping="{j["viscous"]}" frictionloss="{0.5 * (cp + cn)}"/>\n'
            f'{indent * (i + 3)}<inertial pos="{fmt(j["com"])}" mass="{mass}" fullinertia="{fmt(full)}"/>\n'
        )
    p = desc["payload"]
    pi = np.array(p["inertia"])
    n = len(js)
    payload = (
        f'{indent * (n + 2)}<body name="payload" pos="{fmt(desc["flange_pos"])}" quat="{fmt(desc["flange_quat"])}">\n'
        f'{indent * (n + 3)}<inertial pos="{fmt(p["com"])}" mass="{max(p["mass"], 1e-6)}" '
        f'fullinertia="{fmt([pi[0, 0], pi[1, 1], pi[2, 2], pi[0, 1], pi[0, 2], pi[1, 2]])}"/>\n'
        f'{indent * (n + 2)}</body>\n'
    )
    closing = "".join(f"{indent * (i + 2)}</body>\n" for i in reversed(range(n)))
    actuators = "".join(
        f'    <motor joint="{j["name"]}" gear="1" ctrllimited="true" ctrlrange="{-j["max_torque"]} {j["max_torque"]}" '
        f'forcelimited="true" forcerange="{-j["max_torque"]} {j["max_torque"]}"/>\n'
        for j in js
    )
    sensors = "".join(f'    <jointpos joint="{j["name"]}"/>\n    <jointvel joint="{j["name"]}"/>\n' for j in js)
    medium = ' density="1000" viscosity="0.001"' if fluid else ""
    return (
        '<mujoco model="puma560">\n'
        '  <compiler angle="radian" balanceinertia="true"/>\n'
        f'  <option timestep="0.001" gravity="{fmt(desc["gravity"])}" integrator="Euler"{medium}/>\n'
        "  <worldbody>\n" + "".join(parts) + payload + closing + "  </worldbody>\n"
        "  <actuator>\n" + actuators + "  </actuator>\n"
        "  <sensor>\n" + sensors + "  </sensor>\n"
        "</mujoco>\n"
    )


def command(k):
    s = np.sin(2 * np.pi * (k % 4000) * 1e-3)
    return np.array([40 * s, 45 + 30 * s, 8 * s, 3 * s, -3 * s, 2 * s])


def time_interleaved(steps, blocks=40, per_block=2000):
    """Time per call (µs) of each step function, over blocks run in turn (so that a busy
    machine slows them all alike): a list of (median, min, max)."""
    cmds = [command(k) for k in range(per_block)]
    samples = [[] for _ in steps]
    for _ in range(blocks):
        for i, step in enumerate(steps):
            t0 = time.perf_counter()
            for c in cmds:
                step(c)
            samples[i].append((time.perf_counter() - t0) / per_block * 1e6)
    return [(statistics.median(x), min(x), max(x)) for x in samples]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--native-us", type=float, default=None)
    ap.add_argument("--native-no-backlash-us", type=float, default=None)
    args = ap.parse_args()
    arm = armctl.Arm.puma560()

    def plant(backlash):
        p = armctl.Plant(arm, seed=1, payload=PAYLOAD, tank=TANK, backlash=backlash, q0=Q0)
        p.release_brakes()
        return p

    labels, steps = [], []
    desc = plant(0.003).describe().to_dict()
    for fluid in (False, True):
        m = mujoco.MjModel.from_xml_string(mjcf(desc, fluid))
        d = mujoco.MjData(m)
        d.qpos[:] = Q0
        mujoco.mj_forward(m, d)

        def mj(c, m=m, d=d):
            d.ctrl[:] = c
            mujoco.mj_step(m, d)

        labels.append(f"MuJoCo mj_step{' + fluid' if fluid else ''} (Python)")
        steps.append(mj)
    for label, gap in (("armctl Plant.step+measure, all effects (Python)", 0.003),
                       ("armctl, all effects but backlash (Python)", False)):
        p = plant(gap)

        def st(c, p=p):
            p.step(c)
            p.measure()

        labels.append(label)
        steps.append(st)
    rows = [(label, *t) for label, t in zip(labels, time_interleaved(steps))]
    base_med, base_min = rows[0][1], rows[0][2]
    print(f"{'':52s} {'median µs':>10s} {'min µs':>7s} {'max µs':>7s} {'median ÷ mj':>12s} {'min ÷ mj':>9s}")
    for label, med, lo, hi in rows:
        print(f"{label:52s} {med:10.2f} {lo:7.2f} {hi:7.2f} {med / base_med:12.2f} {lo / base_min:9.2f}")
    for label, v in (("armctl plant step, all effects (native, criterion)", args.native_us),
                     ("armctl plant step, no backlash (native, criterion)", args.native_no_backlash_us)):
        if v is not None:
            print(f"{label:52s} {v:10.2f} {'':7s} {'':7s} {v / base_med:12.2f}")
    print("Python rows include the call from Python and, for armctl, the reading; MuJoCo's")
    print("rows include setting d.ctrl. Medians over 40 blocks of 2000 steps, run in turn.")


if __name__ == "__main__":
    main()
