"""Env steps per second of the MuJoCo tasks in pure Python, the loop gadrl's
`fetch_step` bench runs through the bridge (one step of a sine sweep, a reset at the end of
each episode): the four Fetch tasks through gymnasium, the door and the Aubo arm through this
repository's simulator classes (crates/env-mujoco/src/python/*.py) on its MJCF models.

python3 benches/reference/fetch_steps.py
"""
import math
import pathlib
import sys
import time

import gymnasium as gym
import gymnasium_robotics
import numpy as np

MUJOCO = pathlib.Path(__file__).resolve().parents[2] / "crates" / "env-mujoco"
sys.path.insert(0, str(MUJOCO / "src" / "python"))
from aubo import Aubo  # noqa: E402
from door import Door  # noqa: E402

N = 3000


def report(name, start):
    print(f"{name}: {N / (time.perf_counter() - start):.0f} steps/s")


gym.register_envs(gymnasium_robotics)
for gym_id in ["FetchReach-v4", "FetchPush-v4", "FetchSlide-v4", "FetchPickAndPlace-v4"]:
    env = gym.make(gym_id)
    env.reset(seed=0)
    start = time.perf_counter()
    for t in range(N):
        x = math.sin(t * 0.37)
        _, _, _, truncated, _ = env.step(np.array([x, -x, 0.5 * x, 0.0]))
        if truncated:
            env.reset()
    report(gym_id, start)

door = Door((MUJOCO / "models" / "door.xml").read_text())
door.reset(0.1, [0.6, 0.1, 0.55])
start = time.perf_counter()
for t in range(N):
    x = math.sin(t * 0.37)
    door.step([x, -x, 0.5 * x])
    if (t + 1) % 50 == 0:
        door.reset(0.1, [0.6, 0.1, 0.55])
report("door_reach", start)

aubo = Aubo((MUJOCO / "models" / "aubo_i5.xml").read_text())
q = aubo.reset(np.zeros(4))["q"]
start = time.perf_counter()
for t in range(N):
    x = math.sin(t * 0.37)
    q = aubo.step(np.clip(q + 0.05 * np.array([x, -x, 0.5 * x, 0.0]), -1.7, 1.7))["q"]
    if (t + 1) % 200 == 0:
        q = aubo.reset(np.zeros(4))["q"]
report("aubo_reach_dynamic", start)
