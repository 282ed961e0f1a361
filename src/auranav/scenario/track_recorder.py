"""Keep the simulator's tracking log in memory (and optionally write it to a file as well)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from auranav.scenario.metrics import Track
from auranav.sim.tracking_log import TrackingLog


class TrackRecorder:
    """A tracking-log sink for :class:`~auranav.sim.simulator.AmiroSim` that keeps every sample.

    Parameters
    ----------
    file_log : TrackingLog or None
        Also write every sample to this file (the caller closes it).
    """

    def __init__(self, file_log: TrackingLog | None = None) -> None:
        self.file_log = file_log
        self.names: tuple[str, ...] = ()
        self._times: list[float] = []
        self._poses: list[NDArray[np.float64]] = []

    def append(self, time_s: float, names: Sequence[str], poses: NDArray[np.float64]) -> None:
        """Store one sample of every robot (the simulator calls this at the tracking rate).

        Parameters
        ----------
        time_s : float
            Simulated time, seconds.
        names : sequence of str
            Robot names, one per row of ``poses``.
        poses : (N, 3) float64 array
            (x_m, y_m, heading_rad) in the map frame.
        """
        if not self.names:
            self.names = tuple(names)
        self._times.append(float(time_s))
        self._poses.append(np.array(poses, dtype=np.float64))
        if self.file_log is not None:
            self.file_log.append(time_s, names, poses)

    @property
    def samples(self) -> int:
        """Samples stored so far."""
        return len(self._times)

    def tracks(self, time_offset_s: float = 0.0) -> list[Track]:
        """Return one :class:`Track` per robot.

        Parameters
        ----------
        time_offset_s : float
            Added to every time (the bus time at which the simulator started).

        Returns
        -------
        list of Track
            In the simulator's robot order.
        """
        if not self._times:
            return [Track(n, np.zeros(0), np.zeros((0, 3))) for n in self.names]
        times = np.asarray(self._times) + time_offset_s
        poses = np.stack(self._poses)  # (T, N, 3)
        return [Track(n, times, poses[:, i, :]) for i, n in enumerate(self.names)]
