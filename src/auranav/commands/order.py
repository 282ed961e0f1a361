"""``auranav order ROBOT STATION``: submit an order to the running mission planner, follow it.

``auranav order --cancel ID`` cancels order ID instead (the robot stops where it stands).
"""

from __future__ import annotations

import argparse

from auranav.commands.zenoh_options import add_zenoh_arguments, zenoh_settings
from auranav.errors import AuranavError, UsageError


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
        "changes nothing for the fleet: the order stays with the planner. With --cancel ID, "
        "cancel order ID instead: a queued order leaves the queue, a running one's robot stops "
        "where it stands (its next order starts from there).",
    )
    p.add_argument("robot", nargs="?", help="robot name, e.g. amiro1")
    p.add_argument("station", nargs="?", help="station name or tag id, e.g. 'Stock 2' or 2000")
    p.add_argument("--cancel", type=int, metavar="ID", help="cancel order ID (no ROBOT STATION)")
    p.add_argument("--reason", default="", help="with --cancel: why, kept in the order's report")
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
        0 when the order succeeded (or was queued with --no-follow, or cancelled with
        --cancel), 1 when it failed (or had ended before the cancel).
    """
    from auranav.runtime.client import FleetClient

    if args.cancel is not None:
        if args.robot is not None:
            raise UsageError("--cancel ID takes no ROBOT STATION")
    elif args.robot is None or args.station is None:
        raise UsageError("give ROBOT STATION (or --cancel ID)")
    client = FleetClient(zenoh_settings(args), name="order_client")
    try:
        if args.cancel is not None:
            report = client.cancel(args.cancel, args.reason)
            print(_line(report), flush=True)
            if report.status.value != "cancelled":
                raise AuranavError(f"order {report.order_id} had already ended: {_line(report)}")
            return 0
        report = client.submit(str(args.robot), str(args.station), args.time_limit)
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
