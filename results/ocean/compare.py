"""What the ocean does to the swarm (issue 27, item 8): a sweep's runs through the rays against
the same runs on straight lines, per bundled ocean and metric, as a Markdown table on standard
output (results/block.py puts it into results/ocean/README.md).

    python3 results/ocean/compare.py RUNS.csv

Per ocean and metric: the median and interquartile range of each model's runs, the difference
of the medians (rays − straight lines) and the two-sided p of a Mann–Whitney U test (the runs
of the two models are independent samples: each run has its own seed; normal approximation
with tie correction, exact enough at 30 per side; Mann & Whitney 1947, Lehmann,
*Nonparametrics*, 1975, §1.4). A metric that never varies gives p = 1.
"""

import csv
import math
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from sweep_table import fmt  # noqa: E402  (results/ is not a package)

METRICS = [
    ("pdr", "delivery ratio"),
    ("topology_switches", "topology switches"),
    ("estimation_error_final_m", "estimation error at the end, m"),
    ("formation_error_final_m", "formation error at the end, m"),
    ("formation_error_rms_m", "RMS formation error, m"),
    ("collisions", "contacts"),
]


def quartiles(xs):
    q = statistics.quantiles(xs, n=4, method="inclusive")
    return q[0], statistics.median(xs), q[2]


def mann_whitney_p(a, b):
    """Two-sided p of the Mann–Whitney U test, normal approximation with tie correction and
    a continuity correction of 1/2."""
    pooled = sorted((x, i) for i, x in enumerate(a + b))
    ranks = [0.0] * len(pooled)
    ties = 0.0
    i = 0
    while i < len(pooled):
        j = i
        while j + 1 < len(pooled) and pooled[j + 1][0] == pooled[i][0]:
            j += 1
        for k in range(i, j + 1):
            ranks[pooled[k][1]] = (i + j) / 2 + 1
        t = j - i + 1
        ties += t ** 3 - t
        i = j + 1
    n1, n2 = len(a), len(b)
    n = n1 + n2
    u = sum(ranks[:n1]) - n1 * (n1 + 1) / 2
    var = n1 * n2 / 12 * ((n + 1) - ties / (n * (n - 1)))
    if var <= 0:
        return 1.0
    z = (abs(u - n1 * n2 / 2) - 0.5) / math.sqrt(var)
    return min(1.0, math.erfc(max(z, 0.0) / math.sqrt(2)))


def ocean_name(path):
    return path.rsplit("/", 1)[-1].removesuffix(".toml")


def table(runs_path):
    rows = list(csv.DictReader(open(runs_path)))
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        sys.exit(f"{runs_path}: {len(failed)} runs not ok (first: {failed[0]['error']})")
    oceans = sorted({r["channel.file"] for r in rows}, key=ocean_name)
    out = ["| ocean | metric | rays: median [IQR] | straight lines: median [IQR] | Δ median | p (Mann–Whitney) |",
           "|---|---|---|---|---|---|"]
    for ocean in oceans:
        for column, label in METRICS:
            side = {}
            for model in ("rays", "thorp"):
                xs = [float(r[column]) for r in rows if r["channel.file"] == ocean and r["channel.propagation"] == model]
                side[model] = [x for x in xs if not math.isnan(x)]
            if not all(side.values()):
                continue
            (lo_r, med_r, hi_r), (lo_t, med_t, hi_t) = quartiles(side["rays"]), quartiles(side["thorp"])
            p = mann_whitney_p(side["rays"], side["thorp"])
            shown = f"**{p:.2g}**" if p < 0.01 else f"{p:.2g}"
            out.append(
                f"| {ocean_name(ocean)} | {label} | {fmt(med_r)} [{fmt(lo_r)}–{fmt(hi_r)}] (n = {len(side['rays'])}) "
                f"| {fmt(med_t)} [{fmt(lo_t)}–{fmt(hi_t)}] (n = {len(side['thorp'])}) | {fmt(med_r - med_t)} "
                f"| {shown} |"
            )
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    sys.stdout.write(table(sys.argv[1]))
