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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

from auranav.errors import InputError, UsageError
from auranav.fields.grid_frame import GridFrame
from auranav.sim.config import CollisionPolicy, DriveConfig, NoiseConfig, RateConfig, SimConfig
from auranav.sim.obstacles import BoxObstacle, CylinderObstacle, Obstacle
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim
from auranav.sim.tracking_log import TrackingLog
from auranav.validation import (
    Count,
    Number,
    PositiveFloat,
    StrictInt,
    Text,
    config_model,
    read_yaml,
    validate,
)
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


@config_model
class RobotEntry:
    """One ``robots`` entry of a scenario file: a name and exactly one way to place it.

    Parameters
    ----------
    name : str
        Robot name.
    station : str or int or None
        Start on this station (name in any spelling, or its tag id).
    tag : int or None
        Start on this tag.
    x_m, y_m : float or None
        Start at this position, metres.
    heading_deg : float or None
        Start heading, degrees counter-clockwise from +x (None: 0, or along the route out of
        the station in a full scenario).
    """

    name: Text
    station: Text | StrictInt | None = None
    tag: StrictInt | None = None
    x_m: Number | None = None
    y_m: Number | None = None
    heading_deg: Number | None = None


@config_model
class BoxEntry:
    """A box obstacle of a scenario file (``type: box``; angles in degrees)."""

    type: Literal["box"]
    x_m: Number
    y_m: Number
    length_m: Number
    width_m: Number
    yaw_deg: Number = 0.0
    name: Text | None = None


@config_model
class CylinderEntry:
    """A cylinder obstacle of a scenario file (``type: cylinder``)."""

    type: Literal["cylinder"]
    x_m: Number
    y_m: Number
    radius_m: Number
    name: Text | None = None


@config_model
class SimScenarioFile:
    """The simulator part of a scenario file, as written (see the module docstring).

    Parameters
    ----------
    world : str
        A built-in world name or a path.
    robots : tuple of RobotEntry
        At least one.
    seed : int or None
        Seed, >= 0.
    obstacles : tuple
        Mappings with ``type: box`` or ``type: cylinder`` (checked by :class:`BoxEntry`,
        :class:`CylinderEntry`).
    noise : bool or mapping
        ``true``/``false`` switches every term; a mapping gives :class:`NoiseConfig` fields.
    rates, drive : RateConfig, DriveConfig
        Their fields.
    collisions : {"stop", "continue"}
        The collision policy.
    command_timeout_s : float or None
        The command watchdog, None to disable.
    """

    world: Text
    robots: tuple[RobotEntry, ...]
    seed: Count | None = None
    obstacles: tuple[Any, ...] = ()
    noise: Any = True
    rates: RateConfig = field(default_factory=RateConfig)
    drive: DriveConfig = field(default_factory=DriveConfig)
    collisions: CollisionPolicy = "stop"
    command_timeout_s: PositiveFloat | None = 0.3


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
    data = read_yaml(file, "scenario")
    return parse_sim_scenario(
        data, where=str(file), loader=loader, base=base if base is not None else file.parent
    )


def parse_sim_scenario(
    data: Any,
    *,
    where: str = "scenario",
    loader: WorldLoader | None = None,
    base: Path | None = None,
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

    Returns
    -------
    SimScenario
    """
    entry: SimScenarioFile = validate(SimScenarioFile, data, where=where)
    return build_sim_scenario(entry, where=where, loader=loader, base=base)


def build_sim_scenario(
    entry: SimScenarioFile,
    *,
    where: str,
    loader: WorldLoader | None = None,
    base: Path | None = None,
) -> SimScenario:
    """Load the world of a validated scenario file and place its robots and obstacles.

    Parameters
    ----------
    entry : SimScenarioFile
        The validated file (a full scenario's model derives from it).
    where : str
        Name of the source for error messages (a file name).
    loader : callable or None
        Loads the ``world`` entry; default ``auranav.world.load_world``.
    base : Path or None
        Folder against which a relative world path that exists is resolved.

    Returns
    -------
    SimScenario

    Raises
    ------
    InputError
        An unknown station or tag, a robot placed twice or not at all, a bad obstacle.
    """
    world_entry = entry.world
    if not world_entry.strip():
        raise InputError(f"{where}: 'world' must be a world name or a path, got {world_entry!r}")
    if base is not None and (base / world_entry).exists():
        world_entry = str(base / world_entry)
    try:
        world = (loader or _default_loader)(world_entry)
    except UsageError as error:  # an unknown world name is a bad file here, not a bad command
        raise InputError(f"{where}: 'world': {error}") from None
    robots = _robots(entry.robots, world, where)
    obstacles = tuple(_obstacle(item, k, where) for k, item in enumerate(entry.obstacles))
    return SimScenario(world, robots, obstacles, _config(entry, where), entry.seed)


def _robots(items: Sequence[RobotEntry], world: ScenarioWorld, where: str) -> tuple[RobotSpec, ...]:
    if not items:
        raise InputError(f"{where}: 'robots' must be a non-empty list, got []")
    tags = list(world.tags)
    by_id = {int(t.id): t for t in tags}
    by_station = {normalise_station_name(t.station): t for t in tags if t.station}
    robots = []
    for item in items:
        name = item.name
        entry = f"{where}: robot {name!r}"
        given = [
            key
            for key, value in (("station", item.station), ("tag", item.tag), ("x_m", item.x_m))
            if value is not None
        ]
        if len(given) != 1 or (item.x_m is None) != (item.y_m is None):
            raise InputError(f"{entry}: give exactly one of 'station', 'tag' or 'x_m' and 'y_m'")
        heading = math.radians(item.heading_deg or 0.0)
        if item.station is not None:
            station = item.station
            if isinstance(station, int):
                tag = by_id.get(station)
            else:
                tag = by_station.get(normalise_station_name(station))
                if tag is None and station.strip().isdigit():
                    tag = by_id.get(int(station))
            if tag is None or (tag.station is None):
                names = ", ".join(t.station for t in tags if t.station) or "none"
                raise InputError(f"{entry}: unknown station {station!r}; stations: {names}")
            x, y = tag.x_m, tag.y_m
        elif item.tag is not None:
            if item.tag not in by_id:
                raise InputError(f"{entry}: unknown tag {item.tag!r}; tags: {sorted(by_id)}")
            x, y = by_id[item.tag].x_m, by_id[item.tag].y_m
        else:
            assert item.x_m is not None and item.y_m is not None
            x, y = item.x_m, item.y_m
        robots.append(RobotSpec(name, float(x), float(y), heading))
    return tuple(robots)


def _obstacle(raw: Any, k: int, where: str) -> Obstacle:
    at = f"obstacles[{k}]"
    kind = raw.get("type") if isinstance(raw, Mapping) else None
    if kind == "box":
        box: BoxEntry = validate(BoxEntry, raw, where=where, at=at)
        return BoxObstacle(
            box.name if box.name is not None else f"obstacle{k}",
            box.x_m,
            box.y_m,
            box.length_m,
            box.width_m,
            math.radians(box.yaw_deg),
        )
    if kind == "cylinder":
        pole: CylinderEntry = validate(CylinderEntry, raw, where=where, at=at)
        return CylinderObstacle(
            pole.name if pole.name is not None else f"obstacle{k}",
            pole.x_m,
            pole.y_m,
            pole.radius_m,
        )
    got = kind if isinstance(raw, Mapping) else raw
    raise InputError(f"{where}: {at}: 'type' must be 'box' or 'cylinder', got {got!r}")


def _config(entry: SimScenarioFile, where: str) -> SimConfig:
    noise = entry.noise
    if isinstance(noise, bool):
        noise_config = NoiseConfig(enabled=noise)
    else:
        noise_config = validate(NoiseConfig, noise, where=where, at="noise")
    return SimConfig(
        rates=entry.rates,
        drive=entry.drive,
        noise=noise_config,
        command_timeout_s=entry.command_timeout_s,
        on_collision=entry.collisions,
    )
