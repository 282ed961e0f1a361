"""The ``auranav`` command line: argparse entry point only.

Each subcommand lives in its own module under :mod:`auranav.commands` and exposes
``register(subparsers)``, which adds its parser and sets ``handler`` (a function taking the parsed
arguments and returning an exit code). Exit codes: 0 success, 1 failed work, 2 usage error.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from auranav import __version__
from auranav.errors import AuranavError, UsageError
from auranav.runtime.parent_watch import watch_parent

COMMAND_MODULES: tuple[str, ...] = (
    "auranav.commands.shapes",
    "auranav.commands.fields",
    "auranav.commands.run",
    "auranav.commands.world",
    "auranav.commands.node",
    "auranav.commands.launch",
    "auranav.commands.order",
    "auranav.commands.status",
    "auranav.commands.record",
    "auranav.commands.view",
    "auranav.commands.ros",
    "auranav.commands.tune",
)
"""The subcommand modules, in the order ``auranav --help`` lists them."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors exit 2 with one line, as argparse's do."""


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """Return the parser of every subcommand, or of one.

    Parameters
    ----------
    command : str, optional
        Register only this subcommand's module (its imports are the only ones paid: ``world
        check`` does not load the simulator, the web view or the ROS bridge); every one when
        omitted or unknown (``auranav --help`` lists them all, a mistyped one is told the
        choices).

    Returns
    -------
    argparse.ArgumentParser
        The top-level parser; ``handler`` is set on the namespace of each subcommand.
    """
    parser = _Parser(
        prog="auranav",
        description="Behaviour-based potential-field navigation of AMiRo fleets on line networks.",
    )
    parser.add_argument("--version", action="version", version=f"auranav {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    subparsers.required = True
    chosen = [name for name in COMMAND_MODULES if name.rsplit(".", 1)[1] == command]
    for name in chosen or COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def _command_of(argv: Sequence[str]) -> str | None:
    """Return the subcommand named in ``argv`` (its first word that is no option), if any."""
    for word in argv:
        if not word.startswith("-"):
            return word
        if word in ("-h", "--help", "--version"):
            return None
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments without the program name; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success, 1 when the work failed, 2 for a usage error.
    """
    watch_parent()
    words = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(_command_of(words))
    args = parser.parse_args(words)
    try:
        code: int = args.handler(args)
    except UsageError as error:
        parser.exit(2, f"auranav {args.command}: error: {error}\n")
    except AuranavError as error:
        print(f"auranav {args.command}: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"auranav {args.command}: interrupted", file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
