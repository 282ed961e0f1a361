"""The AMiRo simulator core: many robots on a floor map, vectorised, no bus, gymnasium-style API.

Per step (``SimConfig.rates.step_s``, 10 ms by default), for all robots at once:

1. commands -> wheel targets (speed limit, same curvature) -> wheel speeds (first-order lag,
   acceleration limit), the watchdog zeroing the targets of robots without a fresh command;
2. odometry integrates the encoder (nominal) wheel speeds; the true pose integrates the ground
   speeds (true wheel diameters, per-step slip) -- both with the exact arc of the step's mean
   wheel speeds, so a constant command gives the exact circle (or line);
3. collisions (robot-robot, robot-obstacle, robot-map border) are detected and reported as
   :class:`~auranav.sim.collisions.CollisionEvent`; under ``on_collision="stop"`` the robots
   involved stop for the rest of the episode and ``terminated`` becomes true;
4. sensors: floor every step; ring, RFID and tracking fixes when due at their rates.

Observation (a dict; its arrays are read-only and never changed afterwards; N robots in the
order of ``robot_names``):

``time_s`` float; ``ring`` (N, 8) uint16 latest ring values; ``floor`` (N, 4) uint16 floor
values; ``rfid`` tuple of N tuples of tag ids in range (nearest first) at the latest read;
``odom`` (N, 3) float64 (x_m, y_m, heading_rad) in the odometry frame, which equals the map frame
at reset; ``odom_twist`` (N, 2) (v_mps, omega_radps) from the encoders; ``pose`` (N, 3) latest
tracking fix (map frame, with fix noise).

Info: ``time_s``; ``true_pose`` (N, 3); ``events`` list of new CollisionEvent; ``updated``
frozenset of the samples refreshed this step (``"ring"``, ``"rfid"``, ``"pose"``); ``stopped``
(N,) bool; ``tracking`` (N, 3) tracking-log sample (true pose plus the log noise) on steps where
one is due, else None.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auranav.errors import InputError
from auranav.sim.amiro import AmiroBody
from auranav.sim.collisions import CollisionEvent, Contact, find_contacts
from auranav.sim.config import SimConfig
from auranav.sim.drive import advance_wheels, integrate_arc, wheel_targets, wrap_angle
from auranav.sim.floor_map import FloorLike, TagLike, check_floor, tag_arrays
from auranav.sim.floor_response import FloorResponse
from auranav.sim.floor_sampler import FloorSampler
from auranav.sim.normal_stream import NormalStream
from auranav.sim.obstacles import Obstacle, ObstacleArrays
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.schedule import RateSchedule
from auranav.sim.sensors import FloorSensors, RfidReader, RingSensors
from auranav.sim.tracking_log import TrackingLog

Commands = ArrayLike | Mapping[str, Sequence[float]] | None
"""(N, 2) array of (v_mps, omega_radps) for every robot, a mapping robot name -> (v, omega) for
some of them (the others keep their last command, and their watchdog keeps running), or None."""

FloatArray = NDArray[np.float64]


class AmiroSim:
    """Simulate AMiRo robots on a floor map (headless; gymnasium-style reset/step).

    Parameters
    ----------
    floor : FloorLike
        Gray floor image and its frame (a ``World`` fits); its border is a wall.
    robots : sequence of RobotSpec
        Robots with unique names and start poses.
    tags : sequence of TagLike
        RFID tags (id, x_m, y_m).
    obstacles : sequence of BoxObstacle or CylinderObstacle
        Static obstacles.
    config : SimConfig
        Rates, drive, noise, watchdog, collision policy.
    body : AmiroBody
        Robot dimensions.
    floor_response : FloorResponse
        Nominal floor sensor levels and noise.
    render_mode : {"rgb_array"} or None
        What :meth:`render` returns; None (default) renders nothing.
    tracking_log : TrackingLog or None
        If given, every tracking sample is appended to it (the caller closes it).
    floor_sampler : FloorSampler or None
        A sampler already built for this floor and spot size, to share one blurred floor among
        several simulators; None builds one.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 15}

    def __init__(
        self,
        floor: FloorLike,
        robots: Sequence[RobotSpec],
        *,
        tags: Sequence[TagLike] = (),
        obstacles: Sequence[Obstacle] = (),
        config: SimConfig | None = None,
        body: AmiroBody | None = None,
        floor_response: FloorResponse | None = None,
        render_mode: str | None = None,
        tracking_log: TrackingLog | None = None,
        floor_sampler: FloorSampler | None = None,
    ) -> None:
        check_floor(floor)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        if len(robots) == 0:
            raise InputError("the simulator needs at least one robot")
        names = [r.name for r in robots]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise InputError(f"robot names must be unique, repeated: {', '.join(repeated)}")
        self.config = config if config is not None else SimConfig()
        self.body = body if body is not None else AmiroBody()
        self._radius_m = self.body.radius_m
        self.floor_response = floor_response if floor_response is not None else FloorResponse()
        self.render_mode = render_mode
        self.tracking_log = tracking_log
        self.robots: tuple[RobotSpec, ...] = tuple(robots)
        self.robot_names: tuple[str, ...] = tuple(names)
        self._index = {name: i for i, name in enumerate(names)}
        self._floor = floor
        frame = floor.frame
        self._lower = (frame.origin_m[0], frame.origin_m[1])
        self._upper = (frame.origin_m[0] + frame.size_m[0], frame.origin_m[1] + frame.size_m[1])
        self._start = np.array([[r.x_m, r.y_m, r.heading_rad] for r in robots], dtype=np.float64)
        self._check_inside(self._start, "start pose")
        if floor_sampler is None:
            floor_sampler = FloorSampler(floor.image, frame, self.body.floor_spot_diameter_m)
        elif floor_sampler.blurred.shape != floor.image.shape:
            raise InputError(
                f"floor_sampler was built for a {floor_sampler.blurred.shape} floor, "
                f"not this {floor.image.shape} one"
            )
        self._sampler = floor_sampler
        tag_ids, tag_xy = tag_arrays(tags)
        self._obstacles = ObstacleArrays.build(list(obstacles))
        n = len(self.robots)
        noise = self.config.noise
        self._ring_sensors = RingSensors(
            self.body,
            self.config.ring_rays_per_sensor,
            self._obstacles,
            self._lower,
            self._upper,
            noise.ring_sd_ticks if noise.enabled else 0.0,
        )
        self._floor_sensors = FloorSensors(floor_sampler, self.body, self.floor_response, n)
        self._rfid_reader = RfidReader(tag_ids, tag_xy, self.body.rfid_range_m, n)
        rates = self.config.rates
        self._step_s = rates.step_s
        self._ring_schedule = RateSchedule(rates.ring_hz, rates.step_s)
        self._rfid_schedule = RateSchedule(rates.rfid_hz, rates.step_s)
        self._tracking_schedule = RateSchedule(rates.tracking_hz, rates.step_s)
        inv_base = 1.0 / self.body.wheel_base_m
        self._wheels_to_twist = np.array([[0.5, -inv_base], [0.5, inv_base]])
        self._slip_sd = noise.wheel_slip_sd if noise.enabled else 0.0
        self._floor_noise = noise.enabled and noise.floor
        self._ring_noise = noise.enabled and noise.ring_sd_ticks > 0.0
        self._fix_noise = noise.enabled and (
            noise.pose_fix_sd_m > 0 or noise.pose_fix_heading_sd_rad > 0
        )
        self._log_noise = noise.enabled and noise.tracking_log_sd_m > 0
        self._draws: NormalStream | None = None
        self._ready = False

    # ------------------------------------------------------------------ public state
    @property
    def time_s(self) -> float:
        """Simulated time since the last reset, in seconds."""
        return self._steps * self._step_s

    @property
    def true_pose(self) -> FloatArray:
        """(N, 3) float64 copy of the true poses (x_m, y_m, heading_rad)."""
        pose: FloatArray = self._pose.copy()
        return pose

    @property
    def floor_sampler(self) -> FloorSampler:
        """The spot-averaged floor this simulator reads (shareable, see the constructor)."""
        return self._sampler

    @property
    def steps(self) -> int:
        """Steps taken since the last reset."""
        return self._steps

    @property
    def step_s(self) -> float:
        """Kinematic step, seconds."""
        return self._step_s

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start a new episode.

        Parameters
        ----------
        seed : int or None
            Seeds the one random generator of the simulator; None keeps the current generator
            (a fresh, unseeded one on the first reset).
        options : mapping or None
            ``{"poses": {name: (x_m, y_m, heading_rad), ...}}`` overrides start poses.

        Returns
        -------
        obs, info : dict
            See the module docstring; the sensors are read at time 0.
        """
        start = self._start.copy()
        if options:
            unknown = sorted(set(options) - {"poses"})
            if unknown:
                raise InputError(f"reset options: unknown keys {unknown}, expected 'poses'")
            for name, pose in dict(options.get("poses", {})).items():
                if name not in self._index:
                    raise InputError(
                        f"reset options: unknown robot {name!r}, robots are {list(self._index)}"
                    )
                p = np.asarray(pose, dtype=np.float64)
                if p.shape != (3,) or not np.all(np.isfinite(p)):
                    raise InputError(
                        f"reset options: pose of {name!r} must be 3 finite numbers, got {pose}"
                    )
                start[self._index[name]] = p
            self._check_inside(start, "reset pose")
        if seed is not None or self._draws is None:
            self._draws = NormalStream(np.random.default_rng(seed))
        draws = self._draws
        n = len(self.robots)
        noise = self.config.noise
        self._steps = 0
        start[:, 2] = wrap_angle(start[:, 2])
        self._poses = np.stack([start, start])  # (2, N, 3): truth, odometry
        self._poses.flags.writeable = False
        self._pose = self._poses[0]
        self._odom = self._poses[1]
        self._odom_twist = np.zeros((n, 2))
        self._odom_twist.flags.writeable = False
        self._wheels = np.zeros((n, 2))
        self._command = np.zeros((n, 2))
        self._last_command_s = np.zeros(n)
        self._oldest_command_s = 0.0
        self._stopped = np.zeros(n, dtype=bool)
        self._stopped_view = self._stopped.copy()
        self._stopped_view.flags.writeable = False
        self._any_stopped = False
        self._terminated = False
        self._active: set[tuple[str, tuple[str, ...], str]] = set()
        # per-robot constants drawn once per episode, in a fixed order
        if noise.enabled:
            self._wheel_scale = 1.0 + noise.wheel_scale_sd * draws.take(2 * n).reshape(n, 2)
            gain = 1.0 + noise.floor_gain_spread_sd * draws.take(4 * n).reshape(n, 4)
            gain = np.clip(gain, 0.5, 1.5)
        else:
            self._wheel_scale = np.ones((n, 2))
            gain = np.ones((n, 4))
        self._floor_sensors.set_gain(gain)
        for schedule in (self._ring_schedule, self._rfid_schedule, self._tracking_schedule):
            schedule.reset()
        self._ring = np.zeros((n, 8), dtype=np.uint16)
        self._rfid: tuple[tuple[int, ...], ...] = self._rfid_reader.nothing
        self._fix = self._pose.copy()
        self._ready = True
        events = self._check_collisions()
        return self._observe_and_inform(events)

    def step(
        self, commands: Commands = None
    ) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        """Advance by one kinematic step.

        Parameters
        ----------
        commands : (N, 2) array_like, mapping or None
            Drive commands (v_mps, omega_radps), see :data:`Commands`. A command holds until
            replaced; the watchdog stops a robot whose last command is older than
            ``command_timeout_s``.

        Returns
        -------
        obs : dict
        reward : float
            Always 0.0 (the simulator has no task of its own).
        terminated : bool
            True once a collision stopped robots (``on_collision="stop"``).
        truncated : bool
            True once ``time_limit_s`` is reached.
        info : dict
        """
        if not self._ready:
            raise InputError("call reset() before step()")
        self._apply_commands(commands)
        now = self._steps * self._step_s
        cfg = self.config
        target = self._command
        if cfg.command_timeout_s is not None:
            limit_s = cfg.command_timeout_s + 1e-9
            # the oldest command first; the cached oldest time is a lower bound (command times
            # only grow), so it is looked up again only when it would be stale
            if now - self._oldest_command_s > limit_s:
                self._oldest_command_s = float(np.minimum.reduce(self._last_command_s))
                if now - self._oldest_command_s > limit_s:
                    stale = now - self._last_command_s > limit_s
                    target = np.where(stale[:, None], 0.0, target)
        wheels_target = wheel_targets(
            target[:, 0],
            target[:, 1],
            wheel_base_m=self.body.wheel_base_m,
            max_wheel_mps=cfg.drive.max_wheel_speed_mps,
        )
        if self._any_stopped:
            wheels_target[self._stopped] = 0.0
            self._wheels[self._stopped] = 0.0
        self._wheels, mean = advance_wheels(self._wheels, wheels_target, self._step_s, cfg.drive)
        # row 0: truth (true wheel diameters, slip); row 1: odometry (nominal encoder speeds)
        wheel = np.empty((2,) + mean.shape)
        wheel[1] = mean
        np.multiply(mean, self._wheel_scale, out=wheel[0])
        if self._slip_sd > 0.0:
            assert self._draws is not None
            wheel[0] *= 1.0 + self._slip_sd * self._draws.take(mean.size).reshape(mean.shape)
        twist = wheel @ self._wheels_to_twist  # (2, N, 2): (v, omega) of truth and odometry
        self._poses = integrate_arc(self._poses, twist[..., 0], twist[..., 1], self._step_s)
        self._poses.flags.writeable = False
        self._pose = self._poses[0]
        self._odom = self._poses[1]
        twist.flags.writeable = False
        self._odom_twist = twist[1]
        self._steps += 1
        events = self._check_collisions()
        obs, info = self._observe_and_inform(events)
        truncated = cfg.time_limit_s is not None and self.time_s >= cfg.time_limit_s - 1e-9
        return obs, 0.0, self._terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """Return an RGB picture of the scene (``render_mode="rgb_array"``), else None.

        Returns
        -------
        (H, W, 3) uint8 array or None
            The floor with obstacles (gray), robots (blue discs, heading in red).
        """
        if self.render_mode is None or not self._ready:
            return None
        import cv2

        frame = self._floor.frame
        picture = cv2.cvtColor(self._floor.image, cv2.COLOR_GRAY2RGB)

        def px(x_m: float, y_m: float) -> tuple[int, int]:
            rc = frame.to_grid([x_m, y_m])
            return int(round(rc[1])), int(round(rc[0]))

        res = frame.resolution_m
        obs = self._obstacles
        for (x, y), r in zip(obs.cylinder_xy.tolist(), obs.cylinder_radius.tolist(), strict=True):
            cv2.circle(picture, px(x, y), max(1, int(r / res)), (128, 128, 128), -1)
        for j in range(obs.box_xy.shape[0]):
            hx, hy = obs.box_half[j]
            c, s = obs.box_cos[j], obs.box_sin[j]
            corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            pts = [
                px(obs.box_xy[j, 0] + c * a - s * b, obs.box_xy[j, 1] + s * a + c * b)
                for a, b in corners
            ]
            cv2.fillPoly(picture, [np.array(pts, dtype=np.int32)], (128, 128, 128))
        radius_px = max(1, int(self.body.radius_m / res))
        for x, y, th in self._pose.tolist():
            centre = px(x, y)
            cv2.circle(picture, centre, radius_px, (40, 80, 220), -1)
            tip = px(x + self.body.radius_m * np.cos(th), y + self.body.radius_m * np.sin(th))
            cv2.line(picture, centre, tip, (220, 30, 30), max(1, radius_px // 5))
        return np.asarray(picture, dtype=np.uint8)

    def close(self) -> None:
        """Release resources (nothing to release; present for the gymnasium protocol)."""

    # ------------------------------------------------------------------ internals
    def _check_inside(self, poses: FloatArray, what: str) -> None:
        inside = self._floor.frame.contains(poses[:, :2])
        if not inside.all():
            bad = [self.robot_names[i] for i in np.flatnonzero(~inside)]
            raise InputError(
                f"{what} of robot(s) {', '.join(bad)} lies off the map "
                f"(x {self._lower[0]:g}..{self._upper[0]:g} m, "
                f"y {self._lower[1]:g}..{self._upper[1]:g} m)"
            )

    def _apply_commands(self, commands: Commands) -> None:
        if commands is None:
            return
        now = self.time_s
        if isinstance(commands, Mapping):
            command_rows, last = self._command, self._last_command_s
            for name, command in commands.items():
                i = self._index.get(name)
                if i is None:
                    raise InputError(
                        f"command for unknown robot {name!r}; robots are {list(self._index)}"
                    )
                try:
                    v, w = command
                    v, w = float(v), float(w)
                except (TypeError, ValueError):
                    v = w = math.nan
                if not (math.isfinite(v) and math.isfinite(w)):
                    raise InputError(
                        f"command for {name!r} must be two finite numbers "
                        f"(v_mps, omega_radps), got {command}"
                    )
                command_rows[i] = (v, w)
                last[i] = now
            return
        array = np.asarray(commands, dtype=np.float64)
        n = len(self.robots)
        if array.shape != (n, 2):
            raise InputError(
                f"commands must have shape ({n}, 2) of (v_mps, omega_radps), "
                f"got shape {array.shape}"
            )
        if not np.all(np.isfinite(array)):
            raise InputError("commands must be finite numbers")
        self._command[:] = array
        self._last_command_s[:] = now

    def _check_collisions(self) -> list[CollisionEvent]:
        contacts = find_contacts(
            self._pose[:, :2], self._radius_m, self._obstacles, self._lower, self._upper
        )
        if not contacts and not self._active:
            return []
        now = self.time_s
        current = [self._event(c, now) for c in contacts]
        keys = {e.key() for e in current}
        events = [e for e in current if e.key() not in self._active]
        self._active = keys
        if events and self.config.on_collision == "stop":
            for c in contacts:
                self._stopped[c.robot] = True
                if c.kind == "robot":
                    self._stopped[c.other] = True
            self._wheels[self._stopped] = 0.0
            self._any_stopped = True
            self._terminated = True
            self._stopped_view = self._stopped.copy()
            self._stopped_view.flags.writeable = False
        return events

    def _event(self, contact: Contact, now: float) -> CollisionEvent:
        name = self.robot_names[contact.robot]
        if contact.kind == "robot":
            other = self.robot_names[contact.other]
            return CollisionEvent(now, "robot", (name, other), other, contact.x_m, contact.y_m)
        if contact.kind == "cylinder":
            other = self._obstacles.cylinder_names[contact.other]
            return CollisionEvent(now, "obstacle", (name,), other, contact.x_m, contact.y_m)
        if contact.kind == "box":
            other = self._obstacles.box_names[contact.other]
            return CollisionEvent(now, "obstacle", (name,), other, contact.x_m, contact.y_m)
        return CollisionEvent(now, "wall", (name,), "border", contact.x_m, contact.y_m)

    def _observe_and_inform(
        self, events: list[CollisionEvent]
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        k = self._steps
        pose = self._pose
        draws = self._draws
        assert draws is not None
        n = pose.shape[0]
        floor = self._floor_sensors.read(pose, draws.take(4 * n) if self._floor_noise else None)
        updated = []
        if self._ring_schedule.due(k):
            self._ring = self._ring_sensors.read(
                pose, draws.take(8 * n) if self._ring_noise else None
            )
            self._ring.flags.writeable = False
            updated.append("ring")
        if self._rfid_schedule.due(k):
            self._rfid = self._rfid_reader.read(pose)
            updated.append("rfid")
        tracking = None
        if self._tracking_schedule.due(k):
            self._fix = self._tracking_fix(pose)
            self._fix.flags.writeable = False
            tracking = self._tracking_sample(pose)
            updated.append("pose")
            if self.tracking_log is not None:
                self.tracking_log.append(k * self._step_s, self.robot_names, tracking)
        now = k * self._step_s
        obs = {
            "time_s": now,
            "ring": self._ring,
            "floor": floor,
            "rfid": self._rfid,
            "odom": self._odom,
            "odom_twist": self._odom_twist,
            "pose": self._fix,
        }
        info = {
            "time_s": now,
            "true_pose": pose,
            "events": events,
            "updated": frozenset(updated),
            "stopped": self._stopped_view,
            "tracking": tracking,
        }
        return obs, info

    def _tracking_fix(self, pose: FloatArray) -> FloatArray:
        noise = self.config.noise
        fix = pose.copy()
        if self._fix_noise:
            assert self._draws is not None
            draw = self._draws.take(pose.size).reshape(pose.shape)
            fix[:, :2] += noise.pose_fix_sd_m * draw[:, :2]
            fix[:, 2] = wrap_angle(fix[:, 2] + noise.pose_fix_heading_sd_rad * draw[:, 2])
        return fix

    def _tracking_sample(self, pose: FloatArray) -> FloatArray:
        noise = self.config.noise
        sample = pose.copy()
        if self._log_noise:
            assert self._draws is not None
            draw = self._draws.take(2 * pose.shape[0]).reshape(pose.shape[0], 2)
            sample[:, :2] += noise.tracking_log_sd_m * draw
        return sample
