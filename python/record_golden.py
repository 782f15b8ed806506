"""Records golden trajectories of the Fetch tasks in pure Python (no gadrl involved).

python3 python/record_golden.py OUT_DIR [SEED ...]

For each task and seed: the reset observation, then 50 steps of seeded uniform random
actions (float32 values), with every observation, achieved goal, desired goal, reward and
success. Layout: docs/results.md, "Golden trajectories". The MuJoCo backend's tests replay
these through the bridge; the rapier backend is measured against them.
"""
import json
import os
import sys

import gymnasium as gym
import gymnasium_robotics
import numpy as np

TASKS = {
    "fetch_reach": "FetchReach-v4",
    "fetch_push": "FetchPush-v4",
    "fetch_slide": "FetchSlide-v4",
    "fetch_pick_and_place": "FetchPickAndPlace-v4",
}
STEPS = 50


def obs_record(obs):
    return {k: [float(v) for v in obs[k]] for k in ("observation", "achieved_goal", "desired_goal")}


def record(gym_id, seed):
    env = gym.make(gym_id)
    obs, _ = env.reset(seed=seed)
    first = obs_record(obs)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, size=(STEPS, 4)).astype(np.float32)
    steps = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a.astype(np.float64))
        step = obs_record(obs)
        step.update(reward=float(reward), is_success=bool(info["is_success"] > 0.5),
                    terminated=bool(terminated), truncated=bool(truncated))
        steps.append(step)
    env.close()
    return actions, first, steps


def main():
    out = sys.argv[1]
    seeds = [int(s) for s in sys.argv[2:]] or [0]
    os.makedirs(out, exist_ok=True)
    gym.register_envs(gymnasium_robotics)
    import mujoco
    for name, gym_id in TASKS.items():
        runs = []
        for seed in seeds:
            actions, reset, steps = record(gym_id, seed)
            runs.append({"seed": seed, "actions": [[float(x) for x in a] for a in actions],
                         "reset": reset, "steps": steps})
        doc = {"schema": 1, "task": name, "gymnasium_id": gym_id, "recorded_by": "python",
               "versions": {"mujoco": mujoco.__version__, "gymnasium": gym.__version__,
                            "gymnasium_robotics": gymnasium_robotics.__version__},
               "runs": runs}
        with open(os.path.join(out, f"{name}.json"), "w") as f:
            json.dump(doc, f)
        print(f"{name}: {len(runs)} run(s)")


if __name__ == "__main__":
    main()
