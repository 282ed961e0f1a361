"""When a periodic sample is due on the simulated step grid."""

from __future__ import annotations


class RateSchedule:
    """Decide at which steps a ``rate_hz`` sample falls due (the first step at or after k/rate).

    Parameters
    ----------
    rate_hz : float
        Sample rate, at most one sample per step.
    step_s : float
        Simulated step length, in seconds.
    """

    def __init__(self, rate_hz: float, step_s: float) -> None:
        self._steps_per_sample = 1.0 / (rate_hz * step_s)
        self._next_sample = 0

    def reset(self) -> None:
        """Start again: the next sample is due at step 0."""
        self._next_sample = 0

    def due(self, step_index: int) -> bool:
        """Return whether a sample is due at ``step_index``; a True answer consumes it.

        Parameters
        ----------
        step_index : int
            Index of the step (0 at reset), non-decreasing between calls.

        Returns
        -------
        bool
        """
        if step_index + 1e-9 < self._next_sample * self._steps_per_sample:
            return False
        while step_index + 1e-9 >= self._next_sample * self._steps_per_sample:
            self._next_sample += 1
        return True
