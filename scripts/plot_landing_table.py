#!/usr/bin/env python3
"""Plot offline_opt landing-table: plot_landing_table.py SUMMARY.json OUT.png.

Kp, Kd, q_landing and the predicted regenerated energy against the impact velocity.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    d = json.load(open(sys.argv[1]))
    e = d["entries"]
    v = [x["impact_velocity_mps"] for x in e]
    g = [x["gains"] for x in e]
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for j, name in ((0, "hip"), (1, "knee")):
        ax[0, 0].plot(v, [x["kp"][j] for x in g], "o-", label=name)
        ax[0, 1].plot(v, [x["kd"][j] for x in g], "o-", label=name)
        ax[1, 0].plot(v, [x["q_landing"][j] for x in g], "o-", label=name)
    ax[1, 1].plot(v, [x["predicted_regen_energy_j"] for x in e], "o-", label="regenerated")
    ax[1, 1].plot(v, [x["predicted_impact_loss_j"] for x in e], "s--", label="lost at impact")
    ax[0, 0].set_ylabel("Kp [Nm/rad]")
    ax[0, 1].set_ylabel("Kd [Nm s/rad]")
    ax[1, 0].set_ylabel("q_landing [rad]")
    ax[1, 1].set_ylabel("predicted energy [J]")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    for a in ax[1]:
        a.set_xlabel("impact velocity [m/s]")
    fig.suptitle(f"landing table ({d['solver']}): optimal landing by impact velocity")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110, format="png")


if __name__ == "__main__":
    main()
