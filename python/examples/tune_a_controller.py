"""The GA by ask/tell from Python, on gadrl's FetchReach: it tunes a proportional controller.

    python python/examples/tune_a_controller.py [--generations 6]

Each candidate is a gain and a deadband for "move toward the goal"; its fitness is
1 / (steps to success, averaged over 5 episodes), the paper's 1 / epochs in miniature, and a
candidate that cannot beat its bar stops early (exact pruning through `epoch_bound`).
Runs in seconds; swap `evaluate` for your own training loop.
"""

from __future__ import annotations

import argparse

import gymnasium
import numpy as np

import gadrl

SPACE = [
    {"key": "gain", "low": 0.5, "high": 20.0, "scale": "log", "bits": 8},
    {"key": "deadband", "low": 0.0, "high": 0.05, "bits": 6},
]
MAX_STEPS = 50


def evaluate(env: gymnasium.Env, hp: dict, max_steps: int) -> int | None:
    """Mean steps to success over 5 seeded episodes (rounded up), or None if an episode does
    not succeed within `max_steps`."""
    total = 0
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        for step in range(1, max_steps + 1):
            error = obs["desired_goal"] - obs["achieved_goal"]
            error[np.abs(error) < hp["deadband"]] = 0.0
            action = np.append(np.clip(hp["gain"] * error, -1, 1), 0.0)
            obs, _, _, _, info = env.step(action)
            if info["is_success"]:
                total += step
                break
        else:
            return None
    return -(-total // 5)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--generations", type=int, default=6)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    env = gymnasium.make("gadrl/FetchReach-v0").unwrapped
    ga = gadrl.GA(SPACE, population=10, generations=a.generations, seed=a.seed)
    evaluated = pruned = 0
    while not ga.is_finished():
        for c in ga.ask():
            bound = c.epoch_bound(MAX_STEPS)
            steps = evaluate(env, c.hyperparams, bound or MAX_STEPS)
            evaluated += 1
            if steps is None:
                pruned += bound is not None
                ga.tell(c, 1.0 / ((bound or MAX_STEPS) + 1), pruned=bound is not None)
            else:
                ga.tell(c, 1.0 / steps)
    best, fitness = ga.best()
    print(f"{evaluated} candidates ({pruned} stopped early by their bound)")
    print(f"best: gain {best.hyperparams['gain']:.3g}, deadband {best.hyperparams['deadband']:.3g}: "
          f"success in {1 / fitness:.0f} steps")


if __name__ == "__main__":
    main()
