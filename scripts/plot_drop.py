#!/usr/bin/env python3
"""Plot one leg_sim drop log: plot_drop.py LOG.csv OUT.png [TITLE].

Six panels: hip height and tip height, joint angles, i_q, ground force, power into
the battery, regenerated and net battery energy. The touchdown is marked.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: plot_drop.py LOG.csv OUT.png [TITLE]")
    d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
    title = sys.argv[3] if len(sys.argv) > 3 else sys.argv[1]
    t = d["time_s"]
    touchdown = t[np.argmax(d["phase"] > 0)] if np.any(d["phase"] > 0) else None
    fig, ax = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    ax = ax.ravel()
    ax[0].plot(t, d["z_base_m"], label="hip (base) height")
    ax[0].plot(t, d["tip_z_m"], label="tip height")
    ax[0].set_ylabel("m")
    ax[1].plot(t, d["q_hip_rad"], label="q_hip")
    ax[1].plot(t, d["q_knee_rad"], label="q_knee")
    ax[1].set_ylabel("rad")
    ax[2].plot(t, d["iq_hip_a"], label="i_q hip")
    ax[2].plot(t, d["iq_knee_a"], label="i_q knee")
    ax[2].set_ylabel("A")
    ax[3].plot(t, d["contact_fz_n"], label="normal force")
    ax[3].plot(t, d["contact_fx_n"], label="tangential force")
    ax[3].set_ylabel("N")
    ax[4].plot(t, d["battery_power_w"], label="power into battery")
    ax[4].set_ylabel("W")
    ax[5].plot(t, d["regen_energy_j"], label="regenerated e_reg")
    ax[5].plot(t, d["battery_net_energy_j"], label="net battery energy")
    ax[5].plot(t, d["copper_loss_j"], label="copper loss")
    ax[5].set_ylabel("J")
    for a in ax:
        if touchdown is not None:
            a.axvline(touchdown, color="k", lw=0.6, ls=":")
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=8)
    ax[4].set_xlabel("time [s]")
    ax[5].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(sys.argv[2], format="png", dpi=110)


if __name__ == "__main__":
    main()
