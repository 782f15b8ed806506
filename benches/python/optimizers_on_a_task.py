"""The GA, random search, TPE and CMA-ES tuning DDPG+HER on one real task, at equal budget,
space, seeds and pruning: the best fitness each has found after 30, 100 and 330 evaluations
(mean over tune seeds), and the probability that the GA's best after 330 beats each other
optimizer's (rliable's probability of improvement over tune seeds, with a 95 % bootstrap
interval).

Each (optimizer, tune seed) is one `gadrl tune` of the release CLI, with the laptop study's
tune settings by default: `rapier.door_reach`, the `paper4` space, 64×64 networks, one worker,
test success 0.85, a cap of 30 epochs, and `keep_top = 1` (exact pruning: a candidate stops
as soon as it can no longer beat the best so far). Tunes run `--jobs` at a time, each on one
thread; a finished tune is kept and an interrupted one resumed, so the script can be rerun
after a kill, or with more `--optimizers` (`tpe_multivariate`: TPE with `multivariate = true`).
Only the standard library is needed.

    cargo build --release
    python3 benches/python/optimizers_on_a_task.py [--seeds 5] [--evaluations 330] [--jobs 2]

Writes `<out>/best.csv` (one row per optimizer, tune seed and budget) and prints a Markdown
table: mean best fitness (the mean of its epochs to the target, 1 / fitness, in brackets).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import random
import subprocess
import sys
from pathlib import Path

OPTIMIZERS = ["ga", "random_search", "tpe", "cmaes", "tpe_multivariate"]
NAMES = {"ga": "GA", "random_search": "random search", "tpe": "TPE", "cmaes": "CMA-ES",
         "tpe_multivariate": "TPE (multivariate)"}


def optimizer_table(kind: str, evaluations: int) -> str:
    if kind == "ga":
        # The paper's steady-state GA: a population of 30, then 10 children per generation.
        generations = max(1, (evaluations - 30) // 10)
        return f'{{ type = "ga", scheme = "steady_state", population = 30, generations = {generations} }}'
    if kind == "cmaes":
        return f'{{ type = "cmaes", evaluations = {evaluations} }}'
    if kind == "tpe_multivariate":
        return f'{{ type = "tpe", evaluations = {evaluations}, batch = 10, multivariate = true }}'
    return f'{{ type = "{kind}", evaluations = {evaluations}, batch = 10 }}'


def tune_file(kind: str, seed: int, args: argparse.Namespace) -> str:
    return f"""[tune]
name = "{kind}-{seed}"
seed = {seed}
optimizer = {optimizer_table(kind, args.evaluations)}
fitness = {{ type = "inverse_epochs" }}
stop = {{ rule = "first_reach", threshold = 0.85 }}
max_epochs = {args.max_epochs}
space = "{args.space}"
keep_top = 1
threads = 1

[objective]
type = "train"
task = {{ type = "{args.task}" }}
agent = {{ type = "ddpg_her", hidden = [64, 64] }}
n_test_episodes = 20
"""


def finished(tune: Path, evaluations: int) -> bool:
    """Whether the tune in `tune` has told its optimizer all `evaluations` (its state says)."""
    try:
        return json.loads((tune / "state.json").read_text())["evaluations"] >= evaluations
    except (OSError, ValueError, KeyError):
        return False


def run_tune(kind: str, seed: int, args: argparse.Namespace) -> Path:
    out = args.out / kind / f"seed-{seed}"
    tune = out / "tune"
    if finished(tune, args.evaluations):
        return tune
    out.mkdir(parents=True, exist_ok=True)
    path = out / "tune.toml"
    path.write_text(tune_file(kind, seed, args))
    cmd = [str(args.gadrl), "tune", str(path), "--out", str(out), "--quiet"]
    if (tune / "state.json").exists():
        cmd.append("--resume")
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
    return tune


def measured(tune: Path) -> list[tuple[int, float]]:
    """(index, fitness) of the evaluations that measured their fitness: a pruned record's is
    the bound it could not beat, a failed one has none."""
    records = [json.loads(line) for line in (tune / "evaluations.jsonl").read_text().splitlines() if line]
    return sorted((r["index"], r["fitness"]) for r in records
                  if r["status"]["kind"] == "ok" and r["fitness"] is not None)


def best_after(records: list[tuple[int, float]], budgets: list[int]) -> dict[int, float]:
    return {n: max((f for i, f in records if i < n), default=float("nan")) for n in budgets}


def evaluations_to(records: list[tuple[int, float]], fitness: float) -> int | None:
    """Evaluations asked up to the first that reached `fitness`."""
    return next((i + 1 for i, f in records if f >= fitness), None)


def improvement(xs: list[float], ys: list[float]) -> float:
    """P(X > Y) + P(X = Y) / 2 over all pairs: rliable's probability of improvement."""
    wins = sum((x > y) + 0.5 * (x == y) for x in xs for y in ys)
    return wins / (len(xs) * len(ys))


def improvement_interval(xs: list[float], ys: list[float], resamples: int = 2000) -> tuple[float, float]:
    rng = random.Random(0x676164726C)
    draws = sorted(
        improvement([rng.choice(xs) for _ in xs], [rng.choice(ys) for _ in ys]) for _ in range(resamples)
    )
    return draws[int(0.025 * resamples)], draws[min(resamples - 1, int(0.975 * resamples))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="rapier.door_reach")
    parser.add_argument("--space", default="paper4")
    parser.add_argument("--seeds", type=int, default=5, help="tune seeds: 0, 1, …")
    parser.add_argument("--evaluations", type=int, default=330)
    parser.add_argument("--max-epochs", type=int, default=30)
    parser.add_argument("--jobs", type=int, default=2, help="tunes at once")
    parser.add_argument("--optimizers", default=",".join(OPTIMIZERS[:4]),
                        help=f"comma-separated, of {', '.join(OPTIMIZERS)}")
    parser.add_argument("--gadrl", type=Path, default=Path("target/release/gadrl"))
    parser.add_argument("--out", type=Path, default=Path("results/optimizers-on-a-task"))
    parser.add_argument("--summary-only", action="store_true",
                        help="run nothing: summarise the tunes in --out that finished")
    args = parser.parse_args()
    kinds = args.optimizers.split(",")
    if unknown := [k for k in kinds if k not in OPTIMIZERS]:
        sys.exit(f"unknown optimizer {unknown[0]!r}: one of {', '.join(OPTIMIZERS)}")
    if not args.summary_only and not args.gadrl.exists():
        sys.exit(f"{args.gadrl} does not exist: build it with `cargo build --release`")
    budgets = sorted({n for n in (30, 100, 330) if n < args.evaluations} | {args.evaluations})

    jobs = [(k, s) for s in range(args.seeds) for k in kinds]
    tunes: dict[tuple[str, int], Path] = {}
    if args.summary_only:
        tunes = {(k, s): tune for k, s in jobs
                 if finished(tune := args.out / k / f"seed-{s}" / "tune", args.evaluations)}
        jobs = []
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = {pool.submit(run_tune, k, s, args): (k, s) for k, s in jobs}
        for n, future in enumerate(concurrent.futures.as_completed(futures), 1):
            kind, seed = futures[future]
            tunes[(kind, seed)] = future.result()
            print(f"[{n}/{len(jobs)}] {kind} seed {seed} done", file=sys.stderr, flush=True)

    records = {key: measured(tune) for key, tune in tunes.items()}
    best = {key: best_after(rows, budgets) for key, rows in records.items()}
    # The tune seeds each optimizer finished (all of them, unless --summary-only).
    seeds = {k: [s for s in range(args.seeds) if (k, s) in best] for k in kinds}
    kinds = [k for k in kinds if seeds[k]]
    with open(args.out / "best.csv", "w") as f:
        f.write("optimizer,tune_seed,evaluations,best_fitness,best_epochs\n")
        for (kind, seed), row in sorted(best.items()):
            for n, fit in row.items():
                f.write(f"{kind},{seed},{n},{fit},{1 / fit}\n")

    print(f"{args.task}, {args.space}, cap {args.max_epochs} epochs: mean best fitness over the "
          "tune seeds (in brackets the mean of its epochs to the target, 1 / fitness; never "
          "reached counts as the cap + 1)\n")
    print("| | seeds | " + " | ".join(f"after {n}" for n in budgets) + " |")
    print("|---|---|" + "---|" * len(budgets))
    for kind in kinds:
        cells = [str(len(seeds[kind]))]
        for n in budgets:
            values = [best[(kind, s)][n] for s in seeds[kind]]
            mean = sum(values) / len(values)
            epochs = sum(1 / v for v in values) / len(values)
            cells.append(f"{mean:.3f} ({epochs:.1f})")
        print(f"| {NAMES[kind]} | " + " | ".join(cells) + " |")
    # Where the bests tie (fitness is 1 / whole epochs), how soon each found the two best
    # levels any tune found tells the optimizers apart.
    levels = sorted({best[key][budgets[-1]] for key in best}, reverse=True)[:2]
    for level in levels:
        print(f"\nEvaluations to fitness {level:.3f} or more (the target by epoch {1 / level:.0f}), "
              "mean over the tune seeds that reached it (each seed's in brackets)")
        for kind in kinds:
            found = [n for s in seeds[kind] if (n := evaluations_to(records[(kind, s)], level))]
            mean = f"{sum(found) / len(found):.1f} ({', '.join(map(str, found))})" if found else "-"
            print(f"- {NAMES[kind]}: {len(found)} of {len(seeds[kind])} seeds, {mean}")
    if "ga" in kinds:
        print("\nP(the GA's best beats the other's), over tune seeds, ties half [95 % CI]:\n")
        print("| GA over | " + " | ".join(f"after {n}" for n in budgets) + " |")
        print("|---|" + "---|" * len(budgets))
        for kind in kinds:
            if kind == "ga":
                continue
            cells = []
            for n in budgets:
                ga = [best[("ga", s)][n] for s in seeds["ga"]]
                other = [best[(kind, s)][n] for s in seeds[kind]]
                low, high = improvement_interval(ga, other)
                cells.append(f"{improvement(ga, other):.2f} [{low:.2f}, {high:.2f}]")
            print(f"| {NAMES[kind]} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
