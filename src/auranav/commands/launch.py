"""``auranav launch FILE.yaml``: start a whole fleet from one file; Ctrl-C stops it cleanly."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``launch`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "launch",
        help="start a fleet (simulator, planner, controllers) as processes from a YAML file",
        description="Start the nodes of a launch file that belong to this machine, each as "
        "its own process over zenoh, with this process as the machine's hub. Ctrl-C or "
        "SIGTERM stops every node (SIGTERM, then SIGKILL after the grace period).",
    )
    p.add_argument("file", help="the launch file (YAML)")
    p.add_argument("--machine", help="the machine profile to start (default: the first)")
    p.add_argument("--log-dir", default="out/launch", help="directory of the node logs")
    p.add_argument(
        "--data-dir", help="the planner's order store directory (default: the file's data_dir)"
    )
    p.add_argument("--restart", action="store_true", help="restart nodes that end")
    p.add_argument("--quiet", action="store_true", help="do not echo the nodes' output")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Launch and supervise until interrupted.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        Exit code.
    """
    from auranav.runtime.launch_file import load_launch_file
    from auranav.runtime.launcher import Launcher
    from auranav.runtime.node_host import configure_logging

    configure_logging()
    launch = load_launch_file(Path(args.file))
    if args.data_dir:
        launch = launch.with_data_dir(Path(args.data_dir))
    machine = args.machine or next(iter(launch.machines))
    launcher = Launcher(
        launch, machine, log_dir=Path(args.log_dir), restart=args.restart, echo=not args.quiet
    )
    return launcher.run()
