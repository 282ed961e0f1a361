import math

import pytest

from auranav.schemas.planar import Pose2, wrap_angle
from auranav.schemas.pose_fusion import PoseFusion


def close(a: Pose2, b: Pose2, tol=1e-9):
    return (
        abs(a.x_m - b.x_m) < tol
        and abs(a.y_m - b.y_m) < tol
        and abs(wrap_angle(a.heading_rad - b.heading_rad)) < tol
    )


def test_no_estimate_before_first_fix():
    f = PoseFusion()
    f.add_odometry(Pose2(0, 0, 0), 0.0)
    assert f.estimate() is None


def test_odometry_carries_the_estimate_between_fixes():
    f = PoseFusion(use_odometry=True, fix_weight=1.0)
    # odometry frame rotated and shifted against the map: odom (0,0,0) is map (1,2,pi/2)
    f.add_odometry(Pose2(0.0, 0.0, 0.0), 0.0)
    f.add_fix(Pose2(1.0, 2.0, math.pi / 2), 0.0)
    f.add_odometry(Pose2(0.1, 0.0, 0.0), 0.05)  # 0.1 m forward in odom = north in map
    est = f.estimate()
    assert est is not None
    assert close(est.pose, Pose2(1.0, 2.1, math.pi / 2))
    assert est.stamp_s == 0.05 and est.fix_stamp_s == 0.0


def test_without_odometry_returns_the_last_fix():
    f = PoseFusion(use_odometry=False)
    f.add_odometry(Pose2(5.0, 5.0, 0.0), 0.0)
    f.add_fix(Pose2(1.0, 1.0, 0.3), 0.1)
    f.add_odometry(Pose2(6.0, 5.0, 0.0), 0.2)
    est = f.estimate()
    assert est is not None and close(est.pose, Pose2(1.0, 1.0, 0.3)) and est.stamp_s == 0.1


def test_fix_weight_blends_towards_the_fix():
    f = PoseFusion(use_odometry=True, fix_weight=0.5)
    f.add_odometry(Pose2(0.0, 0.0, 0.0), 0.0)
    f.add_fix(Pose2(0.0, 0.0, 0.0), 0.0)
    f.add_odometry(Pose2(1.0, 0.0, 0.0), 1.0)
    f.add_fix(Pose2(1.0, 0.01, 0.0), 1.0)  # fix says 1 cm left of odometry
    est = f.estimate()
    assert est is not None
    assert est.pose.x_m == pytest.approx(1.0)
    assert est.pose.y_m == pytest.approx(0.005)
    f.add_odometry(Pose2(1.1, 0.0, 0.0), 1.05)
    est = f.estimate()
    assert (
        est is not None
        and est.pose.x_m == pytest.approx(1.1)
        and est.pose.y_m == pytest.approx(0.005)
    )


def test_fix_weight_range():
    with pytest.raises(ValueError, match="fix_weight"):
        PoseFusion(fix_weight=0.0)
