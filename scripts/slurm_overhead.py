#!/usr/bin/env python3
"""Submission overhead of a tune run on the `slurm` executor, per submission (one per batch):
seconds from the executor getting the batch (just after the optimizer's ask) to its first
and to its last array task starting `gadrl evaluate`, from DIR/slurm/submissions.jsonl and
the tasks' output. "To the last" is the overhead of the whole batch only when every task
had a free slot (max_parallel and free CPUs ≥ the batch).

    python3 scripts/slurm_overhead.py results/<name>/tune
"""
import json
import pathlib
import re
import statistics
import sys


def main(tune: pathlib.Path) -> None:
    slurm = tune / "slurm"
    rows = []
    for line in (slurm / "submissions.jsonl").read_text().splitlines():
        s = json.loads(line)
        starts = []
        for k in range(len(s["indices"])):
            out = slurm / f"{s['array_job']}_{k}.out"
            m = re.search(r"starts at unix time ([0-9.]+)", out.read_text()) if out.exists() else None
            if m:
                starts.append(float(m.group(1)))
        if len(starts) == len(s["indices"]):
            rows.append((s["number"], len(starts), s["sbatch_s"],
                         min(starts) - s["handed_at"], max(starts) - s["handed_at"]))
    print("| submission | tasks | sbatch (s) | to first start (s) | to last start (s) |")
    print("|---|---|---|---|---|")
    for n, k, sb, first, last in rows:
        print(f"| {n} | {k} | {sb:.3f} | {first:.2f} | {last:.2f} |")
    if rows:
        print(f"median to last start: {statistics.median(r[4] for r in rows):.2f} s "
              f"over {len(rows)} submissions")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1]))
