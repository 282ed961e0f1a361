"""``auranav ros bridge|msgs``: the ROS 1 bridge process and auranav's ROS message package."""

from __future__ import annotations

import argparse

from auranav.commands.zenoh_options import add_zenoh_arguments, zenoh_settings
from auranav.errors import UsageError


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``ros`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "ros",
        help="ROS 1: the bridge (sim: our robots in ROS; robot: drive ROS robots), messages",
        description="ROS 1 (Debian's ros-core, python3-rospy, python3-actionlib, ...). "
        "The master is $ROS_MASTER_URI (default http://127.0.0.1:11311), this node "
        "advertises $ROS_IP (default 127.0.0.1).",
    )
    sub = p.add_subparsers(dest="ros_command", metavar="ROS_COMMAND")
    sub.required = True
    b = sub.add_parser(
        "bridge",
        help="run the bridge between an auranav fleet and a ROS master",
        description="Mode sim: auranav's simulated fleet appears in ROS as the AMiRo driver "
        "presents it (/R/cmd_vel, /R/odom + tf, /R/pose, ring, floor, RFID, /R/call_<schema> "
        "actions, /mission/submit|status|cancel services, /clock). Mode robot: auranav's "
        "controllers and planners drive robots that live in ROS (cmd_vel, odom, sensors, map "
        "pose). With --attach (implied by --hub or --zenoh-config) the fleet is one running "
        "over zenoh (auranav launch / auranav node) and the bridge joins it; without, the "
        "bridge hosts the scenario's fleet in its own process. Stops on SIGTERM or Ctrl-C.",
    )
    b.add_argument("--mode", choices=("sim", "robot"), default="sim", help="sim (default) or robot")
    b.add_argument("--scenario", default="default", help="built-in scenario or YAML file")
    b.add_argument(
        "--robots",
        metavar="LIST",
        help="comma-separated robots to bridge, or a number N for amiro1..N (default: all)",
    )
    b.add_argument("--seed", type=int, metavar="S", help="override the scenario's seed")
    b.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="simulated seconds per real second (1); attached: the fleet's speed factor",
    )
    b.add_argument(
        "--no-rfid",
        action="store_true",
        help="mode robot: the robots have no RFID reader; tag reads come from the map pose",
    )
    b.add_argument(
        "--pose-source",
        choices=("topic", "tf"),
        default="topic",
        help="mode robot: map pose from /R/pose (PoseStamped) or tf map -> R/base_link",
    )
    b.add_argument(
        "--attach",
        action="store_true",
        help="join the fleet running over zenoh (its hub: --hub, $AURANAV_ZENOH_HUB or "
        "tcp/127.0.0.1:7477) instead of hosting one here; --scenario, --robots, --seed and "
        "--speed must be the fleet's",
    )
    b.add_argument("--quiet", action="store_true", help="log warnings only")
    add_zenoh_arguments(b)
    b.set_defaults(handler=run_bridge_command)
    m = sub.add_parser(
        "msgs",
        help="generate auranav_msgs for rospy and print the directory to put on PYTHONPATH",
        description="Generate the Python code of auranav's ROS messages, services and actions "
        "(auranav_msgs) with genpy and print the directory to add to PYTHONPATH, e.g. "
        "PYTHONPATH=$(auranav ros msgs) python3 my_client.py",
    )
    m.set_defaults(handler=run_msgs)


def _robots(text: str | None) -> tuple[tuple[str, ...], int | None]:
    if not text:
        return (), None
    if text.strip().isdigit():
        count = int(text)
        if count < 1:
            raise UsageError(f"--robots must be >= 1, got {count}")
        return (), count
    return tuple(r.strip() for r in text.split(",") if r.strip()), None


def run_bridge_command(args: argparse.Namespace) -> int:
    """Run the bridge until SIGTERM/SIGINT.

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

    from auranav.ros.bridge_process import BridgeSpec, run_bridge
    from auranav.runtime.node_host import configure_logging

    configure_logging(logging.WARNING if args.quiet else logging.INFO)
    robots, count = _robots(args.robots)
    spec = BridgeSpec(
        mode=args.mode,
        scenario=args.scenario,
        robots=robots,
        robot_count=count,
        speed=args.speed,
        seed=args.seed,
        rfid=not args.no_rfid,
        pose_source=args.pose_source,
        attach=args.attach or bool(args.hub or args.zenoh_config),
    )
    return run_bridge(spec, zenoh_settings(args) if spec.attach else None)


def run_msgs(args: argparse.Namespace) -> int:
    """Print the directory of the generated ``auranav_msgs`` package.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (none).

    Returns
    -------
    int
        Exit code 0.
    """
    from auranav.ros.message_package import generated_python_dir

    print(generated_python_dir())
    return 0
