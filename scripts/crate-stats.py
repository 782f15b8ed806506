#!/usr/bin/env python3
"""Lines per crate, functions over a length, and our crates' dependency edges.

    scripts/crate-stats.py [--over 80] [--root DIR]

Lines are non-test source lines of each crate's `src/` (a file's `#[cfg(test)]` module and
`tests.rs` files left out; blank and comment lines counted). A function's length runs from its
`fn` line to its closing brace. The edges are the normal (non-dev) dependencies among the
workspace's crates, from `cargo metadata`.
"""
import argparse
import json
import os
import re
import subprocess

FN = re.compile(r'\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?(extern\s+"[^"]*"\s+)?fn\s+(\w+)')


def code_lines(path):
    """The file's lines before its `#[cfg(test)]` module."""
    lines = open(path, encoding="utf-8").read().split("\n")
    for i, line in enumerate(lines):
        if re.match(r"\s*#\[cfg\(test\)\]", line):
            return lines[:i]
    return lines


def strip(line):
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return re.sub(r"//.*", "", line)


def functions(lines):
    """(name, first line, length) of each function with a body."""
    out = []
    for i, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        depth, started = 0, False
        for j in range(i, len(lines)):
            s = strip(lines[j])
            if not started and s.rstrip().endswith(";"):
                break
            for ch in s:
                if ch == "{":
                    depth, started = depth + 1, True
                elif ch == "}":
                    depth -= 1
            if started and depth == 0:
                out.append((m.group(7), i + 1, j - i + 1))
                break
    return out


def rust_files(src):
    for dirpath, dirnames, filenames in os.walk(src):
        dirnames[:] = [d for d in dirnames if d not in ("tests", "target")]
        for f in filenames:
            if f.endswith(".rs") and f != "tests.rs":
                yield os.path.join(dirpath, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--over", type=int, default=80)
    ap.add_argument("--root", default=".")
    args = ap.parse_args()
    meta = json.loads(subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps", "--offline"],
        cwd=args.root, check=True, capture_output=True, text=True).stdout)
    ours = {p["name"] for p in meta["packages"]}
    long_fns, total = [], 0
    print("| crate | lines |\n|---|---:|")
    for p in sorted(meta["packages"], key=lambda p: p["manifest_path"]):
        src = os.path.join(os.path.dirname(p["manifest_path"]), "src")
        n = 0
        for path in rust_files(src):
            lines = code_lines(path)
            n += len(lines)
            rel = os.path.relpath(path, args.root)
            long_fns += [(length, rel, name, at) for name, at, length in functions(lines)
                         if length > args.over]
        total += n
        print(f"| {p['name']} | {n} |")
    print(f"| all | {total} |\n")
    long_fns.sort(reverse=True)
    print(f"{len(long_fns)} functions over {args.over} lines:")
    for length, rel, name, at in long_fns:
        print(f"  {length:4} {rel}:{at} {name}")
    print("\ndependency edges (normal):")
    for p in sorted(meta["packages"], key=lambda p: p["name"]):
        deps = sorted({d["name"] for d in p["dependencies"]
                       if d["kind"] is None and d["name"] in ours})
        print(f"  {p['name']} -> {', '.join(deps) if deps else '(none)'}")


if __name__ == "__main__":
    main()
