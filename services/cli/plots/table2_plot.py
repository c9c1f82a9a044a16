#!/usr/bin/python3
"""Bar chart of `rockex reproduce table2` (the paper's Table II analog).

usage: /usr/bin/python3 table2_plot.py DIR
reads DIR/table.json, writes DIR/table2.png: per condition, one bar per
controller variant (success rate, Wilson 95 % interval as error bars) and
the paper's reported rate as a black tick.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out):
    doc = json.load(open(os.path.join(out, "table.json")))
    variants = [v["name"] for v in doc["variants"]]
    conditions = []
    for c in doc["cells"]:
        if c["condition"] not in conditions:
            conditions.append(c["condition"])
    cell = {(c["variant"], c["condition"]): c for c in doc["cells"]}
    width = 0.8 / max(1, len(variants))
    fig, ax = plt.subplots(figsize=(2.2 + 2.2 * len(conditions), 4.2))
    for i, v in enumerate(variants):
        xs, ys, lo, hi = [], [], [], []
        for j, cond in enumerate(conditions):
            c = cell.get((v, cond))
            if not c or c["trials"] == 0:
                continue
            xs.append(j - 0.4 + width * (i + 0.5))
            ys.append(c["success_rate"])
            lo.append(c["success_rate"] - c["wilson95"][0])
            hi.append(c["wilson95"][1] - c["success_rate"])
        ax.bar(xs, ys, width * 0.9, yerr=[lo, hi], capsize=3, label=v)
    for j, cond in enumerate(conditions):
        paper = next(c["paper_rate"] for c in doc["cells"] if c["condition"] == cond)
        ax.plot([j - 0.42, j + 0.42], [paper, paper], "k-", lw=2, label="paper (reported)" if j == 0 else None)
    ax.set_xticks(range(len(conditions)))
    ax.set_xticklabels(conditions)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate (Wilson 95 %)")
    ax.set_title(f"Table II analog: {doc['trials_per_cell']} trials per cell, seed {doc['evaluation_seed']}, "
                 f"model {doc['model_rows']} rows", fontsize=9)
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "table2.png"), dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
