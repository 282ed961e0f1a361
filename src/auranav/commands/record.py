"""``auranav record FILE``: record a running distributed fleet (the recorder node)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from auranav.commands.zenoh_options import add_zenoh_arguments, zenoh_settings
from auranav.errors import UsageError
from auranav.scenario.recorder import RECORD_RATE_HZ, RECORDING_SUFFIXES


def add_fleet_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options that say which fleet runs: scenario, robots, seed, speed.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    """
    parser.add_argument(
        "--scenario",
        default="default",
        help="the scenario the fleet runs (its launch file's scenario; default: default)",
    )
    parser.add_argument("--robots", type=int, metavar="N", help="as the fleet's --robots")
    parser.add_argument("--seed", type=int, metavar="S", help="as the fleet's --seed")
    parser.add_argument(
        "--speed", type=float, default=1.0, metavar="K", help="the fleet's speed factor"
    )
    add_zenoh_arguments(parser)


def remote_fleet(args: argparse.Namespace, name: str):  # type: ignore[no-untyped-def]
    """Return a :class:`~auranav.runtime.remote_fleet.RemoteFleet` for the parsed options.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of :func:`add_fleet_arguments`.
    name : str
        Node name of the client.

    Returns
    -------
    RemoteFleet
    """
    from auranav.runtime.nodes import NodeSpec
    from auranav.runtime.remote_fleet import RemoteFleet

    if not (math.isfinite(args.speed) and 0 < args.speed <= 100):
        raise UsageError(f"--speed must be in (0, 100], got {args.speed}")
    spec = NodeSpec("hub", scenario=args.scenario, robots=args.robots, seed=args.seed)
    return RemoteFleet(zenoh_settings(args), spec.load_scenario(), speed=args.speed, name=name)


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``record`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "record",
        help="record a running fleet to an MCAP file (opens in Foxglove)",
        description="Join the running fleet's hub, watch every robot (tracking fixes, motor "
        "actions, plan states, sensors) and the orders, and write them to FILE until Ctrl-C, "
        "SIGTERM or --duration. The file is moved into place when the recording ends.",
    )
    p.add_argument("file", help="output file (.mcap)")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    p.add_argument(
        "--rate", type=float, default=RECORD_RATE_HZ, metavar="HZ", help="frames per second"
    )
    add_fleet_arguments(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Record until Ctrl-C, SIGTERM or the duration.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0 when a recording was written.
    """
    from auranav.runtime.stop_signals import stopped_by_signals
    from auranav.scenario.recorder import Recorder, open_output

    path = Path(args.file)
    if path.suffix.lower() not in RECORDING_SUFFIXES:
        raise UsageError(
            f"FILE must be a {' or '.join(RECORDING_SUFFIXES)} file, got {args.file!r}"
        )
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f"--duration must be > 0, got {args.duration}")
    fleet = remote_fleet(args, "recorder")
    try:
        recorder = Recorder(
            fleet.bus,
            fleet.scene,
            [open_output(path)],
            observer=fleet.observer,
            poses=fleet.poses,
            orders=fleet.orders.orders,
            reservations=fleet.reservations,
            rate_hz=args.rate,
        )
        recorder.add_to(fleet.executor)
        # Ctrl-C or SIGTERM ends the recording as its duration does: the file is kept
        with recorder, stopped_by_signals(fleet.executor.stop):
            print(f"recording {path} (Ctrl-C or SIGTERM ends it)", flush=True)
            if args.duration is None:
                fleet.executor.spin()
            else:
                fleet.executor.run_for(args.duration * args.speed)
    finally:
        fleet.close()
    print(f"wrote {path} ({recorder.frames} frames)")
    return 0
