"""Figures of a run: cross-track error, separation, collisions, queue waits, overtakes, timing.

Definitions (every figure is computed from the noise-free tracking log, ``pose_source`` below):

cross-track error (DESIGN.md section 5)
    At each tracking sample of a robot on a leg, the distance from the robot's true centre to
    the smoothed centre line of the leg being driven (a polyline, exact point-to-segment
    distance). Averaged time-weighted over the *moving* samples: each sample weighs the time to
    the next sample of that robot, and a sample is moving when the speed over that interval is
    at least ``MOVING_SPEED_MPS``. The maximum is over the same moving samples.
minimum separation
    The smallest centre-to-centre distance between any two robots at a common tracking sample.
queue wait
    An episode of at least ``QUEUE_MIN_S`` in which a robot with an order in progress stands
    still (speed below ``MOVING_SPEED_MPS``) while another robot's centre is within
    ``QUEUE_RANGE_M`` in front of it (bearing within +-67.5 deg of its heading: the cone of its
    front ring sensors 2-5).
overtake
    Robot A passes robot B along the transit loop: the signed arc-length difference
    ``s_A - s_B`` along the loop's centre line (travel direction positive, wrapped to half a
    lap) changes sign from negative to positive while both robots are within ``LOOP_BAND_M`` of
    the loop's centre line and less than ``OVERTAKE_NEAR_M`` apart along it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.fields.polyline import Polyline
from auranav.types import Points

MOVING_SPEED_MPS = 0.01
"""A tracking interval counts as moving from this speed on, m/s."""
QUEUE_MIN_S = 1.0
"""Shortest standstill behind another robot that counts as a queue wait, s."""
QUEUE_RANGE_M = 0.25
"""Largest centre distance of the robot ahead in a queue wait, m."""
QUEUE_HALF_ANGLE_RAD = math.radians(67.5)
"""Half-angle of the cone ahead in which the robot ahead must be (front ring sensors 2-5)."""
LOOP_BAND_M = 0.2
"""A robot is on the transit loop within this distance of its centre line, m."""
OVERTAKE_NEAR_M = 0.6
"""Largest arc distance of a sign change of s_A - s_B that counts as a pass, m."""

POSE_SOURCE = "noise-free tracking log (true pose at the tracking rate)"
"""What the figures of :mod:`auranav.scenario.metrics` are measured from."""

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Track:
    """The tracking log of one robot.

    Parameters
    ----------
    robot : str
        Robot name.
    time_s : (T,) float64 array
        Sample times, strictly increasing, seconds.
    pose : (T, 3) float64 array
        (x_m, y_m, heading_rad) in the map frame.
    """

    robot: str
    time_s: FloatArray
    pose: FloatArray

    def __post_init__(self) -> None:
        if self.time_s.ndim != 1 or self.pose.shape != (self.time_s.shape[0], 3):
            raise InputError(
                f"track of {self.robot}: time_s must be (T,) and pose (T, 3), got "
                f"{self.time_s.shape} and {self.pose.shape}"
            )

    @property
    def xy(self) -> FloatArray:
        """(T, 2) positions in metres."""
        return self.pose[:, :2]

    def speeds_mps(self) -> FloatArray:
        """Return the speed over each interval to the next sample ((T,), last repeats, m/s)."""
        if self.time_s.shape[0] < 2:
            return np.zeros(self.time_s.shape[0])
        step = np.linalg.norm(np.diff(self.xy, axis=0), axis=1) / np.diff(self.time_s)
        return np.append(step, step[-1])

    def weights_s(self) -> FloatArray:
        """Return the time to the next sample ((T,), the last sample weighs 0, seconds)."""
        return np.append(np.diff(self.time_s), 0.0)


@dataclass(frozen=True)
class LegInterval:
    """A robot driving one leg from ``start_s`` to ``end_s`` (the leg's centre line with it).

    Parameters
    ----------
    robot : str
        Robot name.
    start_s, end_s : float
        Bus time of the switch onto the leg and off it, seconds.
    centre_m : (N, 2) float64 array
        Smoothed centre line of the leg, world metres.
    label : str
        For messages (the leg key or its end tags).
    """

    robot: str
    start_s: float
    end_s: float
    centre_m: Points
    label: str = ""


@dataclass(frozen=True)
class XteStats:
    """Cross-track error over some moving samples.

    Parameters
    ----------
    mean_mm, max_mm : float
        Time-weighted mean and maximum, millimetres (NaN with no moving sample).
    moving_s : float
        Total weight (moving time), seconds.
    samples : int
        Moving samples counted.
    """

    mean_mm: float
    max_mm: float
    moving_s: float
    samples: int


@dataclass
class XteAccumulator:
    """Sum cross-track errors over several intervals (time-weighted)."""

    weighted_m_s: float = 0.0
    weight_s: float = 0.0
    max_m: float = 0.0
    samples: int = 0

    def add(self, distance_m: FloatArray, weight_s: FloatArray) -> None:
        """Add moving samples.

        Parameters
        ----------
        distance_m : (K,) float64 array
            Cross-track errors, metres.
        weight_s : (K,) float64 array
            Their weights, seconds.
        """
        if distance_m.size == 0:
            return
        self.weighted_m_s += float(np.dot(distance_m, weight_s))
        self.weight_s += float(weight_s.sum())
        self.max_m = max(self.max_m, float(distance_m.max()))
        self.samples += int(distance_m.size)

    def stats(self) -> XteStats:
        """Return the figures so far."""
        if self.samples == 0 or self.weight_s <= 0:
            return XteStats(math.nan, math.nan, 0.0, 0)
        return XteStats(
            1000.0 * self.weighted_m_s / self.weight_s,
            1000.0 * self.max_m,
            self.weight_s,
            self.samples,
        )


def polyline_distance(points: Points, polyline: Points) -> FloatArray:
    """Return the exact distance from each point to a polyline.

    Parameters
    ----------
    points : (N, 2) float64 array
        World points, metres.
    polyline : (M, 2) float64 array
        Vertices, M >= 1; consecutive vertices form the segments.

    Returns
    -------
    (N,) float64 array
        Distances in metres.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    line = np.asarray(polyline, dtype=np.float64).reshape(-1, 2)
    if line.shape[0] == 0:
        raise InputError("polyline_distance needs a polyline with at least one vertex")
    if pts.shape[0] == 0:
        return np.zeros(0)
    if line.shape[0] == 1:
        single: FloatArray = np.asarray(np.linalg.norm(pts - line[0], axis=1), dtype=np.float64)
        return single
    _, offset = Polyline(line).locate_many(pts)
    return np.abs(offset)


def cross_track(track: Track, intervals: Sequence[LegInterval]) -> XteAccumulator:
    """Return the cross-track error of ``track`` over its leg intervals.

    Parameters
    ----------
    track : Track
        The robot's noise-free tracking log.
    intervals : sequence of LegInterval
        The legs it drove (only those of ``track.robot`` are used), each with its centre line.

    Returns
    -------
    XteAccumulator
        Time-weighted over the moving samples inside the intervals.
    """
    acc = XteAccumulator()
    speed = track.speeds_mps()
    weight = track.weights_s()
    for leg in intervals:
        if leg.robot != track.robot:
            continue
        inside = (track.time_s >= leg.start_s) & (track.time_s < leg.end_s)
        moving = inside & (speed >= MOVING_SPEED_MPS) & (weight > 0)
        if not moving.any():
            continue
        d = polyline_distance(track.xy[moving], leg.centre_m)
        acc.add(d, weight[moving])
    return acc


def _common_grid(tracks: Sequence[Track]) -> tuple[FloatArray, FloatArray] | None:
    """Return the sample times shared by all tracks and (T, R, 2) positions at them."""
    if len(tracks) < 2:
        return None
    times = tracks[0].time_s
    for t in tracks[1:]:
        times = np.intersect1d(times, t.time_s)
    if times.size == 0:
        return None
    xy = np.stack([t.xy[np.searchsorted(t.time_s, times)] for t in tracks], axis=1)
    return times, xy


def min_separation_m(tracks: Sequence[Track]) -> float:
    """Return the smallest centre distance of two robots at a common sample (inf for one robot).

    Parameters
    ----------
    tracks : sequence of Track
        Every robot's log (sampled at the same instants, as the tracking log is).

    Returns
    -------
    float
        Metres.
    """
    grid = _common_grid(tracks)
    if grid is None:
        return math.inf
    _, xy = grid
    diff = xy[:, :, None, :] - xy[:, None, :, :]
    d = np.linalg.norm(diff, axis=3)
    n = xy.shape[1]
    d[:, np.arange(n), np.arange(n)] = np.inf
    return float(d.min())


def queue_waits(
    tracks: Sequence[Track], busy: Mapping[str, Sequence[tuple[float, float]]]
) -> list[tuple[str, float, float]]:
    """Return the queue waits (see the module docstring) as (robot, start_s, end_s).

    Parameters
    ----------
    tracks : sequence of Track
        Every robot's log.
    busy : mapping
        Robot name -> the (start_s, end_s) intervals in which it had an order in progress.

    Returns
    -------
    list of (str, float, float)
        In the order of ``tracks``, then time.
    """
    grid = _common_grid(tracks)
    if grid is None:
        return []
    times, xy = grid
    out: list[tuple[str, float, float]] = []
    for i, track in enumerate(tracks):
        idx = np.searchsorted(track.time_s, times)
        speed = track.speeds_mps()[idx]
        heading = track.pose[idx, 2]
        rel = xy - xy[:, i : i + 1, :]
        dist = np.linalg.norm(rel, axis=2)
        dist[:, i] = np.inf
        bearing = np.arctan2(rel[..., 1], rel[..., 0]) - heading[:, None]
        bearing = (bearing + np.pi) % (2 * np.pi) - np.pi
        ahead = ((dist <= QUEUE_RANGE_M) & (np.abs(bearing) <= QUEUE_HALF_ANGLE_RAD)).any(axis=1)
        in_order = np.zeros(times.shape, dtype=bool)
        for start, end in busy.get(track.robot, ()):
            in_order |= (times >= start) & (times <= end)
        waiting = ahead & in_order & (speed < MOVING_SPEED_MPS)
        out.extend((track.robot, a, b) for a, b in _episodes(times, waiting, QUEUE_MIN_S))
    return out


def _episodes(
    times: FloatArray, flag: NDArray[np.bool_], min_s: float
) -> list[tuple[float, float]]:
    """Return the (start, end) times of runs of ``flag`` lasting at least ``min_s``."""
    out = []
    edges = np.diff(np.concatenate([[0], flag.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    for a, b in zip(starts.tolist(), ends.tolist(), strict=True):
        if times[b] - times[a] >= min_s:
            out.append((float(times[a]), float(times[b])))
    return out


@dataclass(frozen=True)
class LoopCoordinate:
    """Arc-length coordinate along a closed centre line, positive in the travel direction.

    Parameters
    ----------
    centre_m : (N, 2) float64 array
        The loop's centre line in travel order (closing back to the first point).
    """

    centre_m: Points
    _line: Polyline = field(init=False, repr=False, compare=False)
    length_m: float = field(init=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.centre_m, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[0] < 3:
            raise InputError(f"a loop needs (N >= 3, 2) points, got shape {pts.shape}")
        line = Polyline(pts, closed=True)
        object.__setattr__(self, "_line", line)
        object.__setattr__(self, "length_m", line.length)

    def locate(self, xy: Points) -> tuple[FloatArray, FloatArray]:
        """Return the arc coordinate (m) and the distance to the loop (m) of each point.

        The exact foot point on the loop's centre line, as the traffic manager's
        :meth:`~auranav.planning.traffic_map.TrafficMap.loop_coordinates` finds it.

        Parameters
        ----------
        xy : (N, 2) float64 array
            World points.

        Returns
        -------
        s_m, distance_m : (N,) float64 arrays
        """
        s, offset = self._line.locate_many(xy)
        return s, np.abs(offset)


@dataclass(frozen=True)
class Pass:
    """One overtake on the transit loop.

    Parameters
    ----------
    passer, passed : str
        Robot names.
    time_s : float
        When the passer drew level (``s_A - s_B`` changed sign), seconds.
    offset_m : float
        Largest distance of the passer from the loop's centre line while the two were within
        ``OVERTAKE_NEAR_M`` of each other along it, metres.
    """

    passer: str
    passed: str
    time_s: float
    offset_m: float


def passes(tracks: Sequence[Track], loop: LoopCoordinate) -> list[Pass]:
    """Return the overtakes (see the module docstring) with the passer's largest offset.

    Parameters
    ----------
    tracks : sequence of Track
        Every robot's log.
    loop : LoopCoordinate
        The transit loop.

    Returns
    -------
    list of Pass
        In time order.
    """
    grid = _common_grid(tracks)
    if grid is None:
        return []
    times, xy = grid
    n = xy.shape[1]
    s = np.empty(xy.shape[:2])
    off = np.empty(xy.shape[:2])
    for r in range(n):
        s[:, r], off[:, r] = loop.locate(xy[:, r])
    on = off <= LOOP_BAND_M
    length = loop.length_m
    out = []
    for a in range(n):
        for b in range(n):
            if a == b:
                continue
            rel = (s[:, a] - s[:, b] + length / 2) % length - length / 2
            both = on[:, a] & on[:, b] & (np.abs(rel) < OVERTAKE_NEAR_M)
            cross = (rel[:-1] < 0) & (rel[1:] >= 0) & both[:-1] & both[1:]
            for k in np.flatnonzero(cross).tolist():
                lo, hi = k, k + 1
                while lo > 0 and both[lo - 1]:
                    lo -= 1
                while hi < len(both) - 1 and both[hi + 1]:
                    hi += 1
                offset = float(off[lo : hi + 1, a].max())
                out.append(Pass(tracks[a].robot, tracks[b].robot, float(times[k + 1]), offset))
    out.sort(key=lambda item: item.time_s)
    return out


def overtakes(tracks: Sequence[Track], loop: LoopCoordinate) -> list[tuple[str, str, float]]:
    """Return the overtakes (see the module docstring) as (passer, passed, time_s).

    Parameters
    ----------
    tracks : sequence of Track
        Every robot's log.
    loop : LoopCoordinate
        The transit loop.

    Returns
    -------
    list of (str, str, float)
        In time order.
    """
    return [(p.passer, p.passed, p.time_s) for p in passes(tracks, loop)]
