"""The base of the gymnasium environments: a scenario, its world built once, one episode a reset.

Seeding: ``reset(seed=S)`` runs the scenario with simulator seed ``S`` (as ``auranav run
--seed S``); ``reset()`` without a seed draws the next seed from the environment's
``np_random``, so a seeded sequence of episodes repeats exactly. Each reset builds a new
:class:`~auranav.gym.stack_episode.StackEpisode` (the world's route graph, leg fields and leg
centre lines are kept between episodes) and runs one control period, so the first observation
carries sensor readings. Headless: there is no render mode.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import replace
from pathlib import Path
from typing import Any, Generic, TypedDict, TypeVar

import gymnasium
import numpy as np
from gymnasium import spaces

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.gym.leg_progress import LegLine
from auranav.gym.reward import RewardTerms, RewardWeights
from auranav.gym.stack_episode import GAIN_SCHEMAS, StackEpisode
from auranav.scenario.spec import Scenario, load_scenario
from auranav.world.leg_fields import LegFieldCache
from auranav.world.route_graph import RouteGraph, build_route_graph

ObsT = TypeVar("ObsT")
ActT = TypeVar("ActT")

RING_MAX_TICKS = 65535.0
"""Largest raw ring or floor reading."""
POSE_MARGIN_M = 0.5
"""Margin of the pose estimate's bounds beyond the map, metres."""
FIELD_BOUND = 4.0
"""Bound of a field vector's components (the fields' lengths are at most 3.75)."""


def robot_observation_space(frame: GridFrame) -> spaces.Dict:
    """Return the observation space of one robot.

    Parameters
    ----------
    frame : GridFrame
        The world's map frame (bounds of the pose, with a margin for the estimate's noise).

    Returns
    -------
    gymnasium.spaces.Dict
        ``ring`` (8,) and ``floor`` (4,) raw ticks in [0, 65535]; ``pose`` (3,) the pose
        estimate (x_m, y_m, heading_rad in [-pi, pi], map frame, x and y within the map plus
        :data:`POSE_MARGIN_M`); ``along``, ``toward`` (2,) the current leg's fields at the
        estimate (world frame, field units: along 2.5, toward up to 3.75, both within
        +-:data:`FIELD_BOUND`); ``progress`` (1,) fraction of the current leg behind the
        estimate. All float32.
    """
    (x0, y0), (w, h) = frame.origin_m, frame.size_m
    m = POSE_MARGIN_M
    low = np.array([x0 - m, y0 - m, -np.pi], np.float32)
    high = np.array([x0 + w + m, y0 + h + m, np.pi], np.float32)
    return spaces.Dict(
        {
            "ring": spaces.Box(0.0, RING_MAX_TICKS, (8,), np.float32),
            "floor": spaces.Box(0.0, RING_MAX_TICKS, (4,), np.float32),
            "pose": spaces.Box(low, high, dtype=np.float32),
            "along": spaces.Box(-FIELD_BOUND, FIELD_BOUND, (2,), np.float32),
            "toward": spaces.Box(-FIELD_BOUND, FIELD_BOUND, (2,), np.float32),
            "progress": spaces.Box(0.0, 1.0, (1,), np.float32),
        }
    )


def gain_space(max_gain: float) -> spaces.Box:
    """Return the action space of one robot's gains.

    Parameters
    ----------
    max_gain : float
        Largest factor.

    Returns
    -------
    gymnasium.spaces.Box
        (3,) float32 in [0, max_gain]: factors on move-to-target, stay-on-path and
        avoid-obstacle (1 leaves the preset as it is).
    """
    return spaces.Box(0.0, max_gain, (len(GAIN_SCHEMAS),), np.float32)


class EnvOptions(TypedDict, total=False):
    """The options both environments take besides their own (see :class:`StackEnv`)."""

    control_period_s: float
    time_limit_s: float | None
    max_gain: float
    reward: RewardWeights | None
    graph: RouteGraph | None


def _scenario(scenario: str | Path | Scenario) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


class StackEnv(gymnasium.Env[ObsT, ActT], Generic[ObsT, ActT]):
    """The whole stack on one scenario as an environment (subclasses pack actions/observations).

    Parameters
    ----------
    scenario : str, Path or Scenario
        Built-in name, file, or a loaded scenario.
    control_period_s : float
        Simulated seconds per step (0.1).
    time_limit_s : float or None
        Episode length before truncation, simulated seconds; default the scenario's limit.
    max_gain : float
        Upper bound of a gain (2): each robot's gain action is in [0, max_gain]
        (:func:`gain_space`, ``self.gain_space``).
    reward : RewardWeights or None
        Weights of the reward terms.
    drive_robots : tuple of str
        Robots the learner drives with (v, omega) instead of move-robot.
    graph : RouteGraph or None
        The route graph of the scenario's world, if already built (several environments of
        one world share it; building it takes seconds); None builds it.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        scenario: str | Path | Scenario,
        *,
        control_period_s: float = 0.1,
        time_limit_s: float | None = None,
        max_gain: float = 2.0,
        reward: RewardWeights | None = None,
        drive_robots: tuple[str, ...] = (),
        graph: RouteGraph | None = None,
    ) -> None:
        if not (math.isfinite(control_period_s) and 0.01 <= control_period_s <= 10.0):
            raise InputError(f"control_period_s must be in [0.01, 10] s, got {control_period_s}")
        if not (math.isfinite(max_gain) and max_gain > 0):
            raise InputError(f"max_gain must be > 0, got {max_gain}")
        self.max_gain = float(max_gain)
        self.gain_space = gain_space(self.max_gain)
        self.scenario = _scenario(scenario)
        limit = self.scenario.time_limit_s if time_limit_s is None else time_limit_s
        if not (math.isfinite(limit) and limit > 0):
            raise InputError(f"time_limit_s must be > 0 s, got {time_limit_s}")
        self.time_limit_s = float(limit)
        self.control_period_s = float(control_period_s)
        self.weights = reward if reward is not None else RewardWeights()
        self.robots: tuple[str, ...] = tuple(r.name for r in self.scenario.robots)
        self._drive_robots = drive_robots
        if graph is not None and graph.world is not self.scenario.world:
            raise InputError(
                f"the route graph given is of world {graph.world.name!r}, not of the "
                f"scenario's world {self.scenario.world.name!r}"
            )
        self._graph = graph if graph is not None else build_route_graph(self.scenario.world)
        self._fields = LegFieldCache(self._graph)
        self._lines: dict[str, LegLine] = {}
        self.episode: StackEpisode | None = None
        self._over = True
        self.render_mode = None

    # --- what subclasses say --------------------------------------------------------------------

    @abstractmethod
    def _apply(self, episode: StackEpisode, action: ActT) -> None:
        """Hand the action to the episode (gains or drive commands)."""

    @abstractmethod
    def _observation(self, episode: StackEpisode) -> ObsT:
        """Pack the robots' observations."""

    # --- gymnasium API --------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[ObsT, dict[str, Any]]:
        """Start an episode: the scenario with simulator seed ``seed`` (see the module doc).

        Parameters
        ----------
        seed : int or None
            Simulator seed of this episode; None draws it from ``np_random``.
        options : dict or None
            Not used.

        Returns
        -------
        (observation, info)
        """
        super().reset(seed=seed)
        run_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        scenario = replace(self.scenario, sim=replace(self.scenario.sim, seed=run_seed))
        self.episode = StackEpisode(
            scenario, self._graph, self._fields, self._lines, self._drive_robots
        )
        self._over = False
        self.episode.advance(self.control_period_s)
        self.episode.terms()  # start the progress bookkeeping at the first observation
        return self._observation(self.episode), {"seed": run_seed, "time_s": self.episode.time_s}

    def step(self, action: ActT) -> tuple[ObsT, float, bool, bool, dict[str, Any]]:
        """Apply the action for one control period.

        Parameters
        ----------
        action : the action space's element
            Gains (or drive commands) per robot.

        Returns
        -------
        (observation, reward, terminated, truncated, info)
            ``terminated``: every order ended or a collision happened; ``truncated``: the
            episode's time limit. ``info``: ``time_s``, ``rewards`` (per robot),
            ``terms`` (per robot, unweighted), ``orders`` (statuses per robot); at the end
            also ``summary``, the run's summary as ``auranav run --json`` prints it.
        """
        episode = self.episode
        if episode is None or self._over:
            raise RuntimeError("the episode has ended: call reset() first")
        self._apply(episode, action)
        episode.advance(self.control_period_s)
        terms = episode.terms()
        rewards = {r: t.reward(self.weights, self.control_period_s) for r, t in terms.items()}
        terminated = episode.orders_ended() or episode.collisions > 0
        truncated = not terminated and episode.time_s >= self.time_limit_s - 1e-9
        info: dict[str, Any] = {
            "time_s": episode.time_s,
            "rewards": rewards,
            "terms": {r: _terms_dict(t) for r, t in terms.items()},
            "orders": dict(episode.order_outcomes()),
        }
        if terminated or truncated:
            self._over = True
            info["summary"] = episode.finish().to_json()
        return self._observation(episode), float(sum(rewards.values())), terminated, truncated, info

    def render(self) -> None:
        """Render nothing: the environments are headless (no render modes)."""
        return None

    def close(self) -> None:
        """Drop the running episode."""
        self.episode = None
        self._over = True


def _terms_dict(terms: RewardTerms) -> dict[str, float]:
    return {
        "progress_m": terms.progress_m,
        "xte_mm": terms.xte_mm,
        "succeeded": terms.succeeded,
        "failed": terms.failed,
        "collisions": terms.collisions,
    }


def check_action(action: Any, space: spaces.Box, what: str) -> np.ndarray:
    """Return an action as a float array of the space's shape; raise on a wrong one.

    Values outside the bounds are clipped into them.

    Parameters
    ----------
    action : array_like
        The action.
    space : gymnasium.spaces.Box
        Its space.
    what : str
        For the message.

    Returns
    -------
    numpy.ndarray
    """
    value = np.asarray(action, dtype=np.float64)
    if value.shape != space.shape or not np.all(np.isfinite(value)):
        raise InputError(f"{what} must be {space.shape} finite numbers, got {action!r}")
    return np.clip(value, space.low, space.high)
