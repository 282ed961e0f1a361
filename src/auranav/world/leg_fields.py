"""The two fields of a leg, and their cache in memory and on disk.

A leg's polyline is rasterised (the world's line width) onto a window of the map around its
band, and the along-path and toward-path fields of :mod:`auranav.fields.path_fields` are
computed on that window and cropped to their band. The cache keeps them in memory and on disk
as ``<key digest>.npz`` (plain arrays, never pickles, stored uncompressed: a run loads its legs
about 3x faster than from a zlib-compressed file, for about 3 MB per AAL leg on disk; the file
holds the key's string, checked on load; writes are atomic; an unreadable or mismatched file is
recomputed with a warning; older compressed files still load).
The cache folder is ``$AURANAV_CACHE/legs``, else ``~/.cache/auranav/legs``.

Memory is bounded: the cache keeps the most recently used legs up to ``max_bytes``
(:data:`DEFAULT_MAX_BYTES`) and, beyond that, every leg still in use (held by a schema, a run,
anyone outside the cache), which it keeps serving as that very object; a leg neither recent nor
in use is evicted and, asked for again, read back from disk (or computed anew) with identical
arrays. A long run whose re-plans and parking moves each make a leg of their own (a route from a
pose) so holds no more than its robots' legs plus the recent ones.
"""

from __future__ import annotations

import math
import os
import tempfile
import warnings
import weakref
import zipfile
from collections import OrderedDict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.fields.path_fields import along_path_field, toward_path_field
from auranav.fields.path_shape import analyse_path
from auranav.fields.vector_field import VectorField
from auranav.types import BoolGrid, Points
from auranav.world.leg_key import LegKey
from auranav.world.route_graph import RouteGraph
from auranav.world.routes import Leg, leg_polyline


@dataclass(frozen=True, eq=False)
class LegFields:
    """The fields of one leg, each cropped to its band.

    Parameters
    ----------
    key : LegKey
        The leg.
    along : VectorField
        Along-path field (moves the robot along the leg, from its start to its end).
    toward : VectorField
        Toward-path field (pulls the robot onto the centre line inside the band).
    """

    key: LegKey
    along: VectorField
    toward: VectorField

    @property
    def nbytes(self) -> int:
        """Memory held by both fields' arrays, in bytes."""
        return self.along.nbytes + self.toward.nbytes


def default_cache_dir() -> Path:
    """Return ``$AURANAV_CACHE/legs`` or ``~/.cache/auranav/legs``."""
    root = os.environ.get("AURANAV_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "auranav"
    return base / "legs"


def leg_window(frame: GridFrame, polyline: Points, pad_m: float) -> GridFrame:
    """Return the sub-frame of the map holding a polyline and ``pad_m`` around it.

    Parameters
    ----------
    frame : GridFrame
        The world's map frame.
    polyline : (N, 2) float64 array
        World points, metres.
    pad_m : float
        Margin around the points' bounding box, metres.

    Returns
    -------
    GridFrame
        Clipped to the map.
    """
    rc = frame.to_grid(polyline)
    pad = pad_m / frame.resolution_m
    r0 = max(int(math.floor(rc[:, 0].min() - pad)), 0)
    c0 = max(int(math.floor(rc[:, 1].min() - pad)), 0)
    r1 = min(int(math.ceil(rc[:, 0].max() + pad)) + 1, frame.height)
    c1 = min(int(math.ceil(rc[:, 1].max() + pad)) + 1, frame.width)
    return frame.sub_frame(r0, c0, r1 - r0, c1 - c0)


def rasterise_polyline(window: GridFrame, polyline: Points, width_m: float) -> BoolGrid:
    """Draw a polyline as a stroke of ``width_m`` on a grid (sub-pixel end points).

    Parameters
    ----------
    window : GridFrame
        The grid.
    polyline : (N, 2) float64 array
        World points, metres.
    width_m : float
        Stroke width, metres.

    Returns
    -------
    (H, W) bool array
        True on the stroke.
    """
    rc = window.to_grid(polyline)
    shift = 4
    pts = np.rint(rc[:, ::-1] * (1 << shift)).astype(np.int32).reshape(-1, 1, 2)  # (x=col, y=row)
    canvas = np.zeros(window.shape, dtype=np.uint8)
    thickness = max(1, int(round(width_m / window.resolution_m)))
    cv2.polylines(
        canvas,
        [pts],
        isClosed=False,
        color=1,
        thickness=thickness,
        lineType=cv2.LINE_8,
        shift=shift,
    )
    return canvas.astype(np.bool_)


def compute_leg_fields(graph: RouteGraph, key: LegKey) -> LegFields:
    """Compute a leg's two fields from its key.

    Parameters
    ----------
    graph : RouteGraph
        The route graph of the key's world.
    key : LegKey
        The leg.

    Returns
    -------
    LegFields
        Both fields cropped to their band plus ``key.fields.margin_px``.
    """
    polyline = leg_polyline(graph, key)
    frame = graph.world.frame
    width_m = graph.network.line_width_m
    window = leg_window(frame, polyline, key.band_m + width_m + 4 * frame.resolution_m)
    mask = rasterise_polyline(window, polyline, width_m)
    shape = analyse_path(mask, resolution_m=window.resolution_m, origin_m=window.origin_m)
    start = (float(polyline[0, 0]), float(polyline[0, 1]))
    along = along_path_field(
        mask,
        resolution_m=window.resolution_m,
        origin_m=window.origin_m,
        start_m=start,
        corridor_m=key.band_m,
        length=key.fields.along_length,
        shape=shape,
    )
    toward = toward_path_field(
        mask,
        resolution_m=window.resolution_m,
        origin_m=window.origin_m,
        band_m=key.band_m,
        profile=key.fields.toward_profile,
        length=key.fields.toward_length,
        shape=shape,
    )
    margin = key.fields.margin_px
    return LegFields(key, along.cropped(margin), toward.cropped(margin))


def _frame_array(frame: GridFrame) -> np.ndarray:
    return np.array([frame.height, frame.width, frame.resolution_m, *frame.origin_m])


def _frame_of(values: np.ndarray) -> GridFrame:
    h, w, res, ox, oy = (float(v) for v in values)
    return GridFrame(int(h), int(w), res, (ox, oy))


def save_leg_fields(fields: LegFields, path: Path) -> None:
    """Write a leg's fields to an uncompressed ``.npz`` file atomically (no pickles).

    Parameters
    ----------
    fields : LegFields
        What to write.
    path : Path
        The file; its folder is created.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
    try:
        with os.fdopen(fd, "wb") as out:
            np.savez(
                out,
                key=np.array(str(fields.key)),
                along_vectors=fields.along.vectors,
                along_mask=fields.along.mask,
                along_frame=_frame_array(fields.along.frame),
                toward_vectors=fields.toward.vectors,
                toward_mask=fields.toward.mask,
                toward_frame=_frame_array(fields.toward.frame),
            )
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def load_leg_fields(path: Path, key: LegKey) -> LegFields:
    """Read a leg's fields written by :func:`save_leg_fields` (compressed files too).

    Parameters
    ----------
    path : Path
        The ``.npz`` file.
    key : LegKey
        The key the file must hold.

    Returns
    -------
    LegFields

    Raises
    ------
    InputError
        Unreadable, incomplete, or written for another key.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            stored = str(data["key"])
            if stored != str(key):
                raise InputError(f"{path} holds the fields of another leg ({stored[:60]}...)")
            along = VectorField(
                data["along_vectors"], data["along_mask"], _frame_of(data["along_frame"])
            )
            toward = VectorField(
                data["toward_vectors"], data["toward_mask"], _frame_of(data["toward_frame"])
            )
    except InputError:
        raise
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
        raise InputError(f"{path} is not a readable leg-field file ({error})") from None
    return LegFields(key, along, toward)


def _compressed(path: Path) -> bool:
    """Return whether an ``.npz`` file has a compressed member (False if unreadable)."""
    try:
        with zipfile.ZipFile(path) as archive:
            return any(i.compress_type != zipfile.ZIP_STORED for i in archive.infolist())
    except (OSError, zipfile.BadZipFile):
        return False


DEFAULT_MAX_BYTES = 64 * 2**20
"""Bytes of recently used legs a :class:`LegFieldCache` keeps besides the legs in use (64 MiB:
about 23 legs of the Assembly Line, whose 20 station-to-station legs take about 55 MB)."""


class LegFieldCache:
    """Leg fields by key: memory first, then the disk cache, else computed (and stored).

    Resident are the most recently used legs, up to ``max_bytes`` in all, and every leg in use:
    one this cache handed out that is still referenced elsewhere. A leg in use is never
    evicted (:meth:`get` returns that same object, with no disk read); a leg neither recent nor
    in use is dropped, and asked for again it is read back from disk (or computed anew without
    a disk cache), with identical arrays. Memory held for legs is therefore at most
    ``max_bytes`` plus the legs in use (the newest leg stays resident even if it alone exceeds
    ``max_bytes``).

    Parameters
    ----------
    graph : RouteGraph
        The route graph the keys refer to.
    directory : Path or None
        Disk cache folder; None keeps the fields in memory only. Default
        :func:`default_cache_dir`.
    max_bytes : int
        Bytes of recently used legs kept resident besides the legs in use, >= 0
        (default :data:`DEFAULT_MAX_BYTES`).
    """

    def __init__(
        self,
        graph: RouteGraph,
        directory: Path | None | str = "default",
        *,
        max_bytes: int = DEFAULT_MAX_BYTES,
    ) -> None:
        if isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 0:
            raise InputError(
                f"max_bytes of a leg-field cache must be an integer >= 0, got {max_bytes!r}"
            )
        self.graph = graph
        if directory == "default":
            self.directory: Path | None = default_cache_dir()
        else:
            self.directory = Path(directory) if directory is not None else None
        self.max_bytes = max_bytes
        self._recent: OrderedDict[str, LegFields] = OrderedDict()
        """Strong references to the recently used legs, least recent first."""
        self._recent_bytes = 0
        self._resident: weakref.WeakValueDictionary[str, LegFields] = weakref.WeakValueDictionary()
        """Every leg recent or in use (a leg only held elsewhere drops out when let go)."""
        self.loads = 0
        """Legs read from disk or computed so far (a resident leg served costs none)."""
        self.evictions = 0
        """Legs dropped from the recent ones so far (still resident if in use)."""

    def __len__(self) -> int:
        return len(self._resident)

    def __contains__(self, leg: object) -> bool:
        if not isinstance(leg, Leg | LegKey | str):
            return False
        return str(self._key_of(leg)) in self._resident

    @property
    def nbytes(self) -> int:
        """Memory held by every resident leg's fields (recent or in use), in bytes."""
        return sum(f.nbytes for f in list(self._resident.values()))

    @property
    def recent_nbytes(self) -> int:
        """Memory held by the recently used legs, in bytes.

        At most :attr:`max_bytes` whenever more than one leg is recent.
        """
        return self._recent_bytes

    def path_of(self, key: LegKey) -> Path | None:
        """Return the disk file of a key (None without a disk cache)."""
        return self.directory / f"{key.digest}.npz" if self.directory is not None else None

    @staticmethod
    def _key_of(leg: Leg | LegKey | str) -> LegKey:
        return (
            leg.key if isinstance(leg, Leg) else LegKey.parse(leg) if isinstance(leg, str) else leg
        )

    def get(self, leg: Leg | LegKey | str) -> LegFields:
        """Return the fields of a leg, its key, or the key's string form.

        Parameters
        ----------
        leg : Leg, LegKey or str
            The leg to serve.

        Returns
        -------
        LegFields
            The resident object if the leg is recent or in use, else read from disk or
            computed (then made the most recent leg; older ones not in use may be evicted).
        """
        key = self._key_of(leg)
        if key.world_hash != self.graph.world.content_hash:
            raise InputError(
                f"leg key is for world {key.world_hash[:12]}, the cache serves "
                f"{self.graph.world.name} ({self.graph.world.content_hash[:12]})"
            )
        text = str(key)
        found = self._resident.get(text)
        if found is None:
            found = self._load(key)
            self._resident[text] = found
        self._touch(text, found)
        return found

    def _load(self, key: LegKey) -> LegFields:
        """Read a leg from the disk cache, else compute (and store) it."""
        self.loads += 1
        path = self.path_of(key)
        if path is not None and path.is_file():
            try:
                found = load_leg_fields(path, key)
            except InputError as error:
                warnings.warn(f"recomputing leg fields: {error}", RuntimeWarning, stacklevel=3)
            else:
                if _compressed(path):
                    save_leg_fields(found, path)  # a file of the older format: store it anew
                return found
        found = compute_leg_fields(self.graph, key)
        if path is not None:
            save_leg_fields(found, path)
        return found

    def _touch(self, text: str, fields: LegFields) -> None:
        """Make a leg the most recent one, then evict the least recent ones over the bound."""
        if text in self._recent:
            self._recent.move_to_end(text)
        else:
            self._recent[text] = fields
            self._recent_bytes += fields.nbytes
        while self._recent_bytes > self.max_bytes and len(self._recent) > 1:
            _, oldest = self._recent.popitem(last=False)
            self._recent_bytes -= oldest.nbytes
            self.evictions += 1  # gone from memory unless in use (then still resident)

    def preload(self, legs: Iterable[Leg | LegKey | str]) -> int:
        """Make the fields of some legs resident now (as :meth:`get` would, ahead of time).

        A run calls this before its clock starts, so no leg is read from disk (or computed)
        while it is timed. Only the recent legs within :attr:`max_bytes` stay resident unless
        the caller holds them: keep what :meth:`get` returns to keep more.

        Parameters
        ----------
        legs : iterable of Leg, LegKey or str
            The legs (repeats are harmless).

        Returns
        -------
        int
            How many legs were not resident before (read from disk or computed).
        """
        before = self.loads
        for leg in legs:
            self.get(leg)
        return self.loads - before
