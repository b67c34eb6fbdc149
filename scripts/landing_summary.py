#!/usr/bin/env python3
"""Prints the optimised-vs-baseline landing comparison of two `leg_sim drop --json` files."""
import json
import sys

opt, base = (json.load(open(p)) for p in sys.argv[1:3])
print(f"landing at {opt['impact_velocity_mps']:.2f} m/s      optimised   baseline")
for key, label in (("regen_energy_j", "regenerated energy [J]"), ("energy_lost_at_impact_j", "lost at impact [J]"),
                   ("peak_normal_force_n", "peak normal force [N]"), ("max_abs_iq_a", "peak |i_q| [A]")):
    print(f"  {label:26s} {opt[key]:9.2f} {base[key]:10.2f}")
ratio = opt["regen_energy_j"] / base["regen_energy_j"] if base["regen_energy_j"] > 0 else float("inf")
print(f"  regenerated energy ratio: {ratio:.2f}x")
