"""Car-following on the loop: whom a robot follows and when it may pass (pure decisions)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from auranav.planning.config import TrafficConfig
from auranav.planning.following import LoopMotion, advise, leader_of

LOOP_M = 9.5
CONFIG = TrafficConfig()


def moving(s_m: float, **changes: object) -> LoopMotion:
    base = LoopMotion(s_m, 0.0, 0.1, 0.0, 0.0, True, "")
    return replace(base, **changes)  # type: ignore[arg-type]


def test_the_leader_is_the_nearest_robot_ahead_in_the_lane_and_wraps_round():
    motions = {
        "a": moving(9.4),
        "b": moving(0.1),  # 0.2 m ahead of a, across the loop's start
        "c": moving(0.3),
        "d": moving(9.45, d_m=0.13),  # beside a, in the passing lane
    }
    assert leader_of("a", motions, LOOP_M, CONFIG) == ("b", pytest.approx(0.2))
    assert leader_of("c", motions, LOOP_M, CONFIG)[0] == ""  # nobody within the look-ahead


def test_a_moving_robot_ahead_is_followed_never_passed():
    advice = advise("a", {"a": moving(1.0), "b": moving(1.25)}, LOOP_M, CONFIG)
    assert advice.leader == "b" and not advice.may_pass
    assert advice.gap_m == pytest.approx(0.25 - CONFIG.body_diameter_m)


def test_a_held_or_queued_robot_is_followed_however_long_it_stands():
    for hold in ("spur of Stock 1 held by amiro3", "queue", "following"):
        lead = moving(1.25, speed_mps=0.0, still_s=60.0, held=hold)
        advice = advise("a", {"a": moving(1.0), "b": lead}, LOOP_M, CONFIG)
        assert not advice.may_pass, hold
        assert hold in advice.reason


def test_a_robot_standing_still_on_its_own_is_passed_after_the_set_time():
    short = moving(1.25, speed_mps=0.0, still_s=CONFIG.pass_after_still_s - 0.5, driving=False)
    assert not advise("a", {"a": moving(1.0), "b": short}, LOOP_M, CONFIG).may_pass
    broken = replace(short, still_s=CONFIG.pass_after_still_s)
    advice = advise("a", {"a": moving(1.0), "b": broken}, LOOP_M, CONFIG)
    assert advice.may_pass and "stands still" in advice.reason


def test_a_slow_robot_is_passed_only_when_slow_on_its_own():
    slow = moving(1.25, speed_mps=0.04, slow_s=CONFIG.pass_after_slow_s)
    alone = advise("a", {"a": moving(1.0, speed_mps=0.04), "b": slow}, LOOP_M, CONFIG)
    assert alone.may_pass and "slow" in alone.reason
    # the same speed because it follows a robot close ahead of it: a queue, followed
    queue = {"a": moving(1.0), "b": slow, "c": moving(1.5, speed_mps=0.04)}
    assert not advise("a", queue, LOOP_M, CONFIG).may_pass


def test_no_pass_while_another_robot_passes_there_or_closes_in_from_behind():
    broken = moving(1.25, speed_mps=0.0, still_s=10.0, driving=False)
    passing = moving(1.1, d_m=0.12)
    advice = advise("a", {"a": moving(1.0), "b": broken, "c": passing}, LOOP_M, CONFIG)
    assert not advice.may_pass and "c is passing" in advice.reason
    # ... and nothing ahead but an obstacle the ring sees: pass unless someone passes there
    assert advise("a", {"a": moving(1.0)}, LOOP_M, CONFIG).may_pass
    assert not advise("a", {"a": moving(1.0), "c": passing}, LOOP_M, CONFIG).may_pass


def test_robots_parked_one_behind_the_other_are_passed_together():
    parked = {
        "a": moving(1.0),
        "p1": moving(1.25, speed_mps=0.0, still_s=30.0, driving=False),
        "p2": moving(1.45, speed_mps=0.0, still_s=30.0, driving=False),
    }
    assert advise("a", parked, LOOP_M, CONFIG).may_pass


def test_slow_fraction_is_checked():
    with pytest.raises(Exception, match="slow_fraction"):
        TrafficConfig(slow_fraction=1.5)


def test_the_leader_is_passable_only_when_standing_or_slow_on_its_own_side_clear_or_not():
    broken = moving(1.25, speed_mps=0.0, still_s=CONFIG.pass_after_still_s, driving=False)
    cases = {
        "moving": (moving(1.25), False),
        "held": (moving(1.25, speed_mps=0.0, still_s=60.0, held="queue"), False),
        "broken": (broken, True),
        "slow": (moving(1.25, speed_mps=0.04, slow_s=CONFIG.pass_after_slow_s), True),
    }
    for name, (lead, passable) in cases.items():
        advice = advise("a", {"a": moving(1.0), "b": lead}, LOOP_M, CONFIG)
        assert advice.passable is passable and advice.may_pass is passable, name
    # another robot passing beside: no pass now, but the leader stays passable (a pass under
    # way is finished, not given up)
    busy = {"a": moving(1.0), "b": broken, "c": moving(1.1, d_m=0.13)}
    advice = advise("a", busy, LOOP_M, CONFIG)
    assert advice.passable and not advice.may_pass and "c is passing" in advice.reason
    assert advise("a", {"a": moving(1.0)}, LOOP_M, CONFIG).passable  # no leader: obstacles
