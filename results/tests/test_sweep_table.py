"""results/sweep_table.py's table on synthetic runs (CI: pytest results/tests), with the
statistics from `shoal table` (SHOAL_BIN, or the release build under CARGO_TARGET_DIR)."""

import csv
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import sweep_table  # noqa: E402 (results/sweep_table.py)

BIN = os.environ.get("SHOAL_BIN") or sweep_table.default_bin()


def sweep(folder, rows):
    """A sweep's runs.csv of dicts with `k`, `e`, `collisions`, `within_r`, `settle_time_s`."""
    cols = ["e", "collisions", "within_r", "settle_time_s"]
    with open(os.path.join(folder, "runs.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["run_id", "point_id", "rep", "seed", "k", "status", "error", "duration_s", *cols])
        for i, r in enumerate(rows):
            w.writerow([f"r{i}", f"p{r['k']}", r["seed"], r["seed"], r["k"], "ok", "", 100, *(r[c] for c in cols)])
    return str(folder)


def runs():
    """Two settings of `k` on the same 30 seeds: at k = 1 every run has a contact, half the
    runs a pair within r, and e is 10 higher; at k = 0 none has either. The formation never
    settles in a third of k = 1's runs and settles 0.1 s later in the others."""
    out = []
    for seed in range(30):
        for k in ("0", "1"):
            hit = k == "1"
            settle = "nan" if hit and seed % 3 == 0 else str(50 + seed + 0.1 * hit)
            out.append({"seed": seed, "k": k, "e": str(seed + 10 * hit), "collisions": str(int(hit)),
                        "within_r": str(int(hit and seed % 2 == 0)), "settle_time_s": settle})
    return out


def test_each_off_column_is_counted_and_tested(tmp_path):
    offs = [(["collisions"], "0", "runs with a contact"), (["within_r"], "0", "runs within r")]
    text = sweep_table.table(BIN, sweep(tmp_path, runs()), ["k"], [("e", "e")], offs, [("k", "0")], ["e"])
    head, _, row0, row1 = text.splitlines()[:4]
    assert head.endswith("| runs with a contact | runs within r | against k = 0: effect [interval], p |")
    assert "| 0 | 30 |" in row0 and row0.split(" | ")[3:5] == ["0", "0"]
    assert row1.split(" | ")[3:5] == ["30", "15"]
    # Both events are tested (exact McNemar, paired): 30 and 15 discordant pairs, all one way.
    assert "runs with a contact: 30/30 against 0/30" in row1
    assert "runs within r: 15/30 against 0/30" in row1
    assert "more runs with a contact" in text and "more runs within r" in text
    # Three tests: every interval at 1 − 0.05/3.
    assert "bootstrap 98.3333 % interval, Bonferroni-adjusted" in text


def test_times_that_never_came_are_censored_and_small_differences_are_no_finding(tmp_path):
    text = sweep_table.table(BIN, sweep(tmp_path, runs()), ["k"], [("settle_time_s", "settle time, s")], [],
                             [("k", "0")], ["settle_time_s"])
    row1 = text.splitlines()[3]
    # 10 of k = 1's 30 runs never settle: they rank last, so the upper quartile rests on one.
    assert "(10 never)" in row1 and "– ≥ 100]" in row1, row1
    assert "Settle time, s: 10 of 60 runs never came to it" in text
    # Every pair is later at k = 1 (signed-rank p < 0.001), and the censored third moves the
    # median by more than the 1 s settle times declare: a finding (left out, as before, the
    # never-settled runs would have left a difference of 0.1 s).
    assert "settle time, s higher" in text
    settled = [dict(r, settle_time_s=r["settle_time_s"].replace("nan", "60")) for r in runs()]
    text = sweep_table.table(BIN, sweep(tmp_path, settled), ["k"], [("settle_time_s", "settle time, s")], [],
                             [("k", "0")], ["settle_time_s"])
    # Now every run settles, most 0.1 s later at k = 1: the difference of medians is below 1 s.
    assert "settle time, s higher" not in text
    assert "settle time, s within ±1" in text or "by less than 1" in text, text
