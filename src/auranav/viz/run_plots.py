"""Plots of a fleet run as PNG: cross-track error, speed, an order Gantt chart, throughput.

Arrays in, files out (matplotlib's object API on the Agg canvas: no pyplot, no global figure
state). Each file is written whole or not at all (:func:`auranav.files.atomic_write`).

* ``cross_track.png``: cross-track error over time, mm, one line per robot (gaps where the
  robot drives no leg or stands still);
* ``speed.png``: forward speed over time, m/s, one line per robot;
* ``orders.png``: a Gantt chart, robot by time: bars coloured by plan state, traffic holds
  (hatched orange) and queue waits (hatched red) on top, every order as an outlined span from
  start to end with its id and station (a failed one in red with an x);
* ``throughput.png``: orders done over time (cumulative, succeeded and failed) and the rate of
  succeeded orders per minute over a sliding window.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from auranav.errors import InputError
from auranav.files import atomic_write
from auranav.viz.video import ROBOT_COLOURS

PLOT_FILES = ("cross_track.png", "speed.png", "orders.png", "throughput.png")
"""The files :func:`write_run_plots` writes."""

STATE_COLOURS: dict[str, str] = {
    "idle": "#d9d9d9",
    "navigate_to_gateway": "#9ecae1",
    "navigate_to_descent": "#3182bd",
    "navigate_to_goal": "#31a354",
    "done": "#bdbdbd",
    "error": "#e6550d",
}
"""Colour of each plan state in the Gantt chart (others: light purple)."""
OTHER_STATE_COLOUR = "#dadaeb"
QUEUE_HOLD = "queue"
"""The hold text of a wait-for-obstacle queue (every other hold is the traffic manager's)."""
THROUGHPUT_WINDOW_S = 60.0
"""Sliding window of the throughput rate, seconds."""


@dataclass(frozen=True)
class RobotSeries:
    """What one robot did over a run, sampled at the recorder's frames.

    Parameters
    ----------
    name : str
        Robot name.
    time_s : (T,) float64 array
        Sample times, seconds, increasing.
    xte_m : (T,) float64 array
        Cross-track error, metres (NaN where no leg is driven or the robot stands).
    speed_mps : (T,) float64 array
        Forward speed, m/s (NaN where unknown).
    states : sequence of str
        Plan state id at each sample ("" before the first).
    holds : sequence of str
        Hold at each sample ("" while driving).
    """

    name: str
    time_s: np.ndarray
    xte_m: np.ndarray
    speed_mps: np.ndarray
    states: Sequence[str]
    holds: Sequence[str]


@dataclass(frozen=True)
class OrderSpan:
    """One order, for the Gantt chart and the throughput.

    Parameters
    ----------
    order_id : int
        Order number.
    robot : str
        Robot name.
    station : str
        Target station as given.
    status : str
        ``queued``, ``running``, ``succeeded`` or ``failed``.
    started_s, ended_s : float
        Times, seconds (NaN for what has not happened).
    """

    order_id: int
    robot: str
    station: str
    status: str
    started_s: float
    ended_s: float


def _colour(i: int) -> tuple[float, float, float]:
    r, g, b = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
    return (r / 255, g / 255, b / 255)


def _figure(width_in: float, height_in: float) -> Figure:
    figure = Figure(figsize=(width_in, height_in), dpi=100, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Figure, path: Path) -> Path:
    return atomic_write(path, lambda tmp: figure.savefig(tmp, format="png"))


def _runs(values: Sequence[str]) -> list[tuple[int, int, str]]:
    """Return (first, last + 1, value) of every run of equal values."""
    out: list[tuple[int, int, str]] = []
    start = 0
    for i in range(1, len(values) + 1):
        if i == len(values) or values[i] != values[start]:
            out.append((start, i, values[start]))
            start = i
    return out


def plot_cross_track(series: Sequence[RobotSeries], path: Path, title: str = "") -> Path:
    """Write the cross-track error of every robot over time.

    Parameters
    ----------
    series : sequence of RobotSeries
        The robots.
    path : Path
        Output PNG.
    title : str
        Figure title.

    Returns
    -------
    Path
    """
    figure = _figure(9, 4)
    axes = figure.add_subplot()
    for i, robot in enumerate(series):
        axes.plot(robot.time_s, 1000 * robot.xte_m, lw=0.9, color=_colour(i), label=robot.name)
    axes.set_xlabel("time (s)")
    axes.set_ylabel("cross-track error (mm)")
    axes.set_title(f"{title}: cross-track error" if title else "cross-track error")
    axes.set_ylim(bottom=0)
    axes.grid(alpha=0.3)
    if series:
        axes.legend(loc="upper right", fontsize="small")
    return _save(figure, path)


def plot_speed(series: Sequence[RobotSeries], path: Path, title: str = "") -> Path:
    """Write the forward speed of every robot over time.

    Parameters
    ----------
    series : sequence of RobotSeries
        The robots.
    path : Path
        Output PNG.
    title : str
        Figure title.

    Returns
    -------
    Path
    """
    figure = _figure(9, 4)
    axes = figure.add_subplot()
    for i, robot in enumerate(series):
        axes.plot(robot.time_s, robot.speed_mps, lw=0.9, color=_colour(i), label=robot.name)
    axes.set_xlabel("time (s)")
    axes.set_ylabel("speed (m/s)")
    axes.set_title(f"{title}: speed" if title else "speed")
    axes.grid(alpha=0.3)
    if series:
        axes.legend(loc="upper right", fontsize="small")
    return _save(figure, path)


def plot_order_gantt(
    series: Sequence[RobotSeries],
    orders: Sequence[OrderSpan],
    end_s: float,
    path: Path,
    title: str = "",
) -> Path:
    """Write the Gantt chart: robot by time, plan states, holds, queues and orders.

    Parameters
    ----------
    series : sequence of RobotSeries
        The robots (one row each, top to bottom in this order).
    orders : sequence of OrderSpan
        The orders.
    end_s : float
        End of the run, seconds (an order still open then is drawn up to it).
    path : Path
        Output PNG.
    title : str
        Figure title.

    Returns
    -------
    Path
    """
    figure = _figure(11, 1.2 + 0.6 * max(1, len(series)))
    axes = figure.add_subplot()
    rows = {robot.name: len(series) - 1 - i for i, robot in enumerate(series)}
    seen_states: dict[str, str] = {}
    for robot in series:
        y = rows[robot.name]
        t = robot.time_s
        if t.size == 0:
            continue
        ends = np.append(t[1:], t[-1])
        for first, last, state in _runs(list(robot.states)):
            if not state:
                continue
            colour = STATE_COLOURS.get(state, OTHER_STATE_COLOUR)
            seen_states.setdefault(state, colour)
            axes.broken_barh([(t[first], ends[last - 1] - t[first])], (y - 0.3, 0.6), color=colour)
        for first, last, hold in _runs(list(robot.holds)):
            if not hold:
                continue
            queue = hold == QUEUE_HOLD
            axes.broken_barh(
                [(t[first], ends[last - 1] - t[first])],
                (y + 0.12, 0.18),
                facecolor="none",
                edgecolor="#d62728" if queue else "#ff7f0e",
                hatch="////" if queue else "\\\\\\\\",
                linewidth=0.0,
            )
    for order in orders:
        if order.robot not in rows or not math.isfinite(order.started_s):
            continue
        y = rows[order.robot]
        end = order.ended_s if math.isfinite(order.ended_s) else end_s
        failed = order.status == "failed"
        edge = "#d62728" if failed else "#222222"
        axes.broken_barh(
            [(order.started_s, max(0.0, end - order.started_s))],
            (y - 0.34, 0.68),
            facecolor="none",
            edgecolor=edge,
            linewidth=1.2,
        )
        axes.text(
            order.started_s + 0.5,
            y - 0.27,
            f"#{order.order_id} {order.station}",
            fontsize=7,
            va="bottom",
            color=edge,
            clip_on=True,
        )
        if failed:
            axes.plot([end], [y], marker="x", color="#d62728", markersize=9, mew=2)
    axes.set_yticks(list(rows.values()), list(rows.keys()))
    axes.set_ylim(-0.6, len(series) - 0.4)
    axes.set_xlabel("time (s)")
    axes.set_title(f"{title}: orders and plan states" if title else "orders and plan states")
    handles = [Patch(color=c, label=s) for s, c in seen_states.items()]
    handles += [
        Patch(facecolor="none", edgecolor="#ff7f0e", hatch="\\\\\\\\", label="traffic hold"),
        Patch(facecolor="none", edgecolor="#d62728", hatch="////", label="queue"),
        Patch(facecolor="none", edgecolor="#222222", label="order"),
    ]
    axes.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=5,
                fontsize="small", frameon=False)  # fmt: skip
    axes.grid(axis="x", alpha=0.3)
    return _save(figure, path)


def plot_throughput(orders: Sequence[OrderSpan], end_s: float, path: Path, title: str = "") -> Path:
    """Write the fleet's throughput: orders done over time and succeeded orders per minute.

    Parameters
    ----------
    orders : sequence of OrderSpan
        The orders.
    end_s : float
        End of the run, seconds.
    path : Path
        Output PNG.
    title : str
        Figure title.

    Returns
    -------
    Path
    """
    figure = _figure(9, 4)
    axes = figure.add_subplot()
    for status, colour in (("succeeded", "#31a354"), ("failed", "#d62728")):
        ends = np.sort(
            [o.ended_s for o in orders if o.status == status and math.isfinite(o.ended_s)]
        )
        steps_t = np.concatenate([[0.0], ends, [max(end_s, ends[-1] if ends.size else 0.0)]])
        steps_n = np.concatenate([[0], np.arange(1, ends.size + 1), [ends.size]])
        axes.step(steps_t, steps_n, where="post", color=colour, label=f"{status} (total)")
    axes.set_xlabel("time (s)")
    axes.set_ylabel("orders done")
    axes.set_ylim(bottom=0)
    rate_axes = axes.twinx()
    done = np.sort([o.ended_s for o in orders if o.status == "succeeded"])
    grid = np.linspace(0.0, max(end_s, 1e-9), 200)
    window = min(THROUGHPUT_WINDOW_S, max(end_s, 1e-9))
    counts = np.searchsorted(done, grid, side="right") - np.searchsorted(
        done, grid - window, side="right"
    )
    rate_axes.plot(grid, counts * 60.0 / window, color="#3182bd", lw=1.0, ls="--",
                   label=f"succeeded per minute ({window:g} s window)")  # fmt: skip
    rate_axes.set_ylabel("orders per minute")
    rate_axes.set_ylim(bottom=0)
    lines = axes.get_legend_handles_labels()
    more = rate_axes.get_legend_handles_labels()
    axes.legend(lines[0] + more[0], lines[1] + more[1], loc="upper left", fontsize="small")
    axes.set_title(f"{title}: throughput" if title else "throughput")
    axes.grid(alpha=0.3)
    return _save(figure, path)


def write_run_plots(
    folder: str | os.PathLike[str],
    series: Sequence[RobotSeries],
    orders: Sequence[OrderSpan],
    end_s: float,
    *,
    title: str = "",
) -> list[Path]:
    """Write every plot of :data:`PLOT_FILES` into ``folder``.

    Parameters
    ----------
    folder : str or path-like
        An existing folder.
    series : sequence of RobotSeries
        The robots.
    orders : sequence of OrderSpan
        The orders.
    end_s : float
        End of the run, seconds.
    title : str
        Prefix of every figure title (the scenario name).

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(folder)
    if not out.is_dir():
        raise InputError(f"plots folder {out} does not exist")
    names = dict(zip(("xte", "speed", "gantt", "throughput"), PLOT_FILES, strict=True))
    return [
        plot_cross_track(series, out / names["xte"], title),
        plot_speed(series, out / names["speed"], title),
        plot_order_gantt(series, orders, end_s, out / names["gantt"], title),
        plot_throughput(orders, end_s, out / names["throughput"], title),
    ]
