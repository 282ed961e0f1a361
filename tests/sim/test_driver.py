import numpy as np
import pytest
from sim_floors import line_floor

from auranav.bus import (
    Bus,
    DriveCommand,
    Executor,
    FloorValues,
    Odometry,
    PoseFix,
    RfidReading,
    RingValues,
    topics,
)
from auranav.sim.config import SimConfig
from auranav.sim.driver import SimDriver
from auranav.sim.floor_map import TagPosition
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim


class LineFollower:
    """A small scripted controller: steer on the two front floor sensors, 20 Hz."""

    def __init__(self, bus: Bus, robot: str, speed_mps: float) -> None:
        self.bus = bus
        self.floor = bus.latest(topics.proximity_floor(robot), FloorValues)
        self.cmd = bus.publisher(topics.cmd_vel(robot), DriveCommand)
        self.speed_mps = speed_mps
        self.enabled = True

    def tick(self) -> None:
        if not self.enabled or self.floor.value is None:
            return
        front_right, _, _, front_left = self.floor.value.ticks
        error = (front_left - front_right) / 30000.0  # > 0: drifted left of the line
        self.cmd.publish(DriveCommand(self.speed_mps, -3.0 * error, self.bus.clock.now_s()))


def _setup(config: SimConfig | None = None) -> tuple[Bus, Executor, SimDriver, AmiroSim]:
    sim = AmiroSim(
        line_floor(),
        [RobotSpec("amiro1", 0.3, 1.004, 0.04)],
        tags=[TagPosition(5, 1.0, 1.0)],
        config=config,
    )
    bus = Bus(node="sim_test")
    executor = Executor(bus)
    driver = SimDriver(sim, bus, seed=3)
    executor.add(driver, rate_hz=driver.rate_hz, name="sim")
    return bus, executor, driver, sim


def test_drives_along_a_line_from_bus_commands_and_publishes_every_topic() -> None:
    bus, executor, driver, sim = _setup()
    counts = {name: 0 for name in ("ring", "floor", "rfid", "odom", "pose")}
    tags_seen: set[int] = set()

    def counter(name: str):  # type: ignore[no-untyped-def]
        def on_message(message: object) -> None:
            counts[name] += 1
            if isinstance(message, RfidReading):
                tags_seen.update(message.tag_ids)

        return on_message

    bus.subscribe(topics.proximity_ring("amiro1"), RingValues, counter("ring"))
    bus.subscribe(topics.proximity_floor("amiro1"), FloorValues, counter("floor"))
    bus.subscribe(topics.rfid_tag_list("amiro1"), RfidReading, counter("rfid"))
    bus.subscribe(topics.odom("amiro1"), Odometry, counter("odom"))
    bus.subscribe(topics.pose("amiro1"), PoseFix, counter("pose"))
    controller = LineFollower(bus, "amiro1", 0.1)
    executor.add(controller, rate_hz=20.0, name="controller")
    offsets = []
    for k in range(1, 101):
        executor.run_until(0.1 * k)
        offsets.append(sim.true_pose[0, 1] - 1.0)
    pose = sim.true_pose[0]
    assert pose[0] == pytest.approx(1.3, abs=0.03)  # 10 s at 0.1 m/s
    assert np.abs(offsets).max() < 0.012  # the front sensors never left the 2 cm line
    assert driver.events == [] and not driver.terminated
    assert 5 in tags_seen
    # rates over 10 s: floor 100 Hz, ring/rfid 25 Hz, odom 50 Hz, pose 15 Hz (t = 0 included)
    assert counts == {"ring": 251, "floor": 1001, "rfid": 251, "odom": 501, "pose": 151}
    # the controller stops talking: the watchdog stops the robot 0.3 s later
    controller.enabled = False
    executor.run_for(0.25)
    moving = sim.true_pose[0, 0]
    assert moving > pose[0] + 0.02
    executor.run_for(0.5)
    stopped = sim.true_pose[0, 0]
    executor.run_for(0.5)
    assert sim.true_pose[0, 0] == pytest.approx(stopped, abs=1e-5)


def test_stamps_follow_the_bus_clock() -> None:
    bus, executor, driver, _ = _setup()
    fixes = bus.latest(topics.pose("amiro1"), PoseFix)
    executor.run_until(1.0)
    assert fixes.value is not None
    assert fixes.value.stamp_s == pytest.approx(1.0, abs=0.07)
    assert fixes.value.frame == "map"


def test_drives_a_leg_of_the_built_in_assembly_line() -> None:
    from auranav.world.world import load_world

    world = load_world("aal")
    sim = AmiroSim(world, [RobotSpec("amiro1", 2.70, 1.9647 + 0.003, 0.03)], tags=world.tags)
    bus = Bus(node="aal_test")
    executor = Executor(bus)
    driver = SimDriver(sim, bus, seed=5)
    executor.add(driver, rate_hz=driver.rate_hz, name="sim")
    executor.add(LineFollower(bus, "amiro1", 0.1), rate_hz=20.0, name="controller")
    reads: list[int] = []

    def on_rfid(message: RfidReading) -> None:
        reads.extend(t for t in message.tag_ids if not reads or reads[-1] != t)

    bus.subscribe(topics.rfid_tag_list("amiro1"), RfidReading, on_rfid)
    worst = 0.0
    for k in range(1, 91):
        executor.run_until(0.1 * k)
        worst = max(worst, abs(sim.true_pose[0, 1] - 1.9647))
    assert reads == [102, 103]  # the transit loop inside the Testing side loop, in order
    assert sim.true_pose[0, 0] == pytest.approx(3.6, abs=0.05)
    assert worst < 0.012 and driver.events == []
