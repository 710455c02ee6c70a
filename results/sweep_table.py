"""Writes a table of a sweep's runs.csv into a README block, between `<!-- begin:NAME` and
`<!-- end:NAME -->`: one row per value (or pair of values) of the `--by` keys, each metric
as median [interquartile range] over the replications (the metrics are skewed; NaN values,
such as a settle time that never came, are counted apart), with the commit and machine that
made it. With `--compare KEY=BASELINE` (repeatable) every other value of KEY is tested against BASELINE
at the same values of the other `--by` keys (results/stats.py): the difference of medians of
each `--test` metric with its bootstrap 95 % interval and p, and, with `--off`, the runs
with an event (Fisher's exact test, or exact McNemar for runs that share seeds); p values are
Holm-corrected within the table, and the block ends with what the tests say, in words.

    python3 results/sweep_table.py RUNS.csv README.md NAME --by KEY[,KEY] \\
        --metric COLUMN[=LABEL] ... [--off COLUMN,COLUMN=LIMIT[=LABEL] ...] \\
        [--compare KEY=BASELINE --test COLUMN ...] [--check]

`--off` (repeatable) adds a column counting the runs in which any of those columns exceeds
LIMIT (a number or the name of another column).
`--check` writes nothing and exits 1 if the block is not the one RUNS.csv gives (the blocks
themselves are read and written by results/block.py).
"""

import argparse
import csv
import math
import platform
import subprocess
from collections import defaultdict

import block
import stats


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


def fmt_p(p):
    """`0.125`, `< 0.001`."""
    if math.isnan(p):
        return "–"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def p_text(t):
    """A test's p and its Holm-adjusted p (the one a verdict rests on)."""
    return f"p {fmt_p(t.p) if t.p < 0.001 else '= ' + fmt_p(t.p)}, Holm {fmt_p(t.p_holm)}"


def sort_key(values):
    return tuple((0, number(v), "") if not math.isnan(number(v)) else (1, 0.0, v) for v in values)


def cell(v):
    """median [q1 – q3] of the finite values, and how many are NaN."""
    med, q1, q3 = stats.summary(v)
    nan = sum(1 for x in v if math.isnan(x))
    text = f"{fmt(med)} [{fmt(q1)} – {fmt(q3)}]" if not math.isnan(med) else "–"
    return text + (f" ({nan} none)" if nan else "")


def over(r, cols, limit):
    """Whether any of the columns exceeds the limit: a number, or another column of the run
    (`observer_settle_s=observer_t0_s`)."""
    bound = number(r[limit]) if limit in r else float(limit)
    return any(number(r[c]) > bound for c in cols)


def by_seed(rs, column):
    return {r["seed"]: number(r[column]) for r in rs}


class Test:
    """One comparison of a row against its baseline row: what, its effect (as text, and its
    sign: +1 the row higher or with more events), whether it counts events, and raw p."""

    def __init__(self, row, label, effect, sign, event, p, rates=None):
        self.row, self.label, self.effect, self.sign, self.event = row, label, effect, sign, event
        self.p, self.p_holm = p, math.nan
        # Events only: the share of runs with the event in the row and in its baseline.
        self.rates = rates


def compare(rs, base, metrics, tests, offs, row):
    """Tests of runs `rs` against baseline runs `base`: paired by seed when they share seeds."""
    paired = sorted(r["seed"] for r in rs) == sorted(r["seed"] for r in base)
    seeds = sorted(r["seed"] for r in rs)
    out = []
    for col in tests:
        label = dict(metrics).get(col, col)
        if paired:
            a, b = by_seed(rs, col), by_seed(base, col)
            x, y = [a[s] for s in seeds], [b[s] for s in seeds]
        else:
            x, y = [number(r[col]) for r in rs], [number(r[col]) for r in base]
        d, (lo, hi), p = stats.compare(x, y, paired)
        effect = f"Δ {fmt(d)} [{fmt(lo)}, {fmt(hi)}]"
        if d == 0:
            # Equal medians (a count that is mostly 0): the means say which way it went.
            d = stats.mean(x) - stats.mean(y)
            effect += f", means {fmt(stats.mean(x))} against {fmt(stats.mean(y))}"
        sign = 0 if math.isnan(d) or d == 0 else math.copysign(1, d)
        out.append(Test(row, label, effect, sign, False, p))
    for cols, limit, label in offs:
        event = lambda r: over(r, cols, limit)  # noqa: E731
        if paired:
            a = {r["seed"]: event(r) for r in rs}
            b = {r["seed"]: event(r) for r in base}
            x, y = [a[s] for s in seeds], [b[s] for s in seeds]
        else:
            x, y = [event(r) for r in rs], [event(r) for r in base]
        sign = (sum(x) > sum(y)) - (sum(x) < sum(y))
        effect = f"{sum(x)}/{len(x)} against {sum(y)}/{len(y)}"
        rates = (sum(x) / len(x), sum(y) / len(y))
        out.append(Test(row, label, effect, sign, True, stats.compare_events(x, y, paired), rates))
    return out, paired


def table(rows, by, metrics, offs, comparisons, tests, order=None):
    """The table of runs (dicts of runs.csv's columns) and, for each comparison (KEY,
    BASELINE), its tests, Holm-corrected together; rows in `order` (values of the `by` keys)
    where given, else sorted by them."""
    rows = [r for r in rows if r["status"] == "ok"]
    groups = defaultdict(list)
    for r in rows:
        groups[tuple(r[k] for k in by)].append(r)
    keys = [k for k in order if k in groups] if order else sorted(groups, key=sort_key)
    head = "| " + " | ".join(by) + " | runs | "
    head += " | ".join(f"{label} (median [IQR])" for _, label in metrics)
    head += "".join(f" | {label}" for _, _, label in offs)
    ncols = len(by) + 1 + len(metrics) + len(offs)
    # Per comparison: the tests of each row (in table order) and whether runs were paired.
    done = []
    for key, baseline in comparisons:
        ki = by.index(key)
        row_tests, pairing = {}, set()
        for k in keys:
            base = tuple(baseline if i == ki else v for i, v in enumerate(k))
            if k[ki] == baseline or base not in groups:
                continue
            found, paired = compare(groups[k], groups[base], metrics, tests, offs, k)
            pairing.add(paired)
            row_tests[k] = found
        done.append(((key, baseline), row_tests, pairing))
        against = baseline if key == "overrides" else f"{key} = {baseline}"
        head += f" | against {against}: effect [95 % CI], p"
        ncols += 1
    tested = lambda row_tests: [t for found in row_tests.values() for t in found]  # noqa: E731
    every = [t for _, row_tests, _ in done for t in tested(row_tests)]
    for t, p in zip(every, stats.holm([t.p for t in every])):
        t.p_holm = p
    head += " |\n|" + "---|" * ncols + "\n"
    body = ""
    for k in keys:
        rs = groups[k]
        cells = [cell([number(r[col]) for r in rs]) for col, _ in metrics]
        cells += [str(sum(1 for r in rs if over(r, cols, limit))) for cols, limit, _ in offs]
        for _, row_tests, _ in done:
            cells.append(
                "; ".join(f"{t.label}: {t.effect}, {p_text(t)}" for t in row_tests.get(k, []))
                or "(baseline)"
            )
        body += "| " + " | ".join(k) + f" | {len(rs)} | " + " | ".join(cells) + " |\n"
    for comparison, row_tests, pairing in done:
        body += "\n" + verdict(by, comparison, tested(row_tests), pairing, len(every))
    if done:
        body += power_note(every)
    return head + body


def verdict(by, comparison, tests, pairing, family):
    """What the tests say, in words: for each compared value, the differences that hold after
    Holm's correction, which way, and where (at which values of the other `by` keys)."""
    key, baseline = comparison
    how = {
        frozenset([True]): "runs paired by seed: Wilcoxon signed-rank, exact McNemar for events",
        frozenset([False]): "independent runs: Mann–Whitney U, Fisher's exact test for events",
    }.get(frozenset(pairing), "Wilcoxon or McNemar where runs share seeds, else Mann–Whitney or Fisher")
    ki = by.index(key)
    name = lambda v: v if key == "overrides" else f"{key} = {v}"  # noqa: E731
    text = (
        f"Tests against {name(baseline)} ({how}; the effect is the difference of medians with "
        f"its bootstrap 95 % interval; {len(tests)} p values"
        + (f" of the table's {family}" if family != len(tests) else "")
        + f", Holm-corrected within the table, α = {stats.ALPHA}): "
    )
    held = [t for t in tests if stats.significant(t.p_holm)]
    if not held:
        return text + "no significant difference.\n"
    # value → (label, direction) → where it held (the other keys' values, in table order).
    found = {}
    for t in held:
        way = ("more " if t.sign > 0 else "fewer ") + t.label if t.event else f"{t.label} {'higher' if t.sign > 0 else 'lower'}"
        others = [(k, v) for i, (k, v) in enumerate(zip(by, t.row)) if i != ki]
        at = others[0][1] if len(others) == 1 else ", ".join(f"{k} = {v}" for k, v in others)
        found.setdefault(t.row[ki], {}).setdefault(way, []).append((at, t))
    lines = []
    for value, ways in found.items():
        parts = []
        for way, where in ways.items():
            if len(by) == 1:
                t = where[0][1]
                parts.append(f"{way} ({t.effect}, Holm {fmt_p(t.p_holm)})")
            elif len(by) == 2:
                other = by[1 - ki]
                parts.append(f"{way} at {other} = " + ", ".join(at for at, _ in where))
            else:
                parts.append(f"{way} at " + "; ".join(at for at, _ in where))
        lines.append(f"- {name(value)}: " + "; ".join(parts))
    rest = len(tests) - len(held)
    return (
        text
        + f"{len(held)} hold{'s' if len(held) == 1 else ''}:\n\n"
        + "\n".join(lines)
        + (f"\n\nThe other {rest}: no significant difference.\n" if rest else "\n")
    )


def power_note(tests):
    """For events too rare to test: the runs per setting that the largest difference seen
    without a verdict would need (80 % power at α over the table's tests, stats.runs_needed)."""
    open_ = [t for t in tests if t.event and t.sign != 0 and not stats.significant(t.p_holm)]
    if not open_:
        return ""
    t = max(open_, key=lambda t: abs(t.rates[0] - t.rates[1]))
    # At α/m, the level Holm's first step holds the smallest p to.
    alpha = stats.ALPHA / len(tests)
    n = stats.runs_needed(*t.rates, alpha=alpha)
    return (
        f"\n{t.label[0].upper() + t.label[1:]}: telling {t.effect} apart (the largest difference "
        f"here without a verdict) needs about {n} runs per setting for 80 % power at "
        f"α/{len(tests)} = {alpha:.2g} (two proportions, normal approximation).\n"
    )


def arguments(ap):
    """The table's options, shared with results/runs_table.py."""
    ap.add_argument("readme")
    ap.add_argument("name")
    ap.add_argument("--metric", action="append", default=[])
    ap.add_argument("--off", action="append", default=[])
    ap.add_argument("--test", action="append", default=[])
    ap.add_argument("--check", action="store_true")


def options(a):
    """(metrics, offs) from parsed arguments: [(column, label)], [(columns, limit, label)]."""
    metrics = [tuple(m.split("=", 1)) if "=" in m else (m, m) for m in a.metric]
    offs = []
    for o in a.off:
        cols, rest = o.split("=", 1)
        limit, _, label = rest.partition("=")
        cols = cols.split(",")
        offs.append((cols, limit, label or f"runs with {' or '.join(cols)} > {limit}"))
    return metrics, offs


def write(readme, name, text, check):
    """Writes the block, stamped with the commit and machine; with check, fails if stale."""
    if check:
        if text not in block.body(readme, name):
            block.stale(readme, name)
        return
    git = lambda *args: subprocess.run(["git", *args], capture_output=True, text=True).stdout.strip()  # noqa: E731
    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    if git("status", "--porcelain", "--untracked-files=no", "src", "core", "scenarios"):
        commit += " with uncommitted changes to src/, core/ or scenarios/"
    block.write(readme, name, text + f"\nMade at commit {commit} on {platform.machine()} ({platform.system()}).\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    arguments(ap)
    ap.add_argument("--by", required=True)
    ap.add_argument("--compare", action="append", default=[])
    a = ap.parse_args()
    metrics, offs = options(a)
    comparisons = [tuple(c.split("=", 1)) for c in a.compare]
    text = table(list(csv.DictReader(open(a.runs))), a.by.split(","), metrics, offs, comparisons, a.test)
    write(a.readme, a.name, text, a.check)


if __name__ == "__main__":
    main()
