"""The side-by-side benchmark with Ruckig's C++ library (`bench/planner_vs_ruckig_cpp.py`) runs
on a few problems and compares what it claims to compare.

It downloads Ruckig's source distribution from PyPI with pip the first time (CI has the index;
a failed download fails the test), compiles it (cached under target/ruckig-native/) and builds
the example `plan_timing` with the profile `cargo test` uses (so after `make test-rust` it is
only a check that it is up to date). Each test names the wrong code it catches.
"""

import pathlib
import subprocess
import sys

REPO = pathlib.Path(__file__).resolve().parents[3]
SCRIPT = REPO / "bench" / "planner_vs_ruckig_cpp.py"


def bench(*args):
    p = subprocess.run(
        [sys.executable, str(SCRIPT), "--profile", "test", "--rounds", "1", *args],
        cwd=REPO, capture_output=True, text=True, timeout=900,
    )
    times, agreement = {}, {}
    for line in p.stdout.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > 4 and cells[0] in ("2", "3"):
            key = (int(cells[0]), int(cells[1]), cells[2])
            {17: times, 9: agreement}[len(cells)][key] = cells
    return p, times, agreement


def test_armctl_and_rsruckig_plan_the_durations_of_ruckigs_cpp():
    # Catches armctl's Exact policy planning another duration than Ruckig's C++ (a blocked
    # interval missed, a wrong minimum time), a driver that reads the
    # problems file into the wrong fields (the other side then plans another problem), a side
    # that fails where Ruckig plans; third order (jerk-limited) and per-direction limits
    # (min_velocity, min_acceleration) included.
    p, times, agreement = bench("--problems", "1500", "--dofs", "1", "6", "--orders", "2", "3",
                                "--limits", "symmetric", "per-direction", "--check")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "durations agree" in p.stdout, p.stdout
    assert len(times) == len(agreement) == 8, p.stdout
    for key, t in times.items():
        order, n, limits = key
        a = agreement[key]
        assert t[3] == a[3] == "1500", (t, a)
        ruckig, armctl, rsruckig = t[4:7], t[7:10], t[10:13]
        assert all(x.endswith("µs") for x in ruckig + rsruckig), t
        assert a[7] == "0", a  # rsruckig's durations beyond 1e-9: the drivers read the same problems
        # second and third order alike
        assert all(x.endswith("µs") for x in armctl), (order, t)
        assert float(t[13]) > 0 and float(t[15]) > 0, t  # the ratios are computed
        assert a[5] == "0" and float(a[4]) <= 1e-9, a
        assert a[8].startswith("0 / 0 / "), a


def test_the_comparison_sees_durations_that_differ():
    # Catches a comparison that cannot fail (durations read from the wrong file or side, a
    # tolerance that lets everything through): the paper's policy keeps the slowest joint's
    # minimum time where Ruckig lengthens the move past a blocked interval, on about 0.2 % of
    # these problems, and the benchmark must say so and exit 1 under --check.
    p, _, agreement = bench("--problems", "5000", "--dofs", "6", "--orders", "2", "--limits", "symmetric",
                            "--armctl-entry", "paper", "--no-rsruckig", "--check")
    assert p.returncode == 1, p.stdout + p.stderr
    assert "DURATIONS DIFFER" in p.stdout, p.stdout
    a = agreement[(2, 6, "symmetric")]
    assert 0 < int(a[5]) < 100, a
