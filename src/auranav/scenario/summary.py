"""The summary of a run: per-order outcomes and fleet figures, as JSON and as a table."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from auranav.scenario.fleet_activity import ACTIVITIES
from auranav.scenario.metrics import POSE_SOURCE, Pass


@dataclass
class OrderRecord:
    """One transport order and how it went.

    Parameters
    ----------
    robot : str
        Robot name.
    start : str
        Where it started (station name, or a pose).
    to : str
        The target station as ordered.
    status : str
        ``queued``, ``running``, ``succeeded`` or ``failed``.
    reason : str
        Why it failed ("" otherwise).
    start_s, end_s : float
        Bus times it started and ended (NaN while not started / not ended).
    mean_xte_mm, max_xte_mm : float
        Cross-track error over the order (NaN when it did not move).
    """

    robot: str
    start: str
    to: str
    status: str = "queued"
    reason: str = ""
    start_s: float = math.nan
    end_s: float = math.nan
    mean_xte_mm: float = math.nan
    max_xte_mm: float = math.nan

    @property
    def duration_s(self) -> float:
        """Seconds from start to end (NaN unless both are known)."""
        return self.end_s - self.start_s


@dataclass
class RunSummary:
    """Everything ``auranav run`` reports.

    Parameters
    ----------
    scenario : str
        Scenario name.
    orders : list of OrderRecord
    collisions : int
        Collision events reported by the simulator.
    min_separation_m : float
        Smallest centre distance of two robots (inf with one robot).
    queue_waits : int
        Queue-wait episodes (see :mod:`auranav.scenario.metrics`).
    overtakes : int
        Overtakes on the transit loop.
    sim_time_s, wall_time_s : float
        Simulated and real time of the run.
    pose_source : str
        What the robots' controllers used as their pose.
    noise : str
        The simulator's noise settings in one line.
    rates : str
        Control and simulation rates in one line.
    events : list of dict
        The simulator's collision events.
    passes : list of Pass
        Every overtake on the loop, with the passer's largest offset from the centre line.
    activity : dict
        Robot -> seconds ``moving``, ``following``, ``queued``, ``held``, ``parked``
        (:mod:`auranav.scenario.fleet_activity`).
    parked : dict
        Robot -> where it parked when it had no more orders, and why.
    time_limit_s : float
        The run's time limit (it grows with the orders; NaN if not stated).
    deadlocks : dict
        Wait-for cycles ``detected`` and ``resolved`` by the traffic manager.
    """

    scenario: str
    orders: list[OrderRecord]
    collisions: int
    min_separation_m: float
    queue_waits: int
    overtakes: int
    sim_time_s: float
    wall_time_s: float
    pose_source: str = ""
    noise: str = ""
    rates: str = ""
    events: list[dict[str, Any]] = field(default_factory=list)
    passes: list[Pass] = field(default_factory=list)
    activity: dict[str, dict[str, float]] = field(default_factory=dict)
    parked: dict[str, str] = field(default_factory=dict)
    time_limit_s: float = math.nan
    deadlocks: dict[str, int] = field(default_factory=dict)

    @property
    def succeeded(self) -> int:
        """Orders that succeeded."""
        return sum(o.status == "succeeded" for o in self.orders)

    @property
    def throughput_per_h(self) -> float:
        """Orders succeeded per hour of simulated time (NaN for a run of no time)."""
        return 3600.0 * self.succeeded / self.sim_time_s if self.sim_time_s > 0 else math.nan

    @property
    def largest_pass_offset_m(self) -> float:
        """Largest offset from the loop's centre line of any pass (0 without passes)."""
        return max((p.offset_m for p in self.passes), default=0.0)

    @property
    def worst_mean_xte_mm(self) -> float:
        """Worst per-order mean cross-track error (NaN without a measured order)."""
        values = [o.mean_xte_mm for o in self.orders if math.isfinite(o.mean_xte_mm)]
        return max(values) if values else math.nan

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    @property
    def all_succeeded(self) -> bool:
        """True when there were orders and every one succeeded."""
        return bool(self.orders) and all(o.status == "succeeded" for o in self.orders)

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of ``auranav run --json`` (NaN and inf become null).

        Returns
        -------
        dict
        """
        return {
            "orders": [
                {
                    "robot": o.robot,
                    "from": o.start,
                    "to": o.to,
                    "status": o.status,
                    "reason": o.reason,
                    "duration_s": _num(o.duration_s, 2),
                    "mean_xte_mm": _num(o.mean_xte_mm, 3),
                    "max_xte_mm": _num(o.max_xte_mm, 3),
                }
                for o in self.orders
            ],
            "collisions": self.collisions,
            "min_separation_m": _num(self.min_separation_m, 4),
            "queue_waits": self.queue_waits,
            "overtakes": self.overtakes,
            "passes": {
                "count": len(self.passes),
                "largest_offset_m": _num(self.largest_pass_offset_m, 4),
                "list": [
                    {
                        "passer": p.passer,
                        "passed": p.passed,
                        "time_s": _num(p.time_s, 2),
                        "offset_m": _num(p.offset_m, 4),
                    }
                    for p in self.passes
                ],
            },
            "deadlocks": dict(self.deadlocks),
            "throughput_orders_per_h": _num(self.throughput_per_h, 2),
            "activity_s": {
                robot: {k: round(v, 1) for k, v in times.items()}
                for robot, times in self.activity.items()
            },
            "parked": dict(self.parked),
            "time_limit_s": _num(self.time_limit_s, 1),
            "sim_time_s": _num(self.sim_time_s, 2),
            "wall_time_s": _num(self.wall_time_s, 2),
            "real_time_factor": _num(self.real_time_factor, 2),
        }

    def table(self) -> str:
        """Return the human-readable summary (orders table, fleet figures, sources).

        Returns
        -------
        str
        """
        rows = [("robot", "from", "to", "status", "time s", "xte mean mm", "xte max mm", "reason")]
        for o in self.orders:
            rows.append(
                (
                    o.robot,
                    o.start,
                    o.to,
                    o.status,
                    _fmt(o.duration_s, 1),
                    _fmt(o.mean_xte_mm, 2),
                    _fmt(o.max_xte_mm, 2),
                    o.reason,
                )
            )
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]) - 1)]
        lines = [f"scenario {self.scenario}"]
        for r in rows:
            lines.append(
                "  ".join(c.ljust(w) for c, w in zip(r[:-1], widths, strict=True)) + "  " + r[-1]
            )
        ok = self.succeeded
        detected = self.deadlocks.get("detected", 0)
        resolved = self.deadlocks.get("resolved", 0)
        lines += [
            f"orders succeeded: {ok}/{len(self.orders)}   throughput "
            f"{_fmt(self.throughput_per_h, 1)} orders/h   run time limit "
            f"{_fmt(self.time_limit_s, 0)} s",
            f"collisions: {self.collisions}   min separation: {_fmt(self.min_separation_m, 3)} m   "
            f"queue waits: {self.queue_waits}   overtakes: {self.overtakes} (largest offset "
            f"{1000 * self.largest_pass_offset_m:.0f} mm)   wait-for cycles: {detected} "
            f"detected, {resolved} resolved",
            f"sim time {self.sim_time_s:.1f} s, wall time {self.wall_time_s:.1f} s, "
            f"real-time factor {self.real_time_factor:.1f}x",
            f"cross-track error from the {POSE_SOURCE}; controllers' pose: {self.pose_source}",
        ]
        if self.activity:
            lines.append("robot time (s): " + "  ".join(f"{a}" for a in ACTIVITIES))
            for robot, times in self.activity.items():
                cells = "  ".join(f"{a} {times.get(a, 0.0):.0f}" for a in ACTIVITIES)
                lines.append(f"  {robot}: {cells}")
        for robot, where in self.parked.items():
            lines.append(f"parked {robot}: {where}")
        if self.noise:
            lines.append(f"noise: {self.noise}")
        if self.rates:
            lines.append(f"rates: {self.rates}")
        return "\n".join(lines)


def _num(value: float, digits: int) -> float | None:
    return round(value, digits) if math.isfinite(value) else None


def _fmt(value: float, digits: int) -> str:
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def print_table(summary: dict[str, Any]) -> None:
    """Print the orders and fleet figures of a ``--json`` summary as a table (``make demo``).

    Parameters
    ----------
    summary : dict
        The JSON object of ``auranav run --json``.
    """
    header = ("robot", "from", "to", "status", "time s", "xte mean mm", "xte max mm")
    rows = [header]
    for o in summary["orders"]:
        cells = (o["duration_s"], o["mean_xte_mm"], o["max_xte_mm"])
        rows.append(
            (o["robot"], o["from"], o["to"], o["status"])
            + tuple("-" if c is None else f"{c:g}" for c in cells)
        )
    widths = [max(len(str(r[i])) for r in rows) for i in range(len(header))]
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)))
    ok = sum(o["status"] == "succeeded" for o in summary["orders"])
    print(
        f"orders succeeded {ok}/{len(summary['orders'])}, collisions {summary['collisions']}, "
        f"min separation {summary['min_separation_m']} m, queue waits {summary['queue_waits']}, "
        f"overtakes {summary['overtakes']}, sim {summary['sim_time_s']} s in "
        f"{summary['wall_time_s']} s wall ({summary['real_time_factor']}x real time)"
    )
