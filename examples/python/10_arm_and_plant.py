"""Example 10 (Python): the PUMA 560's dynamics, and its simulated plant falling when the
brakes release under a weak servo with no gravity model, until the servo's integral catches it.
`arm_and_plant.png` draws joint 1's angle as it falls and is caught.

    python examples/python/10_arm_and_plant.py [DIR]
"""
import sys

import numpy as np

import armctl
from _figure import lines

Q = np.array([0.1, 0.7, -2.4, 0.3, 0.6, -0.2])  # rad


def main(out_dir="."):
    arm = armctl.Arm.puma560()
    g = arm.gravity(Q)
    M = arm.mass_matrix(Q)
    falling = arm.forward_dynamics(Q, np.zeros(6), np.zeros(6))
    print("gravity torques (N·m):", np.round(g, 3))
    print("mass matrix diagonal (kg·m²):", np.round(np.diag(M), 4))
    print("falling with no torque (rad/s²):", np.round(falling, 3))

    plant = armctl.Plant(arm, seed=1, q0=[0.0, 0.3, -1.2, 0.0, 0.4, 0.0])
    plant.release_brakes()
    start = plant.state.position[1]
    integral = np.zeros(6)
    ts, q1 = [0.0], [start]
    for _ in range(1500):
        _, qd = plant.measure()
        integral += -qd * 1e-3
        plant.step(150.0 * -qd + 3000.0 * integral)
        ts.append(plant.state.t)
        q1.append(plant.state.position[1])
    fell = start - min(q1)
    final_speed = plant.state.velocity[1]
    print(f"joint 1 fell {fell:.4f} rad before the servo caught it; its speed at the end {final_speed:+.5f} rad/s")
    fig = lines(out_dir, "arm_and_plant.png", "PUMA 560: brakes released under a weak servo", "t (s)", "joint 1 angle (rad)", {"joint 1": (ts, q1)})
    return {"gravity": g, "mass_matrix": M, "falling": falling, "fell": fell, "final_speed": final_speed, "q1": np.array(q1), "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
