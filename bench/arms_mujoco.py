"""The controller on five published arms in MuJoCo, against the oracle.

The arms are example-robot-data's Panda, UR10, Kinova Jaco 2, Unitree Z1 and SO-101, each loaded
from its URDF with `armctl.Arm.from_urdf` and written into MuJoCo with `armctl.mujoco.load`;
what the URDF does not say (joint armature, viscous damping, Coulomb friction) and a payload
the controller is not told of are put into the MuJoCo model only. The velocity readings are
noisy and the positions come from an encoder of finite resolution. The harness, and the
definitions of every draw and every column, are in `armctl.bench_arms` (its docstring).

A grid point is an arm, a payload λ = m/m_crit, a kind of move set (one leg, or 2–3 legs
chained) and a move set's number; every contender runs on the same MuJoCo model from the same
state with the same noise. The table of each contender has a line per arm × λ: completed
(%, within 1 mrad and 0.01 rad/s of the final target to the end, no fault), alarms and replans
per move, the median and worst completion time ÷ the oracle's time (completed runs), the worst
arrival spread across joints (ms), the worst overshoot (mrad), the worst per-tick torque
step of ordinary ticks (% of that joint's limit) and the runs whose arrival events say
otherwise than `armctl.evaluate` (every joint arrived at the last target, against completed). The rows are the same for a seed whatever
`--jobs` is.

Usage:
    python bench/arms_mujoco.py [--moves N] [--quick] [--arms panda,ur10] [--lambdas 0,0.9]
        [--kinds single,chained] [--contenders default,paper] [--jobs J] [--csv PATH]
        [--seed S] [--noise F] [--noise-floor RAD_S] [--encoder-counts COUNTS]
"""

import argparse
import concurrent.futures
import csv
import math
import os
import sys
import time

from armctl import bench_arms as B


def split(text, kind=str):
    return [kind(x) for x in text.split(",") if x.strip()]


def run_point(case, contenders, sensors):
    return B.run_case(case, contenders, sensors)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--moves", "-n", type=int, default=None, help="move sets per cell (arm × λ × kind); default 20 (--quick: 2)")
    ap.add_argument("--quick", action="store_true", help="a tiny run: 2 move sets per cell, λ 0 and 0.9 (unless given)")
    ap.add_argument("--arms", default=",".join(B.ARMS), help=f"comma-separated, of {', '.join(B.ARMS)}")
    ap.add_argument("--lambdas", default=None, help="payloads λ = m/m_crit, comma-separated; default " + ",".join(f"{x:g}" for x in B.LAMBDAS))
    ap.add_argument("--kinds", default=",".join(B.KINDS), help="single and/or chained")
    ap.add_argument("--contenders", default=",".join(B.CONTENDERS), help=f"comma-separated, of {', '.join(B.CONTENDERS)}")
    ap.add_argument("--jobs", "-j", type=int, default=os.cpu_count() or 1, help="worker processes; default: every CPU")
    ap.add_argument("--csv", default=None, help="write one row per run to this CSV file")
    ap.add_argument("--seed", type=int, default=20261214, help="the grid's seed")
    ap.add_argument("--noise", type=float, default=B.Sensors.velocity_noise, help="tachometer noise, a fraction of the speed")
    ap.add_argument("--noise-floor", type=float, default=B.Sensors.noise_floor, help="tachometer noise floor, rad/s")
    ap.add_argument("--encoder-counts", type=int, default=B.Sensors.encoder_counts, help="encoder counts per revolution (0: exact positions)")
    args = ap.parse_args(argv)

    moves = args.moves if args.moves is not None else (2 if args.quick else 20)
    lambdas = split(args.lambdas, float) if args.lambdas else ([0.0, 0.9] if args.quick else list(B.LAMBDAS))
    names = split(args.contenders)
    unknown = [c for c in names if c not in B.CONTENDERS]
    if unknown:
        ap.error(f"unknown contender(s) {', '.join(unknown)}; known: {', '.join(B.CONTENDERS)}")
    if args.jobs < 1:
        ap.error("--jobs must be at least 1")
    if args.encoder_counts < 0:
        ap.error("--encoder-counts must be non-negative")
    contenders = {c: B.CONTENDERS[c] for c in names}
    sensors = B.Sensors(args.noise, args.noise_floor, args.encoder_counts)
    cases = B.grid(split(args.arms), lambdas, split(args.kinds), moves, args.seed)

    print(B.machine())
    print(f"{len(cases)} move sets × {len(contenders)} contenders; seed {args.seed}; tachometer noise {sensors.velocity_noise:g} "
          f"of the speed, floor {sensors.noise_floor:g} rad/s; encoder {sensors.encoder_counts or 'exact'} counts/rev; {args.jobs} jobs")
    print(f"example-robot-data: {B.robots_dir()}\n")
    sys.stdout.flush()

    t0 = time.perf_counter()
    if args.jobs == 1:
        results = [run_point(c, contenders, sensors) for c in cases]
    else:
        with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
            results = list(pool.map(run_point, cases, [contenders] * len(cases), [sensors] * len(cases), chunksize=1))
    rows = [r for rs in results for r in rs]
    wall = time.perf_counter() - t0

    for name in contenders:
        print(B.format_table(rows, name))
        print()
    errors = sorted({r["error"] for r in rows if r["error"]})
    for e in errors[:10]:
        print(f"error: {e}")
    print(f"{len(rows)} runs in {wall:.1f} s")

    if args.csv:
        folder = os.path.dirname(os.path.abspath(args.csv))
        os.makedirs(folder, exist_ok=True)
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(B.CSV_COLUMNS))
            w.writeheader()
            for r in rows:
                w.writerow({k: (repr(v) if isinstance(v, float) and math.isfinite(v) else v) for k, v in r.items()})
        print(f"wrote {args.csv}")


if __name__ == "__main__":
    main()
