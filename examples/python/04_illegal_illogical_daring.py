"""Example 4 (Python): the calls the planner refuses, and the one it plans but flags (the
paper's chapter 5). Illegal: a target speed above the velocity limit. Illogical: a final
velocity against the displacement. Each raises `armctl.PlanError` with `.kind` and `.joint`.
Allowed (`reject_illogical=False`), the illogical call overshoots and comes back; a daring call
(faster than 80 % of the limit) is planned and flagged. `illegal_illogical_daring.png` draws
the overshoot and the daring plan.

    python examples/python/04_illegal_illogical_daring.py [DIR]
"""
import sys

import numpy as np

import armctl
from _figure import lines

BASE = dict(position=[0.0, 0.0], velocity=[0.0, 0.0], target_position=[0.5, 0.5], target_velocity=[0.0, 0.0],
            max_velocity=[1.0, 1.0], max_acceleration=[2.0, 2.0])
ILLEGAL = {**BASE, "target_velocity": [1.5, 0.0]}  # joint 0: 1.5 rad/s asked, 1 rad/s allowed
ILLOGICAL = {**BASE, "target_velocity": [0.0, -0.3]}  # joint 1 moves + but is to end moving −
DARING = {**BASE, "target_position": [2.5, 0.5]}  # joint 0 cruises at its limit


def refusal(problem):
    try:
        armctl.plan(**problem)
    except armctl.PlanError as e:
        return e
    raise AssertionError("the call was planned")


def main(out_dir="."):
    illegal = refusal(ILLEGAL)
    print(f"illegal call: error: PlanError {illegal.kind} joint {illegal.joint}: {illegal}")
    illogical = refusal(ILLOGICAL)
    print(f"illogical call: error: PlanError {illogical.kind} joint {illogical.joint}: {illogical}")
    overshoot = armctl.plan(**ILLOGICAL, reject_illogical=False)
    lo, hi = overshoot.position_extrema[1]
    print(f"illogical call allowed: duration {overshoot.duration:.4f} s; joint 1 reaches {hi:.4f} rad and ends at {overshoot.final_velocity[1]:.4f} rad/s")
    daring = armctl.plan(**DARING)
    print(f"daring call: duration {daring.duration:.4f} s; daring joints {daring.daring_joints}")
    to = np.linspace(0.0, overshoot.duration, 500)
    td = np.linspace(0.0, daring.duration, 500)
    fig = lines(out_dir, "illegal_illogical_daring.png", "Illogical call allowed (overshoot) and a daring call", "t (s)", "q (rad)",
                {"illogical, joint 1 (overshoots)": (to, overshoot.sample(to)[0][:, 1]), "daring, joint 0": (td, daring.sample(td)[0][:, 0])})
    return {"illegal": illegal, "illogical": illogical, "overshoot": overshoot, "daring": daring, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
