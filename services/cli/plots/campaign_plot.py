#!/usr/bin/python3
"""Plots of `rockex campaign` (paper Fig. 8) from its CSVs.

usage: /usr/bin/python3 campaign_plot.py DIR
reads DIR/trials.csv and DIR/trajectories.csv (ground truth), writes
DIR/fig8_trajectories.png: for the smallest and the largest rock, the
bucket (its inner outline every ~1 s, coloured by time) and the rock
centre over a trial — a successful one when there is one, else the trial
that ended closest (marked FAILED).
"""
import csv
import math
import os
import sys

# The simulator's default bucket, inner surfaces D-C-A-B-E in the bucket
# frame (common/sim/bucket.h), metres; origin = capture point.
BUCKET = [(-0.100, 0.115), (-0.085, -0.005), (-0.050, -0.040), (0.110, -0.040), (0.160, -0.046)]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def outline(x, z, th):
    c, s = math.cos(th), math.sin(th)
    return [x + c * px - s * pz for px, pz in BUCKET], [z + s * px + c * pz for px, pz in BUCKET]


def pick(trials, rock_id):
    rows = [t for t in trials if t["rock_id"] == rock_id]
    ok = [t for t in rows if t["success"] == "1"]
    if ok:
        return ok[0], True
    done = [t for t in rows if t["r_r_m"] not in ("", None)]
    done.sort(key=lambda t: float(t["r_r_m"]))
    return (done[0] if done else (rows[0] if rows else None)), False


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
        print("campaign_plot: matplotlib is not installed (apt-get install python3-matplotlib)", file=sys.stderr)
        return 3
    trials = read(os.path.join(out, "trials.csv"))
    traj = read(os.path.join(out, "trajectories.csv"))
    if not trials or not traj:
        print("campaign_plot: no trials or no trajectories to plot", file=sys.stderr)
        return 1
    by_len = sorted({(float(t["rock_length_m"] or "nan"), t["rock_id"]) for t in trials if t["rock_length_m"]})
    rocks = [by_len[0][1]] + ([by_len[-1][1]] if len(by_len) > 1 and by_len[-1][1] != by_len[0][1] else [])
    fig, axes = plt.subplots(1, len(rocks), figsize=(6.5 * len(rocks), 5), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for ax, rock in zip(axes[0], rocks):
        trial, success = pick(trials, rock)
        if trial is None:
            continue
        pts = [p for p in traj if p["trial"] == trial["trial"]]
        if not pts:
            continue
        t_end = max(float(p["t_s"]) for p in pts) or 1.0
        last_t = -1e9
        for p in pts:
            t = float(p["t_s"])
            if t - last_t < 1.0 and p is not pts[-1]:
                continue
            last_t = t
            bx, bz = outline(float(p["bucket_x_m"]), float(p["bucket_z_m"]), float(p["bucket_theta_rad"]))
            ax.plot(bx, bz, color=cmap(t / t_end), lw=1.2, alpha=0.8)
        ax.plot([float(p["bucket_x_m"]) for p in pts], [float(p["bucket_z_m"]) for p in pts], "k--", lw=0.8,
                label="capture point")
        rx = [float(p["rock_x_m"]) for p in pts]
        rz = [float(p["rock_z_m"]) for p in pts]
        ax.plot(rx, rz, "r-", lw=1.5, label="rock centre")
        lam = float(trial["rock_length_m"])
        for i in (0, len(pts) - 1):
            ax.add_patch(plt.Circle((rx[i], rz[i]), lam / 2, color="r", fill=False, ls=":" if i == 0 else "-"))
        stages = {}
        for p in pts:
            stages.setdefault(p["stage"], p)
        for st, p in stages.items():
            if st in ("STAGE_ENGAGE", "STAGE_SCOOP"):
                ax.annotate(st.replace("STAGE_", "").lower(), (float(p["bucket_x_m"]), float(p["bucket_z_m"])),
                            fontsize=8, xytext=(4, -10), textcoords="offset points")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.set_title("%s (%.2f m), trial %s: %s" % (rock, lam, trial["trial"], "captured" if success else "FAILED"))
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle("Fig. 8: bucket (colour: time) and rock trajectories, %s, %s controller"
                 % (trials[0]["condition"], trials[0]["controller"]))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig8_trajectories.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
