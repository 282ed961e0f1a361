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
