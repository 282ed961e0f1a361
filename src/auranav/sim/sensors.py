"""The AMiRo's sensor models in the simulator: proximity ring, floor sensors and RFID reader.

Each model reads all robots at once from their true poses (N, 3) and returns what the hardware
would: uint16 ticks for the ring (N, 8) and the floor (N, 4), tag ids in range for the RFID
reader. Noise comes in as standard normal draws from the simulator's one
:class:`~auranav.sim.normal_stream.NormalStream` (None: noise-free), so a seed gives one run.

- Ring (:class:`RingSensors`): each sensor casts ``rays`` rays across its cone against the
  other robots, cylinders, boxes and the map border; the fitted response ``0.9427/d^2 - 16.25``
  ticks of each ray, attenuated by ``|cos(1.2365 theta)|`` off the sensor axis, the strongest
  ray of the cone counts (DESIGN.md section 4). Only bodies whose bounding circle is within
  reach are cast against.
- Floor (:class:`FloorSensors`): the spot-averaged gray value under each of the four sensors
  (one affine map from the pose to pixel positions, one bilinear lookup for all robots),
  through the fitted response between each robot's black and white levels (a per-robot,
  per-sensor gain spread drawn at reset), with relative noise.
- RFID (:class:`RfidReader`): the tags within ``rfid_range_m`` of the robot centre, nearest
  first.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from auranav.amiro.ring_sensor import (
    RING_ANGLE_FACTOR,
    RING_GAIN_TICKS_M2,
    RING_HALF_CONE_RAD,
    RING_OFFSET_TICKS,
    RING_RANGE_M,
)
from auranav.sim.amiro import AmiroBody
from auranav.sim.floor_response import FloorResponse, floor_shape
from auranav.sim.floor_sampler import FloorSampler
from auranav.sim.obstacles import ObstacleArrays
from auranav.sim.ray_cast import ray_box_distance, ray_circle_distance, ray_rectangle_exit_distance

FloatArray = NDArray[np.float64]
Pairs = tuple[NDArray[np.intp], ...]


def to_ticks(value: FloatArray) -> NDArray[np.uint16]:
    """Round raw sensor values to uint16 ticks, clipped to 0..65535.

    Parameters
    ----------
    value : float64 array
        Raw values (changed in place).

    Returns
    -------
    uint16 array
        Same shape.
    """
    np.rint(value, out=value)
    np.maximum(value, 0.0, out=value)
    np.minimum(value, 65535.0, out=value)
    return value.astype(np.uint16)


class RingSensors:
    """The eight proximity sensors on the rim of every robot.

    Parameters
    ----------
    body : AmiroBody
        Dimensions (radius, sensor yaws).
    rays : int
        Rays cast per sensor across its cone.
    obstacles : ObstacleArrays
        Static obstacles.
    lower, upper : tuple of float
        Corners of the map (its border is a wall), metres.
    noise_sd_ticks : float
        Noise sd added to every value, ticks (0: none).
    """

    def __init__(
        self,
        body: AmiroBody,
        rays: int,
        obstacles: ObstacleArrays,
        lower: tuple[float, float],
        upper: tuple[float, float],
        noise_sd_ticks: float,
    ) -> None:
        self._radius = body.radius_m
        self._yaw = body.ring_yaw_rad()
        self._ray_offsets = (
            np.linspace(-1.0, 1.0, rays) * RING_HALF_CONE_RAD * (rays - 1) / max(rays, 1)
        )
        self._ray_attenuation = np.abs(np.cos(RING_ANGLE_FACTOR * self._ray_offsets))
        self._obstacles = obstacles
        self._lower = lower
        self._upper = upper
        reach = body.radius_m + RING_RANGE_M
        self._lower_reach = np.asarray(lower) + reach  # closer to the border: look
        self._upper_reach = np.asarray(upper) - reach
        self.noise_sd_ticks = noise_sd_ticks

    def read(self, pose: FloatArray, noise: FloatArray | None) -> NDArray[np.uint16]:
        """Return the ring values of every robot.

        Parameters
        ----------
        pose : (N, 3) float64 array
            True poses.
        noise : (N * 8,) float64 array or None
            Standard normal draws (used when ``noise_sd_ticks`` > 0).

        Returns
        -------
        (N, 8) uint16 array
        """
        n = pose.shape[0]
        radius = self._radius
        xy = pose[:, :2]
        reach = radius + RING_RANGE_M
        obstacles = self._obstacles
        # candidates first: which robot can see which body at all (bounding circles)
        near_wall: NDArray[np.bool_] = np.any(
            (xy < self._lower_reach) | (xy > self._upper_reach), axis=1
        )
        robot_pairs = cylinder_pairs = box_pairs = None
        if n > 1:
            diff = xy[:, None, :] - xy[None, :, :]
            d2 = np.einsum("ijk,ijk->ij", diff, diff)
            close = d2 < (reach + radius) ** 2
            np.fill_diagonal(close, False)
            if close.any():
                robot_pairs = np.nonzero(close)
        if obstacles.cylinder_xy.shape[0]:
            diff = xy[:, None, :] - obstacles.cylinder_xy[None, :, :]
            dc = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
            close = dc < reach + obstacles.cylinder_radius[None, :]
            if close.any():
                cylinder_pairs = np.nonzero(close)
        if obstacles.box_xy.shape[0]:
            diff = xy[:, None, :] - obstacles.box_xy[None, :, :]
            db = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
            close = db < reach + obstacles.box_bounding_radius[None, :]
            if close.any():
                box_pairs = np.nonzero(close)
        any_wall = bool(near_wall.any())
        if not any_wall and robot_pairs is None and cylinder_pairs is None and box_pairs is None:
            value = np.zeros((n, 8))  # nothing within range of any sensor
        else:
            value = self._rays(
                pose, near_wall if any_wall else None, robot_pairs, cylinder_pairs, box_pairs
            )
        if noise is not None and self.noise_sd_ticks > 0.0:
            value += self.noise_sd_ticks * noise.reshape(value.shape)
        return to_ticks(value)

    def _rays(
        self,
        pose: FloatArray,
        near_wall: NDArray[np.bool_] | None,
        robot_pairs: Pairs | None,
        cylinder_pairs: Pairs | None,
        box_pairs: Pairs | None,
    ) -> FloatArray:
        """Cast every sensor's rays against the candidate bodies; (N, 8) noise-free values."""
        n = pose.shape[0]
        radius = self._radius
        xy = pose[:, :2]
        yaw = pose[:, 2:3] + self._yaw  # (N, 8)
        origin = np.empty((n, 8, 1, 2))
        origin[:, :, 0, 0] = pose[:, 0:1] + radius * np.cos(yaw)
        origin[:, :, 0, 1] = pose[:, 1:2] + radius * np.sin(yaw)
        ray = yaw[:, :, None] + self._ray_offsets  # (N, 8, K)
        direction = np.empty(ray.shape + (2,))
        direction[..., 0] = np.cos(ray)
        direction[..., 1] = np.sin(ray)
        dist = np.full(ray.shape, np.inf)
        if near_wall is not None:
            rows = np.flatnonzero(near_wall)
            dist[rows] = ray_rectangle_exit_distance(
                origin[rows], direction[rows], self._lower, self._upper
            )
        obstacles = self._obstacles
        if robot_pairs is not None:
            pi, pj = robot_pairs
            hit = ray_circle_distance(
                origin[pi], direction[pi], xy[pj][:, None, None, :], np.full(1, radius)
            )
            np.minimum.at(dist, pi, hit)
        if cylinder_pairs is not None:
            pi, pj = cylinder_pairs
            hit = ray_circle_distance(
                origin[pi],
                direction[pi],
                obstacles.cylinder_xy[pj][:, None, None, :],
                obstacles.cylinder_radius[pj][:, None, None],
            )
            np.minimum.at(dist, pi, hit)
        if box_pairs is not None:
            pi, pj = box_pairs
            hit = ray_box_distance(
                origin[pi],
                direction[pi],
                obstacles.box_xy[pj][:, None, None, :],
                obstacles.box_half[pj][:, None, None, :],
                obstacles.box_cos[pj][:, None, None],
                obstacles.box_sin[pj][:, None, None],
            )
            np.minimum.at(dist, pi, hit)
        # fitted response per ray (1 um floor avoids 1/0), strongest ray of each cone
        d = np.maximum(dist, 1e-6)
        base = RING_GAIN_TICKS_M2 / (d * d) - RING_OFFSET_TICKS
        values: FloatArray = np.max(base * self._ray_attenuation, axis=2)
        return values


class FloorSensors:
    """The four floor sensors under every robot.

    Parameters
    ----------
    sampler : FloorSampler
        The spot-averaged floor.
    body : AmiroBody
        Sensor positions.
    response : FloorResponse
        Nominal black and white levels and relative noise per sensor.
    count : int
        Number of robots.
    """

    def __init__(
        self, sampler: FloorSampler, body: AmiroBody, response: FloorResponse, count: int
    ) -> None:
        self._sampler = sampler
        self._affine = _floor_pixel_affine(sampler, body.floor_sensor_xy())
        self._features = np.ones((count, 5))
        self._cos_sin_phase = np.array([0.0, np.pi / 2])  # cos(a - pi/2) = sin(a)
        self._response = response
        self._noise_rel = np.asarray(response.noise_relative)
        self.set_gain(np.ones((count, 4)))

    def set_gain(self, gain: FloatArray) -> None:
        """Set each robot's per-sensor gain (drawn per episode).

        Parameters
        ----------
        gain : (N, 4) float64 array
            Factor on the black level and on the black-to-white span.
        """
        b = np.asarray(self._response.black_ticks)
        w = np.asarray(self._response.white_ticks)
        self._black = gain * b
        self._span = gain * (w - b)

    def read(self, pose: FloatArray, noise: FloatArray | None) -> NDArray[np.uint16]:
        """Return the floor values of every robot.

        Parameters
        ----------
        pose : (N, 3) float64 array
            True poses.
        noise : (N * 4,) float64 array or None
            Standard normal draws (None: noise-free).

        Returns
        -------
        (N, 4) uint16 array
        """
        # one affine map from (x, y, 1, cos, sin) of each robot to (col, row) of its 4 sensors
        features = self._features
        features[:, :2] = pose[:, :2]
        features[:, 3:] = np.cos(pose[:, 2:3] - self._cos_sin_phase)
        pixels = (features @ self._affine).astype(np.float32).reshape(1, -1, 2)
        gray = self._sampler.gray_at_pixels(pixels)  # (1, N * 4)
        value = self._black + self._span * floor_shape(gray.reshape(self._black.shape))
        if noise is not None:
            value *= 1.0 + self._noise_rel * noise.reshape(value.shape)
        return to_ticks(value)


def _floor_pixel_affine(sampler: FloorSampler, floor_xy: FloatArray) -> FloatArray:
    """Return W (5, 8): (x, y, 1, cos, sin) @ W = (col, row) of floor sensors 0..3."""
    scale, col0, row0 = sampler.pixel_affine()
    w = np.zeros((5, 4, 2))
    fx = floor_xy[:, 0]
    fy = floor_xy[:, 1]
    w[0, :, 0] = scale  # col = (x + c fx - s fy) * scale - col0
    w[2, :, 0] = -col0
    w[3, :, 0] = fx * scale
    w[4, :, 0] = -fy * scale
    w[1, :, 1] = -scale  # row = row0 - (y + s fx + c fy) * scale
    w[2, :, 1] = row0
    w[3, :, 1] = -fy * scale
    w[4, :, 1] = -fx * scale
    return w.reshape(5, 8)


class RfidReader:
    """The RFID reader of every robot: tags within range of the robot centre.

    Parameters
    ----------
    tag_ids : (T,) int array
        Tag ids.
    tag_xy : (T, 2) float64 array
        Tag positions, metres.
    range_m : float
        Reading range from the robot centre, metres.
    count : int
        Number of robots.
    """

    def __init__(
        self, tag_ids: NDArray[np.int64], tag_xy: FloatArray, range_m: float, count: int
    ) -> None:
        self._ids = tag_ids
        self._xy = tag_xy
        self._range2 = range_m**2 * (1.0 + 1e-12)
        self.nothing: tuple[tuple[int, ...], ...] = tuple(() for _ in range(count))
        """The reading of robots that see no tag."""

    def read(self, pose: FloatArray) -> tuple[tuple[int, ...], ...]:
        """Return the tag ids each robot reads, nearest first.

        Parameters
        ----------
        pose : (N, 3) float64 array
            True poses.

        Returns
        -------
        tuple of N tuples of int
        """
        n = pose.shape[0]
        if self._xy.shape[0] == 0:
            return self.nothing
        diff = pose[:, None, :2] - self._xy[None, :, :]
        d2 = np.einsum("ijk,ijk->ij", diff, diff)
        within = d2 <= self._range2
        if not within.any():
            return self.nothing
        out: list[tuple[int, ...]] = [()] * n
        rows, cols = np.nonzero(within)
        order = np.lexsort((d2[rows, cols], rows))  # by robot, then nearest first
        ids = self._ids[cols[order]].tolist()
        for row, tag_id in zip(rows[order].tolist(), ids, strict=True):
            out[row] = (*out[row], tag_id)
        return tuple(out)
