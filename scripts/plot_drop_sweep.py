#!/usr/bin/env python3
"""Plot leg_sim drop-sweep: plot_drop_sweep.py SERIES.csv FIG6.png FIG7.png.

Like the paper's Figs. 6 and 7: regenerated energy e_reg over time, one curve per
case (landing configuration n.0-n.5; impedance settings at n.4).
"""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    studies = OrderedDict()
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            cases = studies.setdefault(row["study"], OrderedDict())
            c = cases.setdefault(row["case"], ([], []))
            c[0].append(float(row["time_s"]))
            c[1].append(float(row["regen_energy_j"]))
    return studies


def plot(cases, out, title):
    fig, ax = plt.subplots(figsize=(8, 5))
    for name, (t, e) in cases.items():
        ax.plot(t, e, label=name)
    ax.set_xlabel("time since release [s]")
    ax.set_ylabel("regenerated energy e_reg [J]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, format="png", dpi=110)


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: plot_drop_sweep.py SERIES.csv FIG6.png FIG7.png")
    s = load(sys.argv[1])
    plot(s.get("fig6", {}), sys.argv[2], "Drop from 0.5 m, fixed impedance: landing configurations (cf. paper Fig. 6)")
    plot(s.get("fig7", {}), sys.argv[3], "Drop from 0.5 m, configuration n.4: joint impedances (cf. paper Fig. 7)")


if __name__ == "__main__":
    main()
