"""``auranav world check --png`` marks a problem where it is (issue 14).

Worlds broken on purpose (the tests' own OpenCV drawing, :mod:`drawn`): a tag far from every
line, a fork whose switch tag is missing, an X crossing and a T crossing. The check fails with
its one-line error, the error carries the place (world frame, metres), and the PNG (the map
pixel for pixel) shows the magenta marker there and nowhere far from it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from drawn import FRAME, TAGS, line, moved, write_world
from PIL import Image

from auranav.cli import main
from auranav.errors import PlacedInputError
from auranav.world.route_graph import build_route_graph
from auranav.world.world import load_world

BROKEN = {
    "tag off the line": ({"tags": moved(30, 0.1, 0.0)}, (2.9, 1.2), "tag 30: 0.10"),
    "fork without a tag": (
        {"tags": [t for t in TAGS if t["id"] != 11]},
        (1.15, 1.8),
        "fork without a switch tag",
    ),
    "X crossing": ({"extra": [line(2.6, 1.0, 3.0, 1.0)]}, (2.8, 1.0), "X crossing"),
    "T crossing": ({"extra": [line(2.2, 0.6, 2.2, 0.25)]}, (2.2, 0.6), "T crossing"),
}


def magenta(path: Path) -> np.ndarray:
    """Return a bool mask of the PNG's marker-coloured pixels."""
    rgb = np.asarray(Image.open(path).convert("RGB")).astype(int)
    return (rgb[..., 0] > 200) & (rgb[..., 1] < 90) & (rgb[..., 2] > 200)


@pytest.mark.parametrize("case", list(BROKEN))
def test_issue_14_world_check_png_marks_the_problem_where_it_is(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    broken, expected_m, label = BROKEN[case]
    world_file = write_world(tmp_path / "world", **broken)
    with pytest.raises(PlacedInputError) as info:
        build_route_graph(load_world(world_file))
    assert np.allclose(info.value.position_m, expected_m, atol=0.03), info.value.position_m
    assert info.value.label.startswith(label), info.value.label
    label = info.value.label

    png = tmp_path / "out" / "check.png"
    assert main(["world", "check", str(world_file), "--png", str(png)]) == 1
    captured = capsys.readouterr()
    assert len(captured.err.strip().splitlines()) == 1  # the one-line error as before
    x, y = info.value.position_m
    assert f"wrote {png} ({label} marked at ({x:.3f}, {y:.3f}) m)" in captured.out
    assert not list(png.parent.glob("*.tmp"))

    marked = magenta(png)
    assert marked.shape == FRAME.shape  # the map, pixel for pixel
    row, col = np.rint(FRAME.to_grid(np.array([x, y]))).astype(int)
    assert marked[row - 2 : row + 3, col - 2 : col + 3].all(), "no marker dot at the place"
    ring = marked[row - 22 : row + 23, col - 22 : col + 23]
    assert ring.sum() > 150, "no ring round the place"
    rows, cols = np.nonzero(marked)
    # nothing magenta but the marker and its label (beside it, towards the map's middle)
    assert rows.min() >= row - 25 and rows.max() <= row + 30, (rows.min(), rows.max(), row)
    if col > FRAME.width / 2:
        assert cols.max() <= col + 25 and cols.min() < col - 60, (cols.min(), cols.max(), col)
    else:
        assert cols.min() >= col - 25 and cols.max() > col + 60, (cols.min(), cols.max(), col)


def test_issue_14_world_check_png_of_a_good_world_marks_nothing(tmp_path: Path) -> None:
    png = tmp_path / "graph.png"
    assert main(["world", "check", str(write_world(tmp_path)), "--png", str(png)]) == 0
    assert not magenta(png).any()
