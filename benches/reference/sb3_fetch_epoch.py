"""One epoch of DDPG+HER on FetchReach-v4 in Stable-Baselines3, configured to the work of one
gadrl epoch on mujoco.fetch_reach: 1,000 env steps (20 episodes of 50), 400 gradient steps of
batch 256 through 3×256 ReLU actor and critic, 20 greedy test episodes; single thread, CPU.

Needs SB3 beside the pinned MuJoCo packages (python/requirements-mujoco.txt) in a venv:
    python -m pip install stable-baselines3 torch -r python/requirements-mujoco.txt
    python benches/reference/sb3_fetch_epoch.py [--epochs 3]
Prints seconds per epoch (after one untimed warm-up epoch) and their median; compare with the
`wall_s` column of `gadrl train --task mujoco.fetch_reach --agent ddpg_her --max-epochs 4
--run-to-cap` (docs/benchmarks.md).
"""

import argparse
import statistics
import time

import gymnasium as gym
import gymnasium_robotics
import numpy as np
import torch
from stable_baselines3 import DDPG, HerReplayBuffer
from stable_baselines3.common.noise import NormalActionNoise


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    gym.register_envs(gymnasium_robotics)
    env = gym.make("FetchReach-v4")
    test_env = gym.make("FetchReach-v4")
    model = DDPG(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs=dict(n_sampled_goal=4, goal_selection_strategy="future"),
        learning_rate=1e-3,
        buffer_size=1_000_000,
        learning_starts=100,
        batch_size=256,
        tau=0.05,
        gamma=0.98,
        # 20 episodes × 20 gradient steps after each = 400 updates per 1,000 steps.
        train_freq=(1, "episode"),
        gradient_steps=20,
        action_noise=NormalActionNoise(np.zeros(4), 0.2 * np.ones(4)),
        policy_kwargs=dict(net_arch=[256, 256, 256]),
        device="cpu",
        seed=args.seed,
        verbose=0,
    )

    def epoch():
        model.learn(total_timesteps=1000, reset_num_timesteps=False)
        successes = 0
        for i in range(20):
            obs, _ = test_env.reset(seed=10_000 + i)
            for _ in range(50):
                action, _ = model.predict(obs, deterministic=True)
                obs, _, _, _, info = test_env.step(action)
            successes += int(info["is_success"])
        return successes / 20

    epoch()  # warm-up: buffers allocated, the first updates made
    times = []
    for e in range(args.epochs):
        start = time.perf_counter()
        success = epoch()
        times.append(time.perf_counter() - start)
        print(f"epoch {e + 2}: {times[-1]:.2f} s, test success {success:.2f}")
    print(f"SB3 DDPG+HER FetchReach epoch: median {statistics.median(times):.2f} s")


if __name__ == "__main__":
    main()
