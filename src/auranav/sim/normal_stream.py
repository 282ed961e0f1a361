"""Standard normal draws in the generator's order, drawn in chunks (one numpy call per chunk)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

CHUNK = 4096
"""Draws per refill."""


class NormalStream:
    """Hand out the standard normal draws of one generator, in order, from a buffer.

    ``take(k)`` returns exactly the values ``rng.standard_normal(k)`` would have returned at
    that point of the sequence (the generator fills its output one draw after the other, so
    one large draw is the concatenation of the small ones), at the cost of a slice instead of
    a call into the generator. Every draw of the simulator goes through one stream, so a
    seed gives the same run as drawing directly.

    Parameters
    ----------
    rng : numpy.random.Generator
        The generator; nothing else may draw from it while the stream is in use.
    chunk : int
        Draws per refill.
    """

    def __init__(self, rng: np.random.Generator, chunk: int = CHUNK) -> None:
        self.rng = rng
        self._chunk = chunk
        self._buffer: NDArray[np.float64] = np.empty(0)
        self._next = 0

    def take(self, count: int) -> NDArray[np.float64]:
        """Return the next ``count`` draws (a read-only view; do not keep it across calls).

        Parameters
        ----------
        count : int
            Number of draws, >= 0.

        Returns
        -------
        (count,) float64 array
        """
        start = self._next
        end = start + count
        if end > self._buffer.shape[0]:
            rest = self._buffer[start:]
            fresh = self.rng.standard_normal(max(self._chunk, count))
            self._buffer = np.concatenate([rest, fresh]) if rest.shape[0] else fresh
            self._buffer.flags.writeable = False
            start, end = 0, count
        self._next = end
        return self._buffer[start:end]
