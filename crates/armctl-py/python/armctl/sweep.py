"""The controller benchmark over a grid, on any :class:`concurrent.futures.Executor`.

A grid point is a pure function of its coordinates and the grid's seed (its noise seed is hashed
from the point, not from its place in the grid), so the points can run anywhere: a local process
pool, a Dask cluster (``client.get_executor()``), Ray, or in this process. The table comes back
in the grid's canonical order (move set, then medium, then noise, then payload, then controller,
as ``armctl sweep`` writes it) whatever order the points finished in, and is identical, bit for
bit, whatever ran it.

The move sets are drawn once, in the calling process; each submitted task carries only plain
Python values (names, lists of floats, the move sets as lists), so it pickles.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import multiprocessing
import numbers
import os
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

from armctl import _native
from armctl._native import SweepError

__all__ = ["SweepGrid", "SweepTable", "SweepError", "sweep", "CSV_HEADER"]

#: The CSV's header: the columns of every row, units in the names.
CSV_HEADER: str = _native.SWEEP_CSV_HEADER

#: The columns of a row, in the CSV's order.
COLUMNS: tuple[str, ...] = tuple(CSV_HEADER.split(","))


@dataclasses.dataclass(frozen=True)
class SweepGrid:
    """What to sweep; the defaults are ``armctl sweep``'s.

    * ``sets``: moves per set, one entry per move set (1: a single move; 2, 3: chained moves).
      The sets are drawn from ``seed`` as the CLI draws them (joints 0–2, 5–15° each per leg).
    * ``payloads``: λ = m/m_crit (dimensionless), m_crit (kg) the lightest payload that makes one
      of the set's nominal plans infeasible for the true arm in that medium.
    * ``media``: ``"air"`` and/or ``"water"`` (the whole arm in a drag tank).
    * ``noise``: tachometer noise levels, as a fraction of the speed (0.2 = 20 %).
    * ``controllers``: ``"all"``, or codes: letters ``a``–``g`` (or ``step``, ``fixed``,
      ``abort``, ``oracle``, ``adaptive``, ``adaptive-gravity``, ``no-overspeed``), as a
      sequence or a comma-separated string.
    * ``seed``: the seed of the move sets (a non-negative integer below 2**64).
    * ``arm``: ``"vicarm"``, ``"puma560"`` or ``"stanford"``; ``start``: its start pose, rad
      (``None``: the paper's (0, 0.3, −0.4, 0, 0, 0), the CLI's).
    """

    # Defaults by factory, so that the fields are not also class attributes (bare values the
    # class docstring above documents, not members of their own).
    sets: Sequence[int] = dataclasses.field(default_factory=lambda: (1, 1, 1, 2, 2, 3))
    payloads: Sequence[float] = dataclasses.field(default_factory=lambda: (0.0, 0.5, 0.9, 1.5, 2.5))
    media: Sequence[str] = dataclasses.field(default_factory=lambda: ("air", "water"))
    noise: Sequence[float] = dataclasses.field(default_factory=lambda: (0.2,))
    controllers: Union[str, Sequence[str]] = dataclasses.field(default_factory=lambda: "all")
    seed: int = dataclasses.field(default_factory=lambda: 20261214)
    arm: str = dataclasses.field(default_factory=lambda: "vicarm")
    start: Optional[Sequence[float]] = dataclasses.field(default_factory=lambda: None)


#: The start pose of ``armctl sweep`` (the paper's, ``examples/scenarios/paper.toml``), rad.
PAPER_START = (0.0, 0.3, -0.4, 0.0, 0.0, 0.0)


def _error(setting: str, message: str) -> SweepError:
    e = SweepError(f"{setting}: {message}")
    e.joint = None
    e.setting = setting
    return e


def _names(setting: str, value: Any) -> list[str]:
    if isinstance(value, str):
        return [v.strip() for v in value.split(",")]
    try:
        items = list(value)
    except TypeError:
        raise _error(setting, f"{value!r} is neither a string nor a sequence of strings") from None
    for v in items:
        if not isinstance(v, str):
            raise _error(setting, f"{v!r} is not a name")
    return items


def _numbers(setting: str, value: Any, kind: type) -> list[Any]:
    if isinstance(value, (str, bytes)):
        raise _error(setting, f"{value!r}: give a sequence of numbers")
    try:
        items = list(value)
    except TypeError:
        items = [value]
    out = []
    for v in items:
        if isinstance(v, bool) or not isinstance(v, numbers.Real if kind is float else numbers.Integral):
            raise _error(setting, f"{v!r} is not {'a number' if kind is float else 'a whole number'}")
        out.append(kind(v))
    return out


def _grid(grid: Union[SweepGrid, Mapping[str, Any], None]) -> SweepGrid:
    if grid is None:
        return SweepGrid()
    if isinstance(grid, SweepGrid):
        return grid
    if isinstance(grid, Mapping):
        known = {f.name for f in dataclasses.fields(SweepGrid)}
        for k in grid:
            if k not in known:
                raise _error(str(k), f"unknown grid setting (known: {', '.join(sorted(known))})")
        return SweepGrid(**grid)
    raise TypeError(f"grid: a dict or an armctl.SweepGrid, not {type(grid).__name__}")


class SweepTable(list[dict[str, Any]]):
    """The rows of a sweep, a list of dicts in the grid's canonical order, one per run.

    Each row has the columns of :data:`CSV_HEADER`: ``set``, ``lambda`` (λ), ``medium``,
    ``noise`` (fraction), ``controller``, ``m_crit_kg`` (kg), ``completed``, ``completion_s``
    (s), ``oracle_s`` (s), ``completion_over_oracle``, ``arrival_spread_s`` (s),
    ``final_error_rad``, ``final_link_error_rad`` (rad), ``final_speed_rad_s`` (rad/s),
    ``worst_tracking_rad``, ``overshoot_rad`` (rad), ``alarms``, ``replans``, ``switch_step_Nm``,
    ``ordinary_step_Nm`` (N·m), at full precision (NaN where a move never completed).

    ``.skipped``: the grid points no controller could run (the arm cannot hold the load, or no
    payload up to 100 kg makes the plans infeasible), as dicts with ``set``, ``lambda``,
    ``medium``, ``noise`` and ``reason``.
    """

    def __init__(self, rows: Iterable[dict[str, Any]] = (), lines: Iterable[str] = (), skipped: Iterable[dict[str, Any]] = ()) -> None:
        super().__init__(rows)
        self._lines = list(lines)
        self.skipped = list(skipped)

    def __str__(self) -> str:
        """The rows as an aligned text table: one line per run under a header of the columns
        (:data:`COLUMNS`, units in the names: kg, s, rad, rad/s, N·m), numbers to 4 significant
        digits, then the skipped points."""
        cols = [c for c in COLUMNS if any(c in r for r in self)] or list(COLUMNS)
        body = [[_cell(r.get(c)) for c in cols] for r in self]
        widths = [max([len(c)] + [len(row[i]) for row in body]) for i, c in enumerate(cols)]
        numeric = [all(_is_number(r.get(c)) for r in self) for c in cols]

        def line(cells: Sequence[str]) -> str:
            return "  ".join(v.rjust(w) if num else v.ljust(w) for v, w, num in zip(cells, widths, numeric)).rstrip()

        out = [line(cols), line(["-" * w for w in widths])] + [line(row) for row in body]
        out.append(f"({len(self)} run{'s' if len(self) != 1 else ''}" + (f", {len(self.skipped)} point(s) skipped" if self.skipped else "") + ")")
        for sk in self.skipped:
            where = ", ".join(f"{k}={_cell(v)}" for k, v in sk.items() if k != "reason")
            out.append(f"skipped {where}: {sk.get('reason', '')}")
        return "\n".join(out)

    def to_pandas(self) -> Any:
        """The rows as a ``pandas.DataFrame``, one row per run, the columns of :data:`COLUMNS`
        in their order (units in the names: kg, s, rad, rad/s, N·m). pandas is optional: an
        ``ImportError`` says how to install it where it is absent."""
        try:
            import pandas as pd  # type: ignore[import-untyped,unused-ignore]
        except ImportError as e:
            raise ImportError("SweepTable.to_pandas needs pandas, an optional dependency: pip install pandas") from e
        cols = [c for c in COLUMNS if any(c in r for r in self)] or list(COLUMNS)
        return pd.DataFrame([{c: r.get(c) for c in cols} for r in self], columns=cols)

    def to_csv(self, path: Union[str, "os.PathLike[str]", None] = None) -> str:
        """The table as ``armctl sweep`` writes its CSV (the same bytes for the same grid: SI
        units in the column names, kg, s, rad, rad/s, N·m); written to ``path`` when given.
        Returns the text."""
        text = CSV_HEADER + "\n" + "".join(line + "\n" for line in self._lines)
        if path is not None:
            with open(path, "w", encoding="utf-8", newline="") as f:
                f.write(text)
        return text


def _is_number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _cell(v: Any) -> str:
    """One value of a row for the text table: numbers to 4 significant digits (NaN as "nan"),
    the rest as text."""
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return f"{float(v):.4g}"
    return str(v)


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _run_point(args: tuple[Any, ...]) -> tuple[list[dict[str, Any]], list[str], Optional[str]]:
    """One grid point, in whichever process the executor picked (importable, so it pickles)."""
    return _native.sweep_point(*args)


def sweep(grid: Union[SweepGrid, Mapping[str, Any], None] = None, executor: Optional[concurrent.futures.Executor] = None) -> SweepTable:
    """Run the controller benchmark over ``grid`` (a :class:`SweepGrid` or a dict of its
    fields; ``None``: ``armctl sweep``'s default grid), each grid point a task on ``executor``.

    ``executor``: any :class:`concurrent.futures.Executor` (only ``submit`` is used): a Dask
    cluster's ``client.get_executor()``, a Ray adapter, a thread pool, or ``None`` for a local
    :class:`~concurrent.futures.ProcessPoolExecutor` (spawned workers, one per core the process
    may use, at most one per grid point), shut down before returning; a script calling it so
    must do so under ``if __name__ == "__main__":``, as for any spawned pool. An executor passed
    in is left running. A point releases the GIL while it runs, so a
    :class:`~concurrent.futures.ThreadPoolExecutor` runs points in parallel too.

    Every point runs each controller from the identical plant state for twice the oracle's time
    plus 1 s of plant time. Returns a :class:`SweepTable` in the grid's canonical order, the same
    rows, bit for bit, whichever executor ran it, and ``.to_csv()`` the same bytes as
    ``armctl sweep``'s CSV.

    Raises :class:`SweepError` (an :class:`armctl.Error`) for a bad grid, ``.setting`` naming the
    setting (``"payloads"``, ``"media"``, …), before anything is submitted.
    """
    g = _grid(grid)
    if not isinstance(g.arm, str):
        raise _error("arm", f"{g.arm!r} is not a name")
    start = PAPER_START if g.start is None else g.start
    seed = _numbers("seed", g.seed, int)
    if len(seed) != 1 or not 0 <= seed[0] < 2**64:
        raise _error("seed", f"{g.seed!r}: give one integer in [0, 2**64)")
    sets = _numbers("sets", g.sets, int)
    if any(n < 1 for n in sets):
        raise _error("sets", f"{min(sets)} moves per set: give at least one")
    points = _native.sweep_plan(
        g.arm,
        _numbers("start", start, float),
        sets,
        _numbers("payloads", g.payloads, float),
        _names("media", g.media),
        _numbers("noise", g.noise, float),
        _names("controllers", g.controllers),
        seed[0],
    )
    own = executor is None
    pool: concurrent.futures.Executor = executor if executor is not None else concurrent.futures.ProcessPoolExecutor(
        max_workers=max(1, min(len(points), _cores())), mp_context=multiprocessing.get_context("spawn")
    )
    try:
        futures = [pool.submit(_run_point, p) for p in points]
        results = [f.result() for f in futures]
    finally:
        if own:
            pool.shutdown(cancel_futures=True)
    rows: list[dict[str, Any]] = []
    lines: list[str] = []
    skipped: list[dict[str, Any]] = []
    for p, (r, ls, why) in zip(points, results):
        rows.extend(r)
        lines.extend(ls)
        if why is not None:
            skipped.append({"set": p[3], "lambda": p[4], "medium": p[5], "noise": p[6], "reason": why})
    return SweepTable(rows, lines, skipped)
