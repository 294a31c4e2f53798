"""armctl's planner against Ruckig (second order: max_jerk left infinite), from Python.

Draws problems from Ruckig's own benchmark distribution (test/randomizer.hpp): positions
~ N(0, 4); velocities ~ N(0, 0.8) with probability 0.9 (start) / 0.7 (target), else 0;
vmax = U(0.1, 12) + |vf|; amax = U(0.1, 12). Both planners get the same problems, one after the
other; each call is timed alone with time.perf_counter_ns (Ruckig's inputs are set before its
timer starts, armctl's lists are built before its own). Compares armctl's `Exact` durations with
Ruckig's (relative difference) and prints median and p99 per call, their ratio, agreement and
failures.

With --per-direction each joint also gets lower limits drawn independently of the upper ones,
min_velocity = −(U(0.1, 12) + |vf|) and min_acceleration = −U(0.1, 12) (Ruckig's
`min_velocity`/`min_acceleration`, armctl's keywords of the same names); the other draws are the
same, in the same order, so the symmetric run is unchanged.

    .venv/bin/python bench/planner_vs_ruckig.py --problems 1000000 --dofs 6 1 3 7
    .venv/bin/python bench/planner_vs_ruckig.py --problems 100000 --dofs 6 1 3 7 --per-direction
"""

import argparse
import time

import numpy as np
import ruckig

import armctl


def draw(rng, count, n, per_direction=False):
    p = rng.normal(0.0, 4.0, (count, n))
    pt = rng.normal(0.0, 4.0, (count, n))
    v = np.where(rng.random((count, n)) < 0.9, rng.normal(0.0, 0.8, (count, n)), 0.0)
    vt = np.where(rng.random((count, n)) < 0.7, rng.normal(0.0, 0.8, (count, n)), 0.0)
    vm = rng.uniform(0.1, 12.0, (count, n)) + np.abs(vt)
    am = rng.uniform(0.1, 12.0, (count, n))
    out = [x.tolist() for x in (p, v, pt, vt, vm, am)]
    if per_direction:
        vmin = -(rng.uniform(0.1, 12.0, (count, n)) + np.abs(vt))
        amin = -rng.uniform(0.1, 12.0, (count, n))
        out += [vmin.tolist(), amin.tolist()]
    else:
        out += [[None] * count, [None] * count]
    return out


def run(n, count, seed, sync, per_direction=False):
    rng = np.random.default_rng(seed)
    P, V, PT, VT, VM, AM, VMIN, AMIN = draw(rng, count, n, per_direction)
    otg = ruckig.Ruckig(n)
    inp = ruckig.InputParameter(n)
    out = ruckig.Trajectory(n)
    planner = armctl.Planner(sync=sync, reject_illogical=False)
    plan = planner.plan
    calc = otg.calculate
    clock = time.perf_counter_ns
    t_ours = np.empty(count)
    t_theirs = np.empty(count)
    rel = np.zeros(count)
    fail_ours = fail_theirs = 0
    for k in range(count):
        p, v, pt, vt, vm, am = P[k], V[k], PT[k], VT[k], VM[k], AM[k]
        vmin, amin = VMIN[k], AMIN[k]
        inp.current_position = p
        inp.current_velocity = v
        inp.target_position = pt
        inp.target_velocity = vt
        inp.max_velocity = vm
        inp.max_acceleration = am
        if per_direction:
            inp.min_velocity = vmin
            inp.min_acceleration = amin
        t0 = clock()
        try:
            res = calc(inp, out)
            ok_theirs = res == ruckig.Result.Working
        except Exception:  # RuckigError
            ok_theirs = False
        t1 = clock()
        try:
            if per_direction:
                tr = plan(p, v, pt, vt, vm, am, None, vmin, amin)
            else:
                tr = plan(p, v, pt, vt, vm, am)
            ok_ours = True
        except Exception:
            ok_ours = False
        t2 = clock()
        t_theirs[k] = t1 - t0
        t_ours[k] = t2 - t1
        fail_theirs += not ok_theirs
        fail_ours += not ok_ours
        if ok_ours and ok_theirs:
            d = out.duration
            rel[k] = abs(tr.duration - d) / max(d, 1e-300)
    return t_ours, t_theirs, rel, fail_ours, fail_theirs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problems", type=int, default=1_000_000)
    ap.add_argument("--dofs", type=int, nargs="+", default=[6])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sync", default="exact", choices=["exact", "paper"])
    ap.add_argument("--per-direction", action="store_true",
                    help="also draw min_velocity and min_acceleration (see the module doc)")
    args = ap.parse_args()
    print(f"{args.problems} problems per row, Ruckig {getattr(ruckig, '__version__', '?')} "
          f"(second order), armctl sync={args.sync}"
          f"{', per-direction limits' if args.per_direction else ''}; times per call from Python")
    head = (f"{'dofs':>4} | {'armctl med':>10} {'p99':>8} | {'ruckig med':>10} {'p99':>8} | "
            f"{'ratio':>5} | {'max rel dT':>10} {'>1e-9':>6} | {'fail a/r':>8}")
    print(head)
    print("-" * len(head))
    for n in args.dofs:
        ours, theirs, rel, fo, ft = run(n, args.problems, args.seed + n, args.sync, args.per_direction)
        mo, po = np.median(ours) / 1e3, np.percentile(ours, 99) / 1e3
        mt, pt = np.median(theirs) / 1e3, np.percentile(theirs, 99) / 1e3
        print(f"{n:>4} | {mo:>8.3f}µs {po:>6.3f}µs | {mt:>8.3f}µs {pt:>6.3f}µs | "
              f"{mt / mo:>5.2f} | {rel.max():>10.2e} {int((rel > 1e-9).sum()):>6} | {fo:>3}/{ft:<3}")


if __name__ == "__main__":
    main()
