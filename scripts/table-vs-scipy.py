"""`shoal table`'s statistics against SciPy's on the same runs (issues 52, 53): every p value
to 1e-6 (the difference tests, and the two one-sided tests of equivalence within the table's
δ), every median and quartile to 1e-12 (relative), with a time that never came censored at the
end of its group's longest run, the intervals' Bonferroni level and Holm over the whole table
(several comparisons as one family), on the sweeps kept in results/ (events over two columns,
and against another column) and on synthetic sweeps that reach each of SciPy's branches
(exact and asymptotic signed-rank and U tests, one- and two-sided, the exhaustive sign-flip
test of small samples with ties, McNemar, Fisher).

    python3 scripts/table-vs-scipy.py [SHOAL]     # SHOAL: the binary (default: the release build)

Needs numpy and scipy (results/requirements.txt). Exits 1 naming the first disagreement.
"""

import csv
import math
import os
import random
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy import stats

ROOT = Path(__file__).resolve().parent.parent
SHOAL = sys.argv[1] if len(sys.argv) > 1 else str(Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "shoal")


def shoal_table(folder, comparisons, metrics):
    """shoal table's CSV rows for [(by, against or None)] and the metrics."""
    args = [SHOAL, "table", str(folder), "--metrics", ",".join(metrics), "--format", "csv"]
    for by, against in comparisons:
        args += ["--by", by] + (["--against", against] if against is not None else [])
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {out.returncode}: {out.stderr}")
    return list(csv.DictReader(out.stdout.splitlines()))


def runs_of(rows, by, group, value):
    """The runs of (group, value) that ended ok, by replication."""
    keep = [r for r in rows if r["status"] == "ok" and r[by] == value and all(r[k] == v for k, v in group.items())]
    return sorted(keep, key=lambda r: int(r["rep"]))


# The metrics whose NaN means "never came" (as core/src/metrics/effects.rs declares them).
CENSORED = {"settle_time_s", "observer_settle_s"}


def num(r, m, end=math.nan):
    v = float(r[m]) if r[m] != "" else math.nan
    return end if math.isnan(v) and m in CENSORED else v


def tost(x, y, paired, delta):
    """Schuirmann's two one-sided tests with SciPy's rank tests."""
    if paired:
        keep = [(u, v) for u, v in zip(x, y) if not (math.isnan(u) or math.isnan(v))]
        d = np.array([u for u, _ in keep]) - np.array([v for _, v in keep])
        one = lambda e, alt: 1.0 if np.all(e == 0) else stats.wilcoxon(e, alternative=alt).pvalue  # noqa: E731
        return max(one(d - delta, "less"), one(d + delta, "greater"))
    u, v = np.array([a for a in x if not math.isnan(a)]), np.array([b for b in y if not math.isnan(b)])
    return max(stats.mannwhitneyu(u - delta, v, alternative="less").pvalue,
               stats.mannwhitneyu(u + delta, v, alternative="greater").pvalue)


def scipy_p(x, y, paired, event):
    if event is not None:
        # Over the runs with a value (paired: the pairs with both).
        if paired:
            pairs = [(u > event, v > event) for u, v in zip(x, y) if not (math.isnan(u) or math.isnan(v))]
            only_a = sum(1 for u, v in pairs if u and not v)
            only_b = sum(1 for u, v in pairs if v and not u)
            return 1.0 if only_a + only_b == 0 else stats.binomtest(only_a, only_a + only_b, 0.5).pvalue
        a = [v > event for v in x if not math.isnan(v)]
        b = [v > event for v in y if not math.isnan(v)]
        return stats.fisher_exact([[sum(a), len(a) - sum(a)], [sum(b), len(b) - sum(b)]]).pvalue
    if paired:
        keep = [(u, v) for u, v in zip(x, y) if not (math.isnan(u) or math.isnan(v))]
        u, v = np.array([k[0] for k in keep]), np.array([k[1] for k in keep])
        if np.all(u == v):
            return 1.0
        return stats.wilcoxon(u, v).pvalue
    u, v = np.array([a for a in x if not math.isnan(a)]), np.array([b for b in y if not math.isnan(b)])
    return stats.mannwhitneyu(u, v).pvalue


def holm(ps):
    """Holm's step-down adjustment, in the order given."""
    order = sorted((p, i) for i, p in enumerate(ps))
    out, running = list(ps), 0.0
    for rank, (p, i) in enumerate(order):
        running = max(running, min(1.0, (len(ps) - rank) * p))
        out[i] = running
    return out


def check(folder, comparisons, metrics):
    """Every row of shoal table's CSV for `comparisons` [(by, against)] against SciPy's and
    NumPy's values on the same runs, and Holm over the whole table."""
    rows = list(csv.DictReader(open(folder / "runs.csv")))
    header = list(rows[0].keys())
    swept = header[header.index("seed") + 1:header.index("status")]
    table = shoal_table(folder, comparisons, metrics)
    tests = sum(1 for t in table if t["p"] != "")
    checked = 0
    for t in table:
        by, baseline, value = t["by"], t["against"], t[t["by"]]
        group = {k: t[k] for k in swept if k != by}
        # Where a time that never came is censored: the group's longest run that ended ok.
        end = max((float(r["duration_s"]) for r in rows if r["status"] == "ok" and all(r[k] == v for k, v in group.items())),
                  default=math.nan) if "duration_s" in header else math.nan
        names, _, limit = t["metric"].removeprefix("runs with ").partition(" > ")
        event = limit != ""

        def value_of(r):
            """The run's value; for an event 1, 0 or NaN (any column above the limit)."""
            if not event:
                return num(r, names, end)
            bound = num(r, limit, end) if limit in r else float(limit)
            vs = [num(r, c, end) for c in names.split("|")]
            if any(v > bound for v in vs):
                return 1.0
            return 0.0 if any(not (math.isnan(v) or math.isnan(bound)) for v in vs) else math.nan
        paired = t["test"] in ("wilcoxon", "mcnemar", "")
        if paired:
            # By replication: a run that did not end ok leaves a NaN on its side.
            reps = sorted({int(r["rep"]) for r in rows if r[by] == baseline and all(r[k] == v for k, v in group.items())})
            def aligned(v):
                got = {int(r["rep"]): value_of(r) for r in runs_of(rows, by, group, v)}
                return [got.get(k, math.nan) for k in reps]
            x, y = aligned(value), aligned(baseline)
        else:
            x = [value_of(r) for r in runs_of(rows, by, group, value)]
            y = [value_of(r) for r in runs_of(rows, by, group, baseline)]
        name = names
        if not event:
            finite = [v for v in x if not math.isnan(v)]
            want = np.percentile(finite, [50, 25, 75]) if finite else [math.nan] * 3
            for col, w in zip(("median", "q1", "q3"), want):
                got = float(t[col]) if t[col] else math.nan
                if not (math.isnan(got) and math.isnan(w)) and abs(got - w) > 1e-12 * max(1.0, abs(w)):
                    sys.exit(f"{folder} {by}={value} {group} {name}: {col} {got} against numpy's {w}")
        event = 0.5 if event else None
        if t["p"] == "":
            continue
        want = scipy_p(x, y, paired, event)
        got = float(t["p"])
        if not abs(got - want) <= 1e-6:
            sys.exit(f"{folder} {by}={value} {group} {t['metric']} ({t['test']}): p {got} against SciPy's {want}")
        checked += 1
        if t["ci_level"] != "" and abs(float(t["ci_level"]) - (1 - 0.05 / tests)) > 1e-15:
            sys.exit(f"{folder} {by}={value} {group} {name}: interval at {t['ci_level']}, not 1 - 0.05/{tests}")
        if t["p_equivalence"] != "":
            want = tost(x, y, paired, float(t["delta"]))
            got = float(t["p_equivalence"])
            if not abs(got - want) <= 1e-6:
                sys.exit(f"{folder} {by}={value} {group} {name}: TOST p {got} against SciPy's {want} (δ {t['delta']})")
            checked += 1
    # Holm over every p value of the table, every comparison's together.
    ps = [float(t["p"]) for t in table if t["p"] != ""]
    for t, h in zip([t for t in table if t["p"] != ""], holm(ps)):
        if abs(float(t["p_holm"]) - h) > 1e-12:
            sys.exit(f"{folder} {t['by']}={t[t['by']]} {t['metric']}: Holm {t['p_holm']} against {h}")
    where = folder.relative_to(ROOT) if folder.is_relative_to(ROOT) else folder.name
    print(f"{where} --by {' --by '.join(b for b, _ in comparisons)}: {checked} p values agree with SciPy's")
    return checked


def synthetic(folder, paired, reps, points, rng, ties):
    """A sweep's runs.csv with one axis `arm` of `points` values and a second `site` of two,
    paired by seed or not, whose metric `m` draws ties (rounded) or not, and `c` counts."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "runs.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["run_id", "point_id", "rep", "seed", "site", "arm", "status", "error", "duration_s", "m", "c",
                    "settle_time_s"])
        run = 0
        for site in ("a", "b"):
            for arm in range(points):
                for rep in range(reps):
                    seed = 1000 * (site == "b") + rep if paired else run
                    v = rng.gauss(arm * 0.3, 1.0)
                    v = round(v, 0) if ties else v
                    if rng.random() < 0.05:
                        v = ""  # a run that did not reach it (NaN)
                    c = int(rng.random() < 0.2 + 0.2 * arm) if rng.random() > 0.05 else ""
                    status = "diverged" if rng.random() < 0.03 else "ok"
                    # A settle time, never come in some runs (NaN: censored at the end, 100 s).
                    t = round(rng.uniform(20, 60) + 5 * arm, 0 if ties else 6)
                    t = "nan" if rng.random() < 0.15 + 0.1 * arm else t
                    w.writerow([f"r{run}", f"p{site}{arm}", rep, seed, site, arm, status, "", 100, v, c, t])
                    run += 1


def main():
    checked = 0
    checked += check(ROOT / "results/dpc/loss", [("planner.kind", None)], ["pi_broken_s", "min_separation_m", "collisions>0"])
    checked += check(ROOT / "results/dpc/loss", [("channel.p", None)], ["formation_error_final_m", "pi_broken_s>0"])
    # Two comparisons as one family, and an event over two columns.
    checked += check(ROOT / "results/dpc/loss", [("planner.kind", "independent"), ("channel.p", "0.0")],
                     ["pi_broken_s", "formation_error_final_m|leader_goal_error_m>1"])
    checked += check(ROOT / "results/channel/loss", [("topology.policy", None)], ["settle_time_s", "formation_error_final_m", "pdr"])
    # An event whose limit is another column (the observer's error above 1 cm after T0).
    checked += check(ROOT / "results/observer/t0", [("observer.initial_error_m", "1.0")],
                     ["observer_settle_s", "observer_settle_s>observer_t0_s"])
    rng = random.Random(52)
    with tempfile.TemporaryDirectory() as tmp:
        for i, (paired, reps, ties) in enumerate([(True, 30, False), (True, 30, True), (True, 10, True), (True, 12, False),
                                                  (False, 30, False), (False, 30, True), (False, 6, False), (False, 7, True)]):
            folder = Path(tmp) / f"s{i}"
            synthetic(folder, paired, reps, 3, rng, ties)
            checked += check(folder, [("arm", None)], ["m", "c>0", "settle_time_s"])
    print(f"all {checked} p values agree with SciPy's to 1e-6")


if __name__ == "__main__":
    main()
