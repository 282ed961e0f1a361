"""The bus driver: makes an :class:`~auranav.sim.simulator.AmiroSim` the robots' hardware topics.

Per robot ``R`` it publishes (DESIGN.md section 5, rates from ``SimConfig.rates``)
``/R/proximity_floor/values`` (FloorValues, ``floor_publish_hz``), ``/R/proximity_ring/values``
(RingValues, on every ring update, ``ring_hz``), ``/R/rfid_tag_list`` (RfidReading, every read,
``rfid_hz``, also when empty), ``/R/odom`` (Odometry, ``odom_hz``) and ``/R/pose`` (PoseFix,
``tracking_hz``, with the fix noise), and it subscribes ``/R/cmd_vel`` (DriveCommand). A command
takes effect at the driver's next tick; the simulator's watchdog (``command_timeout_s``, 0.3 s)
stops a robot whose commands stop arriving.

Usage::

    driver = SimDriver(sim, bus, seed=7)
    executor.add(driver, rate_hz=driver.rate_hz)   # one simulator step per tick

Messages are stamped with the bus clock; the simulator's time is the bus time since
:meth:`SimDriver.start` (the first tick starts it). Collision events are kept in
:attr:`SimDriver.events` and logged as warnings (there is no bus topic for them yet).
"""

from __future__ import annotations

import logging
from typing import Any

from auranav.bus import (
    Bus,
    DriveCommand,
    FloorValues,
    Odometry,
    Pose2D,
    PoseFix,
    Publisher,
    RfidReading,
    RingValues,
    topics,
)
from auranav.sim.collisions import CollisionEvent
from auranav.sim.schedule import RateSchedule
from auranav.sim.simulator import AmiroSim

_log = logging.getLogger(__name__)


class _RobotPorts:
    """The publishers of one robot."""

    def __init__(self, bus: Bus, robot: str) -> None:
        self.floor: Publisher[FloorValues] = bus.publisher(
            topics.proximity_floor(robot), FloorValues
        )
        self.ring: Publisher[RingValues] = bus.publisher(topics.proximity_ring(robot), RingValues)
        self.rfid: Publisher[RfidReading] = bus.publisher(topics.rfid_tag_list(robot), RfidReading)
        self.odom: Publisher[Odometry] = bus.publisher(topics.odom(robot), Odometry)
        self.pose: Publisher[PoseFix] = bus.publisher(topics.pose(robot), PoseFix)


class SimDriver:
    """Step a simulator on the bus and publish its sensors as the robots' topics.

    Parameters
    ----------
    sim : AmiroSim
        The model core (its ``config.rates`` set the publishing rates).
    bus : Bus
        The bus to publish on; its clock stamps every message.
    seed : int or None
        Passed to ``sim.reset`` at :meth:`start`.
    """

    def __init__(self, sim: AmiroSim, bus: Bus, *, seed: int | None = None) -> None:
        self.sim = sim
        self.bus = bus
        self.seed = seed
        rates = sim.config.rates
        self.rate_hz = 1.0 / rates.step_s
        """Tick rate the driver must be run at (one simulator step per tick), Hz."""
        self._floor_schedule = RateSchedule(rates.floor_publish_hz, rates.step_s)
        self._odom_schedule = RateSchedule(rates.odom_hz, rates.step_s)
        self._ports = {name: _RobotPorts(bus, name) for name in sim.robot_names}
        ports = [self._ports[name] for name in sim.robot_names]  # in the simulator's row order
        self._floor_out = tuple(p.floor.publish for p in ports)
        self._ring_out = tuple(p.ring.publish for p in ports)
        self._rfid_out = tuple(p.rfid.publish for p in ports)
        self._odom_out = tuple(p.odom.publish for p in ports)
        self._pose_out = tuple(p.pose.publish for p in ports)
        self._pending: dict[str, tuple[float, float]] = {}
        for name in sim.robot_names:
            bus.subscribe(topics.cmd_vel(name), DriveCommand, self._command_handler(name))
        self.events: list[CollisionEvent] = []
        """Every collision event so far."""
        self.terminated = False
        """True once a collision stopped robots."""
        self.last_info: dict[str, Any] | None = None
        """The simulator's info of the latest step."""
        self._t0_s: float | None = None

    def _command_handler(self, name: str) -> Any:
        def on_command(message: DriveCommand) -> None:
            self._pending[name] = (message.v_mps, message.omega_radps)

        return on_command

    @property
    def started(self) -> bool:
        """Whether :meth:`start` has run."""
        return self._t0_s is not None

    def start(self) -> None:
        """Reset the simulator (seed ``seed``) and publish the readings at time 0."""
        self._t0_s = self.bus.clock.now_s()
        self._floor_schedule.reset()
        self._odom_schedule.reset()
        self._pending.clear()
        obs, info = self.sim.reset(seed=self.seed)
        self._publish(obs, info, 0)

    def tick(self) -> None:
        """Advance the simulator by one step with the commands received since the last tick."""
        if self._t0_s is None:
            self.start()
            return
        commands = dict(self._pending)
        self._pending.clear()
        obs, _, terminated, _, info = self.sim.step(commands)
        self.terminated = terminated
        self._publish(obs, info, self.sim.steps)

    def _publish(self, obs: dict[str, Any], info: dict[str, Any], step_index: int) -> None:
        assert self._t0_s is not None
        self.last_info = info
        stamp = self._t0_s + obs["time_s"]
        for event in info["events"]:
            self.events.append(event)
            _log.warning(
                "collision at %.3f s: %s touched %s (%s) at (%.3f, %.3f) m",
                event.time_s,
                " and ".join(event.robots),
                event.other,
                event.kind,
                event.x_m,
                event.y_m,
            )
        updated = info["updated"]
        if self._floor_schedule.due(step_index):
            for publish_floor, ticks in zip(self._floor_out, obs["floor"].tolist(), strict=True):
                publish_floor(FloorValues(tuple(ticks), stamp))
        if "ring" in updated:
            for publish_ring, ticks in zip(self._ring_out, obs["ring"].tolist(), strict=True):
                publish_ring(RingValues(tuple(ticks), stamp))
        if "rfid" in updated:
            for publish_rfid, tag_ids in zip(self._rfid_out, obs["rfid"], strict=True):
                publish_rfid(RfidReading(tag_ids, stamp))
        if self._odom_schedule.due(step_index):
            odom, twist = obs["odom"].tolist(), obs["odom_twist"].tolist()
            for publish_odom, (x, y, th), (v, w) in zip(self._odom_out, odom, twist, strict=True):
                publish_odom(Odometry(Pose2D(x, y, th), v, w, stamp))
        if "pose" in updated:
            for publish_pose, (x, y, th) in zip(self._pose_out, obs["pose"].tolist(), strict=True):
                publish_pose(PoseFix(Pose2D(x, y, th), stamp))
