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
    parking: true              # optional: the planner parks robots without orders (default)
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

from auranav.bus.zenoh_config import (
    DEFAULT_HUB_ENDPOINT,
    ENV_PASSWORD,
    ENV_ROOT_CA,
    ENV_USER,
    ZenohSettings,
)
from auranav.bus.zenoh_security import HubSecurity, fleet_publishers, read_credentials
from auranav.errors import InputError, UsageError
from auranav.runtime.nodes import NODE_KINDS, NodeSpec
from auranav.runtime.processes import check_niceness
from auranav.validation import (
    Count,
    Flag,
    NonNegativeFloat,
    PositiveFloat,
    PositiveInt,
    Text,
    config_model,
    read_yaml,
    validate,
)

DEFAULT_MACHINE = "local"
"""Name of the machine profile used when a file lists none."""


@config_model
class SecurityEntry:
    """A machine profile's ``security``: TLS files, the credentials, optional publishing rights.

    Paths are relative to the launch file. Without ``publishers`` the fleet's default applies
    (:func:`~auranav.bus.zenoh_security.fleet_publishers`): a robot's controller nodes (their
    node names are their users) alone publish its ``cmd_vel``, the sim node its sensors.
    """

    certificate: Text
    private_key: Text
    root_ca: Text
    credentials: Text
    publishers: dict[Text, tuple[Text, ...]] | None = None


@config_model
class MachineEntry:
    """A ``machines`` entry of a launch file: where the hub listens, which hubs it links to."""

    hub: Text = DEFAULT_HUB_ENDPOINT
    connect: tuple[Text, ...] = ()
    zenoh_config: Text | None = None
    security: SecurityEntry | None = None


@config_model
class NodeEntry:
    """A ``nodes`` entry of a launch file (``kind`` is checked against the node kinds)."""

    kind: Text
    robot: Text | None = None
    schemas: Text | tuple[Text, ...] = ()
    machine: Text | None = None
    name: Text | None = None
    nice: Any = None


@config_model
class LaunchFileEntry:
    """A launch file as written (see the module docstring); entries are checked one by one."""

    nodes: tuple[Any, ...]
    scenario: Text = "default"
    robots: PositiveInt | None = None
    seed: Count | None = None
    speed: PositiveFloat = 1.0
    data_dir: Text = "data"
    grace_s: PositiveFloat = 3.0
    nice: Any = None
    machines: dict[Text, Any] | None = None
    outage_limit_s: NonNegativeFloat = 0.0
    parking: Flag = True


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
    where_file = str(path)
    entry: LaunchFileEntry = validate(
        LaunchFileEntry, read_yaml(path, "launch file"), where=where_file
    )
    scenario = entry.scenario
    base = path.parent
    if scenario.endswith((".yaml", ".yml")) and not Path(scenario).is_absolute():
        scenario = str(base / scenario)
    robots, seed, speed, grace_s = entry.robots, entry.seed, entry.speed, entry.grace_s
    if not 0 < grace_s <= 60:
        raise InputError(f"{path}: grace_s must be in (0, 60], got {grace_s!r}")
    nice = _niceness(entry.nice, f"{path}: nice")
    outage = entry.outage_limit_s
    data_dir = Path(entry.data_dir)
    if not data_dir.is_absolute():
        data_dir = base / data_dir
    machines: dict[str, MachineProfile] = {}
    guarded: dict[str, MachineEntry] = {}
    for name, raw in (entry.machines or {DEFAULT_MACHINE: {}}).items():
        where = f"{path}: machine {name!r}"
        machine_entry: MachineEntry = validate(MachineEntry, raw or {}, where=where)
        config = machine_entry.zenoh_config
        if machine_entry.security is not None:
            guarded[name] = machine_entry
            continue  # settled once the nodes (the users) are known
        try:
            settings = ZenohSettings(
                hub=machine_entry.hub,
                role="hub",
                connect=machine_entry.connect,
                config_file=None if config is None else base / config,
            )
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
        machines[name] = MachineProfile(name, settings)
    items = entry.nodes
    if not items:
        raise InputError(f"{path}: nodes must be a non-empty list")
    machine_names = list(entry.machines or {DEFAULT_MACHINE: {}})
    first = machine_names[0]
    launch = LaunchFile(path, machines, grace_s=grace_s, nice=nice)
    robot_names: list[str] | None = None
    for index, raw_item in enumerate(items):
        where = f"{path}: node {index + 1}"
        item: NodeEntry = validate(NodeEntry, raw_item, where=where)
        kind = item.kind
        if kind not in NODE_KINDS or kind == "hub":
            raise InputError(
                f"{where}: kind must be one of sim, controller, planner, sequencer, got {kind!r} "
                "(the launcher is the hub)"
            )
        machine = item.machine if item.machine is not None else first
        if machine not in machine_names:
            raise InputError(f"{where}: unknown machine {machine!r}")
        schemas = (item.schemas,) if isinstance(item.schemas, str) else item.schemas
        robot = item.robot
        targets: list[str | None] = [robot]
        if robot == "all":
            if robot_names is None:
                probe = NodeSpec("sim", scenario=scenario, robots=robots, seed=seed)
                try:
                    robot_names = [r.name for r in probe.load_scenario().robots]
                except (InputError, UsageError) as exc:
                    raise InputError(f"{path}: 'scenario': {exc}") from None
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
                    name=item.name if len(targets) == 1 else None,
                    nice=_niceness(item.nice if item.nice is not None else nice, f"{where}: nice"),
                    outage_limit_s=float(outage),
                    parking=entry.parking,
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
    for name, machine_entry in guarded.items():
        where = f"{path}: machine {name!r}"
        try:
            settings = ZenohSettings(
                hub=machine_entry.hub,
                role="hub",
                connect=machine_entry.connect,
                security=_hub_security(machine_entry, launch.nodes, base),
            )
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
        machines[name] = MachineProfile(name, settings)
    ordered = {name: machines[name] for name in machine_names}  # file order
    machines.clear()
    machines.update(ordered)
    return launch


def _hub_security(
    machine: MachineEntry, nodes: list[tuple[str, NodeSpec]], base: Path
) -> HubSecurity:
    """Return the guard of a machine profile; every node of the fleet must have a login."""
    entry = machine.security
    assert entry is not None
    credentials = base / entry.credentials
    users = read_credentials(credentials)
    missing = [spec.node_name for _, spec in nodes if spec.node_name not in users]
    if missing:
        raise InputError(f"security: nodes {missing} have no user:password line in {credentials}")
    publishers = entry.publishers
    if publishers is None:
        controllers: dict[str, list[str]] = {}
        for _, spec in nodes:
            if spec.kind == "controller" and spec.robot is not None:
                controllers.setdefault(spec.robot, []).append(spec.node_name)
        simulator = [spec.node_name for _, spec in nodes if spec.kind == "sim"]
        publishers = fleet_publishers(sorted(controllers), controllers, simulator)
    return HubSecurity(
        certificate=base / entry.certificate,
        private_key=base / entry.private_key,
        root_ca=base / entry.root_ca,
        credentials=credentials,
        publishers=publishers,
    )


def node_login_env(settings: ZenohSettings, node_name: str) -> dict[str, str]:
    """Return the environment a node of a guarded hub logs in with ({} for an open hub).

    Parameters
    ----------
    settings : ZenohSettings
        The machine's hub settings.
    node_name : str
        The node (its user name).

    Returns
    -------
    dict of str to str
        ``$AURANAV_ZENOH_USER``, ``$AURANAV_ZENOH_PASSWORD``, ``$AURANAV_ZENOH_ROOT_CA``.
    """
    security = settings.security
    if security is None:
        return {}
    password = read_credentials(security.credentials)[node_name]
    return {ENV_USER: node_name, ENV_PASSWORD: password, ENV_ROOT_CA: str(security.root_ca)}
