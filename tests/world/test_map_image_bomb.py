"""Issue 12: a PNG whose header claims a huge size is refused before any pixel is allocated."""

from __future__ import annotations

import struct
import tracemalloc
import zlib
from pathlib import Path

import pytest
import yaml

from auranav.errors import InputError
from auranav.world.world import MAX_MAP_PIXELS, load_world, read_map_image


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def header_only_png(width: int, height: int, rows: int = 1) -> bytes:
    """A PNG with a valid IHDR claiming width x height px (8-bit gray), ``rows`` rows of data."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    idat = zlib.compress((b"\x00" + b"\x80" * min(width, 64)) * rows)
    return (
        b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr) + _chunk(b"IDAT", idat) + _chunk(b"IEND", b"")
    )


@pytest.mark.parametrize("side", [100_000, 9_000])  # beyond Pillow's own bomb limit, and ours
def test_issue_12_png_header_bomb_is_refused_before_allocation(tmp_path: Path, side: int):
    assert side * side > MAX_MAP_PIXELS
    png = tmp_path / "bomb.png"
    png.write_bytes(header_only_png(side, side))
    tracemalloc.start()
    try:
        with pytest.raises(InputError, match="bomb.png") as info:
            read_map_image(png)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 20_000_000, f"{peak} bytes allocated before the refusal"
    assert "\n" not in str(info.value)
    world = tmp_path / "w.yaml"
    world.write_text(yaml.safe_dump({"map": {"image": "bomb.png", "resolution": 0.0025}}))
    with pytest.raises(InputError, match=rf"{side}x{side} px|exceeds limit"):
        load_world(world)


def test_a_small_png_with_the_same_builder_loads(tmp_path: Path):
    png = tmp_path / "small.png"
    png.write_bytes(header_only_png(8, 8, rows=8))
    image = read_map_image(png)
    assert image.shape == (8, 8) and int(image[0, 0]) == 0x80
