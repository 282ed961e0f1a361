import numpy as np
import pytest
from PIL import Image

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.viz.video import RobotFrame, RunVideo


def _map():
    img = np.full((200, 300), 255, np.uint8)
    img[100:104, 20:280] = 0
    return img, GridFrame(200, 300, 0.005, (0.0, 0.0))


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_video_is_written_and_readable(tmp_path, suffix):
    img, frame = _map()
    path = tmp_path / f"run{suffix}"
    with RunVideo(path, img, frame, fps=10, width_px=160) as video:
        for k in range(6):
            robot = RobotFrame(
                "amiro1", 0.2 + 0.1 * k, 0.49, 0.0, [("move_to_target", 0.1, 0.0)], "go"
            )
            video.add_frame(0.1 * k, [robot])
    assert path.is_file() and not list(tmp_path.glob("*.part*"))
    if suffix == ".gif":
        with Image.open(path) as gif:
            assert gif.n_frames == 6
            assert gif.size == video.size_px
            gif.seek(3)
            rgb = np.asarray(gif.convert("RGB"))
        col, row = video.to_px(0.5, 0.49)
        assert rgb[row, col].tolist() != [255, 255, 255]  # the robot is drawn there
    else:
        import cv2

        cap = cv2.VideoCapture(str(path))
        n = 0
        while cap.read()[0]:
            n += 1
        assert n == 6


def test_bad_video_inputs_fail_clearly_and_leave_no_file(tmp_path):
    img, frame = _map()
    with pytest.raises(InputError, match="GIF or MP4"):
        RunVideo(tmp_path / "x.avi", img, frame)
    with pytest.raises(InputError, match="does not exist"):
        RunVideo(tmp_path / "no" / "x.gif", img, frame)
    with pytest.raises(RuntimeError):
        with RunVideo(tmp_path / "x.gif", img, frame) as video:
            video.add_frame(0.0, [])
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []
