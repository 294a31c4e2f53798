"""Example 5 (Python): a Cartesian move through inverse kinematics. Every closed-form IK
solution of the PUMA 560 for one flange pose (`Arm.ik`), then `Controller.move_to_pose` takes
the one nearest where the arm is and the loop (measure, update, step) drives the simulated arm
there. `cartesian_move.png` draws the flange's distance from the asked point.

    python examples/python/05_cartesian_move.py [DIR]
"""
import sys

import numpy as np

import armctl
from _figure import lines

START = np.array([0.1, 0.7, -2.4, 0.3, 0.6, -0.2])  # rad


def target_pose(arm):
    """The start pose moved 5 cm along x and 3 cm down (4×4, m)."""
    T = arm.fk(START).copy()
    T[:3, 3] += [0.05, 0.0, -0.03]
    return T


def main(out_dir="."):
    arm = armctl.Arm.puma560()
    T = target_pose(arm)
    print(f"target flange position {np.round(T[:3, 3], 4)} m")
    solutions = []
    for qs, label in arm.ik(T, near=START):
        print(f"  {label:<18} {np.round(qs, 4)}  error {np.abs(arm.fk(qs) - T).max():.1e}")
        solutions.append(np.array(qs))
    print(f"{len(solutions)} solutions")
    plant = armctl.Plant(arm, seed=3, q0=START)
    ctl = armctl.Controller(arm)
    chosen, ts, dist = None, [], []
    for tick in range(4000):
        t = tick * ctl.dt
        q, qd = plant.measure()
        torque = ctl.update(t, q, qd)
        if tick == 0:
            move = ctl.move_to_pose(T)
            chosen = np.array(move.target)
            print(f"move {move.id} accepted: duration {move.duration:.3f} s to {np.round(chosen, 4)} rad")
        plant.step(torque)
        ts.append(t)
        dist.append(1e3 * np.linalg.norm(arm.fk(plant.state.position)[:3, 3] - T[:3, 3]))
        if tick > 100 and ctl.state == "holding":
            break
    final_q = np.array(plant.state.position)
    print(f"holding at {ts[-1]:.3f} s; final flange error {dist[-1]:.3f} mm")
    fig = lines(out_dir, "cartesian_move.png", "PUMA 560: flange to a point 5.8 cm away, through IK", "t (s)", "distance to target (mm)", {"flange": (ts, dist)})
    return {"target": T, "solutions": solutions, "chosen": chosen, "final_q": final_q, "holding": ctl.state == "holding", "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
