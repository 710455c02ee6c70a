"""Writes results/planner/{runs.csv,README.md}: DPC, independent A* and prioritized planning on
bundled MovingAI maps (mapf/), where a communication constraint binds and, without one, at
scale, beside EECBS when it is given.

    cargo build --profile dist && python3 scripts/planner-bench.py [--timeout S] [--eecbs BIN]

Where π binds: mapf/<map>-pi10-1.scen for K ≤ 100 and mapf/<map>-pi10-k200-1.scen for
K = 200, written by `shoal scen --map mapf/<map>.map --agents 100 (200) --pi 10 --seed 1`:
consecutive agents within π = 10 cells at their starts and goals. Every run is `shoal plan
--map ... --scen ... --agents K --pi 10 --planner P` (MAPF mode: 4-connected, unit moves and
waits; the chain k, k + 1 must stay within π).

Without π, at scale: random-32-32-10 with MovingAI's random-1 list (K = 100, 200, 400) and
warehouse-10-20-10-2-1 with mapf/warehouse-10-20-10-2-1-uniform-1.scen (K = 200, 400, 800).
With --eecbs BIN (built by scripts/eecbs/build.sh), EECBS (w = 1.2) plans each of these rows
right after DPC, on the same machine in the same run, and the table gives their runtime
ratio.

Every run has a wall-clock limit; a run past it is reported as such. Runtime is the planner's
own (`runtime_s`; EECBS's own "runtime"), one run each, on the machine named in the README.
`tests/it/planner.rs` replans the quick rows (K ≤ 25) and fails if any column but the runtime
moved.
"""

import csv
import os
import subprocess
import sys
import tempfile
from pathlib import Path

PI = 10
PLANNERS = ["dpc", "independent", "prioritized"]
# (map, K, scen, π): the π table, then the table without π.
BINDING = [(m, k, f"{m}-pi10-1.scen" if k <= 100 else f"{m}-pi10-k200-1.scen", PI)
           for m in ["random-32-32-10", "room-32-32-4", "warehouse-10-20-10-2-1"]
           for k in [10, 25, 50, 100, 200]]
SCALE = ([("random-32-32-10", k, "random-32-32-10-random-1.scen", None) for k in [100, 200, 400]]
         + [("warehouse-10-20-10-2-1", k, "warehouse-10-20-10-2-1-uniform-1.scen", None)
            for k in [200, 400, 800]])
FIELDS = ["map", "scen", "pi", "agents", "planner", "status", "sum_of_costs", "makespan", "iterations",
          "collisions", "comm_violations", "runtime_s", "solved"]


def arg(name, default):
    return sys.argv[sys.argv.index(name) + 1] if name in sys.argv else default


def no_room(root, shoal):
    """Why random-32-32-10 has no K = 800 row: MovingAI's list stops short, and `shoal scen`
    (asked here) cannot place that many distinct starts and goals on the map."""
    listed = sum(1 for _ in open(root / "mapf" / "random-32-32-10-random-1.scen")) - 1
    with tempfile.TemporaryDirectory() as out:
        r = subprocess.run([str(shoal), "scen", "--map", "mapf/random-32-32-10.map", "--agents", "800",
                            "--pi", "1000", "--seed", "1", "--out", f"{out}/s.scen"],
                           cwd=root, capture_output=True, text=True)
    why = r.stderr.strip().removeprefix("error: ") if r.returncode != 0 else "it places them"
    return (f"random-32-32-10 has no K = 800 row: MovingAI's list holds {listed} agents, and "
            f"`shoal scen --map mapf/random-32-32-10.map --agents 800` refuses ({why}).")


def shoal_row(root, shoal, m, k, scen, pi, planner, timeout):
    with tempfile.TemporaryDirectory() as out:
        cmd = [str(shoal), "plan", "--map", f"mapf/{m}.map", "--scen", f"mapf/{scen}", "--agents", str(k),
               "--planner", planner, "--out", out] + (["--pi", str(pi)] if pi else [])
        row = dict(map=m, scen=scen, pi=pi or "", agents=k, planner=planner)
        try:
            r = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return dict(row, status=f"over {timeout:.0f} s")
        # 1: a plan that is not solved (its summary says so); anything else failed.
        if r.returncode not in (0, 1):
            sys.exit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr}")
        s = next(csv.DictReader(open(Path(out) / "plan_summary.csv")))
        return dict(s, **row, status="ok")


def eecbs_row(root, eecbs, m, k, scen, timeout):
    """EECBS with w = 1.2 and its own time limit; its csv row gives runtime and cost (−1: none)."""
    with tempfile.TemporaryDirectory() as out:
        stats = Path(out) / "stats.csv"
        cmd = [eecbs, "-m", f"mapf/{m}.map", "-a", f"mapf/{scen}", "-o", str(stats), "-k", str(k),
               "-t", str(timeout), "--suboptimality=1.2"]
        r = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=timeout + 60)
        row = dict(map=m, scen=scen, pi="", agents=k, planner="eecbs")
        if r.returncode != 0 or not stats.exists():
            sys.exit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr}")
        s = next(csv.DictReader(open(stats)))
        cost, runtime = int(s["solution cost"]), float(s["runtime"])
        if cost < 0:
            return dict(row, status=f"over {timeout:.0f} s" if runtime >= timeout else "failed")
        return dict(row, status="ok", sum_of_costs=cost, runtime_s=runtime, solved="true")


def runtime(r):
    rt = float(r["runtime_s"])
    return f"{rt * 1e3:.1f} ms" if rt < 1 else f"{rt:.2f} s"


def main():
    timeout = float(arg("--timeout", 120.0))
    eecbs = arg("--eecbs", None)
    made = Path(eecbs or "").with_suffix(".source")
    source = made.read_text().strip() if eecbs and made.exists() else "a copy"
    root = Path(__file__).resolve().parent.parent
    target = Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    shoal = target / "dist" / "shoal"
    rows = []
    for m, k, scen, pi in BINDING + SCALE:
        for p in PLANNERS:
            rows.append(shoal_row(root, shoal, m, k, scen, pi, p, timeout))
            print(m, k, p, rows[-1]["status"], rows[-1].get("runtime_s", ""), flush=True)
        if eecbs and pi is None:
            rows.append(eecbs_row(root, eecbs, m, k, scen, timeout))
            print(m, k, "eecbs", rows[-1]["status"], rows[-1].get("runtime_s", ""), flush=True)
    results = root / "results" / "planner"
    results.mkdir(parents=True, exist_ok=True)
    with open(results / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in FIELDS})
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True,
                            text=True).stdout.strip()
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    lines = [
        "# Planning where the communication constraint binds, and at scale",
        "",
        "Written by `python3 scripts/planner-bench.py` (after `cargo build --profile dist`"
        + (", with `--eecbs`" if eecbs else "") + f") at commit {commit}, on {os.cpu_count()} cores ({model}); "
        "runtimes are one run each. The raw rows are [runs.csv](runs.csv).",
        "",
        "## Where π binds",
        "",
        f"Instances: `mapf/<map>-pi10-1.scen` (the first K rows, K ≤ 100) and `mapf/<map>-pi10-k200-1.scen` "
        f"(K = 200), written by `shoal scen --map mapf/<map>.map --agents 100 (200) --pi {PI} --seed 1`: "
        f"consecutive agents are within π = {PI} cells of each other at their starts and at their goals, "
        "so the constraint can be kept, and it binds (independent A* breaks it). Every run is `shoal plan "
        f"--map ... --scen ... --agents K --pi {PI} --planner P`: MAPF mode (4-connected, unit moves and "
        "waits; sum of costs by the MovingAI convention), the chain (k, k + 1) must stay within π; a run is "
        f"solved with no collision and no π violation. Runs past {timeout:.0f} s are stopped. EECBS does "
        "not keep π, so it has no rows in this table.",
        "",
        "| map | K | planner | solved | sum of costs | makespan | iterations | collisions | π violations | runtime |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["pi"] == "":
            continue
        if r["status"] != "ok":
            lines.append(f"| {r['map']} | {r['agents']} | {r['planner']} | {r['status']} | | | | | | |")
            continue
        lines.append(f"| {r['map']} | {r['agents']} | {r['planner']} | {'yes' if r['solved'] == 'true' else 'no'} | "
                     f"{r['sum_of_costs']} | {r['makespan']} | {r['iterations']} | {r['collisions']} | "
                     f"{r['comm_violations']} | {runtime(r)} |")
    lines += [
        "",
        "## Without π, at scale",
        "",
        "random-32-32-10 with MovingAI's own `random-32-32-10-random-1.scen` (its first K rows), and "
        "warehouse-10-20-10-2-1 with `mapf/warehouse-10-20-10-2-1-uniform-1.scen` (starts and goals uniform "
        "over the largest open region, see `mapf/README.md`). Every run is `shoal plan --map ... --scen ... "
        "--agents K --planner P`; a plan is solved with no collision. "
        + no_room(root, shoal) + " "
        + ("EECBS (Li, Ruml & Koenig, AAAI 2021; bounded-suboptimal, w = 1.2, the solver most MAPF papers "
           f"compare against) ran each row right after DPC, built by `scripts/eecbs/build.sh` from {source} of "
           "its public repository and run as an external program with the same time limit; the last column is "
           "DPC's runtime over EECBS's on that row."
           if eecbs else "EECBS was not given (`--eecbs`), so it has no rows here."),
        "",
        "| map | K | planner | solved | sum of costs | makespan | iterations | collisions | runtime | DPC / EECBS runtime |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    scale = [r for r in rows if r["pi"] == ""]
    for r in scale:
        if r["status"] != "ok":
            lines.append(f"| {r['map']} | {r['agents']} | {r['planner']} | {r['status']} | | | | | | |")
            continue
        ratio = ""
        if r["planner"] == "eecbs":
            dpc = next(d for d in scale if d["map"] == r["map"] and d["agents"] == r["agents"]
                       and d["planner"] == "dpc")
            if dpc["status"] == "ok":
                ratio = f"{float(dpc['runtime_s']) / float(r['runtime_s']):.2f}"
        lines.append(f"| {r['map']} | {r['agents']} | {r['planner']} | {'yes' if r['solved'] == 'true' else 'no'} | "
                     f"{r['sum_of_costs']} | {r.get('makespan', '')} | {r.get('iterations', '')} | "
                     f"{r.get('collisions', '')} | {runtime(r)} | {ratio} |")
    lines += [
        "",
        "The maps and random-1 are from the MovingAI MAPF benchmark (Sturtevant, \"Benchmarks for Grid-Based "
        "Pathfinding\", IEEE TCIAIG 2012; Stern et al., \"Multi-Agent Pathfinding: Definitions, Variants, and "
        "Benchmarks\", SoCS 2019), see `mapf/README.md`.",
        "",
    ]
    (results / "README.md").write_text("\n".join(lines))


if __name__ == "__main__":
    main()
