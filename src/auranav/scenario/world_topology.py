"""A world's routes as the beacon/path sequencer's Topology, and a leg-field cache by key.

Stop-gap in the scenario layer until :mod:`auranav.world` ships its own adapter and field
cache: :class:`WorldTopology` answers ``legs(start_tag, target_tag)`` from
:func:`auranav.world.routes.route` (so keys and geometry are the world's), and
:class:`LegFieldCache` turns a leg key back into its polyline (:func:`leg_polyline`), draws the
line on a grid cropped to the leg, and computes the along and toward fields once per key.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import cv2
import numpy as np

from auranav.errors import InputError
from auranav.fields.path_fields import along_path_field, toward_path_field
from auranav.services.field_server import LegFields
from auranav.services.topology import LegView, SimpleLeg, TagInfo, TagRole
from auranav.types import Points
from auranav.world.leg_key import LegKey
from auranav.world.route_graph import RouteGraph
from auranav.world.routes import RouteParams, leg_polyline, route


class WorldTopology:
    """The :class:`~auranav.services.topology.Topology` of a world's route graph.

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.
    params : RouteParams or None
        Overlaps, bands and field parameters of the legs.
    """

    def __init__(self, graph: RouteGraph, params: RouteParams | None = None) -> None:
        self.graph = graph
        self.params = params or RouteParams()
        self._tags: dict[int, TagInfo] = {}
        for tag in graph.world.tags:
            node = graph.tag_nodes.get(tag.id)
            if tag.station is not None:
                role = TagRole.STATION
            elif node is not None and graph.graph.nodes[node]["kind"] == "junction":
                role = TagRole.FORK
            else:
                role = TagRole.LINE
            self._tags[tag.id] = TagInfo(tag.id, role, tag.station or "")
        self._routes: dict[tuple[int, int], tuple[SimpleLeg, ...]] = {}
        self._polylines: dict[str, Points] = {}

    @property
    def tags(self) -> Mapping[int, TagInfo]:
        """The tag table by id."""
        return self._tags

    def legs(self, start_tag: int, target_tag: int) -> Sequence[LegView]:
        """Return the legs of the route ``start_tag -> target_tag`` (() if there is none).

        Parameters
        ----------
        start_tag, target_tag : int
            A station or waypoint tag, and the target station's tag.

        Returns
        -------
        sequence of LegView
        """
        pair = (start_tag, target_tag)
        if pair not in self._routes:
            world = self.graph.world
            if start_tag not in self._tags or self._tags[target_tag].role is not TagRole.STATION:
                return ()
            tag = world.tag(start_tag)
            start = tag if tag.station is not None else (tag.x_m, tag.y_m)
            try:
                found = route(self.graph, start, world.tag(target_tag), self.params)
            except InputError:
                self._routes[pair] = ()
                return ()
            legs = []
            for leg in found.legs:
                text = str(leg.key)
                self._polylines[text] = leg.polyline_m
                first = leg.start_tag.id if leg.start_tag is not None else start_tag
                legs.append(SimpleLeg(leg.kind.name, first, leg.end_tag.id, text))
            self._routes[pair] = tuple(legs)
        return self._routes[pair]

    def polyline(self, key_text: str) -> Points:
        """Return the centre line of a leg by its key text (overlaps included).

        Parameters
        ----------
        key_text : str
            ``str(LegKey)``.

        Returns
        -------
        (N, 2) float64 array
            Metres, in travel direction.
        """
        found = self._polylines.get(key_text)
        if found is None:
            found = leg_polyline(self.graph, LegKey.parse(key_text))
            self._polylines[key_text] = found
        return found


class LegFieldCache:
    """Compute (once) and hand out the fields of leg keys of one world.

    Parameters
    ----------
    topology : WorldTopology
        Gives the leg polylines by key.
    line_width_m : float
        Width the leg's line is drawn with before the fields are computed.
    """

    def __init__(self, topology: WorldTopology, line_width_m: float = 0.02) -> None:
        self.topology = topology
        self.line_width_m = line_width_m
        self._cache: dict[str, LegFields] = {}

    def __len__(self) -> int:
        return len(self._cache)

    @property
    def nbytes(self) -> int:
        """Memory held by the cached fields, bytes."""
        return sum(f.along.nbytes + f.toward.nbytes for f in self._cache.values())

    def __call__(self, key_text: str) -> LegFields:
        """Return the fields of a leg key (KeyError for a key of another world or a bad key).

        Parameters
        ----------
        key_text : str
            ``str(LegKey)``.

        Returns
        -------
        LegFields
        """
        found = self._cache.get(key_text)
        if found is not None:
            return found
        try:
            key = LegKey.parse(key_text)
            polyline = self.topology.polyline(key_text)
        except InputError as error:
            raise KeyError(key_text) from error
        found = self._compute(key, polyline)
        self._cache[key_text] = found
        return found

    def _compute(self, key: LegKey, polyline: Points) -> LegFields:
        frame = self.topology.graph.world.frame
        res = frame.resolution_m
        pad = key.band_m + 0.05
        lo = polyline.min(axis=0) - pad
        hi = polyline.max(axis=0) + pad
        # snap the crop to the world's pixel grid so the fields align with the map
        ox, oy = frame.origin_m
        c0 = int(np.floor((lo[0] - ox) / res))
        r0 = int(np.floor((lo[1] - oy) / res))
        width = int(np.ceil((hi[0] - ox) / res)) - c0
        height = int(np.ceil((hi[1] - oy) / res)) - r0
        origin = (ox + c0 * res, oy + r0 * res)
        cols = (polyline[:, 0] - origin[0]) / res - 0.5
        rows = height - (polyline[:, 1] - origin[1]) / res - 0.5
        image = np.zeros((height, width), np.uint8)
        shift = 4
        pts = np.round(np.stack([cols, rows], axis=1) * (1 << shift)).astype(np.int32)
        thickness = max(1, int(round(self.line_width_m / res)))
        cv2.polylines(image, [pts], False, 255, thickness, cv2.LINE_8, shift)
        mask = image > 0
        params = key.fields
        start = (float(polyline[0, 0]), float(polyline[0, 1]))
        along = along_path_field(
            mask, resolution_m=res, origin_m=origin, start_m=start, length=params.along_length
        )
        toward = toward_path_field(
            mask,
            resolution_m=res,
            origin_m=origin,
            band_m=key.band_m,
            profile=params.toward_profile,
            length=params.toward_length,
        )
        margin = params.margin_px
        return LegFields(along.cropped(margin), toward.cropped(margin), key.band_m)
