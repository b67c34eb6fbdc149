#!/usr/bin/env python3
"""Joint velocities, quadrature currents and joint torques of a take-off trajectory,
with each joint's limits drawn (the paper's Fig. 9).

usage: plot_takeoff.py NODES.csv OUT.png SPEED_LIMIT OPT_SPEED_LIMIT CURRENT_LIMIT TORQUE_LIMIT [TITLE]

Each limit is one value for both joints or "HIP,KNEE": the rated speed, the speed the
optimisation plans within, the drive's current and the joint's torque.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

JOINTS = (("hip", "tab:blue"), ("knee", "tab:orange"))


def per_joint(arg):
    values = [float(x) for x in arg.split(",")]
    if len(values) == 1:
        values *= 2
    if len(values) != 2:
        sys.exit(f"plot_takeoff.py: a limit is one value or HIP,KNEE, got '{arg}'")
    return values


def main():
    path, out = sys.argv[1], sys.argv[2]
    speed, speed_opt, current, torque = (per_joint(x) for x in sys.argv[3:7])
    rows = list(csv.DictReader(open(path)))
    t = [float(r["t_s"]) for r in rows]
    takeoff = next((float(r["t_s"]) for r in rows if r["phase"] == "flight"), None)
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
    panels = [
        ("v_{j}_radps", "joint velocity [rad/s]", [(speed, "rated"), (speed_opt, "planning limit")]),
        ("iq_{j}_a", "quadrature current $i_q$ [A]", [(current, "current limit")]),
        ("tau_{j}_nm", "joint torque [Nm]", [(torque, "torque limit")]),
    ]
    for ax, (key, label, limits) in zip(axes, panels):
        for j, (joint, color) in enumerate(JOINTS):
            ax.plot(t, [float(r[key.format(j=joint)]) for r in rows], color=color, label=joint)
            for i, (values, name) in enumerate(limits):
                value = values[j]
                style = "--" if i == 0 else ":"
                ax.axhline(value, color=color, linestyle=style, linewidth=0.8, label=f"{joint} {name} {value:.4g}")
                ax.axhline(-value, color=color, linestyle=style, linewidth=0.8)
        if takeoff is not None:
            ax.axvline(takeoff, color="gray", linewidth=0.8, label="take-off")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=7, ncol=3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(sys.argv[7] if len(sys.argv) > 7 else "Take-off trajectory (refined, 1 kHz nodes)")
    fig.tight_layout()
    fig.savefig(out, format="png", dpi=110)


if __name__ == "__main__":
    main()
