"""Example 1 (Python): a synchronised three-joint move with final velocities, sampled at 1 kHz.

    python examples/python/01_plan.py
"""
import numpy as np

import armctl

traj = armctl.plan(
    position=[0.0, 0.3, -0.5],
    velocity=[0.0, 0.0, 0.25],
    target_position=[0.4, 0.1, -0.45],
    target_velocity=[0.3, 0.0, 0.25],
    max_velocity=[1.0, 0.8, 1.2],
    max_acceleration=[2.0, 1.5, 1.0],
)
print(f"time-to-go {traj.duration:.4f} s; each joint alone: {np.round(traj.min_durations, 4)} s")
print(f"final velocities {np.round(traj.final_velocity, 4)} rad/s; relaxed {traj.relaxed}")
ts = np.arange(0.0, traj.duration, 1e-3)
P, V, A = traj.sample(ts)
print(f"{len(ts)} samples; peak speeds {np.round(np.abs(V).max(axis=0), 4)} rad/s")
try:
    armctl.plan([0.0], [0.0], [0.1], [-0.2], [1.0], [1.0])
except armctl.PlanError as e:
    print(f"refused ({e.kind}, joint {e.joint}): {e}")
