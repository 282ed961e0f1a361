"""The zenoh connection options of the fleet subcommands: ``--hub``, ``--zenoh-config``."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_zenoh_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--hub`` and ``--zenoh-config`` (shared by node, order and status).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    """
    parser.add_argument(
        "--hub",
        metavar="ENDPOINT",
        help="zenoh endpoint of the hub (default $AURANAV_ZENOH_HUB or tcp/127.0.0.1:7477)",
    )
    parser.add_argument(
        "--zenoh-config",
        metavar="FILE",
        help="zenoh JSON5 configuration file (default $AURANAV_ZENOH_CONFIG); replaces --hub",
    )


def zenoh_settings(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """Return the ZenohSettings of ``--hub``/``--zenoh-config`` and the environment.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with ``hub`` and ``zenoh_config``.

    Returns
    -------
    ZenohSettings
        Member settings.
    """
    from dataclasses import replace

    from auranav.bus.zenoh_config import ZenohSettings

    settings = ZenohSettings.from_env()
    if args.hub:
        settings = replace(settings, hub=args.hub)
    if args.zenoh_config:
        settings = replace(settings, config_file=Path(args.zenoh_config))
    connect = tuple(getattr(args, "connect", None) or ())
    if connect:
        settings = replace(settings, connect=connect)
    return settings
