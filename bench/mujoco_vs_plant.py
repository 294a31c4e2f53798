"""The paper's experiment in MuJoCo against the same experiment on armctl's own plant.

The scenario is `examples/scenarios/paper.toml` (the `armctl demo`): the VIC-ARM moves joints
0, 1 and 2 by +10° from q = (0, 0.3, −0.4, 0, 0, 0) rad carrying 2 kg at the flange that the
controller is not told of, with 20 % tachometer noise (floor 1e-3 rad/s) and the paper's 20 ms
of replanning. The same `Controller` runs, over the same seeds, against

* the built-in plant as the demo has it: stiction (breakaway 1.5× Coulomb), backlash (0.3° at
  joints 0–2), a 4000-count encoder and the tachometer on the motor side, current limit and
  back-EMF;
* the built-in plant reduced to what the MJCF holds: no stiction, no backlash, exact positions
  read at the link (current limit and back-EMF stay: the Python `Plant` switches them together);
* MuJoCo (`armctl.mujoco.drive` on `armctl.mujoco.load(vicarm, payload)`): rigid bodies,
  armature, viscous damping, MuJoCo's frictionloss (one Coulomb level, no breakaway), torque
  motors limited to the stall torques, no back-EMF;

and, without noise (one run each, deterministic), the reduced plant and MuJoCo again.

Each run is judged by `armctl.evaluate` (settled: within 1 mrad of the target and below
0.01 rad/s until the end; the sensed shaft). The table gives the mean and the range over the
seeds; the wall time of a run includes building the plant or compiling the MuJoCo model.

Usage: python bench/mujoco_vs_plant.py [--seeds N]
"""

import argparse
import platform
import time

import numpy as np

import armctl
from armctl import mujoco as amj

ARM = armctl.Arm.vicarm()
Q0 = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
TARGET = Q0 + np.radians([10.0, 10.0, 10.0, 0.0, 0.0, 0.0])
PAYLOAD = (2.0, (0.0, 0.0, 0.0), (8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0))
MOVES = [{"position": TARGET}]


def controller():
    return armctl.Controller(ARM, replan_latency=0.02)


REDUCED = dict(stiction=False, backlash=False, encoder_counts=None, sensor_side="link")


def plant_run(seed, noise, reduced=False, **kw):
    kw = {**REDUCED, **kw} if reduced else kw
    plant = armctl.Plant(ARM, seed=seed, q0=Q0, payload=PAYLOAD, velocity_noise=noise, noise_floor=1e-3 if noise else 0.0, **kw)
    return armctl.simulate(plant, controller(), MOVES)


def mujoco_run(seed, noise):
    model, data = amj.load(ARM, PAYLOAD, q0=Q0)
    return amj.drive(model, data, controller(), MOVES, velocity_noise=noise, noise_floor=1e-3 if noise else 0.0, seed=seed)


def judge(run):
    t0 = time.perf_counter()
    log = run()
    wall = time.perf_counter() - t0
    o = armctl.evaluate(log, TARGET, start=Q0).to_dict()
    return {
        "completed": o["completed"],
        "time": o["completion_time"] if o["completed"] else float("nan"),
        "alarms": o["alarms"],
        "replans": o["replans"],
        "final": 1e3 * o["final_error"],
        "final_link": 1e3 * o["final_link_error"],
        "peak": 1e3 * o["worst_tracking_error"],
        "overshoot": 1e3 * o["overshoot"],
        "wall": 1e3 * wall,
    }


def cpu():
    try:
        with open("/proc/cpuinfo") as f:
            names = [line.split(":", 1)[1].strip() for line in f if line.startswith("model name")]
        return f"{names[0]} ({len(names)} logical CPUs)"
    except (OSError, IndexError):
        return platform.processor() or platform.machine()


def cell(values, fmt):
    v = np.array(values, dtype=float)
    if len(v) == 1 or np.all(v == v[0]):
        return format(v[0], fmt)
    return f"{format(np.nanmean(v), fmt)} [{format(np.nanmin(v), fmt)}–{format(np.nanmax(v), fmt)}]"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    seeds = range(11, 11 + args.seeds)
    rows = [
        ("built-in plant (demo: stiction, backlash, encoder, motor side)", [lambda s=s: plant_run(s, 0.2, False) for s in seeds]),
        ("  the same without stiction (breakaway)", [lambda s=s: plant_run(s, 0.2, stiction=False) for s in seeds]),
        ("  the same without backlash", [lambda s=s: plant_run(s, 0.2, backlash=False) for s in seeds]),
        ("  the same with exact positions (no encoder quantisation)", [lambda s=s: plant_run(s, 0.2, encoder_counts=None) for s in seeds]),
        ("built-in plant reduced to the MJCF's effects (none of the three, sensors at the link)", [lambda s=s: plant_run(s, 0.2, True) for s in seeds]),
        ("MuJoCo (armctl.mujoco.drive)", [lambda s=s: mujoco_run(s, 0.2) for s in seeds]),
        ("no noise: built-in plant reduced", [lambda: plant_run(0, 0.0, True)]),
        ("no noise: MuJoCo", [lambda: mujoco_run(0, 0.0)]),
    ]
    cols = [
        ("completed", "completed", None),
        ("completion s", "time", ".3f"),
        ("alarms", "alarms", ".3g"),
        ("replans", "replans", ".3g"),
        ("final error mrad", "final", ".3f"),
        ("final link error mrad", "final_link", ".3f"),
        ("peak tracking error mrad", "peak", ".2f"),
        ("overshoot mrad", "overshoot", ".3f"),
        ("wall ms/run", "wall", ".0f"),
    ]
    print(f"{cpu()} · Python {platform.python_version()} · "
          f"armctl {armctl.__version__} · mujoco {__import__('mujoco').__version__} · {time.strftime('%Y-%m-%d')}")
    print(f"paper scenario, seeds {seeds.start}–{seeds.stop - 1} (noisy rows: mean [min–max])\n")
    print("| run | " + " | ".join(c[0] for c in cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for label, runs in rows:
        res = [judge(r) for r in runs]
        cells = []
        for _, key, fmt in cols:
            if fmt is None:
                cells.append(f"{sum(r[key] for r in res)}/{len(res)}")
            else:
                cells.append(cell([r[key] for r in res], fmt))
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
