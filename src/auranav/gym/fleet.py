"""``auranav/Fleet-v0``: N robots on the AAL doing transport orders, per-robot gains."""

from __future__ import annotations

from pathlib import Path
from typing import Unpack, cast

import numpy as np
from gymnasium import spaces

from auranav.gym.stack_env import (
    EnvOptions,
    StackEnv,
    check_action,
    gain_space,
    robot_observation_space,
)
from auranav.gym.stack_episode import StackEpisode
from auranav.scenario.spec import Scenario, load_scenario, with_robot_count


class FleetEnv(StackEnv[dict[str, dict[str, np.ndarray]], dict[str, np.ndarray]]):
    """A fleet doing its scenario's transport orders with the whole stack, gains per robot.

    Observation: a Dict, robot name -> that robot's observation
    (:func:`~auranav.gym.stack_env.robot_observation_space`). Action: a Dict, robot name ->
    its (3,) gains on move-to-target, stay-on-path and avoid-obstacle. Reward: the sum over
    the robots of :mod:`auranav.gym.reward` (progress, cross-track error, order outcomes,
    collisions); ``info["rewards"]`` has each robot's. An episode ends when every order
    ended or anything collided (truncated at the time limit).

    Parameters
    ----------
    scenario : str, Path or Scenario
        Default ``default`` (the AAL demo).
    robots : int or None
        Run robots amiro1..N with generated rounds of orders (``auranav run --robots N``);
        None keeps the scenario's robots. Default 5.
    **options
        ``control_period_s`` (0.1), ``time_limit_s``, ``max_gain`` (2), ``reward``, ``graph``:
        see :class:`~auranav.gym.stack_env.StackEnv`.
    """

    def __init__(
        self,
        scenario: str | Path | Scenario = "default",
        *,
        robots: int | None = 5,
        **options: Unpack[EnvOptions],
    ) -> None:
        loaded = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        if robots is not None:
            loaded = with_robot_count(loaded, robots)
        super().__init__(loaded, **options)
        self.action_space = cast(
            spaces.Space[dict[str, np.ndarray]],
            spaces.Dict({r: gain_space(self.max_gain) for r in self.robots}),
        )
        frame = self.scenario.world.frame
        self.observation_space = cast(
            spaces.Space[dict[str, dict[str, np.ndarray]]],
            spaces.Dict({r: robot_observation_space(frame) for r in self.robots}),
        )

    def _apply(self, episode: StackEpisode, action: dict[str, np.ndarray]) -> None:
        missing = sorted(set(self.robots) - set(action))
        extra = sorted(set(action) - set(self.robots))
        if missing or extra:
            raise ValueError(
                f"Fleet action must give gains for every robot: missing {missing}, unknown {extra}"
            )
        for robot in self.robots:
            gains = check_action(action[robot], self.gain_space, f"gains of {robot}")
            episode.set_gains(robot, gains.tolist())

    def _observation(self, episode: StackEpisode) -> dict[str, dict[str, np.ndarray]]:
        return {robot: episode.observe(robot) for robot in self.robots}
