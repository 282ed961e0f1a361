"""``auranav status``: the components alive, every robot's plan state, and the orders."""

from __future__ import annotations

import argparse
import json

from auranav.commands.zenoh_options import add_zenoh_arguments, zenoh_settings


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``status`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "status",
        help="list the running fleet's components, robots, plan states and orders",
        description="List the components alive (from their zenoh liveliness tokens), each "
        "robot's plan state and hold, and the mission planner's orders.",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_zenoh_arguments(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Print the status.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        Exit code 0.
    """
    from auranav.bus.zenoh_liveliness import FLEET
    from auranav.runtime.client import PLANNER, FleetClient

    client = FleetClient(zenoh_settings(args), name="status_client")
    try:
        components = sorted(client.components())
        robots = sorted({c.robot for c in components if c.robot != FLEET})
        states = client.plan_states(robots) if robots else {}
        orders = client.orders() if PLANNER in components else []
    finally:
        client.close()
    if args.json:
        print(
            json.dumps(
                {
                    "components": [str(c) for c in components],
                    "robots": {
                        r: {
                            "components": [c.component for c in components if c.robot == r],
                            "state": states[r].state if r in states else None,
                            "hold": states[r].hold if r in states else None,
                        }
                        for r in robots
                    },
                    "orders": [
                        {
                            "id": o.order_id,
                            "robot": o.robot,
                            "station": o.station,
                            "status": o.status.value,
                            "reason": o.reason,
                        }
                        for o in orders
                    ],
                }
            )
        )
        return 0
    print(f"components ({len(components)}):")
    fleet = [c.component for c in components if c.robot == FLEET]
    print(f"  fleet: {', '.join(fleet) or '-'}")
    for robot in robots:
        parts = ", ".join(c.component for c in components if c.robot == robot)
        state = states.get(robot)
        where = (
            f"{state.state}" + (f" (hold: {state.hold})" if state and state.hold else "")
            if state
            else "?"
        )
        print(f"  {robot}: state {where}; {parts}")
    print(f"orders ({len(orders)}):")
    for o in orders:
        reason = f": {o.reason}" if o.reason else ""
        print(f"  {o.order_id:>3} {o.robot} -> {o.station}: {o.status.value}{reason}")
    return 0
