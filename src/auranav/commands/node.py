"""``auranav node KIND``: run one component of the fleet as a process on the zenoh bus."""

from __future__ import annotations

import argparse
from pathlib import Path

from auranav.commands.zenoh_options import add_zenoh_arguments, zenoh_settings
from auranav.errors import UsageError


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``node`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "node",
        help="run one component (hub, sim, controller, planner, sequencer) as a process over zenoh",
        description="Run one component of the fleet as a process on the zenoh bus: the hub "
        "(zenoh router), the simulator on the wall clock, a robot's schema controller (all "
        "motor schemas or --schemas a subset, e.g. one), the mission planner (with the plan "
        "sequencers, or --remote-sequencers), or one robot's plan sequencer (--robot R). "
        "Stops cleanly on SIGTERM or Ctrl-C.",
    )
    p.add_argument("kind", help="hub, sim, controller, planner or sequencer")
    p.add_argument("--scenario", default="default", help="built-in scenario or YAML file")
    p.add_argument("--robots", type=int, metavar="N", help="robots amiro1..N")
    p.add_argument("--seed", type=int, metavar="S", help="override the scenario's seed")
    p.add_argument("--robot", metavar="R", help="the robot of a controller or sequencer")
    p.add_argument(
        "--schemas", metavar="LIST", help="comma-separated schema ids a controller hosts"
    )
    p.add_argument("--speed", type=float, default=1.0, help="wall-clock speed factor (1)")
    p.add_argument("--data-dir", default="data", help="the planner's order store directory")
    p.add_argument("--name", help="node name (default from kind, robot and schemas)")
    p.add_argument(
        "--outage-limit",
        type=float,
        default=0.0,
        metavar="S",
        help="planner or sequencer: fail a robot's running order once its motor schemas are "
        "unreachable (process or link down) for S seconds (default 0: no limit)",
    )
    p.add_argument(
        "--remote-sequencers",
        action="store_true",
        help="planner only: the plan sequencers run as 'sequencer' nodes (driven over the bus)",
    )
    p.add_argument(
        "--no-parking",
        dest="parking",
        action="store_false",
        help="planner only: robots without orders stay where they are (default: they leave "
        "spurs and stations a running order needs, as in 'auranav run')",
    )
    p.add_argument(
        "--connect",
        action="append",
        metavar="ENDPOINT",
        help="hub only: the hub of another machine to link to (repeatable)",
    )
    p.add_argument("--quiet", action="store_true", help="log warnings only")
    add_zenoh_arguments(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run the node until SIGTERM/SIGINT.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        Exit code.
    """
    import logging

    from auranav.runtime.node_host import configure_logging
    from auranav.runtime.nodes import NODE_KINDS, NodeSpec, build_node

    if args.kind not in NODE_KINDS:
        raise UsageError(f"unknown node kind {args.kind!r}; kinds: {', '.join(NODE_KINDS)}")
    if args.robots is not None and args.robots < 1:
        raise UsageError(f"--robots must be >= 1, got {args.robots}")
    configure_logging(logging.WARNING if args.quiet else logging.INFO)
    schemas = tuple(s.strip() for s in args.schemas.split(",") if s.strip()) if args.schemas else ()
    spec = NodeSpec(
        kind=args.kind,
        scenario=args.scenario,
        robots=args.robots,
        seed=args.seed,
        robot=args.robot,
        schemas=schemas,
        speed=args.speed,
        data_dir=Path(args.data_dir),
        name=args.name,
        outage_limit_s=args.outage_limit,
        remote_sequencers=args.remote_sequencers,
        parking=args.parking,
    )
    host = build_node(spec, zenoh_settings(args))
    return host.run()
