"""Video of a run: the map, the robots, their active schema vectors and plan states.

The static background (the map, cropped to the drawing and scaled to the output size) is drawn
once into an RGB array; each frame copies it and draws the robots with cv2 (a filled circle
with a heading line, one arrow per active motor schema, the robot's name and state), so a frame
costs about a millisecond. GIFs are written with Pillow on a fixed palette (no per-frame
quantisation search), MP4s with ``cv2.VideoWriter`` (``mp4v``) as the frames arrive.

Usage::

    with RunVideo("out/demo.gif", world.image, world.frame, fps=20) as video:
        video.add_frame(time_s, [RobotFrame("amiro1", x, y, th, vectors, "to gateway")])

The file is written under a temporary name and moved into place on close; on an error inside
the ``with`` block no file is left behind.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.files import KeptOnSuccess
from auranav.types import Image

VIDEO_SUFFIXES = (".gif", ".mp4")
"""Formats :class:`RunVideo` writes."""

ROBOT_COLOURS: tuple[tuple[int, int, int], ...] = (
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
    (23, 190, 207),
    (140, 86, 75),
    (227, 119, 194),
)
"""RGB colour of robot i is ``ROBOT_COLOURS[i % 8]``."""

SCHEMA_COLOURS: dict[str, tuple[int, int, int]] = {
    "move_to_target": (0, 150, 0),
    "stay_on_path": (0, 90, 230),
    "avoid_obstacle": (230, 120, 0),
    "wait_for_obstacle": (200, 0, 0),
}
"""RGB colour of each motor schema's arrow (by sender name); others are drawn in magenta."""

OTHER_COLOUR = (200, 0, 200)
_TEXT = (20, 20, 20)


@dataclass(frozen=True)
class RobotFrame:
    """What one robot looks like in one frame.

    Parameters
    ----------
    name : str
        Robot name (drawn beside it).
    x_m, y_m, heading_rad : float
        True pose in the map frame.
    vectors : sequence of (str, float, float)
        Active motor actions (sender, vx_mps, vy_mps), world frame.
    state : str
        Name of the robot's current plan state ("" for none).
    """

    name: str
    x_m: float
    y_m: float
    heading_rad: float
    vectors: Sequence[tuple[str, float, float]] = field(default_factory=tuple)
    state: str = ""


def content_box_m(
    image: Image, frame: GridFrame, margin_m: float = 0.15
) -> tuple[float, float, float, float]:
    """Return the world box (x0, y0, x1, y1) around the dark pixels of a map, plus a margin.

    Parameters
    ----------
    image : (H, W) uint8 array
        Gray map (lines dark).
    frame : GridFrame
        Its placement.
    margin_m : float
        Added on every side, metres (clipped to the map).

    Returns
    -------
    tuple of float
        Metres; the whole map when nothing is dark.
    """
    x0, y0 = frame.origin_m
    x1, y1 = x0 + frame.size_m[0], y0 + frame.size_m[1]
    rows, cols = np.nonzero(image < 128)
    if rows.size == 0:
        return (x0, y0, x1, y1)
    corners = frame.to_world(
        np.array([rows.max(), rows.min()], dtype=np.float64),
        np.array([cols.min(), cols.max()], dtype=np.float64),
    )
    return (
        max(x0, float(corners[0, 0]) - margin_m),
        max(y0, float(corners[0, 1]) - margin_m),
        min(x1, float(corners[1, 0]) + margin_m),
        min(y1, float(corners[1, 1]) + margin_m),
    )


def _gif_palette() -> Any:
    """Return a Pillow "P" image whose palette holds 128 grays and the drawing colours."""
    from PIL import Image as PILImage

    colours = [(g, g, g) for g in np.linspace(0, 255, 128).astype(int).tolist()]
    colours += list(ROBOT_COLOURS) + list(SCHEMA_COLOURS.values()) + [OTHER_COLOUR, _TEXT]
    # lighter robot tints for anti-aliased edges
    colours += [tuple((np.array(c) + 255) // 2) for c in ROBOT_COLOURS]
    flat = [v for c in colours for v in c]
    flat += [0] * (768 - len(flat))
    palette = PILImage.new("P", (1, 1))
    palette.putpalette(flat)
    return palette


class RunVideo(KeptOnSuccess):
    """Write frames of a run to a GIF or MP4 file.

    Parameters
    ----------
    path : str or Path
        Output file, ``.gif`` or ``.mp4``; its folder must exist.
    image : (H, W) uint8 array
        The gray map.
    frame : GridFrame
        Placement of the map.
    fps : float
        Playback frame rate, frames per second.
    width_px : int
        Output width in pixels (height follows the aspect of the shown box; both even).
    box_m : tuple of float, optional
        World box (x0, y0, x1, y1) to show; default the drawing plus 0.15 m.
    arrow_s : float
        Arrow length per speed: a vector of v m/s is drawn ``arrow_s * v`` metres long.
    title : str
        Drawn in the top-left corner with the time.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        image: Image,
        frame: GridFrame,
        *,
        fps: float = 15.0,
        width_px: int = 640,
        box_m: tuple[float, float, float, float] | None = None,
        arrow_s: float = 2.0,
        title: str = "",
    ) -> None:
        self.path = Path(path)
        suffix = self.path.suffix.lower()
        if suffix not in VIDEO_SUFFIXES:
            raise InputError(
                f"video {self.path}: format must be GIF or MP4 (.gif, .mp4), got {suffix!r}"
            )
        if not self.path.parent.is_dir():
            raise InputError(f"video {self.path}: folder {self.path.parent} does not exist")
        if not (math.isfinite(fps) and 0 < fps <= 100):
            raise InputError(f"video fps must be in (0, 100], got {fps!r}")
        if not (isinstance(width_px, int) and 64 <= width_px <= 4096):
            raise InputError(f"video width must be 64..4096 px, got {width_px!r}")
        self.fps = float(fps)
        self.arrow_s = arrow_s
        self.title = title
        self.box_m = box_m if box_m is not None else content_box_m(image, frame)
        x0, y0, x1, y1 = self.box_m
        if not (x1 > x0 and y1 > y0):
            raise InputError(f"video box must have x1 > x0 and y1 > y0, got {self.box_m}")
        height_px = int(round(width_px * (y1 - y0) / (x1 - x0)))
        self.size_px = (width_px - width_px % 2, max(2, height_px - height_px % 2))
        self.px_per_m = self.size_px[0] / (x1 - x0)
        self.background = self._draw_background(image, frame)
        self.frames = 0
        self._tmp = self.path.with_name(self.path.name + ".part" + suffix)
        self._gif_frames: list[Any] = []
        self._palette: Any = None
        self._writer: cv2.VideoWriter | None = None
        if suffix == ".mp4":
            fourcc = cv2.VideoWriter.fourcc(*"mp4v")
            self._writer = cv2.VideoWriter(str(self._tmp), fourcc, self.fps, self.size_px)
            if not self._writer.isOpened():
                raise InputError(f"video {self.path}: OpenCV cannot write MP4 (mp4v) here")
        else:
            self._palette = _gif_palette()
        self._closed = False

    # --- geometry ---------------------------------------------------------------------------

    def to_px(self, x_m: float, y_m: float) -> tuple[int, int]:
        """Return the output pixel (column, row) of a world point.

        Parameters
        ----------
        x_m, y_m : float
            World point, metres.

        Returns
        -------
        tuple of int
            (column, row) for cv2.
        """
        x0, _, _, y1 = self.box_m
        return (int(round((x_m - x0) * self.px_per_m)), int(round((y1 - y_m) * self.px_per_m)))

    def _draw_background(self, image: Image, frame: GridFrame) -> NDArray[np.uint8]:
        x0, y0, x1, y1 = self.box_m
        # map rows/cols of the box corners (row 0 at the top)
        rc = frame.to_grid(np.array([[x0, y1], [x1, y0]]))
        r0, c0 = (max(0, int(math.floor(v))) for v in rc[0])
        r1 = min(image.shape[0], int(math.ceil(rc[1][0])))
        c1 = min(image.shape[1], int(math.ceil(rc[1][1])))
        crop = image[r0:r1, c0:c1]
        if crop.size == 0:
            raise InputError(f"video box {self.box_m} does not overlap the map")
        small = cv2.resize(crop, self.size_px, interpolation=cv2.INTER_AREA)
        rgb = np.asarray(cv2.cvtColor(small, cv2.COLOR_GRAY2RGB), dtype=np.uint8)
        return rgb

    # --- frames -----------------------------------------------------------------------------

    def render(self, time_s: float, robots: Sequence[RobotFrame]) -> NDArray[np.uint8]:
        """Return one frame as an (H, W, 3) uint8 RGB array.

        Parameters
        ----------
        time_s : float
            Simulated time shown in the corner, seconds.
        robots : sequence of RobotFrame
            The robots, in a fixed order (their index picks the colour).

        Returns
        -------
        (H, W, 3) uint8 array
        """
        picture = self.background.copy()
        radius_px = max(2, int(round(0.0495 * self.px_per_m)))
        font = cv2.FONT_HERSHEY_SIMPLEX
        scale = max(0.3, self.size_px[0] / 1600)
        for i, robot in enumerate(robots):
            colour = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
            centre = self.to_px(robot.x_m, robot.y_m)
            cv2.circle(picture, centre, radius_px, colour, -1, cv2.LINE_AA)
            tip = self.to_px(
                robot.x_m + 0.0495 * math.cos(robot.heading_rad),
                robot.y_m + 0.0495 * math.sin(robot.heading_rad),
            )
            cv2.line(picture, centre, tip, (255, 255, 255), max(1, radius_px // 4), cv2.LINE_AA)
            for sender, vx, vy in robot.vectors:
                end = self.to_px(robot.x_m + self.arrow_s * vx, robot.y_m + self.arrow_s * vy)
                if end == centre:
                    continue
                cv2.arrowedLine(
                    picture,
                    centre,
                    end,
                    SCHEMA_COLOURS.get(sender, OTHER_COLOUR),
                    max(1, radius_px // 4),
                    cv2.LINE_AA,
                    tipLength=0.3,
                )
            label = f"{robot.name}: {robot.state}" if robot.state else robot.name
            where = (centre[0] + radius_px + 2, centre[1] - radius_px)
            cv2.putText(picture, label, where, font, scale, _TEXT, 1, cv2.LINE_AA)
        header = f"{self.title}  t = {time_s:7.2f} s" if self.title else f"t = {time_s:7.2f} s"
        cv2.putText(picture, header, (8, int(22 * scale / 0.4)), font, scale * 1.2, _TEXT, 1)
        return picture

    def add_frame(self, time_s: float, robots: Sequence[RobotFrame]) -> None:
        """Render a frame and append it to the video.

        Parameters
        ----------
        time_s : float
            Simulated time, seconds.
        robots : sequence of RobotFrame
            The robots.
        """
        if self._closed:
            raise RuntimeError(f"video {self.path} is already closed")
        picture = self.render(time_s, robots)
        if self._writer is not None:
            self._writer.write(cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))
        else:
            from PIL import Image as PILImage

            rgb = PILImage.fromarray(picture, "RGB")
            self._gif_frames.append(
                rgb.quantize(palette=self._palette, dither=PILImage.Dither.NONE)
            )
        self.frames += 1

    def close(self) -> None:
        """Finish the file and move it to ``path`` (InputError if no frame was added)."""
        if self._closed:
            return
        self._closed = True
        if self.frames == 0:
            self._discard_files()
            raise InputError(f"video {self.path}: no frames to write")
        if self._writer is not None:
            self._writer.release()
        else:
            first, *rest = self._gif_frames
            first.save(
                self._tmp,
                format="GIF",
                save_all=True,
                append_images=rest,
                duration=int(round(1000 / self.fps)),
                loop=0,
                optimize=False,
            )
            self._gif_frames.clear()
        os.replace(self._tmp, self.path)

    def discard(self) -> None:
        """Stop and delete the partial file (``path`` is left untouched)."""
        self._closed = True
        self._discard_files()

    def _discard_files(self) -> None:
        if self._writer is not None:
            self._writer.release()
        self._gif_frames.clear()
        self._tmp.unlink(missing_ok=True)
