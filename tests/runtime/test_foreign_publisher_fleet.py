"""Issue 12: a foreign zenoh publisher floods a robot's topics; the fleet's orders still succeed.

``auranav launch`` runs the simulator, the planner and one controller process per robot (one
robot here). While amiro1 drives from Stock 1 to Stock 2, a raw zenoh client that is no auranav
component puts random bytes, frames of the wrong message type and oversized frames on every
one of amiro1's topics, 20 times a second. Every component drops them (they never reach a
callback); the order succeeds; each node logs at most a bounded number of drop warnings per
topic (``DROP_LOG_BURST`` per ``DROP_LOG_PERIOD_S``).
"""

from __future__ import annotations

import random
import re
import threading
import time
from collections.abc import Iterator

import pytest
import zenoh
from fleet_harness import SCENARIO, Fleet, fleet_client

from auranav.bus import Codec, DriveCommand, bus_registry
from auranav.bus.zenoh_config import free_loopback_endpoint, loopback_config
from auranav.bus.zenoh_transport import DROP_LOG_BURST, DROP_LOG_PERIOD_S
from auranav.bus.zenoh_wire import MAX_FRAME_BYTES, encode_frame
from auranav.planning.messages import OrderStatus
from auranav.runtime.client import FleetClient

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]
START_TIMEOUT_S = 300.0
"""Wall time for the fleet to come up on a heavily loaded machine."""

LAUNCH = """
scenario: {scenario}
robots: 1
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
TOPICS = (
    "cmd_vel",
    "odom",
    "pose",
    "proximity_ring/values",
    "proximity_floor/values",
    "rfid_tag_list",
    "interconnection",
    "feedback",
)


@pytest.fixture(scope="module")
def fleet(tmp_path_factory) -> Iterator[Fleet]:
    fleet = Fleet(tmp_path_factory.mktemp("foreign"), free_loopback_endpoint(), LAUNCH)
    assert fleet.file.read_text().count(str(SCENARIO)) == 1
    try:
        fleet.start(timeout_s=START_TIMEOUT_S)
        yield fleet
    finally:
        fleet.close()


@pytest.fixture
def client(fleet: Fleet) -> Iterator[FleetClient]:
    yield from fleet_client(fleet)


class Intruder:
    """A raw zenoh client putting garbage on amiro1's topics until stopped."""

    def __init__(self, hub: str) -> None:
        self.session = zenoh.open(loopback_config(listen=[], connect=[hub], mode="client"))
        self.publishers = [self.session.declare_publisher(f"amiro1/{t}") for t in TOPICS]
        codec = Codec(bus_registry())
        rng = random.Random(12)
        self.payloads = [
            encode_frame(codec, DriveCommand(0.8, 4.0, 0.0)),  # wrong type except on cmd_vel
            b"AN\x01" + b"{" * 64,
            b"AN\x01" + b"x" * (MAX_FRAME_BYTES + 1),
            *(bytes(rng.randrange(256) for _ in range(40)) for _ in range(8)),
        ]
        self.sent = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        k = 0
        while not self._stop.wait(0.05):
            payload = self.payloads[k % len(self.payloads)]
            for publisher in self.publishers:
                if payload is self.payloads[0] and publisher is self.publishers[0]:
                    continue  # a DriveCommand on cmd_vel would be a valid (foreign) command
                publisher.put(payload, attachment=b"intruder")
            self.sent += 1
            k += 1

    def __enter__(self) -> Intruder:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(5)
        self.session.close()


def test_issue_12_garbage_on_a_robots_topics_the_order_still_succeeds(fleet, client):
    started = time.monotonic()
    with Intruder(fleet.hub) as intruder:
        report = client.submit("amiro1", "Stock 2")
        assert report.status is not OrderStatus.FAILED, report
        deadline = time.monotonic() + 180
        while not client.status(report.order_id).status.terminal:
            assert time.monotonic() < deadline, client.status(report.order_id)
            client.executor.run_for(0.5)
    elapsed_s = time.monotonic() - started
    final = client.status(report.order_id)
    assert final.status is OrderStatus.SUCCEEDED, final
    assert intruder.sent > 20
    bound = (int(elapsed_s / DROP_LOG_PERIOD_S) + 2) * DROP_LOG_BURST
    for name in ("sim", "amiro1_controller"):
        text = fleet.log(name)
        drops = re.findall(r"dropped a message on (\S+) from intruder", text)
        assert drops, f"{name} logged no drop"
        for topic in set(drops):
            assert drops.count(topic) <= bound, (name, topic, drops.count(topic), bound)
