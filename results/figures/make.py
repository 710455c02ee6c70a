"""Our figures beside the same data drawn with matplotlib's defaults, so that anyone can see
they tell the same story (issue 34, item 6). For three figures of two bundled runs, it runs the
scenario through the Python package, draws it with `shoal plot` (the command line) and with
matplotlib as most papers in the field would; for a sweep's heatmap, it takes the loss sweep
kept in results/channel/loss/ (bash results/experiments.sh) and its figure. It writes both
into results/figures/ with a README.md that shows them side by side.

    SHOAL_BIN=target/release/shoal python results/figures/make.py

Needs the Python package with its [plot] extra (docs/python.md).
"""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib
import pandas as pd

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import shoal  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
HERE = ROOT / "results" / "figures"
BIN = os.environ.get("SHOAL_BIN", str(ROOT / "target" / "release" / "shoal"))


def names(r):
    """Agent number → name, in the order timeseries.csv numbers them (leader first)."""
    return {0: "leader", **{k: f"AUV{k}" for k in range(1, r.timeseries["agent"].max() + 1)}}


def per_agent(r, ax, x, y):
    """One line per agent of timeseries.csv's column `y` against `x`, with a legend."""
    for k, name in names(r).items():
        a = r.timeseries[r.timeseries["agent"] == k]
        ax.plot(a[x], a[y], label=name)
    ax.legend()


def trajectories(r, ax):
    per_agent(r, ax, "x_m", "y_m")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")


def topology(r, axes):
    t = r.topology
    axes[0].plot(t["t_s"], t["edges"])
    axes[0].set_ylabel("edges in use")
    axes[1].plot(t["t_s"], t["lambda2"])
    axes[1].set_ylabel("λ2")
    axes[1].set_xlabel("t (s)")


def tracking_error_x(r, ax):
    per_agent(r, ax, "t_s", "err_x_m")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tracking error in x (m)")


def loss_heatmap():
    """The loss sweep's median slot error per (policy, loss) cell, as imshow draws it."""
    runs = pd.read_csv(ROOT / "results" / "channel" / "loss" / "runs.csv")
    runs = runs[runs["status"] == "ok"]
    cells = runs.pivot_table(
        index="topology.policy", columns="channel.p", values="formation_error_final_m", aggfunc="median"
    )
    fig, ax = plt.subplots()
    im = ax.imshow(cells.values, origin="lower", aspect="auto")
    ax.set_xticks(range(len(cells.columns)), [f"{p:g}" for p in cells.columns])
    ax.set_yticks(range(len(cells.index)), cells.index)
    ax.set_xlabel("channel.p")
    ax.set_ylabel("topology.policy")
    fig.colorbar(im, label="formation_error_final_m (m)")


FIGURES = [
    ("paper-formation", "trajectories", lambda r: trajectories(r, plt.subplots()[1])),
    ("paper-formation", "topology", lambda r: topology(r, plt.subplots(2, 1, sharex=True)[1])),
    ("paper-sinusoid", "tracking_error_x", lambda r: tracking_error_x(r, plt.subplots()[1])),
]


def main():
    HERE.mkdir(exist_ok=True)
    rows = []
    runs = {}
    with tempfile.TemporaryDirectory() as tmp:
        for scenario, figure, draw in FIGURES:
            out = Path(tmp) / scenario
            if scenario not in runs:
                runs[scenario] = shoal.run(ROOT / "scenarios" / f"{scenario}.toml", out=out)
                subprocess.run([BIN, "plot", str(out)], check=True, capture_output=True)
            r = runs[scenario]
            ours = f"{scenario}-{figure}-shoal.png"
            theirs = f"{scenario}-{figure}-matplotlib.png"
            shutil.copy(out / f"{figure}.png", HERE / ours)
            draw(r)
            plt.savefig(HERE / theirs, dpi=100, metadata={"Software": None})
            plt.close("all")
            rows.append(f"| `{scenario}` {figure} | ![]({ours}) | ![]({theirs}) |")
    sweep = ROOT / "results" / "channel" / "loss"
    shutil.copy(sweep / "heatmap_formation_error_final_m.png", HERE / "loss-sweep-heatmap-shoal.png")
    loss_heatmap()
    plt.savefig(HERE / "loss-sweep-heatmap-matplotlib.png", dpi=100, metadata={"Software": None})
    plt.close("all")
    rows.append(
        "| `loss-sweep` heatmap of formation_error_final_m (results/channel/loss) "
        "| ![](loss-sweep-heatmap-shoal.png) | ![](loss-sweep-heatmap-matplotlib.png) |"
    )
    (HERE / "README.md").write_text(
        "# Our figures beside matplotlib's defaults\n\n"
        "Written by `python results/figures/make.py` (with the Python package and `SHOAL_BIN`): "
        "each bundled run drawn by `shoal plot` and, from the same DataFrames, with matplotlib's "
        "default style, as most papers in the field draw them.\n\n"
        "| run and figure | `shoal plot` | matplotlib defaults |\n|---|---|---|\n" + "\n".join(rows) + "\n\n"
        "`shoal plot` draws at a journal's column width (3.5 in, text 8–9 pt, PNG at 300 dpi; "
        "`--width page` for 7 in); matplotlib's default is 6.4 × 4.8 in at 100 dpi, so its text "
        "comes out smaller once the figure is scaled to a column. The paper formation's six "
        "figures are in [results/paper/formation/](../paper/formation/).\n"
    )
    print(f"wrote {len(rows)} pairs into {HERE.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
