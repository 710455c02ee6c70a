"""The package's cost over the command line's, on the same workload, in one run:

    SHOAL_BIN=target/release/shoal python python/benches/run_vs_cli.py

prints the median wall time of `shoal.run()` (tables handed to pandas) and of `shoal run`
(the process, writing its files to a temporary folder) for the paper formation, their ratio,
and how long scale-1000's run and its time series' crossing into pandas take.
"""

import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import shoal

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("SHOAL_BIN", str(ROOT / "target" / "release" / "shoal"))


def median_time(f, reps):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    paper = ROOT / "scenarios" / "paper-formation.toml"
    with tempfile.TemporaryDirectory() as tmp:
        cli = median_time(lambda: subprocess.run([BIN, "run", str(paper), "--out", tmp, "--quiet"],
                                                 check=True, capture_output=True), 15)
    py = median_time(lambda: shoal.run(paper), 15)
    print(f"paper-formation: shoal.run() {py * 1e3:.1f} ms, shoal run {cli * 1e3:.1f} ms, ratio {py / cli:.2f}")
    sc = shoal.load(ROOT / "scenarios" / "scale-1000.toml", set={"output.timeseries_agents": 1000})
    t0 = time.perf_counter()
    raw = shoal._shoal.run(sc, None, False)
    ran = time.perf_counter() - t0
    t1 = time.perf_counter()
    ts = shoal._frame(raw["tables"]["timeseries"])
    crossed = time.perf_counter() - t1
    print(f"scale-1000 (every agent's time series): run {ran:.2f} s; {len(ts)} rows × {ts.shape[1]} "
          f"columns into pandas in {crossed * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
