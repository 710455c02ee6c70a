"""Writes a table of one scenario run once per seed for each row of overrides into a README
block (between `<!-- begin:NAME` and `<!-- end:NAME -->`): each metric as median [IQR] over
the seeds, and every row tested against the first (the same seeds, so paired), as
results/sweep_table.py writes a sweep's: the runs go into a runs.csv with one swept key,
`overrides`, for `shoal table`.

    python3 results/runs_table.py [--bin SHOAL] SCENARIO README.md NAME [--seeds N] [--set KEY=VALUE ...] \\
        --metric COLUMN[=LABEL] ... [--test COLUMN ...] [--off COLUMNS=LIMIT[=LABEL] ...] [--check] < ROWS

Each line of ROWS is a set of space-separated key=value overrides (--set) for one row, or
`none` for the scenario as it is; `--set` overrides every row's runs without naming them in
the table. The runs use seeds 1 to N (default 30). Run from the repository root.
"""

import argparse
import csv
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import sweep_table


def run(binary, scenario, common, overrides, seed, tmp):
    out = os.path.join(tmp, f"{seed}-{overrides}".replace("/", "_").replace(" ", "_"))
    args = [binary, "run", scenario, "--out", out, "--set", f"seed={seed}"]
    for kv in common + ([] if overrides == "none" else overrides.split()):
        args += ["--set", kv]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: the run diverged, and says so in its summary
        sys.exit(f"{' '.join(args)}: {done.stderr.strip()}")
    row = next(csv.DictReader(open(os.path.join(out, "summary.csv"))))
    row["overrides"] = overrides
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    sweep_table.arguments(ap)
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    metrics, offs = sweep_table.options(a)
    rows = [line.strip() for line in sys.stdin if line.strip()]
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(os.cpu_count()) as pool:
        jobs = [(r, s) for r in rows for s in range(1, a.seeds + 1)]
        runs = list(pool.map(lambda j: run(a.bin, a.scenario, a.set, j[0], j[1], tmp), jobs))
        # The runs as a sweep's runs.csv (one swept key, `overrides`; replication k on seed
        # k + 1 in every row, so paired), for shoal table.
        metric_cols = [c for c in runs[0] if c not in ("scenario", "seed", "status", "error", "overrides")]
        with open(os.path.join(tmp, "runs.csv"), "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["run_id", "point_id", "rep", "seed", "overrides", "status", "error", *metric_cols])
            for (r, s), run_row in zip(jobs, runs):
                point = rows.index(r)
                w.writerow([f"{point}-{s}", point, s - 1, s, r, run_row["status"], run_row["error"],
                            *(run_row[c] for c in metric_cols)])
        text = sweep_table.table(a.bin, tmp, ["overrides"], metrics, offs, [("overrides", rows[0])], a.test,
                                 order=[(r,) for r in rows])
    sweep_table.write(a.readme, a.name, text, a.check)


if __name__ == "__main__":
    main()
