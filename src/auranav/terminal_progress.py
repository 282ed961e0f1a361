"""Progress bars for long commands: drawn on a terminal only, silent otherwise (tqdm, on stderr).

A bar is shown when it is wanted (not ``--json``) *and* stderr is a terminal; in a pipe, a log
file or CI nothing is written, so machine-read output stays clean. Two shapes:

* :func:`progress_bar`: a quantity that grows to a total (simulated seconds of a run, items);
* :class:`Stages`: named steps of a computation (``read``, ``mask``, ``along``...), one tick
  each, the current step's name shown beside the bar;
* :func:`tracked`: the items of a long loop (a benchmark's runs), one tick each; lines printed
  to stdout meanwhile appear above the bar instead of through it.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Collection, Iterable, Iterator, Sequence
from types import TracebackType
from typing import Any, Self, TypeVar

from tqdm import tqdm
from tqdm.contrib import DummyTqdmFile

T = TypeVar("T")

UNIT_FORMAT = "{desc} {percentage:3.0f}%|{bar}| {n:.1f}/{total:.0f} {unit} [{elapsed}]{postfix}"
"""Bar layout of a quantity with a unit (simulated seconds)."""


def terminal_wanted(wanted: bool = True) -> bool:
    """Return whether a bar should be drawn: ``wanted`` and stderr is a terminal.

    Parameters
    ----------
    wanted : bool
        False for ``--json`` and other machine-read output.

    Returns
    -------
    bool
    """
    return wanted and sys.stderr.isatty()


def progress_bar(total: float, *, label: str, unit: str = "", wanted: bool = True) -> tqdm[Any]:
    """Return a tqdm bar to ``total`` on stderr (disabled off a terminal or when not wanted).

    Parameters
    ----------
    total : float
        The value at 100 %.
    label : str
        Shown before the bar.
    unit : str
        Unit of the counts (``"s"`` for simulated seconds).
    wanted : bool
        False to stay silent whatever the terminal.

    Returns
    -------
    tqdm
        Use ``update(n)``/``n = value`` + ``refresh()``, and ``close()``.
    """
    return tqdm(
        total=total,
        desc=label,
        unit=unit or "it",
        file=sys.stderr,
        disable=not terminal_wanted(wanted),
        leave=False,
        dynamic_ncols=True,
        mininterval=0.25,
        bar_format=UNIT_FORMAT if unit else None,
    )


def tracked(
    items: Iterable[T], *, label: str, total: int | None = None, wanted: bool = True
) -> Iterator[T]:
    """Yield ``items``, drawing a bar of how many were done (on a terminal only).

    While the bar is drawn, lines printed to stdout go above it (through ``tqdm.write``);
    off a terminal nothing is redirected and nothing is drawn.

    Parameters
    ----------
    items : iterable
        The loop's items (a collection, or an iterator with ``total`` given).
    label : str
        Shown before the bar.
    total : int or None
        Number of items; ``len(items)`` when None.
    wanted : bool
        False to stay silent whatever the terminal.

    Yields
    ------
    object
        Each item, in order; the bar moves on when the caller asks for the next one.
    """
    if total is None:
        if not isinstance(items, Collection):
            raise TypeError("tracked: give total= for an iterator")
        total = len(items)
    bar = progress_bar(total, label=label, wanted=wanted)
    above = (
        contextlib.nullcontext()
        if bar.disable
        else contextlib.redirect_stdout(DummyTqdmFile(sys.stdout))
    )
    with bar, above:
        for item in items:
            yield item
            bar.update(1)


class Stages:
    """A bar over named steps, for a ``with`` block.

    Parameters
    ----------
    steps : sequence of str
        The step names, in order.
    label : str
        Shown before the bar.
    wanted : bool
        False to stay silent whatever the terminal.
    """

    def __init__(self, steps: Sequence[str], *, label: str, wanted: bool = True) -> None:
        self.steps = tuple(steps)
        self._bar = tqdm(
            total=len(self.steps),
            desc=label,
            unit="step",
            file=sys.stderr,
            disable=not terminal_wanted(wanted),
            leave=False,
            dynamic_ncols=True,
            mininterval=0.0,
        )
        self._started = False

    def step(self, name: str) -> None:
        """Mark the previous step done and show ``name`` as the current one.

        Parameters
        ----------
        name : str
            One of :attr:`steps`.
        """
        if name not in self.steps:
            raise ValueError(f"unknown step {name!r}; steps: {', '.join(self.steps)}")
        if self._started:
            self._bar.update(1)
        self._started = True
        self._bar.set_postfix_str(name)

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._started and exc_type is None:
            self._bar.update(1)
        self._bar.close()
