"""Example 2 (Python): synchronise six joints. Each joint alone would need its own minimum
time; the planner stretches every joint to the slowest one's, so all six arrive together.
`synchronise_six.png` draws each joint's progress (fraction of its move done).

    python examples/python/02_synchronise_six.py [DIR]
"""
import sys

import numpy as np

import armctl
from _figure import lines

PROBLEM = dict(
    position=[0.0, 0.3, -0.5, 0.0, 0.2, 0.0],
    velocity=[0.0] * 6,
    target_position=[1.0, -0.2, 0.4, 1.5, 0.25, -0.8],
    target_velocity=[0.0] * 6,
    max_velocity=[1.0, 0.8, 1.2, 2.0, 2.0, 2.5],
    max_acceleration=[2.0, 1.5, 3.0, 4.0, 4.0, 5.0],
)


def main(out_dir="."):
    traj = armctl.plan(**PROBLEM)
    mins = traj.min_durations
    slowest = int(np.argmax(mins))
    print(f"each joint alone: {np.round(mins, 4)} s")
    print(f"slowest joint {slowest}: {mins[slowest]:.4f} s")
    print(f"duration {traj.duration:.4f} s (every joint)")
    ts = np.append(np.arange(0.0, traj.duration, 1e-3), traj.duration)
    P, _, _ = traj.sample(ts)
    q0, qt = np.array(PROBLEM["position"]), np.array(PROBLEM["target_position"])
    frac = (P - q0) / (qt - q0)
    fig = lines(out_dir, "synchronise_six.png", "Six joints, one time-to-go", "t (s)", "fraction of the move done",
                {f"joint {j} ({qt[j] - q0[j]:+.2f} rad)": (ts, frac[:, j]) for j in range(6)})
    return {"trajectory": traj, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
