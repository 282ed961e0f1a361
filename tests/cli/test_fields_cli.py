from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from auranav.cli import main
from auranav.fields.example_shapes import draw_example_shape
from auranav.fields.grid_frame import GridFrame


def _save(tmp_path, name: str, image: np.ndarray):
    path = tmp_path / name
    Image.fromarray(image).save(path)
    return path


def _leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_closed_path_writes_npz_and_preview(tmp_path, capsys):
    img = _save(tmp_path, "circle.png", draw_example_shape("circle", size_px=120).image)
    out, preview = tmp_path / "f.npz", tmp_path / "f.png"
    code = main(
        [
            "fields",
            str(img),
            "--resolution",
            "0.0025",
            "--direction",
            "cw",
            "--band",
            "0.03",
            "--toward-profile",
            "constant",
            "--out",
            str(out),
            "--preview",
            str(preview),
        ]
    )
    assert code == 0
    assert "closed path" in capsys.readouterr().out
    data = np.load(out)
    assert data["along"].shape == (120, 120, 2) and data["along"].dtype == np.float32
    assert data["toward"].dtype == np.float32 and data["toward_mask"].dtype == bool
    assert data["along_mask"].any() and data["toward_mask"].any()
    assert float(data["resolution"]) == 0.0025
    np.testing.assert_array_equal(data["origin"], [0.0, 0.0])
    lengths = np.hypot(*data["toward"][data["toward_mask"]].T)
    assert np.allclose(lengths[lengths > 0], 3.75)
    # cw: at the top of the circle the along field points +x
    frame = GridFrame(120, 120, 0.0025)
    r, c = np.rint(frame.to_grid([0.15, 0.15 + 0.35 * 0.3])).astype(int)
    assert data["along"][r, c, 0] > 2.0
    assert Image.open(preview).size[0] > 200
    assert _leftovers(tmp_path) == []


def test_open_path_with_start(tmp_path):
    shape = draw_example_shape("line", size_px=120)
    img = _save(tmp_path, "line.png", shape.image)
    frame = GridFrame(120, 120, 0.01)
    sx, sy = frame.to_world(*shape.centre_px[0])
    out = tmp_path / "line.npz"
    assert (
        main(
            ["fields", str(img), "--resolution", "0.01", "--start", f"{sx},{sy}", "--out", str(out)]
        )
        == 0
    )
    data = np.load(out)
    mid = shape.centre_px[len(shape.centre_px) // 2]
    v = data["along"][int(round(mid[0])), int(round(mid[1]))]
    d = shape.centre_px[-1] - shape.centre_px[0]
    assert v[0] * d[1] - v[1] * d[0] > 0  # from the chosen start towards the other end


def _eight() -> np.ndarray:
    import cv2

    img = np.full((100, 160), 255, np.uint8)
    cv2.circle(img, (55, 50), 30, 0, 3)
    cv2.circle(img, (105, 50), 30, 0, 3)
    return img


@pytest.mark.parametrize(
    ("make_args", "message"),
    [
        (lambda p: [str(p / "missing.png")], "not found"),
        (lambda p: [str(p / "junk.png")], "cannot read"),
        (lambda p: [str(p / "blank.png")], "no line"),
        (lambda p: [str(p / "eight.png"), "--direction", "ccw"], "crosses or branches at pixel"),
        (lambda p: [str(p / "circle.png"), "--start", "0.1,0.1"], "closed"),
        (lambda p: [str(p / "circle.png")], "give a direction"),
        (lambda p: [str(p / "line.png")], "open.*start point"),
    ],
)
def test_bad_input_exits_1_with_one_line_and_no_file(tmp_path, capsys, make_args, message):
    (tmp_path / "junk.png").write_text("this is not a picture")
    _save(tmp_path, "blank.png", np.full((40, 40), 255, np.uint8))
    _save(tmp_path, "eight.png", _eight())
    _save(tmp_path, "circle.png", draw_example_shape("circle", size_px=100).image)
    _save(tmp_path, "line.png", draw_example_shape("line", size_px=100).image)
    out = tmp_path / "out.npz"
    code = main(
        [
            "fields",
            *make_args(tmp_path),
            "--resolution",
            "0.01",
            "--out",
            str(out),
            "--preview",
            str(tmp_path / "out.png"),
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 1
    assert len(err.splitlines()) == 1
    import re

    assert re.search(message, err), err
    assert not out.exists() and not (tmp_path / "out.png").exists()
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize(
    "args",
    [
        ["--band", "-0.1"],
        ["--resolution", "0"],
        ["--start", "nonsense"],
        ["--toward-profile", "cubic"],
        ["--direction", "up"],
    ],
)
def test_usage_errors_exit_2(tmp_path, capsys, args):
    img = _save(tmp_path, "circle.png", draw_example_shape("circle", size_px=100).image)
    base = {"--resolution": "0.01"}
    argv = ["fields", str(img), "--out", str(tmp_path / "o.npz")]
    if "--resolution" not in args:
        argv += ["--resolution", base["--resolution"]]
    with pytest.raises(SystemExit) as info:
        main(argv + args)
    assert info.value.code == 2
    assert "error" in capsys.readouterr().err
    assert not (tmp_path / "o.npz").exists()
