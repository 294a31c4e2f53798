"""Example 6 (Python): the closed loop with an unknown payload: the paper's experiment in a few
lines. The VIC-ARM carries 2 kg it was not told of; the controller's supervisor sounds the
alarm, eases the limit it cannot keep and replans every joint; the log's fields are numpy
arrays, and `armctl.plot` draws the overview (matplotlib, optional) into `closed_loop.png` in
the folder given (default: the current one).

    python examples/python/06_closed_loop.py [DIR]
"""
import pathlib
import sys

import numpy as np

import armctl

START = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
TARGET = START + np.radians([10, 10, 10, 0, 0, 0])


def main(out_dir="."):
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=11, q0=START)
    plant.set_payload(2.0)
    ctl = armctl.Controller(arm, scheme="paper", replan_latency=0.02)
    log = armctl.simulate(plant, ctl, [{"position": TARGET}])
    for e in log.events:
        if e.kind in ("alarm", "replan"):
            print(e)
    o = armctl.evaluate(log, TARGET, start=START)
    print(f"{o.alarms} alarm(s), {o.replans} replan(s); final error {1e3 * o.final_error:.3f} mrad; completed in {o.completion_time:.3f} s")
    fig = None
    try:
        import matplotlib

        matplotlib.use("Agg")
        f = armctl.plot(log)
        fig = pathlib.Path(out_dir) / "closed_loop.png"
        f.savefig(fig, dpi=100)
        print(f"wrote {fig}")
    except ImportError:
        print("matplotlib is not installed: no figure")
    return {"log": log, "outcome": o, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
