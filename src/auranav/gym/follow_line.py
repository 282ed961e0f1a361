"""``auranav/FollowLine-v0``: one robot on one leg or lap, the whole stack, gains or (v, omega)."""

from __future__ import annotations

from pathlib import Path
from typing import Literal, Unpack, cast

import numpy as np
from gymnasium import spaces

from auranav.errors import InputError
from auranav.gym.stack_env import EnvOptions, StackEnv, check_action, robot_observation_space
from auranav.gym.stack_episode import StackEpisode
from auranav.scenario.spec import Scenario

DRIVE_LIMITS = ((-0.5, -4.0), (0.5, 4.0))
"""Bounds of a (v_mps, omega_radps) action: AMiRo speeds around the presets' limits."""


class FollowLineEnv(StackEnv[dict[str, np.ndarray], np.ndarray]):
    """One robot doing its scenario's order(s) with the whole stack (``auranav run``'s).

    Observation: :func:`~auranav.gym.stack_env.robot_observation_space` (ring, floor, pose
    estimate, the leg's fields at the estimate, leg progress). Action: with
    ``action="gains"`` the (3,) factors on move-to-target, stay-on-path and avoid-obstacle
    (``/R/feedback``, 1 = the preset); with ``action="drive"`` a (2,) ``(v_mps,
    omega_radps)`` that replaces move-robot's drive command. Reward: see
    :mod:`auranav.gym.reward`.

    Parameters
    ----------
    scenario : str, Path or Scenario
        A scenario with exactly one robot; default ``route_lap`` (Assembly 2 round the loop
        back to Assembly 2, starting backwards). A one-order scenario is one route, whose legs
        the robot drives in turn.
    action : {"gains", "drive"}
        What the action sets.
    **options
        ``control_period_s`` (0.1), ``time_limit_s``, ``max_gain`` (2), ``reward``, ``graph``:
        see :class:`~auranav.gym.stack_env.StackEnv`.
    """

    def __init__(
        self,
        scenario: str | Path | Scenario = "route_lap",
        *,
        action: Literal["gains", "drive"] = "gains",
        **options: Unpack[EnvOptions],
    ) -> None:
        if action not in ("gains", "drive"):
            raise InputError(f"action must be 'gains' or 'drive', got {action!r}")
        super().__init__(scenario, **options)
        if len(self.robots) != 1:
            raise InputError(
                f"FollowLine needs a scenario with one robot, {self.scenario.name!r} has "
                f"{len(self.robots)}"
            )
        self.robot = self.robots[0]
        self.action_mode = action
        self._action_box: spaces.Box
        if action == "drive":
            self._drive_robots = (self.robot,)
            low, high = DRIVE_LIMITS
            self._action_box = spaces.Box(
                np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32
            )
        else:
            self._action_box = self.gain_space
        self.action_space = self._action_box
        self.observation_space = cast(
            spaces.Space[dict[str, np.ndarray]], robot_observation_space(self.scenario.world.frame)
        )

    def _apply(self, episode: StackEpisode, action: np.ndarray) -> None:
        value = check_action(action, self._action_box, f"FollowLine {self.action_mode} action")
        if self.action_mode == "drive":
            episode.set_drive(self.robot, float(value[0]), float(value[1]))
        else:
            episode.set_gains(self.robot, value.tolist())

    def _observation(self, episode: StackEpisode) -> dict[str, np.ndarray]:
        return episode.observe(self.robot)
