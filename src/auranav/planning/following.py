"""Car-following on the transit loop: who follows whom, and when the robot ahead may be passed.

The traffic manager knows every robot's loop position (arc length ``s`` along the travel
direction, signed offset ``d`` from the centre line), its speed along the loop and whether it
has a plan and a hold. From that, for each robot on the loop:

leader
    The nearest robot ahead, within ``follow_lookahead_m`` along the loop, in the same lane
    (offsets differing by less than ``lane_width_m``). The follower drives at a speed from the
    gap to it (avoid-obstacle's follow law), never into it.
may pass
    Only what stands in the way on its own: a leader that has stood still for
    ``pass_after_still_s``, or that has its plan running and drove slower than
    ``slow_fraction`` of the nominal speed for ``pass_after_slow_s`` with nobody close ahead of
    it (so not because it follows someone). A leader held by the traffic manager or queued
    (waiting its turn at a spur or a merge, or behind another robot) is followed, never passed.
    Without a robot leader whatever the ring sensors see is an obstacle (a box) and may be
    passed. In every case only when the passing side is clear: no other robot off the line
    (passing) from ``pass_clear_behind_m`` behind the follower to ``pass_reentry_m`` past the
    leader, and room to get back in past the leader (its own leader at least
    ``pass_reentry_m`` ahead).

Pure functions over :class:`LoopMotion` records; no bus, no clock.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from auranav.planning.config import TrafficConfig


@dataclass(frozen=True)
class LoopMotion:
    """What the traffic manager knows of one robot near the loop.

    Parameters
    ----------
    s_m : float
        Arc length of the nearest loop point, in [0, L) metres.
    d_m : float
        Signed offset from the loop's centre line (positive to the left), metres.
    speed_mps : float
        Speed along the loop (smoothed), m/s.
    still_s : float
        How long it has stood still (0 while moving), seconds.
    slow_s : float
        How long it has driven slower than ``slow_fraction`` of the nominal speed over the
        ground while its plan runs (0 otherwise), seconds. Over the ground, not along the loop:
        a robot coming up a spur to merge moves at full speed across the loop.
    driving : bool
        True while it has a plan running.
    held : str
        Why it waits on purpose ("" if it does not): a traffic hold or a queue.
    """

    s_m: float
    d_m: float
    speed_mps: float
    still_s: float
    slow_s: float
    driving: bool
    held: str


@dataclass(frozen=True)
class Advice:
    """The decision for one robot (see :class:`~auranav.schemas.traffic_advice.TrafficAdvice`).

    Parameters
    ----------
    leader : str
        The robot ahead in the lane ("" if none).
    gap_m : float
        Free gap to it along the loop (the look-ahead without a leader), metres.
    leader_speed_mps : float
        Its speed along the loop, m/s.
    may_pass : bool
        Whether what stands ahead may be overtaken now.
    reason : str
        Why, for humans.
    passable : bool
        Whether the leader itself may be passed (it stood still or drove slowly on its own
        for the set time, and is not held or queued; True without a leader); ``may_pass`` adds
        that the passing side is clear. A pass under way of a leader that is no longer
        passable (it drives off at speed, or is held) is given up: the robot falls in behind.
    """

    leader: str
    gap_m: float
    leader_speed_mps: float
    may_pass: bool
    reason: str
    passable: bool = False


def ahead_m(s_from: float, s_to: float, length_m: float) -> float:
    """Return how far ``s_to`` lies ahead of ``s_from`` along the loop, in [0, length)."""
    return (s_to - s_from) % length_m


def leader_of(
    robot: str, motions: Mapping[str, LoopMotion], length_m: float, config: TrafficConfig
) -> tuple[str, float]:
    """Return the robot ahead of ``robot`` in its lane and the centre distance along the loop.

    Parameters
    ----------
    robot : str
        The follower (a key of ``motions``).
    motions : mapping of str to LoopMotion
        Every robot near the loop.
    length_m : float
        Loop length.
    config : TrafficConfig
        ``follow_lookahead_m`` and ``lane_width_m``.

    Returns
    -------
    tuple
        ``(leader, distance_m)``; ``("", follow_lookahead_m)`` when nobody is ahead.
    """
    me = motions[robot]
    best, best_m = "", config.follow_lookahead_m
    for name in sorted(motions):
        if name == robot:
            continue
        other = motions[name]
        if abs(other.d_m - me.d_m) >= config.lane_width_m:
            continue
        distance = ahead_m(me.s_m, other.s_m, length_m)
        if 0.0 < distance < best_m:
            best, best_m = name, distance
    return best, best_m


def advise(
    robot: str, motions: Mapping[str, LoopMotion], length_m: float, config: TrafficConfig
) -> Advice:
    """Return whom ``robot`` follows and whether it may pass (see the module docstring).

    Parameters
    ----------
    robot : str
        The robot advised (a key of ``motions``).
    motions : mapping of str to LoopMotion
        Every robot near the loop.
    length_m : float
        Loop length.
    config : TrafficConfig
        Look-ahead, lane, pass timers and clearances.

    Returns
    -------
    Advice
    """
    me = motions[robot]
    leader, distance = leader_of(robot, motions, length_m, config)
    if not leader:
        clear = _side_clear(
            robot, "", me.s_m + config.follow_lookahead_m, motions, length_m, config
        )
        gap = config.follow_lookahead_m
        return Advice("", gap, 0.0, clear == "", clear or "no robot ahead", passable=True)
    lead = motions[leader]
    gap = max(0.0, distance - config.body_diameter_m)
    following = Advice(leader, gap, lead.speed_mps, False, f"following {leader}")
    if lead.held:
        return Advice(leader, gap, lead.speed_mps, False, f"following {leader} ({lead.held})")
    last = leader  # robots standing still without a plan, one behind the other, are passed at once
    while True:
        next_leader, next_distance = leader_of(last, motions, length_m, config)
        if not next_leader or next_distance - config.body_diameter_m >= config.pass_reentry_m:
            break
        nxt = motions[next_leader]
        if lead.driving or nxt.driving or nxt.still_s < config.pass_after_still_s:
            return Advice(
                leader,
                gap,
                lead.speed_mps,
                False,
                f"following {leader}, queued behind {next_leader}",
            )
        last = next_leader
    if lead.still_s >= config.pass_after_still_s:
        why = f"{leader} stands still ({lead.still_s:.1f} s)"
    elif lead.driving and lead.slow_s >= config.pass_after_slow_s:
        why = f"{leader} is slow ({lead.speed_mps:.3f} m/s for {lead.slow_s:.1f} s)"
    else:
        return following
    clear = _side_clear(robot, leader, motions[last].s_m, motions, length_m, config, last)
    if clear:
        return Advice(leader, gap, lead.speed_mps, False, f"{why}, but {clear}", passable=True)
    return Advice(leader, gap, lead.speed_mps, True, f"passing: {why}", passable=True)


def _side_clear(
    robot: str,
    leader: str,
    s_end: float,
    motions: Mapping[str, LoopMotion],
    length_m: float,
    config: TrafficConfig,
    last: str = "",
) -> str:
    """Return "" when nobody is passing near the pass of ``robot``; else why not."""
    me = motions[robot]
    start = me.s_m - config.pass_clear_behind_m
    span = ahead_m(start, s_end, length_m) + config.pass_reentry_m
    for name in sorted(motions):
        if name in (robot, leader, last):
            continue
        other = motions[name]
        if ahead_m(start, other.s_m, length_m) > span:
            continue
        if abs(other.d_m) >= config.passing_offset_m:
            return f"{name} is passing there"
        if ahead_m(me.s_m, other.s_m, length_m) > length_m - config.pass_clear_behind_m and (
            other.speed_mps > me.speed_mps + 0.5 * config.nominal_speed_mps
        ):
            return f"{name} is closing in from behind"
    return ""
