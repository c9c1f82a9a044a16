#!/usr/bin/python3
"""Plot of `rockex lambda-study` (paper Fig. 6) from its CSV.

usage: /usr/bin/python3 lambda_study.py DIR
reads DIR/lambda_steps.csv, writes DIR/lambda_study.png: one panel per rock,
the mean lambda_r estimate across trials against step with a +-1 standard
deviation band (across trials), the filter's own mean sd as dotted lines,
and the true length dashed; with DIR/nis_steps.csv, a last panel of the NIS
per step (mean, median, 95th percentile, log scale) against the chi2(3)
mean, median and 95 % point.
"""
import csv
import os
import sys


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
        print("lambda_study: matplotlib is not installed (apt-get install python3-matplotlib)", file=sys.stderr)
        return 3
    with open(os.path.join(out, "lambda_steps.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    rocks = []
    for r in rows:
        if r["rock_id"] not in rocks:
            rocks.append(r["rock_id"])
    if not rocks:
        print("lambda_study: no rows in lambda_steps.csv", file=sys.stderr)
        return 1
    nis_path = os.path.join(out, "nis_steps.csv")
    nis = []
    if os.path.exists(nis_path):
        with open(nis_path, newline="") as f:
            nis = list(csv.DictReader(f))
    panels = len(rocks) + (1 if nis else 0)
    fig, axes = plt.subplots(1, panels, figsize=(5 * panels, 4), squeeze=False)
    if nis:
        ax = axes[0][-1]
        k = [int(r["step"]) for r in nis]
        ax.plot(k, [float(r["mean"]) for r in nis], color="tab:red", lw=2, label="mean")
        ax.plot(k, [float(r["median"]) for r in nis], color="tab:green", lw=2, label="median")
        ax.plot(k, [float(r["p95"]) for r in nis], color="tab:purple", lw=1, label="95th percentile")
        for y, name, style in ((3.0, "chi2(3) mean 3", "--"), (2.366, "chi2(3) median 2.37", ":"),
                               (7.815, "chi2(3) 95 % point 7.81", "-.")):
            ax.axhline(y, color="k", ls=style, lw=1, label=name)
        ax.set_yscale("log")
        ax.set_title("NIS per step (%s updates)" % sum(int(r["updates"]) for r in nis))
        ax.set_xlabel("step")
        ax.set_ylabel("NIS")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="best")
    for ax, rock in zip(axes[0], rocks):
        rs = [r for r in rows if r["rock_id"] == rock]
        k = [int(r["step"]) for r in rs]
        mean = [float(r["mean_m"]) for r in rs]
        sd = [float(r["sd_m"]) for r in rs]
        fsd = [float(r["mean_filter_sd_m"]) for r in rs]
        truth = float(rs[0]["true_length_m"])
        n = max(int(r["trials"]) for r in rs)
        ax.fill_between(k, [m - s for m, s in zip(mean, sd)], [m + s for m, s in zip(mean, sd)],
                        color="tab:blue", alpha=0.25, label="mean $\\pm$ sd across trials")
        ax.plot(k, mean, color="tab:blue", lw=2, label="mean estimate")
        ax.plot(k, [m + s for m, s in zip(mean, fsd)], color="tab:blue", ls=":", lw=1, label="mean $\\pm$ filter sd")
        ax.plot(k, [m - s for m, s in zip(mean, fsd)], color="tab:blue", ls=":", lw=1)
        ax.axhline(truth, color="k", ls="--", lw=1.5, label="true length %.2f m" % truth)
        ax.set_title("%s (%d trials)" % (rock, n))
        ax.set_xlabel("step")
        ax.set_ylabel("$\\lambda_r$ estimate (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle("Rock length estimate online (paper Fig. 6)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "lambda_study.png"), dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
