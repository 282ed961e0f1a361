"""Scenario files: the simulator's scenario input plus orders, a preset, a time limit, a generator.

A scenario file (YAML) extends :mod:`auranav.sim.scenario_input` (world, seed, robots,
obstacles, noise, rates, drive, collisions, command_timeout_s) with::

    name: default                   # shown in reports (default: the file name)
    description: three robots, one round of orders each
    time_limit_s: 900               # simulated seconds; orders still running then fail
    dwell_s: 5                      # a robot stays this long on a station between orders
    preset: default                 # schema preset, a preset file (.yaml), or
                                    # {name: default, overrides: {part: {k: v}}}
    robots:
      - {name: amiro1, station: Assembly 2, facing: away}  # facing: route (default) or away
      - {name: amiro2, station: Testing, speed_mps: 0.04}  # a slower robot (optional)
    orders:                         # explicit orders, run per robot in file order
      - {robot: amiro1, to: Assembly 2}           # from where the robot is when it starts it
    generator: {orders_per_robot: 4}   # plus a seeded round for every robot (optional)

A robot that starts on a station without ``heading_deg`` faces along its route out of the
station (``facing: away`` turns it round, as in the thesis's first run;
:mod:`auranav.world.placement`). The generator gives each robot a *round*
(:mod:`auranav.scenario.order_generator`). ``speed_mps`` caps one robot's move-robot speed at
or below the preset's nominal speed (a slow robot, which the others overtake on the loop;
:mod:`auranav.schemas.speed_scaling`). The file is checked by the typed model
:class:`~auranav.scenario.scenario_file.ScenarioFile`; every problem is one
:class:`~auranav.errors.InputError` line naming the file, the key path, what was expected and
what was given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from auranav.errors import InputError, UsageError
from auranav.scenario.order_generator import Order, generated_orders, orders_per_robot
from auranav.scenario.scenario_file import DEFAULT_TIME_LIMIT_S, ScenarioFile
from auranav.schemas.config import SchemaConfig
from auranav.schemas.preset import parse_preset
from auranav.schemas.speed_scaling import nominal_speed_mps, with_speed
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.scenario_input import SimScenario, build_sim_scenario
from auranav.validation import read_yaml, validate
from auranav.world.placement import (
    LOOP_SPACING_M,
    loop_placements,
    station_at,
    station_heading_rad,
)
from auranav.world.route_graph import build_route_graph
from auranav.world.world import World, load_world, resolve_station

BUILTIN_SCENARIOS: tuple[str, ...] = (
    "default",
    "thesis_lap",
    "thesis_stock",
    "route_lap",
    "route_stock",
)
"""Scenarios shipped in ``auranav/scenario/builtin/<name>.yaml``."""

__all__ = [
    "BUILTIN_SCENARIOS",
    "DEFAULT_TIME_LIMIT_S",
    "LOOP_SPACING_M",
    "Order",
    "Scenario",
    "load_scenario",
    "nominal_speed_mps",
    "parse_scenario",
    "with_robot_count",
    "with_speed",
]


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Parameters
    ----------
    name : str
        Name for reports.
    description : str
        One line for humans.
    sim : SimScenario
        World, robots (with start poses), obstacles, simulator config, seed.
    preset : str
        Schema preset name.
    schema_config : SchemaConfig
        The preset with the file's overrides applied.
    orders : tuple of Order
        Every order, per robot in the order they run.
    time_limit_s : float
        Longest run, simulated seconds.
    source : Path or None
        The file, None for a built-in read from the package.
    dwell_s : float
        How long a robot stays on a station after an order before its next one starts
        (loading and unloading), simulated seconds.
    robot_speeds_mps : dict of str to float
        Robots driven slower than the preset (``speed_mps`` on a robot entry), by name, m/s.
    """

    name: str
    description: str
    sim: SimScenario
    preset: str
    schema_config: SchemaConfig
    orders: tuple[Order, ...]
    time_limit_s: float
    source: Path | None
    dwell_s: float = 0.0
    robot_speeds_mps: dict[str, float] = field(default_factory=dict)

    @property
    def world(self) -> World:
        """The scenario's world."""
        world = self.sim.world
        assert isinstance(world, World)
        return world

    @property
    def seed(self) -> int:
        """The seed (0 when the file gives none)."""
        return self.sim.seed if self.sim.seed is not None else 0

    @property
    def robots(self) -> tuple[RobotSpec, ...]:
        """Robots with their start poses."""
        return self.sim.robots

    def schema_config_of(self, robot: str) -> SchemaConfig:
        """Return one robot's schema settings: the preset, with its own speed if it has one.

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        SchemaConfig
        """
        speed_mps = self.robot_speeds_mps.get(robot)
        if speed_mps is None:
            return self.schema_config
        return with_speed(self.schema_config, speed_mps, f"scenario {self.name!r}: {robot}")

    def orders_of(self, robot: str) -> list[Order]:
        """Return the orders of one robot, in run order.

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        list of Order
        """
        return [o for o in self.orders if o.robot == robot]


def _where(source: Path | str | None, name: str) -> str:
    return str(source) if source is not None else f"built-in scenario {name!r}"


def parse_scenario(
    data: Any, *, source: Path | None = None, name: str = "scenario", base: Path | None = None
) -> Scenario:
    """Validate a scenario mapping (see the module docstring).

    Parameters
    ----------
    data : mapping
        The parsed YAML.
    source : Path or None
        The file, for messages.
    name : str
        Default name (the file's stem).
    base : Path or None
        Folder that a relative world path or preset file is resolved against.

    Returns
    -------
    Scenario
    """
    where = _where(source, name)
    entry: ScenarioFile = validate(ScenarioFile, data, where=where)
    sim = build_sim_scenario(entry, where=where, loader=load_world, base=base)
    world = sim.world
    if not isinstance(world, World):
        raise InputError(f"{where}: the world did not load as an auranav World")
    no_heading = any(r.heading_deg is None and r.station is not None for r in entry.robots)
    graph = build_route_graph(world) if no_heading else None
    robots = []
    for item, robot in zip(entry.robots, sim.robots, strict=True):
        heading = robot.heading_rad
        if graph is not None and item.heading_deg is None and item.station is not None:
            station = station_at(world, robot.x_m, robot.y_m)
            tag = resolve_station(world, station) if station else None
            if tag is not None:
                heading = station_heading_rad(graph, tag)
        if item.facing == "away":
            heading = math.atan2(math.sin(heading + math.pi), math.cos(heading + math.pi))
        robots.append(replace(robot, heading_rad=heading))
    sim = replace(sim, robots=tuple(robots))
    preset = parse_preset(entry.preset, where=where, base=base)
    robot_speeds = {}
    for k, item in enumerate(entry.robots):
        if item.speed_mps is not None:
            with_speed(preset.config, item.speed_mps, f"{where}: robots[{k}]")  # applied per robot
            robot_speeds[item.name] = float(item.speed_mps)
    names = [r.name for r in robots]
    orders = []
    for k, order in enumerate(entry.orders):
        if order.robot not in names:
            raise InputError(
                f"{where}: orders[{k}]: robot {order.robot!r} is not in robots ({', '.join(names)})"
            )
        orders.append(Order(order.robot, str(order.to)))
    if entry.generator is not None:
        seed = sim.seed if sim.seed is not None else 0
        orders += generated_orders(world, robots, entry.generator.orders_per_robot, seed)
    title = entry.name if entry.name is not None else name
    if not title.strip():
        raise InputError(f"{where}: 'name' must be a non-empty string, got {title!r}")
    return Scenario(
        name=title.strip(),
        description=entry.description.strip(),
        sim=sim,
        preset=preset.name,
        schema_config=preset.config,
        orders=tuple(orders),
        time_limit_s=entry.time_limit_s,
        source=source,
        dwell_s=entry.dwell_s,
        robot_speeds_mps=robot_speeds,
    )


def load_scenario(spec: str | Path) -> Scenario:
    """Load a scenario from a YAML file or by built-in name.

    Parameters
    ----------
    spec : str or Path
        A file, or one of :data:`BUILTIN_SCENARIOS` (``_`` and ``-`` alike, any case).

    Returns
    -------
    Scenario

    Raises
    ------
    UsageError
        Neither a file nor a built-in name (the message lists the built-ins).
    InputError
        A malformed file.
    """
    path = Path(spec)
    if path.is_file():
        data = read_yaml(path, "scenario")
        return parse_scenario(data, source=path, name=path.stem, base=path.parent)
    key = str(spec).strip().lower().replace("-", "_")
    if key in BUILTIN_SCENARIOS:
        text = resources.files("auranav.scenario").joinpath("builtin", f"{key}.yaml")
        return parse_scenario(yaml.safe_load(text.read_text("utf-8")), name=key)
    if path.suffix.lower() in (".yaml", ".yml"):
        raise UsageError(
            f"scenario file {path} does not exist "
            f"(built-in scenarios: {', '.join(BUILTIN_SCENARIOS)})"
        )
    raise UsageError(
        f"unknown scenario {str(spec)!r}: not a file and not a built-in "
        f"({', '.join(BUILTIN_SCENARIOS)})"
    )


def with_robot_count(scenario: Scenario, count: int) -> Scenario:
    """Return the scenario with robots amiro1..N, each with a generated round of orders.

    Robots go on the stations first (in the world's order), then on the transit loop at least
    :data:`~auranav.world.placement.LOOP_SPACING_M` apart along it, facing the travel
    direction. Explicit orders and the file's robot speeds are dropped (every robot at the
    preset's speed); every robot gets the generator's round (all stations when the file has no
    generator).

    Parameters
    ----------
    scenario : Scenario
        The base scenario (world, preset, seed, obstacles, time limit).
    count : int
        Number of robots, >= 1.

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        ``count`` is below 1, or that many robots do not fit on the world.
    """
    if count < 1:
        raise InputError(f"a fleet needs at least 1 robot, got {count}")
    world = scenario.world
    graph = build_route_graph(world)
    robots: list[RobotSpec] = []
    for k, tag in enumerate(world.stations[:count]):
        robots.append(RobotSpec(f"amiro{k + 1}", tag.x_m, tag.y_m, station_heading_rad(graph, tag)))
    extra = count - len(robots)
    if extra > 0:
        try:
            poses = loop_placements(graph, extra)
        except InputError as error:
            raise InputError(
                f"{count} robots do not fit: {len(robots)} on stations, and {error}"
            ) from None
        first = len(robots)
        robots += [
            RobotSpec(f"amiro{first + k + 1}", x, y, heading)
            for k, (x, y, heading) in enumerate(poses)
        ]
    orders = generated_orders(world, robots, orders_per_robot(scenario.orders), scenario.seed)
    return replace(
        scenario,
        name=f"{scenario.name} ({count} robots)",
        sim=replace(scenario.sim, robots=tuple(robots)),
        orders=tuple(orders),
        robot_speeds_mps={},
    )
