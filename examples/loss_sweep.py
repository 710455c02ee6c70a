"""The loss sweep from Python: every policy's final formation error and delivery ratio against
the Bernoulli loss probability (the figures `shoal plot results/loss-sweep` draws), from the
runs `shoal.sweep` hands back as a DataFrame.

    python examples/loss_sweep.py [--out DIR]   # writes DIR/loss_sweep.png and .svg

Needs the package (docs/python.md) and matplotlib.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import shoal

ROOT = Path(__file__).resolve().parent.parent


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "results" / "loss-sweep-python"))
    args = ap.parse_args()
    runs = shoal.sweep(ROOT / "scenarios" / "loss-sweep.toml")
    ok = runs[runs["status"] == "ok"]
    print(f"{len(runs)} runs, {len(ok)} ok")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, metric, label in [
        (axes[0], "formation_error_final_m", "final formation error (m)"),
        (axes[1], "pdr", "packet delivery ratio"),
    ]:
        for policy, g in ok.groupby("topology.policy"):
            # Median with the quartiles: the error is skewed and cannot go below zero.
            q = g.groupby("channel.p")[metric].quantile([0.25, 0.5, 0.75]).unstack()
            ax.plot(q.index, q[0.5], marker="o", label=policy)
            ax.fill_between(q.index, q[0.25], q[0.75], alpha=0.2)
        ax.set_xlabel("Bernoulli loss probability p")
        ax.set_ylabel(label)
    axes[0].legend(title="policy", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(out / f"loss_sweep.{ext}")
    print(f"wrote {out / 'loss_sweep.png'} and .svg")


if __name__ == "__main__":
    main()
