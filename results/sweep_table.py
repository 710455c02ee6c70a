"""Writes a table of a sweep's runs.csv into a README block, between `<!-- begin:NAME` and
`<!-- end:NAME -->`: one row per value (or pair of values) of the `--by` keys, each metric
as median [min – max] over the replications (the metrics are skewed; NaN values, such as a
settle time that never came, are counted apart), with the commit and machine that made it.

    python3 results/sweep_table.py RUNS.csv README.md NAME --by KEY[,KEY] \\
        --metric COLUMN[=LABEL] ... [--off COLUMN,COLUMN=LIMIT] [--check]

`--off` adds a column counting the runs in which any of those columns exceeds LIMIT.
`--check` writes nothing and exits 1 if the block's table is not the one RUNS.csv gives
(the blocks themselves are read and written by results/block.py).
"""

import argparse
import csv
import math
import platform
import statistics
import subprocess
import sys
from collections import defaultdict

import block


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def fmt(x):
    """Three significant digits, as a reader compares them."""
    if math.isnan(x):
        return "–"
    if x == 0 or (x == int(x) and abs(x) >= 1):
        return f"{x:g}"
    digits = max(0, 2 - int(math.floor(math.log10(abs(x)))))
    return f"{x:.{digits}f}"


def sort_key(values):
    return tuple((0, number(v), "") if not math.isnan(number(v)) else (1, 0.0, v) for v in values)


def table(runs_path, by, metrics, off):
    rows = [r for r in csv.DictReader(open(runs_path)) if r["status"] == "ok"]
    groups = defaultdict(list)
    for r in rows:
        groups[tuple(r[k] for k in by)].append(r)
    head = "| " + " | ".join(by) + " | runs | "
    head += " | ".join(f"{label} (median [min – max])" for _, label in metrics)
    if off:
        head += f" | runs with {' or '.join(off[0])} > {off[1]:g}"
    head += " |\n|" + "---|" * (len(by) + 1 + len(metrics) + (1 if off else 0)) + "\n"
    body = ""
    for key in sorted(groups, key=sort_key):
        rs = groups[key]
        cells = []
        for col, _ in metrics:
            v = [number(r[col]) for r in rs]
            finite = sorted(x for x in v if not math.isnan(x))
            nan = len(v) - len(finite)
            cell = f"{fmt(statistics.median(finite))} [{fmt(finite[0])} – {fmt(finite[-1])}]" if finite else "–"
            if nan:
                cell += f" ({nan} none)"
            cells.append(cell)
        if off:
            cols, limit = off
            cells.append(str(sum(1 for r in rs if any(number(r[c]) > limit for c in cols))))
        body += "| " + " | ".join(key) + f" | {len(rs)} | " + " | ".join(cells) + " |\n"
    return head + body


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("readme")
    ap.add_argument("name")
    ap.add_argument("--by", required=True)
    ap.add_argument("--metric", action="append", default=[])
    ap.add_argument("--off")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    metrics = [tuple(m.split("=", 1)) if "=" in m else (m, m) for m in a.metric]
    off = None
    if a.off:
        cols, limit = a.off.rsplit("=", 1)
        off = (cols.split(","), float(limit))
    rows = table(a.runs, a.by.split(","), metrics, off)
    if a.check:
        if rows not in block.body(a.readme, a.name):
            block.stale(a.readme, a.name)
        return
    git = lambda *args: subprocess.run(["git", *args], capture_output=True, text=True).stdout.strip()
    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    if git("status", "--porcelain", "--untracked-files=no", "src", "scenarios"):
        commit += " with uncommitted changes to src/ or scenarios/"
    block.write(a.readme, a.name, rows + f"\nMade at commit {commit} on {platform.machine()} ({platform.system()}).\n")


if __name__ == "__main__":
    main()
