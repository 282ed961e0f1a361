"""The exceptions auranav raises on purpose.

Every error a user can provoke derives from :class:`AuranavError` and carries a message that
names the problem (file, value, what was expected). The command line prints that message on one
line and exits 1; a :class:`UsageError` (a bad argument, an unknown station name) exits 2.
"""

from __future__ import annotations


class AuranavError(Exception):
    """Base of every error auranav raises deliberately; the message is meant for the user."""


class UsageError(AuranavError):
    """The command was called wrongly (bad option, unknown name): exit code 2."""


class InputError(AuranavError, ValueError):
    """A file or value handed to auranav is not what was expected."""


class PlacedInputError(InputError):
    """An :class:`InputError` about one place of a map (``world check --png`` marks it there).

    Parameters
    ----------
    message : str
        The one-line message (it names the place too).
    position_m : tuple of float
        Where, in the world frame, metres.
    label : str
        A short name of the problem for the picture, e.g. ``"X crossing"``.
    """

    def __init__(self, message: str, position_m: tuple[float, float], label: str) -> None:
        super().__init__(message)
        self.position_m = (float(position_m[0]), float(position_m[1]))
        self.label = label

    def prefixed(self, prefix: str) -> PlacedInputError:
        """Return the same error with ``prefix: `` before its message (e.g. the file name).

        Parameters
        ----------
        prefix : str
            What to put first.

        Returns
        -------
        PlacedInputError
        """
        return PlacedInputError(f"{prefix}: {self}", self.position_m, self.label)
