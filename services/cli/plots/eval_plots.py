#!/usr/bin/python3
"""Plots of `rockex eval` (paper Fig. 5 and Table I) from its CSVs.

usage: /usr/bin/python3 eval_plots.py DIR
reads DIR/learning_curve.csv and DIR/rock_length_effect.csv, writes
DIR/learning_curve.png and DIR/rock_length_effect.png.
"""
import csv
import os
import sys

OUTPUTS = ["dx_rb", "dz_rb", "dtheta_r"]
LABELS = {"dx_rb": r"$\Delta x_{rb}$", "dz_rb": r"$\Delta z_{rb}$", "dtheta_r": r"$\Delta \theta_r$"}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("eval_plots: matplotlib is not installed (apt-get install python3-matplotlib)", file=sys.stderr)
        return 3

    curve = read(os.path.join(out, "learning_curve.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, metric, title in ((axes[0], "nlpd", "(a) NLPD"), (axes[1], "nmse", "(b) NMSE")):
        for name in OUTPUTS:
            rows = [r for r in curve if r["output"] == name]
            x = [int(r["train_size"]) for r in rows]
            y = [float(r[metric + "_mean"]) for r in rows]
            e = [float(r[metric + "_std"]) for r in rows]
            ax.errorbar(x, y, yerr=e, marker="o", ms=3, capsize=2, label=LABELS[name])
        ax.set_xlabel("training set size")
        ax.set_ylabel(metric.upper())
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "learning_curve.png"), dpi=120)

    table = read(os.path.join(out, "rock_length_effect.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    width = 0.35
    for ax, metric in ((axes[0], "nlpd"), (axes[1], "nmse")):
        for k, cond in enumerate(("true", "mean")):
            vals = [float(next(r for r in table if r["rock_length"] == cond and r["output"] == o)[metric + "_mean"])
                    for o in OUTPUTS]
            ax.bar([i + (k - 0.5) * width for i in range(len(OUTPUTS))], vals, width, label=cond + " rock length")
        ax.set_xticks(range(len(OUTPUTS)))
        ax.set_xticklabels([LABELS[o] for o in OUTPUTS])
        ax.set_ylabel(metric.upper())
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend()
    size = table[0]["train_size"] if table else "?"
    fig.suptitle("Effect of rock length accuracy (training size %s)" % size)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "rock_length_effect.png"), dpi=120)
    print("eval_plots: wrote learning_curve.png and rock_length_effect.png in " + out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
