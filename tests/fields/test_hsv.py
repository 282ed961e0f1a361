from __future__ import annotations

import numpy as np

from auranav.fields.hsv import BACKGROUND_RGB, colour_wheel, field_to_rgb


def test_hue_is_direction_and_value_is_length():
    v = np.array([[[1, 0], [0, 1], [-1, 0], [0, -1], [0.5, 0], [0, 0]]], np.float32)
    mask = np.array([[True, True, True, True, True, False]])
    rgb = field_to_rgb(v, mask, max_length=1.0)
    assert tuple(rgb[0, 0]) == (255, 0, 0)  # 0 deg: red
    assert rgb[0, 1, 0] < 200 and rgb[0, 1, 1] > 0 and rgb[0, 1, 2] == 0  # 90 deg: yellow-green
    assert tuple(rgb[0, 2]) == (0, 255, 255)  # 180 deg: cyan
    assert rgb[0, 3, 2] > 0 and rgb[0, 3, 1] == 0  # 270 deg: violet
    assert tuple(rgb[0, 4]) == (128, 0, 0)  # half length: half value
    assert tuple(rgb[0, 5]) == BACKGROUND_RGB


def test_colour_wheel_is_red_on_the_right_and_gray_outside():
    w = colour_wheel(65)
    assert w.shape == (65, 65, 3) and w.dtype == np.uint8
    assert tuple(w[32, 64]) == (255, 0, 0)
    assert tuple(w[0, 0]) == BACKGROUND_RGB
