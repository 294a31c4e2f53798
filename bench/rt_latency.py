#!/usr/bin/env python3
"""The real-time loop's wake-up latency beside cyclictest's, on the same machine in the same run.

cyclictest (Debian's rt-tests) measures how late a thread that only sleeps wakes after its
absolute deadline: the floor any loop on this kernel can reach. `armctl rt` runs the controller
and the simulated arm by the same kind of absolute deadlines and records the same quantity for
every tick, beside its compute time (read, update, write). Both run with the same period,
priority and CPU, one after the other, `--rounds` times alternating, and the table gives each
run's median, 99th, 99.9th percentile and maximum (µs), and armctl's 99.9th percentile over
cyclictest's.

Both also ask the same of the CPUs' idle states. cyclictest by default holds
/dev/cpu_dma_latency at 0 µs (the CPUs poll instead of sleeping; on a virtual machine this
halves the median wake-up); `--idle poll` (the default) has `armctl rt --wake-latency 0` ask the
same, `--idle sleep` runs cyclictest with `--laptop` and armctl without the bound.

    cargo build --release -p armctl-cli
    python3 bench/rt_latency.py --seconds 60 --priority 80 --cpu 1

Needs cyclictest (`apt install rt-tests`); SCHED_FIFO and mlockall need root or CAP_SYS_NICE and
a memlock limit (the table says what was granted).
"""

import argparse
import json
import math
import os
import pathlib
import platform
import shutil
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[1]
SCENARIO = REPO / "examples" / "scenarios" / "rt_to_and_fro.toml"


def percentile_sorted(values, p):
    """The value at rank ceil(p·n) (1-based) of sorted `values`."""
    n = len(values)
    return values[min(max(math.ceil(p * n), 1), n) - 1]


def histogram_percentiles(hist):
    """(median, p99, p99.9, max, samples) of a histogram {latency µs: count}."""
    total = sum(hist.values())
    if total == 0:
        return (math.nan,) * 4 + (0,)
    out = []
    for p in (0.5, 0.99, 0.999):
        rank = min(max(math.ceil(p * total), 1), total)
        seen = 0
        for lat in sorted(hist):
            seen += hist[lat]
            if seen >= rank:
                out.append(float(lat))
                break
    out.append(float(max(k for k, v in hist.items() if v)))
    return tuple(out) + (total,)


def cyclictest(seconds, period_us, priority, cpu, tmp, poll=True):
    histfile = pathlib.Path(tmp) / "cyclictest.hist"
    cmd = ["cyclictest", "-m", "-t", "1", "-i", str(period_us), "-D", str(seconds), "-q", "-h", "100000", f"--histfile={histfile}"]
    if not poll:
        cmd += ["--laptop"]
    if priority:
        cmd += ["-p", str(priority)]
    if cpu is not None:
        cmd += ["-a", str(cpu)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    hist = {}
    overflows = 0
    for line in histfile.read_text().splitlines():
        if line.startswith("# Histogram Overflows:"):
            overflows = int(line.split(":")[1].split()[0])
        if line.startswith("#") or not line.strip():
            continue
        lat, count = line.split()[:2]
        if int(count):
            hist[int(lat)] = hist.get(int(lat), 0) + int(count)
    if overflows:
        raise RuntimeError(f"cyclictest: {overflows} samples beyond the 100 ms histogram")
    return histogram_percentiles(hist)


def armctl_rt(binary, seconds, priority, cpu, tmp, wake_latency=None):
    report = pathlib.Path(tmp) / "rt.json"
    timings = pathlib.Path(tmp) / "rt.csv"
    cmd = [binary, "rt", str(SCENARIO), "--duration", str(seconds), "--json", str(report), "--timings", str(timings)]
    if priority:
        cmd += ["--priority", str(priority), "--lock-memory"]
    if cpu is not None:
        cmd += ["--cpu", str(cpu)]
    if wake_latency is not None:
        cmd += ["--wake-latency", str(wake_latency)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    r = json.loads(report.read_text())
    lat, comp = [], []
    for line in timings.read_text().splitlines()[1:]:
        _, l, c = line.split(",")
        lat.append(float(l))
        comp.append(float(c))
    lat.sort()
    comp.sort()
    stats = lambda v: tuple(percentile_sorted(v, p) for p in (0.5, 0.99, 0.999)) + (v[-1], len(v))
    return stats(lat), stats(comp), r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="length of each run, s")
    ap.add_argument("--rounds", type=int, default=1, help="cyclictest and armctl runs, alternating")
    ap.add_argument("--priority", type=int, default=80, help="SCHED_FIFO priority (0: none)")
    ap.add_argument("--cpu", type=int, default=None, help="CPU to pin both to")
    ap.add_argument("--idle", choices=("poll", "sleep"), default="poll",
                    help="poll: both hold /dev/cpu_dma_latency at 0 (cyclictest's default); sleep: neither does")
    ap.add_argument("--armctl", default=str(REPO / "target" / "release" / "armctl"), help="the armctl binary")
    args = ap.parse_args(argv)
    if not shutil.which("cyclictest"):
        sys.exit("cyclictest not found: apt install rt-tests")
    if not os.path.exists(args.armctl):
        sys.exit(f"{args.armctl} not found: cargo build --release -p armctl-cli")
    period_us = 1000  # the scenario's period: 1 ms
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.rounds):
            poll = args.idle == "poll"
            c = cyclictest(math.ceil(args.seconds), period_us, args.priority, args.cpu, tmp, poll)
            lat, comp, r = armctl_rt(args.armctl, args.seconds, args.priority, args.cpu, tmp, 0 if poll else None)
            rows.append((k, c, lat, comp, r))
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    print(f"machine: {cpu}, {os.cpu_count()} CPUs, kernel {platform.release()}; period {period_us} µs, "
          f"priority {args.priority or 'none'}, CPU {args.cpu if args.cpu is not None else 'any'}, idle {args.idle}, {args.seconds:g} s a run")
    print(f"{'round':>5}  {'what':<24} {'samples':>8} {'median':>8} {'99 %':>8} {'99.9 %':>8} {'max':>8}   (µs)")
    for k, c, lat, comp, r in rows:
        for name, s in (("cyclictest latency", c), ("armctl rt latency", lat), ("armctl rt compute", comp)):
            print(f"{k:>5}  {name:<24} {s[4]:>8} {s[0]:>8.1f} {s[1]:>8.1f} {s[2]:>8.1f} {s[3]:>8.1f}")
        ratio = lat[2] / c[2] if c[2] > 0 else math.inf
        print(f"{k:>5}  armctl ÷ cyclictest at 99.9 %: {ratio:.2f}; missed deadlines {r['missed_deadlines']}, "
              f"controller {r['final_state']}, faults {r['faults']}, setup {r['setup']}")


if __name__ == "__main__":
    main()
