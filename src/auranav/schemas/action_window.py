"""move-robot's buffer: the last motor action of each sender inside a time window."""

from __future__ import annotations

from typing import NamedTuple


class BufferedAction(NamedTuple):
    """One sender's latest motor action as move-robot keeps it (an immutable named tuple).

    Parameters
    ----------
    x_mps, y_mps : float
        The desired velocity, world frame, in m/s.
    interrupt : bool
        True for an interrupt (stop the robot).
    stamp_s : float
        Bus time of arrival, in seconds.
    """

    x_mps: float
    y_mps: float
    interrupt: bool
    stamp_s: float


class WindowSum(NamedTuple):
    """What the window holds at one instant (immutable).

    Parameters
    ----------
    x_mps, y_mps : float
        Sum of the counted common actions, world frame, in m/s (0 when interrupted).
    interrupted_by : tuple of str
        Senders whose latest action is an interrupt (empty: drive normally).
    senders : tuple of str
        Senders whose common actions were summed.
    """

    x_mps: float
    y_mps: float
    interrupted_by: tuple[str, ...]
    senders: tuple[str, ...]

    @property
    def empty(self) -> bool:
        """True when nothing drives the robot (no counted action, no interrupt)."""
        return not self.senders and not self.interrupted_by


class ActionWindow:
    """Keep the last motor action per sender; sum those no older than ``window_s``.

    An interrupt latches: it stops the robot until the same sender sends a common action
    again, or until :meth:`clear` (move-robot re-started), however old it is.

    Parameters
    ----------
    window_s : float
        Largest age of a counted common action, in seconds.
    """

    def __init__(self, window_s: float) -> None:
        if not window_s > 0:
            raise ValueError(f"window must be a positive number of seconds, got {window_s}")
        self.window_s = window_s
        self._last: dict[str, BufferedAction] = {}
        self._order: tuple[str, ...] = ()
        """The senders in ``_last``, sorted (the order of the sums)."""

    def add(self, sender: str, action: BufferedAction) -> None:
        """Store ``action`` as the latest one of ``sender`` (an older stamp is ignored).

        Parameters
        ----------
        sender : str
            The schema that sent it.
        action : BufferedAction
            The action and its arrival time.
        """
        previous = self._last.get(sender)
        if previous is None:
            self._order = tuple(sorted((*self._last, sender)))
        elif action.stamp_s < previous.stamp_s:
            return
        self._last[sender] = action

    def clear(self) -> None:
        """Forget every stored action, latched interrupts included."""
        self._last.clear()
        self._order = ()

    def compose(self, now_s: float) -> WindowSum:
        """Return the sum of the window at bus time ``now_s``.

        Parameters
        ----------
        now_s : float
            Current bus time, in seconds.

        Returns
        -------
        WindowSum
        """
        last = self._last
        limit_s = self.window_s + 1e-12
        interrupted: list[str] = []
        counted: list[str] = []
        x = y = 0.0
        for sender in self._order:  # one pass in sender order (the order of the sums)
            action = last[sender]
            if action.interrupt:
                interrupted.append(sender)
            elif now_s - action.stamp_s <= limit_s:
                counted.append(sender)
                x += action.x_mps
                y += action.y_mps
        if interrupted:
            return WindowSum(0.0, 0.0, tuple(interrupted), tuple(counted))
        return WindowSum(x, y, (), tuple(counted))
