"""Launch files: a whole fleet (which component, which robot, which machine) in one YAML file.

::

    scenario: default          # every node loads the same scenario (world, robots, presets)
    robots: 3                  # optional: amiro1..N, as 'auranav run --robots'
    seed: 2                    # optional
    speed: 1.0                 # wall-clock speed factor of every node
    data_dir: data             # the planner's order store
    grace_s: 3                 # SIGTERM -> SIGKILL grace period on shutdown
    nice: -5                   # optional: niceness of the launcher (the hub) and default of nodes
    outage_limit_s: 10         # optional: a robot's order fails once its schemas are unreachable
                               # (process or link down) this long; default: no limit
    machines:                  # machine profiles (default: one, 'local', loopback only)
      local: {hub: tcp/127.0.0.1:7477}
      # robotpc: {hub: tcp/0.0.0.0:7477, connect: [tcp/192.168.1.10:7477]}
    nodes:
      - {kind: sim, nice: -10}                          # the simulator must never starve
      - {kind: planner}
      - {kind: controller, robot: all}                  # one controller per robot
      - {kind: sequencer, robot: all}                   # optional: plan sequencers of their own
      - {kind: controller, robot: amiro1, schemas: [stay_on_path], machine: local}

``robot: all`` expands to one node per robot of the scenario. With ``sequencer`` nodes (each
robot's plan sequencer in a process of its own, so a planner crash leaves the robots driving
their plans) the planner drives them over the bus. ``auranav launch FILE --machine
NAME`` starts the nodes of one profile on this machine, with its hub (the launcher itself)
listening on the profile's ``hub`` endpoint and linked to the ``connect`` endpoints (the hubs
of the other machines).

``nice`` (absolute, -20..19) sets process priorities: on a loaded machine a starved simulator
or hub makes sensor topics go stale and the schemas fail the order, so give them (and the
controllers) a lower niceness than the load. A lower niceness than the launcher's own needs
root or CAP_SYS_NICE; without it the nodes run at the inherited niceness (with a warning).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from auranav.bus.zenoh_config import DEFAULT_HUB_ENDPOINT, ZenohSettings
from auranav.errors import InputError
from auranav.runtime.nodes import NODE_KINDS, NodeSpec
from auranav.runtime.processes import check_niceness

DEFAULT_MACHINE = "local"
"""Name of the machine profile used when a file lists none."""
_TOP_KEYS = {
    "scenario",
    "robots",
    "seed",
    "speed",
    "data_dir",
    "grace_s",
    "nice",
    "outage_limit_s",
    "machines",
    "nodes",
}
_NODE_KEYS = {"kind", "robot", "schemas", "machine", "name", "nice"}
_MACHINE_KEYS = {"hub", "connect", "zenoh_config"}


@dataclass(frozen=True)
class MachineProfile:
    """Where one machine's hub listens and which other hubs it links to.

    Parameters
    ----------
    name : str
        Profile name.
    settings : ZenohSettings
        The hub's settings (role ``hub``).
    """

    name: str
    settings: ZenohSettings


@dataclass(frozen=True)
class LaunchFile:
    """A parsed launch file.

    Parameters
    ----------
    source : Path
        The file.
    machines : dict
        Profile name -> profile.
    nodes : list of (machine, NodeSpec)
        Every node with its machine, ``robot: all`` expanded.
    grace_s : float
        Shutdown grace period, seconds.
    nice : int or None
        Niceness of the launcher (the hub) and default of the nodes (None: inherited).
    """

    source: Path
    machines: dict[str, MachineProfile]
    nodes: list[tuple[str, NodeSpec]] = field(default_factory=list)
    grace_s: float = 3.0
    nice: int | None = None

    def with_data_dir(self, data_dir: Path) -> LaunchFile:
        """Return this launch with every node's ``data_dir`` replaced (``--data-dir``).

        Parameters
        ----------
        data_dir : Path
            The planner's order store directory.

        Returns
        -------
        LaunchFile
            A copy.
        """
        nodes = [(where, replace(spec, data_dir=data_dir)) for where, spec in self.nodes]
        return replace(self, nodes=nodes)

    def nodes_of(self, machine: str) -> list[NodeSpec]:
        """Return the nodes of one machine.

        Parameters
        ----------
        machine : str
            Profile name.

        Returns
        -------
        list of NodeSpec
            In file order.
        """
        if machine not in self.machines:
            raise InputError(
                f"{self.source}: no machine {machine!r}; machines: {', '.join(self.machines)}"
            )
        return [spec for where, spec in self.nodes if where == machine]


def _mapping(value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise InputError(f"{where} must be a mapping, got {type(value).__name__}")
    return value


def _unknown(data: dict[str, Any], allowed: set[str], where: str) -> None:
    extra = sorted(set(data) - allowed)
    if extra:
        raise InputError(f"{where}: unknown key {extra[0]!r}; keys: {', '.join(sorted(allowed))}")


def _niceness(value: Any, where: str) -> int | None:
    return None if value is None else check_niceness(value, where)


def load_launch_file(path: Path) -> LaunchFile:
    """Read and check a launch file.

    Parameters
    ----------
    path : Path
        The YAML file.

    Returns
    -------
    LaunchFile
        Parsed, robots expanded, every node checked.

    Raises
    ------
    InputError
        Naming the file and the offending entry.
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read launch file {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise InputError(f"{path} is not valid YAML: {exc}") from None
    data = _mapping(data, str(path))
    _unknown(data, _TOP_KEYS, str(path))
    scenario = str(data.get("scenario", "default"))
    base = path.parent
    if scenario.endswith((".yaml", ".yml")) and not Path(scenario).is_absolute():
        scenario = str(base / scenario)
    robots = data.get("robots")
    if robots is not None and (type(robots) is not int or robots < 1):
        raise InputError(f"{path}: robots must be a positive integer, got {robots!r}")
    seed = data.get("seed")
    if seed is not None and (type(seed) is not int or seed < 0):
        raise InputError(f"{path}: seed must be an integer >= 0, got {seed!r}")
    speed = float(data.get("speed", 1.0))
    grace_s = float(data.get("grace_s", 3.0))
    if not 0 < grace_s <= 60:
        raise InputError(f"{path}: grace_s must be in (0, 60], got {grace_s!r}")
    nice = _niceness(data.get("nice"), f"{path}: nice")
    outage = data.get("outage_limit_s", 0.0)
    if isinstance(outage, bool) or not isinstance(outage, int | float) or not outage >= 0:
        raise InputError(f"{path}: outage_limit_s must be a number of seconds >= 0, got {outage!r}")
    data_dir = Path(str(data.get("data_dir", "data")))
    if not data_dir.is_absolute():
        data_dir = base / data_dir
    machines: dict[str, MachineProfile] = {}
    for name, entry in _mapping(data.get("machines") or {DEFAULT_MACHINE: {}}, "machines").items():
        where = f"{path}: machine {name!r}"
        entry = _mapping(entry or {}, where)
        _unknown(entry, _MACHINE_KEYS, where)
        connect = entry.get("connect") or []
        if not isinstance(connect, list):
            raise InputError(f"{where}: connect must be a list of endpoints")
        config = entry.get("zenoh_config")
        try:
            settings = ZenohSettings(
                hub=str(entry.get("hub", DEFAULT_HUB_ENDPOINT)),
                role="hub",
                connect=tuple(str(c) for c in connect),
                config_file=None if config is None else base / str(config),
            )
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
        machines[str(name)] = MachineProfile(str(name), settings)
    items = data.get("nodes")
    if not isinstance(items, list) or not items:
        raise InputError(f"{path}: nodes must be a non-empty list")
    first = next(iter(machines))
    launch = LaunchFile(path, machines, grace_s=grace_s, nice=nice)
    robot_names: list[str] | None = None
    for index, item in enumerate(items):
        where = f"{path}: node {index + 1}"
        item = _mapping(item, where)
        _unknown(item, _NODE_KEYS, where)
        kind = item.get("kind")
        if kind not in NODE_KINDS or kind == "hub":
            raise InputError(
                f"{where}: kind must be one of sim, controller, planner, sequencer, got {kind!r} "
                "(the launcher is the hub)"
            )
        machine = str(item.get("machine", first))
        if machine not in machines:
            raise InputError(f"{where}: unknown machine {machine!r}")
        schemas = item.get("schemas") or []
        if isinstance(schemas, str):
            schemas = [schemas]
        robot = item.get("robot")
        targets: list[str | None] = [None if robot is None else str(robot)]
        if robot == "all":
            if robot_names is None:
                probe = NodeSpec("sim", scenario=scenario, robots=robots, seed=seed)
                robot_names = [r.name for r in probe.load_scenario().robots]
            targets = list(robot_names)
        for target in targets:
            try:
                spec = NodeSpec(
                    kind=str(kind),
                    scenario=scenario,
                    robots=robots,
                    seed=seed,
                    robot=target,
                    schemas=tuple(str(s) for s in schemas),
                    speed=speed,
                    data_dir=data_dir,
                    name=item.get("name") if len(targets) == 1 else None,
                    nice=_niceness(item.get("nice", nice), f"{where}: nice"),
                    outage_limit_s=float(outage),
                )
            except InputError as exc:
                raise InputError(f"{where}: {exc}") from None
            launch.nodes.append((machine, spec))
    if any(spec.kind == "sequencer" for _, spec in launch.nodes):
        launch.nodes[:] = [
            (where, replace(spec, remote_sequencers=True) if spec.kind == "planner" else spec)
            for where, spec in launch.nodes
        ]
    names = [spec.node_name for _, spec in launch.nodes]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate is not None:
        raise InputError(f"{path}: two nodes are named {duplicate!r} (give one a name:)")
    return launch
