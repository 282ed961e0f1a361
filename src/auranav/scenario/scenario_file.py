"""The typed model of a scenario file (the simulator's part plus orders, preset, time limit).

See :mod:`auranav.scenario.spec` for the format; this module only says what each key may hold.
Cross-checks that need the world or the preset (a station's name, an order's robot, a robot's
speed against the preset's) are made when the scenario is built.
"""

from __future__ import annotations

from typing import Any, Literal

from auranav.sim.scenario_input import RobotEntry, SimScenarioFile
from auranav.validation import (
    NonNegativeFloat,
    PositiveFloat,
    PositiveInt,
    StrictInt,
    Text,
    config_model,
)

DEFAULT_TIME_LIMIT_S = 900.0
"""Time limit of a scenario that gives none, simulated seconds."""


@config_model
class ScenarioRobotEntry(RobotEntry):
    """A robot entry of a scenario: the simulator's, plus ``facing`` and ``speed_mps``.

    Parameters
    ----------
    facing : {"route", "away"} or None
        A robot on a station without ``heading_deg`` faces along its route (``route``, the
        default) or the other way (``away``).
    speed_mps : Any
        This robot's move-robot top speed, m/s (checked against the preset when it is known).
    """

    facing: Literal["route", "away"] | None = None
    speed_mps: Any = None


@config_model
class OrderEntry:
    """An explicit order: ``{robot: NAME, to: STATION}`` (a station name or a tag id)."""

    robot: Text
    to: Text | StrictInt


@config_model
class GeneratorEntry:
    """``generator: {orders_per_robot: N}``: a seeded round for every robot (N None: all)."""

    orders_per_robot: PositiveInt | None = None


@config_model
class ScenarioFile(SimScenarioFile):
    """A whole scenario file, as written.

    Parameters
    ----------
    robots : tuple of ScenarioRobotEntry
        The robots.
    name : str or None
        Name for reports (None: the file's stem).
    description : str
        One line for humans.
    time_limit_s : float
        Longest run, simulated seconds.
    dwell_s : float
        Seconds a robot stays on a station between orders, >= 0.
    preset : Any
        A preset name, a preset file or ``{name, overrides}``
        (:func:`auranav.schemas.preset.parse_preset` reads it).
    orders : tuple of OrderEntry
        Explicit orders, per robot in file order.
    generator : GeneratorEntry or None
        Generated orders.
    """

    robots: tuple[ScenarioRobotEntry, ...]
    name: Text | None = None
    description: Text = ""
    time_limit_s: PositiveFloat = DEFAULT_TIME_LIMIT_S
    dwell_s: NonNegativeFloat = 0.0
    preset: Any = None
    orders: tuple[OrderEntry, ...] = ()
    generator: GeneratorEntry | None = None
