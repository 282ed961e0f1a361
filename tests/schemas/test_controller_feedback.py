"""Action feedback of the schema controller: sent on change, at most every feedback period."""

import pytest

from auranav.bus import topics
from auranav.bus.messages import Empty
from auranav.errors import InputError
from auranav.schemas.config import SchemaConfig
from auranav.schemas.controller import FEEDBACK_PERIOD_S, SchemaController
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import SchemaFeedback, SchemaResult
from auranav.schemas.status import Status

ROBOT = "amiro1"


def _run(rig, world, period_s: float) -> tuple[list[str], object]:
    """Tick a schema whose text changes every 10 ms tick for 1 s; return the feedback seen."""
    controller = SchemaController(
        ROBOT, SchemaConfig.preset("default"), world, feedback_period_s=period_s
    )
    controller.attach(rig.bus)
    schema = controller[SchemaId.WAIT_FOR_OBSTACLE]

    def update() -> Status:
        schema.feedback_message = f"tick {schema.ticks}"
        return Status.SUCCESS if schema.ticks == 100 else Status.RUNNING

    schema.update = update  # type: ignore[method-assign]
    client = rig.bus.action_client(
        topics.call(ROBOT, SchemaId.WAIT_FOR_OBSTACLE), Empty, SchemaFeedback, SchemaResult
    )
    seen: list[str] = []
    handle = client.send_goal(Empty(), on_feedback=lambda f: seen.append(f.text))
    rig.spin()
    for i in range(100):
        rig.at(0.01 * i)
        controller.tick(SchemaId.WAIT_FOR_OBSTACLE)
        rig.spin()
    return seen, handle


def test_feedback_is_throttled_to_its_period_and_the_result_carries_the_last_text(rig, world):
    seen, handle = _run(rig, world, FEEDBACK_PERIOD_S)
    assert FEEDBACK_PERIOD_S == pytest.approx(0.2)
    # ticks at 0.00, 0.01, ..., 0.99 s: the first at once, then one per 0.2 s
    assert seen == ["tick 1", "tick 21", "tick 41", "tick 61", "tick 81"]
    assert handle.done() and handle.text == "tick 100"


def test_feedback_period_zero_sends_every_change(rig, world):
    seen, _ = _run(rig, world, 0.0)
    assert seen == [f"tick {i}" for i in range(1, 101)]


def test_bad_feedback_period_is_refused(world):
    with pytest.raises(InputError, match="feedback_period_s"):
        SchemaController(ROBOT, SchemaConfig.preset("default"), world, feedback_period_s=-1.0)
