#!/usr/bin/python3
"""Plot of `rockex control-map` (paper Fig. 7).

usage: /usr/bin/python3 control_map_plot.py control_map.csv out.png
Left: the optimal direction phi (arrows of length dL_b, colour = phi) over
the (x_rb, z_rb) grid; right: dL_b as a colour map (the paper: at dL_max over
most of the space). The rock is at the origin of the relative frame; the
bucket's capture point is at (x_rb, z_rb) behind it.
"""
import csv
import sys


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError:
        print("control_map_plot: matplotlib/numpy missing (apt-get install python3-matplotlib)", file=sys.stderr)
        return 3
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    x = np.array([float(r["x_rb"]) for r in rows])
    z = np.array([float(r["z_rb"]) for r in rows])
    phi = np.array([float(r["phi"]) for r in rows])
    dl = np.array([float(r["dL_b"]) for r in rows])
    xs, zs = np.unique(x), np.unique(z)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    ax = axes[0]
    q = ax.quiver(x, z, dl * np.cos(phi), dl * np.sin(phi), phi, cmap="twilight", angles="xy", scale_units="xy",
                  scale=max(dl.max(), 1e-9) / (0.8 * (xs[1] - xs[0] if len(xs) > 1 else 0.01)), clim=(-np.pi, np.pi))
    fig.colorbar(q, ax=ax, label=r"$\phi^*$ (rad)")
    ax.set_xlabel(r"$x_{rb}$ (m)")
    ax.set_ylabel(r"$z_{rb}$ (m)")
    ax.set_title(r"(a) optimal direction $\phi^*$ (arrow length $\propto dL_b^*$)")
    ax = axes[1]
    grid = np.full((len(zs), len(xs)), np.nan)
    for xi, zi, d in zip(x, z, dl):
        grid[np.searchsorted(zs, zi), np.searchsorted(xs, xi)] = d
    im = ax.pcolormesh(xs, zs, grid * 1e3, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=ax, label=r"$dL_b^*$ (mm)")
    ax.set_xlabel(r"$x_{rb}$ (m)")
    ax.set_ylabel(r"$z_{rb}$ (m)")
    ax.set_title(r"(b) optimal step length $dL_b^*$")
    r0 = rows[0]
    fig.suptitle("Fig. 7: optimal commands, theta_r %.2f rad, theta_b %.2f rad, lambda_r %.3f m"
                 % (float(r0["theta_r"]), float(r0["theta_b"]), float(r0["lambda_r"])))
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
