"""``auranav order ROBOT STATION``: submit an order to the running mission planner, follow it."""

from __future__ import annotations

import argparse

from auranav.commands.zenoh_options import add_zenoh_arguments, zenoh_settings
from auranav.errors import AuranavError


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``order`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "order",
        help="submit a transport order to a running fleet and follow its status",
        description="Submit the order ROBOT -> STATION to the running mission planner (over "
        "zenoh) and print every status change until it ends. Interrupting this command "
        "changes nothing for the fleet: the order stays with the planner.",
    )
    p.add_argument("robot", help="robot name, e.g. amiro1")
    p.add_argument("station", help="station name or tag id, e.g. 'Stock 2' or 2000")
    p.add_argument("--time-limit", type=float, default=0.0, metavar="S", help="order time limit")
    p.add_argument("--no-follow", action="store_true", help="print the order id and return")
    p.add_argument("--timeout", type=float, metavar="S", help="stop following after S seconds")
    add_zenoh_arguments(p)
    p.set_defaults(handler=run)


def _line(report) -> str:  # type: ignore[no-untyped-def]
    from auranav.planning.messages import order_line

    return order_line(report)


def run(args: argparse.Namespace) -> int:
    """Submit and follow.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0 when the order succeeded (or was queued with --no-follow), 1 when it failed.
    """
    from auranav.runtime.client import FleetClient

    client = FleetClient(zenoh_settings(args), name="order_client")
    try:
        report = client.submit(args.robot, args.station, args.time_limit)
        if args.no_follow or report.status.terminal:
            print(_line(report), flush=True)
        else:
            report = client.follow(
                report.order_id, lambda r: print(_line(r), flush=True), timeout_s=args.timeout
            )
    finally:
        client.close()
    if report.status.value == "failed":
        raise AuranavError(_line(report))
    return 0
