#!/usr/bin/env python3
"""Plot leg_sim cyclic: plot_cyclic.py JUMPS.csv OUT.png TITLE.

The paper's Fig. 11: regenerated energy per jump (bars) and cumulative (lines), one
colour per landing (optimised, baseline), from leg_sim cyclic's per-jump table.
"""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"optimized": "tab:green", "baseline": "tab:gray"}


def load(path):
    runs = OrderedDict()
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            r = runs.setdefault(row["landing"], {"jump": [], "regen": [], "cum": []})
            r["jump"].append(int(row["jump"]))
            r["regen"].append(float(row["regen_energy_j"]))
            r["cum"].append(float(row["cumulative_regen_energy_j"]))
    return runs


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: plot_cyclic.py JUMPS.csv OUT.png TITLE")
    runs = load(sys.argv[1])
    if not runs:
        sys.exit("plot_cyclic.py: no jumps in " + sys.argv[1])
    fig, (ax_jump, ax_cum) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    width = 0.8 / len(runs)
    for i, (name, r) in enumerate(runs.items()):
        colour = COLOURS.get(name, None)
        x = [j - 0.4 + width * (i + 0.5) for j in r["jump"]]
        ax_jump.bar(x, r["regen"], width=width, color=colour, label=name)
        ax_cum.plot(r["jump"], r["cum"], marker="o", color=colour,
                    label="%s: %.2f J total" % (name, r["cum"][-1]))
    if "optimized" in runs and "baseline" in runs and runs["baseline"]["cum"][-1] > 0:
        ratio = runs["optimized"]["cum"][-1] / runs["baseline"]["cum"][-1]
        ax_cum.set_title("optimised / baseline: %.2f x" % ratio, fontsize=10)
    ax_jump.set_ylabel("regenerated per landing [J]")
    ax_jump.set_title(sys.argv[3])
    # Outside the axes: the bars fill its whole width, and "best" put the legend on the last ones.
    ax_jump.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    ax_cum.set_ylabel("cumulative regenerated [J]")
    ax_cum.set_xlabel("jump")
    ax_cum.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    for ax in (ax_jump, ax_cum):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], format="png", dpi=110)


if __name__ == "__main__":
    main()
