import pytest

from auranav.amiro.ring_sensor import ring_ticks_at
from auranav.schemas.config import SchemaConfig, WaitForObstacleConfig
from auranav.schemas.obstacle_gate import ObstacleGate


def ring(front=0.0, index=3):
    values = [0.0] * 8
    values[index] = front
    return values


def test_default_thresholds_are_derived_from_the_fitted_response():
    cfg = SchemaConfig.preset("default").wait_for_obstacle
    assert cfg.stop_ticks == round(ring_ticks_at(0.10)) == 78
    assert cfg.release_ticks == round(ring_ticks_at(0.12)) == 49
    assert cfg.sensors == (2, 3, 4, 5)


def test_stops_at_threshold_and_releases_with_hysteresis_after_hold():
    cfg = WaitForObstacleConfig(stop_ticks=78, release_ticks=49, min_hold_s=0.2)
    gate = ObstacleGate(cfg)
    script = [  # (time, ticks on sensor 3, expected blocked)
        (0.00, 10, False),
        (0.04, 77, False),
        (0.08, 78, True),  # at the threshold: stop
        (0.12, 60, True),  # between thresholds: still stopped
        (0.16, 40, True),  # below release but held only 0.08 s
        (0.28, 40, False),  # held 0.2 s: release
        (0.32, 60, False),  # between thresholds: stays released
        (0.36, 80, True),
    ]
    for t, ticks, expected in script:
        assert gate.update(ring(ticks), t) is expected, (t, ticks)


def test_every_watched_sensor_counts_and_unwatched_do_not():
    gate = ObstacleGate(WaitForObstacleConfig(sensors=(2, 3, 4, 5), min_hold_s=0.0))
    assert gate.update(ring(100, index=0), 0.0) is False
    for i in (2, 3, 4, 5):
        gate.reset()
        assert gate.update(ring(100, index=i), 0.0) is True


def test_thesis_preset_has_no_hysteresis():
    gate = ObstacleGate(SchemaConfig.preset("thesis").wait_for_obstacle)
    assert gate.update(ring(20000, index=4), 0.0) is True
    assert gate.update(ring(19999, index=4), 0.04) is False


def test_bad_config_and_input():
    with pytest.raises(ValueError, match="release_ticks must be <= stop_ticks"):
        WaitForObstacleConfig(stop_ticks=10, release_ticks=20)
    with pytest.raises(ValueError, match="ring indices"):
        WaitForObstacleConfig(sensors=(8,))
    with pytest.raises(ValueError, match="8 entries"):
        ObstacleGate(WaitForObstacleConfig()).update([0.0] * 4, 0.0)
