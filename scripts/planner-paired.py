"""Two shoal binaries' planner runtimes on one `shoal plan` instance, paired: N pairs run in
turn (old then new, new then old, alternating), each run's own runtime_s; prints the median
ratio new / old with a bootstrap 95 % interval, Wilcoxon's signed-rank p on the log ratios,
and both binaries' sums of costs (equal when the change keeps the plans).

    python3 scripts/planner-paired.py OLD_SHOAL NEW_SHOAL 31 --map mapf/random-32-32-10.map \
        --scen mapf/random-32-32-10-random-1.scen --agents 200

Needs scipy (results/requirements.txt). Run it on an idle machine."""
import math
import random
import statistics as st
import subprocess
import sys
import tempfile
from pathlib import Path

from scipy.stats import wilcoxon

ROOT = Path(__file__).resolve().parent.parent


def plan(shoal, args):
    """(runtime_s, sum_of_costs) of one `shoal plan` run."""
    with tempfile.TemporaryDirectory() as out:
        r = subprocess.run([shoal, "plan", *args, "--out", out], capture_output=True, text=True,
                           cwd=ROOT, check=False)
    if r.returncode not in (0, 1):
        sys.exit(f"{shoal} plan {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    row = r.stdout.splitlines()[1].split(",")
    return float(row[7]), row[2]


def main():
    old, new, n, args = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
    ratios, costs = [], {old: set(), new: set()}
    for i in range(n):
        t = {}
        for b in (old, new) if i % 2 == 0 else (new, old):
            t[b], soc = plan(b, args)
            costs[b].add(soc)
        ratios.append(t[new] / t[old])
    rng = random.Random(1)
    boot = sorted(st.median(rng.choices(ratios, k=n)) for _ in range(10000))
    p = wilcoxon([math.log(r) for r in ratios]).pvalue
    print(f"{' '.join(args)}: new / old {st.median(ratios):.3f} [95 % CI {boot[249]:.3f}–{boot[9749]:.3f}], "
          f"Wilcoxon p = {p:.2g}, {n} pairs; sums of costs old {sorted(costs[old])}, new {sorted(costs[new])}")


if __name__ == "__main__":
    main()
