"""One claim per results folder, rerun on a second seed list (issue 53, point 2): a verdict
the folder's table states (a finding: one setting higher or lower than its baseline), rerun
with fresh seeds, must come out the same. For a sweep, the kept runs.csv narrowed to the
claim's points gives the kept verdict, and a copy of the sweep on master seed M
(results/reseed.py) the fresh one; for a single-scenario table (results/runs_table.py), the
two rows rerun on the table's kept stream and on its stream from M. Both sides are tested as
one family of one test by `shoal table`, so the two verdicts answer the same question.

    python3 results/fresh_claims.py [--bin SHOAL] [--master-seed M]   # M: 5301 unless given

Exits 1 naming each claim whose verdict flipped (an honest flip is a finding to write up, not
to hide: the claim's prose then needs its caveat) or whose kept verdict is no longer the one
listed here (the list below is stale). Run from the repository root; `bash
results/experiments.sh --check` runs it.
"""

import argparse
import csv
import os
import subprocess
import sys
import tempfile

import reseed
import runs_table
import sweep_table

# (folder, sweep, its folder in results/FOLDER, the points kept, what is compared, the metric,
# the row, its verdict)
SWEEPS = [
    ("dpc", "dpc-obstacles-loss", "loss", {"channel.p": ["0.3"]}, ("planner.kind", "independent"), "pi_broken_s",
     "dpc", "lower"),
    ("channel", "loss-sweep", "loss", {"channel.p": ["0.6"], "topology.policy": ["fixed", "knn"]},
     ("topology.policy", "fixed"), "formation_error_final_m", "knn", "lower"),
    ("delay", "delay-bitrate", "bitrate", {"channel.bitrate_bps": ["5400.0", "256.0"]}, ("channel.bitrate_bps", "5400.0"),
     "formation_error_final_m", "256.0", "higher"),
    ("estimator", "estimator-noise", "grid", {"estimator.noise_m": ["0.0", "0.5"], "estimator.initial_error_m": ["0.0"]},
     ("estimator.noise_m", "0.0"), "estimation_error_final_m", "0.5", "higher"),
    ("mac", "mac-load-sweep", "load", {"traffic.rate_hz": ["0.05"], "channel.mac": ["aloha", "cw"]},
     ("channel.mac", "aloha"), "packets_delivered", "cw", "higher"),
    ("observer", "observer-loss", "loss", {"channel.p": ["0.5"]}, ("observer.use_for_control", "false"),
     "formation_error_final_m", "true", "lower"),
    ("scale", "scale-sweep", "size", {"swarm.followers": ["9", "24"]}, ("swarm.followers", "9"), "formation_error_rms_m",
     "24", "higher"),
    ("ocean", "ocean-formation-sweep", "formation", {"channel.file": ["../channel-models/ocean-summer.toml"]},
     ("channel.propagation", "thorp"), "estimation_error_final_m", "rays", "higher"),
]
# Not here: results/bathymetry. Its sweep (fifty nodes over a ridge) costs about 18 s of CPU
# a run, minutes even for a few fresh pairs, which CI's time cannot spare; recheck it by hand
# with `bash results/experiments.sh --master-seed N`.
# (folder, scenario, --set for every run, table name, seeds, baseline row, row, metric, verdict)
TABLES = [
    ("paper", "paper-formation", ["placement.jitter_m=2", "estimator.noise_m=0.02"], "claims", 30, "none",
     "channel.file=../channel-models/bernoulli.toml", "settle_time_s", "higher"),
    ("policies", "policy-lossy", [], "runs", 100, "topology.policy=fixed", "topology.policy=knn",
     "formation_error_final_m", "lower"),
]
FRESH = 5301


def verdict(binary, folder, by, against, metric, row):
    """The verdict of `row` against `against` on `metric`, as shoal table gives it."""
    rows = sweep_table.shoal_table(binary, folder, [(by, against)], [metric])
    found = [t for t in rows if t[by] == row and t["p"] != ""]
    if not found:
        sys.exit(f"{folder}: no comparison of {by} = {row} against {against}")
    return found[0]["verdict"] or "none"


def narrowed(kept, narrow, out):
    """The kept runs.csv's rows at the claim's points, into out/runs.csv."""
    with open(kept) as f:
        r = csv.reader(f)
        head = next(r)
        cols = {k: head.index(k) for k in narrow}
        rows = [x for x in r if all(x[cols[k]] in vs for k, vs in narrow.items())]
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(head)
        w.writerows(rows)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=sweep_table.default_bin())
    ap.add_argument("--master-seed", type=int, default=FRESH)
    a = ap.parse_args()
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        for folder, sweep, name, narrow, (by, against), metric, row, want in SWEEPS:
            here = os.path.join(tmp, folder)
            kept = verdict(a.bin, narrowed(f"results/{folder}/{name}/runs.csv", narrow, os.path.join(here, "kept")),
                           by, against, metric, row)
            reseed.reseed(f"scenarios/{sweep}.toml", a.master_seed, os.path.join(here, "sweep.toml"), narrow)
            done = subprocess.run([a.bin, "sweep", os.path.join(here, "sweep.toml"), "--out",
                                   os.path.join(here, "fresh"), "--quiet"], capture_output=True, text=True)
            if done.returncode != 0:
                sys.exit(f"{sweep} on master seed {a.master_seed}: exit {done.returncode}: {done.stderr.strip()}")
            fresh = verdict(a.bin, os.path.join(here, "fresh"), by, against, metric, row)
            failed += report(folder, f"{sweep}: {by} = {row} against {against}, {metric}", want, kept, fresh,
                             a.master_seed)
        for folder, scenario, common, name, n, base, row, metric, want in TABLES:
            sides = []
            for master in (runs_table.MASTER_SEED, a.master_seed):
                here = os.path.join(tmp, f"{folder}-{master}")
                os.makedirs(here)
                runs_table.run_all(a.bin, f"scenarios/{scenario}.toml", common, [base, row],
                                   runs_table.seeds(master, name, n), here)
                sides.append(verdict(a.bin, here, "overrides", base, metric, row))
            failed += report(folder, f"{scenario} ({name}): {row} against {base}, {metric}", want, *sides,
                             a.master_seed)
    if failed:
        sys.exit("\n".join(failed))
    print(f"every claim ({len(SWEEPS) + len(TABLES)}, one per folder) holds on master seed {a.master_seed}")


def report(folder, claim, want, kept, fresh, master_seed):
    """Prints the claim's two verdicts; returns what failed."""
    print(f"results/{folder}: {claim}: kept {kept}, fresh {fresh}")
    if kept != want:
        return [f"results/{folder}: {claim}: the kept table says {kept}, not {want}: results/fresh_claims.py is stale"]
    if fresh != kept:
        return [f"results/{folder}: {claim}: the verdict flips on master seed {master_seed}: kept {kept}, "
                f"fresh {fresh} (a finding to write up beside the claim)"]
    return []


if __name__ == "__main__":
    main()
