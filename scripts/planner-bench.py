"""Writes results/planner/{runs.csv,README.md}: DPC, independent A* and prioritized planning on
bundled MovingAI maps (mapf/) with a communication constraint that binds and can be kept.

    cargo build --profile dist && python3 scripts/planner-bench.py [--timeout S]

The instances are mapf/<map>-pi10-1.scen, written by `shoal scen --map mapf/<map>.map
--agents 100 --pi 10 --seed 1`: consecutive agents within π = 10 cells at their starts and
goals. Every run is `shoal plan --map ... --scen ... --agents K --pi 10 --planner P` (MAPF
mode: 4-connected, unit moves and waits; the chain k, k + 1 must stay within π), with a
wall-clock limit per run; a run past it is reported as such. Runtime is the planner's own
`runtime_s`, from one run, on the machine named in the README. `tests/it/planner.rs` replans
the quick rows (K ≤ 25) and fails if any column but the runtime moved.
"""

import csv
import os
import subprocess
import sys
import tempfile
from pathlib import Path

MAPS = ["random-32-32-10", "room-32-32-4", "warehouse-10-20-10-2-1"]
AGENTS = [10, 25, 50, 100]
PLANNERS = ["dpc", "independent", "prioritized"]
PI = 10


def main():
    timeout = float(sys.argv[sys.argv.index("--timeout") + 1]) if "--timeout" in sys.argv else 120.0
    root = Path(__file__).resolve().parent.parent
    target = Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    shoal = target / "dist" / "shoal"
    rows = []
    for m in MAPS:
        for k in AGENTS:
            for p in PLANNERS:
                with tempfile.TemporaryDirectory() as out:
                    cmd = [str(shoal), "plan", "--map", f"mapf/{m}.map", "--scen", f"mapf/{m}-pi10-1.scen",
                           "--agents", str(k), "--pi", str(PI), "--planner", p, "--out", out]
                    try:
                        r = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=timeout)
                    except subprocess.TimeoutExpired:
                        rows.append(dict(map=m, agents=k, planner=p, status=f"over {timeout:.0f} s"))
                        print(m, k, p, "timeout", flush=True)
                        continue
                    # 1: a plan that is not solved (its summary says so); anything else failed.
                    if r.returncode not in (0, 1):
                        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr}")
                    s = next(csv.DictReader(open(Path(out) / "plan_summary.csv")))
                    s.update(map=m, status="ok")
                    rows.append(s)
                    print(m, k, p, s["solved"], s["runtime_s"], flush=True)
    fields = ["map", "agents", "planner", "status", "sum_of_costs", "makespan", "iterations", "collisions",
              "comm_violations", "runtime_s", "solved"]
    results = root / "results" / "planner"
    results.mkdir(parents=True, exist_ok=True)
    with open(results / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in fields})
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True,
                            text=True).stdout.strip()
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    lines = [
        "# Planning where the communication constraint binds",
        "",
        "Written by `python3 scripts/planner-bench.py` (after `cargo build --profile dist`) at commit "
        f"{commit}, on {os.cpu_count()} cores ({model}); runtimes are one run each. The raw rows are "
        "[runs.csv](runs.csv).",
        "",
        f"Instances: `mapf/<map>-pi10-1.scen` (the first K rows), written by `shoal scen --map "
        f"mapf/<map>.map --agents 100 --pi {PI} --seed 1`: consecutive agents are within π = {PI} cells "
        "of each other at their starts and at their goals, so the constraint can be kept, and it binds "
        "(independent A* breaks it). Every run is `shoal plan --map ... --scen ... --agents K "
        f"--pi {PI} --planner P`: MAPF mode (4-connected, unit moves and waits; sum of costs by the "
        "MovingAI convention), the chain (k, k + 1) must stay within π; a run is solved with no "
        f"collision and no π violation. Runs past {timeout:.0f} s are stopped.",
        "",
        "| map | K | planner | solved | sum of costs | makespan | iterations | collisions | π violations | runtime |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"| {r['map']} | {r['agents']} | {r['planner']} | {r['status']} | | | | | | |")
            continue
        rt = float(r["runtime_s"])
        runtime = f"{rt * 1e3:.1f} ms" if rt < 1 else f"{rt:.2f} s"
        lines.append(f"| {r['map']} | {r['agents']} | {r['planner']} | {'yes' if r['solved'] == 'true' else 'no'} | "
                     f"{r['sum_of_costs']} | {r['makespan']} | {r['iterations']} | {r['collisions']} | "
                     f"{r['comm_violations']} | {runtime} |")
    lines += [
        "",
        "The maps are from the MovingAI MAPF benchmark (Sturtevant, \"Benchmarks for Grid-Based "
        "Pathfinding\", IEEE TCIAIG 2012; Stern et al., \"Multi-Agent Pathfinding: Definitions, "
        "Variants, and Benchmarks\", SoCS 2019), see `mapf/README.md`.",
        "",
    ]
    (results / "README.md").write_text("\n".join(lines))


if __name__ == "__main__":
    main()
