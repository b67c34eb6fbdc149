// leg_sim campaign: seeded cyclic runs against what a real leg brings (issue 7,
// docs/cyclic.md): the ground 2 cm higher or lower than assumed, masses off by
// +-10 %, friction off by +-30 %, sensor noise doubled, one missed drive reply in 100.
// The executive keeps the nominal leg; only the simulated plant is perturbed.
//   leg_sim campaign --config config/awesome_leg.yaml --runs 200 [--jumps 5] [--seed S] [--json F]
//                    [--only-run N --log-dir DIR]   (one run of the campaign again, with its logs)
//                    [--shard K/M]                  (the K-th of M contiguous slices of the runs)
//   leg_sim campaign-merge SHARD.json... [--json F]  (the shards' summary, as one machine's)
// The summary is built from the per-run records alone, in run order, so a merge of the
// shards' records gives the single run's JSON byte for byte (no wall time in it unless
// --timing asks for it).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>

#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/fsm/executive_config.hpp"
#include "springbok/sim/cyclic.hpp"

namespace springbok::sim_tool {
namespace {

using springbok::cli::UsageError;

struct CampaignOptions {
  Common common;
  ExecutiveFlags executive;
  std::string runs = "200", jumps = "5", landing = "optimized", json_path, only_run, log_dir, shard;
  bool quiet = false, timing = false;
};

struct MergeOptions {
  std::vector<std::string> inputs;
  std::string json_path;
};

/// --shard K/M: runs [floor((K-1) N / M), floor(K N / M)) of the N, contiguous.
struct Shard {
  int index = 1, count = 1;
  int first(int runs) const { return static_cast<int>(static_cast<long long>(index - 1) * runs / count); }
  int end(int runs) const { return static_cast<int>(static_cast<long long>(index) * runs / count); }
};
Shard parse_shard(const std::string& text, int runs) {
  const auto slash = text.find('/');
  Shard s;
  const std::string want = "--shard: expected K/M with whole numbers 1 <= K <= M <= --runs (" + std::to_string(runs) +
                           "), got '" + text + "'";
  if (slash == std::string::npos) throw UsageError(want);
  try {
    std::size_t a = 0, b = 0;
    s.index = std::stoi(text.substr(0, slash), &a);
    s.count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw UsageError(want);
  } catch (const std::logic_error&) {
    throw UsageError(want);
  }
  if (s.index < 1 || s.count < s.index || s.count > runs) throw UsageError(want);
  return s;
}

/// One run's perturbation, drawn from its own seeded stream.
struct Perturbation {
  double ground_m = 0;
  std::array<double, 3> mass_factor{1, 1, 1};          ///< base, femur, shin
  std::array<double, 2> static_factor{1, 1}, viscous_factor{1, 1};  ///< hip, knee
  std::uint64_t sensor_seed = 0;
};

Perturbation draw(std::uint64_t campaign_seed, int run) {
  // std::mt19937_64 is fully specified; the uniforms are formed by hand (as the sensor
  // model does) because std::uniform_real_distribution is implementation-defined.
  std::mt19937_64 g(campaign_seed * 1000003ULL + static_cast<std::uint64_t>(run));
  auto u = [&]() { return (static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53; };  // (0, 1)
  auto sym = [&](double half) { return 1.0 + half * (2.0 * u() - 1.0); };
  Perturbation p;
  p.ground_m = u() < 0.5 ? -0.02 : 0.02;  // the issue's +-2 cm, both signs
  for (double& f : p.mass_factor) f = sym(0.10);
  for (int j = 0; j < 2; ++j) {
    p.static_factor[j] = sym(0.30);
    p.viscous_factor[j] = sym(0.30);
  }
  p.sensor_seed = g() >> 33;  // within the sim config's [0, 2^31) seed range
  return p;
}

model::LegConfig perturbed_leg(model::LegConfig leg, const Perturbation& p) {
  model::BodyConfig* bodies[3] = {&leg.base, &leg.femur, &leg.shin};
  for (int b = 0; b < 3; ++b) {
    // Same shape, different density: mass and inertias scale together.
    bodies[b]->mass_kg *= p.mass_factor[b];
    bodies[b]->iyy_kgm2 *= p.mass_factor[b];
    bodies[b]->ixx_kgm2 *= p.mass_factor[b];
    bodies[b]->izz_kgm2 *= p.mass_factor[b];
  }
  for (int j = 0; j < 2; ++j) {
    leg.actuators[j].static_friction_nm *= p.static_factor[j];
    leg.actuators[j].viscous_friction_nm_s_per_rad *= p.viscous_factor[j];
  }
  return leg;
}

struct Tally {
  int runs = 0, falls = 0, limit_violations = 0, faults = 0, faults_latched_damped = 0, jumps = 0, jumps_target = 0;
  int false_detections = 0, missed_touchdowns = 0, runs_all_jumps = 0, simulator_failures = 0;
  int thrust_aborts = 0, false_thrust_aborts = 0;
  std::uint64_t foot_hops = 0, foot_placement_timeouts = 0;  ///< the executive's (Settle / Recover)
  double regen_sum = 0, regen_min = 1e300, regen_max = 0, max_delay_ms = 0, max_apex_error = 0;
  /// One run's record (run_record below): the tallies are made from these alone, so a
  /// merge of shards adds up exactly what one machine would.
  void add(const nlohmann::ordered_json& run, int target) {
    ++runs;
    const int faults_here = static_cast<int>(run["faults"].size());
    const int jumps_here = run["jumps_completed"].get<int>();
    const double regen = run["total_regen_energy_j"].get<double>();
    falls += run["fell"].get<bool>() ? 1 : 0;
    limit_violations += run["end_stop_hits"].get<int>() + run["speed_limit_violations"].get<int>();
    faults += faults_here;
    simulator_failures += run["simulator_failure"].get<std::string>().empty() ? 0 : 1;
    if (faults_here > 0 && run["fault_latched_and_damped"].get<bool>()) faults_latched_damped += faults_here;
    jumps += jumps_here;
    jumps_target += target;
    runs_all_jumps += jumps_here >= target ? 1 : 0;
    false_detections += run["false_detections"].get<int>();
    missed_touchdowns += run["missed_touchdowns"].get<int>();
    thrust_aborts += run["thrust_aborts"].get<int>();
    false_thrust_aborts += run["false_thrust_aborts"].get<int>();
    foot_hops += run["foot_hops"].get<std::uint64_t>();
    foot_placement_timeouts += run["foot_placement_timeouts"].get<std::uint64_t>();
    regen_sum += regen;
    regen_min = std::min(regen_min, regen);
    regen_max = std::max(regen_max, regen);
    max_delay_ms = std::max(max_delay_ms, run["max_touchdown_delay_ms"].get<double>());
    max_apex_error = std::max(max_apex_error, run["max_apex_error_relative"].get<double>());
  }
  nlohmann::ordered_json json() const {
    return {{"runs", runs},
            {"falls", falls},
            {"limit_violations", limit_violations},
            {"faults", faults},
            {"faults_latched_and_damped", faults_latched_damped},
            {"simulator_failures", simulator_failures},
            {"jumps_completed", jumps},
            {"jumps_target", jumps_target},
            {"runs_with_all_jumps", runs_all_jumps},
            {"false_detections", false_detections},
            {"missed_touchdowns", missed_touchdowns},
            {"thrust_aborts", thrust_aborts},
            {"false_thrust_aborts", false_thrust_aborts},
            {"foot_hops", foot_hops},
            {"foot_placement_timeouts", foot_placement_timeouts},
            {"regen_per_run_mean_j", runs ? regen_sum / runs : 0.0},
            {"regen_per_run_min_j", runs ? regen_min : 0.0},
            {"regen_per_run_max_j", regen_max},
            {"max_touchdown_delay_ms", max_delay_ms},
            {"max_apex_error_relative", max_apex_error}};
  }
};

void print_row(const char* name, const Tally& t) {
  std::printf("%-14s %5d %6d %7d %7d/%-7d %6d %6d/%-6d %6d/%-3d %6llu/%-3llu %8d %8.2f %8.2f %8.2f %7.2f %6.1f\n", name,
              t.runs, t.falls, t.limit_violations, t.faults_latched_damped, t.faults, t.simulator_failures, t.jumps,
              t.jumps_target, t.thrust_aborts, t.false_thrust_aborts, static_cast<unsigned long long>(t.foot_hops),
              static_cast<unsigned long long>(t.foot_placement_timeouts), t.false_detections,
              t.runs ? t.regen_sum / t.runs : 0.0, t.runs ? t.regen_min : 0.0, t.regen_max, t.max_delay_ms,
              100 * t.max_apex_error);
}

/// The per-run record of the JSON, everything the tallies need included.
nlohmann::ordered_json run_record(int i, const Perturbation& p, const sim::CyclicResult& r, bool timing) {
  nlohmann::ordered_json j;
  j["run"] = i;
  j["ground_height_m"] = p.ground_m;
  j["mass_factors"] = p.mass_factor;
  j["static_friction_factors"] = p.static_factor;
  j["viscous_friction_factors"] = p.viscous_factor;
  j["sensor_seed"] = p.sensor_seed;
  j["jumps_completed"] = r.jumps_completed;
  j["faults"] = r.faults;
  j["fault_latched_and_damped"] = r.fault_latched_and_damped;
  j["fell"] = r.fell;
  j["simulator_failure"] = r.simulator_failure;
  j["collapsed_after_fault"] = r.collapsed_after_fault;
  j["end_stop_hits"] = r.end_stop_hits;
  j["speed_limit_violations"] = r.speed_limit_violations;
  j["max_tip_depth_in_flight_m"] = r.max_tip_depth_in_flight_m;
  j["thrust_aborts"] = r.thrust_aborts;
  j["false_thrust_aborts"] = r.false_thrust_aborts;
  j["foot_hops"] = r.foot_hops;
  j["foot_placement_timeouts"] = r.foot_placement_timeouts;
  j["false_detections"] = r.false_touchdown_detections + r.false_liftoff_detections;
  j["missed_touchdowns"] = r.missed_touchdowns;
  double worst_delay_ms = 0;
  for (const sim::JumpRecord& jr : r.jumps) worst_delay_ms = std::max(worst_delay_ms, 1e3 * jr.detection_delay_s);
  j["max_touchdown_delay_ms"] = worst_delay_ms;
  double worst_apex = 0;
  for (const sim::JumpRecord& jr : r.jumps)
    if (jr.planned_apex_tip_height_m > 0 && jr.touchdown_true_s >= 0 && !jr.aborted)
      worst_apex = std::max(worst_apex, std::abs(jr.apex_tip_height_m / jr.planned_apex_tip_height_m - 1.0));
  j["max_apex_error_relative"] = worst_apex;
  j["false_touchdown_detections"] = r.false_touchdown_detections;
  j["false_liftoff_detections"] = r.false_liftoff_detections;
  j["total_regen_energy_j"] = r.total_regen_energy_j;
  j["termination"] = r.termination;
  if (timing) j["wall_time_s"] = r.wall_time_s;
  if (timing) j["cpu_time_s"] = r.cpu_time_s;
  return j;
}

/// What identifies a campaign (the shards of one campaign share it), in the JSON's order.
nlohmann::ordered_json campaign_header(const std::string& config, const std::string& executive_config,
                                       const std::string& table, const std::string& landing, std::uint64_t seed,
                                       int runs, int jumps) {
  nlohmann::ordered_json j;
  j["config"] = config;
  j["executive_config"] = executive_config;
  j["thrust_table"] = table;
  j["landing"] = landing;
  j["campaign_seed"] = seed;
  j["campaign_runs"] = runs;
  j["jumps_per_run"] = jumps;
  j["perturbations"] = {{"ground_height_m", "+-0.02 (sign drawn)"},
                        {"mass_factor_per_body", "uniform [0.9, 1.1], inertias with it"},
                        {"friction_factor_per_coefficient", "uniform [0.7, 1.3]"},
                        {"sensor_noise", "x2"},
                        {"missed_reply_probability", 0.01}};
  return j;
}
const char* const kHeaderKeys[] = {"config",        "executive_config", "thrust_table", "landing",
                                   "campaign_seed", "campaign_runs",    "jumps_per_run", "perturbations"};

/// The summary of `runs` (records in run order) under `header`: the tallies, printed and
/// as JSON.
nlohmann::ordered_json summarise(nlohmann::ordered_json header, const nlohmann::ordered_json& runs, double wall_s,
                                 double cpu_s, bool timing) {
  const int jumps = header["jumps_per_run"].get<int>();
  Tally all, higher, lower;
  for (const auto& run : runs) {
    all.add(run, jumps);
    (run["ground_height_m"].get<double>() > 0 ? higher : lower).add(run, jumps);
  }
  std::printf("\n%-14s %5s %6s %7s %15s %6s %13s %10s %10s %8s %8s %8s %8s %7s %6s\n", "ground", "runs", "falls", "limits",
              "faults damped", "sim", "jumps", "aborts/fls", "hops/tmo", "false_det", "regen_J", "min_J", "max_J", "td_ms",
              "apex%");
  print_row("2 cm higher", higher);
  print_row("2 cm lower", lower);
  print_row("all", all);
  std::printf("(limits: end-stop hits + log rows above a joint's rated speed; faults damped: the executive's faults "
              "latched to the end with kp = 0, no feed-forward; aborts/fls: thrusts the stance check aborted / of them false "
              "(the true foot down and its window-mean force at or above the threshold); hops/tmo: the executive's foot hops "
              "(Settle / Recover) / of them timed out; sim: runs the simulator ended (integrator); td_ms: worst "
              "touchdown delay; apex%%: worst apex error");
  if (wall_s > 0)
    std::printf("; %.1f s wall, %.3f s per run; CPU %.3f s per run", wall_s, wall_s / std::max(1, all.runs),
                cpu_s / std::max(1, all.runs));
  std::printf(")\n");
  header["all"] = all.json();
  header["ground_higher"] = higher.json();
  header["ground_lower"] = lower.json();
  if (timing) header["wall_time_s"] = wall_s;
  if (timing) header["cpu_time_s"] = cpu_s;
  header["runs"] = runs;
  return header;
}

int run_campaign(const CampaignOptions& o) {
  if (!o.json_path.empty()) springbok::cli::require_writable_output("--json", o.json_path);
  const int runs = static_cast<int>(number_flag("--runs", o.runs, 1, 100000, false, "runs"));
  if (std::to_string(runs) != o.runs) throw UsageError("--runs: expected a whole number in [1, 100000], got " + o.runs);
  const int jumps = static_cast<int>(number_flag("--jumps", o.jumps, 1, 100, false, "jumps per run"));
  if (std::to_string(jumps) != o.jumps) throw UsageError("--jumps: expected a whole number in [1, 100], got " + o.jumps);
  int only_run = -1;
  if (!o.only_run.empty()) {
    only_run = static_cast<int>(number_flag("--only-run", o.only_run, 0, runs - 1, false, "run index"));
    if (std::to_string(only_run) != o.only_run)
      throw UsageError("--only-run: expected a run index in [0, " + std::to_string(runs - 1) + "], got " + o.only_run);
  }
  Shard shard;
  if (!o.shard.empty()) {
    if (only_run >= 0) throw UsageError("--shard: not with --only-run (one run is no shard)");
    shard = parse_shard(o.shard, runs);
  }
  if (!o.log_dir.empty()) {
    struct stat st{};
    if (stat(o.log_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      throw UsageError("--log-dir: expected an existing directory, got '" + o.log_dir + "'");
    if (only_run < 0) throw UsageError("--log-dir: needs --only-run (the logs of one run)");
  }
  const Loaded l = load(o.common);  // --seed, when given, seeds the campaign's draws
  springbok::cli::require_input_file("--executive-config", o.executive.config);
  const fsm::ExecutiveConfig ecfg = fsm::load_executive_config(o.executive.config);
  const trajectories::ThrustTable& table = thrust_table_flag(o.executive, l.leg);
  if (o.landing == "optimized") require_stance_placement(table, l.leg);
  const std::uint64_t seed = l.sim.sensors.seed;
  std::unique_ptr<springbok::cli::OutputFile> json_out;
  if (!o.json_path.empty()) json_out = std::make_unique<springbok::cli::OutputFile>("--json", o.json_path);
  // --only-run's logs, created now (an unwritable one is found before the run) and
  // renamed with the JSON.
  std::vector<std::unique_ptr<springbok::cli::OutputFile>> logs;
  if (!o.log_dir.empty()) {
    const std::string stem = o.log_dir + "/campaign_run" + std::to_string(only_run);
    logs.push_back(std::make_unique<springbok::cli::OutputFile>("--log-dir", stem + "_sim.csv"));
    logs.push_back(std::make_unique<springbok::cli::OutputFile>("--log-dir", stem + "_executive.csv"));
  }

  sim::SimConfig sim_cfg = l.sim;
  sim_cfg.sensors.position_noise_std_rad *= 2.0;
  sim_cfg.sensors.velocity_noise_std_rad_per_s *= 2.0;
  sim_cfg.sensors.current_noise_std_a *= 2.0;
  sim_cfg.sensors.missed_reply_probability = 0.01;

  nlohmann::ordered_json run_list = nlohmann::ordered_json::array();
  double wall = 0, cpu = 0;
  const int first = only_run >= 0 ? only_run : shard.first(runs);
  const int end = only_run >= 0 ? only_run + 1 : shard.end(runs);
  std::printf("leg_sim campaign: %d runs x %d jumps, table '%s', landing %s, campaign seed %llu", runs, jumps, table.name,
              o.landing.c_str(), static_cast<unsigned long long>(seed));
  if (!o.shard.empty()) std::printf(", shard %d/%d: runs %d to %d", shard.index, shard.count, first, end - 1);
  std::printf("\n");
  // ~1 s per run: a line every 10 runs (and the last) says how far a long campaign is.
  const int to_run = end - first;
  springbok::cli::Progress progress("leg_sim campaign", to_run, "runs", o.quiet);
  int done = 0;
  for (int i = first; i < end; ++i) {
    const Perturbation p = draw(seed, i);
    sim::SimConfig c = sim_cfg;
    c.ground_height_m = p.ground_m;
    c.sensors.seed = p.sensor_seed;
    sim::CyclicSpec spec;
    spec.jumps = jumps;
    spec.landing = landing_mode(o.landing);
    spec.keep_logs = !o.log_dir.empty();
    const sim::CyclicResult r = sim::run_cyclic(perturbed_leg(l.leg, p), c, l.leg, ecfg, table, trajectories::landing_table(), spec);
    if (!o.log_dir.empty()) {
      sim::write_csv(logs[0]->stream(), r.run);
      sim::write_executive_csv(logs[1]->stream(), r.ticks);
    }
    wall += r.wall_time_s;
    cpu += r.cpu_time_s;
    run_list.push_back(run_record(i, p, r, o.timing));
    if (!r.faults.empty() || r.fell || !r.simulator_failure.empty())
      std::printf("  run %d: %u/%d jumps, %s%s%s\n", i, r.jumps_completed, jumps,
                  r.fell ? ("FELL (" + r.termination + ") ").c_str() : "", r.faults.empty() ? "" : r.faults[0].c_str(),
                  r.simulator_failure.empty() ? "" : (" simulator: " + r.simulator_failure).c_str());
    if (++done % 10 == 0 || done == to_run) {
      std::fflush(stdout);  // a faulted run's line first, when both go to one terminal
      progress.report(done);
    }
  }
  nlohmann::ordered_json header =
      campaign_header(o.common.config, o.executive.config, table.name, o.landing, seed, runs, jumps);
  if (!o.shard.empty()) header["shard"] = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  const nlohmann::ordered_json j = summarise(header, run_list, wall, cpu, o.timing);
  if (json_out) json_out->stream() << j.dump(2) << "\n";
  std::vector<springbok::cli::OutputFile*> outputs{json_out.get()};
  for (const auto& f : logs) outputs.push_back(f.get());
  springbok::cli::commit_all(outputs);
  return 0;
}

int run_merge(const MergeOptions& o) {
  if (!o.json_path.empty()) springbok::cli::require_writable_output("--json", o.json_path);
  nlohmann::ordered_json header;
  std::map<int, nlohmann::ordered_json> runs;
  std::string header_from;
  for (const std::string& path : o.inputs) {
    springbok::cli::require_input_file("campaign-merge", path);
    std::ifstream in(path);
    nlohmann::ordered_json shard;
    try {
      shard = nlohmann::ordered_json::parse(in);
      nlohmann::ordered_json h;
      for (const char* key : kHeaderKeys) h[key] = shard.at(key);
      if (header.is_null()) {
        header = h;
        header_from = path;
      } else {
        for (const char* key : kHeaderKeys)
          if (h[key] != header[key])
            throw UsageError(path + ": " + key + " " + h[key].dump() + " differs from " + header_from + "'s " +
                             header[key].dump() + ": not shards of one campaign");
      }
      for (auto run : shard.at("runs")) {
        const int i = run.at("run").get<int>();
        if (!runs.emplace(i, nlohmann::ordered_json()).second)
          throw UsageError(path + ": run " + std::to_string(i) + " is also in another input");
        run.erase("wall_time_s");
        run.erase("cpu_time_s");  // a timing, not a result: the merged summary has none
        runs[i] = run;
      }
    } catch (const nlohmann::json::exception& e) {
      throw UsageError(path + ": not a leg_sim campaign JSON: " + e.what());
    }
  }
  const int total = header["campaign_runs"].get<int>();
  for (int i = 0; i < total; ++i)
    if (runs.count(i) == 0)
      throw UsageError("run " + std::to_string(i) + " of the campaign's " + std::to_string(total) +
                       " runs is in none of the inputs (a shard missing?)");
  if (static_cast<int>(runs.size()) != total)
    throw UsageError("the inputs hold runs beyond the campaign's " + std::to_string(total));
  std::unique_ptr<springbok::cli::OutputFile> json_out;
  if (!o.json_path.empty()) json_out = std::make_unique<springbok::cli::OutputFile>("--json", o.json_path);
  nlohmann::ordered_json run_list = nlohmann::ordered_json::array();
  for (auto& [i, run] : runs) run_list.push_back(std::move(run));
  std::printf("leg_sim campaign-merge: %d runs x %d jumps from %zu file(s), table '%s', landing %s, campaign seed %llu\n",
              total, header["jumps_per_run"].get<int>(), o.inputs.size(), header["thrust_table"].get<std::string>().c_str(),
              header["landing"].get<std::string>().c_str(), header["campaign_seed"].get<unsigned long long>());
  const nlohmann::ordered_json j = summarise(header, run_list, 0.0, 0.0, false);
  if (json_out) {
    json_out->stream() << j.dump(2) << "\n";
    json_out->commit();
  }
  return 0;
}

}  // namespace

Command add_campaign_command(CLI::App& app) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* c = app.add_subcommand("campaign", "seeded cyclic runs on perturbed legs (ground, masses, friction, noise, "
                                               "missed replies): falls, limits, faults, jumps, regen");
  add_common(c, o->common);
  add_executive_flags(c, o->executive);
  c->add_option("--runs", o->runs, "runs, in [1, 100000]")->capture_default_str();
  c->add_option("--jumps", o->jumps, "jumps per run, in [1, 100]")->capture_default_str();
  add_landing_flag(c, o->landing)->capture_default_str();
  cli::output_file(c->add_option("--json", o->json_path, "summary and per-run JSON"));
  c->add_option("--only-run", o->only_run, "run only this run index of the campaign (same draws as in the full one)");
  c->add_option("--log-dir", o->log_dir, "with --only-run: write its simulator and executive logs (CSV) here");
  c->add_option("--shard", o->shard,
                "K/M: run only the K-th of M contiguous slices of the runs (same draws as in the full campaign); "
                "leg_sim campaign-merge joins the shards' JSON");
  c->add_flag("--timing", o->timing, "add the wall times to the JSON (which then differs from run to run)");
  c->add_flag("--quiet", o->quiet, "no progress lines on stderr (every 10 runs and the last)");
  return [o, c]() -> int { return c->parsed() ? run_campaign(*o) : -1; };
}

Command add_campaign_merge_command(CLI::App& app) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* c = app.add_subcommand("campaign-merge", "join the --json files of a campaign's shards (campaign --shard "
                                                     "K/M) into the summary one machine would have written");
  c->add_option("files", o->inputs, "the shards' JSON files (each checked as it is read)")->required();
  cli::output_file(c->add_option("--json", o->json_path, "the merged summary JSON"));
  return [o, c]() -> int { return c->parsed() ? run_merge(*o) : -1; };
}

}  // namespace springbok::sim_tool
