"""make_vec: the same numbers as a Python loop over single envs, autoreset included."""

import gadrl
import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode


def loop_over_single_envs(task, n, seed, actions):
    """What Gymnasium 1.x's next-step autoreset means, one env at a time."""
    envs = [gadrl.make(task) for _ in range(n)]
    obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(envs)]
    ended = [False] * n
    out = [[dict(o) for o in obs]]
    steps = []
    for a in actions:
        rows = []
        for i, e in enumerate(envs):
            if ended[i]:
                o, _ = e.reset()
                rows.append((o, 0.0, False, False, False, True))
                ended[i] = False
            else:
                o, r, te, tr, info = e.step(a[i])
                rows.append((o, r, te, tr, bool(info["is_success"]), False))
                ended[i] = te or tr
        steps.append(rows)
    return out, steps


@pytest.mark.parametrize("task,threads", [("rapier.fetch_push", None), ("rapier.fetch_reach", 1), ("aubo_reach_random", 3)])
def test_make_vec_equals_a_loop_over_single_envs_autoreset_included(task, threads):
    n, seed = 3, 11
    venv = gadrl.make_vec(task, n, threads=threads)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    T = venv.task_spec["max_episode_steps"]
    actions = np.random.default_rng(0).uniform(-1, 1, (2 * T + 5, n, venv.single_action_space.shape[0]))
    first, steps = loop_over_single_envs(task, n, seed, actions)
    obs, _ = venv.reset(seed=seed)
    for k in obs:
        assert np.array_equal(obs[k], np.stack([o[k] for o in first[0]]))
    resets = 0
    for a, rows in zip(actions, steps):
        obs, rewards, terminated, truncated, infos = venv.step(a)
        for k in obs:
            assert np.array_equal(obs[k], np.stack([r[0][k] for r in rows]))
        assert np.array_equal(rewards, [r[1] for r in rows])
        assert np.array_equal(terminated, [r[2] for r in rows])
        assert np.array_equal(truncated, [r[3] for r in rows])
        stepped = np.array([not r[5] for r in rows])
        assert np.array_equal(infos["_is_success"], stepped)
        assert np.array_equal(infos["is_success"][stepped], np.array([r[4] for r in rows], float)[stepped])
        resets += int((~stepped).sum())
    assert resets == 2 * n, "every env ended twice and was reset"


def test_gymnasium_make_vec_uses_the_rust_vector_env():
    envs = gymnasium.make_vec("gadrl/FetchPush-v0", num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(envs, gadrl.GadrlVectorEnv) and envs.num_envs == 4
    obs, _ = envs.reset(seed=0)
    assert obs["observation"].shape == (4, 25) and obs["observation"].dtype == np.float64
    assert envs.observation_space["observation"].shape == (4, 25)
    obs, *_ = envs.step(envs.action_space.sample())
    assert envs.observation_space.contains(obs)
    rewards = envs.compute_reward(obs["achieved_goal"], obs["desired_goal"], None)
    assert rewards.shape == (4,)


def test_a_bad_action_moves_no_env():
    venv = gadrl.make_vec("rapier.fetch_push", 2)
    ref = gadrl.make_vec("rapier.fetch_push", 2)
    venv.reset(seed=0)
    ref.reset(seed=0)
    bad = np.zeros((2, 4))
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="env 1"):
        venv.step(bad)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 4)))
    a = np.full((2, 4), 0.5)
    assert np.array_equal(venv.step(a)[0]["observation"], ref.step(a)[0]["observation"])
    with pytest.raises(gadrl.ResetNeeded):
        gadrl.make_vec("point_reach", 2).step(np.zeros((2, 3)))
