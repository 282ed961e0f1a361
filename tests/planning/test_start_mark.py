"""Start marks: the id is the pose, read alike by every process (planner, sequencer, restarts)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.planning.start_mark import (
    CODES,
    decode_start_mark,
    encode_start_mark,
    is_start_mark,
)
from auranav.planning.world_topology import WorldTopology
from auranav.services.beacon import Beacon
from auranav.world.route_graph import build_route_graph
from auranav.world.world import load_world

FRAME = GridFrame(1000, 1250, 0.004, (-1.0, 0.5))
"""A 5 m x 4 m frame whose origin is not (0, 0)."""


def test_a_mark_decodes_to_its_pose_within_half_a_step_and_encodes_back_to_itself() -> None:
    rng = np.random.default_rng(7)
    width_m, height_m = FRAME.size_m
    for _ in range(500):
        x = FRAME.origin_m[0] + rng.uniform(0, width_m)
        y = FRAME.origin_m[1] + rng.uniform(0, height_m)
        heading = rng.uniform(-10.0, 10.0)
        mark = encode_start_mark(FRAME, x, y, heading)
        assert is_start_mark(mark) and -2 - CODES < mark <= -2
        dx, dy, dh = decode_start_mark(FRAME, mark)
        assert abs(dx - x) <= width_m / 4096 / 2 + 1e-12
        assert abs(dy - y) <= height_m / 4096 / 2 + 1e-12
        assert -math.pi <= dh < math.pi
        assert abs(math.remainder(dh - heading, math.tau)) <= math.tau / 64 / 2 + 1e-12
        assert encode_start_mark(FRAME, dx, dy, dh) == mark


def test_minus_one_is_no_mark_and_every_mark_fits_an_int32() -> None:
    assert not is_start_mark(-1) and not is_start_mark(0) and not is_start_mark(5)
    assert not is_start_mark(-2 - CODES)
    corner = encode_start_mark(FRAME, -1.0, 0.5, 0.0)
    assert corner == -2
    far = encode_start_mark(FRAME, 3.9999, 4.4999, -1e-9)
    assert far >= -(2**31)
    with pytest.raises(InputError, match="is not a start mark"):
        decode_start_mark(FRAME, -1)


def test_a_pose_off_the_world_or_not_finite_is_refused_with_the_frame_named() -> None:
    with pytest.raises(InputError, match=r"lies off the world \(x from -1.000 to 4.000 m"):
        encode_start_mark(FRAME, 4.2, 1.0, 0.0)
    with pytest.raises(InputError, match="three finite numbers"):
        encode_start_mark(FRAME, float("nan"), 1.0, 0.0)


def test_the_beacon_of_another_process_routes_a_mark_from_the_pose_it_was_made_of() -> None:
    # The runtime defect: the planner and the robot's plan sequencer numbered marks each on
    # their own (-1, -2, ...); after a planner restart the beacon read the sequencer's -1 as
    # the restart's pose (leaving Stock 1) and handed out that leg while the robot stood near
    # Assembly 2: 'left the tolerance band' at once.
    world = load_world("aal")
    planner = WorldTopology(build_route_graph(world))
    sequencer = WorldTopology(build_route_graph(world))  # the robot's process
    planner.add_start_pose(1.226, 1.5, math.pi / 2)  # the restart, on Stock 1's spur
    robot = (1.445, 3.459, -2.3)  # stopped by a cancel on Assembly 2's leave leg
    mark = sequencer.add_start_pose(*robot)
    target = next(t.id for t in world.stations if t.station == "Testing")
    answer = Beacon(planner).leg(mark, target, None)
    first = sequencer.legs(mark, target)[0]
    assert answer.leg_key == first.key_text  # the same leg in both processes
    path = answer.leg_key.split(" path=")[1].split()[0].split(">")
    assert "t20>j5" in ">".join(path) and "e1" not in path  # from the pose on Assembly 2's spur
