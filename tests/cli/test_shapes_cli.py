from __future__ import annotations

from PIL import Image

from auranav.cli import main
from auranav.fields.example_shapes import SHAPE_NAMES


def test_shapes_renders_every_example_shape(tmp_path):
    out = tmp_path / "out"
    assert main(["shapes", "--out", str(out)]) == 0
    for name in SHAPE_NAMES:
        for kind in ("fields", "quiver"):
            picture = Image.open(out / f"{kind}_{name}.png")
            assert picture.size[0] > 300
    assert not [p for p in out.iterdir() if p.name.startswith(".")]
