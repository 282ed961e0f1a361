"""A world: the map image of a line network, its placement, travel direction and RFID tags.

A world is read from a YAML file (see the README, "World files") or is one of the built-in
layouts shipped in :mod:`auranav.world.layouts` (``aal``, ``oval``). The map is either an image
(``map.image``) or a vector description (``layout``, see :mod:`auranav.world.layout`) rendered at
``map.resolution``.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from auranav.errors import InputError, UsageError
from auranav.fields.grid_frame import GridFrame
from auranav.types import BoolGrid, Image
from auranav.validation import (
    Count,
    Number,
    PositiveFloat,
    Text,
    config_model,
    read_yaml,
    validate,
)
from auranav.world.layout import Layout, parse_layout
from auranav.world.render import layout_frame, render_layout

Direction = Literal["ccw", "cw"]

MAX_MAP_PIXELS = 64_000_000
"""Largest map image read (8000 x 8000 px: 20 m x 20 m at 2.5 mm/px); checked on the header,
before any pixel is decoded."""

BUILTIN_WORLDS: tuple[str, ...] = ("aal", "oval")
"""Names of the worlds shipped with the package (``world/layouts/<name>.yaml``)."""


@dataclass(frozen=True)
class Tag:
    """An RFID tag on the floor.

    Parameters
    ----------
    id : int
        The tag's number (as read by the robot).
    x_m, y_m : float
        World position in metres.
    station : str or None
        Station name when the tag marks a station (an end position with a crossbar).
    """

    id: int
    x_m: float
    y_m: float
    station: str | None = None

    @property
    def position_m(self) -> tuple[float, float]:
        """(x, y) in metres."""
        return (self.x_m, self.y_m)

    @property
    def label(self) -> str:
        """``"Stock 1 (1000)"`` for a station, ``"1001"`` otherwise."""
        return f"{self.station} ({self.id})" if self.station else str(self.id)


@dataclass(frozen=True, eq=False)
class World:
    """A track map with its tags.

    Parameters
    ----------
    name : str
        Name of the world.
    image : (H, W) uint8 array
        Gray map, 0 black (line) to 255 white; row 0 is the top edge.
    frame : GridFrame
        Placement of the image in the world (resolution, origin).
    direction : {"ccw", "cw"}
        Travel sense of the transit loop (world frame, y up).
    tags : tuple of Tag
        Every tag, in file order.
    content_hash : str
        Hex SHA-256 of the image bytes, tags, direction, resolution and origin: two worlds with
        the same hash give the same routes and fields.
    source : Path or None
        The world file, or None for a world built in memory.
    layout : Layout or None
        The vector description the image was rendered from, if any.
    """

    name: str
    image: Image
    frame: GridFrame
    direction: Direction
    tags: tuple[Tag, ...]
    content_hash: str
    source: Path | None = None
    layout: Layout | None = field(default=None, repr=False)

    @property
    def line_mask(self) -> BoolGrid:
        """(H, W) bool array, True on the drawn lines (dark pixels)."""
        from auranav.fields.path_image import line_mask

        return line_mask(self.image)

    @property
    def stations(self) -> tuple[Tag, ...]:
        """The station tags, in file order."""
        return tuple(t for t in self.tags if t.station is not None)

    def tag(self, tag_id: int) -> Tag:
        """Return the tag with id ``tag_id``; InputError if there is none."""
        for t in self.tags:
            if t.id == tag_id:
                return t
        raise InputError(f"world {self.name!r} has no tag {tag_id}")


def make_world(
    name: str,
    image: Image,
    frame: GridFrame,
    direction: str,
    tags: Sequence[Tag],
    *,
    source: Path | None = None,
    layout: Layout | None = None,
) -> World:
    """Validate the parts of a world and return it with its content hash.

    Parameters
    ----------
    name : str
        Name of the world.
    image : (H, W) uint8 array
        Gray map (0 black line, 255 white).
    frame : GridFrame
        Placement; its shape must match the image.
    direction : str
        ``"ccw"`` or ``"cw"``.
    tags : sequence of Tag
        Unique ids, unique station names, every tag on the map.
    source : Path, optional
        The world file.
    layout : Layout, optional
        The vector description the image came from.

    Returns
    -------
    World
    """
    where = str(source) if source else name
    if direction not in ("ccw", "cw"):
        raise InputError(f"{where}: direction must be 'ccw' or 'cw', got {direction!r}")
    image = np.asarray(image)
    if image.ndim != 2 or image.dtype != np.uint8:
        raise InputError(
            f"{where}: map image must be (H, W) uint8, got {image.shape} {image.dtype}"
        )
    if image.shape != frame.shape:
        raise InputError(f"{where}: image shape {image.shape} does not match frame {frame.shape}")
    ids = [t.id for t in tags]
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    if duplicates:
        raise InputError(f"{where}: duplicate tag id(s) {duplicates}")
    names = [normalise_station_name(t.station) for t in tags if t.station is not None]
    dup_names = sorted({n for n in names if names.count(n) > 1})
    if dup_names:
        raise InputError(f"{where}: duplicate station name(s) {dup_names}")
    off = [t for t in tags if not bool(frame.contains(np.array(t.position_m)))]
    if off:
        x1 = frame.origin_m[0] + frame.size_m[0]
        y1 = frame.origin_m[1] + frame.size_m[1]
        t = off[0]
        raise InputError(
            f"{where}: tag {t.id} at ({t.x_m:g}, {t.y_m:g}) m is off the map, which covers "
            f"x {frame.origin_m[0]:g}..{x1:g} m, y {frame.origin_m[1]:g}..{y1:g} m "
            f"(check map resolution and origin)"
        )
    digest = hashlib.sha256()
    digest.update(b"auranav-world/1\n")
    digest.update(f"{image.shape} {frame.resolution_m!r} {frame.origin_m!r} {direction}\n".encode())
    digest.update(np.ascontiguousarray(image).tobytes())
    for t in sorted(tags, key=lambda t: t.id):
        digest.update(f"\n{t.id} {t.x_m!r} {t.y_m!r} {t.station!r}".encode())
    return World(
        name=name,
        image=image,
        frame=frame,
        direction=direction,  # type: ignore[arg-type]
        tags=tuple(tags),
        content_hash=digest.hexdigest(),
        source=source,
        layout=layout,
    )


def read_map_image(path: Path) -> Image:
    """Read a map image as (H, W) uint8 gray, transparent pixels composited on white.

    Parameters
    ----------
    path : Path
        PNG (or any format Pillow reads).

    Returns
    -------
    (H, W) uint8 array
        0 black to 255 white.
    """
    from PIL import Image as PILImage
    from PIL import UnidentifiedImageError

    if not path.is_file():
        raise InputError(f"map image {path} does not exist")
    try:
        with PILImage.open(path) as img:  # reads the header only
            width, height = img.size
            if width * height > MAX_MAP_PIXELS:
                raise InputError(
                    f"map image {path} is {width}x{height} px, more than the "
                    f"{MAX_MAP_PIXELS:,} px a map may have (is the file damaged?)"
                )
            img.load()
            if img.mode in ("RGBA", "LA", "PA") or (img.mode == "P" and "transparency" in img.info):
                rgba = img.convert("RGBA")
                white = PILImage.new("RGBA", rgba.size, (255, 255, 255, 255))
                gray = PILImage.alpha_composite(white, rgba).convert("L")
            elif img.mode in ("I;16", "I;16B", "I"):
                raw = np.asarray(img, dtype=np.float64)
                top = 65535.0 if raw.max() > 255 else 255.0
                return np.clip(np.rint(raw / top * 255.0), 0, 255).astype(np.uint8)
            else:
                gray = img.convert("L")
    except (UnidentifiedImageError, OSError, ValueError, PILImage.DecompressionBombError) as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise InputError(f"map image {path} cannot be read as an image: {first}") from None
    out = np.asarray(gray, dtype=np.uint8)
    if out.ndim != 2 or out.size == 0:
        raise InputError(f"map image {path} is empty")
    return out


@config_model
class TagEntry:
    """A ``tags`` entry of a world file: ``{id, x, y[, station]}`` (metres)."""

    id: Count
    x: Number
    y: Number
    station: Text | None = None


@config_model
class MapEntry:
    """The ``map`` entry of a world file: a picture (``image``) or the scale of a layout."""

    resolution: PositiveFloat
    origin: tuple[Number, Number] = (0.0, 0.0)
    image: Text | None = None
    svg: Text | None = None
    scale: PositiveFloat | None = None


@config_model
class WorldFile:
    """A world file as written (README, "World files"); ``layout`` is read by parse_layout."""

    map: MapEntry
    name: Text | None = None
    layout: Any = None
    direction: Text = "ccw"
    tags: tuple[TagEntry, ...] = ()


def _tags(items: Sequence[TagEntry], where: str) -> list[Tag]:
    out = []
    for item in items:
        station = item.station
        if station is not None and not station.strip():
            raise InputError(
                f"{where}: tag {item.id} station must be a non-empty name, got {station!r}"
            )
        if station is not None and re.fullmatch(r"\d+", station.strip()):
            raise InputError(
                f"{where}: tag {item.id} station name {station!r} must not be a number"
            )
        out.append(Tag(item.id, float(item.x), float(item.y), station.strip() if station else None))
    return out


def world_from_mapping(
    spec: Any, *, source: Path | None = None, base_dir: Path | None = None
) -> World:
    """Build a world from the parsed YAML mapping of a world file.

    Parameters
    ----------
    spec : mapping
        ``{name, map: {image | resolution, origin}, layout?, direction, tags}``.
    source : Path, optional
        The file the mapping came from (for messages and ``World.source``).
    base_dir : Path, optional
        Folder that a relative ``map.image`` is resolved against.

    Returns
    -------
    World
    """
    where = str(source) if source else "world"
    entry: WorldFile = validate(WorldFile, spec, where=where)
    name = entry.name or (source.stem if source else "world")
    map_spec = entry.map
    resolution = map_spec.resolution
    origin_m = (float(map_spec.origin[0]), float(map_spec.origin[1]))
    has_image, has_layout = map_spec.image is not None, entry.layout is not None
    has_svg = map_spec.svg is not None
    if has_image + has_layout + has_svg != 1:
        raise InputError(
            f"{where}: give exactly one of map.image (a picture), map.svg (a vector drawing) "
            "and layout (vectors)"
        )
    if map_spec.scale is not None and not has_svg:
        raise InputError(f"{where}: map.scale (metres per SVG user unit) needs map.svg")
    layout = None
    if map_spec.svg is not None:
        from auranav.world.svg_map import read_svg_map

        svg_path = Path(map_spec.svg)
        if not svg_path.is_absolute():
            svg_path = (base_dir or Path.cwd()) / svg_path
        image = read_svg_map(svg_path, float(resolution), scale_m=map_spec.scale)
        frame = GridFrame(image.shape[0], image.shape[1], float(resolution), origin_m)
    elif map_spec.image is not None:
        image_path = Path(map_spec.image)
        if not image_path.is_absolute():
            image_path = (base_dir or Path.cwd()) / image_path
        image = read_map_image(image_path)
        frame = GridFrame(image.shape[0], image.shape[1], float(resolution), origin_m)
    else:
        layout = parse_layout(entry.layout, source=where)
        frame = layout_frame(layout, float(resolution), origin_m)
        image = render_layout(layout, frame)
    return make_world(
        name,
        image,
        frame,
        entry.direction,
        _tags(entry.tags, where),
        source=source,
        layout=layout,
    )


def load_world(spec: str | os.PathLike[str]) -> World:
    """Load a world from a YAML file or by built-in name (``aal``, ``oval``).

    Parameters
    ----------
    spec : str or path-like
        A world file, or the name of a built-in world.

    Returns
    -------
    World

    Raises
    ------
    UsageError
        Neither a file nor a built-in name (the message lists the built-ins).
    InputError
        The file is malformed (bad YAML, missing image, tags off the map, ...).
    """
    path = Path(spec)
    if path.is_file():
        data = read_yaml(path, "world file")
        return world_from_mapping(data, source=path, base_dir=path.parent)
    name = str(spec).strip().lower()
    if name in BUILTIN_WORLDS:
        text = (
            resources.files("auranav.world").joinpath("layouts", f"{name}.yaml").read_text("utf-8")
        )
        return world_from_mapping(yaml.safe_load(text), source=None)
    if path.suffix.lower() in (".yaml", ".yml") or path.parent != Path("."):
        raise InputError(f"world file {path} does not exist")
    raise UsageError(
        f"unknown world {str(spec)!r}: not a file and not a built-in ({', '.join(BUILTIN_WORLDS)})"
    )


def normalise_station_name(name: str) -> str:
    """Return the comparison form of a station name: lower case, '_' and '-' as spaces."""
    return " ".join(re.sub(r"[_\-\s]+", " ", name).lower().split())


def station_lookup(world: World) -> dict[str, Tag]:
    """Return a map from every accepted spelling key (normalised name, tag id) to its station.

    Parameters
    ----------
    world : World
        The world whose stations are looked up.

    Returns
    -------
    dict of str to Tag
        Keys are :func:`normalise_station_name` forms and decimal tag ids.
    """
    out: dict[str, Tag] = {}
    for tag in world.stations:
        assert tag.station is not None
        out[normalise_station_name(tag.station)] = tag
        out[str(tag.id)] = tag
    return out


def resolve_station(world: World, name_or_id: str | int) -> Tag:
    """Return the station tag named ``name_or_id`` (any case; spaces, '_', '-' alike) or by id.

    Parameters
    ----------
    world : World
        The world to search.
    name_or_id : str or int
        ``"Stock 1"``, ``"stock_1"``, ``"STOCK-1"``, ``1000`` or ``"1000"``.

    Returns
    -------
    Tag
        A station tag.

    Raises
    ------
    UsageError
        Unknown name; the message lists the valid station names and ids.
    """
    key = str(name_or_id).strip()
    key = key if re.fullmatch(r"\d+", key) else normalise_station_name(key)
    found = station_lookup(world).get(key)
    if found is None:
        valid = ", ".join(t.label for t in world.stations) or "none"
        raise UsageError(
            f"unknown station {str(name_or_id)!r} in world {world.name!r}; stations: {valid}"
        )
    return found
