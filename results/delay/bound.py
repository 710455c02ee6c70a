"""Writes the `bound` block of results/delay/README.md: `shoal check`'s estimator delay
bound on H (i0·τ < π/(2 λmax), τ = beacon period + airtime + propagation) at each bitrate
of scenarios/delay-bitrate.toml, and the bitrate at which it starts to hold, which it prints
(results/experiments.sh marks it on the figures).

    python3 results/delay/bound.py SHOAL_BIN [--check]
"""

import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import block  # noqa: E402 (results/block.py)

BITRATES = [80, 150, 256, 500, 1000, 2400, 5400]


def main(binary, check):
    rows = "| bitrate, bps | τ, s | i0·τ | π/(2 λmax(H)) | `shoal check` |\n|---|---|---|---|---|\n"
    seen = []
    for b in BITRATES:
        out = subprocess.run(
            [binary, "check", "scenarios/paper-formation.toml", "--set", f"channel.bitrate_bps={b}"],
            capture_output=True, text=True, check=True,
        ).stdout
        line = next(l for l in out.splitlines() if l.startswith("estimator delay bound (H)"))
        m = re.search(r"= ([\d.]+)\*([\d.]+) = ([\d.]+) < pi/\(2 lambda_max\) = ([\d.]+) \((\w+)\)", line)
        _, tau, prod, limit, verdict = m.groups()
        rows += f"| {b} | {tau} | {prod} | {limit} | {verdict.lower()} |\n"
        seen.append((b, float(tau), float(prod) / float(tau), float(limit)))
    # τ(b) = c + bits / b: two bitrates give c and the bits, and the bound holds above
    # b* = bits / (limit / i0 − c).
    (b1, t1, i0, limit), (b2, t2, _, _) = seen[0], seen[-1]
    bits = (t1 - t2) / (1 / b1 - 1 / b2)
    c = t1 - bits / b1
    threshold = bits / (limit / i0 - c)
    rows += f"\nThe bound holds above {threshold:.0f} bps (τ = {c:.3f} s + {bits:.0f} bits / bitrate).\n"
    print(f"{threshold:.0f}")
    path = "results/delay/README.md"
    if not check:
        block.write(path, "bound", rows)
    elif block.body(path, "bound") != "\n" + rows:
        block.stale(path, "bound")


if __name__ == "__main__":
    main(sys.argv[1], "--check" in sys.argv[2:])
