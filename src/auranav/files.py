"""Files written whole or not at all: through a temporary file in the same folder, then renamed.

A failure (or a kill) never leaves a partial file under the target name: readers see the old
file or the complete new one. :func:`atomic_write` writes a file in one call;
:class:`KeptOnSuccess` is the ``with`` protocol of writers that stream a file over a run.
"""

from __future__ import annotations

import os
import tempfile
from abc import ABC, abstractmethod
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Self

from auranav.errors import InputError


def atomic_write(target: str | os.PathLike[str], write: Callable[[Path], None]) -> Path:
    """Write a file through a temporary file in the same folder, then rename it into place.

    Parameters
    ----------
    target : str or path-like
        Final file name; its folder must exist.
    write : callable
        Called with the temporary path (same suffix as ``target``); must create that file.

    Returns
    -------
    Path
        ``target``.

    Raises
    ------
    InputError
        The folder does not exist or cannot be written.
    """
    out = Path(target)
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"output folder does not exist: {folder}")
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{out.name}.", suffix=out.suffix, dir=folder)
    except OSError as error:
        raise InputError(f"cannot write to {folder}: {error.strerror}") from error
    os.close(fd)
    tmp = Path(tmp_name)
    _set_default_mode(tmp)
    try:
        write(tmp)
        os.replace(tmp, out)
    except OSError as error:
        raise InputError(f"cannot write {out}: {error.strerror or error}") from error
    finally:
        if tmp.exists():
            tmp.unlink()
    return out


def _set_default_mode(path: Path) -> None:
    """Give a temporary file the mode a plain ``open()`` would (``0o666`` less the umask).

    ``mkstemp`` creates files readable by their owner only; the files we write (pictures,
    presets, logs) are ordinary outputs.
    """
    os.chmod(path, 0o666 & ~_umask())


def _umask() -> int:
    """Return the process's umask without changing it (Linux: ``/proc``; else ``0o022``)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    return 0o022


class KeptOnSuccess(ABC):
    """A writer of one file for a ``with`` block: kept if the block ends, discarded if it raises.

    Subclasses write :meth:`close` (finish the file, move it into place) and :meth:`discard`
    (delete the partial file, leave the target untouched).
    """

    @abstractmethod
    def close(self) -> None:
        """Finish the file and move it into place."""

    @abstractmethod
    def discard(self) -> None:
        """Delete the partial file; the target is left untouched."""

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.discard()
