"""results/sweep_table.py's table on synthetic runs (CI: pytest results/tests)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import sweep_table  # noqa: E402 (results/sweep_table.py)


def runs():
    """Two settings of `k` on the same 30 seeds: at k = 1 every run has a contact and half
    the runs have a pair within r; at k = 0 none has either."""
    out = []
    for seed in range(30):
        for k in ("0", "1"):
            hit = k == "1"
            out.append({"status": "ok", "seed": str(seed), "k": k, "e": str(seed + 10 * hit),
                        "collisions": str(int(hit)), "within_r": str(int(hit and seed % 2 == 0))})
    return out


def test_each_off_column_is_counted_and_tested():
    offs = [(["collisions"], "0", "runs with a contact"), (["within_r"], "0", "runs within r")]
    text = sweep_table.table(runs(), ["k"], [("e", "e")], offs, [("k", "0")], ["e"])
    head, _, row0, row1 = text.splitlines()[:4]
    assert head.endswith("| runs with a contact | runs within r | against k = 0: effect [95 % CI], p |")
    assert "| 0 | 30 |" in row0 and row0.split(" | ")[3:5] == ["0", "0"]
    assert row1.split(" | ")[3:5] == ["30", "15"]
    # Both events are tested (exact McNemar, paired): 30 and 15 discordant pairs, all one way.
    assert "runs with a contact: 30/30 against 0/30" in row1
    assert "runs within r: 15/30 against 0/30" in row1
    assert "more runs with a contact" in text and "more runs within r" in text
