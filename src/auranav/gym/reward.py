"""The reward of the environments: progress along the legs, cross-track error, outcomes.

Per robot and step (all from the simulator's noise-free true pose, as the run's metrics)::

    r = progress_per_m * ds - xte_per_mm_s * xte_mm * dt
        + order_succeeded * (orders that succeeded this step)
        - order_failed * (orders that failed this step)
        - collision * (collisions this robot was in this step)

``ds`` is the arc length gained along the leg being driven (0 on the step of a leg switch),
``xte_mm`` the distance to that leg's centre line at the end of the step (0 without a leg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auranav.errors import InputError


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms.

    Parameters
    ----------
    progress_per_m : float
        Reward per metre driven along the leg.
    xte_per_mm_s : float
        Penalty per millimetre of cross-track error and second.
    order_succeeded : float
        Reward for an order that succeeded.
    order_failed : float
        Penalty for an order that failed.
    collision : float
        Penalty for a collision.
    """

    progress_per_m: float = 10.0
    xte_per_mm_s: float = 1.0
    order_succeeded: float = 10.0
    order_failed: float = 10.0
    collision: float = 10.0

    def __post_init__(self) -> None:
        for name in (
            "progress_per_m",
            "xte_per_mm_s",
            "order_succeeded",
            "order_failed",
            "collision",
        ):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value < 0:
                raise InputError(f"RewardWeights.{name} must be a number >= 0, got {value!r}")


@dataclass
class RewardTerms:
    """One robot's reward terms of one step (before weighting).

    Parameters
    ----------
    progress_m : float
        Arc length gained along the leg, metres.
    xte_mm : float
        Cross-track error at the end of the step, mm.
    succeeded, failed : int
        Orders of the robot that ended this step so.
    collisions : int
        Collisions of the robot this step.
    """

    progress_m: float = 0.0
    xte_mm: float = 0.0
    succeeded: int = 0
    failed: int = 0
    collisions: int = 0

    def reward(self, weights: RewardWeights, dt_s: float) -> float:
        """Return the weighted sum.

        Parameters
        ----------
        weights : RewardWeights
            The weights.
        dt_s : float
            Length of the step, seconds.

        Returns
        -------
        float
        """
        return (
            weights.progress_per_m * self.progress_m
            - weights.xte_per_mm_s * self.xte_mm * dt_s
            + weights.order_succeeded * self.succeeded
            - weights.order_failed * self.failed
            - weights.collision * self.collisions
        )
