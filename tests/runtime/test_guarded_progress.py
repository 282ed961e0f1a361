"""A plan sequencer's stall watch counts time with a motor schema down as waiting."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from auranav.planning.progress import Progress
from auranav.runtime.nodes import _GuardedProgress

pytestmark = pytest.mark.timeout(10)


def test_no_stall_while_a_schema_is_down_and_a_stall_after_it_returns() -> None:
    guard = SimpleNamespace(down={"move_robot"})
    monitor = _GuardedProgress(6.0, 0.02, guard)  # type: ignore[arg-type]
    for t in range(0, 30):  # 30 s standing still, move-robot's process down
        assert monitor.observe(float(t), (1.0, 1.0), waiting=False) is Progress.WAITING
    guard.down = set()  # back: a whole window of standing still is a stall again
    verdicts = [monitor.observe(float(t), (1.0, 1.0), waiting=False) for t in range(30, 36)]
    # the window restarted at the last waiting observation (29 s): stalled 6 s later
    assert verdicts == [Progress.MOVING] * 5 + [Progress.STALLED]


def test_a_missing_pose_is_an_outage_not_a_stall() -> None:
    # the simulator (or the link to it) stalls: no fresh pose for longer than the stall window
    monitor = _GuardedProgress(6.0, 0.02, SimpleNamespace(down=set()))  # type: ignore[arg-type]
    assert monitor.observe(0.0, (1.0, 1.0), waiting=False) is Progress.MOVING
    for t in range(1, 20):
        assert monitor.observe(float(t), None, waiting=False) is Progress.WAITING
    verdicts = [monitor.observe(float(t), (1.0, 1.0), waiting=False) for t in range(20, 26)]
    assert verdicts == [Progress.MOVING] * 5 + [Progress.STALLED]  # standing still again
