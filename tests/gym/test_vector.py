"""Several copies at once with gymnasium's vector API (make_vec, synchronous)."""

from __future__ import annotations

import gymnasium
import numpy as np

import auranav.gym  # noqa: F401 (registers the environments)
from auranav.gym.follow_line import FollowLineEnv


def test_follow_line_copies_step_together_and_each_is_its_own_episode(short_hop, hop_graph):
    envs = gymnasium.make_vec(
        "auranav/FollowLine-v0",
        num_envs=2,
        vectorization_mode="sync",
        scenario=short_hop,
        time_limit_s=1.0,
        graph=hop_graph,
    )
    obs, infos = envs.reset(seed=[4, 5])
    assert obs["ring"].shape == (2, 8) and obs["pose"].shape == (2, 3)
    assert list(infos["seed"]) == [4, 5]
    actions = np.ones((2, 3), np.float32)
    for _ in range(5):
        obs, rewards, terminated, truncated, _ = envs.step(actions)
    assert rewards.shape == (2,) and not terminated.any()
    single = FollowLineEnv(short_hop, time_limit_s=1.0, graph=hop_graph)
    alone, _ = single.reset(seed=5)
    for _ in range(5):
        alone, *_ = single.step(np.ones(3, np.float32))
    np.testing.assert_array_equal(obs["pose"][1], alone["pose"])  # copy 1 ran seed 5 alone
    assert not np.array_equal(obs["pose"][0], obs["pose"][1])
    envs.close()


def test_fleet_copies_take_batched_dict_actions(short_hop, hop_graph):
    envs = gymnasium.make_vec(
        "auranav/Fleet-v0",
        num_envs=2,
        vectorization_mode="sync",
        scenario=short_hop,
        robots=2,
        time_limit_s=1.0,
        graph=hop_graph,
    )
    obs, _ = envs.reset(seed=1)
    assert obs["amiro2"]["floor"].shape == (2, 4)
    action = {r: np.ones((2, 3), np.float32) for r in ("amiro1", "amiro2")}
    _, rewards, *_ = envs.step(action)
    assert rewards.shape == (2,)
    envs.close()
