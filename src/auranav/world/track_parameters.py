"""Parameters derived from a world's geometry, with the AAL's values as upper limits.

Band half-widths (the corridor of each leg's fields), the overlaps of legs at a switch, and the
traffic manager's distances depend on how close the tracks run to each other: a constant chosen
for the AAL leaves no room on a small layout (a 0.15 m corridor on a loop whose edges run 0.3 m
apart covers the whole loop). :func:`derive_track_parameters` measures

- the **loop clearance**: the closest approach of two parts of the transit loop that are not
  neighbours along it (driving from one to the other takes more than twice their distance);
- the **side clearance**: the closest approach of a side track to a *different* side track, to
  a far part of its own legs, or to the loop away from its forks (points more than 0.5 m
  along the track from the loop that take more than twice their distance to reach);

and chooses every value as ``min(AAL value, share x clearance)``, each with its reason, so the
AAL (and any roomier world) keeps exactly the AAL's values. ``auranav world check`` prints the
choice. The traffic manager's values go into :class:`~auranav.planning.config.TrafficConfig`
through :meth:`TrackParameters.traffic_values` (field names of that config).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial import cKDTree

from auranav.fields import polyline
from auranav.types import Points
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import RouteGraph, concatenate
from auranav.world.routes import RouteParams, route

AAL_TRANSIT_BAND_M = 0.15
"""The AAL's band half-width on the loop (room to overtake a 0.099 m robot)."""
AAL_SIDE_BAND_M = 0.06
"""The AAL's band half-width on side tracks."""
AAL_OVERLAP_M = 0.20
"""The AAL's leg overlap past the switch tags."""
AAL_ON_LOOP_M = 0.08
AAL_NEAR_LOOP_M = 0.20
AAL_SPUR_MARGIN_M = 0.08
AAL_FORK_CLEARANCE_M = 0.70
AAL_PARKING_SPACING_M = 0.30
BAND_SHARE = 0.45
"""A band reaches at most this share of the clearance (the rest keeps the corridor's far
contour clear of the other track's line)."""
MARGIN_SHARE = 0.4
"""Traffic margins (on-loop, spur region) reach at most this share of the clearance."""
PAST_FORK_M = 0.5
"""Side-track points this far along the track from the loop are past their fork's arcs."""
ROBOT_DIAMETER_M = 0.099
RFID_RANGE_M = 0.10
_STEP_M = 0.01


@dataclass(frozen=True)
class TrackParameters:
    """Values chosen for one world, each with its reason.

    Parameters
    ----------
    loop_clearance_m, side_clearance_m : float
        The measured clearances (``inf`` when nothing is near).
    transit_band_m, side_band_m : float
        Band (and corridor) half-widths of transit and side legs.
    overlap_m : float
        How far legs run past their switch tags.
    on_loop_m, near_loop_m, spur_region_margin_m : float
        The traffic manager's distances from the centre lines (see ``TrafficConfig``).
    fork_clearance_m, parking_spacing_m : float
        Parking spots' distance from the forks and from each other along the loop.
    reasons : tuple of str
        One line per value: what it is and why.
    """

    loop_clearance_m: float
    side_clearance_m: float
    transit_band_m: float
    side_band_m: float
    overlap_m: float
    on_loop_m: float
    near_loop_m: float
    spur_region_margin_m: float
    fork_clearance_m: float
    parking_spacing_m: float
    reasons: tuple[str, ...]

    def route_params(self, base: RouteParams | None = None) -> RouteParams:
        """Return ``base`` (default :class:`RouteParams`) with this world's bands and overlap."""
        return replace(
            base or RouteParams(),
            overlap_m=self.overlap_m,
            transit_band_m=self.transit_band_m,
            side_band_m=self.side_band_m,
        )

    def traffic_values(self, known: Iterable[str] | None = None) -> dict[str, float]:
        """Return the ``TrafficConfig`` fields this world sets (name -> value).

        Parameters
        ----------
        known : iterable of str, optional
            Keep only these names (the fields the caller's config class has).
        """
        values = {
            "on_loop_m": self.on_loop_m,
            "near_loop_m": self.near_loop_m,
            "spur_region_margin_m": self.spur_region_margin_m,
            "fork_clearance_m": self.fork_clearance_m,
            "parking_spacing_m": self.parking_spacing_m,
        }
        if known is None:
            return values
        keep = set(known)
        return {k: v for k, v in values.items() if k in keep}


def _resample(points: Points, closed: bool) -> tuple[Points, np.ndarray]:
    total = polyline.length(points)
    n = max(2, math.ceil(total / _STEP_M) + 1)
    s = np.linspace(0.0, total, n)
    if closed:
        s = s[:-1]
    return polyline.points_at(points, s), s


def _self_clearance(points: Points, closed: bool, reach_m: float) -> float:
    """Closest approach of two parts of one polyline more than twice as far apart along it."""
    pts, s = _resample(points, closed)
    total = polyline.length(points)
    pairs = cKDTree(pts).query_pairs(reach_m, output_type="ndarray")
    if len(pairs) == 0:
        return math.inf
    d = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    gap = np.abs(s[pairs[:, 0]] - s[pairs[:, 1]])
    if closed:
        gap = np.minimum(gap, total - gap)
    other = gap > 2 * d + 2 * _STEP_M
    return float(d[other].min()) if other.any() else math.inf


def derive_track_parameters(graph: RouteGraph) -> TrackParameters:
    """Measure a world's clearances and choose its band widths, overlaps and traffic distances.

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.

    Returns
    -------
    TrackParameters
    """
    reach = AAL_TRANSIT_BAND_M / BAND_SHARE + 0.05
    loop_pts = concatenate(graph.graph, [*graph.loop, graph.loop[0]])
    loop_clear = _self_clearance(loop_pts, True, reach)
    # side tracks: each station's leave and descend legs (with overlaps), as in a lap
    tracks: list[Points] = []
    legs_clear = math.inf
    other_clear = math.inf
    loop_tree = cKDTree(_resample(loop_pts, True)[0])
    for station in graph.world.stations:
        mine: list[Points] = []
        for leg in route(graph, station, station).legs:
            if leg.kind is LegKind.TRANSIT:
                continue
            legs_clear = min(legs_clear, _self_clearance(leg.polyline_m, False, reach))
            pts, s = _resample(leg.polyline_m, False)
            # distance along the track from where the leg meets the loop
            if leg.kind is LegKind.DESCEND:
                along = s - leg.overlap_before_m
            else:
                along = (s[-1] - leg.overlap_after_m) - s
            d_loop, _ = loop_tree.query(pts)
            far = (along > 2 * d_loop + 2 * _STEP_M) & (along > PAST_FORK_M)
            if far.any():
                other_clear = min(other_clear, float(d_loop[far].min()))
            mine.append(pts[along > 0])
        if mine:
            tracks.append(np.vstack(mine))
    for i in range(len(tracks)):
        for j in range(i + 1, len(tracks)):
            d, _ = cKDTree(tracks[i]).query(tracks[j])
            other_clear = min(other_clear, float(d.min()))
    side_clear = min(legs_clear, other_clear)
    reasons: list[str] = []

    def pick(name: str, limit: float, share: float, clearance: float, what: str) -> float:
        value = min(limit, share * clearance)
        if value >= limit:
            reasons.append(
                f"{name} {limit:.3f} m: the AAL value (upper limit); {what} "
                f"{_m(clearance)} leaves room for it"
            )
        else:
            reasons.append(
                f"{name} {value:.3f} m: {share:g} x {what} {clearance:.3f} m "
                f"(the AAL's {limit:.3f} m would reach the other line)"
            )
        return value

    transit_band = pick(
        "transit band", AAL_TRANSIT_BAND_M, BAND_SHARE, loop_clear, "loop clearance"
    )
    side_band = pick("side band", AAL_SIDE_BAND_M, BAND_SHARE, side_clear, "side clearance")
    for band, name in ((transit_band, "transit"), (side_band, "side")):
        if band < ROBOT_DIAMETER_M / 2:
            reasons.append(
                f"warning: the {name} band {band:.3f} m is narrower than a robot's radius: "
                "robots will leave it"
            )
    farthest = max(
        (
            math.dist(graph.world.tag(t).position_m, graph.node_position(f))
            for f, t in graph.fork_tags.items()
        ),
        default=0.0,
    )
    reasons.append(
        f"overlap {AAL_OVERLAP_M:.3f} m: the AAL value; covers the RFID range {RFID_RANGE_M} m "
        f"plus the farthest switch tag from its fork ({farthest:.3f} m)"
    )
    on_loop = pick("on-loop margin", AAL_ON_LOOP_M, MARGIN_SHARE, loop_clear, "loop clearance")
    near_loop = pick("near-loop distance", AAL_NEAR_LOOP_M, 0.5, loop_clear, "loop clearance")
    spur_margin = pick(
        "spur region margin", AAL_SPUR_MARGIN_M, MARGIN_SHARE, side_clear, "side clearance"
    )
    fork_gap = _largest_fork_gap(graph)
    fork_clearance = pick(
        "parking fork clearance", AAL_FORK_CLEARANCE_M, 0.4, fork_gap, "longest fork-free stretch"
    )
    spacing = pick(
        "parking spacing",
        AAL_PARKING_SPACING_M,
        1.0,
        max(3 * ROBOT_DIAMETER_M, graph.loop_length_m / 12),
        "a twelfth of the loop (at least three robot diameters)",
    )
    return TrackParameters(
        loop_clear,
        side_clear,
        transit_band,
        side_band,
        AAL_OVERLAP_M,
        on_loop,
        near_loop,
        spur_margin,
        fork_clearance,
        spacing,
        tuple(reasons),
    )


def _largest_fork_gap(graph: RouteGraph) -> float:
    """Longest stretch of the loop between two consecutive switch forks, metres."""
    loop = concatenate(graph.graph, [*graph.loop, graph.loop[0]])
    total = polyline.length(loop)
    at = sorted(polyline.project(loop, graph.node_position(f))[1] for f in graph.fork_tags)
    if len(at) < 2:
        return total
    gaps = np.diff(np.array([*at, at[0] + total]))
    return float(gaps.max())


def _m(value: float) -> str:
    return "inf" if math.isinf(value) else f"{value:.3f} m"
