"""gadrl's TPE beside Optuna's TPESampler (and gadrl's GA, random search and CMA-ES) on two
objectives with a known optimum, written here in Python so every optimizer sees the same
function:

- ``sphere``: minus the distance to the baselines' point (polyak 0.95, gamma 0.98,
  learning rates 0.001, random_eps 0.3, noise_eps 0.2), as gadrl's ``sphere`` objective;
- ``synthetic``: minus gadrl's ``synthetic_epochs`` model without its seeded jitter,
  E = round(5 + 4 · Σ((x − optimum) / width)²) (learning rates in log10).

Both on the ``paper6`` space (six parameters in [0, 0.999] at 0.001). Sequential: one
candidate at a time (gadrl's batch 1), as Optuna's default ``study.optimize`` runs.

    pip install optuna
    python benches/python/tpe_vs_optuna.py [--seeds 20] [--budgets 30,100]

Prints the median best value after each budget over the seeds.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics

import gadrl

KEYS = ["polyak", "gamma", "critic_lr", "actor_lr", "random_eps", "noise_eps"]
SPHERE = {"polyak": 0.95, "gamma": 0.98, "critic_lr": 0.001, "actor_lr": 0.001, "random_eps": 0.3, "noise_eps": 0.2}
SYNTHETIC = {  # key: (optimum, width, log)
    "polyak": (0.9, 0.3, False), "gamma": (0.95, 0.3, False),
    "critic_lr": (0.001, 1.5, True), "actor_lr": (0.001, 1.5, True),
    "random_eps": (0.2, 0.5, False), "noise_eps": (0.3, 0.5, False),
}


def sphere(hp: dict) -> float:
    return -math.sqrt(sum((hp[k] - t) ** 2 for k, t in SPHERE.items()))


def synthetic(hp: dict) -> float:
    d2 = 0.0
    for k, (opt, width, log) in SYNTHETIC.items():
        x = hp[k]
        dist = math.log10(max(x, 1e-12)) - math.log10(opt) if log else x - opt
        d2 += (dist / width) ** 2
    return -float(min(max(round(5 + 4 * d2), 1), 10**6))


def curve_gadrl(kind: str, objective, n: int, seed: int) -> list[float]:
    fields = {"ga": {"population": 10, "generations": max(1, (n - 10) // 10)},
              "random_search": {"evaluations": n, "batch": 1},
              "tpe": {"evaluations": n, "batch": 1},
              "cmaes": {"evaluations": n}}[kind]
    opt = gadrl.Optimizer(kind, "paper6", seed=seed, **fields)
    best, curve = -math.inf, []
    while not opt.is_finished() and len(curve) < n:
        for c in opt.ask():
            v = objective(c.hyperparams)
            # Unpruned: the value itself (the GA's pruning bound is ignored here).
            opt.tell(c, v)
            best = max(best, v)
            curve.append(best)
    return curve[:n]


def curve_optuna(objective, n: int, seed: int) -> list[float]:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=seed))

    def trial_fn(trial):
        # The same grid of values: 0.000 … 0.999 in steps of 0.001.
        hp = {k: trial.suggest_float(k, 0.0, 0.999, step=0.001) for k in KEYS}
        return objective(hp)

    study.optimize(trial_fn, n_trials=n)
    best, curve = -math.inf, []
    for t in study.trials:
        best = max(best, t.value)
        curve.append(best)
    return curve


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--budgets", default="30,100")
    p.add_argument("--json")
    a = p.parse_args()
    budgets = [int(b) for b in a.budgets.split(",")]
    n = max(budgets)
    rows = []
    for name, objective in [("sphere", sphere), ("synthetic", synthetic)]:
        for method in ["optuna_tpe", "tpe", "cmaes", "ga", "random_search"]:
            curves = []
            for seed in range(a.seeds):
                if method == "optuna_tpe":
                    curves.append(curve_optuna(objective, n, seed))
                else:
                    curves.append(curve_gadrl(method, objective, n, seed))
            med = {b: statistics.median(c[b - 1] for c in curves) for b in budgets}
            rows.append({"objective": name, "method": method, "median_best": med})
            print(f"{name:<10}{method:<15}" + "".join(f"  after {b}: {med[b]:9.4f}" for b in budgets), flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
