#!/usr/bin/python3
"""Learning curve of `rockex learn`.

usage: /usr/bin/python3 learning_plot.py DIR
reads DIR/learning.csv, writes DIR/learning_curve.png: the evaluation
success rate (Wilson 95 % interval as error bars) against the model's
training rows, one line per evaluation condition and source (solid: the
learned models; dashed: random collection of the same size, when
`--random-data` was given), each point labelled with its round (0: the
starting model, shared by both).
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
    colours = {}
    for cond in dict.fromkeys(r["condition"] for r in rows):
        for source in ("learned", "random"):
            pts = [r for r in rows if r["condition"] == cond and r.get("source", "learned") == source]
            if not pts:
                continue
            if source == "random":  # it starts from the shared round-0 model
                pts = [r for r in rows if r["condition"] == cond and r["round"] == "0"][:1] + pts
            xs = [int(r["model_rows"]) for r in pts]
            ys = [float(r["success_rate"]) for r in pts]
            lo = [y - float(r["wilson_low"]) for y, r in zip(ys, pts)]
            hi = [float(r["wilson_high"]) - y for y, r in zip(ys, pts)]
            line = ax.errorbar(xs, ys, yerr=[lo, hi], marker="o" if source == "learned" else "s", capsize=3,
                               linestyle="-" if source == "learned" else "--", color=colours.get(cond),
                               label=f"{cond} ({'own ENGAGE steps' if source == 'learned' else 'random collection'})")
            colours[cond] = line[0].get_color()
            for x, y, r in zip(xs, ys, pts):
                ax.annotate(f"r{r['round']}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlabel("training rows")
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
