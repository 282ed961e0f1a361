"""A recording output that writes the run's plots (:mod:`auranav.viz.run_plots`) on close.

It keeps, per frame, every robot's pose, speed, plan state, hold and leg key, and the last
order table; on :meth:`PlotOutput.close` it measures the cross-track error of every sample
against the centre line of the leg then driven (samples slower than the metrics' moving speed
are left out, as in the summary) and writes the PNGs into the folder. Used by
``auranav run --plots DIR`` (true poses at the recorder's 10 Hz) and by any recorder of a
distributed fleet (tracking fixes).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from auranav.errors import InputError
from auranav.planning.messages import OrderReport
from auranav.scenario.fleet_frame import FleetFrame
from auranav.scenario.metrics import MOVING_SPEED_MPS, polyline_distance
from auranav.scenario.recorder import LogEntry, RecordingOutput, RecordingScene
from auranav.viz.run_plots import OrderSpan, RobotSeries, write_run_plots


class _Samples:
    """The frames of one robot."""

    def __init__(self) -> None:
        self.time_s: list[float] = []
        self.xy: list[tuple[float, float]] = []
        self.speed_mps: list[float] = []
        self.states: list[str] = []
        self.holds: list[str] = []
        self.legs: list[str] = []


class PlotOutput(RecordingOutput):
    """Collect a run's frames and write its plots into a folder on close.

    Parameters
    ----------
    folder : str or path-like
        Where the PNGs go (created if missing, with its parents).
    """

    def __init__(self, folder: str | os.PathLike[str]) -> None:
        self.folder = Path(folder)
        self.files: list[Path] = []
        """The files written by :meth:`close`."""
        self._scene: RecordingScene | None = None
        self._robots: dict[str, _Samples] = {}
        self._orders: tuple[OrderReport, ...] = ()
        self._end_s = 0.0
        self._done = False

    def open(self, scene: RecordingScene) -> None:
        """Start collecting.

        Parameters
        ----------
        scene : RecordingScene
            The world and robots.
        """
        self._scene = scene
        self._robots = {name: _Samples() for name in scene.robots}

    def write_frame(self, frame: FleetFrame) -> None:
        """Keep the frame's samples.

        Parameters
        ----------
        frame : FleetFrame
            The fleet now.
        """
        self._end_s = frame.time_s
        self._orders = frame.orders
        for robot in frame.robots:
            samples = self._robots.setdefault(robot.name, _Samples())
            samples.time_s.append(frame.time_s)
            samples.xy.append((robot.x_m, robot.y_m))
            samples.speed_mps.append(robot.speed_mps)
            samples.states.append(robot.state)
            samples.holds.append(robot.hold)
            samples.legs.append(robot.plan.leg_key if robot.plan is not None else "")

    def write_log(self, entry: LogEntry) -> None:
        """Events are not plotted (the Gantt chart shows the states they describe).

        Parameters
        ----------
        entry : LogEntry
            The event.
        """

    def series(self) -> list[RobotSeries]:
        """Return what every robot did so far (cross-track error measured now).

        Returns
        -------
        list of RobotSeries
            In the scene's robot order.
        """
        return [self._series(name, s) for name, s in self._robots.items()]

    def _series(self, name: str, samples: _Samples) -> RobotSeries:
        scene = self._scene
        assert scene is not None
        time_s = np.asarray(samples.time_s, dtype=np.float64)
        xy = np.asarray(samples.xy, dtype=np.float64).reshape(-1, 2)
        speed = np.asarray(samples.speed_mps, dtype=np.float64)
        xte = np.full(time_s.shape, np.nan)
        legs = np.asarray(samples.legs, dtype=object)
        moving = np.nan_to_num(np.abs(speed), nan=0.0) >= MOVING_SPEED_MPS
        for key in set(samples.legs) - {""}:
            mask = (legs == key) & moving
            if mask.any():
                xte[mask] = polyline_distance(xy[mask], scene.leg_polyline(key))
        return RobotSeries(name, time_s, xte, speed, samples.states, samples.holds)

    def close(self) -> None:
        """Write the plots (nothing when nothing was recorded)."""
        if self._scene is None or self._done:
            return
        self._done = True
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InputError(
                f"cannot create plots folder {self.folder}: {error.strerror}"
            ) from None
        series = self.series()

        def time(value: float) -> float:
            return value if value >= 0 else math.nan

        orders = [
            OrderSpan(
                o.order_id, o.robot, o.station, o.status.value, time(o.started_s), time(o.ended_s)
            )
            for o in self._orders
        ]
        self.files = write_run_plots(
            self.folder, series, orders, self._end_s, title=self._scene.name
        )

    def discard(self) -> None:
        """Write nothing."""
        self._done = True
