#!/usr/bin/env python3
"""Writes docs/figures.md, the current measured figures, from what `make bench` left in
out/bench/ and from the compiled tables in trajectories/generated/.

    python3 scripts/bench_figures.py [--bench-dir out/bench] [--tables trajectories/generated]
                                     [--out docs/figures.md]

Every input is optional: a section whose input is missing says so. The page is generated;
edit this script, not the page.
"""
import argparse
import json
import os
import re
import sys


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as e:
        sys.exit(f"bench_figures.py: {path}: not readable as JSON ({e})")


def fmt(x, digits=3):
    """A number with `digits` significant digits, integers as they are."""
    if isinstance(x, bool) or x is None:
        return str(x)
    if isinstance(x, int):
        return str(x)
    if x == 0:
        return "0"
    if 1e3 <= abs(x) < 1e9:
        return f"{x:.0f}"  # no exponent for times in ms or ns
    return f"{x:.{digits}g}"


def ratio(x):
    return (f"{x:.1f}" if x < 100 else f"{x:.0f}") + "x"


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def missing(name, how):
    return f"Not measured: `{name}` is missing ({how}).\n"


def sqp_section(bench_dir):
    name = os.path.join(bench_dir, "sqp_bench.json")
    j = load_json(name)
    s = "## Solver: our SQP against Ipopt (`sqp_bench`)\n"
    s += "Source: out/bench/sqp_bench.json. Times are minimum wall times over repeated fresh\n"
    s += "solves, set-up included (the take-off and landing solved once); Ipopt at tol 1e-6,\n"
    s += "its tol-1e-8 solution the reference for `agree`. docs/sqp.md explains the columns.\n\n"
    if j is None:
        return s + missing(name, "`make bench` writes it") + "\n"
    rows, hs = [], []
    for p in j["problems"]:
        speedup = p["ipopt_time_s"] / p["sqp_time_s"] if p["sqp_time_s"] > 0 else float("nan")
        row = [p["name"], p["stages"], p["variables"], p["constraints"], p["sqp_iterations"],
               p.get("sqp_qp_iterations", ""), p["ipopt_iterations"], fmt(1e3 * p["sqp_time_s"]),
               fmt(1e3 * p["ipopt_time_s"]), ratio(speedup), "yes" if p["optima_agree"] else "**no**"]
        (hs if p["stages"] == 0 else rows).append(row)
    header = ["problem", "stages", "n", "m", "SQP it", "QP it", "Ipopt it", "SQP ms", "Ipopt ms",
              "speed-up", "agree"]
    if hs:
        sp = [p["ipopt_time_s"] / p["sqp_time_s"] for p in j["problems"] if p["stages"] == 0]
        it = [r[4] for r in hs]
        ipit = [r[6] for r in hs]
        rows.insert(0, [f"{len(hs)} HS problems", "-", f"{min(r[2] for r in hs)}..{max(r[2] for r in hs)}",
                        f"{min(r[3] for r in hs)}..{max(r[3] for r in hs)}", f"{min(it)}..{max(it)}", "",
                        f"{min(ipit)}..{max(ipit)}", "", "", f"{ratio(min(sp))}..{ratio(max(sp))}",
                        "yes" if all(r[10] == "yes" for r in hs) else "**no**"])
    s += table(header, rows)
    ocps = [p for p in j["problems"] if p["stages"] >= 100]
    if ocps:
        worst = min(ocps, key=lambda p: p["ipopt_time_s"] / p["sqp_time_s"])
        fewer = all(p["sqp_iterations"] <= p["ipopt_iterations"] for p in ocps)
        s += (f"\nWorst speed-up on the OCPs with >= 100 stages: {ratio(worst['ipopt_time_s'] / worst['sqp_time_s'])}"
              f" ({worst['name']});\nSQP iterations <= Ipopt's on all of them: {'yes' if fewer else 'no'}.\n")
    split = printed_block(os.path.join(bench_dir, "sqp_bench.txt"), "OCP ")
    if split:
        s += ("\nWhere the time goes (one more solve each, the stage functions timed; sqp_bench's report,\n"
              "out/bench/sqp_bench.txt):\n\n```\n" + split + "\n```\n")
    return s + "\n"


def google_benchmark_section(bench_dir, file, title, counters, report=None):
    """A Google Benchmark JSON as a table; `report`: (the benchmark's printed report under
    out/bench/, the line its summary starts with), the summary appended as printed."""
    name = os.path.join(bench_dir, file)
    j = load_json(name)
    s = f"## {title}\nSource: out/bench/{file}.\n\n"
    if j is None:
        return s + missing(name, "`make bench` writes it") + "\n"
    rows = []
    for b in j.get("benchmarks", []):
        if b.get("run_type") == "aggregate":
            continue
        rows.append([b["name"], fmt(b["cpu_time"]) + " " + b.get("time_unit", "ns")] +
                    [fmt(b[c]) if c in b else "" for c in counters])
    s += table(["benchmark", "CPU time"] + counters, rows)
    if report:
        block = printed_block(os.path.join(bench_dir, report[0]), report[1])
        if block:
            s += f"\nFrom out/bench/{report[0]}:\n\n```\n{block}\n```\n"
    return s + "\n"


def printed_block(path, first):
    """The lines of a printed report from the one starting with `first` to the next blank line."""
    try:
        lines = open(path).read().splitlines()
    except FileNotFoundError:
        return ""
    for i, line in enumerate(lines):
        if line.startswith(first):
            end = next((k for k in range(i, len(lines)) if not lines[k].strip()), len(lines))
            return "\n".join(lines[i:end])
    return ""


def text_section(bench_dir, file, title):
    name = os.path.join(bench_dir, file)
    s = f"## {title}\nSource: out/bench/{file} (the benchmark's own report).\n\n"
    try:
        with open(name) as f:
            body = f.read().rstrip("\n")
    except FileNotFoundError:
        return s + missing(name, "`make bench` writes it") + "\n"
    return s + "```\n" + body + "\n```\n\n"


def cyclic_section(bench_dir):
    name = os.path.join(bench_dir, "cyclic.json")
    j = load_json(name)
    s = "## Cyclic jumps (`leg_sim cyclic --jumps 15 --compare`)\n"
    s += "Source: out/bench/cyclic.json. The executive in the loop against the simulator,\n"
    s += "scored against the simulator's truth (docs/cyclic.md).\n\n"
    if j is None:
        return s + missing(name, "`make bench` writes it") + "\n"
    rows = []
    for landing in ("optimized", "baseline"):
        r = j.get(landing)
        if r is None:
            continue
        delays = [d for d in r["touchdown_detection_delay_ms"] if d >= 0]
        planned = r["planned_apex_tip_height_m"]
        errors = [a / planned - 1 for a in r["apex_tip_height_m"] if a > 0] if planned > 0 else []
        faults = ", ".join(str(f) for f in r["faults"]) if isinstance(r["faults"], list) else str(r["faults"])
        rows.append([landing, f"{r['jumps_completed']}/{j['jumps']}", faults or "none", r["thrust_aborts"],
                     r["foot_hops"], f"{fmt(min(delays), 2)}-{fmt(max(delays), 2)}" if delays else "-",
                     fmt(r["total_regen_energy_j"], 6),
                     f"{100 * max(errors, key=abs):+.1f} %" if errors else "-",
                     fmt(r["max_joint_speed_rad_per_s"], 4), r["end_stop_hits"], r["speed_limit_violations"]])
    s += f"Thrust table `{j['thrust_table']}`.\n\n"
    s += table(["landing", "jumps", "faults", "aborts", "foot hops", "touchdown delay [ms]", "regen total [J]",
                "worst apex error", "top joint speed [rad/s]", "end stops", "rows above rating"], rows)
    if "regen_ratio_optimized_over_baseline" in j:
        s += (f"\nRegenerated energy, optimised over baseline: {fmt(j['regen_ratio_optimized_over_baseline'])}"
              f" (totals), {fmt(j['regen_ratio_per_landing_optimized_over_baseline'])} (per completed landing).\n")
    return s + "\n"


def campaign_section(bench_dir):
    name = os.path.join(bench_dir, "campaign.json")
    j = load_json(name)
    s = "## Campaign (`leg_sim campaign --runs 200 --jumps 5 --seed 1`)\n"
    s += "Source: out/bench/campaign.json. Perturbed legs (ground +-2 cm, masses x[0.9, 1.1],\n"
    s += "friction x[0.7, 1.3], sensor noise x2, 1 % missed replies), the executive on the nominal leg.\n\n"
    if j is None:
        return s + missing(name, "`make bench` writes it") + "\n"
    rows = []
    for key, label in (("ground_higher", "2 cm higher"), ("ground_lower", "2 cm lower"), ("all", "all")):
        a = j[key]
        rows.append([label, a["runs"], a["falls"], a["limit_violations"],
                     f"{a['faults']}/{a['faults_latched_and_damped']}", a["simulator_failures"],
                     f"{a['jumps_completed']}/{a['jumps_target']}", f"{a['thrust_aborts']} ({a['false_thrust_aborts']})",
                     a["false_detections"], fmt(a["regen_per_run_mean_j"], 5), fmt(a["max_touchdown_delay_ms"]),
                     f"{100 * a['max_apex_error_relative']:.1f} %"])
    s += f"Thrust table `{j['thrust_table']}`, landing `{j['landing']}`.\n\n"
    s += table(["ground", "runs", "falls", "limits", "faults (latched+damped)", "sim. failures", "jumps",
                "aborts (false)", "false detections", "regen per run [J]", "worst delay [ms]",
                "worst apex error"], rows)
    runs = max(1, j["all"]["runs"])
    if "wall_time_s" in j:
        s += f"\n{fmt(j['wall_time_s'] / runs)} s of wall time per run.\n"
    return s + "\n"


THRUST = re.compile(r'const ThrustTable thrust_\w+ = \{\s*"(?P<name>[^"]+)",\s*\{[^{}]*?"(?P<solver>[^"]*)",\s*'
                    r'"(?P<settings>[^"]*)",\s*"[^"]*"\},\s*(?P<dt>[-0-9.e+]+),\s*(?P<stance>\d+),\s*(?P<n>\d+),'
                    r'\s*kSamples,\s*(?P<apex>[-0-9.e+]+),\s*(?P<impact>[-0-9.e+]+),\s*(?P<takeoff>[-0-9.e+]+),')
LANDING = re.compile(r'const LandingTable kLandingTable = \{\s*\{[^{}]*?"(?P<solver>[^"]*)",\s*"(?P<settings>[^"]*)"'
                     r',\s*"[^"]*"\},\s*(?P<n>\d+),')


def tables_section(table_dir):
    s = "## Compiled tables\nSource: the generated tables under trajectories/generated/ (`make tables`).\n\n"
    try:
        files = sorted(f for f in os.listdir(table_dir) if f.endswith(".cpp"))
    except FileNotFoundError:
        return s + missing(table_dir, "no compiled tables") + "\n"
    rows, landing = [], None
    for f in files:
        text = open(os.path.join(table_dir, f)).read()
        m = THRUST.search(text)
        if m:
            dt = float(m["dt"])
            rows.append([m["name"], m["solver"], f"{float(m['apex']):.4f}", f"{int(m['stance']) * dt:.3f}",
                         m["n"], f"{float(m['takeoff']):.3f}", f"{float(m['impact']):.3f}"])
        m = LANDING.search(text)
        if m:
            landing = m
    if rows:
        s += table(["thrust table", "solver", "planned apex tip [m]", "stance [s]", "samples",
                    "take-off CoM velocity [m/s]", "impact velocity [m/s]"], rows)
    if landing:
        s += f"\nLanding table: {landing['n']} entries, solver {landing['solver']} ({landing['settings']}).\n"
    if not rows and not landing:
        s += "No table found in a format this script reads.\n"
    return s + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench-dir", default="out/bench")
    ap.add_argument("--tables", default="trajectories/generated")
    ap.add_argument("--out", default="docs/figures.md")
    a = ap.parse_args()
    # The machine's load when the benchmarks started (Google Benchmark records it).
    context = (load_json(os.path.join(a.bench_dir, "model_bench.json")) or {}).get("context", {})
    load = ", ".join(f"{x:.1f}" for x in context.get("load_avg", [])) or "not recorded"
    page = "# Current figures\n\n"
    page += ("Generated by `make bench` (scripts/bench_figures.py) from the benchmarks' outputs in\n"
             "out/bench/ and the compiled tables; do not edit by hand. `make figures` rewrites it from\n"
             f"the outputs already there. Release build, {os.cpu_count()} cores, load average {load} (1, 5,\n"
             "15 min) when the benchmarks started: on a loaded machine wall times vary by 1.5x and more\n"
             "between runs, small problems most; iteration counts and results do not.\n\n")
    page += tables_section(a.tables)
    page += sqp_section(a.bench_dir)
    page += google_benchmark_section(a.bench_dir, "model_bench.json", "Model evaluation (`model_bench`)", [],
                                     ("model_bench.txt", "Speed-up over MuJoCo"))
    page += text_section(a.bench_dir, "sim_bench.txt", "Simulator (`sim_bench`)")
    page += google_benchmark_section(a.bench_dir, "executive_bench.json", "Executive tick (`executive_bench`)",
                                     ["median_us", "p99_us", "p99.9_us", "max_us", "allocations"])
    page += cyclic_section(a.bench_dir)
    page += campaign_section(a.bench_dir)
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(page.rstrip("\n") + "\n")
    os.replace(tmp, a.out)
    print(f"bench_figures.py: wrote {a.out}")


if __name__ == "__main__":
    main()
