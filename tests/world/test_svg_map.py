"""SVG maps: the official AAL drawing rendered with resvg matches the official PNG map.

Both maps' network pixels (the largest stroke component away from the border: frame and
labels left out) lie within 2 px of the other's for at least 98 % of them, both ways.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from auranav.errors import InputError
from auranav.world.svg_map import read_svg_map, svg_size_m
from auranav.world.world import load_world, read_map_image

SVG = Path("amiro_robot/models/assembly_line_project/materials/assembly_line.svg")


def _network(image: np.ndarray) -> np.ndarray:
    mask = (image < 128).astype(np.uint8)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    h, w = mask.shape
    best, size = 0, 0
    for i in range(1, count):
        x, y, bw, bh, area = stats[i]
        if x > 0 and y > 0 and x + bw < w and y + bh < h and area > size:
            best, size = i, int(area)
    return labels == best


def _share_within(a: np.ndarray, b: np.ndarray, px: float) -> float:
    dist = cv2.distanceTransform((~b).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return float((dist[a] <= px).mean())


def test_the_official_aal_svg_matches_its_png(aal_data: Path) -> None:
    svg = read_svg_map(aal_data / SVG, 0.0025, scale_m=0.0025)
    png = read_map_image(aal_data / "aal" / "assembly_line.png")
    assert svg.shape == png.shape == (2000, 2000)
    a, b = _network(svg), _network(png)
    assert a.sum() > 50_000 and b.sum() > 50_000
    assert _share_within(a, b, 2.0) >= 0.98
    assert _share_within(b, a, 2.0) >= 0.98


def test_a_world_file_with_an_svg_map_checks(tmp_path: Path) -> None:
    svg = tmp_path / "track.svg"
    # a 2 m x 1.5 m document (mm units): a stadium loop, 20 mm stroke
    svg.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" width="2000mm" height="1500mm" '
        'viewBox="0 0 2000 1500"><path d="M 600 400 L 1400 400 A 350 350 0 0 1 1400 1100 '
        'L 600 1100 A 350 350 0 0 1 600 400 Z" stroke="#000" stroke-width="20" fill="none"/>'
        "</svg>"
    )
    assert svg_size_m(svg.read_text(), scale_m=None, where="x") == pytest.approx((2.0, 1.5))
    spec = {"name": "s", "map": {"svg": "track.svg", "resolution": 0.005}, "tags": []}
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(spec))
    world = load_world(tmp_path / "w.yaml")
    assert world.image.shape == (300, 400)
    row = world.frame.to_grid(np.array([[1.0, 0.4]]))[0]  # the bottom straight, y 0.4 m
    assert world.image[int(round(row[0])), int(round(row[1]))] < 64


def test_svg_errors_are_one_line(tmp_path: Path) -> None:
    svg = tmp_path / "t.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100%" height="100%"/>')
    with pytest.raises(InputError, match="give map.scale"):
        read_svg_map(svg, 0.005)
    with pytest.raises(InputError, match="does not exist"):
        read_svg_map(tmp_path / "none.svg", 0.005)
