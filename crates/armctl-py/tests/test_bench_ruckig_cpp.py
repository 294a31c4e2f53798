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
    rows = {}
    for line in p.stdout.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 17 and cells[0] in ("2", "3"):
            rows[(int(cells[0]), int(cells[1]), cells[2])] = cells
    return p, rows


def test_armctl_and_rsruckig_plan_the_durations_of_ruckigs_cpp():
    # Catches armctl's Exact policy planning another duration than Ruckig's C++ (a blocked
    # interval missed, a wrong minimum time) on second-order problems, a driver that reads the
    # problems file into the wrong fields (the other side then plans another problem), a side
    # that fails where Ruckig plans, and a table that shows armctl where it has no planner.
    p, rows = bench("--problems", "1500", "--dofs", "1", "6", "--orders", "2", "3",
                    "--limits", "symmetric", "per-direction", "--check")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "durations agree" in p.stdout, p.stdout
    assert len(rows) == 8, p.stdout
    for (order, n, limits), c in rows.items():
        ruckig_median, armctl_median, rsruckig_median = c[4], c[6], c[8]
        assert ruckig_median.endswith("µs") and rsruckig_median.endswith("µs"), c
        assert c[3] == "1500", c
        assert c[15] == "0", c  # rsruckig's durations beyond 1e-9
        if (order, limits) == (2, "symmetric"):
            assert armctl_median.endswith("µs") and c[13] == "0", c
            assert float(c[12]) <= 1e-9, c
            assert c[16] == "0 / 0 / 0", c
        else:
            # no third-order planner and no per-direction limits in armctl yet
            assert armctl_median == "—" and c[13] == "—", c


def test_the_comparison_sees_durations_that_differ():
    # Catches a comparison that cannot fail (durations read from the wrong file or side, a
    # tolerance that lets everything through): the paper's policy keeps the slowest joint's
    # minimum time where Ruckig lengthens the move past a blocked interval, on about 0.2 % of
    # these problems, and the benchmark must say so and exit 1 under --check.
    p, rows = bench("--problems", "5000", "--dofs", "6", "--orders", "2", "--limits", "symmetric",
                    "--armctl-entry", "paper", "--no-rsruckig", "--check")
    assert p.returncode == 1, p.stdout + p.stderr
    assert "DURATIONS DIFFER" in p.stdout, p.stdout
    c = rows[(2, 6, "symmetric")]
    assert 0 < int(c[13]) < 100, c
