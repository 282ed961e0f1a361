"""What the traffic manager tells a robot on the loop about the robot ahead (``/R/traffic``).

Other robots are traffic, not obstacles: avoid-obstacle follows the robot ahead at a headway
(speed from the gap) and overtakes only when the traffic manager says the robot ahead may be
passed (it stands still, or drives slowly on its own, and the passing side is clear). The
manager sees every robot's pose and plan, a robot's ring sensors see only 0.18 m ahead, so the
advice carries the gap along the loop as well as the permission. Plain data on the bus.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from auranav.bus import topics
from auranav.bus.messages import Message

FOLLOW_SENDER = "following"
"""Sender of the follow factor on ``/R/feedback`` (avoid-obstacle's car-following)."""
NO_LEADER = ""
"""``leader`` when no robot is ahead within the manager's look-ahead."""


@dataclass(frozen=True, slots=True)
class TrafficAdvice(Message):
    """The robot ahead of one robot on the transit loop, and whether it may be passed.

    Parameters
    ----------
    robot : str
        The robot advised.
    leader : str
        The robot ahead in the same lane (:data:`NO_LEADER` if none within the look-ahead).
    gap_m : float
        Free gap to the leader along the loop (centre distance minus one body diameter), in
        metres; the look-ahead without a leader.
    leader_speed_mps : float
        The leader's speed along the loop, in m/s (0 without a leader).
    may_pass : bool
        True: what stands ahead may be overtaken now (the leader stands still or is slow on its
        own, or there is no leader: anything the ring sees is an obstacle), and the passing
        side is clear of robots passing or about to pass. False: follow.
    reason : str
        Why, for humans.
    stamp_s : float
        Bus time of the advice, in seconds.
    leader_passable : bool
        True: the leader itself may be passed (it stood still or drove slowly on its own for
        the set time; True without a leader), whether or not the side is clear now. False: the
        leader is traffic (moving at speed, held or queued): a pass of it that is under way is
        given up, and the robot falls in behind it.
    """

    TYPE_NAME: ClassVar[str] = "schemas.TrafficAdvice"
    robot: str
    leader: str
    gap_m: float
    leader_speed_mps: float
    may_pass: bool
    reason: str
    stamp_s: float
    leader_passable: bool = True


def traffic_advice_topic(robot: str) -> str:
    """Return ``/R/traffic``.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
    """
    return topics.join(robot, "traffic")
