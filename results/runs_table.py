"""Writes a table of one scenario run once per seed for each row of overrides into a README
block (between `<!-- begin:NAME` and `<!-- end:NAME -->`): each metric as median [IQR] over
the seeds, and every row tested against the first (the same seeds, so paired), as
results/sweep_table.py writes a sweep's: the runs go into a runs.csv with one swept key,
`overrides`, for `shoal table`.

    python3 results/runs_table.py [--bin SHOAL] SCENARIO README.md NAME [--seeds N] [--master-seed M] \\
        [--set KEY=VALUE ...] --metric COLUMN[=LABEL] ... [--test COLUMN ...] \\
        [--off COLUMNS=LIMIT[=LABEL] ...] [--check | --print] < ROWS

Each line of ROWS is a set of space-separated key=value overrides (--set) for one row, or
`none` for the scenario as it is; `--set` overrides every row's runs without naming them in
the table. Replication k (of N, default 30) runs on a seed of its own table's stream,
`seeds(M, NAME)` (M default 2026): every table draws its own seeds, and `--master-seed` reruns
one on a fresh list (with `--print`, to standard output instead of the README). Run from the
repository root.
"""

import argparse
import csv
import hashlib
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import sweep_table


MASTER_SEED = 2026


def seeds(master_seed, name, n):
    """Replication k's seed for table NAME: SHA-256 of "master/name/k", 63 bits (as `seed`
    takes it), so no two tables share a seed list and another master seed gives a fresh one."""
    digest = lambda k: hashlib.sha256(f"{master_seed}/{name}/{k}".encode()).digest()  # noqa: E731
    return [int.from_bytes(digest(k)[:8], "little") >> 1 for k in range(n)]


def runs_csv(folder, rows, jobs, runs):
    """The runs as a sweep's runs.csv (one swept key, `overrides`; replication k on one seed in
    every row, so paired), for shoal table."""
    metric_cols = [c for c in runs[0] if c not in ("scenario", "seed", "status", "error", "overrides")]
    with open(os.path.join(folder, "runs.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["run_id", "point_id", "rep", "seed", "overrides", "status", "error", *metric_cols])
        for (r, k, seed), run_row in zip(jobs, runs):
            point = rows.index(r)
            w.writerow([f"{point}-{k}", point, k, seed, r, run_row["status"], run_row["error"],
                        *(run_row[c] for c in metric_cols)])


def run_all(binary, scenario, common, rows, seed_list, tmp):
    """Every row on every seed (in parallel); writes tmp/runs.csv."""
    jobs = [(r, k, s) for r in rows for k, s in enumerate(seed_list)]
    with ThreadPoolExecutor(os.cpu_count()) as pool:
        runs = list(pool.map(lambda j: run(binary, scenario, common, j[0], j[2], tmp), jobs))
    runs_csv(tmp, rows, jobs, runs)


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
    ap.add_argument("--master-seed", type=int, default=MASTER_SEED)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    metrics, offs = sweep_table.options(a)
    rows = [line.strip() for line in sys.stdin if line.strip()]
    with tempfile.TemporaryDirectory() as tmp:
        run_all(a.bin, a.scenario, a.set, rows, seeds(a.master_seed, a.name, a.seeds), tmp)
        text = sweep_table.table(a.bin, tmp, ["overrides"], metrics, offs, [("overrides", rows[0])], a.test,
                                 order=[(r,) for r in rows])
    if a.master_seed != MASTER_SEED:
        text += f"\nSeeds: the table's stream from master seed {a.master_seed}.\n"
    sweep_table.write(a.readme, a.name, text, a.check, a.print)


if __name__ == "__main__":
    main()
