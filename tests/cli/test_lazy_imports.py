"""The command line imports only the chosen subcommand's module (issue 11: world check time)."""

from __future__ import annotations

import subprocess
import sys

PROBE = (
    "import sys; from auranav.cli import build_parser, _command_of; "
    "build_parser(_command_of(sys.argv[1:])); "
    "print(' '.join(sorted(m for m in sys.modules if m.startswith('auranav.'))))"
)


def _loaded(*argv: str) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, check=True
    )
    return set(done.stdout.split())


def test_world_check_loads_neither_the_stack_nor_the_view() -> None:
    loaded = _loaded("world", "check", "aal")
    assert "auranav.commands.world" in loaded
    for heavy in (
        "auranav.commands.run",
        "auranav.view.server",
        "auranav.scenario.recorder",
        "auranav.planning.mission_planner",
        "auranav.sim.simulator",
    ):
        assert heavy not in loaded, heavy


def test_help_and_an_unknown_command_register_every_subcommand() -> None:
    for argv in (("--help",), ("wrld",), ()):
        loaded = _loaded(*argv)
        assert {"auranav.commands.world", "auranav.commands.run", "auranav.commands.view"} <= loaded
