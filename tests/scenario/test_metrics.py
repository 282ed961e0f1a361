import math

import numpy as np
import pytest

from auranav.scenario.metrics import (
    LegInterval,
    LoopCoordinate,
    Track,
    cross_track,
    min_separation_m,
    overtakes,
    polyline_distance,
    queue_waits,
)


def test_polyline_distance_matches_brute_force():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 2 * np.pi, 200)
    line = np.stack([np.cos(t), 0.5 * np.sin(t)], axis=1)
    pts = rng.uniform(-1.5, 1.5, (300, 2))
    a, b = line[:-1], line[1:]
    ab = b - a
    tt = np.clip(
        np.einsum("nkj,kj->nk", pts[:, None] - a, ab) / np.einsum("kj,kj->k", ab, ab), 0, 1
    )
    brute = np.linalg.norm(pts[:, None] - (a + tt[..., None] * ab), axis=2).min(axis=1)
    assert polyline_distance(pts, line) == pytest.approx(brute, abs=1e-9)


def test_cross_track_is_time_weighted_over_moving_samples():
    times = np.arange(0.0, 10.0, 0.1)
    x = np.where(times < 5, 0.1 * times, 0.5)  # stands still from t = 5 s
    y = np.where(times < 5, 0.002, 0.05)  # 2 mm off while moving, 50 mm off while standing
    track = Track("r", times, np.stack([x, y, np.zeros_like(x)], axis=1))
    leg = LegInterval("r", 0.0, 100.0, np.array([[-1.0, 0.0], [2.0, 0.0]]))
    stats = cross_track(track, [leg]).stats()
    assert stats.mean_mm == pytest.approx(2.0, abs=1e-6)
    assert stats.max_mm == pytest.approx(2.0, abs=1e-6)
    assert stats.moving_s == pytest.approx(5.0, abs=0.11)


def test_cross_track_weighs_each_sample_by_the_time_to_the_next():
    # 1 s of dense samples (every 10 ms) 1 mm off, then 4 s of sparse ones (every 0.5 s) 3 mm
    # off, always moving: time-weighted (1 s x 1 mm + 4 s x 3 mm) / 5 s = 2.6 mm; an unweighted
    # mean over the 100 + 8 samples would be (100 x 1 + 8 x 3) / 108 = 1.15 mm
    times = np.concatenate([np.arange(0.0, 1.0, 0.01), np.arange(1.0, 5.01, 0.5)])
    x = 0.1 * times
    y = np.where(times < 1.0 - 1e-9, 0.001, 0.003)
    track = Track("r", times, np.stack([x, y, np.zeros_like(x)], axis=1))
    leg = LegInterval("r", 0.0, 100.0, np.array([[-1.0, 0.0], [2.0, 0.0]]))
    stats = cross_track(track, [leg]).stats()
    assert stats.mean_mm == pytest.approx(2.6, abs=1e-6)
    assert stats.max_mm == pytest.approx(3.0, abs=1e-6)
    assert stats.moving_s == pytest.approx(5.0, abs=1e-9)


def test_separation_queue_and_overtake():
    times = np.arange(0.0, 20.0, 0.1)
    loop = np.array([[x, 0.0] for x in np.linspace(0, 4, 81)] + [[4, 1.0], [0, 1.0]])
    # b stands at x = 2 (a queue for 5 s behind nothing), a drives past it at y = 0.12
    a = np.stack([0.5 + 0.15 * times, np.full_like(times, 0.12), np.zeros_like(times)], axis=1)
    b = np.stack([np.full_like(times, 2.0), np.zeros_like(times), np.zeros_like(times)], axis=1)
    tracks = [Track("a", times, a), Track("b", times, b)]
    assert min_separation_m(tracks) == pytest.approx(0.12, abs=1e-6)
    passes = overtakes(tracks, LoopCoordinate(loop))
    assert [(p, q) for p, q, _ in passes] == [("a", "b")]
    assert passes[0][2] == pytest.approx(10.0, abs=0.15)
    # c waits behind b (0.15 m ahead, in its front cone) for the whole run
    c = np.stack([np.full_like(times, 1.85), np.zeros_like(times), np.zeros_like(times)], axis=1)
    waits = queue_waits([Track("b", times, b), Track("c", times, c)], {"c": [(0.0, 20.0)]})
    assert [w[0] for w in waits] == ["c"]
    assert waits[0][2] - waits[0][1] > 19.0
    assert queue_waits([Track("b", times, b), Track("c", times, c)], {}) == []
    assert math.isinf(min_separation_m(tracks[:1]))
