import math

import pytest

from auranav.bus import topics
from auranav.bus.errors import StaleError
from auranav.bus.messages import Feedback
from auranav.schemas.config import PerceptionConfig
from auranav.schemas.errors import StaleInput
from auranav.schemas.get_pose import GetPose
from auranav.schemas.perception import FeedbackGain, get_ring_values

ROBOT = "amiro1"


def test_latest_ring_values_with_age_and_stale_fault(rig):
    ring = get_ring_values(ROBOT, max_age_s=0.25)
    ring.setup(rig.bus)
    with pytest.raises(StaleInput, match="/amiro1/proximity_ring/values is stale: no message yet"):
        ring.get()
    rig.at(1.0)
    rig.ring([0, 0, 5, 80, 0, 0, 0, 0])
    rig.at(1.1)
    reading = ring.get()
    assert reading.value[3] == 80.0 and reading.stamp_s == 1.0
    assert reading.age_s == pytest.approx(0.1)
    rig.at(1.3)
    with pytest.raises(StaleError) as info:  # StaleInput is the bus's StaleError
        ring.get()
    assert isinstance(info.value, StaleInput)
    assert info.value.topic == topics.proximity_ring(ROBOT)
    assert info.value.age_s == pytest.approx(0.3) and info.value.max_age_s == 0.25


def test_get_pose_fuses_odometry_between_fixes(rig):
    pose = GetPose(ROBOT, PerceptionConfig(odometry_between_fixes=True, fix_weight=1.0))
    pose.setup(rig.bus)
    rig.at(0.0)
    rig.pose(1.0, 2.0, math.pi / 2, odom=(1.0, 2.0, 0.0))  # odom frame shifted (heading same)
    from auranav.bus.messages import Odometry, Pose2D

    rig.at(0.05)
    # odometry moved 5 mm along its own x (the robot faces +y in the map after the fix offset)
    rig.publish(
        topics.odom(ROBOT), Odometry, Odometry(Pose2D(0.005, 0.0, math.pi / 2), 0.1, 0.0, 0.05)
    )
    est = pose.get()
    assert est.value.x_m == pytest.approx(1.005) and est.value.y_m == pytest.approx(2.0)
    assert est.age_s == pytest.approx(0.0)
    rig.at(0.3)
    with pytest.raises(StaleInput, match="/amiro1/odom is stale"):
        pose.get()
    rig.at(0.6)
    with pytest.raises(StaleInput, match="/amiro1/pose is stale"):
        pose.get()


def test_get_pose_thesis_mode_uses_the_fix_only(rig):
    pose = GetPose(ROBOT, PerceptionConfig(odometry_between_fixes=False, fix_weight=1.0))
    pose.setup(rig.bus)
    rig.at(0.2)
    rig.pose(0.3, 0.4, 0.1)
    rig.at(0.25)
    est = pose.get()
    assert (est.value.x_m, est.value.y_m, est.value.heading_rad) == pytest.approx((0.3, 0.4, 0.1))
    assert est.age_s == pytest.approx(0.05)


def test_feedback_gain_is_the_product_of_addressed_factors(rig):
    gain = FeedbackGain(ROBOT, "move_to_target")
    gain.setup(rig.bus)
    topic = topics.feedback(ROBOT)
    rig.publish(topic, Feedback, Feedback("wait_for_obstacle", None, 0.0, 0.0))
    assert gain.gain == 0.0
    rig.publish(topic, Feedback, Feedback("other", "move_to_target", 2.0, 0.0))
    rig.publish(topic, Feedback, Feedback("other2", "stay_on_path", 5.0, 0.0))  # not for us
    rig.publish(topic, Feedback, Feedback("wait_for_obstacle", None, 1.0, 0.0))
    assert gain.gain == 2.0
    assert gain.factors == {"wait_for_obstacle": 1.0, "other": 2.0}
