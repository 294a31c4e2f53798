"""The real-time loop's benchmark (`bench/rt_latency.py`): its percentiles, its run of
`armctl rt`, and — where cyclictest is installed (`apt install rt-tests`) — the whole table."""

import importlib.util
import math
import random
import shutil

import pytest

from conftest import REPO

spec = importlib.util.spec_from_file_location("rt_latency", REPO / "bench" / "rt_latency.py")
rt_latency = importlib.util.module_from_spec(spec)
spec.loader.exec_module(rt_latency)


def test_histogram_percentiles_are_the_sorted_samples_ranks():
    # catches: a cumulative count off by one bin, the rank taken as floor, the maximum taken from
    # an empty bin
    rng = random.Random(5)
    samples = [int(rng.expovariate(1 / 40)) for _ in range(5000)]
    hist = {}
    for s in samples:
        hist[s] = hist.get(s, 0) + 1
    hist[10_000] = 0
    median, p99, p999, top, n = rt_latency.histogram_percentiles(hist)
    ordered = sorted(samples)
    assert n == len(samples)
    assert (median, p99, p999, top) == tuple(float(rt_latency.percentile_sorted(ordered, p)) for p in (0.5, 0.99, 0.999, 1.0))
    assert top == max(samples)


def test_the_armctl_run_gives_its_latency_and_compute(armctl_bin, tmp_path):
    # catches: the timing CSV's columns read swapped or in the wrong unit (against the report's
    # own JSON statistics), samples lost between the CSV and the report
    lat, comp, report = rt_latency.armctl_rt(armctl_bin, 0.3, 0, None, tmp_path)
    assert lat[4] == comp[4] == report["ticks"] > 100
    assert math.isclose(lat[2], report["latency"]["p999_us"], rel_tol=1e-3, abs_tol=1e-3)
    assert math.isclose(comp[0], report["compute"]["median_us"], rel_tol=1e-3, abs_tol=1e-3)


@pytest.mark.skipif(not shutil.which("cyclictest"), reason="cyclictest is not installed (apt install rt-tests)")
def test_the_table_prints(armctl_bin, capsys):
    # catches: the script failing end to end (a cyclictest option or histogram format it misreads)
    rt_latency.main(["--seconds", "0.5", "--priority", "0", "--armctl", armctl_bin])
    out = capsys.readouterr().out
    assert "cyclictest latency" in out and "armctl rt latency" in out and "armctl ÷ cyclictest" in out
