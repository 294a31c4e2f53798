"""Example 9 (Python): loading a URDF. A six-joint arm from `crates/armctl/tests/data/arm6.urdf`
(or the file given as the second argument): its joints, the named frames it keeps (every link,
the fixed `tool0` included, `Arm.frames`) and where they are at a pose (`Arm.fk(q, frame=...)`).
`urdf.png` draws the frames' origins, side view (x–z).

    python examples/python/09_urdf.py [DIR] [URDF]
"""
import pathlib
import sys

import numpy as np

import armctl
from _figure import lines

URDF = pathlib.Path(__file__).resolve().parents[2] / "crates" / "armctl" / "tests" / "data" / "arm6.urdf"
Q = np.array([0.3, -0.8, 1.1, -0.4, 0.5, 0.2])  # rad


def main(out_dir=".", urdf=URDF):
    arm = armctl.Arm.from_urdf(str(urdf))
    print(f"{urdf}: dof {arm.dof}")
    print(f"frames {arm.frames}")
    poses = {}
    for name in arm.frames:
        poses[name] = arm.fk(Q, frame=name)
        print(f"  {name:<16} at {np.round(poses[name][:3, 3], 4)} m")
    flange = arm.fk(Q)
    print(f"flange at {np.round(flange[:3, 3], 4)} m")
    xs = [p[0, 3] for p in poses.values()]
    zs = [p[2, 3] for p in poses.values()]
    fig = lines(out_dir, "urdf.png", f"{pathlib.Path(urdf).name}: its frames at q = Q, side view", "x (m)", "z (m)", {"frames, base to tool0": (xs, zs)})
    return {"arm": arm, "poses": poses, "flange": flange, "figure": fig}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".", sys.argv[2] if len(sys.argv) > 2 else URDF)
