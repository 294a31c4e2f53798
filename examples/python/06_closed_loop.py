"""Example 3 (Python): the paper's experiment in a few lines. The VIC-ARM carries 2 kg it was
not told of; the controller's supervisor sounds the alarm, eases the limit it cannot keep and
replans every joint; the log's fields are numpy arrays, and `armctl.plot` draws the overview
(matplotlib, optional: `pip install matplotlib`) into the folder given (default: the current
one).

    python examples/python/03_closed_loop.py [DIR]
"""
import pathlib
import sys

import numpy as np

import armctl

arm = armctl.Arm.vicarm()
start = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
target = start + np.radians([10, 10, 10, 0, 0, 0])
plant = armctl.Plant(arm, seed=11, q0=start)
plant.set_payload(2.0)
ctl = armctl.Controller(arm, replan_latency=0.02)
log = armctl.simulate(plant, ctl, [{"position": target}])
for e in log.events:
    if e["kind"] in ("alarm", "replan"):
        print(f'{e["t"]:.3f} s  {e["kind"]}', {k: v for k, v in e.items() if k in ("joint", "integrated_error", "eased", "old_time_to_go", "new_time_to_go")})
print("final error (mrad):", np.round(1e3 * (log.measured_position[-1] - target), 3))
try:
    import matplotlib

    matplotlib.use("Agg")
    fig = armctl.plot(log)
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".") / "closed_loop.png"
    fig.savefig(out, dpi=100)
    print(f"wrote {out}")
except ImportError:
    print("matplotlib is not installed: no figure")
