"""Start marks: a pose on the line written as a negative tag id that every process reads alike.

A robot that starts an order between tags (after a cancel, a failed order, a planner restart,
a parking move, or on the line from the beginning) is routed from its pose. The route's start
travels between processes as a tag id: in the plan goal, in every move-to-target goal and in
every beacon query. The beacon (in the planner's process) and the plan sequencer (in the
robot's process, or the ROS side) must therefore read the same pose from the same id, also
after one of them restarted. So the id *is* the pose: no process keeps a table of marks.

The id packs the pose quantised on the world's frame into 30 bits, so that it fits the
``int32`` tag fields of the ROS messages: x and y each in :data:`POSITION_STEPS` steps over the
frame (1.2 mm on the 5 m Assembly Line), the heading in :data:`HEADING_STEPS` steps (5.6 deg;
it only picks the travel direction of the line, within 60 deg). Ids run from -2 down: -1 stays
what it is on every wire, "no tag". :func:`decode_start_mark` returns the centre of the cell,
and encoding that again gives the same id.
"""

from __future__ import annotations

import math

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame

POSITION_BITS = 12
"""Bits of x and of y."""
HEADING_BITS = 6
"""Bits of the heading."""
POSITION_STEPS = 1 << POSITION_BITS
"""Steps of x over the frame's width, and of y over its height."""
HEADING_STEPS = 1 << HEADING_BITS
"""Steps of the heading over a full turn."""
CODES = 1 << (2 * POSITION_BITS + HEADING_BITS)
"""Number of start marks."""


def is_start_mark(tag_id: int) -> bool:
    """Return True if ``tag_id`` is a start mark (an id from -2 down; -1 is "no tag").

    Parameters
    ----------
    tag_id : int
        Any tag id.

    Returns
    -------
    bool
    """
    return -1 - CODES <= tag_id <= -2


def _steps(frame: GridFrame) -> tuple[float, float]:
    width_m, height_m = frame.size_m
    return width_m / POSITION_STEPS, height_m / POSITION_STEPS


def encode_start_mark(frame: GridFrame, x_m: float, y_m: float, heading_rad: float) -> int:
    """Return the start mark of a pose: a negative id, the same in every process.

    Parameters
    ----------
    frame : GridFrame
        The world's frame (the pose must lie on it).
    x_m, y_m : float
        Position, world metres.
    heading_rad : float
        Heading, radians (any value; taken modulo a full turn).

    Returns
    -------
    int
        A negative id in ``[-2 - 2**30, -2]``.

    Raises
    ------
    InputError
        A pose that is not finite or lies off the world's frame.
    """
    values = (float(x_m), float(y_m), float(heading_rad))
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"a start pose is three finite numbers (x, y, heading), got {values}")
    step_x, step_y = _steps(frame)
    ix = math.floor((values[0] - frame.origin_m[0]) / step_x)
    iy = math.floor((values[1] - frame.origin_m[1]) / step_y)
    if not (0 <= ix < POSITION_STEPS and 0 <= iy < POSITION_STEPS):
        width_m, height_m = frame.size_m
        raise InputError(
            f"start pose ({values[0]:.3f}, {values[1]:.3f}) m lies off the world "
            f"(x from {frame.origin_m[0]:.3f} to {frame.origin_m[0] + width_m:.3f} m, y from "
            f"{frame.origin_m[1]:.3f} to {frame.origin_m[1] + height_m:.3f} m)"
        )
    turn = (values[2] % math.tau) / math.tau
    ih = round(turn * HEADING_STEPS) % HEADING_STEPS
    code = ix | (iy << POSITION_BITS) | (ih << (2 * POSITION_BITS))
    return -2 - code


def decode_start_mark(frame: GridFrame, mark: int) -> tuple[float, float, float]:
    """Return the pose ``(x_m, y_m, heading_rad)`` a start mark stands for.

    Parameters
    ----------
    frame : GridFrame
        The world's frame (the one the mark was encoded on).
    mark : int
        A negative id from :func:`encode_start_mark`.

    Returns
    -------
    tuple of float
        The centre of the mark's cell, heading in ``[-pi, pi)``.

    Raises
    ------
    InputError
        ``mark`` is not a start mark (not in ``[-2 - 2**30, -2]``).
    """
    code = -2 - int(mark)
    if not is_start_mark(mark):
        raise InputError(f"{mark} is not a start mark (a negative id from -2 to {-2 - CODES + 1})")
    mask = POSITION_STEPS - 1
    ix, iy, ih = code & mask, (code >> POSITION_BITS) & mask, code >> (2 * POSITION_BITS)
    step_x, step_y = _steps(frame)
    heading = ih * math.tau / HEADING_STEPS
    if heading >= math.pi:
        heading -= math.tau
    return (
        frame.origin_m[0] + (ix + 0.5) * step_x,
        frame.origin_m[1] + (iy + 0.5) * step_y,
        heading,
    )
