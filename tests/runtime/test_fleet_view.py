"""A running distributed fleet seen from outside (issue 14): auranav view and auranav record.

The fleet of the round test (simulator, planner, one controller per robot, each its own
process, 2x real time) is watched by a :class:`~auranav.view.fleet_feed.RemoteFeed` behind the
web server (on a free loopback port) and recorded by ``auranav record`` in its own process. An
order submitted through the view's HTTP API goes to the mission planner over zenoh and is
followed to its end; a bad station answers with the planner's one-line error; the recording
holds the robots' poses, plan states and the order's events.

The order sends amiro2 to Assembly 1, where amiro3 stands without an order: the planner parks
amiro3 elsewhere (as the in-process runner does), else amiro2 would wait behind it on the side
track until the order's time limit. The recorder is stopped (SIGTERM) once the order has ended.
"""

from __future__ import annotations

import json
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from dataclasses import replace

import pytest
from fleet_harness import SCENARIO, STARTUP_S, Fleet, running_fleet
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from auranav.bus.zenoh_config import ZenohSettings
from auranav.planning.messages import order_line
from auranav.runtime.nodes import NodeSpec
from auranav.runtime.remote_fleet import RemoteFleet
from auranav.view.fleet_feed import RemoteFeed
from auranav.view.live_view import LiveView
from auranav.view.server import ViewServer

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]

LAUNCH = """
scenario: {scenario}
speed: 2.0
data_dir: data
grace_s: 10
nice: -5
machines:
  local: {{hub: {hub}}}
nodes:
  - {{kind: sim, nice: -10}}
  - {{kind: planner}}
  - {{kind: controller, robot: all}}
"""


@pytest.fixture(scope="module")
def fleet(tmp_path_factory) -> Iterator[Fleet]:
    yield from running_fleet(tmp_path_factory, "view", LAUNCH)


def post(url: str, body: dict) -> tuple[int, dict]:
    request = urllib.request.Request(url, data=json.dumps(body).encode())
    try:
        with urllib.request.urlopen(request, timeout=60) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def test_issue_14_view_and_record_a_distributed_fleet(fleet: Fleet) -> None:
    out = fleet.directory / "fleet.mcap"
    recorder = fleet.client_process(
        "recorder",
        "record",
        str(out),
        "--scenario",
        str(SCENARIO),
        "--speed",
        str(fleet.speed),
        "--duration",
        "300",  # a bound only: SIGTERM ends it once the order has ended
    )
    scenario = NodeSpec("hub", scenario=str(SCENARIO)).load_scenario()
    settings = replace(ZenohSettings.from_env(), hub=fleet.hub)
    remote = RemoteFleet(settings, scenario, speed=fleet.speed, name="viewer")
    feed = RemoteFeed(remote)
    view = LiveView(feed, ViewServer(feed, port=0))
    view.start()
    try:
        # the recorder node is niced and starts beside the loaded fleet (imports, route graph)
        recorder.wait_for_line("^recording ", STARTUP_S)
        deadline = time.monotonic() + 120
        while feed.frame is None or len(feed.frame.robots) < 3:
            assert time.monotonic() < deadline, "no tracking fixes of all three robots"
            time.sleep(0.5)
        status, answer = post(view.url + "api/orders", {"robot": "amiro2", "station": "Stock 9"})
        assert status == 422 and "failed: unknown station 'Stock 9'" in answer["line"]
        status, answer = post(view.url + "api/orders", {"robot": "amiro2", "station": "Assembly 1"})
        assert status == 200 and answer["line"].endswith("-> Assembly 1: queued"), answer
        order_id = answer["order"]["order_id"]
        deadline = time.monotonic() + 240
        while True:
            frame = feed.frame
            assert frame is not None
            report = next((o for o in frame.orders if o.order_id == order_id), None)
            if report is not None and report.status.terminal:
                break
            assert time.monotonic() < deadline, f"order {order_id} did not end: {report}"
            time.sleep(0.5)
        # the order ends (whether it succeeds depends on the loaded fleet, not on the view)
        final = order_line(report)
        assert "parking: amiro3 parks on " in fleet.log("planner")  # off the needed station
        states = {r.name: r.state for r in frame.robots}
        assert set(states) == {"amiro1", "amiro2", "amiro3"}
    finally:
        view.stop()
    time.sleep(2.0)  # the order's end reaches the recorder's next frame (10 Hz) too
    assert recorder.alive(), recorder.output
    code = recorder.stop(grace_s=120)  # SIGTERM ends the recording; the file is kept
    assert code == 0, recorder.output
    assert out.exists(), recorder.output
    with out.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        topics: dict[str, int] = {}
        events = []
        for _, channel, _, proto in reader.iter_decoded_messages():
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            if channel.topic == "/events":
                events.append(proto.message)  # type: ignore[attr-defined]
    assert topics["/amiro2/pose"] > 50 and topics["/robots"] == topics["/amiro2/pose"]
    assert final in events  # the recorder node saw the order end as the view did
