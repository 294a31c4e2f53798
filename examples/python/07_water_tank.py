"""Example 7 (Python): the water tank. The same move of the VIC-ARM carrying 1.2 kg, once in air
and once in a tank of water (`Plant(tank=...)`: linear and quadratic drag on the links inside
the box); the controller knows of neither. In air the plan is kept; in the water the drives fall short, the supervisor
eases and replans, and the move ends later. `water_tank.png` draws joint 1's speed in both.

    python examples/python/07_water_tank.py [DIR]
"""
import sys

import numpy as np

import armctl
from _figure import lines

START = np.array([0.0, 0.3, -0.4, 0.0, 0.0, 0.0])
TARGET = START + np.radians([10, 10, 10, 0, 0, 0])
# the benchmark's tank (armctl::experiment::compare::water_tank): m, N·s/m, N·s²/m²
# enough that the water, not the load alone, makes the plan infeasible: kg, m, kg·m²
PAYLOAD = (1.2, (0.0, 0.0, 0.0), (4.8e-4, 4.8e-4, 4.8e-4, 0.0, 0.0, 0.0))
TANK = ((-2.0, -2.0, -2.0), (2.0, 2.0, 2.0), 0.5, 1.0)


def run(tank):
    arm = armctl.Arm.vicarm()
    plant = armctl.Plant(arm, seed=7, q0=START, tank=tank, payload=PAYLOAD)
    log = armctl.simulate(plant, armctl.Controller(arm, scheme="paper"), [{"position": TARGET}])
    return log, armctl.evaluate(log, TARGET, start=START)


def main(out_dir="."):
    air, o_air = run(None)
    water, o_water = run(TANK)
    for name, o in (("air", o_air), ("water", o_water)):
        print(f"{name}: done at {o.completion_time:.3f} s, {o.replans} replan(s), final error {1e3 * o.final_error:.3f} mrad")
    print(f"the water adds {o_water.completion_time - o_air.completion_time:.3f} s")
    fig = lines(out_dir, "water_tank.png", "VIC-ARM with 1.2 kg: joint 1 in air and in water", "t (s)", "joint 1 speed (rad/s)",
                {"air": (air.time, air.link_velocity[:, 1]), "water": (water.time, water.link_velocity[:, 1])})
    return {"air": o_air, "water": o_water, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
