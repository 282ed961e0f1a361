from auranav.bus import topics
from auranav.bus.messages import Feedback
from auranav.schemas.config import SchemaConfig
from auranav.schemas.status import Status
from auranav.schemas.wait_for_obstacle import WaitForObstacle

ROBOT = "amiro1"


def ring(front_left):
    return [0, 0, 0, front_left, 0, 0, 0, 0]


def test_stops_at_threshold_and_releases_with_hysteresis(rig):
    cfg = SchemaConfig.preset("default")  # stop 78, release 49, hold 0.2 s
    sent = rig.capture(topics.feedback(ROBOT), Feedback)
    schema = WaitForObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    rig.spin()
    assert [(f.recipient, f.factor) for f in sent] == [(None, 1.0)]
    script = [  # time, ticks on sensor 3, blocked after the tick, factors sent so far
        (0.04, 30, False, [1.0]),
        (0.08, 78, True, [1.0, 0.0]),
        (0.12, 60, True, [1.0, 0.0]),
        (0.16, 40, True, [1.0, 0.0]),  # below release, held 0.08 s only
        (0.32, 40, False, [1.0, 0.0, 1.0]),
        (0.36, 70, False, [1.0, 0.0, 1.0]),  # between thresholds: no chatter
        (0.40, 200, True, [1.0, 0.0, 1.0, 0.0]),
    ]
    for t, ticks, blocked, factors in script:
        rig.at(t)
        rig.ring(ring(ticks))
        assert schema.tick() is Status.RUNNING
        rig.spin()
        assert schema.blocked is blocked, t
        assert [f.factor for f in sent] == factors, t
        assert all(f.sender == "wait_for_obstacle" and f.recipient is None for f in sent)
    # cancelled while holding: releases everyone
    schema.stop()
    rig.spin()
    assert schema.status is Status.INVALID and sent[-1].factor == 1.0


def test_stale_ring_is_a_fault_and_keeps_everyone_stopped(rig):
    sent = rig.capture(topics.feedback(ROBOT), Feedback)
    schema = WaitForObstacle(ROBOT, SchemaConfig.preset("default"))
    schema.attach(rig.bus)
    schema.start()
    rig.ring(ring(0))
    assert schema.tick() is Status.RUNNING
    rig.at(1.0)
    assert schema.tick() is Status.FAILURE
    rig.spin()
    assert schema.status is Status.FAILURE
    assert "/amiro1/proximity_ring/values is stale" in schema.failure_reason
    assert "1.000 s old" in schema.failure_reason
    assert sent[-1].factor == 0.0
