#!/usr/bin/env python3
"""The family of jumps (docs/takeoff.md).

usage: plot_takeoff_family.py heights MAX_SUMMARY.json FIRST STEP
           prints the family's table suffixes (0p10, 0p15, ...) from FIRST up to
           TOP_MARGIN_M below the highest jump's apex tip height, one a line
       plot_takeoff_family.py plot OUT.png SUMMARY.json...
           battery energy drawn against the apex tip height of each jump
"""
import json
import sys


# A family member this close to the highest jump is that jump (max_height's table): the
# least-energy jump to exactly H has almost no feasible set left: 0.50 m, 2.7 mm below a
# maximum of 0.50274 m, ends at Ipopt's iteration limit (still at inf_pr 3.8e-3 after 3448
# iterations) and infeasible on our SQP.
TOP_MARGIN_M = 0.01


def heights(summary, first, step):
    top = json.load(open(summary))["apex_tip_height_m"]
    # Integer steps: no accumulated rounding, the same list on every machine.
    n = int((top - first) / step + 1e-9)
    for i in range(n + 1):
        h = round(first + i * step, 2)
        if h <= top - TOP_MARGIN_M:
            print(("%.2f" % h).replace(".", "p"))


def plot(out, summaries):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = sorted((json.load(open(s)) for s in summaries), key=lambda j: j["apex_tip_height_m"])
    h = [r["apex_tip_height_m"] for r in rows]
    e = [r["battery_energy_drawn_j"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(h, e, "o-")
    ax.set_xlabel("apex tip height [m]")
    ax.set_ylabel("battery energy drawn [J]")
    ax.grid(alpha=0.3)
    ax.set_title("Family of jumps: least energy for each height")
    fig.tight_layout()
    fig.savefig(out, format="png", dpi=110)


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "heights":
        heights(sys.argv[2], float(sys.argv[3]), float(sys.argv[4]))
    elif len(sys.argv) >= 4 and sys.argv[1] == "plot":
        plot(sys.argv[2], sys.argv[3:])
    else:
        sys.exit(__doc__)
