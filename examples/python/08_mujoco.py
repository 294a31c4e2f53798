"""Example 8 (Python): the paper's experiment in MuJoCo. The VIC-ARM is written as a MuJoCo model
(`armctl.mujoco.to_mjcf`, compiled by `armctl.mujoco.load`) carrying 2 kg at the flange that
only MuJoCo knows of; armctl's adaptive controller drives it through the very `Controller.update`
a real arm would use (`armctl.mujoco.drive`), with the paper's 20 % tachometer noise. The run is
an `armctl.Log`, as `armctl.simulate` returns: `armctl.evaluate` judges it and `armctl.plot`
draws it (matplotlib, optional) into `mujoco.png` in the folder given (default: the current one). Needs
`pip install mujoco`.

    python examples/python/08_mujoco.py [DIR]
"""
import pathlib
import sys

import numpy as np

import armctl
from armctl import mujoco as amj

START = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])  # rad
TARGET = START + np.radians([10, 10, 10, 0, 0, 0])  # joints 0-2 +10 degrees
PAYLOAD = (2.0, (0.0, 0.0, 0.0), (8e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0))  # kg, m, kg·m² (flange frame)


def main(out_dir="."):
    arm = armctl.Arm.vicarm()
    print(amj.to_mjcf(arm, PAYLOAD).splitlines()[0], "... (the MJCF of the arm and its payload)")
    try:
        model, data = amj.load(arm, PAYLOAD, q0=START)
    except ImportError as e:
        print(e)
        return {"skipped": str(e)}
    ctl = armctl.Controller(arm, replan_latency=0.02)  # told nothing of the payload
    log = amj.drive(model, data, ctl, [{"position": TARGET}], velocity_noise=0.2, noise_floor=1e-3, seed=11)
    for e in log.events:
        if e.kind in ("alarm", "replan"):
            print(e)
    o = armctl.evaluate(log, TARGET, start=START)
    print(f"completed: {o.completed}, in {o.completion_time:.3f} s; final error {1e3 * o.final_error:.3f} mrad; "
          f"peak tracking error {1e3 * o.worst_tracking_error:.2f} mrad; {o.alarms} alarm(s), {o.replans} replan(s)")

    # The same experiment on armctl's own plant (stiction, backlash, encoder, back-EMF), for comparison.
    plant = armctl.Plant(arm, seed=11, q0=START, payload=PAYLOAD)
    ref = armctl.simulate(plant, armctl.Controller(arm, replan_latency=0.02), [{"position": TARGET}])
    r = armctl.evaluate(ref, TARGET, start=START)
    print(f"built-in plant: in {r.completion_time:.3f} s; final error {1e3 * r.final_error:.3f} mrad; "
          f"peak tracking error {1e3 * r.worst_tracking_error:.2f} mrad; {r.alarms} alarm(s), {r.replans} replan(s)")
    fig = None
    try:
        import matplotlib

        matplotlib.use("Agg")
        f = armctl.plot(log)
        fig = pathlib.Path(out_dir) / "mujoco.png"
        f.savefig(fig, dpi=100)
        print(f"wrote {fig}")
    except ImportError:
        print("matplotlib is not installed: no figure")
    return {"mujoco": o, "builtin": r, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
