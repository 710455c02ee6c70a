"""Writes a table of a sweep's runs.csv into a README block, between `<!-- begin:NAME` and
`<!-- end:NAME -->`: one row per value (or pair of values) of the `--by` keys, each metric
as median [interquartile range] over the replications, with the commit and machine that made
it. With `--compare KEY=BASELINE` (repeatable) every other value of KEY is tested against
BASELINE at the same values of the other `--by` keys, each `--test` metric and each `--off`
event. Every number comes from `shoal table` (docs/sweeps.md), which does the statistics:
Wilcoxon or Mann–Whitney, exact McNemar or Fisher, Holm over the whole table,
Bonferroni-adjusted bootstrap intervals, equivalence within each metric's smallest effect
(TOST), and times that never came censored at the run's end. This script only lays the
table out and words the verdicts; it needs no SciPy.

    python3 results/sweep_table.py RUNS.csv README.md NAME --by KEY[,KEY] \\
        --metric COLUMN[=LABEL] ... [--off COLUMN,COLUMN=LIMIT[=LABEL] ...] \\
        [--compare KEY=BASELINE --test COLUMN ...] [--bin SHOAL] [--check | --print]

`--off` (repeatable) adds a column counting the runs in which any of those columns exceeds
LIMIT (a number or the name of another column). `--check` writes nothing and exits 1 if the
block is not the one RUNS.csv gives (the blocks themselves are read and written by
results/block.py). SHOAL: the binary (default: the release build under CARGO_TARGET_DIR).
"""

import argparse
import csv
import math
import os
import platform
import subprocess
import sys
from statistics import NormalDist

import block

ALPHA = 0.05
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def default_bin():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    return os.path.join(target, "release", "shoal")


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


def level_text(level):
    """An interval's level as a percentage, to 4 decimals without trailing zeros: 95, 99.9667."""
    return f"{level * 100:.4f}".rstrip("0").rstrip(".")


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def shoal_table(binary, folder, comparisons, metrics):
    """`shoal table`'s CSV rows for the comparisons [(key, baseline)] and metrics, as dicts."""
    args = [binary, "table", folder, "--format", "csv", "--metrics", ",".join(metrics)]
    for key, baseline in comparisons:
        args += ["--by", key, "--against", baseline]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {done.returncode}: {done.stderr.strip()}")
    return list(csv.DictReader(done.stdout.splitlines()))


def event_metric(cols, limit):
    """`shoal table`'s spelling of an --off event: any of the columns above the limit."""
    return f"{'|'.join(cols)}>{limit}"


def cell(t):
    """median [q1 – q3] of a shoal table row, a quantile resting on a run censored at the end
    marked ≥, and the runs that never came."""
    if t["median"] == "":
        return "–"
    never = int(t["censored"] or 0)
    # Which quantiles rest on one of the `never` largest (censored) values: position
    # ceil((n − 1) q) among the n runs with a value.
    n = int(t["runs"])
    bound = lambda q: never > 0 and math.ceil((n - 1) * q) >= n - never  # noqa: E731
    q = lambda col, at: ("≥ " if bound(at) else "") + fmt(float(t[col]))  # noqa: E731
    text = f"{q('median', 0.5)} [{q('q1', 0.25)} – {q('q3', 0.75)}]"
    return text + (f" ({never} never)" if never else "")


class Test:
    """One comparison of a row against its baseline row, as shoal table made it."""

    def __init__(self, t, label, event, base):
        self.row, self.label, self.event = t, label, event
        self.p, self.p_holm = number(t["p"]), number(t["p_holm"])
        self.verdict = t["verdict"]
        self.delta, self.difference = number(t["delta"]), number(t["difference"])
        if event:
            x, n, y, m = int(t["with_event"]), int(t["runs"]), int(base["with_event"]), int(base["runs"])
            self.effect = f"{x}/{n} against {y}/{m}"
            self.rates = (x / n, y / m)
            self.sign = (x > y) - (x < y)
        else:
            self.effect = f"Δ {fmt(self.difference)} [{fmt(number(t['ci_low']))}, {fmt(number(t['ci_high']))}]"
            self.sign = 0 if math.isnan(self.difference) else (self.difference > 0) - (self.difference < 0)
            self.equivalence = number(t["p_equivalence_holm"])

    def text(self):
        p = fmt_p(self.p) if self.p < 0.001 else "= " + fmt_p(self.p)
        within = "" if self.event or math.isnan(self.delta) else f"; within ±{fmt(self.delta)}: Holm {fmt_p(self.equivalence)}"
        return f"{self.label}: {self.effect}, p {p}, Holm {fmt_p(self.p_holm)}{within}"

    def small_but_holds(self):
        return not self.event and self.p_holm < ALPHA and abs(self.difference) < self.delta


def key_of(t, by):
    return tuple(t[k] for k in by)


def sort_key(values):
    return tuple((0, number(v), "") if not math.isnan(number(v)) else (1, 0.0, v) for v in values)


def table(binary, folder, by, metrics, offs, comparisons, tests, order=None):
    """The table of the sweep in `folder` and, for each comparison (KEY, BASELINE), its tests,
    Holm-corrected together by shoal table; rows in `order` (values of the `by` keys) where
    given, else sorted by them."""
    # shoal table's rows, per (comparison key, row) in the order of the metrics asked for.
    def rows_of(found):
        out = {}
        for t in found:
            out.setdefault((t["by"], key_of(t, by)), []).append(t)
        return out

    if not comparisons:
        sys.exit("sweep_table.py: give at least one --compare KEY=BASELINE")
    first = comparisons[0][0]
    shown = rows_of(shoal_table(binary, folder, comparisons[:1], [c for c, _ in metrics]))
    family = list(tests) + [event_metric(cols, limit) for cols, limit, _ in offs]
    labels = [dict(metrics).get(c, c) for c in tests] + [label for _, _, label in offs]
    found_rows = shoal_table(binary, folder, comparisons, family)
    swept = list(found_rows[0])[:list(found_rows[0]).index("by")] if found_rows else by
    if sorted(swept) != sorted(by):
        sys.exit(f"sweep_table.py: --by {','.join(by)}: give every swept key ({', '.join(swept)})")
    tested = rows_of(found_rows)
    summaries = {k: ts for (b, k), ts in shown.items() if b == first}
    keys = [k for k in order if k in summaries] if order else sorted(summaries, key=sort_key)
    head = "| " + " | ".join(by) + " | runs | "
    head += " | ".join(f"{label} (median [IQR])" for _, label in metrics)
    head += "".join(f" | {label}" for _, _, label in offs)
    ncols = len(by) + 1 + len(metrics) + len(offs)
    done = []
    for key, baseline in comparisons:
        found, paired = {}, True
        for (b, k), ts in tested.items():
            if b != key or k[by.index(key)] == ts[0]["against"]:
                continue  # another comparison's row, or the baseline's own
            base = tuple(ts[0]["against"] if kk == key else v for kk, v in zip(by, k))
            found[k] = [Test(t, label, t["with_event"] != "", tested[(key, base)][i])
                        for i, (t, label) in enumerate(zip(ts, labels)) if t["test"] != ""]
            paired = ts[0]["test"] in ("wilcoxon", "mcnemar")
        done.append(((key, baseline), found, paired))
        against = baseline if key == "overrides" else f"{key} = {baseline}"
        head += f" | against {against}: effect [interval], p"
        ncols += 1
    head += " |\n|" + "---|" * ncols + "\n"
    body = ""
    for k in keys:
        s = summaries[k]
        cells = [cell(t) for t in s]
        events = tested.get((first, k), [])[len(tests):]
        cells += [t["with_event"] for t in events]
        for _, found, _ in done:
            cells.append("; ".join(t.text() for t in found.get(k, [])) or "(baseline)")
        body += "| " + " | ".join(k) + f" | {s[0]['runs']} | " + " | ".join(cells) + " |\n"
    # The tests in table order (rows as the table lists them).
    rank = {k: i for i, k in enumerate(keys)}
    every = [t for _, found, _ in done for ts in found.values() for t in ts]
    level = next((number(t["ci_level"]) for ts in tested.values() for t in ts if t["ci_level"]), math.nan)
    for comparison, found, paired in done:
        ts = sorted((t for ts in found.values() for t in ts), key=lambda t: rank.get(key_of(t.row, by), 0))
        body += "\n" + verdict(by, comparison, ts, paired, len(every), level)
    body += censoring_note(summaries, metrics)
    body += power_note(every)
    return head + body


def verdict(by, comparison, tests, paired, family, level):
    """What the tests say, in words: for each compared value, the findings (a difference that
    holds after Holm and is at least the metric's smallest effect), which way, and where (at
    which values of the other `by` keys); then the equivalences within ±δ, and the differences
    that hold but are smaller than δ."""
    key, baseline = comparison
    how = {
        True: "runs paired by seed: Wilcoxon signed-rank, exact McNemar for events",
        False: "independent runs: Mann–Whitney U, Fisher's exact test for events",
    }[paired]
    ki = by.index(key)
    name = lambda v: v if key == "overrides" else f"{key} = {v}"  # noqa: E731
    text = (
        f"Tests against {name(baseline)} ({how}; the effect is the difference of medians with its "
        f"bootstrap {level_text(level)} % interval, Bonferroni-adjusted over the table's tests; {len(tests)} p values"
        + (f" of the table's {family}" if family != len(tests) else "")
        + f", Holm-corrected within the table, α = {ALPHA}; a finding needs a difference of at least the "
        "metric's smallest effect δ, and equivalence within ±δ is the two one-sided tests, Holm over the table): "
    )

    def where(ts):
        # value → (label, direction) → where it held (the other keys' values, in table order).
        found = {}
        for t in ts:
            if t.verdict in ("higher", "lower"):
                way = ("more " if t.sign > 0 else "fewer ") + t.label if t.event else f"{t.label} {t.verdict}"
            elif t.verdict == "equivalent":
                way = f"{t.label} within ±{fmt(t.delta)}"
            else:
                way = f"{t.label} by less than {fmt(t.delta)}"
            row = key_of(t.row, by)
            others = [(k, v) for i, (k, v) in enumerate(zip(by, row)) if i != ki]
            at = others[0][1] if len(others) == 1 else ", ".join(f"{k} = {v}" for k, v in others)
            found.setdefault(row[ki], {}).setdefault(way, []).append((at, t))
        lines = []
        for value, ways in found.items():
            parts = []
            for way, at in ways.items():
                if len(by) == 1:
                    t = at[0][1]
                    p = t.equivalence if t.verdict == "equivalent" else t.p_holm
                    parts.append(f"{way} ({t.effect}, Holm {fmt_p(p)})")
                elif len(by) == 2:
                    parts.append(f"{way} at {by[1 - ki]} = " + ", ".join(a for a, _ in at))
                else:
                    parts.append(f"{way} at " + "; ".join(a for a, _ in at))
            lines.append(f"- {name(value)}: " + "; ".join(parts))
        return "\n".join(lines)

    held = [t for t in tests if t.verdict in ("higher", "lower")]
    same = [t for t in tests if t.verdict == "equivalent"]
    small = [t for t in tests if t.verdict == "" and t.small_but_holds()]
    out = text + (f"{len(held)} hold{'s' if len(held) == 1 else ''}" if held else "no finding")
    out += ":\n\n" + where(held) + "\n" if held else ".\n"
    if same:
        out += f"\nEquivalent within the metric's smallest effect ({len(same)}):\n\n" + where(same) + "\n"
    if small:
        out += f"\nSmaller than the metric's smallest effect, though they hold ({len(small)}; no finding):\n\n" + where(small) + "\n"
    rest = len(tests) - len(held) - len(same) - len(small)
    if rest and (held or same or small):
        out += f"\nThe other {rest}: no significant difference.\n"
    return out


def censoring_note(summaries, metrics):
    """For a time that never came in some runs: how the table counted them."""
    out = ""
    for i, (_, label) in enumerate(metrics):
        never = sum(int(ts[i]["censored"] or 0) for ts in summaries.values())
        if never:
            runs = sum(int(ts[i]["runs"]) for ts in summaries.values())
            out += (
                f"\n{label[0].upper() + label[1:]}: {never} of {runs} runs never came to it; each counts as censored "
                "at the end of its setting's longest run and ranks last (kept in every test; a quantile marked ≥ "
                "rests on one).\n"
            )
    return out


def runs_needed(p1, p2, power=0.8, alpha=ALPHA):
    """Runs per setting for a two-sided test at `alpha` to tell event rates p1 and p2 apart
    with the given power (the normal approximation to two proportions; Fleiss 1981)."""
    if p1 == p2:
        return math.inf
    z = NormalDist().inv_cdf
    za, zb = z(1 - alpha / 2), z(power)
    pbar = (p1 + p2) / 2
    n = (za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))) ** 2
    return math.ceil(n / (p1 - p2) ** 2)


def power_note(tests):
    """For events too rare to test: the runs per setting that the largest difference seen
    without a verdict would need (80 % power at α over the table's tests)."""
    open_ = [t for t in tests if t.event and t.sign != 0 and not t.p_holm < ALPHA]
    if not open_:
        return ""
    t = max(open_, key=lambda t: abs(t.rates[0] - t.rates[1]))
    # At α/m, the level Holm's first step holds the smallest p to.
    alpha = ALPHA / len(tests)
    n = runs_needed(*t.rates, alpha=alpha)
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
    ap.add_argument("--print", action="store_true", help="print the table instead of writing the README")
    ap.add_argument("--bin", default=default_bin())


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


def write(readme, name, text, check, to_stdout=False):
    """Writes the block, stamped with the commit and machine; with check, fails if stale;
    with to_stdout, prints it instead."""
    if to_stdout:
        print(f"## {readme}: {name}\n\n{text}")
        return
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
    text = table(a.bin, os.path.dirname(os.path.abspath(a.runs)), a.by.split(","), metrics, offs, comparisons, a.test)
    write(a.readme, a.name, text, a.check, a.print)


if __name__ == "__main__":
    main()
