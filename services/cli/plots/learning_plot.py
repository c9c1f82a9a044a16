#!/usr/bin/python3
"""Learning curve of `rockex learn`.

usage: /usr/bin/python3 learning_plot.py DIR
reads DIR/learning.csv, writes DIR/learning_curve.png: the evaluation
success rate (Wilson 95 % interval as error bars) against the model's
training rows, one line per evaluation condition, each point labelled with
its round (0: the starting model).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out):
    rows = list(csv.DictReader(open(os.path.join(out, "learning.csv"), newline="")))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for cond in dict.fromkeys(r["condition"] for r in rows):
        pts = [r for r in rows if r["condition"] == cond]
        xs = [int(r["model_rows"]) for r in pts]
        ys = [float(r["success_rate"]) for r in pts]
        lo = [y - float(r["wilson_low"]) for y, r in zip(ys, pts)]
        hi = [float(r["wilson_high"]) - y for y, r in zip(ys, pts)]
        ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=cond)
        for x, y, r in zip(xs, ys, pts):
            ax.annotate(f"r{r['round']}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlabel("training rows (random collection + the controller's own ENGAGE steps)")
    ax.set_ylabel("success rate (Wilson 95 %)")
    ax.set_ylim(0, 1.05)
    ax.set_title("rockex learn: success on the evaluation seed after each round", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "learning_curve.png"), dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
