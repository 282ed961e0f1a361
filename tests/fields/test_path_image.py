from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from auranav.errors import InputError
from auranav.fields.path_image import line_mask, read_path_image


def test_gray_rgb_rgba_and_palette_images_give_the_same_mask(tmp_path):
    gray = np.full((20, 30), 255, np.uint8)
    gray[8:12, 3:27] = 0
    gray[7, 3:27] = 140  # anti-aliased rim, lighter than half
    gray[12, 3:27] = 100  # darker than half
    expected = gray < 128
    rgb = np.repeat(gray[..., None], 3, axis=2)
    rgba = np.dstack([np.zeros_like(rgb), 255 - gray])  # black ink, coverage in alpha
    for k, array in enumerate((gray, rgb, rgba)):
        Image.fromarray(array).save(tmp_path / f"p{k}.png")
        assert (line_mask(read_path_image(tmp_path / f"p{k}.png")) == expected).all()
    Image.fromarray(gray).convert("P").save(tmp_path / "pal.png")
    assert (line_mask(read_path_image(tmp_path / "pal.png")) == expected).all()


def test_bad_files_are_named(tmp_path):
    with pytest.raises(InputError, match="not found: .*missing.png"):
        read_path_image(tmp_path / "missing.png")
    (tmp_path / "text.png").write_text("not an image")
    with pytest.raises(InputError, match="cannot read .*text.png as an image"):
        read_path_image(tmp_path / "text.png")
    with pytest.raises(InputError, match="not a file"):
        read_path_image(tmp_path)


def test_bad_arrays_are_refused():
    with pytest.raises(InputError, match=r"must have shape .*got \(2, 2, 2\)"):
        line_mask(np.zeros((2, 2, 2), np.uint8))
    with pytest.raises(InputError, match="threshold"):
        line_mask(np.zeros((2, 2), np.uint8), threshold=1.5)
