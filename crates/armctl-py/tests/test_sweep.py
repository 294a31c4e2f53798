"""armctl.sweep: the benchmark grid on any concurrent.futures.Executor gives one table, bit for
bit, whichever ran it (this process, a local process pool, a local Dask cluster), in the grid's
order whatever order the points finished in, and the same CSV, byte for byte, as `armctl
sweep`."""

import concurrent.futures
import math
import struct
import subprocess
import threading

import pytest

import armctl


# 1 move set × 2 payloads × 2 media × 2 controllers: 4 grid points, 8 rows (0.2 s in one process).
GRID = {"sets": [1], "payloads": [0.0, 2.5], "media": ["air", "water"], "noise": [0.2], "controllers": "b,e"}
CLI_ARGS = ["--sets", "1", "--payloads", "0,2.5", "--media", "air,water", "--noise", "0.2", "--contenders", "b,e"]


def bits(table):
    """The rows with every float as its bit pattern: NaN equals NaN, 0.0 differs from -0.0."""
    return [
        {k: struct.pack("<d", v) if isinstance(v, float) else v for k, v in row.items()}
        for row in table
    ]


class Serial(concurrent.futures.Executor):
    """Runs each task at once, in this process."""

    def submit(self, fn, *args, **kwargs):
        f = concurrent.futures.Future()
        f.set_result(fn(*args, **kwargs))
        return f


class LastFirst(concurrent.futures.Executor):
    """Runs each task at once, in this process, but completes the futures only once submissions
    stop (0.2 s without one), the last submitted first: the points finish in the reverse of the
    grid's order."""

    def __init__(self):
        self.pending, self.lock, self.timer = [], threading.Lock(), None

    def submit(self, fn, *args, **kwargs):
        f = concurrent.futures.Future()
        result = fn(*args, **kwargs)
        with self.lock:
            self.pending.append((f, result))
            if self.timer is not None:
                self.timer.cancel()
            self.timer = threading.Timer(0.2, self.complete)
            self.timer.start()
        return f

    def complete(self):
        with self.lock:
            done, self.pending = self.pending, []
        for f, result in reversed(done):
            f.set_result(result)


@pytest.fixture(scope="module")
def serial():
    return armctl.sweep(GRID, executor=Serial())


def test_the_table_has_the_grid_s_rows_in_its_order(serial):
    # catches a lost or duplicated point, and rows in another order than (set, medium, noise,
    # payload, controller)
    assert [(r["set"], r["medium"], r["lambda"], r["controller"]) for r in serial] == [
        (0, medium, lam, controller)
        for medium in ("air", "water")
        for lam in (0.0, 2.5)
        for controller in ("b PID on the fixed plan", "e adaptive")
    ]
    assert tuple(serial[0]) == tuple(armctl._native.SWEEP_CSV_HEADER.split(","))
    assert serial.skipped == []
    # the payload is heavy enough at λ = 2.5 that the fixed plan cannot keep up: the adaptive
    # scheme replans (catches a λ that never reached the plant)
    heavy = {r["controller"]: r for r in serial if r["lambda"] == 2.5 and r["medium"] == "air"}
    assert heavy["e adaptive"]["replans"] > 0
    # m_crit is the set's in its medium, whatever λ; water's drag takes part of the margin
    # (catches a medium that never reached the plant)
    air, water = serial[0]["m_crit_kg"], serial[4]["m_crit_kg"]
    assert 0 < water < air and serial[2]["m_crit_kg"] == air and serial[6]["m_crit_kg"] == water


def test_finishing_order_does_not_change_the_table(serial):
    # catches rows gathered as the points complete (as_completed) instead of in the grid's order
    assert bits(armctl.sweep(GRID, executor=LastFirst())) == bits(serial)


def test_the_default_process_pool_gives_the_in_process_table(serial):
    # catches a seed drawn from process state (a global counter, the pid, the clock) rather than
    # hashed from the grid point, and a worker that cannot import the extension (spawn)
    pooled = armctl.sweep(GRID)
    assert bits(pooled) == bits(serial)
    assert pooled.to_csv() == serial.to_csv()


def test_a_local_dask_cluster_gives_the_same_table(serial):
    # catches tasks that do not pickle to another process, and the same faults as the pool
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            table = armctl.sweep(GRID, executor=client.get_executor())
    assert bits(table) == bits(serial)


def test_the_rows_are_armctl_sweep_s_csv(serial, tmp_path, armctl_bin):
    # catches Python drawing other move sets, another start pose, another grid order or another
    # seed than the CLI, or formatting its own CSV
    path = tmp_path / "cli.csv"
    subprocess.run([armctl_bin, "sweep", "--quiet", *CLI_ARGS, "--csv", str(path)], check=True, capture_output=True)
    cli = path.read_text()
    assert serial.to_csv(tmp_path / "py.csv") == cli
    assert (tmp_path / "py.csv").read_bytes() == path.read_bytes()
    # and the full-precision rows are what the CSV rounded (catches a CSV line paired with
    # another row's values)
    lines = cli.splitlines()
    header = lines[0].split(",")
    assert len(lines) == 1 + len(serial)
    for row, line in zip(serial, lines[1:]):
        for k, text in zip(header, line.split(",")):
            v = row[k]
            if isinstance(v, bool):
                assert text == str(v).lower(), k
            elif isinstance(v, float):
                assert (math.isnan(v) and text == "NaN") or math.isclose(v, float(text), rel_tol=5e-3, abs_tol=1e-4), (k, v, text)
            else:
                assert text == str(v), k


@pytest.mark.parametrize(
    "change, setting",
    [
        ({"payloads": [0.0, -1.0]}, "payloads"),  # a negative mass would reach the plant
        ({"payloads": [float("nan")]}, "payloads"),
        ({"noise": [-0.1]}, "noise"),
        ({"media": ["oil"]}, "media"),
        ({"controllers": "b,x"}, "controllers"),
        ({"sets": [0]}, "sets"),
        ({"sets": []}, "sets"),
        ({"arm": "r2d2"}, "arm"),
        ({"start": [0.0, 0.3]}, "start"),
        ({"seed": -1}, "seed"),
        ({"payload": [1.0]}, "payload"),  # a misspelt setting, not silently the default
    ],
)
def test_a_bad_grid_is_refused_naming_its_setting(change, setting):
    # catches a bad setting that reaches the workers (or runs the default grid) instead of being
    # refused, before anything is submitted, as a typed error naming it
    class Refuse(concurrent.futures.Executor):
        def submit(self, fn, *args, **kwargs):
            raise AssertionError("a bad grid was submitted")

    with pytest.raises(armctl.SweepError) as e:
        armctl.sweep({**GRID, **change}, executor=Refuse())
    assert isinstance(e.value, armctl.Error)
    assert e.value.setting == setting
    assert setting in str(e.value)
