"""Per-call time from Python of armctl's rigid-body dynamics against Pinocchio's (PyPI `pin`
4.1.0) on the same arm, the PUMA 560 rebuilt in Pinocchio from armctl's own description.

Each function is called on a fixed set of random states; every call is timed alone with
`time.perf_counter_ns` (the loop overhead, measured on an empty call, is subtracted) and the
median and 99th percentile are reported. Both sides pay the same Python call overhead.

    .venv/bin/python bench/dynamics_vs_pinocchio.py [--calls N]
"""

import argparse
import os
import sys
import time

import numpy as np
import pinocchio as pin

import armctl

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "armctl-py", "tests"))
from test_dynamics import pin_model_from_arm  # noqa: E402  (the same rebuild the tests check)


def per_call_ns(fn, args, repeats):
    """Per-call times (ns) of fn(*a) for a cycling over args."""
    k = len(args)
    out = np.empty(repeats)
    clock = time.perf_counter_ns
    for i in range(repeats):
        a = args[i % k]
        t0 = clock()
        fn(*a)
        out[i] = clock() - t0
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200_000, help="timed calls per function (default 200000)")
    opts = parser.parse_args()
    arm = armctl.Arm.puma560()
    model = pin_model_from_arm(arm)
    data = model.createData()
    rng = np.random.default_rng(0)
    states = [
        (rng.uniform(-np.pi, np.pi, 6), rng.uniform(-2, 2, 6), rng.uniform(-5, 5, 6), rng.uniform(-20, 20, 6))
        for _ in range(256)
    ]
    cases = [
        ("rnea", lambda q, v, a, t: arm.inverse_dynamics(q, v, a), lambda q, v, a, t: pin.rnea(model, data, q, v, a)),
        ("crba", lambda q, v, a, t: arm.mass_matrix(q), lambda q, v, a, t: pin.crba(model, data, q)),
        ("aba", lambda q, v, a, t: arm.forward_dynamics(q, v, t), lambda q, v, a, t: pin.aba(model, data, q, v, t)),
        ("gravity", lambda q, v, a, t: arm.gravity(q), lambda q, v, a, t: pin.computeGeneralizedGravity(model, data, q)),
    ]
    # Warm up, and the cost of the timing loop itself.
    empty = lambda q, v, a, t: None  # noqa: E731
    overhead = float(np.median(per_call_ns(empty, states, opts.calls)))
    print(f"PUMA 560, {opts.calls} calls each, timing-loop overhead {overhead:.0f} ns subtracted")
    print(f"{'function':<9} {'armctl median':>14} {'p99':>8} {'pin median':>11} {'p99':>8} {'armctl/pin':>11}")
    for name, ours, theirs in cases:
        per_call_ns(ours, states, 10_000)
        per_call_ns(theirs, states, 10_000)
        a = per_call_ns(ours, states, opts.calls) - overhead
        b = per_call_ns(theirs, states, opts.calls) - overhead
        am, ap, bm, bp = np.median(a), np.percentile(a, 99), np.median(b), np.percentile(b, 99)
        print(f"{name:<9} {am / 1e3:11.2f} µs {ap / 1e3:5.2f} µs {bm / 1e3:8.2f} µs {bp / 1e3:5.2f} µs {am / bm:11.2f}")


if __name__ == "__main__":
    main()
