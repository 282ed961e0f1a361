"""Keep the simulator's tracking log, in memory or streamed to disk (and optionally to a file).

Samples are gathered in chunks of :data:`CHUNK_SAMPLES`. A full chunk becomes one float64
array in memory, or, with ``spill_dir``, is appended to two raw files there (times and poses),
so a long run's memory does not grow with its length while it runs. :meth:`TrackRecorder.tracks`
maps the files (``numpy.memmap``) and joins them with the samples still in memory, which reads
the whole log once, at the end of the run, for the figures. Either way the tracks are the same
float64 values in the same order.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.scenario.metrics import Track
from auranav.sim.tracking_log import TrackingLog

CHUNK_SAMPLES = 1024
"""Samples gathered before they are packed into one array (or written to the spill files)."""


class TrackRecorder:
    """A tracking-log sink for :class:`~auranav.sim.simulator.AmiroSim` that keeps every sample.

    Parameters
    ----------
    file_log : TrackingLog or None
        Also write every sample to this file (the caller closes it).
    spill_dir : Path or None
        Stream full chunks to ``times.f64`` and ``poses.f64`` in this existing folder instead
        of keeping them in memory (the folder must outlive the tracks returned).
    """

    def __init__(self, file_log: TrackingLog | None = None, spill_dir: Path | None = None) -> None:
        if spill_dir is not None and not spill_dir.is_dir():
            raise InputError(f"track spill folder {spill_dir} is not a folder")
        self.file_log = file_log
        self.spill_dir = spill_dir
        self.names: tuple[str, ...] = ()
        self._chunk_times: list[float] = []
        self._chunk_poses: list[NDArray[np.float64]] = []
        self._times: list[NDArray[np.float64]] = []  # full chunks kept in memory
        self._poses: list[NDArray[np.float64]] = []
        self._spilled = 0  # samples written to the spill files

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
        self._chunk_times.append(float(time_s))
        self._chunk_poses.append(np.array(poses, dtype=np.float64))
        if len(self._chunk_times) >= CHUNK_SAMPLES:
            self._pack()
        if self.file_log is not None:
            self.file_log.append(time_s, names, poses)

    def _pack(self) -> None:
        """Turn the gathered samples into one chunk (in memory or on disk)."""
        times = np.asarray(self._chunk_times, dtype=np.float64)
        poses = np.stack(self._chunk_poses)  # (k, N, 3)
        self._chunk_times, self._chunk_poses = [], []
        if self.spill_dir is None:
            self._times.append(times)
            self._poses.append(poses)
            return
        with (self.spill_dir / "times.f64").open("ab") as out:
            out.write(times.tobytes())
        with (self.spill_dir / "poses.f64").open("ab") as out:
            out.write(poses.tobytes())
        self._spilled += times.size

    @property
    def samples(self) -> int:
        """Samples stored so far."""
        return self._spilled + sum(chunk.size for chunk in self._times) + len(self._chunk_times)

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
        n = len(self.names)
        times = list(self._times)
        poses = list(self._poses)
        if self._spilled:
            assert self.spill_dir is not None
            times.insert(0, np.memmap(self.spill_dir / "times.f64", np.float64, "r"))
            mapped = np.memmap(self.spill_dir / "poses.f64", np.float64, "r")
            poses.insert(0, mapped.reshape(self._spilled, n, 3))
        if self._chunk_times:
            times.append(np.asarray(self._chunk_times, dtype=np.float64))
            poses.append(np.stack(self._chunk_poses))
        if not times:
            return [Track(name, np.zeros(0), np.zeros((0, 3))) for name in self.names]
        all_times = np.concatenate(times) + time_offset_s
        all_poses = np.concatenate(poses)  # (T, N, 3)
        return [Track(name, all_times, all_poses[:, i, :]) for i, name in enumerate(self.names)]
