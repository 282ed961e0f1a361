"""Scenario input for the simulator: world, robots, obstacles, noise, rates (YAML or a dict).

The scenario file format starts here; the end-to-end runner extends it with more sections. The
simulator part::

    world: aal                      # a built-in world name or a path, given to load_world
    seed: 7                         # optional
    robots:
      - {name: amiro1, station: Stock 1, heading_deg: 90}      # start on a station tag
      - {name: amiro2, tag: 1001, heading_deg: 0}              # start on any tag
      - {name: amiro3, x_m: 2.0, y_m: 1.965, heading_deg: 0}   # start at a pose
    obstacles:
      - {type: box, name: crate, x_m: 1.0, y_m: 1.0, length_m: 0.2, width_m: 0.1, yaw_deg: 30}
      - {type: cylinder, name: pole, x_m: 2.0, y_m: 2.5, radius_m: 0.03}
    noise: true                     # or false, or a mapping of NoiseConfig fields
    rates: {step_s: 0.01, ring_hz: 25, rfid_hz: 25, tracking_hz: 15, odom_hz: 50}
    drive: {max_wheel_speed_mps: 0.8, max_wheel_accel_mps2: 2.0, wheel_lag_s: 0.03}
    collisions: stop                # or continue
    command_timeout_s: 0.3          # or null

Angles are in degrees in the file (``_deg`` keys) and radians everywhere after reading. Every
problem raises :class:`~auranav.errors.InputError` naming the file, the entry and what was
expected; unknown keys are errors, not ignored.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Protocol

import yaml

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.sim.config import DriveConfig, NoiseConfig, RateConfig, SimConfig
from auranav.sim.obstacles import BoxObstacle, CylinderObstacle, Obstacle
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim
from auranav.sim.tracking_log import TrackingLog
from auranav.world.world import normalise_station_name


class ScenarioTag(Protocol):
    """A tag as a world provides it (``auranav.world.Tag`` fits)."""

    @property
    def id(self) -> int:
        """Tag id."""
        ...

    @property
    def x_m(self) -> float:
        """Position x, metres."""
        ...

    @property
    def y_m(self) -> float:
        """Position y, metres."""
        ...

    @property
    def station(self) -> str | None:
        """Station name, or None."""
        ...


class ScenarioWorld(Protocol):
    """What the simulator needs of a world (``auranav.world.World`` fits)."""

    @property
    def image(self) -> Any:
        """(H, W) uint8 gray floor image."""
        ...

    @property
    def frame(self) -> GridFrame:
        """Placement of the image."""
        ...

    @property
    def tags(self) -> Sequence[ScenarioTag]:
        """The RFID tags."""
        ...


WorldLoader = Callable[[str], ScenarioWorld]
"""Turns the ``world`` entry (a name or a path) into a world."""

_TOP_KEYS = {
    "world",
    "seed",
    "robots",
    "obstacles",
    "noise",
    "rates",
    "drive",
    "collisions",
    "command_timeout_s",
}


@dataclass(frozen=True)
class SimScenario:
    """A validated simulator scenario.

    Attributes
    ----------
    world : ScenarioWorld
        The loaded world.
    robots : tuple of RobotSpec
    obstacles : tuple of BoxObstacle or CylinderObstacle
    config : SimConfig
    seed : int or None
    """

    world: ScenarioWorld
    robots: tuple[RobotSpec, ...]
    obstacles: tuple[Obstacle, ...]
    config: SimConfig
    seed: int | None

    def build_sim(self, *, tracking_log: TrackingLog | None = None) -> AmiroSim:
        """Return a simulator of this scenario (not yet reset).

        Parameters
        ----------
        tracking_log : TrackingLog or None
            Where to write the tracking samples.

        Returns
        -------
        AmiroSim
        """
        return AmiroSim(
            self.world,
            self.robots,
            tags=tuple(self.world.tags),
            obstacles=self.obstacles,
            config=self.config,
            tracking_log=tracking_log,
        )


def _default_loader(name: str) -> ScenarioWorld:
    from auranav.world.world import load_world

    world: ScenarioWorld = load_world(name)
    return world


def read_sim_scenario(
    path: str | Path, *, loader: WorldLoader | None = None, base: Path | None = None
) -> SimScenario:
    """Read the simulator part of a YAML scenario file.

    Parameters
    ----------
    path : str or Path
        The YAML file.
    loader : callable or None
        Loads the ``world`` entry; default ``auranav.world.load_world``.
    base : Path or None
        Folder against which a relative world path is resolved; default the file's folder.

    Returns
    -------
    SimScenario
    """
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as error:
        raise InputError(f"cannot read scenario {file}: {error.strerror}") from error
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise InputError(f"scenario {file} is not valid YAML: {error}") from error
    return parse_sim_scenario(
        data, where=str(file), loader=loader, base=base if base is not None else file.parent
    )


def parse_sim_scenario(
    data: Any,
    *,
    where: str = "scenario",
    loader: WorldLoader | None = None,
    base: Path | None = None,
    extra_keys: frozenset[str] = frozenset(),
) -> SimScenario:
    """Validate a scenario mapping and load its world.

    Parameters
    ----------
    data : mapping
        The parsed scenario (see the module docstring).
    where : str
        Name of the source for error messages (a file name).
    loader : callable or None
        Loads the ``world`` entry; default ``auranav.world.load_world``.
    base : Path or None
        Folder against which a relative world path that exists is resolved.
    extra_keys : frozenset of str
        Top-level keys that other parts of the scenario format own (accepted, not read here).

    Returns
    -------
    SimScenario
    """
    if not isinstance(data, Mapping):
        raise InputError(f"{where}: a scenario must be a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - _TOP_KEYS - extra_keys)
    if unknown:
        raise InputError(f"{where}: unknown keys {unknown}; expected some of {sorted(_TOP_KEYS)}")
    world_entry = data.get("world")
    if not isinstance(world_entry, str) or not world_entry.strip():
        raise InputError(f"{where}: 'world' must be a world name or a path, got {world_entry!r}")
    if base is not None and (base / world_entry).exists():
        world_entry = str(base / world_entry)
    world = (loader or _default_loader)(world_entry)
    robots = _robots(data.get("robots"), world, where)
    obstacles = tuple(
        _obstacle(item, k, where) for k, item in enumerate(_list(data, "obstacles", where))
    )
    config = _config(data, where)
    seed = data.get("seed")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool) or seed < 0):
        raise InputError(f"{where}: 'seed' must be a non-negative integer, got {seed!r}")
    return SimScenario(world, robots, obstacles, config, seed)


def _list(data: Mapping[str, Any], key: str, where: str) -> list[Any]:
    value = data.get(key)
    if value is None:
        return []
    if not isinstance(value, list):
        raise InputError(f"{where}: '{key}' must be a list, got {type(value).__name__}")
    return value


def _number(item: Mapping[str, Any], key: str, where: str, default: float | None = None) -> float:
    value = item.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{where}: '{key}' must be a finite number, got {value!r}")
    return float(value)


def _check_keys(item: Any, allowed: set[str], where: str) -> Mapping[str, Any]:
    if not isinstance(item, Mapping):
        raise InputError(f"{where}: expected a mapping, got {item!r}")
    unknown = sorted(set(item) - allowed)
    if unknown:
        raise InputError(f"{where}: unknown keys {unknown}; expected some of {sorted(allowed)}")
    return item


def _robots(items: Any, world: ScenarioWorld, where: str) -> tuple[RobotSpec, ...]:
    if not isinstance(items, list) or not items:
        raise InputError(f"{where}: 'robots' must be a non-empty list, got {items!r}")
    tags = list(world.tags)
    by_id = {int(t.id): t for t in tags}
    by_station = {normalise_station_name(t.station): t for t in tags if t.station}
    robots = []
    for k, raw in enumerate(items):
        entry = f"{where}: robots[{k}]"
        item = _check_keys(raw, {"name", "x_m", "y_m", "heading_deg", "station", "tag"}, entry)
        name = item.get("name")
        if not isinstance(name, str):
            raise InputError(f"{entry}: 'name' must be a string, got {name!r}")
        entry = f"{where}: robot {name!r}"
        given = [key for key in ("station", "tag", "x_m") if key in item]
        if len(given) != 1 or ("x_m" in item) != ("y_m" in item):
            raise InputError(f"{entry}: give exactly one of 'station', 'tag' or 'x_m' and 'y_m'")
        heading = math.radians(_number(item, "heading_deg", entry, 0.0))
        if "station" in item:
            station = item["station"]
            if isinstance(station, int) and not isinstance(station, bool):
                tag = by_id.get(station)
            elif isinstance(station, str):
                tag = by_station.get(normalise_station_name(station))
                if tag is None and station.strip().isdigit():
                    tag = by_id.get(int(station))
            else:
                tag = None
            if tag is None or (tag.station is None):
                names = ", ".join(t.station for t in tags if t.station) or "none"
                raise InputError(f"{entry}: unknown station {station!r}; stations: {names}")
            x, y = tag.x_m, tag.y_m
        elif "tag" in item:
            tag_id = item["tag"]
            if tag_id not in by_id:
                raise InputError(f"{entry}: unknown tag {tag_id!r}; tags: {sorted(by_id)}")
            x, y = by_id[tag_id].x_m, by_id[tag_id].y_m
        else:
            x, y = _number(item, "x_m", entry), _number(item, "y_m", entry)
        robots.append(RobotSpec(name, float(x), float(y), heading))
    return tuple(robots)


def _obstacle(raw: Any, k: int, where: str) -> Obstacle:
    entry = f"{where}: obstacles[{k}]"
    if not isinstance(raw, Mapping):
        raise InputError(f"{entry}: expected a mapping, got {raw!r}")
    kind = raw.get("type")
    name = raw.get("name", f"obstacle{k}")
    if not isinstance(name, str):
        raise InputError(f"{entry}: 'name' must be a string, got {name!r}")
    if kind == "box":
        item = _check_keys(
            raw, {"type", "name", "x_m", "y_m", "length_m", "width_m", "yaw_deg"}, entry
        )
        return BoxObstacle(
            name,
            _number(item, "x_m", entry),
            _number(item, "y_m", entry),
            _number(item, "length_m", entry),
            _number(item, "width_m", entry),
            math.radians(_number(item, "yaw_deg", entry, 0.0)),
        )
    if kind == "cylinder":
        item = _check_keys(raw, {"type", "name", "x_m", "y_m", "radius_m"}, entry)
        return CylinderObstacle(
            name,
            _number(item, "x_m", entry),
            _number(item, "y_m", entry),
            _number(item, "radius_m", entry),
        )
    raise InputError(f"{entry}: 'type' must be 'box' or 'cylinder', got {kind!r}")


def _section(data: Mapping[str, Any], key: str, cls: type, where: str) -> Any:
    value = data.get(key)
    if value is None:
        return cls()
    names = {f.name for f in fields(cls)}
    item = _check_keys(value, names, f"{where}: {key}")
    try:
        return cls(**item)
    except TypeError as error:
        raise InputError(f"{where}: {key}: {error}") from error


def _config(data: Mapping[str, Any], where: str) -> SimConfig:
    noise_entry = data.get("noise", True)
    if isinstance(noise_entry, bool):
        noise = NoiseConfig(enabled=noise_entry)
    else:
        noise = _section(data, "noise", NoiseConfig, where)
    rates = _section(data, "rates", RateConfig, where)
    drive = _section(data, "drive", DriveConfig, where)
    policy = data.get("collisions", "stop")
    if policy not in ("stop", "continue"):
        raise InputError(f"{where}: 'collisions' must be 'stop' or 'continue', got {policy!r}")
    timeout = data.get("command_timeout_s", 0.3)
    if timeout is not None:
        timeout = _number(data, "command_timeout_s", where, 0.3)
    return SimConfig(
        rates=rates, drive=drive, noise=noise, command_timeout_s=timeout, on_collision=policy
    )
