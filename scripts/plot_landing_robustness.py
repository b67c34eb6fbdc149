#!/usr/bin/env python3
"""Every landing-table entry in the simulator at its design impact velocity and +-10 %:

  plot_landing_robustness.py LEG_SIM CONFIG TABLE_SUMMARY.json OUT_DIR

TABLE_SUMMARY.json is `offline_opt landing-table --json`. Each entry's gains (not
re-interpolated) are dropped from h = (f v)^2 / 2g, f in {0.9, 1, 1.1}; a landing
succeeds with one touchdown, no slip at impact or after, no lift-off, no end-stop hit,
no knee or hip on the ground, and the leg settled (leg_sim drop's "landed"). Writes OUT_DIR/landing_robustness.{csv,json,png}.
"""
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

G = 9.81


def main():
    leg_sim, config, summary, out = sys.argv[1:5]
    with open(config) as f:
        for line in f:
            if line.strip().startswith("gravity_mps2:"):
                globals()["G"] = float(line.split(":")[1].split("#")[0])
    entries = json.load(open(summary))["entries"]
    tmp = os.path.join(out, "landing_robustness_drop.tmp.json")
    rows = []
    for e in entries:
        g = e["gains"]
        for f in (0.9, 1.0, 1.1):
            v = f * e["impact_velocity_mps"]
            h = v * v / (2 * G)
            cmd = [leg_sim, "drop", "--config", config, "--height", repr(h), "--json", tmp,
                   "--q-landing", f"{g['q_landing'][0]!r},{g['q_landing'][1]!r}",
                   "--kp", f"{g['kp'][0]!r},{g['kp'][1]!r}", "--kd", f"{g['kd'][0]!r},{g['kd'][1]!r}"]
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            j = json.load(open(tmp))
            # leg_sim's own verdict: one touchdown, no slip or lift-off, no end stop, knee
            # and hip clear of the ground, settled.
            ok = j["landed"]
            rows.append({"design_velocity_mps": e["impact_velocity_mps"], "factor": f, "impact_velocity_mps": v,
                         "height_m": h, "regen_energy_j": j["regen_energy_j"],
                         "predicted_regen_energy_j": e["predicted_regen_energy_j"] if f == 1.0 else None,
                         "ok": ok, "settled": j["settled"], "termination": j["termination"],
                         "end_stop_hits": j["end_stop_hits"], "sliding_at_impact": j["sliding_at_impact"],
                         "touchdowns": j["touchdowns"], "max_abs_iq_a": j["max_abs_iq_a"], "slips": j["slips"], "liftoffs": j["liftoffs"],
                         # the foot placement: where the tip touched down and how far it moved after
                         "touchdown_tip_x_from_hip_m": j["touchdown_tip_x_from_hip_m"],
                         "max_tip_x_drift_m": j["max_tip_x_drift_m"]})
    os.remove(tmp)
    with open(os.path.join(out, "landing_robustness.json"), "w") as f:
        json.dump(rows, f, indent=2)
    with open(os.path.join(out, "landing_robustness.csv"), "w") as f:
        f.write("design_v,factor,v,regen_j,predicted_j,ok,settled,termination,end_stop_hits,sliding_at_impact,max_abs_iq_a\n")
        for r in rows:
            f.write(f"{r['design_velocity_mps']},{r['factor']},{r['impact_velocity_mps']:.4f},{r['regen_energy_j']:.4f},"
                    f"{r['predicted_regen_energy_j'] if r['predicted_regen_energy_j'] is not None else ''},{int(r['ok'])},"
                    f"{int(r['settled'])},{r['termination']},{r['end_stop_hits']},{int(r['sliding_at_impact'])},"
                    f"{r['max_abs_iq_a']:.2f}\n")
    fig, ax = plt.subplots(figsize=(9, 5))
    for f, m in ((0.9, "v"), (1.0, "o"), (1.1, "^")):
        rr = [r for r in rows if r["factor"] == f]
        ax.plot([r["design_velocity_mps"] for r in rr], [r["regen_energy_j"] for r in rr], m + "-",
                label=f"simulator, impact at {f:g} x design")
    rr = [r for r in rows if r["factor"] == 1.0]
    ax.plot([r["design_velocity_mps"] for r in rr], [r["predicted_regen_energy_j"] for r in rr], "k--", label="optimiser's prediction")
    bad = [r for r in rows if not r["ok"]]
    if bad:
        ax.plot([r["design_velocity_mps"] for r in bad], [r["regen_energy_j"] for r in bad], "rx", ms=12, label="failed landing")
    ax.set_xlabel("design impact velocity of the table entry [m/s]")
    ax.set_ylabel("regenerated energy [J]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title("landing table in the simulator: design velocity and +-10 %")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "landing_robustness.png"), dpi=110)
    for r in rows:
        print(f"v_design {r['design_velocity_mps']:5.2f} x{r['factor']:.1f}: regen {r['regen_energy_j']:7.3f} J"
              f"{'' if r['predicted_regen_energy_j'] is None else ' (predicted %.3f)' % r['predicted_regen_energy_j']}"
              f" {'ok' if r['ok'] else 'FAILED'} settled={r['settled']} end_stops={r['end_stop_hits']}"
              f" slide_at_impact={r['sliding_at_impact']} term={r['termination']}"
              f" tip_x {r['touchdown_tip_x_from_hip_m']:+.2e} m drift {r['max_tip_x_drift_m']:.2e} m")
    print(f"{sum(r['ok'] for r in rows)}/{len(rows)} landings ok, {sum(r['settled'] for r in rows)} settled")
    print(f"touchdown tip x within [{min(r['touchdown_tip_x_from_hip_m'] for r in rows):+.3e}, "
          f"{max(r['touchdown_tip_x_from_hip_m'] for r in rows):+.3e}] m; largest drift after touchdown "
          f"{max(r['max_tip_x_drift_m'] for r in rows):.3e} m")


if __name__ == "__main__":
    main()
