from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import yaml

from auranav.fields.grid_frame import GridFrame
from auranav.world.layout import Arc, Crossbar, Layout, Line
from auranav.world.render import layout_frame, render_layout
from auranav.world.world import World, read_map_image


def test_stroke_has_the_line_width_and_round_number_of_pixels() -> None:
    layout = Layout((1.0, 1.0), 0.02, (Line((0.2, 0.5), (0.8, 0.5)),))
    frame = layout_frame(layout, 0.0025)
    image = render_layout(layout, frame)
    column = image[:, 200] < 128
    assert column.sum() == 8  # 2 cm at 2.5 mm/px
    rows = np.flatnonzero(column)
    centre = frame.to_world(rows.mean(), 200)[1]
    assert abs(centre - 0.5) < 1e-9


def test_arc_and_crossbar_geometry() -> None:
    layout = Layout(
        (1.0, 1.0), 0.02, (Arc((0.5, 0.5), (0.3, 0.3), 0, 90), Crossbar((0.2, 0.2), 0.15, 0.0))
    )
    frame = GridFrame(400, 400, 0.0025)
    image = render_layout(layout, frame)
    rows, cols = np.nonzero(image < 128)
    xy = frame.to_world(rows, cols)
    r = np.hypot(xy[:, 0] - 0.5, xy[:, 1] - 0.5)
    on_arc = (xy[:, 0] > 0.45) & (xy[:, 1] > 0.45)
    assert np.all(np.abs(r[on_arc] - 0.3) <= 0.01 + 0.0025)
    bar = ~on_arc
    assert abs((xy[bar, 0].max() - xy[bar, 0].min()) - (0.15 - 0.0025)) < 0.0026  # square ends


def _official_lines(aal_data: Path) -> np.ndarray:
    mask = read_map_image(aal_data / "aal" / "assembly_line.png") < 128
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), 8)
    keep = np.zeros(count, bool)
    h, w = mask.shape
    for i in range(1, count):
        x, y, bw, bh, area = stats[i]
        keep[i] = x > 0 and y > 0 and x + bw < w and y + bh < h and area > 5000  # no labels
    return keep[labels]


def _within(a: np.ndarray, b: np.ndarray, px: float) -> float:
    dist = cv2.distanceTransform((~b).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return float((dist[a] <= px).mean())


def test_builtin_aal_reproduces_the_official_map(aal_data: Path, aal_world: World) -> None:
    official = _official_lines(aal_data)
    ours = aal_world.image < 128
    assert official.shape == ours.shape == (2000, 2000)
    assert _within(official, ours, 2.0) >= 0.98
    assert _within(ours, official, 2.0) >= 0.98


def test_builtin_aal_tags_match_the_official_table_and_lie_on_the_line(
    aal_data: Path, aal_world: World
) -> None:
    table = yaml.safe_load(
        (aal_data / "amiro_robot/yaml/rfid_assembly_line_project.yaml").read_text()
    )
    official = {int(v[3]): (float(v[0]), float(v[1])) for v in table.values()}
    assert sorted(official) == sorted(t.id for t in aal_world.tags)
    assert aal_world.layout is not None
    centre = np.concatenate(aal_world.layout.polylines(step_m=0.0005))
    for tag in aal_world.tags:
        assert math.dist(tag.position_m, official[tag.id]) <= 0.01, tag
        assert np.min(np.hypot(*(centre - tag.position_m).T)) <= 0.005, tag
