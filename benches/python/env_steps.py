"""gadrl's tasks from Python against gymnasium-robotics' MuJoCo ones, in one script.

    python benches/python/env_steps.py [--steps 20000] [--envs 16]

Random actions, reset at truncation, both made with ``gymnasium.make`` (so both carry
Gymnasium's wrappers). Prints env steps per second: one gadrl env, one MuJoCo env, and
``gadrl.make_vec`` with ``--envs`` envs on every core. Needs the package built in release
mode (``pip install ./python``) and, for the MuJoCo column, the pinned
``python/requirements-mujoco.txt``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import gymnasium
import numpy as np

import gadrl


def single(env_id: str, steps: int) -> float:
    env = gymnasium.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(1000)]
    start = time.perf_counter()
    for i in range(steps):
        _, _, terminated, truncated, _ = env.step(actions[i % 1000])
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def vector(env_id: str, num_envs: int, steps: int, threads: int | None) -> float:
    envs = gadrl.make_vec(env_id, num_envs, threads=threads)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (100, *envs.action_space.shape)).astype(np.float32)
    calls = max(1, steps // num_envs)
    start = time.perf_counter()
    for i in range(calls):
        envs.step(actions[i % 100])
    return calls * num_envs / (time.perf_counter() - start)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20_000)
    p.add_argument("--envs", type=int, default=16)
    p.add_argument("--tasks", default="FetchReach,FetchPush,FetchSlide,FetchPickAndPlace")
    p.add_argument("--json", help="also write the numbers to this file")
    a = p.parse_args()
    try:
        import gymnasium_robotics

        gymnasium.register_envs(gymnasium_robotics)
        have_mujoco = True
    except ImportError:
        have_mujoco = False
    cores = os.cpu_count() or 1
    rows = []
    print(f"{cores} cores; env steps per second, random actions")
    print(f"{'task':<20}{'gadrl':>10}{'MuJoCo v4':>11}{'ratio':>7}{f'vec x{a.envs}':>11}{'vec/1':>7}{'1 thread':>10}")
    for task in a.tasks.split(","):
        g = single(f"gadrl/{task}-v0", a.steps)
        m = single(f"{task}-v4", max(2_000, a.steps // 10)) if have_mujoco else float("nan")
        v = vector(f"gadrl/{task}-v0", a.envs, a.steps * 2, None)
        v1 = vector(f"gadrl/{task}-v0", a.envs, a.steps, 1)
        rows.append({"task": task, "gadrl": g, "mujoco": m, "vec": v, "vec_1_thread": v1, "envs": a.envs, "cores": cores})
        print(f"{task:<20}{g:>10.0f}{m:>11.0f}{g / m:>7.1f}{v:>11.0f}{v / g:>7.2f}{v1:>10.0f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
