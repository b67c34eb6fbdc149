#!/usr/bin/env python3
"""Plot offline_opt landing: plot_landing.py OPT.csv BASELINE.csv OUT.png V.

The optimiser's braking trajectory (its RK4 model) for the optimised landing and the
baseline landing: joint angles, drive currents, battery power and regenerated energy.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def regen(d):
    out, e = [], 0.0
    t, p = d["t_s"], d["battery_power_w"]
    for i in range(len(t)):
        if i:
            e += 0.5 * (t[i] - t[i - 1]) * (max(p[i], 0) + max(p[i - 1], 0))
        out.append(e)
    return out


def main():
    opt, base, out, v = load(sys.argv[1]), load(sys.argv[2]), sys.argv[3], sys.argv[4]
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for d, name, ls in ((opt, "optimised", "-"), (base, "baseline", "--")):
        t = d["t_s"]
        ax[0, 0].plot(t, d["q_hip_rad"], ls, color="C0", label=f"hip ({name})")
        ax[0, 0].plot(t, d["q_knee_rad"], ls, color="C1", label=f"knee ({name})")
        ax[0, 1].plot(t, d["iq_hip_a"], ls, color="C0", label=f"hip ({name})")
        ax[0, 1].plot(t, d["iq_knee_a"], ls, color="C1", label=f"knee ({name})")
        ax[1, 0].plot(t, d["battery_power_w"], ls, color="C2", label=name)
        ax[1, 1].plot(t, regen(d), ls, color="C3", label=name)
    ax[0, 0].set_ylabel("joint angle [rad]")
    ax[0, 1].set_ylabel("i_q [A]")
    ax[0, 1].axhline(50, color="k", lw=0.5)
    ax[0, 1].axhline(-50, color="k", lw=0.5)
    ax[1, 0].set_ylabel("power into battery [W]")
    ax[1, 1].set_ylabel("regenerated energy [J]")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    for a in ax[1]:
        a.set_xlabel("time from touchdown [s]")
    fig.suptitle(f"landing at {float(v):.3g} m/s: optimiser's braking model, optimised vs baseline")
    fig.tight_layout()
    fig.savefig(out, dpi=110, format="png")


if __name__ == "__main__":
    main()
