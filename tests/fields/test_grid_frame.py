import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame


def test_pixel_centres_follow_the_map_server_convention() -> None:
    frame = GridFrame(4, 3, 0.5, (1.0, 2.0))
    xy = frame.to_world(0, 0)
    assert xy == pytest.approx([1.25, 3.75])
    assert frame.to_world(3, 2) == pytest.approx([2.25, 2.25])


def test_round_trip_and_contains() -> None:
    frame = GridFrame(20, 30, 0.01, (-0.1, 0.3))
    rng = np.random.default_rng(0)
    rc = rng.uniform(0, 19, size=(50, 2))
    back = frame.to_grid(frame.to_world(rc[:, 0], rc[:, 1]))
    assert np.allclose(back, rc)
    assert frame.contains([[0.0, 0.35]]).tolist() == [True]
    assert frame.contains([[-0.2, 0.35], [0.0, 0.51]]).tolist() == [False, False]


def test_sub_frame_keeps_world_positions() -> None:
    frame = GridFrame(10, 10, 0.1)
    sub = frame.sub_frame(2, 3, 4, 5)
    assert sub.to_world(0, 0) == pytest.approx(frame.to_world(2, 3))
    assert sub.to_world(3, 4) == pytest.approx(frame.to_world(5, 7))


def test_bad_resolution_is_named() -> None:
    with pytest.raises(InputError, match="resolution must be a positive"):
        GridFrame(3, 3, 0.0)
