import math

import pytest

from auranav.bus import topics
from auranav.bus.messages import ActionKind, MotorAction
from auranav.schemas.avoid_obstacle import AvoidObstacle
from auranav.schemas.config import SchemaConfig
from auranav.schemas.status import Status

ROBOT = "amiro1"


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, -2.5])
def test_publishes_world_frame_avoidance_right_of_front_left_left_of_front_right(rig, heading):
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = AvoidObstacle(ROBOT, SchemaConfig.preset("default"))
    schema.attach(rig.bus)
    schema.start()
    rig.pose(0.5, 0.5, heading)
    forward = (math.cos(heading), math.sin(heading))
    left = (-math.sin(heading), math.cos(heading))
    release_s = SchemaConfig.preset("default").avoid_obstacle.commit_release_s
    cases = (([0, 0, 0, 500, 0, 0, 0, 0], -1), ([0, 0, 0, 0, 500, 0, 0, 0], 1))
    for k, (ticks, side) in enumerate(cases):
        rig.at(2.0 * k * release_s)  # the front clear in between: the side is free again
        rig.pose(0.5, 0.5, heading)
        rig.ring(ticks)
        assert schema.tick() is Status.RUNNING
        rig.spin()
        action = out[-1]
        assert action.sender == "avoid_obstacle" and action.kind is ActionKind.COMMON
        v = (action.x_mps, action.y_mps)
        assert side * (v[0] * left[0] + v[1] * left[1]) > 0.01  # to the correct side
        assert v[0] * forward[0] + v[1] * forward[1] > 0  # never backwards
        rig.ring([0] * 8)
        rig.tick(schema)
        rig.at(2.0 * k * release_s + 1.5 * release_s)
        rig.pose(0.5, 0.5, heading)
        rig.ring([0] * 8)
        rig.tick(schema)
    # nothing near: only the forward vector
    rig.ring([0] * 8)
    schema.tick()
    rig.spin()
    assert (out[-1].x_mps, out[-1].y_mps) == pytest.approx((0.02 * forward[0], 0.02 * forward[1]))


def front(ticks_4):
    return [0, 0, 0, 0, ticks_4, 0, 0, 0]


def test_guard_stops_releases_with_hysteresis_and_fails_when_blocked(rig):
    from auranav.amiro.ring_sensor import ring_distance_at, ring_ticks_at

    cfg = SchemaConfig.preset("default")
    av = cfg.avoid_obstacle
    stop, release = ring_ticks_at(av.stop_distance_m), ring_ticks_at(av.release_distance_m)
    between = 0.5 * (stop + release)
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    timeout = av.blocked_timeout_s
    script = [  # time, sensor-4 ticks, blocked and kind sent after the tick, status
        (0.00, 0, False, ActionKind.COMMON, Status.RUNNING),
        (0.04, stop + 1, True, ActionKind.INTERRUPT, Status.RUNNING),
        (0.08, between, True, ActionKind.INTERRUPT, Status.RUNNING),  # hysteresis: still held
        (0.12, release - 5, False, ActionKind.COMMON, Status.RUNNING),  # released
        (0.16, between, False, ActionKind.COMMON, Status.RUNNING),  # no chatter
        (0.50, 0, False, ActionKind.COMMON, Status.RUNNING),  # nothing ahead: not blocked
        (1.00, stop + 1, True, ActionKind.INTERRUPT, Status.RUNNING),
        (1.00 + timeout - 0.04, stop + 50, True, ActionKind.INTERRUPT, Status.RUNNING),
        (1.00 + timeout, stop + 50, False, ActionKind.INTERRUPT, Status.FAILURE),  # ended
    ]
    for t, ticks, blocked, kind, status in script:
        rig.at(t)
        rig.pose(0.5, 0.5, 0.0)
        rig.ring(front(ticks))
        assert rig.tick(schema) is status, t
        assert schema.blocked is blocked, t
        assert out[-1].kind is kind, t
        if kind is ActionKind.INTERRUPT:
            assert (out[-1].x_mps, out[-1].y_mps) == (0.0, 0.0)
            assert schema.feedback_message.startswith(("stopped: front ring", "blocked: ")), t
    assert schema.status is Status.FAILURE
    assert schema.failure_reason == (
        f"blocked: obstacle about {ring_distance_at(stop + 50):.3f} m ahead (front ring "
        f"{stop + 50:.0f} ticks), moved less than 0.02 m in {timeout:g} s: no way round "
        "inside the band"
    )
    # failed: nothing releases move-robot's latch (the plan sequencer stops everything)
    assert out[-1].kind is ActionKind.INTERRUPT


def test_cancel_while_held_releases_move_robots_latch(rig):
    from auranav.amiro.ring_sensor import ring_ticks_at

    cfg = SchemaConfig.preset("default")
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    rig.pose(0.5, 0.5, 0.0)
    rig.ring(front(ring_ticks_at(cfg.avoid_obstacle.stop_distance_m) + 10))
    assert rig.tick(schema) is Status.RUNNING
    assert out[-1].kind is ActionKind.INTERRUPT
    schema.stop()
    rig.spin()
    assert schema.status is Status.INVALID
    assert out[-1].kind is ActionKind.COMMON and (out[-1].x_mps, out[-1].y_mps) == (0.0, 0.0)


def test_guard_off_never_interrupts(rig):
    cfg = SchemaConfig.preset("default").with_overrides(
        {"avoid_obstacle": {"stop_distance_m": 0.0, "side_stop_distance_m": 0.0}}
    )
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    for k in range(5):
        rig.at(0.04 * k)
        rig.pose(0.5, 0.5, 0.0)
        rig.ring([0, 0, 60000, 60000, 60000, 60000, 0, 0])
        assert rig.tick(schema) is Status.RUNNING
        assert out[-1].kind is ActionKind.COMMON and not schema.blocked


def test_path_yield_scales_stay_on_path_while_something_is_near(rig):
    from auranav.amiro.ring_sensor import ring_ticks_at
    from auranav.bus.messages import Feedback

    cfg = SchemaConfig.preset("default").with_overrides({"avoid_obstacle": {"path_yield": 0.5}})
    av = cfg.avoid_obstacle
    assert av.path_yield > 0
    sent = rig.capture(topics.feedback(ROBOT), Feedback)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    rig.spin()
    assert sent == []  # already neutral: nothing to say
    far, near = av.offset_distance_m, av.full_scale_distance_m
    middle = 0.5 * (far + near)
    script = [  # time, reading on sensor 5 (beside), factor expected on stay-on-path
        (0.00, 0.0, None),
        (0.04, ring_ticks_at(middle), 1.0 - av.path_yield * 0.5),
        (0.08, ring_ticks_at(near), 1.0 - av.path_yield),
        (0.12, 0.0, 1.0),
    ]
    for t, ticks, factor in script:
        rig.at(t)
        rig.pose(0.5, 0.5, 0.0)
        rig.ring([0, 0, 0, 0, 0, ticks, 0, 0])
        assert rig.tick(schema) is Status.RUNNING, t
        if factor is None:
            assert sent == [], t
        else:
            assert sent[-1].factor == pytest.approx(factor, abs=0.02), t
            assert sent[-1].sender == "avoid_obstacle"
            assert sent[-1].recipient == "stay_on_path"
    count = len(sent)
    rig.at(0.16)
    rig.pose(0.5, 0.5, 0.0)
    rig.ring([0] * 8)
    rig.tick(schema)
    assert len(sent) == count  # unchanged factor: not sent again
    rig.ring([0, 0, 0, 0, 0, ring_ticks_at(near), 0, 0])
    rig.tick(schema)
    schema.stop()
    rig.spin()
    assert sent[-1].factor == 1.0  # deinstantiated: stay-on-path gets its full pull back


@pytest.mark.parametrize("preset", ["thesis", "default"])
def test_the_presets_send_no_yield(rig, preset):
    from auranav.bus.messages import Feedback

    cfg = SchemaConfig.preset(preset)
    assert cfg.avoid_obstacle.path_yield == 0.0
    sent = rig.capture(topics.feedback(ROBOT), Feedback)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    rig.pose(0.5, 0.5, 0.0)
    rig.ring([0, 0, 30000, 30000, 30000, 30000, 0, 0])
    rig.tick(schema)
    schema.stop()
    rig.spin()
    assert sent == []


@pytest.mark.parametrize(
    ("moving", "held_by_traffic", "fails"),
    [(False, False, True), (True, False, False), (False, True, False)],
)
def test_standing_still_facing_an_obstacle_is_blocked_unless_moving_or_held(
    rig, moving, held_by_traffic, fails
):
    from auranav.amiro.ring_sensor import ring_ticks_at
    from auranav.bus.messages import Feedback

    cfg = SchemaConfig.preset("default")
    av = cfg.avoid_obstacle
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    if held_by_traffic:
        rig.publish(topics.feedback(ROBOT), Feedback, Feedback("traffic", None, 0.0, 0.0))
    wall = ring_ticks_at(0.09)  # seen (activation > 0), far from the guard's 2 cm
    steps = int(round(av.blocked_timeout_s / 0.1))
    for k in range(steps + 1):
        t = 0.1 * k
        rig.at(t)
        rig.pose(0.5 + (0.01 * k if moving else 0.0), 0.5, 0.0)
        rig.ring([0, 0, wall, wall, wall, wall, 0, 0])
        status = rig.tick(schema)
        assert not schema.blocked, t  # never the guard here
        expected = Status.FAILURE if fails and k == steps else Status.RUNNING
        assert status is expected, t
    if fails:
        assert schema.failure_reason.startswith("blocked: obstacle about 0.09")


def test_side_guard_stops_a_robot_pressed_into_what_it_passes(rig):
    from auranav.amiro.ring_sensor import ring_ticks_at

    cfg = SchemaConfig.preset("default")
    av = cfg.avoid_obstacle
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    front_stop = ring_ticks_at(av.stop_distance_m)
    side_stop = ring_ticks_at(av.side_stop_distance_m)
    assert side_stop > front_stop  # the sides stop closer
    script = [  # time, sensor-5 ticks, blocked after the tick
        (0.00, front_stop + 10, False),  # would stop the front pair, not a side
        (0.04, side_stop + 10, True),
        (0.08, ring_ticks_at(av.side_release_distance_m) - 5, False),
    ]
    for t, ticks, blocked in script:
        rig.at(t)
        rig.pose(0.5 + t, 0.5, 0.0)
        rig.ring([0, 0, 0, 0, 0, ticks, 0, 0])
        assert rig.tick(schema) is Status.RUNNING, t
        assert schema.blocked is blocked, t
        kind = ActionKind.INTERRUPT if blocked else ActionKind.COMMON
        assert out[-1].kind is kind, t


@pytest.mark.parametrize(("preset", "pushes_left"), [("default", True), ("thesis", False)])
def test_at_the_balance_of_eq_6_1_the_committed_side_still_pushes(rig, preset, pushes_left):
    # dead ahead (3 and 4 equal) commits the default preset to the left; then sensor 3 reads
    # the obstacle nearer, so that alpha_3 a_3 = alpha_4 a_4: eq. 6.1 alone has no sideways push
    from auranav.schemas.avoid_vector import ring_activation

    guard_off = {"stop_distance_m": 0.0, "side_stop_distance_m": 0.0}  # the thesis's scale is
    cfg = SchemaConfig.preset(preset).with_overrides({"avoid_obstacle": guard_off})  # all < 2 cm
    av = cfg.avoid_obstacle
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    span = av.full_scale_ticks - av.offset_ticks
    ahead = av.offset_ticks + 0.5 * span
    grid = [av.offset_ticks + k * span / 2000 for k in range(2001)]
    balance = min(
        grid,
        key=lambda t: abs(
            av.alphas_mps[3] * ring_activation(t, av)
            - av.alphas_mps[4] * ring_activation(av.offset_ticks + 0.4 * span, av)
        ),
    )
    script = [ahead] * 3 + [balance] * 10
    for k, s3 in enumerate(script):
        rig.at(0.04 * k)
        rig.pose(0.5 + 0.005 * k, 0.5, 0.0)
        s4 = ahead if s3 == ahead else av.offset_ticks + 0.4 * span
        rig.ring([0, 0, 0, s3, s4, 0, 0, 0])
        assert rig.tick(schema) is Status.RUNNING
    assert out[-1].kind is ActionKind.COMMON
    if pushes_left:
        assert out[-1].y_mps > 0.5 * av.alphas_mps[3] * math.sin(av.phi_inner_rad) * 0.4
        assert schema.feedback_message == "passing left"
    else:
        assert abs(out[-1].y_mps) < 0.02 * av.alphas_mps[3]
        assert schema.feedback_message == "deflecting"


@pytest.mark.parametrize(("leader_passable", "gives_up"), [(True, False), (False, True)])
def test_a_pass_is_given_up_when_the_robot_passed_drives_off_at_speed(
    rig, leader_passable, gives_up
):
    # the 15-robot run's amiro7: allowed to pass amiro3 while it merged (slow for a moment), it
    # committed to a side; amiro3 then drove at full speed and amiro7 ran beside it 40 mm off
    # its line into the next curve, out of the band. A pass of a leader no longer passable is
    # given up (the robot falls in behind it); one of a leader still passable is finished.
    from auranav.amiro.ring_sensor import ring_ticks_at
    from auranav.bus.messages import Feedback
    from auranav.schemas.traffic_advice import (
        FOLLOW_SENDER,
        TrafficAdvice,
        traffic_advice_topic,
    )

    cfg = SchemaConfig.preset("default")
    feedback = rig.capture(topics.feedback(ROBOT), Feedback)
    schema = AvoidObstacle(ROBOT, cfg)
    schema.attach(rig.bus)
    schema.start()
    near = ring_ticks_at(0.06)

    def advise(t: float, may_pass: bool, passable: bool) -> None:
        advice = TrafficAdvice(ROBOT, "amiro2", 0.06, 0.1, may_pass, "test", t, passable)
        rig.publish(traffic_advice_topic(ROBOT), TrafficAdvice, advice)

    rig.at(0.0)
    advise(0.0, True, True)
    rig.pose(0.5, 0.5, 0.0)
    rig.ring([0, 0, 0, near, near + 40, 0, 0, 0])
    assert rig.tick(schema) is Status.RUNNING
    assert schema._side.side != 0.0  # committed: a pass is under way
    rig.at(0.1)
    advise(0.1, False, leader_passable)  # amiro2 now drives at speed / still stands
    rig.pose(0.51, 0.5, 0.0)
    rig.ring([0, 0, 0, near, near + 40, 0, 0, 0])
    assert rig.tick(schema) is Status.RUNNING
    follows = [f.factor for f in feedback if f.sender == FOLLOW_SENDER]
    if gives_up:
        assert schema._side.side == 0.0 and schema.following == "amiro2"
        assert follows and follows[-1] < 1.0  # falls in behind: slowed by the gap
        assert schema.output is None  # no vector round it any more
    else:
        assert schema._side.side != 0.0 and schema.following == ""
        assert not follows or follows[-1] == 1.0
        assert schema.output is not None  # still steering round it
