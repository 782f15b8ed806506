"""gadrl's tasks from Python against gymnasium-robotics' MuJoCo ones, in one script.

    python benches/python/env_steps.py [--rounds 5] [--steps 5000] [--envs 16]

Random actions, reset at truncation, both made with ``gymnasium.make`` (so both carry
Gymnasium's wrappers). For each task the measurements alternate in rounds — one gadrl env,
one MuJoCo env, ``gadrl.make_vec`` with ``--envs`` envs on every core, the same on one
thread — so a machine whose speed drifts (a shared VM) affects each pair alike; each
column is the median over the rounds and each ratio the median of the rounds' ratios.
Needs the package built in release mode (``pip install ./python``) and, for the MuJoCo
column, the pinned ``python/requirements-mujoco.txt``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import gymnasium
import numpy as np

import gadrl


class Single:
    def __init__(self, env_id: str) -> None:
        self.env = gymnasium.make(env_id)
        self.env.reset(seed=0)
        self.env.action_space.seed(0)
        self.actions = [self.env.action_space.sample() for _ in range(1000)]

    def rate(self, steps: int) -> float:
        start = time.perf_counter()
        for i in range(steps):
            _, _, terminated, truncated, _ = self.env.step(self.actions[i % 1000])
            if terminated or truncated:
                self.env.reset()
        return steps / (time.perf_counter() - start)


class Vector:
    def __init__(self, env_id: str, num_envs: int, threads: int | None) -> None:
        self.envs = gadrl.make_vec(env_id, num_envs, threads=threads)
        self.envs.reset(seed=0)
        rng = np.random.default_rng(0)
        self.actions = rng.uniform(-1, 1, (100, *self.envs.action_space.shape)).astype(np.float32)

    def rate(self, steps: int) -> float:
        n = self.envs.num_envs
        calls = max(1, steps // n)
        start = time.perf_counter()
        for i in range(calls):
            self.envs.step(self.actions[i % 100])
        return calls * n / (time.perf_counter() - start)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--steps", type=int, default=5_000, help="gadrl steps per measurement")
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
    med = statistics.median
    rows = []
    print(f"{cores} cores; env steps per second, random actions; medians over {a.rounds} rounds")
    print(f"{'task':<20}{'gadrl':>9}{'MuJoCo v4':>11}{'ratio':>7}{f'vec x{a.envs}':>10}{'vec/1':>7}{'1 thread':>10}")
    for task in a.tasks.split(","):
        g, m, v, v1 = Single(f"gadrl/{task}-v0"), None, Vector(f"gadrl/{task}-v0", a.envs, None), Vector(f"gadrl/{task}-v0", a.envs, 1)
        if have_mujoco:
            m = Single(f"{task}-v4")
        r = {"g": [], "m": [], "v": [], "v1": []}
        for _ in range(a.rounds):
            r["g"].append(g.rate(a.steps))
            r["m"].append(m.rate(max(500, a.steps // 15)) if m else float("nan"))
            r["v"].append(v.rate(2 * a.steps))
            r["v1"].append(v1.rate(a.steps))
        row = {
            "task": task, "envs": a.envs, "cores": cores, "rounds": r,
            "gadrl": med(r["g"]), "mujoco": med(r["m"]), "vec": med(r["v"]), "vec_1_thread": med(r["v1"]),
            "ratio": med([x / y for x, y in zip(r["g"], r["m"])]),
            "vec_over_single": med([x / y for x, y in zip(r["v"], r["g"])]),
        }
        rows.append(row)
        print(f"{task:<20}{row['gadrl']:>9.0f}{row['mujoco']:>11.0f}{row['ratio']:>7.1f}"
              f"{row['vec']:>10.0f}{row['vec_over_single']:>7.2f}{row['vec_1_thread']:>10.0f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
