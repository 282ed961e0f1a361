"""Scenario files: the simulator's scenario input plus orders, a preset, a time limit, a generator.

A scenario file (YAML) extends :mod:`auranav.sim.scenario_input` (world, seed, robots,
obstacles, noise, rates, drive, collisions, command_timeout_s) with::

    name: default                   # shown in reports (default: the file name)
    description: three robots, one round of orders each
    time_limit_s: 900               # simulated seconds; orders still running then fail
    dwell_s: 5                      # a robot stays this long on a station between orders
    preset: default                 # schema preset, or {name: default, overrides: {part: {k: v}}}
    robots:
      - {name: amiro1, station: Assembly 2, facing: away}  # facing: route (default) or away
      - {name: amiro2, station: Testing, speed_mps: 0.04}  # a slower robot (optional)
    orders:                         # explicit orders, run per robot in file order
      - {robot: amiro1, to: Assembly 2}           # from where the robot is when it starts it
    generator: {orders_per_robot: 4}   # plus a seeded round for every robot (optional)

A robot that starts on a station without ``heading_deg`` faces along its route out of the
station (``facing: away`` turns it round, as in the thesis's first run). The generator gives
each robot a *round*: the stations other than its start in a random order (seeded by the
scenario's seed), cut to ``orders_per_robot``; each order goes from the robot's previous
station to the next. ``speed_mps`` caps one robot's move-robot speed at or below the
preset's nominal speed (a slow robot, which the others overtake on the loop). Every problem is
one :class:`~auranav.errors.InputError` line naming the file, the key, the value and what was
expected.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auranav.errors import InputError, UsageError
from auranav.schemas.config import DriveLaw, SchemaConfig
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.scenario_input import SimScenario, parse_sim_scenario
from auranav.world.route_graph import RouteGraph, build_route_graph, concatenate
from auranav.world.world import Tag, World, load_world, resolve_station

SCENARIO_KEYS = frozenset(
    {"name", "description", "time_limit_s", "dwell_s", "preset", "orders", "generator"}
)
"""Top-level keys this module adds to the simulator's scenario input."""

BUILTIN_SCENARIOS: tuple[str, ...] = (
    "default",
    "thesis_lap",
    "thesis_stock",
    "route_lap",
    "route_stock",
)
"""Scenarios shipped in ``auranav/scenario/builtin/<name>.yaml``."""

DEFAULT_TIME_LIMIT_S = 900.0
"""Time limit of a scenario that gives none, simulated seconds."""

LOOP_SPACING_M = 0.3
"""Smallest arc distance between robots placed on the transit loop by ``--robots``."""


@dataclass(frozen=True)
class Order:
    """A transport order: drive ``robot`` to station ``to``.

    Parameters
    ----------
    robot : str
        Robot name.
    to : str
        Target station as written (resolved by the planner, so an unknown one fails the order).
    source : str
        ``file`` or ``generator``.
    """

    robot: str
    to: str
    source: str = "file"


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


def nominal_speed_mps(config: SchemaConfig) -> float:
    """Return move-robot's straight-line top speed under a preset, in m/s.

    Parameters
    ----------
    config : SchemaConfig
        The preset.

    Returns
    -------
    float
        HEADING law: ``nominal_speed_mps``; THESIS law: ``speed_scale * linear_gain_mps *
        max_length * 1.5`` (full length, no heading error).
    """
    move = config.move_robot
    if move.law is DriveLaw.THESIS:
        return move.speed_scale * move.linear_gain_mps * move.max_length * 1.5
    return move.nominal_speed_mps


def with_speed(config: SchemaConfig, speed_mps: float, where: str) -> SchemaConfig:
    """Return the preset with move-robot's top speed lowered to ``speed_mps``.

    Parameters
    ----------
    config : SchemaConfig
        The preset.
    speed_mps : float
        New straight-line top speed, in m/s, in (0, :func:`nominal_speed_mps`].
    where : str
        Prefix of the error message (file and robot).

    Returns
    -------
    SchemaConfig
        HEADING law: ``nominal_speed_mps`` replaced; THESIS law: ``speed_scale`` scaled.

    Raises
    ------
    InputError
        The speed is not a number in that range.
    """
    top_mps = nominal_speed_mps(config)
    if (
        isinstance(speed_mps, bool)
        or not isinstance(speed_mps, int | float)
        or not math.isfinite(speed_mps)
        or not 0 < speed_mps <= top_mps + 1e-12
    ):
        raise InputError(
            f"{where}: 'speed_mps' must be a speed in m/s > 0 and at most the preset's "
            f"nominal {top_mps:g} m/s, got {speed_mps!r}"
        )
    move = config.move_robot
    if move.law is DriveLaw.THESIS:
        move = replace(move, speed_scale=move.speed_scale * speed_mps / top_mps)
    else:
        move = replace(move, nominal_speed_mps=float(speed_mps))
    return replace(config, move_robot=move)


def _where(source: Path | str | None, name: str) -> str:
    return str(source) if source is not None else f"built-in scenario {name!r}"


def _schema_preset(value: Any, where: str) -> tuple[str, SchemaConfig]:
    if value is None:
        return "default", SchemaConfig.preset("default")
    if isinstance(value, str):
        try:
            return value.strip().lower(), SchemaConfig.preset(value)
        except InputError as error:
            raise InputError(f"{where}: preset: {error}") from None
    if not isinstance(value, Mapping) or set(value) - {"name", "overrides"} or "name" not in value:
        raise InputError(
            f"{where}: preset must be a name (default, thesis) or {{name, overrides}}, "
            f"got {value!r}"
        )
    name, config = _schema_preset(value["name"], where)
    overrides = value.get("overrides") or {}
    if not isinstance(overrides, Mapping) or not all(
        isinstance(v, Mapping) for v in overrides.values()
    ):
        raise InputError(
            f"{where}: preset overrides must be {{part: {{field: value}}}}, got {overrides!r}"
        )
    try:
        return name, config.with_overrides({str(k): dict(v) for k, v in overrides.items()})
    except (InputError, TypeError, ValueError) as error:
        raise InputError(f"{where}: preset overrides: {error}") from None


def _positive_number(data: Mapping[str, Any], key: str, default: float, where: str) -> float:
    value = data.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{where}: '{key}' must be a positive number, got {value!r}")
    if value <= 0:
        raise InputError(f"{where}: '{key}' must be a positive number, got {value!r}")
    return float(value)


def _dwell_s(data: Mapping[str, Any], where: str) -> float:
    value = data.get("dwell_s", 0.0)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{where}: 'dwell_s' must be a number of seconds >= 0, got {value!r}")
    if value < 0:
        raise InputError(f"{where}: 'dwell_s' must be a number of seconds >= 0, got {value!r}")
    return float(value)


def station_heading_rad(graph: RouteGraph, tag: Tag) -> float:
    """Return the heading of the route out of a station (along its first usable track).

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.
    tag : Tag
        A station tag.

    Returns
    -------
    float
        Radians, world frame.
    """
    node = graph.tag_nodes[tag.id]
    for w in graph.graph.successors(node):
        if not graph.usable((node, w)):
            continue
        points = np.asarray(graph.graph.edges[node, w]["points"])
        here = np.array(tag.position_m)
        # direction from the point nearest the tag to a point 5 cm further on
        i = int(np.argmin(np.linalg.norm(points - here, axis=1)))
        seg = np.linalg.norm(np.diff(points[i:], axis=0), axis=1)
        j = i + int(np.searchsorted(np.cumsum(seg), 0.05)) + 1
        j = min(j, len(points) - 1)
        if j == i:
            continue
        d = points[j] - points[i]
        return float(math.atan2(d[1], d[0]))
    raise InputError(f"world {graph.world.name!r}: no usable track leaves station {tag.label}")


def _robot_entries(
    items: Any, where: str
) -> tuple[list[Any], dict[str, str], set[str], dict[str, tuple[int, Any]]]:
    """Split ``facing`` and ``speed_mps`` off the robot entries; note robots without a heading.

    The speeds come back as ``{name: (index, value)}``, checked once the preset is known.
    """
    if not isinstance(items, list):
        return items, {}, set(), {}
    entries, facing, no_heading = [], {}, set()
    speeds: dict[str, tuple[int, Any]] = {}
    for k, raw in enumerate(items):
        if isinstance(raw, Mapping) and "speed_mps" in raw:
            speeds[str(raw.get("name"))] = (k, raw["speed_mps"])
            raw = {key: v for key, v in raw.items() if key != "speed_mps"}
        if isinstance(raw, Mapping) and "facing" in raw:
            value = raw["facing"]
            if value not in ("route", "away"):
                raise InputError(
                    f"{where}: robots[{k}]: 'facing' must be 'route' or 'away', got {value!r}"
                )
            facing[str(raw.get("name"))] = value
            raw = {key: v for key, v in raw.items() if key != "facing"}
        if isinstance(raw, Mapping) and "heading_deg" not in raw and "station" in raw:
            no_heading.add(str(raw.get("name")))
        entries.append(raw)
    return entries, facing, no_heading, speeds


def _orders(data: Mapping[str, Any], robots: Sequence[RobotSpec], where: str) -> list[Order]:
    items = data.get("orders")
    if items is None:
        return []
    if not isinstance(items, list):
        raise InputError(f"{where}: 'orders' must be a list of {{robot, to}}, got {items!r}")
    names = [r.name for r in robots]
    out = []
    for k, item in enumerate(items):
        if not isinstance(item, Mapping) or set(item) != {"robot", "to"}:
            raise InputError(
                f"{where}: orders[{k}] must be {{robot: NAME, to: STATION}}, got {item!r}"
            )
        if item["robot"] not in names:
            raise InputError(
                f"{where}: orders[{k}]: robot {item['robot']!r} is not in robots "
                f"({', '.join(names)})"
            )
        to = item["to"]
        if isinstance(to, bool) or not isinstance(to, str | int):
            raise InputError(
                f"{where}: orders[{k}]: 'to' must be a station name or tag id, got {to!r}"
            )
        out.append(Order(str(item["robot"]), str(to)))
    return out


def generate_round(
    stations: Sequence[str], start: str | None, count: int | None, rng: np.random.Generator
) -> list[str]:
    """Return one robot's round: the stations other than ``start`` in a random order.

    Parameters
    ----------
    stations : sequence of str
        Every station name.
    start : str or None
        The robot's start station (left out), None for a robot starting on the loop.
    count : int or None
        Cut the round to this many orders (None: all of them).
    rng : numpy.random.Generator
        The scenario's generator.

    Returns
    -------
    list of str
        Target stations in order.
    """
    others = [s for s in stations if s != start]
    order = [others[i] for i in rng.permutation(len(others))]
    return order if count is None else order[:count]


def _generated(
    data: Mapping[str, Any], world: World, robots: Sequence[RobotSpec], seed: int, where: str
) -> list[Order]:
    spec = data.get("generator")
    if spec is None:
        return []
    if not isinstance(spec, Mapping) or set(spec) - {"orders_per_robot"}:
        raise InputError(
            f"{where}: 'generator' must be {{orders_per_robot: N}} (N >= 1 or null), got {spec!r}"
        )
    count = spec.get("orders_per_robot")
    if count is not None and (isinstance(count, bool) or not isinstance(count, int) or count < 1):
        raise InputError(
            f"{where}: generator orders_per_robot must be an integer >= 1 or null, got {count!r}"
        )
    rng = np.random.default_rng(seed)
    names = [t.station for t in world.stations if t.station is not None]
    out = []
    for robot in robots:
        start = _station_at(world, robot)
        for target in generate_round(names, start, count, rng):
            out.append(Order(robot.name, target, "generator"))
    return out


def _station_at(world: World, robot: RobotSpec) -> str | None:
    for tag in world.stations:
        if math.hypot(tag.x_m - robot.x_m, tag.y_m - robot.y_m) < 1e-6:
            return tag.station
    return None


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
        Folder that a relative world path is resolved against.

    Returns
    -------
    Scenario
    """
    where = _where(source, name)
    if not isinstance(data, Mapping):
        raise InputError(f"{where}: a scenario must be a YAML mapping, got {type(data).__name__}")
    robots_raw, facing, no_heading, speeds = _robot_entries(data.get("robots"), where)
    sim_data = dict(data)
    sim_data["robots"] = robots_raw
    sim = parse_sim_scenario(
        sim_data, where=where, loader=load_world, base=base, extra_keys=SCENARIO_KEYS
    )
    world = sim.world
    if not isinstance(world, World):
        raise InputError(f"{where}: the world did not load as an auranav World")
    graph = build_route_graph(world) if no_heading else None
    robots = []
    for robot in sim.robots:
        heading = robot.heading_rad
        if graph is not None and robot.name in no_heading:
            station = _station_at(world, robot)
            tag = resolve_station(world, station) if station else None
            if tag is not None:
                heading = station_heading_rad(graph, tag)
        if facing.get(robot.name) == "away":
            heading = math.atan2(math.sin(heading + math.pi), math.cos(heading + math.pi))
        robots.append(replace(robot, heading_rad=heading))
    sim = replace(sim, robots=tuple(robots))
    preset, config = _schema_preset(data.get("preset"), where)
    robot_speeds = {}
    for robot_name, (k, value) in speeds.items():
        with_speed(config, value, f"{where}: robots[{k}]")  # checked here, applied per robot
        robot_speeds[robot_name] = float(value)
    seed = sim.seed if sim.seed is not None else 0
    orders = _orders(data, robots, where) + _generated(data, world, robots, seed, where)
    title = data.get("name", name)
    if not isinstance(title, str) or not title.strip():
        raise InputError(f"{where}: 'name' must be a non-empty string, got {title!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError(f"{where}: 'description' must be a string, got {description!r}")
    return Scenario(
        name=title.strip(),
        description=description.strip(),
        sim=sim,
        preset=preset,
        schema_config=config,
        orders=tuple(orders),
        time_limit_s=_positive_number(data, "time_limit_s", DEFAULT_TIME_LIMIT_S, where),
        source=source,
        dwell_s=_dwell_s(data, where),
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
        try:
            data = yaml.safe_load(path.read_text(encoding="utf-8"))
        except (yaml.YAMLError, UnicodeDecodeError) as error:
            first = str(error).strip().splitlines()[0] if str(error).strip() else "unreadable"
            raise InputError(f"{path}: not valid YAML ({first})") from None
        except OSError as error:
            raise InputError(f"cannot read scenario {path}: {error.strerror}") from None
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
    :data:`LOOP_SPACING_M` apart along it, facing the travel direction. Explicit orders and
    the file's robot speeds are dropped (every robot at the preset's speed); every robot gets
    the generator's round (all stations when the file has no generator).

    Parameters
    ----------
    scenario : Scenario
        The base scenario (world, preset, seed, obstacles, time limit).
    count : int
        Number of robots, >= 1.

    Returns
    -------
    Scenario
    """
    if count < 1:
        raise UsageError(f"--robots must be at least 1, got {count}")
    world = scenario.world
    graph = build_route_graph(world)
    robots: list[RobotSpec] = []
    for k, tag in enumerate(world.stations[:count]):
        robots.append(RobotSpec(f"amiro{k + 1}", tag.x_m, tag.y_m, station_heading_rad(graph, tag)))
    extra = count - len(robots)
    if extra > 0:
        robots += _loop_robots(graph, extra, len(robots))
    rng = np.random.default_rng(scenario.seed)
    names = [t.station for t in world.stations if t.station is not None]
    per_robot = _orders_per_robot(scenario)
    orders = []
    for robot in robots:
        start = _station_at(world, robot)
        for target in generate_round(names, start, per_robot, rng):
            orders.append(Order(robot.name, target, "generator"))
    return replace(
        scenario,
        name=f"{scenario.name} ({count} robots)",
        sim=replace(scenario.sim, robots=tuple(robots)),
        orders=tuple(orders),
        robot_speeds_mps={},
    )


def _orders_per_robot(scenario: Scenario) -> int | None:
    generated = [o for o in scenario.orders if o.source == "generator"]
    if not generated:
        return None
    per = {o.robot: 0 for o in generated}
    for o in generated:
        per[o.robot] += 1
    return max(per.values())


def _loop_robots(graph: RouteGraph, count: int, first: int) -> list[RobotSpec]:
    """Place ``count`` robots on the loop, >= LOOP_SPACING_M apart and 0.15 m from forks."""
    loop = concatenate(graph.graph, list(graph.loop) + [graph.loop[0]])
    seg = np.linalg.norm(np.diff(loop, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    length = float(s[-1])
    forks = np.array([graph.node_position(n) for n in graph.forks])
    free = np.ones(len(loop), dtype=bool)
    if forks.size:
        d = np.linalg.norm(loop[:, None, :] - forks[None, :, :], axis=2).min(axis=1)
        free = d >= 0.15

    def spaced(i: int, chosen: list[int]) -> bool:
        gaps = [abs(s[i] - s[j]) for j in chosen]
        return all(min(g, length - g) >= LOOP_SPACING_M for g in gaps)

    # evenly spread first; where that fails, pack the remaining robots into the free spots
    chosen: list[int] = []
    for k in range(count):
        target = (k + 0.5) * length / count
        order = np.argsort(np.abs((s - target + length / 2) % length - length / 2))
        for i in order.tolist():
            if free[i] and i < len(loop) - 1 and spaced(i, chosen):
                chosen.append(i)
                break
    for i in range(len(loop) - 1):
        if len(chosen) == count:
            break
        if free[i] and spaced(i, chosen):
            chosen.append(i)
    if len(chosen) < count:
        raise UsageError(
            f"--robots {first + count}: only {first + len(chosen)} robots fit "
            f"({first} on stations, {len(chosen)} on the loop at >= {LOOP_SPACING_M} m)"
        )
    chosen.sort(key=lambda i: s[i])
    out = []
    for k, i in enumerate(chosen):
        d = loop[i + 1] - loop[i]
        heading = float(math.atan2(d[1], d[0]))
        out.append(
            RobotSpec(f"amiro{first + k + 1}", float(loop[i, 0]), float(loop[i, 1]), heading)
        )
    return out
