"""Figures of a run, for notebooks: the same pictures ``armctl demo`` draws, from a :class:`Log`.

matplotlib is an optional dependency: ``pip install matplotlib``. Nothing here is imported by
``import armctl`` until :func:`plot` is called.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterable, Literal

if TYPE_CHECKING:  # for the annotations only: matplotlib stays optional
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from armctl._native import Log
    from armctl._results import Event


def _events(log: Log, kind: str) -> list[Event]:
    return [e for e in log.events if e.kind == kind]


def _value(v: float | None) -> float:
    """A field the event's kind always has (an alarm's `limit`, a hover's `duration`)."""
    assert v is not None
    return v


def _marks(ax: Axes, log: Log) -> None:
    """Alarms (black), hovers (orange spans) and the new plans taking over (purple)."""
    alarm_named = hover_named = plan_named = False
    for e in _events(log, "alarm"):
        ax.axvline(e.t, color="k", lw=1, label=None if alarm_named else f"alarm (joint {e.joint})")
        alarm_named = True
    for e in _events(log, "hover"):
        ax.axvspan(e.t, e.t + _value(e.duration), color="orange", alpha=0.25, lw=0, label=None if hover_named else "hover while replanning")
        hover_named = True
    for e in _events(log, "replan"):
        # the new plan takes over after the hover, if there was one at that instant
        hover = [_value(h.duration) for h in _events(log, "hover") if h.t == e.t]
        t = e.t + (hover[0] if hover else 0.0)
        ax.axvline(t, color="purple", lw=1, label=None if plan_named else "new plan takes over")
        plan_named = True


def plot(
    log: Log,
    joints: Iterable[int] | None = None,
    kind: Literal["overview", "velocity", "error"] = "overview",
    figsize: tuple[float, float] | None = None,
) -> Figure:
    """Draw `log` (from :func:`armctl.simulate`) with matplotlib and return the ``Figure``.

    kind: ``"overview"`` (positions, velocities, integrated errors and commands of `joints`, the
    alarms, hovers and replans marked: the story of the run at a glance), ``"velocity"`` or
    ``"error"`` (one panel per joint, as the paper's Figures 1–4). joints: indices (default: the
    joints that move, at most three). Units: time in s, positions in rad, velocities in rad/s,
    integrated errors in mrad, torques in N·m. Every panel is titled, its axes labelled, with a
    legend; the time axis ends where the data ends.
    """
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("armctl.plot needs matplotlib: pip install matplotlib") from e
    import numpy as np

    t = log.time
    if len(t) == 0:
        raise ValueError("the log has no ticks")
    ref = log.planned_position
    if joints is None:
        moving = [j for j in range(log.dof) if np.ptp(ref[:, j]) > 1e-6]
        joints = (moving or [0])[:3]
    joints = list(joints)
    for j in joints:
        if not 0 <= j < log.dof:
            raise ValueError(f"joint {j}: the log has joints 0 to {log.dof - 1}")
    span = (float(t[0]), float(t[-1]))

    def finish(ax: Axes, title: str, ylabel: str) -> None:
        ax.set_title(title)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        ax.set_xlim(*span)
        _marks(ax, log)
        ax.legend(loc="best", fontsize="small")
        ax.grid(alpha=0.3)

    if kind == "overview":
        fig, axes = plt.subplots(2, 2, figsize=figsize or (13, 7), constrained_layout=True)
        (pos, vel), (err, cmd) = axes
        for k, j in enumerate(joints):
            c = f"C{k}"
            pos.plot(t, log.motor_position[:, j], color=c, label=f"joint {j}")
            pos.plot(t, ref[:, j], color=c, ls="--", lw=1)
            vel.plot(t, log.motor_velocity[:, j], color=c, lw=0.8, label=f"joint {j}")
            vel.plot(t, log.planned_velocity[:, j], color=c, ls="--", lw=1)
            err.plot(t, 1e3 * log.integrated_error[:, j], color=c, label=f"joint {j}")
            kernel = np.ones(10) / 10
            cmd.plot(t, np.convolve(log.command[:, j], kernel, mode="same"), color=c, label=f"joint {j}")
        alarms = _events(log, "alarm")
        if alarms:
            err.axhline(1e3 * _value(alarms[0].limit), color="k", ls=":", lw=1, label="alarm limit")
        finish(pos, "positions: planned (dashed) and true", "position (rad)")
        finish(vel, "velocities: planned (dashed) and true", "velocity (rad/s)")
        finish(err, "integrated error: what sounds the alarm", "integrated error (mrad)")
        finish(cmd, "torque commands, 10 ms means", "torque (N·m)")
        fig.suptitle(f"{len(alarms)} alarm(s), {len(_events(log, 'replan'))} replan(s)")
        return fig
    if kind in ("velocity", "error"):
        fig, axes = plt.subplots(len(joints), 1, figsize=figsize or (10, 3.2 * len(joints)), squeeze=False, constrained_layout=True)
        for ax, j in zip(axes[:, 0], joints):
            if kind == "velocity":
                ax.plot(t, log.measured_velocity[:, j], ".", ms=1.5, color="0.5", label="measured (tachometer)")
                ax.plot(t, log.motor_velocity[:, j], lw=1, label="true drive-shaft velocity")
                ax.plot(t, log.planned_velocity[:, j], "r--", lw=1.5, label="planned")
                finish(ax, f"velocity of joint {j}", "velocity (rad/s)")
            else:
                ax.plot(t, log.integrated_error[:, j], label="integrated error (plan − encoder)")
                for a in _events(log, "alarm")[:1]:
                    ax.axhline(_value(a.limit), color="k", ls=":", lw=1, label="alarm limit")
                    ax.axhline(-_value(a.limit), color="k", ls=":", lw=1)
                finish(ax, f"cumulative error of joint {j}", "integrated error (rad)")
        return fig
    raise ValueError(f'kind must be "overview", "velocity" or "error", not {kind!r}')
