"""auranav/FollowLine-v0: gymnasium's checker, seeding, gains and drive actions, real stack."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import auranav.gym  # noqa: F401 (registers the environments)
from auranav.errors import InputError
from auranav.gym.follow_line import FollowLineEnv
from auranav.gym.stack_episode import LEARNER_SENDER
from auranav.scenario.runner import FleetRun
from auranav.schemas.ids import SchemaId


@pytest.fixture(scope="module")
def env(short_hop, hop_graph):
    return FollowLineEnv(short_hop, time_limit_s=3.0, graph=hop_graph)


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        out.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return out, rewards


def test_registered_ids_make_the_environments(short_hop, hop_graph):
    env = gymnasium.make(
        "auranav/FollowLine-v0", scenario=short_hop, time_limit_s=1.0, graph=hop_graph
    )
    assert isinstance(env.unwrapped, FollowLineEnv)
    assert env.unwrapped.spec.id == "auranav/FollowLine-v0"


def test_check_env_passes(env):
    check_env(env, skip_render_check=True)


def test_check_env_passes_in_drive_mode(short_hop, hop_graph):
    drive = FollowLineEnv(short_hop, action="drive", time_limit_s=1.0, graph=hop_graph)
    check_env(drive, skip_render_check=True)


def test_same_seed_same_episode_other_seed_other_episode(env):
    actions = np.random.default_rng(4).uniform(0.5, 1.5, (15, 3)).astype(np.float32)
    first, r1 = rollout(env, 11, actions)
    second, r2 = rollout(env, 11, actions)
    assert len(first) == len(second) == 16
    for a, b in zip(first, second, strict=True):
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])
    assert r1 == r2
    other, _ = rollout(env, 12, actions)
    assert any(not np.array_equal(a["pose"], b["pose"]) for a, b in zip(first, other, strict=True))


def test_observation_reads_the_stack(env):
    obs, info = env.reset(seed=3)
    assert info["seed"] == 3 and math.isclose(info["time_s"], 0.1)
    assert obs["floor"].min() < 10000 < obs["floor"].max()  # on the line: black and white
    assert np.linalg.norm(obs["along"]) == pytest.approx(2.5, rel=0.05)  # the along field
    start = env.scenario.robots[0]
    assert np.hypot(obs["pose"][0] - start.x_m, obs["pose"][1] - start.y_m) < 0.01
    progress_m = 0.0
    for _ in range(20):
        obs, _, _, _, info = env.step(np.ones(3, np.float32))
        progress_m += info["terms"]["amiro1"]["progress_m"]
    assert progress_m == pytest.approx(0.16, abs=0.05)  # about 0.1 m/s once under way
    assert obs["progress"][0] > 0.2


def test_gains_go_to_the_schemas_on_the_feedback_topic(env):
    env.reset(seed=3)
    env.step(np.array([1.0, 0.0, 0.5], np.float32))
    controller = env.episode.run.controllers["amiro1"]
    assert controller[SchemaId.MOVE_TO_TARGET].gain == 1.0
    assert controller[SchemaId.STAY_ON_PATH].gain == 0.0
    assert controller[SchemaId.AVOID_OBSTACLE].gain == 0.5
    assert controller[SchemaId.STAY_ON_PATH]._gain.factors[LEARNER_SENDER] == 0.0


def test_zero_gains_stop_the_robot(env):
    env.reset(seed=3)
    sim = env.episode.run.rig.sim
    for _ in range(5):  # let the motors' lag run out
        env.step(np.zeros(3, np.float32))
    stopped = sim.true_pose[0, :2]
    for _ in range(10):
        env.step(np.zeros(3, np.float32))
    assert np.linalg.norm(sim.true_pose[0, :2] - stopped) < 1e-3
    for _ in range(10):
        env.step(np.ones(3, np.float32))
    assert np.linalg.norm(sim.true_pose[0, :2] - stopped) > 0.03  # and they start it again


def test_drive_mode_replaces_move_robot(short_hop, hop_graph):
    env = FollowLineEnv(short_hop, action="drive", time_limit_s=5.0, graph=hop_graph)
    env.reset(seed=3)
    start = env.episode.run.rig.sim.true_pose[0].copy()
    for _ in range(20):  # 2 s at 0.05 m/s straight on
        env.step(np.array([0.05, 0.0], np.float32))
    end = env.episode.run.rig.sim.true_pose[0]
    assert np.linalg.norm(end[:2] - start[:2]) == pytest.approx(0.1, abs=0.015)
    assert abs(end[2] - start[2]) < 0.05
    names = {job.name for job in env.episode.run.rig.executor.jobs}
    assert "amiro1/move_robot" not in names and "amiro1/learner_drive" in names


def test_bad_actions_are_refused_with_a_clear_message(env):
    env.reset(seed=1)
    with pytest.raises(InputError, match=r"FollowLine gains action must be \(3,\) finite"):
        env.step(np.ones(2, np.float32))
    with pytest.raises(InputError, match="finite"):
        env.step(np.array([1.0, np.nan, 1.0]))


def test_truncated_at_the_time_limit_and_then_reset_is_needed(env):
    env.reset(seed=2)
    truncated = False
    steps = 0
    while not truncated:
        _, _, terminated, truncated, info = env.step(np.ones(3, np.float32))
        steps += 1
        assert not terminated
    assert steps == 29  # 0.1 s at reset, then 29 steps to 3.0 s
    assert info["summary"]["orders"][0]["status"] == "failed"  # cut by the episode's limit
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.ones(3, np.float32))


def test_one_robot_only(short_hop):
    from dataclasses import replace

    from auranav.sim.robot_spec import RobotSpec

    two = replace(
        short_hop,
        sim=replace(short_hop.sim, robots=(*short_hop.robots, RobotSpec("amiro2", 2.0, 1.9647, 0))),
    )
    with pytest.raises(InputError, match="one robot"):
        FollowLineEnv(two)


@pytest.mark.slow
def test_unit_gains_drive_exactly_as_auranav_run(short_hop, hop_graph):
    """The env is the real stack: gains of 1 give the run `auranav run` gives, order for order."""
    env = FollowLineEnv(short_hop, graph=hop_graph)
    env.reset(seed=5)
    terminated = truncated = False
    total = progress_m = xte_mm_s = 0.0
    succeeded = 0
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(np.ones(3, np.float32))
        total += reward
        terms = info["terms"]["amiro1"]
        progress_m += terms["progress_m"]
        xte_mm_s += terms["xte_mm"] * 0.1
        succeeded += terms["succeeded"]
    assert terminated
    from dataclasses import replace

    seeded = replace(short_hop, sim=replace(short_hop.sim, seed=5))
    reference = FleetRun(seeded, graph=hop_graph).run()
    mine = info["summary"]["orders"]
    theirs = reference.to_json()["orders"]
    assert [o["status"] for o in mine] == [o["status"] for o in theirs] == ["succeeded"]
    assert mine[0]["mean_xte_mm"] == pytest.approx(theirs[0]["mean_xte_mm"], abs=1e-3)
    assert mine[0]["duration_s"] == pytest.approx(theirs[0]["duration_s"], abs=0.02)
    assert succeeded == 1  # the order's bonus, once
    assert progress_m > 2.0  # most of the route's legs (each counted from the switch onto it)
    assert total == pytest.approx(10.0 * progress_m - xte_mm_s + 10.0)
