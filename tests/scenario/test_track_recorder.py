"""The tracking log kept for the figures: the same tracks in memory and streamed to disk."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.scenario.track_recorder import CHUNK_SAMPLES, TrackRecorder

NAMES = ("amiro1", "amiro2", "amiro3")


def _fill(recorder: TrackRecorder, samples: int) -> np.ndarray:
    poses = np.random.default_rng(5).normal(size=(samples, len(NAMES), 3))
    for k in range(samples):
        recorder.append(k / 15.0, NAMES, poses[k])
    return poses


@pytest.mark.parametrize("samples", [0, 7, CHUNK_SAMPLES, 2 * CHUNK_SAMPLES + 5])
def test_spilled_tracks_equal_the_tracks_kept_in_memory(tmp_path: Path, samples: int) -> None:
    memory, spilled = TrackRecorder(), TrackRecorder(spill_dir=tmp_path)
    poses = _fill(memory, samples)
    _fill(spilled, samples)
    assert memory.samples == spilled.samples == samples
    if samples == 0:
        assert memory.tracks() == spilled.tracks() == []  # no robot seen yet
        return
    for kept, streamed, i in zip(memory.tracks(2.0), spilled.tracks(2.0), range(3), strict=True):
        assert kept.robot == streamed.robot == NAMES[i]
        np.testing.assert_array_equal(kept.time_s, streamed.time_s)
        np.testing.assert_array_equal(kept.pose, streamed.pose)
        np.testing.assert_array_equal(kept.pose, poses[:, i, :])
        assert kept.time_s[0] == 2.0


def test_spilling_keeps_memory_to_one_chunk(tmp_path: Path) -> None:
    recorder = TrackRecorder(spill_dir=tmp_path)
    _fill(recorder, 3 * CHUNK_SAMPLES + 1)
    assert len(recorder._chunk_times) == 1 and recorder._times == []
    size = (tmp_path / "poses.f64").stat().st_size
    assert size == 3 * CHUNK_SAMPLES * len(NAMES) * 3 * 8


def test_a_missing_spill_folder_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="is not a folder"):
        TrackRecorder(spill_dir=tmp_path / "nowhere")
