"""A fleet run whose leg-field cache evicts every leg it may gives the very same run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import parse_scenario
from auranav.scenario.summary import RunSummary
from auranav.world.leg_fields import LegFieldCache
from auranav.world.route_graph import build_route_graph

pytestmark = pytest.mark.slow  # two whole (short) fleet runs

ROUNDS = ["Stock 2", "Stock 1", "Stock 2"]
"""Orders given while running (none preloaded): the third drives the first one's legs again."""


def _run(max_bytes: int, directory: Path) -> tuple[FleetRun, RunSummary, LegFieldCache]:
    scenario = parse_scenario(
        {
            "world": "aal",
            "seed": 4,
            "time_limit_s": 300,
            "robots": [{"name": "amiro1", "station": "Stock 1"}],
            "orders": [],
        },
        name="bounded-cache",
    )
    graph = build_route_graph(scenario.world)
    cache = LegFieldCache(graph, directory, max_bytes=max_bytes)
    fleet = FleetRun(scenario, graph=graph, fields=cache)
    fleet.submit_orders()
    for to in ROUNDS:
        fleet.add_order("amiro1", to)
    timing = fleet.rig.run(fleet.orders_ended, time_limit_s=300 * len(ROUNDS))
    return fleet, fleet.finish(timing.wall_time_s), cache


@pytest.mark.timeout(900)
def test_a_run_with_legs_evicted_and_read_back_is_the_same_run(tmp_path: Path) -> None:
    kept_run, kept, kept_cache = _run(10**9, tmp_path)  # every leg stays resident
    bounded_run, bounded, cache = _run(0, tmp_path)  # only the newest leg besides those in use
    assert [o.status for o in kept.orders] == ["succeeded"] * len(ROUNDS)
    assert kept_cache.evictions == 0
    assert cache.evictions > 0 and cache.loads > kept_cache.loads  # legs dropped, read back
    for a, b in zip(kept.orders, bounded.orders, strict=True):
        assert (a.status, a.start_s, a.end_s) == (b.status, b.start_s, b.end_s)
        assert (a.mean_xte_mm, a.max_xte_mm) == (b.mean_xte_mm, b.max_xte_mm)
    assert kept.sim_time_s == bounded.sim_time_s and kept.collisions == bounded.collisions == 0
    (track,), (again,) = kept_run.rig.tracks(), bounded_run.rig.tracks()
    assert np.array_equal(track.pose, again.pose)  # the same drive, sample for sample
