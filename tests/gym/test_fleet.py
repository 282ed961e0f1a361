"""auranav/Fleet-v0: gymnasium's checker, per-robot Dict gains, seeding, fleet rewards."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import auranav.gym  # noqa: F401 (registers the environments)
from auranav.gym.fleet import FleetEnv
from auranav.schemas.ids import SchemaId


@pytest.fixture(scope="module")
def fleet(short_hop, hop_graph):
    return FleetEnv(short_hop, robots=2, time_limit_s=2.0, graph=hop_graph)


def test_check_env_passes(fleet):
    check_env(fleet, skip_render_check=True)


def test_registered_id_with_five_robots_on_the_aal(short_hop, hop_graph):
    env = gymnasium.make("auranav/Fleet-v0", scenario=short_hop, time_limit_s=1.0, graph=hop_graph)
    assert isinstance(env.unwrapped, FleetEnv)
    assert env.unwrapped.robots == ("amiro1", "amiro2", "amiro3", "amiro4", "amiro5")
    obs, _ = env.reset(seed=1)
    assert set(obs) == set(env.unwrapped.robots)
    assert env.observation_space.contains(obs)


def test_per_robot_gains_reach_each_robot(fleet):
    fleet.reset(seed=2)
    fleet.step({"amiro1": np.array([1, 1, 1], np.float32), "amiro2": np.zeros(3, np.float32)})
    controllers = fleet.episode.run.controllers
    assert controllers["amiro1"][SchemaId.MOVE_TO_TARGET].gain == 1.0
    assert controllers["amiro2"][SchemaId.MOVE_TO_TARGET].gain == 0.0


def test_same_seed_same_episode(fleet):
    actions = [{r: np.full(3, 1.0, np.float32) for r in fleet.robots} for _ in range(8)]

    def rollout(seed):
        obs, _ = fleet.reset(seed=seed)
        out, rewards = [obs], []
        for action in actions:
            obs, reward, *_ = fleet.step(action)
            out.append(obs)
            rewards.append(reward)
        return out, rewards

    (a, ra), (b, rb) = rollout(9), rollout(9)
    assert ra == rb
    for x, y in zip(a, b, strict=True):
        for robot in fleet.robots:
            for key in x[robot]:
                np.testing.assert_array_equal(x[robot][key], y[robot][key])


def test_reward_is_the_sum_of_the_robots_and_info_keeps_them(fleet):
    fleet.reset(seed=2)
    for _ in range(10):
        _, reward, _, _, info = fleet.step({r: np.ones(3, np.float32) for r in fleet.robots})
        assert reward == pytest.approx(sum(info["rewards"].values()))
    assert set(info["terms"]) == set(fleet.robots)
    assert all(len(statuses) == 4 for statuses in info["orders"].values())  # a round each


def test_an_action_without_every_robot_is_refused(fleet):
    fleet.reset(seed=1)
    with pytest.raises(ValueError, match=r"missing \['amiro2'\]"):
        fleet.step({"amiro1": np.ones(3, np.float32)})
