"""Which tuner earns its place at 50 evaluations? The GA, random search, TPE and CMA-ES, each
with the paper's fitness (`inverse_epochs`) and with `graded_epochs`, from random starts (the
paper's protocol) and started from the agent's default set (what a study's tune does by
default; `--seeded-fitnesses` picks the fitnesses those run with, `graded_epochs` unless told),
tune DDPG+HER on real tasks over several tune seeds, and each tune is judged by what a user
gets from it: its chosen set's final runs on fresh seeds.

Every tune has the laptop study's tune settings: 50 evaluations of the `paper4` space (τ, γ,
ε, η; both learning rates 0.001), 64×64 networks, one worker, a cap of 30 epochs, test success
0.85 at the first reach and exact pruning (`keep_top = 1`). The GA is given `evaluations = 50`
and sizes itself (6 + 22 × 2). Random search from random starts asks the same candidates under
either fitness, and the two fitnesses prune alike (below the target neither bound stops a run),
so it runs once per seed under the paper's fitness and its choice under `graded_epochs` is
read off the same records (`--check-rs` runs it under both instead). The agent's default set
runs on fresh seeds too, as the baseline a tune must beat.

    cargo build --release
    python3 benches/python/tuners_at_small_budget.py [--jobs 2] [--out DIR]

Resumable: a finished tune or final run is kept, so the script can be rerun after a kill (or
with `--starts random` and `--starts defaults` in two processes). Writes `<out>/tunes.csv` (one
row per tune), `<out>/finals.csv` (one row per final run) and `<out>/improvement.csv`, and
prints per task: tunes whose chosen set reached the target in the tune, final runs that
reached, the IQM of epochs to the target over the final runs with a 95 % bootstrap interval
(resampling tune seeds, then their runs; a run that never reached counts as the cap + 1), the
probability that the tune's set beats the defaults, the tune's cost; then, for the pairs the
question is about, the probability that one configuration's tune gives a better set than
another's (rliable's probability of improvement over tune seeds, on each tune's mean final
epochs, ties half, with its 95 % interval). Only the standard library is needed.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import hashlib
import json
import random
import shutil
import subprocess
import sys
from pathlib import Path

NAMES = {"ga": "GA", "random_search": "RS", "tpe": "TPE", "cmaes": "CMA-ES"}
SHORT = {"inverse_epochs": "inverse", "graded_epochs": "graded"}
RNG_SEED = 0x676164726C


def optimizer_table(kind: str, evaluations: int) -> str:
    if kind == "ga":
        return f'{{ type = "ga", evaluations = {evaluations} }}'
    if kind == "cmaes":
        return f'{{ type = "cmaes", evaluations = {evaluations} }}'
    return f'{{ type = "{kind}", evaluations = {evaluations}, batch = 10 }}'


# DDPG+HER's default values of the `paper4` keys (OpenAI baselines' HER), a seeded tune's
# first candidate, as a study's tune starts from them.
DEFAULTS = "{ polyak = 0.95, gamma = 0.98, random_eps = 0.3, noise_eps = 0.2 }"


def tune_file(task: str, kind: str, fitness: str, seed: int, args: argparse.Namespace,
              seeded: bool = False) -> str:
    initial = f"initial = [{DEFAULTS}]\n" if seeded else ""
    return f"""[tune]
name = "{kind}-{fitness}-{seed}"
seed = {seed}
optimizer = {optimizer_table(kind, args.evaluations)}
fitness = {{ type = "{fitness}" }}
stop = {{ rule = "first_reach", threshold = 0.85 }}
max_epochs = {args.max_epochs}
space = "paper4"
keep_top = 1
threads = 1
{initial}
[objective]
type = "train"
task = {{ type = "{task}" }}
agent = {{ type = "ddpg_her", hidden = [64, 64] }}
n_test_episodes = 20
"""


def records_of(tune: Path) -> list[dict]:
    path = tune / "evaluations.jsonl"
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    return sorted(rows, key=lambda r: r["index"])


def finished(tune: Path, evaluations: int) -> bool:
    try:
        return json.loads((tune / "state.json").read_text())["evaluations"] >= evaluations
    except (OSError, ValueError, KeyError):
        return False


def tune_dir(kind: str, fitness: str, seeded: bool) -> str:
    return f"{kind}-{fitness}" + ("-seeded" if seeded else "")


def run_tune(task: str, kind: str, fitness: str, seeded: bool, seed: int,
             args: argparse.Namespace) -> Path:
    out = args.out / "tunes" / task / tune_dir(kind, fitness, seeded) / f"seed-{seed}"
    tune = out / "tune"
    if finished(tune, args.evaluations):
        return tune
    out.mkdir(parents=True, exist_ok=True)
    path = out / "tune.toml"
    path.write_text(tune_file(task, kind, fitness, seed, args, seeded))
    cmd = [str(args.gadrl), "tune", str(path), "--out", str(out), "--quiet"]
    if (tune / "state.json").exists():
        cmd.append("--resume")
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
    return tune


def graded_score(record: dict, cap: int) -> float:
    """`graded_epochs` of one single-seed record: 1/epochs where it reached, the bound it
    could not beat where pruned, its best test success / (cap + 1) otherwise."""
    if record["epochs_to_target"] is not None or record["status"]["kind"] != "ok":
        return record["fitness"] if record["fitness"] is not None else float("-inf")
    best = max((s for run in record["runs"] for s in run["success"]), default=0.0)
    return min(max(best, 0.0), 1.0) / (cap + 1)


def chosen(tune: Path, rescore_graded: bool, cap: int) -> dict:
    """The tune's chosen record: best.json's, or (random search under `graded_epochs`) the
    first record with the highest graded score, as the tune's best-so-far rule keeps it."""
    best = json.loads((tune / "best.json").read_text())
    records = records_of(tune)
    if not rescore_graded:
        return next(r for r in records if r["index"] == best["index"])
    top = None
    for r in records:
        if top is None or graded_score(r, cap) > graded_score(top, cap):
            top = r
    return top


def set_key(hyperparams: dict) -> str:
    text = json.dumps(hyperparams, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def run_final(task: str, hyperparams: dict, seed: int, args: argparse.Namespace) -> dict:
    """`gadrl train` of one set on one fresh seed, stopped at the target; its outcome."""
    out = args.out / "finals" / task / set_key(hyperparams)
    run_json = out / "ddpg_her" / task / f"seed-{seed}" / "run.json"
    if not run_json.exists():
        out.mkdir(parents=True, exist_ok=True)
        (out / "hyperparams.json").write_text(json.dumps(hyperparams, sort_keys=True))
        cmd = [str(args.gadrl), "train", "--task", task, "--agent", "ddpg_her",
               "--set", "hidden=[64,64]", "--seed", str(seed),
               "--max-epochs", str(args.final_epochs), "--out", str(out), "--quiet"]
        for key, value in sorted(hyperparams.items()):
            cmd += ["--set", f"{key}={value}"]
        partial = run_json.parent
        if partial.exists():  # an interrupted run: start it again
            shutil.rmtree(partial)
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
    return json.loads(run_json.read_text())["outcome"]


def iqm(xs: list[float]) -> float:
    """Interquartile mean: the mean of the middle half, the ends weighted fractionally."""
    xs = sorted(xs)
    n = len(xs)
    lo, hi = 0.25 * n, 0.75 * n
    total = 0.0
    for i, x in enumerate(xs):
        total += x * max(0.0, min(i + 1, hi) - max(i, lo))
    return total / (hi - lo)


def percentile_interval(draws: list[float]) -> tuple[float, float]:
    draws = sorted(draws)
    return draws[int(0.025 * len(draws))], draws[min(len(draws) - 1, int(0.975 * len(draws)))]


def iqm_interval(groups: list[list[float]], resamples: int = 2000) -> tuple[float, float]:
    """Bootstrap over tune seeds, then over each chosen tune's final runs."""
    rng = random.Random(RNG_SEED)
    draws = []
    for _ in range(resamples):
        runs = []
        for g in (rng.choice(groups) for _ in groups):
            runs += [rng.choice(g) for _ in g]
        draws.append(iqm(runs))
    return percentile_interval(draws)


def improvement(xs: list[float], ys: list[float]) -> float:
    """P(X < Y) + P(X = Y) / 2 over all pairs (fewer epochs is better)."""
    return sum((x < y) + 0.5 * (x == y) for x in xs for y in ys) / (len(xs) * len(ys))


def improvement_interval(xs: list[float], ys: list[float], resamples: int = 2000) -> tuple[float, float]:
    rng = random.Random(RNG_SEED)
    return percentile_interval([
        improvement([rng.choice(xs) for _ in xs], [rng.choice(ys) for _ in ys])
        for _ in range(resamples)
    ])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", default="rapier.door_reach,aubo_reach_random")
    parser.add_argument("--tune-seeds", default="7,8,9,10,11")
    parser.add_argument("--optimizers", default="ga,random_search,tpe,cmaes")
    parser.add_argument("--fitnesses", default="inverse_epochs,graded_epochs")
    parser.add_argument("--evaluations", type=int, default=50)
    parser.add_argument("--max-epochs", type=int, default=30, help="the tune's epoch cap")
    parser.add_argument("--final-seeds", default="100,101,102",
                        help="fresh seeds for each chosen set's final runs")
    parser.add_argument("--default-seeds", default="100,101,102,103,104,105,106,107,108,109",
                        help="fresh seeds for the agent's default set")
    parser.add_argument("--final-epochs", type=int, default=50, help="the final runs' cap")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--starts", default="random,defaults",
                        help="random: the search's own candidates only (the paper's protocol); "
                             "defaults: the agent's default set evaluated first")
    parser.add_argument("--seeded-fitnesses", default="graded_epochs",
                        help="the fitnesses the tunes started from the defaults run with")
    parser.add_argument("--check-rs", action="store_true",
                        help="also run random search under graded_epochs, to check its choice")
    parser.add_argument("--gadrl", type=Path, default=Path("target/release/gadrl"))
    parser.add_argument("--out", type=Path, default=Path("results/tuners-at-small-budget"))
    args = parser.parse_args()
    tasks = args.tasks.split(",")
    seeds = [int(s) for s in args.tune_seeds.split(",")]
    kinds = args.optimizers.split(",")
    fitnesses = args.fitnesses.split(",")
    if unknown := [k for k in kinds if k not in NAMES]:
        sys.exit(f"unknown optimizer {unknown[0]!r}: one of {', '.join(NAMES)}")
    if unknown := [f for f in fitnesses if f not in SHORT]:
        sys.exit(f"unknown fitness {unknown[0]!r}: one of {', '.join(SHORT)}")
    if not args.gadrl.exists():
        sys.exit(f"{args.gadrl} does not exist: build it with `cargo build --release`")
    final_seeds = [int(s) for s in args.final_seeds.split(",")]
    default_seeds = [int(s) for s in args.default_seeds.split(",")]

    starts = args.starts.split(",")
    if unknown := [x for x in starts if x not in ("random", "defaults")]:
        sys.exit(f"unknown start {unknown[0]!r}: random or defaults")
    # A configuration: (optimizer, fitness, seeded from the defaults).
    configs = [(k, f, False) for k in kinds for f in fitnesses] if "random" in starts else []
    if "defaults" in starts:
        configs += [(k, f, True) for k in kinds for f in args.seeded_fitnesses.split(",") if f]

    def runs_as(config: tuple) -> tuple:
        """The tune a configuration reads: random search from random starts runs once, under
        the paper's fitness, unless --check-rs."""
        kind, fitness, seeded = config
        if kind == "random_search" and not seeded and not args.check_rs:
            return kind, "inverse_epochs", seeded
        return config

    jobs = sorted({(t, *runs_as(c), s) for t in tasks for c in configs for s in seeds},
                  key=lambda j: (j[4], j[0], j[3], j[1], j[2]))
    tunes: dict[tuple, Path] = {}
    finals: dict[tuple, dict] = {}
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        # The defaults' baseline first: it is cheap, and every tune is judged against it.
        pending = {pool.submit(run_final, t, {}, s, args): ("final", t, "{}", s)
                   for t in tasks for s in default_seeds}
        pending |= {pool.submit(run_tune, *job, args): ("tune", *job) for job in jobs}
        done_count = 0
        while pending:
            ready, _ = concurrent.futures.wait(pending, return_when=concurrent.futures.FIRST_COMPLETED)
            for future in ready:
                what = pending.pop(future)
                result = future.result()
                done_count += 1
                print(f"[{done_count}] {' '.join(map(str, what))} done", file=sys.stderr, flush=True)
                if what[0] == "final":
                    finals[what[1:]] = result
                    continue
                tunes[what[1:]] = result
                task, *job, seed = what[1:]
                for config in configs:
                    if runs_as(config) != tuple(job):
                        continue
                    hp = chosen(result, config[1] != job[1], args.max_epochs)["hyperparams"]
                    for s in final_seeds:
                        key = (task, json.dumps(hp, sort_keys=True), s)
                        if key not in finals and ("final", *key) not in pending.values():
                            pending[pool.submit(run_final, task, hp, s, args)] = ("final", *key)

    summarise(tasks, seeds, configs, runs_as, tunes, finals, final_seeds, default_seeds, args)


def label(config: tuple) -> str:
    kind, fitness, seeded = config
    return f"{NAMES[kind]} {SHORT[fitness]}" + (" seeded" if seeded else "")


def comparisons(configs: list[tuple]) -> list[tuple[tuple, tuple]]:
    """The pairs the question is about: each fitness against the paper's, each seeded tune
    against the same from random starts, and the GA against each other optimizer alike."""
    have = set(configs)
    pairs = []
    for kind, fitness, seeded in configs:
        if fitness != "inverse_epochs" and (kind, "inverse_epochs", seeded) in have:
            pairs.append(((kind, fitness, seeded), (kind, "inverse_epochs", seeded)))
    for kind, fitness, seeded in configs:
        if seeded and (kind, fitness, False) in have:
            pairs.append(((kind, fitness, True), (kind, fitness, False)))
    for kind, fitness, seeded in configs:
        if kind != "ga" and ("ga", fitness, seeded) in have:
            pairs.append((("ga", fitness, seeded), (kind, fitness, seeded)))
    return pairs


def summarise(tasks, seeds, configs, runs_as, tunes, finals, final_seeds, default_seeds, args):
    cap = args.final_epochs + 1

    def epochs(outcome: dict) -> float:
        e = outcome["epochs_to_target"]
        return float(e) if e is not None else float(cap)

    tune_rows, final_rows, improvement_rows = [], [], []
    pair_cells: dict[tuple, list[str]] = {pair: [] for pair in comparisons(configs)}
    for task in tasks:
        default_runs = [epochs(finals[(task, "{}", s)]) for s in default_seeds]
        table = {}
        for config in configs:
            kind, fitness, seeded = config
            groups, found, costs = [], 0, []
            for seed in seeds:
                tune = tunes[(task, *runs_as(config), seed)]
                record = chosen(tune, runs_as(config)[1] != fitness, args.max_epochs)
                records = records_of(tune)
                found += record["epochs_to_target"] is not None
                epochs_trained = sum(r["epochs_trained"] for r in records)
                wall = sum(r.get("wall_s") or 0.0 for r in records)
                costs.append((epochs_trained, wall))
                hp = json.dumps(record["hyperparams"], sort_keys=True)
                runs = [epochs(finals[(task, hp, s)]) for s in final_seeds]
                groups.append(runs)
                start = "defaults" if seeded else "random"
                tune_rows.append([task, kind, fitness, start, seed, record["index"],
                                  record["epochs_to_target"], record["fitness"], epochs_trained,
                                  round(wall, 1), hp])
                final_rows += [[task, kind, fitness, start, seed, s, r]
                               for s, r in zip(final_seeds, runs)]
            table[config] = (groups, found, costs)

        lo, hi = iqm_interval([[x] for x in default_runs])
        print(f"\n## {task}\n")
        print(f"The defaults on {len(default_seeds)} fresh seeds: IQM {iqm(default_runs):.1f} "
              f"[{lo:.1f}, {hi:.1f}] epochs, {sum(x < cap for x in default_runs)}/"
              f"{len(default_runs)} reached.\n")
        print("| tuner | fitness | start | tunes whose set reached in the tune | final runs that "
              "reached | IQM epochs [95 % CI] | P(beats the defaults) [95 % CI] | epochs trained "
              "per tune | core-s per tune |")
        print("|---|---|---|---|---|---|---|---|---|")
        for (kind, fitness, seeded), (groups, found, costs) in table.items():
            runs = [x for g in groups for x in g]
            lo, hi = iqm_interval(groups)
            means = [sum(g) / len(g) for g in groups]
            p = improvement(means, default_runs)
            plo, phi = improvement_interval(means, default_runs)
            print(f"| {NAMES[kind]} | {SHORT[fitness]} | {'defaults' if seeded else 'random'} | "
                  f"{found}/{len(groups)} | {sum(x < cap for x in runs)}/{len(runs)} | "
                  f"{iqm(runs):.1f} [{lo:.1f}, {hi:.1f}] | {p:.2f} [{plo:.2f}, {phi:.2f}] | "
                  f"{sum(c[0] for c in costs) / len(costs):.0f} | "
                  f"{sum(c[1] for c in costs) / len(costs):.0f} |")
        for a, b in pair_cells:
            xs = [sum(g) / len(g) for g in table[a][0]]
            ys = [sum(g) / len(g) for g in table[b][0]]
            p = improvement(xs, ys)
            lo, hi = improvement_interval(xs, ys)
            pair_cells[(a, b)].append(f"{p:.2f} [{lo:.2f}, {hi:.2f}]")
            improvement_rows.append([task, label(a), label(b), p, lo, hi])

    print("\n## Pairs\n")
    print("P(the first's tune gives a set that needs fewer final epochs than the second's), over "
          "tune seeds (each tune's mean over its final runs), ties half [95 % CI]:\n")
    print("| first | second | " + " | ".join(tasks) + " |")
    print("|---|---|" + "---|" * len(tasks))
    for (a, b), cells in pair_cells.items():
        print(f"| {label(a)} | {label(b)} | " + " | ".join(cells) + " |")

    write_csv(args.out / "tunes.csv", ["task", "optimizer", "fitness", "start", "tune_seed",
              "chosen_index", "tune_epochs_to_target", "tune_fitness", "epochs_trained", "wall_s",
              "hyperparams"], tune_rows)
    write_csv(args.out / "finals.csv", ["task", "optimizer", "fitness", "start", "tune_seed",
              "final_seed", "epochs_to_target_or_cap_plus_1"], final_rows)
    write_csv(args.out / "improvement.csv", ["task", "first", "second", "p", "low", "high"],
              improvement_rows)


def write_csv(path: Path, header: list[str], rows: list[list]) -> None:
    def cell(x) -> str:
        text = "" if x is None else str(x)
        return f'"{text.replace(chr(34), chr(34) * 2)}"' if ("," in text or '"' in text) else text
    path.write_text("\n".join(",".join(map(cell, row)) for row in [header, *rows]) + "\n")


if __name__ == "__main__":
    main()
