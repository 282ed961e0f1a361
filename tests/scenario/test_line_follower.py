import pytest

from auranav.errors import InputError
from auranav.scenario.loop_lap import loop_course, run_laps
from auranav.schemas.line_follower import LineFollowerConfig, PidLineFollower


def test_pid_law_matches_the_amiro_ros_formula():
    f = PidLineFollower("amiro1")
    v, w = f.command(10000.0)
    assert w == pytest.approx(1e-5 * (2.1 * 1e4 + 0.2 * 1e4))  # no derivative on the first tick
    assert v == pytest.approx(max(0.02, 0.07 - 0.25 * abs(w)))
    v, w = f.command(10000.0)  # integral grows, derivative zero
    assert w == pytest.approx(1e-5 * (2.1 * 1e4 + 0.2 * 2e4))
    with pytest.raises(InputError, match="samples must be an integer >= 1"):
        LineFollowerConfig(samples=0)


@pytest.mark.slow
def test_pid_and_schemas_follow_the_loop():
    course = loop_course()
    pid = run_laps("pid", laps=0.25, speed_mps=0.07, course=course)
    assert pid.timing.finished and pid.xte.mean_mm < 5.0
    assert 0.04 < pid.mean_speed_mps <= 0.07
    schemas = run_laps("schemas", laps=0.25, speed_mps=0.1, course=course)
    assert schemas.timing.finished and schemas.xte.mean_mm < 2.0
    assert schemas.mean_speed_mps > 0.09
