"""armctl's planner side by side with Ruckig's C++ library (and its Rust port rsruckig), natively.

Ruckig's C++ sources are taken from its PyPI source distribution (`ruckig==0.19.4`, the version
of the Python binding bench/planner_vs_ruckig.py compares with), downloaded with pip at bench
time into the cargo target folder (never kept in the repository) and compiled without its cloud
client (the offline sources only) together with bench/ruckig_native/ruckig_timing.cpp. armctl
and rsruckig are timed by the example `plan_timing` of crates/armctl. The builds are cached
under target/ruckig-native/.

Problems are drawn from Ruckig's benchmark distribution (its test/benchmark_target.cpp and
test/randomizer.hpp): positions ~ N(0, 4); velocities ~ N(0, 0.8) with probability 0.9 (start)
/ 0.7 (target), else 0; vmax = U(0.1, 12) + |vf|. Second order: amax = U(0.1, 12), no jerk
limit. Third order also start / target accelerations ~ N(0, 0.8) with probability 0.8 / 0.6,
amax = U(0.1, 12) + |af|, jmax = U(0.1, 12), and draws whose target state Ruckig refuses as
input (it could only be reached beyond the velocity limit) drawn again, as Ruckig's benchmark
skips them. Per-direction limits: vmin = -(U(0.1, 12) + |vf|), amin = -(U(0.1, 12) + |af|)
drawn independently of the maxima.

Every planner gets the same file of problems; each call is timed alone with the monotonic clock
(C++ std::chrono::steady_clock, Rust std::time::Instant: both clock_gettime), its inputs set
before the clock starts. The planners run in turn, in `--rounds` rounds (each round one process
per planner, the order rotated), and the medians and 99th percentiles are over every call of
every round; "per round" is the lowest and highest ratio of two medians within one round (the
runs closest in time). Each process also makes as many calls back to back (cycling through the
first 4096 problems, inputs made beforehand) with the clock read only at their ends: "b2b",
their mean, the median over the rounds, is what a criterion benchmark reports (no clock between
calls). Durations are compared where both plan (relative difference; the count beyond 1e-9).
Third order: armctl's `plan_jerk_into`. Per-direction limits go to
armctl's `min_velocity`/`min_acceleration`.

    python bench/planner_vs_ruckig_cpp.py --problems 100000 --dofs 1 3 6 7 --rounds 10
    python bench/planner_vs_ruckig_cpp.py --quick          # 2000 problems, 2 rounds
"""

import argparse
import concurrent.futures
import hashlib
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tarfile
import tempfile

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
RUCKIG_VERSION = "0.19.4"
DRIVER = REPO / "bench" / "ruckig_native" / "ruckig_timing.cpp"
# The same optimisation as the Rust side's release profile: -O3 (opt-level 3), link-time
# optimisation over the whole program (thin LTO, one codegen unit), no CPU-specific code
# (neither side is built with target-cpu / -march).
CXXFLAGS = ["-std=c++20", "-O3", "-DNDEBUG", "-flto"]
TOL = 1e-9
FIELDS = 11  # p0 v0 a0 pf vf af vmax vmin amax amin jmax
SYMMETRIC, PER_DIRECTION = "symmetric", "per-direction"


def target_dir():
    return pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))


# ---------------------------------------------------------------------------------------------
# Building


def ruckig_sources(cache, sdist):
    """The folder of Ruckig's sources (src/ruckig, include/ruckig, LICENSE): from `sdist` (a
    .tar.gz or an unpacked folder) if given, else from PyPI's source distribution, downloaded
    once into `cache`. A failed download raises."""
    if sdist is not None:
        sdist = pathlib.Path(sdist)
        if sdist.is_dir():
            return sdist
        tarball = sdist
    else:
        root = cache / f"ruckig-{RUCKIG_VERSION}"
        if (root / "include" / "ruckig" / "ruckig.hpp").exists():
            return root
        dl = cache / "download"
        dl.mkdir(parents=True, exist_ok=True)
        subprocess.run(
            [sys.executable, "-m", "pip", "download", "--quiet", f"ruckig=={RUCKIG_VERSION}",
             "--no-binary", ":all:", "--no-deps", "-d", str(dl)],
            check=True,
        )
        tarball = dl / f"ruckig-{RUCKIG_VERSION}.tar.gz"
    out = cache / tarball.name.removesuffix(".tar.gz")
    tmp = pathlib.Path(tempfile.mkdtemp(dir=cache))
    with tarfile.open(tarball) as tf:
        members = [m for m in tf.getmembers() if m.isfile() and (
            "/src/ruckig/" in m.name or "/include/ruckig/" in m.name or m.name.count("/") == 1 and m.name.endswith("/LICENSE"))]
        tf.extractall(tmp, members=members, filter="data")
    (top,) = tmp.iterdir()
    if out.exists():
        shutil.rmtree(out)
    top.rename(out)
    tmp.rmdir()
    return out


def build_ruckig(cache, sdist, cxx, flags):
    """Ruckig's offline sources and the timing driver compiled into one executable (cached on
    the compiler, the flags and the sources)."""
    src = ruckig_sources(cache, sdist)
    cpps = sorted(p for p in (src / "src" / "ruckig").glob("*.cpp") if p.name != "cloud_client.cpp")
    if not cpps or not (src / "include" / "ruckig" / "ruckig.hpp").exists():
        raise RuntimeError(f"{src}: no Ruckig C++ sources (src/ruckig/*.cpp, include/ruckig/*.hpp)")
    version = subprocess.run([cxx, "--version"], capture_output=True, text=True, check=True).stdout
    h = hashlib.sha256(version.encode() + " ".join(flags).encode())
    for p in [DRIVER, *cpps, *sorted((src / "include" / "ruckig").glob("*.hpp"))]:
        h.update(p.read_bytes())
    build = cache / f"build-{h.hexdigest()[:16]}"
    exe = build / "ruckig_timing"
    if exe.exists():
        return exe, version.splitlines()[0], src
    build.mkdir(parents=True, exist_ok=True)
    inc = ["-I", str(src / "include")]

    def compile_one(p):
        o = build / (p.stem + ".o")
        subprocess.run([cxx, *flags, *inc, "-c", str(p), "-o", str(o)], check=True)
        return o

    with concurrent.futures.ThreadPoolExecutor(os.cpu_count() or 2) as ex:
        objs = list(ex.map(compile_one, [*cpps, DRIVER]))
    tmp = build / "ruckig_timing.tmp"
    lto = ["-flto=auto"] if "-flto" in flags else []
    subprocess.run([cxx, *flags, *lto, *map(str, objs), "-o", str(tmp)], check=True)
    tmp.rename(exe)
    return exe, version.splitlines()[0], src


def build_armctl(profile):
    """The example `plan_timing` built with the cargo profile `profile`; its path."""
    out = subprocess.run(
        ["cargo", "build", "-p", "armctl", "--example", "plan_timing", "--profile", profile, "--message-format=json"],
        cwd=REPO, capture_output=True, text=True,
    )
    if out.returncode != 0:
        raise RuntimeError("cargo build of the example plan_timing failed:\n" + out.stderr)
    for line in out.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "plan_timing" and msg.get("executable"):
            return msg["executable"]
    raise RuntimeError("cargo built no plan_timing executable:\n" + out.stderr)


# ---------------------------------------------------------------------------------------------
# Problems


def draw(rng, count, n, order, per_direction):
    """`count` problems of `n` joints from Ruckig's benchmark distribution: an array
    (count, 11, n) of p0 v0 a0 pf vf af vmax vmin amax amin jmax."""
    out = np.empty((0, FIELDS, n))
    while len(out) < count:
        m = max(2 * (count - len(out)), 64)
        normal = lambda s: rng.normal(0.0, s, (m, n))  # noqa: E731
        uniform = lambda: rng.uniform(0.1, 12.0, (m, n))  # noqa: E731
        maybe = lambda p: np.where(rng.random((m, n)) < p, normal(0.8), 0.0)  # noqa: E731
        p0, pf = normal(4.0), normal(4.0)
        v0, vf = maybe(0.9), maybe(0.7)
        if order == 3:
            a0, af, jmax = maybe(0.8), maybe(0.6), uniform()
        else:
            a0, af, jmax = np.zeros((m, n)), np.zeros((m, n)), np.full((m, n), np.inf)
        vmax, amax = uniform() + np.abs(vf), uniform() + np.abs(af)
        if per_direction:
            vmin, amin = -(uniform() + np.abs(vf)), -(uniform() + np.abs(af))
        else:
            vmin, amin = -vmax, -amax
        rows = np.stack([p0, v0, a0, pf, vf, af, vmax, vmin, amax, amin, jmax], axis=1)
        if order == 3:
            # Ruckig refuses a target state from which the velocity would pass its limit before
            # the acceleration reaches zero (InputParameter's validation of the target).
            with np.errstate(invalid="ignore"):
                bad = ((af < 0) & (vf + af * af / (2 * jmax) > vmax)) | ((af > 0) & (vf - af * af / (2 * jmax) < vmin))
            rows = rows[~bad.any(axis=1)]
        out = np.concatenate([out, rows])
    return out[:count]


def write_problems(path, rows, order, per_direction):
    count, _, n = rows.shape
    with open(path, "wb") as f:
        f.write(b"ACPB")
        f.write(np.array([1, n, count, order, 1 if per_direction else 0], dtype="<u4").tobytes())
        f.write(np.ascontiguousarray(rows, dtype="<f8").tobytes())


class Side:
    """One planner's results on a cell's problems."""

    def __init__(self, duration, code, overhead):
        self.duration = duration  # s, NaN where it failed
        self.code = code
        self.overhead = overhead  # ns, median of an empty timed interval
        self.times = []  # per round: each call's time, ns
        self.batch = []  # per round: mean time of the back-to-back calls, ns

    def median(self):
        return float(np.median(np.concatenate(self.times)))

    def p99(self):
        return float(np.percentile(np.concatenate(self.times), 99))

    def round_medians(self):
        return np.array([np.median(t) for t in self.times])

    def back_to_back(self):
        return float(np.median(self.batch))

    def failures(self):
        return int((~np.isfinite(self.duration)).sum())


def read_results(path, count):
    """(durations, times (ns), codes, clock overhead (ns), back-to-back mean (ns))."""
    b = pathlib.Path(path).read_bytes()
    if b[:4] != b"ACPR":
        raise RuntimeError(f"{path}: not a results file")
    version, n = np.frombuffer(b, "<u4", 2, 4)
    if version != 1 or n != count or len(b) != 20 + 20 * count + 8:
        raise RuntimeError(f"{path}: version {version}, {n} results for {count} problems")
    overhead = int(np.frombuffer(b, "<u8", 1, 12)[0])
    off = 20
    dur = np.frombuffer(b, "<f8", count, off)
    ns = np.frombuffer(b, "<u8", count, off + 8 * count)
    code = np.frombuffer(b, "<i4", count, off + 16 * count)
    batch = int(np.frombuffer(b, "<u8", 1, off + 20 * count)[0])
    return dur, ns, code, overhead, batch / count


# ---------------------------------------------------------------------------------------------
# One cell of the table


def run_cell(sides, rows, order, per_direction, rounds, work):
    """Times each side (name → command prefix) on the same problems, interleaved: `rounds`
    rounds, one process per side each, the order rotated. Returns name → Side, or None where
    the side cannot plan such problems (its driver's exit status 3)."""
    count = len(rows)
    prob = work / "problems.bin"
    write_problems(prob, rows, order, per_direction)
    names = list(sides)
    out = {}
    for r in range(rounds):
        for k in names[r % len(names):] + names[: r % len(names)]:
            if k in out and out[k] is None:
                continue
            res = work / f"{k}.bin"
            p = subprocess.run([*sides[k], str(prob), str(res)], capture_output=True, text=True)
            if p.returncode == 3:
                out[k] = None
                continue
            if p.returncode != 0:
                raise RuntimeError(f"{k} driver failed ({p.returncode}): {p.stderr}")
            dur, ns, code, overhead, batch = read_results(res, count)
            if k not in out:
                out[k] = Side(dur.copy(), code.copy(), overhead)
            elif not (np.array_equal(out[k].duration, dur, equal_nan=True) and np.array_equal(out[k].code, code)):
                raise RuntimeError(f"{k}: durations differ between rounds")
            out[k].times.append(ns.copy())
            out[k].batch.append(batch)
    return out


def compare(ours, ref):
    """(max relative difference of the durations where both planned, count beyond TOL,
    count of problems planned by one side only)."""
    both = np.isfinite(ours) & np.isfinite(ref)
    rel = np.abs(ours[both] - ref[both]) / np.maximum(ref[both], 1e-300)
    return (float(rel.max()) if rel.size else 0.0), int((rel > TOL).sum()), int((np.isfinite(ours) != np.isfinite(ref)).sum())


def us(ns):
    return f"{ns / 1e3:.3f} µs"


def table(head, rows):
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        print("| " + " | ".join(r) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problems", type=int, default=100_000, help="problems per cell")
    ap.add_argument("--dofs", type=int, nargs="+", default=[1, 3, 6, 7])
    ap.add_argument("--orders", type=int, nargs="+", default=[2, 3], choices=[2, 3])
    ap.add_argument("--limits", nargs="+", default=[SYMMETRIC, PER_DIRECTION], choices=[SYMMETRIC, PER_DIRECTION])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=5, help="rounds of interleaved runs per cell")
    ap.add_argument("--quick", action="store_true", help="2000 problems, 2 rounds")
    ap.add_argument("--profile", default="release", help="cargo profile of plan_timing (default release)")
    ap.add_argument("--armctl-entry", default="into", choices=["into", "value", "dyn", "paper"],
                    help="into: plan_into (default); value: plan; dyn: plan_any_dof (all Exact); "
                         "paper: plan_into with the paper's policy, whose durations differ from "
                         "Ruckig's by design (a check that the comparison sees a difference)")
    ap.add_argument("--no-rsruckig", action="store_true")
    ap.add_argument("--armctl-per-direction", action=argparse.BooleanOptionalAction, default=True,
                    help="give armctl the per-direction problems too (its min_velocity / "
                         "min_acceleration; default on)")
    ap.add_argument("--ruckig-sdist", help="Ruckig's sources: a .tar.gz or an unpacked folder "
                                           f"(default: ruckig=={RUCKIG_VERSION} from PyPI via pip)")
    ap.add_argument("--cxx", default=os.environ.get("CXX", "g++"))
    ap.add_argument("--cpu", type=int, help="run every driver pinned to this CPU (taskset -c)")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 if armctl's durations differ from Ruckig's C++ beyond 1e-9 "
                         "relative, or either plans a problem the other fails on (rsruckig's "
                         "differences are reported, not checked)")
    args = ap.parse_args()
    if args.quick:
        args.problems, args.rounds = 2000, 2

    cache = target_dir() / "ruckig-native"
    cache.mkdir(parents=True, exist_ok=True)
    ruckig_exe, compiler, src = build_ruckig(cache, args.ruckig_sdist, args.cxx, CXXFLAGS)
    plan_timing = build_armctl(args.profile)
    pin = [] if args.cpu is None else ["taskset", "-c", str(args.cpu)]
    sides = {"ruckig": [*pin, str(ruckig_exe)], "armctl": [*pin, plan_timing, args.armctl_entry]}
    if not args.no_rsruckig:
        sides["rsruckig"] = [*pin, plan_timing, "rsruckig"]

    policy = "Paper" if args.armctl_entry == "paper" else "Exact"
    entry = {"into": "plan_into", "value": "plan", "dyn": "plan_any_dof", "paper": "plan_into"}[args.armctl_entry]
    print(f"Ruckig {RUCKIG_VERSION} C++ ({src.name}), {compiler}, {' '.join(CXXFLAGS)}; "
          f"armctl {entry}, {policy} ({args.profile} profile)"
          f"{'' if args.no_rsruckig else '; rsruckig calculate'}")
    print(f"{args.problems} problems per cell, {args.rounds} rounds interleaved: medians and p99 over "
          "every call of every round, b2b the median over the rounds")
    print()
    cells = []
    for order in args.orders:
        for limits in args.limits:
            per_direction = limits == PER_DIRECTION
            for n in args.dofs:
                rows = draw(np.random.default_rng([args.seed, order, n, int(per_direction)]), args.problems, n, order, per_direction)
                cell_sides = dict(sides)
                if per_direction and not args.armctl_per_direction:
                    cell_sides.pop("armctl")
                with tempfile.TemporaryDirectory(dir=cache) as work:
                    res = run_cell(cell_sides, rows, order, per_direction, args.rounds, pathlib.Path(work))
                cells.append(((str(order), str(n), limits, str(len(rows))), res))
                print(f"  order {order}, {n} dofs, {limits}: done", file=sys.stderr, flush=True)

    names = {"ruckig": "Ruckig C++", "armctl": "armctl", "rsruckig": "rsruckig"}
    print("Time per call (median, p99: each call timed alone; b2b: mean of calls back to back, "
          "the clock read once for all)")
    print()
    head = ["order", "dofs", "limits", "problems"]
    for k in names:
        head += [f"{names[k]} median", "p99", "b2b"]
    head += ["C++ ÷ armctl (median)", "per round", "(b2b)", "C++ ÷ rsruckig (median)"]
    rows = []
    for key, res in cells:
        r = list(key)
        for k in names:
            v = res.get(k)
            r += [us(v.median()), us(v.p99()), us(v.back_to_back())] if v else ["—", "—", "—"]
        ref = res["ruckig"]
        for k, f in (("armctl", Side.median), ("armctl", None), ("armctl", Side.back_to_back), ("rsruckig", Side.median)):
            if not res.get(k):
                r.append("—")
            elif f is None:
                # the ratio within each round (the two runs closest in time), lowest–highest
                q = ref.round_medians() / res[k].round_medians()
                r.append(f"{q.min():.2f}–{q.max():.2f}")
            else:
                r.append(f"{f(ref) / f(res[k]):.2f}")
        rows.append(r)
    table(head, rows)
    print()
    print("Durations against Ruckig's C++ (relative difference where both plan) and failures")
    print()
    head = ["order", "dofs", "limits", "problems", "armctl max ΔT", "> 1e-9", "rsruckig max ΔT", "> 1e-9",
            "failures C++ / armctl / rsruckig"]
    rows, bad, notes = [], [], []
    for key, res in cells:
        r = list(key)
        ref = res["ruckig"]
        for k in ("armctl", "rsruckig"):
            if res.get(k):
                mx, beyond, one_side = compare(res[k].duration, ref.duration)
                r += [f"{mx:.1e}", str(beyond)]
                if beyond or one_side:
                    (bad if k == "armctl" else notes).append(
                        f"{k}: order {key[0]}, {key[1]} dofs, {key[2]}: {beyond} durations beyond {TOL:g}, "
                        f"{one_side} problems planned by one side only")
            else:
                r += ["—", "—"]
        r.append(" / ".join(str(res[k].failures()) if res.get(k) else "—" for k in names))
        rows.append(r)
    table(head, rows)
    print()
    over = {}
    for _, res in cells:
        for k, v in res.items():
            if v:
                over.setdefault(k, []).append(v.overhead)
    print("clock overhead (median of an empty timed interval, included in each call's time): " +
          ", ".join(f"{names[k]} {min(v)}–{max(v)} ns" for k, v in over.items()))
    if bad:
        print("DURATIONS DIFFER: " + "; ".join(bad))
    elif "armctl" in over:
        print(f"durations agree: every duration armctl planned equals Ruckig's C++ to {TOL:g} relative, "
              "and armctl plans every problem Ruckig's C++ plans")
    if notes:
        print("rsruckig differs from Ruckig's C++: " + "; ".join(notes))
    if args.check and bad:
        sys.exit(1)


if __name__ == "__main__":
    main()
