"""Gymnasium environments over the whole stack: ``auranav/FollowLine-v0``, ``auranav/Fleet-v0``.

Importing this package registers both with gymnasium::

    import gymnasium
    import auranav.gym  # noqa: F401 (registers the environments)

    env = gymnasium.make("auranav/FollowLine-v0")                  # route_lap, gains
    env = gymnasium.make("auranav/FollowLine-v0", action="drive")   # (v, omega) instead
    envs = gymnasium.make_vec("auranav/Fleet-v0", num_envs=2, vectorization_mode="sync")

(``gymnasium.make("auranav.gym:auranav/FollowLine-v0")`` imports it by itself.)
"""

from __future__ import annotations

import gymnasium

from auranav.gym.fleet import FleetEnv
from auranav.gym.follow_line import FollowLineEnv

FOLLOW_LINE_ID = "auranav/FollowLine-v0"
"""Registered id of :class:`FollowLineEnv`."""
FLEET_ID = "auranav/Fleet-v0"
"""Registered id of :class:`FleetEnv`."""


def register_envs() -> None:
    """Register both environments with gymnasium (again harmlessly)."""
    registry = gymnasium.envs.registration.registry
    for env_id, entry in (
        (FOLLOW_LINE_ID, "auranav.gym.follow_line:FollowLineEnv"),
        (FLEET_ID, "auranav.gym.fleet:FleetEnv"),
    ):
        if env_id not in registry:
            gymnasium.register(id=env_id, entry_point=entry, disable_env_checker=False)


register_envs()

__all__ = ["FLEET_ID", "FOLLOW_LINE_ID", "FleetEnv", "FollowLineEnv", "register_envs"]
