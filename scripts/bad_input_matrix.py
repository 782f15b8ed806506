#!/usr/bin/env python3
"""Runs gadrl on a matrix of bad inputs and tallies how each was refused.

Every case must exit 2, print one message naming what is wrong (the key path or flag given
with the case), write nothing (the working directory and any results directory are compared
before and after) and never panic. Usage:

    cargo build --release && python3 scripts/bad_input_matrix.py [path/to/gadrl]

Prints one line per case that broke a rule, then the totals; exits 1 if any did.
"""
import hashlib
import os
import subprocess
import sys
import tempfile

GADRL = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "target/release/gadrl")
OBJ = '[objective]\ntype = "synthetic_epochs"\n'
TRAIN = '[objective]\ntype = "train"\ntask = { type = "point_reach" }\nagent = { type = "ddpg_her", hidden = [8] }\n'


def tune(tune_body, objective=OBJ):
    return "[tune]\n" + tune_body + "\n" + objective


def train_obj(agent="", task='{ type = "point_reach" }'):
    return f'[objective]\ntype = "train"\ntask = {task}\nagent = {{ type = "ddpg_her", hidden = [8]{agent} }}\n'


# (name, tune-file text or None, extra args, text the message must contain)
TUNE_CASES = [
    ("unknown [tune] key", tune('nmae = "x"'), "tune.nmae"),
    ("unknown top-level table", tune("") + "[tunes]\n", "tunes"),
    ("wrong type max_epochs", tune('max_epochs = "ten"'), "tune.max_epochs"),
    ("max_epochs 0", tune("max_epochs = 0"), "tune.max_epochs"),
    ("max_epochs huge", tune("max_epochs = 1000000000"), "tune.max_epochs"),
    ("negative seed", tune("seed = -1"), "tune.seed"),
    ("seeds_per_evaluation 0", tune("seeds_per_evaluation = 0"), "tune.seeds_per_evaluation"),
    ("seeds_per_evaluation huge", tune("seeds_per_evaluation = 1000000000"), "tune.seeds_per_evaluation"),
    ("threads 0", tune("threads = 0"), "tune.threads"),
    ("name empty", tune('name = ""'), "tune.name"),
    ("name ..", tune('name = ".."'), "tune.name"),
    ("name with slash", tune('name = "a/b"'), "tune.name"),
    ("name with backslash", tune('name = "a\\\\b"'), "tune.name"),
    ("unknown optimizer", tune('optimizer = { type = "cmaes" }'), "cmaes"),
    ("optimizer field typo", tune('optimizer = { type = "ga", popsize = 3 }'), "popsize"),
    ("population 0", tune('optimizer = { type = "ga", population = 0 }'), "tune.optimizer.population"),
    ("population 1", tune('optimizer = { type = "ga", population = 1 }'), "tune.optimizer.population"),
    ("population 2^40", tune('optimizer = { type = "ga", population = 1099511627776 }'), "tune.optimizer.population"),
    ("generations 0", tune('optimizer = { type = "ga", generations = 0 }'), "tune.optimizer.generations"),
    ("generations 2^40", tune('optimizer = { type = "ga", generations = 1099511627776 }'), "tune.optimizer.generations"),
    ("children 0", tune('optimizer = { type = "ga", children_per_generation = 0 }'), "tune.optimizer.children_per_generation"),
    ("children 2^40", tune('optimizer = { type = "ga", children_per_generation = 1099511627776 }'), "tune.optimizer.children_per_generation"),
    ("selective pressure 3", tune('optimizer = { type = "ga", selective_pressure = 3.0 }'), "tune.optimizer.selective_pressure"),
    ("mutation 1.5", tune('optimizer = { type = "ga", mutation_rate = 1.5 }'), "tune.optimizer.mutation_rate"),
    ("mutation -0.1", tune('optimizer = { type = "ga", mutation_rate = -0.1 }'), "tune.optimizer.mutation_rate"),
    ("crossover 2", tune('optimizer = { type = "ga", crossover_rate = 2.0 }'), "tune.optimizer.crossover_rate"),
    ("elites = population", tune('optimizer = { type = "ga", scheme = "generational", population = 4, elites = 4 }'), "tune.optimizer.elites"),
    ("unknown scheme", tune('optimizer = { type = "ga", scheme = "island" }'), "island"),
    ("random_search 0", tune('optimizer = { type = "random_search", evaluations = 0 }'), "tune.optimizer.evaluations"),
    ("random_search 1e11", tune('optimizer = { type = "random_search", evaluations = 100000000000 }'), "tune.optimizer.evaluations"),
    ("random_search batch 0", tune('optimizer = { type = "random_search", batch = 0 }'), "tune.optimizer.batch"),
    ("grid points 0", tune('optimizer = { type = "grid", points = 0 }'), "tune.optimizer.points"),
    ("grid points 1e9", tune('optimizer = { type = "grid", points = 1000000000 }'), "tune.optimizer.points"),
    ("unknown fitness", tune('fitness = { type = "speed" }'), "speed"),
    ("stop threshold 2", tune('stop = { rule = "first_reach", threshold = 2.0 }'), "tune.stop.threshold"),
    ("stop threshold -1", tune('stop = { rule = "first_reach", threshold = -1.0 }'), "tune.stop.threshold"),
    ("consecutive n 0", tune('stop = { rule = "consecutive", n = 0, threshold = 1.0 }'), "tune.stop.n"),
    ("unknown stop rule", tune('stop = { rule = "last", threshold = 1.0 }'), "last"),
    ("stop without threshold", tune('stop = { rule = "first_reach" }'), "threshold"),
    ("unknown space preset", tune('space = "paper7"'), "paper7"),
    ("space low >= high", tune('space = [{ key = "gamma", low = 0.9, high = 0.9 }]'), "tune.space"),
    ("space NaN-free inf", tune('space = [{ key = "gamma", low = 0.0, high = inf }]'), "tune.space"),
    ("log space low 0", tune('space = [{ key = "critic_lr", low = 0.0, high = 0.1, scale = "log" }]'), "tune.space"),
    ("space bits 0", tune('space = [{ key = "gamma", low = 0.0, high = 0.9, bits = 0 }]'), "tune.space"),
    ("space bits 40", tune('space = [{ key = "gamma", low = 0.0, high = 0.9, bits = 40 }]'), "tune.space"),
    ("space resolution -1", tune('space = [{ key = "gamma", low = 0.0, high = 0.9, resolution = -1.0 }]'), "tune.space"),
    ("space unknown field", tune('space = [{ key = "gamma", low = 0.0, hi = 0.9 }]'), "hi"),
    ("space unknown scale", tune('space = [{ key = "gamma", low = 0.1, high = 0.9, scale = "exp" }]'), "exp"),
    ("space wrong type", tune("space = 3"), "tune.space"),
    ("unknown encoding", tune('encoding = "gray"'), "gray"),
    ("paper encoding on paper4", tune('space = "paper4"\nencoding = "paper"'), "tune.encoding"),
    ("paper encoding on log space", tune('space = "recommended"\nencoding = "paper"'), "tune.encoding"),
    ("missing objective", "[tune]\n", "objective"),
    ("unknown objective", tune("", '[objective]\ntype = "magic"\n'), "magic"),
    ("objective field typo", tune("", OBJ + "base = 3\n"), "objective.base"),
    ("train without task", tune("", '[objective]\ntype = "train"\nagent = { type = "ddpg_her" }\n'), "task"),
    ("train without agent", tune("", '[objective]\ntype = "train"\ntask = { type = "point_reach" }\n'), "agent"),
    ("unknown task", tune("", train_obj(task='{ type = "fetch_teleport" }')), "fetch_teleport"),
    ("task field typo", tune("", train_obj(task='{ type = "point_reach", dimm = 3 }')), "dimm"),
    ("task dim 0", tune("", train_obj(task='{ type = "point_reach", dim = 0 }')), "dim"),
    ("task reward medium", tune("", train_obj(task='{ type = "point_reach", reward = "medium" }')), "medium"),
    ("unknown agent", tune("", '[objective]\ntype = "train"\ntask = { type = "point_reach" }\nagent = { type = "sac" }\n'), "sac"),
    ("agent gamma 1", tune("", train_obj(", gamma = 1.0")), "gamma"),
    ("agent polyak 2", tune("", train_obj(", polyak = 2.0")), "polyak"),
    ("agent hidden []", tune("", train_obj().replace("hidden = [8]", "hidden = []")), "hidden"),
    ("agent hidden [0]", tune("", train_obj().replace("hidden = [8]", "hidden = [0]")), "hidden"),
    ("agent hidden huge", tune("", train_obj().replace("hidden = [8]", "hidden = [100000000]")), "hidden"),
    ("agent batch 0", tune("", train_obj(", batch_size = 0")), "batch_size"),
    ("agent buffer 1e12", tune("", train_obj(", buffer_size = 1000000000000")), "buffer_size"),
    ("agent workers 0", tune("", train_obj(", workers = 0")), "workers"),
    ("agent workers 1000", tune("", train_obj(", workers = 1000")), "workers"),
    ("agent max_u -1", tune("", train_obj(", max_u = -1.0")), "max_u"),
    ("agent noise -1", tune("", train_obj(", noise_eps = -1.0")), "noise_eps"),
    ("agent lr -1", tune("", train_obj(", critic_lr = -1.0")), "critic_lr"),
    ("agent her.k -1", tune("", train_obj(', her = { strategy = "future", k = -1.0 }')), "her"),
    ("agent her strategy", tune("", train_obj(', her = { strategy = "past", k = 4.0 }')), "past"),
    ("agent field typo", tune("", train_obj(", gama = 0.9")), "gama"),
    ("space key not on agent", tune('space = [{ key = "polyakk", low = 0.5, high = 1.0 }]', TRAIN), "polyakk"),
    ("space gamma high 1.5", tune('space = [{ key = "gamma", low = 0.9, high = 1.5 }]', TRAIN), "space[0].high"),
    ("space polyak low -1", tune('space = [{ key = "polyak", low = -1.0, high = 0.9 }]', TRAIN), "space[0].low"),
    ("test episodes 0", tune("", TRAIN + "n_test_episodes = 0\n"), "n_test_episodes"),
    ("toml syntax error", "[tune\nname = 1\n", "bad.toml"),
    ("empty file", "", "tune"),
    ("binary garbage", "\x00\x01\x02\xff", "bad.toml"),
]

# (name, args, text the message must contain); run in an empty directory.
ARG_CASES = [
    ("missing tune file", ["tune", "missing.toml"], "missing.toml"),
    ("tune file is a directory", ["tune", "."], "."),
    ("resume nothing", ["tune", "ok.toml", "--resume", "--out", "nothing"], "--resume"),
    ("out under a file", ["tune", "ok.toml", "--out", "file/x"], "--out"),
    ("train unknown task", ["train", "--task", "nope", "--agent", "ddpg_her"], "nope"),
    ("train unknown agent", ["train", "--task", "point_reach", "--agent", "nope"], "nope"),
    ("train --set no =", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--set", "gamma"], "gamma"),
    ("train --set unknown key", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--set", "gama=0.9"], "gama"),
    ("train --set wrong type", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--set", "gamma=\"x\""], "gamma"),
    ("train --set bad value", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--set", "gamma=1.5"], "gamma"),
    ("train --set workers 0", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--set", "workers=0"], "workers"),
    ("train --task-set bad", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--task-set", "dim=0"], "dim"),
    ("train --stop empty", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--stop", ""], "stop"),
    ("train --stop bad rule", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--stop", "last:0.5"], "stop"),
    ("train --stop threshold", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--stop", "first_reach:1.5"], "stop"),
    ("train --stop n 0", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--stop", "consecutive:0:1.0"], "stop"),
    ("train --stop n float", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--stop", "consecutive:2.5:1.0"], "stop"),
    ("train --max-epochs 0", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--max-epochs", "0"], "max-epochs"),
    ("train --seed -1", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--seed", "-1"], "-1"),
    ("train --out under a file", ["train", "--task", "point_reach", "--agent", "ddpg_her", "--out", "file/x"], "--out"),
    ("golden unknown task", ["golden", "record", "--task", "nope", "--out", "g"], "nope"),
    ("golden bad seeds", ["golden", "record", "--task", "point_reach", "--seeds", "a,b", "--out", "g"], "seeds"),
    ("golden missing fixture", ["golden", "compare", "--task", "point_reach", "--fixture", "missing.json"], "missing.json"),
    ("golden garbage fixture", ["golden", "compare", "--task", "point_reach", "--fixture", "file"], "file"),
    ("unknown subcommand", ["fly"], "fly"),
]


def snapshot(root):
    state = {}
    for d, _, files in os.walk(root):
        for f in files:
            p = os.path.join(d, f)
            with open(p, "rb") as fh:
                state[os.path.relpath(p, root)] = hashlib.sha1(fh.read()).hexdigest()
        state.setdefault(os.path.relpath(d, root) + "/", "dir")
    return state


def run(args, cwd):
    before = snapshot(cwd)
    p = subprocess.run([GADRL] + args, cwd=cwd, capture_output=True, text=True,
                       errors="replace", timeout=120)
    return p, snapshot(cwd) != before


def check(name, p, wrote, needle, tally):
    problems = []
    if p.returncode != 2:
        problems.append(f"exit {p.returncode}")
    if needle not in p.stderr:
        problems.append(f"message lacks {needle!r}")
    if wrote:
        problems.append("files written")
    if "panicked" in p.stderr:
        problems.append("panic")
    tally["cases"] += 1
    tally["exit 2"] += p.returncode == 2
    tally["names it"] += needle in p.stderr
    tally["wrote files"] += wrote
    tally["panics"] += "panicked" in p.stderr
    if problems:
        print(f"{name}: {', '.join(problems)}\n    {p.stderr.strip()[:300]}")


def main():
    tally = {"cases": 0, "exit 2": 0, "names it": 0, "wrote files": 0, "panics": 0}
    for name, text, needle in TUNE_CASES:
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "bad.toml"), "w", encoding="utf-8", errors="replace") as f:
                f.write(text)
            p, wrote = run(["tune", "bad.toml", "--quiet"], d)
            check(name, p, wrote, needle, tally)
    for name, args, needle in ARG_CASES:
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "ok.toml"), "w") as f:
                f.write(tune(""))
            open(os.path.join(d, "file"), "w").close()
            p, wrote = run(args, d)
            check(name, p, wrote, needle, tally)
    print(", ".join(f"{k}: {v}" for k, v in tally.items()))
    ok = tally["exit 2"] == tally["names it"] == tally["cases"] and not (
        tally["wrote files"] or tally["panics"])
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
