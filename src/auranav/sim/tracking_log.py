"""The tracking log, like the Teleworkbench's: every robot's pose at a fixed rate, CSV or JSONL.

Rows: ``time_s, robot, x_m, y_m, heading_rad`` in the map frame, fixed decimal formatting (time
in ms resolution, positions in um, heading in urad) so one seed gives one file byte for byte. The
file is written under a temporary name and moved into place on :meth:`TrackingLog.close`; if the
writer is closed after an error (``with`` block raising), the partial file is removed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.files import KeptOnSuccess

LogFormat = Literal["csv", "jsonl"]
CSV_HEADER = "time_s,robot,x_m,y_m,heading_rad\n"


class TrackingLog(KeptOnSuccess):
    """Write tracking samples to a CSV or JSONL file.

    Parameters
    ----------
    path : str or Path
        Output file; its folder must exist.
    fmt : {"csv", "jsonl"} or None
        File format; None takes it from the suffix (``.csv``, ``.jsonl``).
    """

    def __init__(self, path: str | os.PathLike[str], fmt: LogFormat | None = None) -> None:
        self.path = Path(path)
        if fmt is None:
            suffix = self.path.suffix.lower()
            if suffix not in (".csv", ".jsonl"):
                raise InputError(
                    f"tracking log {self.path}: format must be csv or jsonl, "
                    f"give fmt= or a .csv/.jsonl name (got suffix {suffix!r})"
                )
            fmt = "csv" if suffix == ".csv" else "jsonl"
        if fmt not in ("csv", "jsonl"):
            raise InputError(f"tracking log format must be 'csv' or 'jsonl', got {fmt!r}")
        if not self.path.parent.is_dir():
            raise InputError(f"tracking log {self.path}: folder {self.path.parent} does not exist")
        self.fmt: LogFormat = fmt
        self._tmp = self.path.with_name(self.path.name + ".part")
        self._file = open(self._tmp, "w", encoding="utf-8", newline="\n")  # noqa: SIM115
        if fmt == "csv":
            self._file.write(CSV_HEADER)
        self.rows = 0

    def append(self, time_s: float, names: Sequence[str], poses: NDArray[np.float64]) -> None:
        """Write one sample of every robot.

        Parameters
        ----------
        time_s : float
            Simulated time of the sample, seconds.
        names : sequence of str
            Robot names, one per row of ``poses``.
        poses : (N, 3) float64 array
            (x_m, y_m, heading_rad) in the map frame.
        """
        lines = []
        for name, (x, y, th) in zip(names, poses.tolist(), strict=True):
            if self.fmt == "csv":
                lines.append(f"{time_s:.3f},{name},{x:.6f},{y:.6f},{th:.6f}\n")
            else:
                lines.append(
                    f'{{"time_s": {time_s:.3f}, "robot": {json.dumps(name)}, '
                    f'"x_m": {x:.6f}, "y_m": {y:.6f}, "heading_rad": {th:.6f}}}\n'
                )
        self._file.write("".join(lines))
        self.rows += len(lines)

    def close(self) -> None:
        """Finish the file and move it to ``path``."""
        if not self._file.closed:
            self._file.close()
            os.replace(self._tmp, self.path)

    def discard(self) -> None:
        """Close and delete the partial file (``path`` is left untouched)."""
        if not self._file.closed:
            self._file.close()
        self._tmp.unlink(missing_ok=True)
