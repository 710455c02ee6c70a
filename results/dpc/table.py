"""Writes the loss table of results/dpc/README.md from the sweep's runs.csv (between the
`begin:loss` and `end:loss` markers), with the commit and machine that made it.

    python3 results/dpc/table.py results/dpc/loss/runs.csv results/dpc/README.md
    python3 results/dpc/table.py --check RUNS.csv results/dpc/README.md   # exit 1 if stale
"""

import csv
import platform
import statistics
import subprocess
import sys
from collections import defaultdict

METRICS = [
    ("pi_broken_s", "π broken, s", "{:.1f}"),
    ("collisions", "collisions", "{:.2f}"),
    ("min_separation_m", "closest approach, m", "{:.2f}"),
    ("formation_error_final_m", "slot error at the end, m", "{:.2f}"),
]


def table(runs_path):
    rows = list(csv.DictReader(open(runs_path)))
    groups = defaultdict(list)
    for r in rows:
        groups[(r["planner.kind"], float(r["channel.p"]))].append(r)
    head = "| planner | loss p | runs | " + " | ".join(f"{name} (median [min – max])" for _, name, _ in METRICS)
    head += " | runs that end > 1 m off a slot or goal |\n"
    head += "|---|---|---|" + "---|" * (len(METRICS) + 1) + "\n"
    body = ""
    for (kind, p), rs in sorted(groups.items()):
        cells = []
        for col, _, fmt in METRICS:
            v = sorted(float(r[col]) for r in rs)
            cells.append(f"{fmt.format(statistics.median(v))} [{fmt.format(v[0])} – {fmt.format(v[-1])}]")
        off = sum(1 for r in rs if max(float(r["formation_error_final_m"]), float(r["leader_goal_error_m"])) > 1.0)
        body += f"| {kind} | {p:.1f} | {len(rs)} | " + " | ".join(cells) + f" | {off} |\n"
    return head + body


def main(runs_path, readme_path, check=False):
    rows = table(runs_path)
    git = lambda *a: subprocess.run(["git", *a], capture_output=True, text=True).stdout.strip()
    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    if git("status", "--porcelain", "--untracked-files=no", "src", "scenarios"):
        commit += " with uncommitted changes to src/ or scenarios/"
    made = f"\nMade by `bash results/dpc/make.sh` at commit {commit} on {platform.machine()} ({platform.system()}).\n"
    text = open(readme_path).read()
    begin, end = "<!-- begin:loss", "<!-- end:loss -->"
    a = text.index(begin)
    a = text.index("-->", a) + 3
    b = text.index(end)
    if check:
        if rows not in text[a:b]:
            sys.exit(f"{readme_path}: the loss table is not the one {runs_path} gives; run bash results/dpc/make.sh")
        return
    open(readme_path, "w").write(text[:a] + "\n" + rows + made + text[b:])


if __name__ == "__main__":
    args = sys.argv[1:]
    check = args[:1] == ["--check"]
    main(*args[check:], check=check)
