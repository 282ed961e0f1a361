from __future__ import annotations

import enum

import pytest

from auranav.bus import topics
from auranav.bus.errors import TopicNameError


class SchemaId(enum.Enum):
    STAY_ON_PATH = "stay_on_path"


def test_robot_topic_names() -> None:
    r = "amiro1"
    assert topics.cmd_vel(r) == "/amiro1/cmd_vel"
    assert topics.odom(r) == "/amiro1/odom"
    assert topics.pose(r) == "/amiro1/pose"
    assert topics.proximity_ring(r) == "/amiro1/proximity_ring/values"
    assert topics.proximity_floor(r) == "/amiro1/proximity_floor/values"
    assert topics.rfid_tag_list(r) == "/amiro1/rfid_tag_list"
    assert topics.interconnection(r) == "/amiro1/interconnection"
    assert topics.feedback(r) == "/amiro1/feedback"
    assert topics.call(r, "move_robot") == "/amiro1/call_move_robot"
    assert topics.call(r, SchemaId.STAY_ON_PATH) == "/amiro1/call_stay_on_path"


def test_wire_layout_names() -> None:
    a = "/amiro1/call_move_robot"
    assert topics.action_goal(a) == a + "/goal"
    assert topics.action_cancel(a) == a + "/cancel"
    assert topics.action_status(a) == a + "/status"
    assert topics.action_feedback(a) == a + "/feedback"
    assert topics.action_result(a) == a + "/result"
    assert topics.service_request("/beacon") == "/beacon/request"
    assert topics.service_reply("/beacon", "amiro1_ctl", 3) == "/beacon/reply/amiro1_ctl_c3"


def test_key_expr_drops_leading_slash() -> None:
    assert topics.key_expr("/amiro1/proximity_ring/values") == "amiro1/proximity_ring/values"


@pytest.mark.parametrize(
    "bad", ["", "amiro1/cmd_vel", "/amiro1/", "//x", "/a b", "/a/*", "/1robot/x", "/a/b$"]
)
def test_bad_topic_names(bad: str) -> None:
    with pytest.raises(TopicNameError, match="bad name"):
        topics.validate_topic(bad)


@pytest.mark.parametrize("bad", ["", "a/b", "amiro 1", "1amiro", "*"])
def test_bad_robot_names(bad: str) -> None:
    with pytest.raises(TopicNameError, match="must start with a letter"):
        topics.cmd_vel(bad)


def test_bad_schema_id() -> None:
    with pytest.raises(TopicNameError, match="schema id"):
        topics.call("amiro1", "stay on path")
