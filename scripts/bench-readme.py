"""Writes the benchmark blocks of docs/ from criterion's estimates of the last bench run.

    cargo bench --bench uan --bench scale && python3 scripts/bench-readme.py
    cargo bench --bench planner && python3 scripts/bench-readme.py planner
    cargo bench --bench engine --bench scenario --bench sweep && python3 scripts/bench-readme.py other
    cargo bench --bench ocean && python3 scripts/bench-readme.py ocean

The first form writes docs/performance.md's `bench` block, the second only the planner's
block (`begin:bench-planner`, docs/planning.md), the third only the block of the engine,
scenario and sweep benches (`begin:bench-other`, docs/performance.md), the fourth only the
ocean's (`begin:bench-ocean`, docs/channel.md).

Reads $CARGO_TARGET_DIR (default target)/criterion/{uan,scale}/*/new/{estimates,benchmark}.json
and rewrites the lines between `<!-- begin:bench` and `<!-- end:bench -->` with
the time per run criterion prints and its 95 % interval, simulated seconds per wall second (bench ids end
in the simulated seconds) and throughput, with the commit and machine that made them.
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

GROUPS = {"uan": "receptions", "scale": "events"}


def machine():
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    return f"{os.cpu_count()} cores, {model}"


def span(mean, lo, hi):
    """Mean and interval in ms below a second, in s above."""
    if mean < 1:
        return f"{mean * 1e3:.1f} ms ({lo * 1e3:.1f}–{hi * 1e3:.1f})"
    return f"{mean:.3f} s ({lo:.3f}–{hi:.3f})"


def main():
    root = Path(__file__).resolve().parent.parent
    target = Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    rows = []
    for group, unit in GROUPS.items():
        for bench in sorted((target / "criterion" / group).glob("*/new")):
            mean, lo, hi, elements = estimate(bench)
            name = json.load(open(bench / "benchmark.json"))["function_id"]
            sim_s = float(re.search(r"_(\d+(?:\.\d+)?)s$", name).group(1))
            rows.append((group, name, mean, lo, hi, sim_s / mean, elements / mean / 1e6, unit))
    # Smallest swarm first within each group.
    rows.sort(key=lambda r: (r[0] != "uan", int(re.search(r"(?:nodes|scale)_(\d+)_", r[1]).group(1))))
    if not rows and sys.argv[1:] not in (["planner"], ["other"], ["ocean"]):
        sys.exit("no criterion estimates: run `cargo bench --bench uan --bench scale` first")
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=root).stdout.strip()
    out = [f"<!-- begin:bench (written by `python3 scripts/bench-readme.py` after `cargo bench --bench uan --bench scale`; commit {rev}, {machine()}) -->",
           "| bench | time per run (95 % interval) | real time | throughput | command |",
           "|---|---|---|---|---|"]
    for group, name, mean, lo, hi, rt, mps, unit in rows:
        # One decimal below 100×, so that a figure just under a round target does not read as it.
        rt_text = f"{rt:,.1f}" if rt < 100 else f"{rt:,.0f}"
        out.append(f"| {group}/{name} | {span(mean, lo, hi)} | **{rt_text}×** | {mps:.2f} M {unit}/s | `cargo bench --bench {group}` |")
    out.append("<!-- end:bench -->")
    if sys.argv[1:] == ["other"]:
        write_block(root / "docs/performance.md", "bench-other", other(target, rev))
    elif sys.argv[1:] == ["ocean"]:
        write_block(root / "docs/channel.md", "bench-ocean", ocean(target, rev))
    elif sys.argv[1:] != ["planner"]:
        write_block(root / "docs/performance.md", "bench", out[:-1])
    # The planner's benches (`cargo bench --bench planner`), if they ran: time per plan.
    plans = [f"<!-- begin:bench-planner (written by `python3 scripts/bench-readme.py` after `cargo bench --bench planner`; commit {rev}, {machine()}) -->",
             "| bench | time per plan (95 % interval) | command |", "|---|---|---|"]
    threads = {}
    for group in ("dpc_random_32_32_10", "dpc_pi10", "dpc_threads", "dpc_layers"):
        for bench in sorted((target / "criterion" / group).glob("*/new")):
            mean, lo, hi, _ = estimate(bench)
            name = json.load(open(bench / "benchmark.json"))["function_id"]
            plans.append(f"| {group}/{name} | {span(mean, lo, hi)} | `cargo bench --bench planner` |")
            if group == "dpc_threads":
                threads[name] = mean
    # The same plan on two threads as on one: the time on two over the time on one.
    for name in sorted(threads):
        if name.endswith("_t1") and name[:-1] + "2" in threads:
            ratio = threads[name[:-1] + "2"] / threads[name]
            plans.append(f"| dpc_threads/{name[:-3]}: two threads / one | {ratio:.2f} | `cargo bench --bench planner` |")
    if sys.argv[1:] == ["planner"]:
        write_block(root / "docs/planning.md", "bench-planner", plans)


def estimate(bench):
    """(mean, low, high) in seconds and the elements per iteration of one criterion bench:
    the figure criterion prints, the slope of linear sampling if it ran, else the mean."""
    est = json.load(open(bench / "estimates.json"))
    fit = est.get("slope") or est["mean"]
    ci = fit["confidence_interval"]
    meta = json.load(open(bench / "benchmark.json"))
    elements = (meta.get("throughput") or {}).get("Elements", 0)
    return fit["point_estimate"] / 1e9, ci["lower_bound"] / 1e9, ci["upper_bound"] / 1e9, elements


def other(target, rev):
    """The engine's hold model (bare heap against shoal's scheduler), the paper formation and
    the loss sweep at one and two jobs, each with its ratio where two are compared."""
    out = [f"<!-- begin:bench-other (written by `python3 scripts/bench-readme.py other` after `cargo bench --bench engine --bench scenario --bench sweep`; commit {rev}, {machine()}) -->",
           "| bench | time per iteration (95 % interval) | throughput | command |", "|---|---|---|---|"]
    found = {}
    for group, unit, bench_name in (("hold", "events", "engine"), ("scenario", "events", "scenario"), ("sweep", "runs", "sweep")):
        for bench in sorted((target / "criterion" / group).glob("**/new")):
            mean, lo, hi, n = estimate(bench)
            name = "/".join(bench.relative_to(target / "criterion" / group).parts[:-1])
            found[(group, name)] = mean
            rate = f"{n / mean:.1f} {unit}/s" if unit == "runs" else f"{n / mean / 1e6:.2f} M {unit}/s"
            out.append(f"| {group}/{name} | {span(mean, lo, hi)} | {rate} | `cargo bench --bench {bench_name}` |")
    for pending in ("1000", "10000"):
        a, b = found.get(("hold", f"bare_heap/{pending}")), found.get(("hold", f"shoal_scheduler/{pending}"))
        if a and b:
            out.append(f"| hold, {pending} pending: shoal's scheduler against a bare `BinaryHeap` | **{a / b:.2f}×** the bare heap's speed | | `cargo bench --bench engine` |")
    one, two = found.get(("sweep", "loss_sweep_jobs_1")), found.get(("sweep", "loss_sweep_jobs_2"))
    if one and two:
        out.append(f"| loss sweep, 2 jobs against 1 | **{one / two:.2f}×** | | `cargo bench --bench sweep` |")
    return out


def write_block(doc, name, lines):
    """Replaces block NAME of `doc` (its markers included) with `lines` and an end marker."""
    lines = lines + [f"<!-- end:{name} -->"]
    print("\n".join(lines))
    text = doc.read_text()
    a = text.index(f"<!-- begin:{name}")
    b = text.index(f"<!-- end:{name} -->") + len(f"<!-- end:{name} -->")
    doc.write_text(text[:a] + "\n".join(lines) + text[b:])


def ocean(target, rev):
    """The ocean's table, a lookup, and 1,000 nodes through the rays against straight lines
    (the table built before), with the ratio issue 27 bounds at 1.5."""
    out = [f"<!-- begin:bench-ocean (written by `python3 scripts/bench-readme.py ocean` after `cargo bench --bench ocean`; commit {rev}, {machine()}) -->",
           "| bench | time per iteration (95 % interval) | command |", "|---|---|---|"]
    found = {}
    for bench in sorted((target / "criterion" / "ocean").glob("*/new")):
        mean, lo, hi, _ = estimate(bench)
        name = bench.parent.name
        found[name] = mean
        shown = f"{mean * 1e9:.0f} ns ({lo * 1e9:.0f}–{hi * 1e9:.0f})" if mean < 1e-6 else span(mean, lo, hi)
        out.append(f"| ocean/{name} | {shown} | `cargo bench --bench ocean` |")
    rays, thorp = found.get("rays_nodes_1000_60s"), found.get("thorp_nodes_1000_60s")
    if rays and thorp:
        out.append(f"| 1,000 nodes, rays against straight lines (table built) | **{rays / thorp:.2f}×** the straight-line time | `cargo bench --bench ocean` |")
    rows, flat, straight = (found.get(f"ridge_{k}_nodes_50_600s") for k in ("rows", "flat", "thorp"))
    if rows and flat and straight:
        out.append(f"| 50 nodes over the ridge, rows built in the run, against the flat ocean's table (built before) | **{rows / flat:.1f}×** the flat time, **{rows / straight:.1f}×** the straight-line time | `cargo bench --bench ocean -- ridge` |")
    return out


if __name__ == "__main__":
    main()
