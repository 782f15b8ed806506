#!/usr/bin/env python3
"""What `gadrl serve` costs a running study: the same study run with and without a served,
watched page, alternately, and the server's own CPU time.

A watcher stands in for the page: it asks /api/study every 2 s, as the page does, and, for
each unit whose version changed, the charts and JSON the page would ask for then. Stdlib only.

    python3 benches/python/serve_cost.py --gadrl target/release/gadrl \
        --config configs/quickstart.toml --work /tmp/serve-cost --reps 2
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import threading
import time
import urllib.request


def cpu_seconds(pid):
    """User + system CPU seconds of a process (Linux /proc)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    ticks = os.sysconf("SC_CLK_TCK")
    return (int(fields[11]) + int(fields[12])) / ticks


def watch(base, stop, counts):
    seen = {}
    while not stop.is_set():
        try:
            study = json.load(urllib.request.urlopen(base + "api/study", timeout=30))
            counts["polls"] += 1
            for t in study["tunes"]:
                key = f"tune-{t['id']}"
                if seen.get(key) != t["version"]:
                    seen[key] = t["version"]
                    for path in (f"svg/tune/{t['id']}", f"api/tune/{t['id']}",
                                 f"svg/slice/{t['id']}", f"svg/parallel/{t['id']}"):
                        urllib.request.urlopen(base + path, timeout=30).read()
                        counts["charts"] += 1
            for g in study["finals"]:
                key = f"finals-{g['id']}"
                if seen.get(key) != g["version"]:
                    seen[key] = g["version"]
                    urllib.request.urlopen(base + f"svg/finals/{g['id']}", timeout=30).read()
                    counts["charts"] += 1
        except OSError:
            pass  # the study directory may not exist yet
        stop.wait(2.0)


def one_run(args, out, served):
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    server = None
    stop = threading.Event()
    counts = {"polls": 0, "charts": 0}
    watcher = None
    start = time.monotonic()
    own_cpu = time.process_time()  # this script's CPU: the watcher, once it runs
    study = subprocess.Popen(
        [args.gadrl, "run", args.config, "--out", out, "--quiet"] + args.extra,
        stdout=subprocess.DEVNULL,
    )
    if served:
        # The study writes experiment.json first; serve once it is there.
        while not os.path.exists(os.path.join(out, "experiment.json")):
            time.sleep(0.05)
        server = subprocess.Popen(
            [args.gadrl, "serve", out, "--port", str(args.port)],
            stderr=subprocess.DEVNULL,
        )
        time.sleep(0.3)
        watcher = threading.Thread(
            target=watch, args=(f"http://127.0.0.1:{args.port}/", stop, counts)
        )
        watcher.start()
    _, status, usage = os.wait4(study.pid, 0)
    wall = time.monotonic() - start
    study.returncode = os.waitstatus_to_exitcode(status)
    rc = study.returncode
    study_cpu = usage.ru_utime + usage.ru_stime
    server_cpu = None
    if served:
        stop.set()
        watcher.join()
        server_cpu = cpu_seconds(server.pid)
        counts["watcher_cpu"] = time.process_time() - own_cpu
        server.terminate()
        server.wait()
    if rc != 0:
        sys.exit(f"the study failed (exit {rc})")
    return wall, study_cpu, server_cpu, counts


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gadrl", default="target/release/gadrl")
    p.add_argument("--config", default="configs/quickstart.toml")
    p.add_argument("--work", default="/tmp/serve-cost")
    p.add_argument("--reps", type=int, default=2)
    p.add_argument("--port", type=int, default=8799)
    p.add_argument("extra", nargs="*", help="more `gadrl run` arguments (after --)")
    args = p.parse_args()
    rows = []
    for rep in range(args.reps):
        for served in (False, True):
            wall, study_cpu, cpu, counts = one_run(
                args, os.path.join(args.work, "study"), served
            )
            rows.append((rep, served, wall, cpu, counts, study_cpu))
            print(
                f"rep {rep} {'served+watched' if served else 'plain         '} "
                f"wall {wall:7.1f} s, study CPU {study_cpu:7.1f} s"
                + (f"  server CPU {cpu:5.2f} s, watcher CPU {counts['watcher_cpu']:5.2f} s, "
                   f"{counts['polls']} polls, {counts['charts']} charts" if served else ""),
                flush=True,
            )
    plain = [r[2] for r in rows if not r[1]]
    served = [r[2] for r in rows if r[1]]
    plain_cpu = [r[5] for r in rows if not r[1]]
    served_cpu = [r[5] for r in rows if r[1]]
    cpu = [r[3] for r in rows if r[1]]
    print(
        f"mean wall: plain {sum(plain) / len(plain):.1f} s, served "
        f"{sum(served) / len(served):.1f} s; study CPU plain {sum(plain_cpu) / len(plain_cpu):.1f}"
        f" s, served {sum(served_cpu) / len(served_cpu):.1f} s; server CPU "
        f"{sum(cpu) / len(cpu):.2f} s per study "
        f"({100 * sum(cpu) / sum(served):.2f} % of one core over the study's wall time)"
    )


if __name__ == "__main__":
    main()
