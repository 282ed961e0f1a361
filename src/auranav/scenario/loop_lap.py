"""One robot driving laps of a world's transit loop alone: the tracking benchmark's course.

The course is the transit loop of a world with a vector layout (its rounded rectangle) drawn
alone, so every controller drives the same closed line with no forks to take by mistake (the
PID line follower cannot choose a branch). Controllers:

- ``schemas``: move-to-target + stay-on-path + move-robot of a :class:`SchemaConfig` on the
  loop's fields (one TRANSIT leg served by a beacon and a field server on the bus);
- ``pid``: the AMiRo ROS floor-sensor PID line follower.

The cross-track error is measured against the loop's exact centre line (the layout geometry)
from the noise-free tracking log; the pose source of the schemas is whatever their
``perception`` config says, fed by the simulator's ``/R/odom`` and ``/R/pose`` (fix noise of the
sim config).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Literal

import numpy as np

from auranav.errors import InputError
from auranav.fields import polyline
from auranav.fields.grid_frame import GridFrame
from auranav.fields.path_fields import along_path_field, toward_path_field
from auranav.fields.path_image import line_mask
from auranav.scenario.metrics import LegInterval, XteStats, cross_track
from auranav.scenario.sim_rig import RunTiming, SimRig
from auranav.schemas.config import SchemaConfig
from auranav.schemas.ids import SchemaId
from auranav.schemas.line_follower import LineFollowerConfig, PidLineFollower
from auranav.schemas.messages import LegGoal
from auranav.schemas.motor_schema import MotorSchema
from auranav.schemas.move_robot import MoveRobot
from auranav.schemas.move_to_target import MoveToTarget
from auranav.schemas.stay_on_path import StayOnPath
from auranav.services.beacon import Beacon, serve_beacon
from auranav.services.field_server import FieldServer, LegFields
from auranav.services.topology import SimpleLeg, TableTopology, TagInfo, TagRole
from auranav.sim.config import SimConfig
from auranav.sim.floor_map import FloorMap
from auranav.sim.robot_spec import RobotSpec
from auranav.types import Points
from auranav.world.layout import Layout, RoundedRectangle
from auranav.world.leg_kind import LegKind
from auranav.world.render import render_layout
from auranav.world.world import load_world

LOOP_KEY = "loop-lap"
"""Leg key of the loop's fields."""
_START_TAG, _NEVER_TAG = 1, 2


@dataclass(frozen=True)
class LoopCourse:
    """The transit loop of a world, alone, with its fields.

    Parameters
    ----------
    floor : FloorMap
        The loop drawn alone on white, in the world's frame.
    centre_m : (N, 2) float64 array
        Exact centre line, counter-clockwise, closed (first point repeated at the end).
    fields : LegFields
        Along (travel direction of the world) and toward fields, cropped to their bands.
    direction : {"ccw", "cw"}
        Travel sense.
    """

    floor: FloorMap
    centre_m: Points
    fields: LegFields
    direction: Literal["ccw", "cw"]

    @property
    def length_m(self) -> float:
        """Length of the centre line, metres."""
        return polyline.length(self.centre_m)

    def start_pose(self) -> tuple[float, float, float]:
        """Return a pose on the middle of the bottom straight, facing the travel direction."""
        x = 0.5 * (self.centre_m[:, 0].min() + self.centre_m[:, 0].max())
        y = float(self.centre_m[:, 1].min())
        return (float(x), y, 0.0 if self.direction == "ccw" else math.pi)


@cache
def loop_course(world_name: str = "aal", band_m: float = 0.15, ramp_m: float = 0.02) -> LoopCourse:
    """Return the transit loop of a built-in world as a course (cached per arguments).

    Parameters
    ----------
    world_name : str
        A world with a vector layout whose first rounded rectangle is the transit loop.
    band_m : float
        Half-width of the toward field's tolerance band, metres.
    ramp_m : float
        Distance at which the toward field reaches its full length, metres.

    Returns
    -------
    LoopCourse
    """
    world = load_world(world_name)
    if world.layout is None:
        raise InputError(f"world {world_name!r} has no vector layout to take the loop from")
    loops = [e for e in world.layout.elements if isinstance(e, RoundedRectangle)]
    if not loops:
        raise InputError(f"world {world_name!r} has no rounded-rectangle transit loop")
    alone = Layout(world.layout.size_m, world.layout.line_width_m, (loops[0],))
    frame: GridFrame = world.frame
    image = render_layout(alone, frame)
    mask = line_mask(image)
    res, origin = frame.resolution_m, frame.origin_m
    along = along_path_field(mask, resolution_m=res, origin_m=origin, direction=world.direction)
    toward = toward_path_field(
        mask, resolution_m=res, origin_m=origin, band_m=band_m, ramp_m=ramp_m
    )
    centre = loops[0].sample(0.002)
    if world.direction == "cw":
        centre = centre[::-1]
    fields = LegFields(along.cropped(), toward.cropped(), band_m)
    return LoopCourse(FloorMap(image, frame), centre, fields, world.direction)


@dataclass(frozen=True)
class LapResult:
    """One controller's laps.

    Parameters
    ----------
    label : str
        Controller description.
    xte : XteStats
        Cross-track error from the noise-free tracking log (after the first ``settle_m``).
    mean_speed_mps : float
        Distance driven / time.
    timing : RunTiming
        Simulated and wall time.
    laps : float
        Laps driven.
    """

    label: str
    xte: XteStats
    mean_speed_mps: float
    timing: RunTiming
    laps: float


def _schema_stack(rig: SimRig, course: LoopCourse, robot: str, config: SchemaConfig) -> None:
    topology = TableTopology(
        [TagInfo(_START_TAG, TagRole.STATION, "start"), TagInfo(_NEVER_TAG, TagRole.STATION, "x")],
        {(_START_TAG, _NEVER_TAG): [SimpleLeg(LegKind.TRANSIT, _START_TAG, _NEVER_TAG, LOOP_KEY)]},
    )
    serve_beacon(rig.bus, Beacon(topology))
    server = FieldServer({LOOP_KEY: course.fields})
    schemas: list[MotorSchema] = [
        MoveRobot(robot, config),
        MoveToTarget(robot, config, server),
        StayOnPath(robot, config, server),
    ]
    goal = LegGoal(_START_TAG, _NEVER_TAG, None)
    for schema in schemas:
        schema.attach(rig.bus)

    def start() -> None:
        for schema in schemas:
            schema.start(None if schema.schema_id is SchemaId.MOVE_ROBOT else goal)

    # start once the first sensor messages are out (the driver publishes at its first tick)
    rig.bus.call_at(0.05, start)
    for schema in schemas:

        def tick(s: MotorSchema = schema) -> None:
            s.tick()

        rig.executor.add(tick, rate_hz=1.0 / schema.period_s, name=f"{robot}/{schema.name}")


def run_laps(
    controller: Literal["schemas", "pid"],
    *,
    schema_config: SchemaConfig | None = None,
    follower_config: LineFollowerConfig | None = None,
    laps: float = 1.0,
    speed_mps: float,
    sim_config: SimConfig | None = None,
    seed: int = 1,
    settle_m: float = 0.3,
    course: LoopCourse | None = None,
    label: str = "",
) -> LapResult:
    """Drive ``laps`` laps of the loop with one controller and measure the cross-track error.

    Parameters
    ----------
    controller : {"schemas", "pid"}
        Which controller drives.
    schema_config : SchemaConfig or None
        For ``schemas``; default the ``default`` preset.
    follower_config : LineFollowerConfig or None
        For ``pid``; default the AMiRo ROS simulation gains.
    laps : float
        Laps to drive.
    speed_mps : float
        Expected mean speed, m/s (sets the time limit: twice the nominal lap time).
    sim_config : SimConfig or None
        Simulator settings (noise on by default: 3 mm fixes at 15 Hz).
    seed : int
        Simulator seed.
    settle_m : float
        Distance after the start left out of the figures, metres.
    course : LoopCourse or None
        Default :func:`loop_course` of ``aal``.
    label : str
        Description of the controller for reports.

    Returns
    -------
    LapResult
    """
    course = course if course is not None else loop_course()
    robot = "amiro1"
    x, y, th = course.start_pose()
    rig = SimRig(
        course.floor, [RobotSpec(robot, x, y, th)], config=sim_config or SimConfig(), seed=seed
    )
    if controller == "schemas":
        _schema_stack(rig, course, robot, schema_config or SchemaConfig.preset("default"))
    elif controller == "pid":
        follower = PidLineFollower(robot, follower_config)
        follower.setup(rig.bus)
        rig.executor.add(follower, rate_hz=1.0 / follower.config.period_s, name="pid")
    else:
        raise InputError(f"controller must be 'schemas' or 'pid', got {controller!r}")
    target_m = laps * course.length_m
    travelled_m = 0.0
    last = np.array([x, y])

    def done() -> bool:
        nonlocal travelled_m, last
        here = rig.sim.true_pose[0, :2]
        travelled_m += float(np.linalg.norm(here - last))
        last = here
        return travelled_m >= target_m

    limit = 2.0 * target_m / speed_mps + 5.0
    timing = rig.run(done, time_limit_s=limit, check_period_s=0.05)
    (track,) = rig.tracks()
    dist = polyline.arclength(track.xy)
    settle_index = int(np.searchsorted(dist, settle_m))
    start_s = float(track.time_s[min(settle_index, len(track.time_s) - 1)])
    interval = LegInterval(robot, start_s, math.inf, course.centre_m, LOOP_KEY)
    xte = cross_track(track, [interval]).stats()
    moving_time = float(track.time_s[-1] - track.time_s[0]) if len(track.time_s) > 1 else 0.0
    speed = float(dist[-1] / moving_time) if moving_time > 0 else 0.0
    return LapResult(label or controller, xte, speed, timing, float(dist[-1] / course.length_m))
