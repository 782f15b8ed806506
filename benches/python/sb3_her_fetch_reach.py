"""Stable-Baselines3's HER trained on gadrl's FetchReach and on gymnasium-robotics' MuJoCo
FetchReach-v4, side by side: timesteps and wall time until greedy test success reaches 0.85.

    pip install "stable-baselines3>=2.3" torch        # not part of the test suite
    python benches/python/sb3_her_fetch_reach.py [--algo sac|ddpg] [--seed 0]

Settings are rl-zoo3's for FetchReach (SAC, HER future k=4, gamma 0.95, lr 1e-3, batch 256,
64x64 networks); every 1,000 steps 20 greedy test episodes on a separate env. Both tasks
run the same script, so the difference in wall time is the envs'.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium
import numpy as np

import gadrl


def evaluate(model, env_id: str, episodes: int, seed: int) -> float:
    env = gymnasium.make(env_id)
    wins = 0
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e)
        info = {}
        for _ in range(50):
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        wins += bool(info.get("is_success", 0.0))
    return wins / episodes


def train(env_id: str, algo: str, seed: int, max_steps: int, every: int) -> dict:
    from stable_baselines3 import DDPG, SAC, HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise

    env = gymnasium.make(env_id)
    kwargs = dict(
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs=dict(n_sampled_goal=4, goal_selection_strategy="future"),
        learning_rate=1e-3,
        batch_size=256,
        gamma=0.95,
        learning_starts=1000,
        policy_kwargs=dict(net_arch=[64, 64]),
        seed=seed,
        verbose=0,
    )
    if algo == "sac":
        model = SAC("MultiInputPolicy", env, **kwargs)
    else:
        noise = NormalActionNoise(np.zeros(4), 0.1 * np.ones(4))
        model = DDPG("MultiInputPolicy", env, action_noise=noise, **kwargs)
    start = time.perf_counter()
    env_s = 0.0
    steps = 0
    curve = []
    while steps < max_steps:
        model.learn(every, reset_num_timesteps=False)
        steps += every
        t = time.perf_counter()
        success = evaluate(model, env_id, 20, 10_000)
        env_s += time.perf_counter() - t
        curve.append((steps, success))
        print(f"  {env_id}: {steps} steps, test success {success:.2f}", flush=True)
        if success >= 0.85:
            break
    wall = time.perf_counter() - start - env_s
    reached = curve[-1][1] >= 0.85
    return {"env": env_id, "algo": algo, "seed": seed, "reached": reached, "steps": steps,
            "train_wall_s": wall, "curve": curve}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algo", choices=["sac", "ddpg"], default="sac")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-steps", type=int, default=30_000)
    p.add_argument("--every", type=int, default=1_000)
    p.add_argument("--json", help="also write the results to this file")
    a = p.parse_args()
    import gymnasium_robotics

    gymnasium.register_envs(gymnasium_robotics)
    rows = [train(e, a.algo, a.seed, a.max_steps, a.every) for e in ("gadrl/FetchReach-v0", "FetchReach-v4")]
    for r in rows:
        print(f"{r['env']:<22} {r['algo']}: {'reached 0.85' if r['reached'] else 'not reached'} after "
              f"{r['steps']} steps, {r['train_wall_s']:.1f} s of training")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
