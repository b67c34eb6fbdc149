#!/usr/bin/env python3
"""Heat map of the impact ratio over landing configurations (the paper's Fig. 5).

usage: plot_impact_map.py MAP.csv OUT.png "qh,qk;qh,qk;..."  (marked configurations n.0, n.1, ...)
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    path, out, marks = sys.argv[1], sys.argv[2], sys.argv[3]
    rows = list(csv.DictReader(open(path)))
    qh = sorted({float(r["q_hip"]) for r in rows})
    qk = sorted({float(r["q_knee"]) for r in rows})
    ih = {v: i for i, v in enumerate(qh)}
    ik = {v: i for i, v in enumerate(qk)}
    grid = [[0.0] * len(qh) for _ in qk]
    for r in rows:
        grid[ik[float(r["q_knee"])]][ih[float(r["q_hip"])]] = float(r["impact_ratio"])

    fig, ax = plt.subplots(figsize=(7.5, 6))
    im = ax.imshow(grid, origin="lower", extent=[qh[0], qh[-1], qk[0], qk[-1]], aspect="auto", cmap="viridis")
    cs = ax.contour(qh, qk, grid, levels=12, colors="white", linewidths=0.5, alpha=0.6)
    ax.clabel(cs, fontsize=7, fmt="%.1f")
    fig.colorbar(im, ax=ax, label=r"impact ratio $\rho = \hat f_n / v_{fall}$  [kg]")
    for i, m in enumerate(marks.split(";")):
        h, k = (float(x) for x in m.split(","))
        ax.plot(h, k, "o", color="red", markersize=6, markeredgecolor="white")
        ax.annotate(f"n.{i}", (h, k), textcoords="offset points", xytext=(6, 6), color="white", fontsize=10, weight="bold")
    ax.set_xlabel(r"$q_1$ hip [rad]")
    ax.set_ylabel(r"$q_2$ knee [rad]")
    ax.set_title("Impact ratio over landing configurations (vertical impulse, eq. 32)")
    fig.tight_layout()
    fig.savefig(out, format="png", dpi=120)


if __name__ == "__main__":
    main()
