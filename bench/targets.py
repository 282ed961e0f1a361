"""Benchmark targets: each figure printed beside its target, and the exit code they decide.

Every ``bench/bench_*.py`` collects its checks in one :class:`Targets` and returns
:meth:`Targets.exit_code` from ``main``: 1 when any target was missed, so ``make bench`` fails.

Usage::

    targets = Targets("bench_sim")
    targets.check("1 robot step / baseline", ratio, ratio <= 0.3, "<= 0.3")
    ...
    return targets.report()
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field


def verdict(ok: bool) -> str:
    """Return ``"PASS"`` or ``"FAIL"``."""
    return "PASS" if ok else "FAIL"


@dataclass
class Check:
    """One target: what was measured, the figure, the bar and whether it was met."""

    name: str
    figure: str
    target: str
    ok: bool


@dataclass
class Targets:
    """The targets of one benchmark run.

    Parameters
    ----------
    bench : str
        Name of the benchmark, printed in the summary line.
    """

    bench: str
    checks: list[Check] = field(default_factory=list)

    def check(self, name: str, value: float | str, ok: bool, target: str) -> bool:
        """Record and print one target.

        Parameters
        ----------
        name : str
            What the figure is.
        value : float or str
            The figure (floats printed with 3 significant digits).
        ok : bool
            Whether the target was met.
        target : str
            The bar, as text (``">= 2x"``).

        Returns
        -------
        bool
            ``ok``.
        """
        figure = f"{value:.3g}" if isinstance(value, float) else str(value)
        self.checks.append(Check(name, figure, target, bool(ok)))
        print(f"  target {name}: {figure} (target {target}) {verdict(ok)}", flush=True)
        return bool(ok)

    @property
    def missed(self) -> list[Check]:
        """The checks that failed."""
        return [c for c in self.checks if not c.ok]

    def exit_code(self) -> int:
        """Return 0 when every target was met (and there was at least one), else 1."""
        return 0 if self.checks and not self.missed else 1

    def report(self) -> int:
        """Print the summary line and return :meth:`exit_code`.

        Returns
        -------
        int
            The process exit code for the benchmark.
        """
        missed = self.missed
        if not self.checks:
            print(f"{self.bench}: no target was checked: FAIL", file=sys.stderr)
        elif missed:
            names = "; ".join(f"{c.name} {c.figure} (target {c.target})" for c in missed)
            print(f"{self.bench}: {len(missed)} of {len(self.checks)} targets missed: {names}")
        else:
            print(f"{self.bench}: all {len(self.checks)} targets met")
        return self.exit_code()
