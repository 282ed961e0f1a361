"""``auranav view``: the live web view of a running distributed fleet (over zenoh)."""

from __future__ import annotations

import argparse

from auranav.commands.record import add_fleet_arguments, remote_fleet
from auranav.errors import UsageError


def add_server_arguments(parser: argparse.ArgumentParser, prefix: str = "") -> None:
    """Add the web server's options: address, port, HTTPS and credentials.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    prefix : str
        Prefix of every option (``"view-"`` for ``auranav run``).
    """
    from auranav.view.server import DEFAULT_PORT

    parser.add_argument(
        f"--{prefix}host",
        default="127.0.0.1",
        metavar="ADDR",
        help="address to listen on (default 127.0.0.1; beyond loopback needs HTTPS and "
        "credentials)",
    )
    parser.add_argument(
        f"--{prefix}port", type=int, default=DEFAULT_PORT, metavar="PORT", help="TCP port"
    )
    parser.add_argument(f"--{prefix}tls-cert", metavar="PEM", help="HTTPS certificate (chain)")
    parser.add_argument(f"--{prefix}tls-key", metavar="PEM", help="HTTPS private key")
    parser.add_argument(
        f"--{prefix}credentials",
        metavar="FILE",
        help="user:password lines (the hub's credentials file) for HTTP basic authentication",
    )


def build_server(args: argparse.Namespace, feed, prefix: str = ""):  # type: ignore[no-untyped-def]
    """Return the :class:`~auranav.view.server.ViewServer` of the parsed server options.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of :func:`add_server_arguments`.
    feed : FleetFeed
        The fleet.
    prefix : str
        The options' prefix (as given to :func:`add_server_arguments`).

    Returns
    -------
    ViewServer
    """
    from auranav.view.server import ViewServer, read_credentials, tls_context

    name = prefix.replace("-", "_")
    cert, key = getattr(args, f"{name}tls_cert"), getattr(args, f"{name}tls_key")
    if (cert is None) != (key is None):
        raise UsageError(f"--{prefix}tls-cert and --{prefix}tls-key go together")
    credentials_file = getattr(args, f"{name}credentials")
    return ViewServer(
        feed,
        host=getattr(args, f"{name}host"),
        port=getattr(args, f"{name}port"),
        tls=tls_context(cert, key) if cert is not None else None,
        credentials=read_credentials(credentials_file) if credentials_file else None,
    )


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``view`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "view",
        help="live web view of a running fleet: map, robots, vectors, plans, orders",
        description="Join the running fleet's hub and serve a live web page on 127.0.0.1: the "
        "map, every robot with heading, trail, active motor-schema vectors and their sum, the "
        "leg it drives, plan state and hold, and the order table; submit and cancel orders "
        "from the page. For an in-process run use 'auranav run SCENARIO --view'.",
    )
    add_fleet_arguments(p)
    add_server_arguments(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Serve the view until Ctrl-C.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0.
    """
    from auranav.view.fleet_feed import RemoteFeed
    from auranav.view.live_view import LiveView

    fleet = remote_fleet(args, "viewer")
    feed = RemoteFeed(fleet)
    try:
        view = LiveView(feed, build_server(args, feed))
    except BaseException:
        fleet.close()
        raise
    view.start()
    print(f"live view on {view.url} (Ctrl-C stops)", flush=True)
    view.wait()
    return 0
