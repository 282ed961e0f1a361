"""The fleet's wait-for graph: who waits for whom, and the cycles that would be a deadlock.

An edge ``waiter -> blocker`` says the waiter stands because of the blocker: it follows it on
the loop and stands, it is queued behind it (wait-for-obstacle), or the traffic manager holds it
for a reservation the blocker has or asked for first (a spur, a merge). Reservations are granted
so that no cycle can form; the traffic manager still checks the graph every second
(:class:`WaitForWatch`), and a cycle found is logged, resolved by the manager (one robot
yields) and counted: ``detected``, ``resolved`` (gone at a later check), ``unresolved`` (still
there after ``unresolved_after_s``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import networkx as nx


@dataclass(frozen=True, order=True)
class WaitEdge:
    """One robot waiting for another.

    Parameters
    ----------
    waiter, blocker : str
        Robot names.
    kind : str
        ``follow``, ``queue``, ``spur`` or ``merge``.
    """

    waiter: str
    blocker: str
    kind: str


def find_cycle(edges: Iterable[WaitEdge]) -> tuple[WaitEdge, ...]:
    """Return one wait-for cycle, deterministically (the empty tuple when there is none).

    Parameters
    ----------
    edges : iterable of WaitEdge
        The graph.

    Returns
    -------
    tuple of WaitEdge
        The cycle's edges in order, starting at the smallest waiter name.
    """
    graph: nx.DiGraph[str] = nx.DiGraph()
    kinds: dict[tuple[str, str], WaitEdge] = {}
    for edge in sorted(set(edges)):
        if edge.waiter == edge.blocker:
            continue
        kinds.setdefault((edge.waiter, edge.blocker), edge)
        graph.add_edge(edge.waiter, edge.blocker)
    for start in sorted(graph.nodes):
        try:
            found = nx.find_cycle(graph, source=start)
        except nx.NetworkXNoCycle:
            continue
        cycle = [kinds[(u, v)] for u, v in found]
        first = min(range(len(cycle)), key=lambda i: cycle[i].waiter)
        return tuple(cycle[first:] + cycle[:first])
    return ()


@dataclass
class WaitForWatch:
    """Count the cycles of the checks: detected, resolved, unresolved.

    Parameters
    ----------
    unresolved_after_s : float
        A cycle still there this long after it was detected counts as unresolved.
    """

    unresolved_after_s: float = 30.0
    detected: int = 0
    resolved: int = 0
    unresolved: int = 0
    log: list[tuple[float, str]] = field(default_factory=list)
    """``(time_s, text)`` of every detection, resolution and give-up, in order."""
    _open: dict[frozenset[str], float] = field(default_factory=dict)
    _given_up: set[frozenset[str]] = field(default_factory=set)

    def observe(self, now_s: float, cycle: tuple[WaitEdge, ...]) -> bool:
        """Record one check's cycle (or none); return True when it is new (to be resolved).

        Parameters
        ----------
        now_s : float
            Bus time of the check, seconds.
        cycle : tuple of WaitEdge
            From :func:`find_cycle` (empty: no cycle).

        Returns
        -------
        bool
            True for a cycle not seen at the previous checks.
        """
        robots = frozenset(edge.waiter for edge in cycle)
        for seen in list(self._open):
            if seen != robots:
                del self._open[seen]
                self._given_up.discard(seen)
                self.resolved += 1
                self.log.append((now_s, f"wait-for cycle {describe(seen)} resolved"))
        if not robots:
            return False
        if robots in self._open:
            if (
                now_s - self._open[robots] >= self.unresolved_after_s
                and robots not in self._given_up
            ):
                self._given_up.add(robots)
                self.unresolved += 1
                self.log.append((now_s, f"wait-for cycle {describe(robots)} unresolved"))
            return False
        self._open[robots] = now_s
        self.detected += 1
        text = " ".join(f"{e.waiter} -({e.kind})-> {e.blocker}" for e in cycle)
        self.log.append((now_s, f"wait-for cycle detected: {text}"))
        return True

    def counts(self) -> dict[str, int]:
        """Return ``{detected, resolved, unresolved}``."""
        open_unresolved = sum(1 for robots in self._open if robots not in self._given_up)
        return {
            "detected": self.detected,
            "resolved": self.resolved,
            "unresolved": self.unresolved,
            "open": open_unresolved,
        }


def describe(robots: frozenset[str]) -> str:
    """Return the robots of a cycle as text."""
    return "{" + ", ".join(sorted(robots)) + "}"
