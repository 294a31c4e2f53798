"""Example 2 (Python): the PUMA 560's inverse kinematics and dynamics, and its simulated plant
falling when the brakes release under a weak servo with no gravity model.

    python examples/python/02_arm_and_plant.py
"""
import numpy as np

import armctl

arm = armctl.Arm.puma560()
q = np.array([0.1, 0.7, -2.4, 0.3, 0.6, -0.2])
T = arm.fk(q)
for qs, label in arm.ik(T, near=q):
    print(f"{label:<18} {np.round(qs, 4)}  error {np.abs(arm.fk(qs) - T).max():.1e}")
print("gravity torques (N·m):", np.round(arm.gravity(q), 3))
print("mass matrix diagonal (kg·m²):", np.round(np.diag(arm.mass_matrix(q)), 4))

plant = armctl.Plant(arm, seed=1, q0=[0.0, 0.3, -1.2, 0.0, 0.4, 0.0])
plant.release_brakes()
start = plant.state["q"][1]
integral = np.zeros(6)
lowest = start
for _ in range(1500):
    _, qd = plant.measure()
    integral += -qd * 1e-3
    plant.step(150.0 * -qd + 3000.0 * integral)
    lowest = min(lowest, plant.state["q"][1])
print(f"joint 2 fell {start - lowest:.4f} rad before the servo caught it")
