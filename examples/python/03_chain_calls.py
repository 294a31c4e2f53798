"""Example 3 (Python): chain calls with final velocities. A synchronised three-joint move that
ends moving (joint 0 at 0.3 rad/s, joint 2 keeps its 0.2 rad/s), and a second call from where
and as fast as the first ends, to rest. `chain_calls.png` draws the velocities through both.

    python examples/python/03_chain_calls.py [DIR]
"""
import sys

import numpy as np

import armctl
from _figure import lines

# the same problem as the Rust example 03 (crates/armctl/examples/03_chain_calls.rs): the two
# print the same numbers
FIRST = dict(
    position=[0.0, 0.3, -0.5],
    velocity=[0.0, 0.0, 0.2],
    target_position=[0.4, 0.1, -0.45],
    target_velocity=[0.3, 0.0, 0.2],
    max_velocity=[1.0, 0.8, 1.2],
    max_acceleration=[2.0, 1.5, 3.0],
)
SECOND_TARGET = [0.9, 0.1, -0.2]


def main(out_dir="."):
    a = armctl.plan(**FIRST)
    print(f"first call: duration {a.duration:.4f} s; each joint alone: {np.round(a.min_durations, 4)} s")
    print(f"first call ends at {np.round(a.final_position, 4)} rad moving at {np.round(a.final_velocity, 4)} rad/s; relaxed {a.relaxed}")
    b = armctl.plan(a.final_position, a.final_velocity, SECOND_TARGET, [0.0] * 3, FIRST["max_velocity"], FIRST["max_acceleration"])
    print(f"second call: duration {b.duration:.4f} s, ends at rest at {np.round(b.final_position, 4)} rad")
    ta = np.append(np.arange(0.0, a.duration, 1e-3), a.duration)
    tb = np.append(np.arange(0.0, b.duration, 1e-3), b.duration)
    _, Va, _ = a.sample(ta)
    _, Vb, _ = b.sample(tb)
    t = np.concatenate([ta, a.duration + tb])
    V = np.vstack([Va, Vb])
    fig = lines(out_dir, "chain_calls.png", f"Two chained calls; the second starts at {a.duration:.3f} s", "t (s)", "q̇ (rad/s)",
                {f"joint {j}": (t, V[:, j]) for j in range(3)})
    return {"first": a, "second": b, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
