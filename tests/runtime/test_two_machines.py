"""Two machines and the link between them: a lost link stops the cut-off robot, a short outage
is ridden out, a long one fails its order with the reason.

Two ``auranav launch`` processes, one per machine profile of one launch file: ``pc`` (hub on
127.0.0.1: simulator, planner, amiro1's and amiro2's controllers) and ``robot`` (hub on
127.0.0.2: amiro3's controller). The robot's hub links to the pc's hub through a
:class:`~link_proxy.LinkProxy` on 127.0.0.2 that the test cuts and restores (both hubs and
every node keep running, as when a cable is pulled). While the link is down amiro3 gets no
drive command: it stops within 0.5 s on the simulator's stamps (its drive watchdog) and the
planner's schema guard holds its plan; back within 10 s, the goals are sent again and the round
finishes. A second outage beyond the launch file's ``outage_limit_s`` (10 s) fails amiro3's
order with the reason.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fleet_harness import (
    FLEET_TEST_TIMEOUT_S,
    MOVING_WITHIN_S,
    SCENARIO,
    STARTUP_S,
    SpeedWatch,
)
from link_proxy import LinkProxy

from auranav.bus.zenoh_config import ZenohSettings
from auranav.planning.messages import OrderStatus
from auranav.runtime.client import FleetClient
from auranav.runtime.processes import ManagedProcess, auranav_command

pytestmark = [pytest.mark.slow, pytest.mark.timeout(FLEET_TEST_TIMEOUT_S * 2)]

LAUNCH = """
scenario: {scenario}
speed: 1.0
data_dir: data
grace_s: 10
nice: -5
outage_limit_s: 10
machines:
  pc: {{hub: "tcp/127.0.0.1:{pc}"}}
  robot: {{hub: "tcp/127.0.0.2:{robot}", connect: ["tcp/127.0.0.2:{link}"]}}
nodes:
  - {{kind: sim, nice: -10, machine: pc}}
  - {{kind: planner, machine: pc}}
  - {{kind: controller, robot: amiro1, machine: pc}}
  - {{kind: controller, robot: amiro2, machine: pc}}
  - {{kind: controller, robot: amiro3, machine: robot}}
"""
ROUND = {"amiro2": "Assembly 1", "amiro3": "Assembly 2", "amiro1": "Stock 2"}
CUT = "amiro3"
SHORT_OUTAGE_S = 4.0
"""A link outage the fleet rides out (the issue: back within 10 s)."""
LONG_OUTAGE_S = 16.0
"""An outage beyond the launch file's outage_limit_s (10 s)."""
ROUND_WALL_S = 400.0
"""Longest wall time for the round at real time (about 40 s of driving plus the outage)."""


def _port() -> int:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class TwoMachines:
    """The launch file, the link proxy and one launcher per machine."""

    def __init__(self, directory: Path) -> None:
        self.ports = {"pc": _port(), "robot": _port(), "link": _port()}
        self.file = directory / "two_machines.yaml"
        self.file.write_text(LAUNCH.format(scenario=SCENARIO, **self.ports))
        self.link = LinkProxy(("127.0.0.2", self.ports["link"]), ("127.0.0.1", self.ports["pc"]))
        self.launchers = {
            machine: ManagedProcess(
                f"launch-{machine}",
                auranav_command(
                    "launch",
                    str(self.file),
                    "--machine",
                    machine,
                    "--log-dir",
                    str(directory / f"logs-{machine}"),
                ),
            )
            for machine in ("pc", "robot")
        }
        self.directory = directory

    def start(self) -> None:
        self.link.up()
        for launcher in self.launchers.values():
            launcher.start()
        for launcher in self.launchers.values():
            launcher.wait_for_line("fleet up", STARTUP_S)

    def close(self) -> None:
        for launcher in self.launchers.values():
            launcher.stop(grace_s=15)
        self.link.down()

    def planner_log(self) -> str:
        return (self.directory / "logs-pc" / "planner.log").read_text()


@pytest.fixture(scope="module")
def machines(tmp_path_factory) -> Iterator[TwoMachines]:
    two = TwoMachines(tmp_path_factory.mktemp("two_machines"))
    try:
        two.start()
        yield two
    finally:
        two.close()


@pytest.fixture
def client(machines: TwoMachines) -> Iterator[FleetClient]:
    client = FleetClient(ZenohSettings(hub=f"tcp/127.0.0.1:{machines.ports['pc']}"), "test")
    try:
        yield client
    finally:
        client.close()


def _wait_ended(client: FleetClient, ids: list[int], timeout_s: float) -> dict[int, OrderStatus]:
    deadline = time.monotonic() + timeout_s
    while True:
        reports = {i: client.status(i) for i in ids}
        if all(r.status.terminal for r in reports.values()) or time.monotonic() > deadline:
            return {i: r.status for i, r in reports.items()}
        client.executor.run_for(0.5)


def _still(watch: SpeedWatch, t0: float, t1: float) -> bool:
    inside = [v for t, v in watch.samples if t0 <= t <= t1]
    return bool(inside) and max(inside) < 0.01


def test_a_short_outage_stops_the_cut_off_robot_and_the_round_finishes(
    machines: TwoMachines, client: FleetClient
) -> None:
    watch = SpeedWatch(client, CUT, 1.0)
    ids = [client.submit(robot, station).order_id for robot, station in ROUND.items()]
    assert watch.moving(timeout_s=MOVING_WITHIN_S, faster_than_mps=0.06), "amiro3 never cruised"
    machines.link.down()
    cut_at = time.monotonic()
    stop_s = watch.stopped_after(cut_at)
    print(f"link cut: amiro3 below 1 cm/s after {stop_s:.3f} s (simulator stamps)")
    assert stop_s < 0.5
    time.sleep(max(0.0, cut_at + SHORT_OUTAGE_S - time.monotonic()))
    client.executor.run_for(1.0)  # the samples of the outage arrive
    assert _still(watch, cut_at + 0.5, cut_at + SHORT_OUTAGE_S), "amiro3 moved while cut off"
    machines.link.up()
    assert watch.moving(timeout_s=MOVING_WITHIN_S), "amiro3 did not go on after the link returned"
    statuses = _wait_ended(client, ids, ROUND_WALL_S)
    assert all(s is OrderStatus.SUCCEEDED for s in statuses.values()), [
        client.status(i) for i in ids
    ]
    log = machines.planner_log()
    assert "amiro3: motor schema move_robot died" in log
    assert "amiro3: motor schema move_robot is back" in log


def test_a_long_outage_fails_the_cut_off_robots_order_with_the_reason(
    machines: TwoMachines, client: FleetClient
) -> None:
    watch = SpeedWatch(client, CUT, 1.0)
    order = client.submit(CUT, "Testing")
    assert watch.moving(timeout_s=MOVING_WITHIN_S, faster_than_mps=0.06), "amiro3 never cruised"
    machines.link.down()
    try:
        cut_at = time.monotonic()
        assert watch.stopped_after(cut_at) < 0.5
        deadline = cut_at + LONG_OUTAGE_S + 30.0
        while client.status(order.order_id).status is OrderStatus.RUNNING:
            assert time.monotonic() < deadline, "the order outlived the outage limit"
            client.executor.run_for(0.5)
        report = client.status(order.order_id)
        assert report.status is OrderStatus.FAILED
        assert "amiro3 unreachable for more than 10 s (process or link down)" in report.reason
        assert time.monotonic() - cut_at >= 10.0
    finally:
        machines.link.up()
