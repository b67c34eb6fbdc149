#!/usr/bin/env python3
"""The landing hand grid in the simulator (issue 6), with the optimised and baseline
landings beside it:

  plot_landing_grid.py LEG_SIM CONFIG HEIGHT OUT_DIR

runs `leg_sim drop` for 3 configurations x 3 Kp x 3 Kd (both joints alike), chosen as a
practitioner would, plus `--landing optimized` and `--landing baseline`, and writes
OUT_DIR/landing_grid.csv, landing_grid.json and landing_grid.png.
"""
import itertools
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Shin vertical (the paper's n.1), half crouch, deep crouch; soft to the baseline's firm.
CONFIGS = [(0.6, 0.6), (0.9, 0.9), (1.2, 1.2)]
KPS = [50.0, 150.0, 300.0]
KDS = [2.0, 5.0, 10.0]


def drop(leg_sim, config, height, out_json, extra):
    cmd = [leg_sim, "drop", "--config", config, "--height", str(height), "--json", out_json] + extra
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out_json) as f:
        return json.load(f)


def ok(j):
    return (j["end_stop_hits"] == 0 and not j["sliding_at_impact"] and j["settled"]
            and j["termination"] == "settled" and j["touchdowns"] == 1)


def main():
    leg_sim, config, height, out = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
    tmp = os.path.join(out, "landing_grid_drop.tmp.json")
    rows = []
    for (q, kp, kd) in itertools.product(CONFIGS, KPS, KDS):
        j = drop(leg_sim, config, height, tmp, ["--q-landing", f"{q[0]},{q[1]}", "--kp", f"{kp},{kp}", "--kd", f"{kd},{kd}"])
        rows.append({"case": f"q{q[0]}_kp{kp:g}_kd{kd:g}", "q_landing": list(q), "kp": kp, "kd": kd,
                     "regen_energy_j": j["regen_energy_j"], "ok": ok(j), "end_stop_hits": j["end_stop_hits"],
                     "sliding_at_impact": j["sliding_at_impact"], "termination": j["termination"],
                     "max_abs_iq_a": j["max_abs_iq_a"]})
    special = {}
    for name in ("optimized", "baseline"):
        j = drop(leg_sim, config, height, tmp, ["--landing", name])
        special[name] = {"q_landing": j["q_landing_rad"], "kp": j["kp_nm_per_rad"], "kd": j["kd_nm_s_per_rad"],
                         "regen_energy_j": j["regen_energy_j"], "ok": ok(j), "termination": j["termination"],
                         "end_stop_hits": j["end_stop_hits"], "max_abs_iq_a": j["max_abs_iq_a"]}
    os.remove(tmp)
    best = max((r for r in rows if r["ok"]), key=lambda r: r["regen_energy_j"], default=None)
    with open(os.path.join(out, "landing_grid.csv"), "w") as f:
        f.write("case,q_hip,q_knee,kp,kd,regen_energy_j,ok,end_stop_hits,sliding_at_impact,termination,max_abs_iq_a\n")
        for r in rows:
            f.write(f"{r['case']},{r['q_landing'][0]},{r['q_landing'][1]},{r['kp']},{r['kd']},{r['regen_energy_j']:.6f},"
                    f"{int(r['ok'])},{r['end_stop_hits']},{int(r['sliding_at_impact'])},{r['termination']},{r['max_abs_iq_a']:.3f}\n")
    summary = {"height_m": height, "grid": rows, "best_grid_entry": best, **special,
               "optimized_beats_best_grid": best is not None and special["optimized"]["regen_energy_j"] > best["regen_energy_j"],
               "ratio_optimized_over_baseline": special["optimized"]["regen_energy_j"] / special["baseline"]["regen_energy_j"]}
    with open(os.path.join(out, "landing_grid.json"), "w") as f:
        json.dump(summary, f, indent=2)
    fig, ax = plt.subplots(figsize=(12, 5))
    names = [r["case"] for r in rows] + ["baseline", "optimized"]
    vals = [r["regen_energy_j"] for r in rows] + [special["baseline"]["regen_energy_j"], special["optimized"]["regen_energy_j"]]
    colors = ["C0" if r["ok"] else "C7" for r in rows] + ["C1", "C3"]
    ax.bar(range(len(vals)), vals, color=colors)
    ax.set_xticks(range(len(vals)))
    ax.set_xticklabels(names, rotation=90, fontsize=7)
    ax.set_ylabel("regenerated energy in the simulator [J]")
    ax.set_title(f"drop from {height} m: 3x3x3 hand grid (grey: not a clean landing), baseline, optimised")
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "landing_grid.png"), dpi=110)
    print(f"{'case':<24} {'regen_J':>9} ok")
    for r in rows:
        print(f"{r['case']:<24} {r['regen_energy_j']:9.3f} {'yes' if r['ok'] else 'NO (' + r['termination'] + ')'}")
    for name in ("baseline", "optimized"):
        print(f"{name:<24} {special[name]['regen_energy_j']:9.3f} {'yes' if special[name]['ok'] else 'NO'}")
    print(f"best grid entry: {best['case'] if best else None}; optimised beats it: {summary['optimized_beats_best_grid']}; "
          f"ratio optimised/baseline {summary['ratio_optimized_over_baseline']:.2f}")


if __name__ == "__main__":
    main()
