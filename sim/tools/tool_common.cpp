// Flag parsing and config loading shared by leg_sim's subcommands.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/config_hash.hpp"

namespace springbok::sim_tool {

using springbok::cli::UsageError;

namespace {
/// Strict number: the whole text, finite.
bool parse_number(const std::string& text, double& out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(out);
}
}  // namespace

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}


double number_flag(const std::string& flag, const std::string& text, double lo, double hi, bool lo_open,
                   const std::string& unit) {
  double x = 0;
  const std::string range = std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "] " + unit;
  if (!parse_number(text, x)) throw UsageError(flag + ": expected a finite number in " + range + ", got '" + text + "'");
  if (x < lo || x > hi || (lo_open && x == lo))
    throw UsageError(flag + ": expected a number in " + range + ", got " + text);
  return x;
}

std::array<double, 2> pair_flag(const std::string& flag, const std::string& text, std::array<double, 2> lo,
                                std::array<double, 2> hi, const std::string& unit) {
  const auto comma = text.find(',');
  const std::string range = "[" + fmt(lo[0]) + ", " + fmt(hi[0]) + "] (hip) and [" + fmt(lo[1]) + ", " + fmt(hi[1]) +
                            "] (knee) " + unit;
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    throw UsageError(flag + ": expected two numbers 'hip,knee' in " + range + ", got '" + text + "'");
  const std::string parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
  std::array<double, 2> out{};
  const char* names[2] = {"hip", "knee"};
  for (int j = 0; j < 2; ++j) {
    double x = 0;
    if (!parse_number(parts[j], x))
      throw UsageError(flag + ": " + names[j] + " value: expected a finite number in " + range + ", got '" + parts[j] + "'");
    if (x < lo[j] || x > hi[j])
      throw UsageError(flag + ": " + names[j] + " value " + parts[j] + " outside the allowed range " + range);
    out[j] = x;
  }
  return out;
}


void add_common(CLI::App* app, Common& c) {
  springbok::cli::input_file(app->add_option("--config", c.config, "leg config (config/awesome_leg.yaml)"))->required();
  springbok::cli::input_file(app->add_option("--sim-config", c.sim_config, "simulator settings"))->capture_default_str();
  app->add_option("--seed", c.seed, "sensor noise seed (overrides the sim config)");
}


Loaded load(const Common& c) {
  springbok::cli::require_input_file("--config", c.config);
  springbok::cli::require_input_file("--sim-config", c.sim_config);
  Loaded l{model::load_leg_config(c.config), sim::load_sim_config(c.sim_config)};
  if (!c.seed.empty()) {
    const double seed = number_flag("--seed", c.seed, 0, 2147483647, false, "");
    if (seed != std::floor(seed)) throw UsageError("--seed: expected a whole number in [0, 2147483647], got " + c.seed);
    l.sim.sensors.seed = static_cast<std::uint64_t>(seed);
  }
  return l;
}

CLI::Option* add_landing_flag(CLI::App* app, std::string& landing) {
  return app
      ->add_option("--landing", landing,
                   "optimized (the landing table's gains at the impact velocity) or baseline (the table's fixed "
                   "baseline gains)")
      ->check(CLI::IsMember({"optimized", "baseline"}));
}

fsm::LandingMode landing_mode(const std::string& landing) {
  return landing == "optimized" ? fsm::LandingMode::kOptimized : fsm::LandingMode::kBaseline;
}

trajectories::LandingGains landing_gains(const std::string& which, const model::LegConfig& leg,
                                         double impact_velocity_mps, const std::string& flag) {
  namespace tr = springbok::trajectories;
  const tr::LandingTable& t = tr::landing_table();
  if (which == "baseline") return t.baseline;
  tr::LandingGains g{};
  const std::uint64_t hash = model::leg_config_hash(leg);
  const tr::LandingLookup st = tr::lookup_landing(t, hash, impact_velocity_mps, g);
  if (st != tr::LandingLookup::kOk)
    throw UsageError(flag + ": " + tr::landing_lookup_message(t, hash, impact_velocity_mps, st));
  return g;
}

}  // namespace springbok::sim_tool
