"""Writes results/ns3/README.md, and the table between README.md's ns3 markers, from the
runs.csv of scripts/ns3/run.sh (python3, stdlib only; run from the repository root).

usage: python3 scripts/ns3/report.py results/ns3/runs.csv results/ns3/README.md
"""

import csv
import os
import platform
import statistics
import subprocess
import sys
from collections import OrderedDict


def machine():
    model = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemTotal"):
                mem = f", {int(line.split()[1]) / 2**20:.0f} GiB"
    except OSError:
        pass
    return f"{os.cpu_count()} cores, {model}{mem}, {platform.system()} {platform.release()}"


def commit():
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True).stdout.strip()
        return rev + (" (with uncommitted changes)" if dirty else "")
    except OSError:
        return "unknown"


def mean_sd(xs):
    m = statistics.fmean(xs)
    sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
    return m, sd


def readme_block(setups, seeds):
    """The compact table README.md shows between its ns3 markers."""
    out = [f"<!-- begin:ns3 (written by scripts/ns3/report.py from results/ns3/runs.csv; commit {commit()}, {len(seeds)} seeds) -->",
           "| setup | delivered, shoal / ns-3 | identical runs | speed-up (median, min) | peak memory shoal / ns-3 |",
           "|---|---|---|---|---|"]
    for name, rs in setups.items():
        by = {t: {int(r["seed"]): r for r in rs if r["tool"] == t} for t in ("shoal", "ns-3")}
        ks = sorted(set(by["shoal"]) & set(by["ns-3"]))
        s = sum(int(by["shoal"][k]["delivered"]) for k in ks)
        n = sum(int(by["ns-3"][k]["delivered"]) for k in ks)
        same = sum(by["shoal"][k]["delivered"] == by["ns-3"][k]["delivered"] for k in ks)
        up = [float(by["ns-3"][k]["wall_s"]) / max(float(by["shoal"][k]["wall_s"]), 1e-3) for k in ks]
        sp = statistics.median(int(by["shoal"][k]["peak_kb"]) for k in ks) / 1024
        np_ = statistics.median(int(by["ns-3"][k]["peak_kb"]) for k in ks) / 1024
        out.append(f"| {name} | {s / n:.4f} | {same} of {len(ks)} | {statistics.median(up):.1f}×, {min(up):.1f}× | {sp:.1f} / {np_:.1f} MB |")
    out.append("<!-- end:ns3 -->")
    return "\n".join(out)


def main(runs_path, out_path):
    rows = list(csv.DictReader(open(runs_path)))
    setups = OrderedDict()
    for r in rows:
        setups.setdefault(r["setup"], []).append(r)
    seeds = sorted({int(r["seed"]) for r in rows})

    lines = []
    w = lines.append
    w("# shoal and ns-3's UAN module, side by side")
    w("")
    w("<!-- Written by scripts/ns3/report.py from runs.csv; regenerate with `bash scripts/ns3/run.sh`. -->")
    w("")
    w(f"Commit {commit()}; machine: {machine()}; ns-3 3.37 from Debian's `libns3-dev` packages; "
      f"{len(seeds)} seeds per setup ({seeds[0]}–{seeds[-1]}); every figure below is from one run of "
      "`bash scripts/ns3/run.sh` ([runs.csv](runs.csv) has each run).")
    w("")
    w("**The setup.** Nodes hold position, uniform in a square at depths uniform in 0–200 m, and "
      "broadcast a payload every 10 ± 0.5 s (first send uniform in [0, 10) s); FSK 1000 bps at "
      "25 kHz with a 5 kHz band, 190 dB source level, Thorp loss with k = 1.5, Wenz noise "
      "(wind 1 m/s, no shipping), ALOHA with its 3-byte header (a 32-byte payload is 280 bits "
      "on the air), half-duplex, 1500 m/s. ns-3 runs UanPhyGen with UanPhyPerGenDefault and "
      "UanPhyCalcSinrDefault, UanMacAloha, UanTransducerHd, UanPropModelThorp and "
      "UanNoiseModelDefault ([uan-replay.cc](../../scripts/ns3/uan-replay.cc)). For each seed shoal "
      "draws the nodes and send instants and writes them to `transmissions.csv`; ns-3 replays "
      "that file, so both simulate exactly the same network and the counts can be compared run "
      "by run, not only on average. Both count receptions only: shoal with `output.links=false` "
      "(it still writes its summary, time series and topology), ns-3 with no trace attached.")
    w("")
    w("**Delivered receptions** (mean ± sd over the seeds; *identical*: runs in which both "
      "delivered exactly the same number):")
    w("")
    w("| setup | shoal | ns-3 | shoal / ns-3 | identical |")
    w("|---|---|---|---|---|")
    for name, rs in setups.items():
        by = {t: {int(r["seed"]): r for r in rs if r["tool"] == t} for t in ("shoal", "ns-3")}
        s = [int(by["shoal"][k]["delivered"]) for k in sorted(by["shoal"])]
        n = [int(by["ns-3"][k]["delivered"]) for k in sorted(by["ns-3"])]
        (sm, ssd), (nm, nsd) = mean_sd(s), mean_sd(n)
        same = sum(1 for k in by["shoal"] if k in by["ns-3"] and by["shoal"][k]["delivered"] == by["ns-3"][k]["delivered"])
        ratio = sm / nm if nm else float("nan")
        w(f"| {name} | {sm:,.1f} ± {ssd:,.1f} | {nm:,.1f} ± {nsd:,.1f} | {ratio:.4f} | {same} of {len(s)} |")
    w("")
    w("**Wall time and peak memory** (whole processes, /usr/bin/time; medians over the seeds; "
      "speed-up: the median of ns-3 / shoal, seed by seed, with its smallest value):")
    w("")
    w("| setup | shoal wall | ns-3 wall | speed-up (min) | shoal peak | ns-3 peak |")
    w("|---|---|---|---|---|---|")
    for name, rs in setups.items():
        by = {t: {int(r["seed"]): r for r in rs if r["tool"] == t} for t in ("shoal", "ns-3")}
        ks = sorted(set(by["shoal"]) & set(by["ns-3"]))
        sw = [float(by["shoal"][k]["wall_s"]) for k in ks]
        nw = [float(by["ns-3"][k]["wall_s"]) for k in ks]
        up = [b / max(a, 1e-3) for a, b in zip(sw, nw)]
        sp = statistics.median(int(by["shoal"][k]["peak_kb"]) for k in ks) / 1024
        np_ = statistics.median(int(by["ns-3"][k]["peak_kb"]) for k in ks) / 1024
        w(f"| {name} | {statistics.median(sw):.3f} s | {statistics.median(nw):.2f} s | "
          f"{statistics.median(up):.1f}× ({min(up):.1f}×) | {sp:.1f} MB | {np_:.1f} MB |")
    w("")
    links = [r for r in rows if r["tool"] == "shoal+links"]
    if links:
        name = links[0]["setup"]
        rs = setups[name]
        by = {t: {int(r["seed"]): r for r in rs if r["tool"] == t} for t in ("shoal", "ns-3", "shoal+links")}
        ks = sorted(by["shoal+links"])
        lw = [float(by["shoal+links"][k]["wall_s"]) for k in ks]
        rel = [float(by["shoal+links"][k]["wall_s"]) / float(by["shoal"][k]["wall_s"]) for k in ks]
        lp = statistics.median(int(by["shoal+links"][k]["peak_kb"]) for k in ks) / 1024
        np_ = statistics.median(int(by["ns-3"][k]["peak_kb"]) for k in ks) / 1024
        w(f"**With `links.csv` on** ({name}): shoal takes {statistics.median(lw):.3f} s "
          f"({statistics.median(rel):.2f}× its receptions-only time, at most {max(rel):.2f}×) and "
          f"{lp:.1f} MB at peak ({lp / np_:.2f}× ns-3's {np_:.1f} MB).")
        w("")
    open(out_path, "w").write("\n".join(lines))
    readme = "README.md"
    text = open(readme).read()
    a = text.index("<!-- begin:ns3 ")
    b = text.index("<!-- end:ns3 -->") + len("<!-- end:ns3 -->")
    open(readme, "w").write(text[:a] + readme_block(setups, seeds) + text[b:])


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
