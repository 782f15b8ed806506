"""The single env: Gymnasium's checker, the Rust experts from Python, rewards, limits."""

import json

import gadrl
import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from conftest import FETCH

TASKS = [t["name"] for t in gadrl.tasks()]


def test_every_rapier_and_physics_free_task_is_registered():
    names = set(TASKS)
    for t in FETCH + ["rapier.door_reach", "rapier.door_open", "point_reach", "aubo_reach"]:
        assert t in names
    assert not any(n.startswith("mujoco.") for n in names)
    assert gadrl.gym_id("rapier.fetch_pick_and_place") == "gadrl/FetchPickAndPlace-v0"
    ids = [t["gym_id"] for t in gadrl.tasks()]
    assert len(set(ids)) == len(ids)
    assert all(i in gymnasium.registry for i in ids)


@pytest.mark.parametrize("task", TASKS)
def test_gymnasium_env_checker_passes(task):
    t = next(t for t in gadrl.tasks() if t["name"] == task)
    env = gymnasium.make(t["gym_id"])
    assert env.spec.max_episode_steps == t["max_episode_steps"]
    check_env(env.unwrapped, skip_render_check=False)
    if t["renders"]:
        check_env(gymnasium.make(t["gym_id"], render_mode="rgb_array").unwrapped)


def test_goal_env_interface_of_fetch_push():
    env = gadrl.make("rapier.fetch_push")
    assert isinstance(env.observation_space, gymnasium.spaces.Dict)
    assert set(env.observation_space.spaces) == {"observation", "achieved_goal", "desired_goal"}
    assert env.observation_space["observation"].shape == (25,)
    assert env.observation_space["observation"].dtype == np.float64
    assert env.action_space == gymnasium.spaces.Box(-1, 1, (4,), np.float32)
    obs, info = env.reset(seed=3)
    assert all(v.dtype == np.float64 for v in obs.values())
    _, reward, terminated, truncated, info = env.step(np.zeros(4))
    assert reward in (0.0, -1.0) and not terminated and not truncated
    assert info["is_success"] in (0.0, 1.0)


def test_render_draws_the_world_and_marks_success():
    env = gadrl.make("rapier.fetch_reach", render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    img = env.render()
    assert img.shape == (260, 900, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 10
    act = gadrl.expert("rapier.fetch_reach")
    for _ in range(50):
        obs, _, _, _, info = env.step(act(obs))
        if info["is_success"]:
            break
    assert info["is_success"] == 1.0
    # The status bar along the top turns green on success.
    assert not np.array_equal(env.render()[2, 100], img[2, 100])
    assert gadrl.make("rapier.fetch_reach").render() is None
    with pytest.raises(ValueError, match="render_mode"):
        gadrl.make("point_reach", render_mode="rgb_array")


def test_truncates_at_the_task_limit_and_then_needs_a_reset():
    env = gadrl.make("rapier.fetch_reach")
    env.reset(seed=1)
    flags = [env.step(np.zeros(4))[3] for _ in range(50)]
    assert flags == [False] * 49 + [True]
    with pytest.raises(gadrl.ResetNeeded):
        env.step(np.zeros(4))


def test_the_same_seed_gives_the_same_episode_and_another_seed_another():
    env = gadrl.make("rapier.fetch_push")
    acts = np.random.default_rng(0).uniform(-1, 1, (20, 4))

    def episode(seed):
        o, _ = env.reset(seed=seed)
        out = [o["observation"].copy()]
        out += [env.step(a)[0]["observation"].copy() for a in acts]
        return np.array(out)

    a = episode(5)
    assert np.array_equal(a, episode(5))
    assert not np.array_equal(a, episode(6))
    assert np.array_equal(a, episode(5))


def rust_expert_runs(task, seeds, tmp_path):
    gadrl._gadrl.run_cli(
        [
            "golden", "record", "--task", task, "--actions", "expert",
            "--seeds", ",".join(map(str, seeds)), "--steps", "50", "--out", str(tmp_path),
        ]
    )
    return json.loads((tmp_path / f"{task}.expert.json").read_text())["runs"]


@pytest.mark.parametrize("task", FETCH + ["rapier.door_open", "aubo_reach_random"])
def test_the_expert_from_python_is_the_expert_from_rust_bit_for_bit(task, tmp_path):
    seeds = list(range(10))
    runs = rust_expert_runs(task, seeds, tmp_path)
    env = gadrl.make(task)
    act = gadrl.expert(task)
    python_successes = rust_successes = 0
    for run in runs:
        obs, _ = env.reset(seed=run["seed"])
        for k in ("observation", "achieved_goal", "desired_goal"):
            assert np.array_equal(obs[k], np.array(run["reset"][k])), (run["seed"], k)
        success = False
        for step, (recorded_action, recorded) in enumerate(zip(run["actions"], run["steps"])):
            action = act(obs)
            assert np.array_equal(action, np.array(recorded_action, dtype=np.float32))
            obs, reward, _, truncated, info = env.step(action)
            for k in ("observation", "achieved_goal", "desired_goal"):
                assert np.array_equal(obs[k], np.array(recorded[k])), (run["seed"], step, k)
            assert reward == recorded["reward"]
            assert bool(info["is_success"]) == recorded["is_success"]
            success = bool(info["is_success"])
            if truncated:
                break
        python_successes += success
        rust_successes += run["steps"][-1]["is_success"]
    assert python_successes == rust_successes
    if task.startswith("rapier.fetch_") and task != "rapier.fetch_slide":
        assert python_successes >= 8, python_successes


@pytest.mark.parametrize("task,fields", [("rapier.fetch_push", {}), ("rapier.fetch_reach", {"reward": "dense"}), ("aubo_reach_random", {})])
def test_compute_reward_on_batches_equals_the_rewards_of_the_steps(task, fields):
    env = gadrl.make(task, **fields)
    rng = np.random.default_rng(1)
    achieved, desired, rewards = [], [], []
    obs, _ = env.reset(seed=2)
    for _ in range(3 * env.task_spec["max_episode_steps"]):
        obs, reward, _, truncated, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        achieved.append(obs["achieved_goal"])
        desired.append(obs["desired_goal"])
        rewards.append(reward)
        if truncated:
            obs, _ = env.reset()
    a, d, r = np.array(achieved), np.array(desired), np.array(rewards)
    assert len(set(r)) > 1, "a batch of one reward tests nothing"
    assert np.array_equal(env.compute_reward(a, d, None), r)
    assert np.array_equal(env.compute_reward(a.reshape(3, -1, a.shape[1]), d.reshape(3, -1, a.shape[1]), {}), r.reshape(3, -1))
    assert env.compute_reward(a[0], d[0], {}) == r[0]
    # HER relabels with the achieved goal itself: success.
    assert np.all(env.compute_reward(a, a, None) == 0.0) or fields.get("reward") == "dense"
