"""Example 1 (Python): plan one joint. A minimum-time, acceleration-limited move of a single
joint from rest to rest (1 rad at 1 rad/s and 2 rad/s²); its constant-acceleration segments;
position and velocity at 1 kHz drawn into `plan_one_joint.png`.

    python examples/python/01_plan_one_joint.py [DIR]
"""
import sys

import numpy as np

import armctl
from _figure import lines

PROBLEM = dict(position=[0.0], velocity=[0.0], target_position=[1.0], target_velocity=[0.0], max_velocity=[1.0], max_acceleration=[2.0])


def main(out_dir="."):
    traj = armctl.plan(**PROBLEM)
    print(f"duration {traj.duration:.4f} s")
    segments = traj.segments(0)
    for t0, q, v, a in segments:
        print(f"  segment from {t0:.4f} s: q {q:+.4f} rad, q̇ {v:+.4f} rad/s, q̈ {a:+.4f} rad/s²")
    ts = np.append(np.arange(0.0, traj.duration, 1e-3), traj.duration)
    P, V, _ = traj.sample(ts)
    print(f"final position {P[-1, 0]:.6f} rad, final velocity {V[-1, 0]:.6f} rad/s")
    fig = lines(out_dir, "plan_one_joint.png", "One joint, 1 rad at 1 rad/s and 2 rad/s²", "t (s)", "q (rad), q̇ (rad/s)",
                {"position": (ts, P[:, 0]), "velocity": (ts, V[:, 0])})
    return {"trajectory": traj, "segments": segments, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
