"""Env steps per second of the Fetch tasks in pure Python, the loop gadrl's
`fetch_step` bench runs through the bridge (one step, a reset every 50).

python3 benches/reference/fetch_steps.py
"""
import math
import time

import gymnasium as gym
import gymnasium_robotics
import numpy as np

gym.register_envs(gymnasium_robotics)
for gym_id in ["FetchReach-v4", "FetchPush-v4", "FetchSlide-v4", "FetchPickAndPlace-v4"]:
    env = gym.make(gym_id)
    env.reset(seed=0)
    n, start = 3000, time.perf_counter()
    for t in range(n):
        x = math.sin(t * 0.37)
        _, _, _, truncated, _ = env.step(np.array([x, -x, 0.5 * x, 0.0]))
        if truncated:
            env.reset()
    print(f"{gym_id}: {n / (time.perf_counter() - start):.0f} steps/s")
