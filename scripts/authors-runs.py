#!/usr/bin/env python3
"""The per-run values behind the paper's Tables 5-8, from the authors' spreadsheet, as data.

    scripts/authors-runs.py [--mirror GIT_DIR] [--xlsx FILE] [--out data/sehgal2022-runs.toml]

Reads `Experiments/Gym env analysis.xlsx` of the authors' repository
(https://github.com/aralab-unr/ga-drl-aubo-ara-lab) with openpyxl and writes
`data/sehgal2022-runs.toml`: per table (episodes, running_time, steps, epochs), method
(ddpg_her, ga_ddpg_her, ppo, a2c, ddpg) and task (FetchPickAndPlace, ..., AuboReach) the 10
per-run values the table's cell averages, and the spreadsheet cells they are read from. Only
numbers are taken from the spreadsheet; nothing else of the repository is copied.

The workbook is read from a local git mirror of the repository (`git show HEAD:<path>`; the
commit is recorded in the output) unless `--xlsx` names a copy, when `--commit` must say which
commit it is. openpyxl is not in the test venv by default; install it with

    target/gadrl-test-venv/bin/python -m pip install openpyxl

How the sheet is laid out (one sheet, `Sheet1`): a block per task or per baseline and task,
its label in a cell (`fetch-reach`, `fetch-push`, `fetch-slide`, `pick-place`, `aubo`,
`door opener`: DDPG+HER and GA+DDPG+HER side by side; `a2c_fetchreach`, `ddpg_dooropen`,
`ppo_auboreach`, ...: one baseline), the column names on the label's row, the 10 runs on the
10 rows below it, then a row of averages. A block labelled `new <label>` (DDPG's FetchSlide and
PickAndPlace, PPO's FetchSlide, at their larger budgets) stands beside the earlier block of
that label and replaces it: the tables print the new blocks' values.

Each list's mean is checked against the table's cell in `data/sehgal2022.toml`, to the digits
the cell is printed with; a cell that differs must be one the data file lists as inconsistent
(a non-"text" entry of `[[inconsistencies]]` naming its table, method and task), and the
differences are printed. The output depends only on the workbook: a rerun writes the same file.
"""
import argparse
import io
import math
import os
import subprocess
import sys
import tomllib

import openpyxl

REPO_URL = "https://github.com/aralab-unr/ga-drl-aubo-ara-lab"
XLSX_PATH = "Experiments/Gym env analysis.xlsx"
DEFAULT_MIRROR = "/work/.mirror/aralab-unr+ga-drl-aubo-ara-lab/repo"
RUNS = 10

TABLES = ["episodes", "running_time", "steps", "epochs"]
METHODS = ["ddpg_her", "ga_ddpg_her", "ppo", "a2c", "ddpg"]
TASKS = ["FetchPickAndPlace", "FetchPush", "FetchReach", "FetchSlide", "DoorOpening", "AuboReach"]

# The DDPG+HER / GA+DDPG+HER blocks: label -> task; column name (lowercase, no spaces) ->
# (table, method).
HER_BLOCKS = {
    "fetch-reach": "FetchReach",
    "fetch-push": "FetchPush",
    "fetch-slide": "FetchSlide",
    "pick-place": "FetchPickAndPlace",
    "aubo": "AuboReach",
    "door opener": "DoorOpening",
}
HER_COLUMNS = {
    "defaultparams(ep)": ("episodes", "ddpg_her"),
    "gaparams(ep)": ("episodes", "ga_ddpg_her"),
    "defaultruntime(s)": ("running_time", "ddpg_her"),
    "garuntime(s)": ("running_time", "ga_ddpg_her"),
    "totalsteps(def)": ("steps", "ddpg_her"),
    "totalsteps(ga)": ("steps", "ga_ddpg_her"),
    "epoch(def)": ("epochs", "ddpg_her"),
    "epoch(ga)": ("epochs", "ga_ddpg_her"),
}
# The baselines' blocks: `<method>_<task>`; column name -> table.
BASELINE_METHODS = {"a2c": "a2c", "ddpg": "ddpg", "ppo": "ppo"}
BASELINE_TASKS = {
    "fetchpickplace": "FetchPickAndPlace",
    "fetchpush": "FetchPush",
    "fetchreach": "FetchReach",
    "fetchslide": "FetchSlide",
    "dooropen": "DoorOpening",
    "auboreach": "AuboReach",
}
BASELINE_COLUMNS = {
    "episodes": "episodes",
    "runtime": "running_time",
    "totalsteps": "steps",
    "epochs": "epochs",
}
IGNORED_COLUMNS = {"testnumber"}


def norm(text):
    return "".join(str(text).lower().split())


def block_of(label):
    """(new, columns) for a block label, columns mapping a column name to (table, method);
    None for a cell that is no block label."""
    text = " ".join(str(label).lower().split())
    new = text.startswith("new ")
    if new:
        text = text[4:]
    if text in HER_BLOCKS:
        task = HER_BLOCKS[text]
        return new, {c: (t, m, task) for c, (t, m) in HER_COLUMNS.items()}
    method, _, task = text.partition("_")
    if method in BASELINE_METHODS and task in BASELINE_TASKS:
        m, t = BASELINE_METHODS[method], BASELINE_TASKS[task]
        return new, {c: (table, m, t) for c, table in BASELINE_COLUMNS.items()}
    return None


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def read_blocks(ws):
    """{(table, method, task): (range, values)} of every block of the sheet."""
    labels = []
    for row in ws.iter_rows():
        for c in row:
            if isinstance(c.value, str) and block_of(c.value) is not None:
                labels.append(c)
    read = {}
    for lab in labels:
        new, columns = block_of(lab.value)
        # The block's columns: right of its label up to the next label on the row.
        stop = min(
            [o.column for o in labels if o.row == lab.row and o.column > lab.column],
            default=ws.max_column + 1,
        )
        for col in range(lab.column + 1, stop):
            name = ws.cell(lab.row, col).value
            if name is None or norm(name) in IGNORED_COLUMNS:
                continue
            if norm(name) not in columns:
                sys.exit(f"{ws.cell(lab.row, col).coordinate}: unknown column {name!r} of {lab.value!r}")
            cells = [ws.cell(lab.row + 1 + i, col) for i in range(RUNS)]
            for c in cells:
                if not is_number(c.value):
                    sys.exit(f"{c.coordinate}: {c.value!r} is no number (block {lab.value!r})")
            if is_number(ws.cell(lab.row + 1 + RUNS, col).value):
                sys.exit(f"block {lab.value!r} column {name!r}: more than {RUNS} runs")
            span = f"{cells[0].coordinate}:{cells[-1].coordinate}"
            read.setdefault(columns[norm(name)], []).append((new, span, [float(c.value) for c in cells]))
    found = {}
    for key, entries in read.items():
        # A `new` block replaces the earlier one of its label; anything else read twice is
        # an error.
        newer = [e for e in entries if e[0]]
        chosen = newer if newer else entries
        if len(chosen) != 1:
            sys.exit(f"{key} read {len(chosen)} times: {[e[1] for e in chosen]}")
        found[key] = (chosen[0][1], chosen[0][2])
    return found


def decimals(x):
    """The decimals `x` is printed with in the data file (its shortest repr)."""
    text = repr(float(x))
    if "e" in text:
        return 0
    whole, _, frac = text.partition(".")
    return 0 if frac == "0" else len(frac)


def matches(mean, cell):
    return abs(mean - cell) <= 0.5 * 10 ** -decimals(cell) + 1e-9 * max(abs(cell), 1.0)


def doubted(paper, table, method, task):
    return [
        x
        for x in paper.get("inconsistencies", [])
        if x.get("kind") != "text"
        and x.get("table") == table
        and x.get("method") == method
        and x.get("task") == task
    ]


def number(v):
    text = repr(float(v))
    assert math.isfinite(v) and float(text) == v
    return text


def render(found, commit):
    out = io.StringIO()
    w = out.write
    w("# The per-run values behind Tables 5-8 of Sehgal, Ward, La, Louis, arXiv:2204.03656 (2022)\n")
    w("# (data/sehgal2022.toml holds the tables' cells; this file the runs each cell averages).\n")
    w("#\n")
    w(f"# Source: the authors' repository {REPO_URL},\n")
    w(f"# file `{XLSX_PATH}` (sheet Sheet1), commit {commit}.\n")
    w("# Numbers only, read with openpyxl by scripts/authors-runs.py, which writes this file (do not\n")
    w("# edit it by hand; rerun the script). `cells` names the spreadsheet cells of each list, in\n")
    w("# run order. Where the sheet holds an earlier and a `new` block of one method and task (DDPG\n")
    w("# FetchSlide and FetchPickAndPlace, PPO FetchSlide), the new block's runs are the ones the\n")
    w("# tables print. The AuboReach block holds 10 runs: the first 10 of the 20 in the authors'\n")
    w("# Experiments/Execution 47 for DDPG+HER and GA+DDPG+HER.\n")
    w("#\n")
    w("# Each list's mean is the table's cell to the digits it is printed with, except the cells\n")
    w("# data/sehgal2022.toml lists as inconsistent (read by gadrl_study::paper_runs, whose tests\n")
    w("# check this). Values are as the spreadsheet holds them, errors included (PPO FetchReach run\n")
    w("# 3's 30,152 steps, a dropped digit of 305,152, is shipped as read).\n")
    w("\n")
    w("schema_version = 1\n\n")
    w("[source]\n")
    w(f'repository = "{REPO_URL}"\n')
    w(f'path = "{XLSX_PATH}"\n')
    w('sheet = "Sheet1"\n')
    w(f'commit = "{commit}"\n')
    w(f"runs = {RUNS}\n")
    for table in TABLES:
        for method in METHODS:
            w(f"\n[runs.{table}.{method}]\n")
            for task in TASKS:
                span, values = found[(table, method, task)]
                vals = ", ".join(number(v) for v in values)
                w(f'{task} = {{ cells = "{span}", values = [{vals}] }}\n')
    return out.getvalue()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mirror", default=DEFAULT_MIRROR, help="git dir of the authors' repository")
    ap.add_argument("--xlsx", help="a copy of the workbook instead of the mirror's")
    ap.add_argument("--commit", help="the commit the --xlsx copy is of")
    ap.add_argument("--out", default=None, help="output path (default data/sehgal2022-runs.toml)")
    ap.add_argument("--paper", default=None, help="the tables' data file (default data/sehgal2022.toml)")
    args = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out_path = args.out or os.path.join(root, "data", "sehgal2022-runs.toml")
    paper_path = args.paper or os.path.join(root, "data", "sehgal2022.toml")

    if args.xlsx:
        if not args.commit:
            sys.exit("--xlsx needs --commit")
        blob, commit = open(args.xlsx, "rb").read(), args.commit
    else:
        git = ["git", "-C", args.mirror]
        commit = subprocess.run(git + ["rev-parse", "HEAD"], check=True, capture_output=True, text=True).stdout.strip()
        blob = subprocess.run(git + ["show", f"{commit}:{XLSX_PATH}"], check=True, capture_output=True).stdout
    wb = openpyxl.load_workbook(io.BytesIO(blob), data_only=False)
    if wb.sheetnames != ["Sheet1"]:
        sys.exit(f"sheets {wb.sheetnames}: expected one, Sheet1")
    found = read_blocks(wb["Sheet1"])
    missing = [(t, m, k) for t in TABLES for m in METHODS for k in TASKS if (t, m, k) not in found]
    if missing:
        sys.exit(f"no runs for {missing}")

    with open(paper_path, "rb") as f:
        paper = tomllib.load(f)
    bad = []
    for table in TABLES:
        for method in METHODS:
            for task in TASKS:
                span, values = found[(table, method, task)]
                mean = sum(values) / len(values)
                cell = paper["tables"][table]["values"][method][task]
                if matches(mean, cell):
                    continue
                listed = doubted(paper, table, method, task)
                print(
                    f"{table}.{method}.{task} ({span}): mean {mean!r}, table {cell!r}"
                    + (" (listed as inconsistent)" if listed else " NOT LISTED"),
                    file=sys.stderr,
                )
                if not listed:
                    bad.append((table, method, task))
    if bad:
        sys.exit(f"means differ from cells not listed as inconsistent: {bad}")

    text = render(found, commit)
    with open(out_path, "w", encoding="utf-8") as f:
        f.write(text)
    print(f"wrote {out_path}: {len(found)} lists of {RUNS} runs", file=sys.stderr)


if __name__ == "__main__":
    main()
