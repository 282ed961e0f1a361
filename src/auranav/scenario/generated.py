"""A fleet scenario on a generated layout: N robots, a round of orders each.

Used by the property tests and ``bench/bench_worlds.py``: the layout's world file is written to
a folder, the first robot starts on the first station and the others where
:func:`~auranav.scenario.spec.with_robot_count` puts them; every robot gets a seeded round
(every other station once).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from auranav.scenario.spec import Scenario, parse_scenario, with_robot_count
from auranav.world.generate import GeneratedLayout


def generated_scenario(
    layout: GeneratedLayout,
    folder: Path,
    *,
    robots: int = 3,
    seed: int = 1,
    time_limit_s: float = 1500.0,
    dwell_s: float = 2.0,
) -> Scenario:
    """Return a scenario of ``robots`` robots doing a round each on ``layout``.

    Parameters
    ----------
    layout : GeneratedLayout
        The layout (its world file is written to ``folder``).
    folder : Path
        An existing folder for the world file.
    robots : int
        How many robots.
    seed : int
        Seed of the scenario (rounds, noise).
    time_limit_s, dwell_s : float
        The run's time limit and the dwell at each station, seconds.

    Returns
    -------
    Scenario
    """
    world_file = folder / f"{layout.name}.yaml"
    world_file.write_text(yaml.safe_dump(layout.spec(), sort_keys=False), encoding="utf-8")
    first = next(t for t in layout.tags if t.station)
    data = {
        "name": layout.name,
        "world": world_file.name,
        "seed": seed,
        "time_limit_s": time_limit_s,
        "dwell_s": dwell_s,
        "preset": "default",
        "robots": [{"name": "amiro1", "station": first.station}],
    }
    return with_robot_count(parse_scenario(data, base=folder), robots)
