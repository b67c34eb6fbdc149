#pragma once
// leg_sim's subcommands: each adds itself to the app and runs when parsed, plus the
// flag parsing and config loading they share.
#include <array>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "springbok/fsm/executive.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/sim/sim_config.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::sim_tool {

using Command = std::function<int()>;  ///< returns -1 when its subcommand was not parsed

Command add_drop_command(CLI::App& app);
Command add_drop_sweep_command(CLI::App& app);
Command add_serve_command(CLI::App& app);
Command add_replay_command(CLI::App& app);
Command add_excite_command(CLI::App& app);
Command add_cyclic_command(CLI::App& app);
Command add_campaign_command(CLI::App& app);
Command add_campaign_merge_command(CLI::App& app);

std::string fmt(double x);
/// A finite number in [lo, hi] (or (lo, hi] when lo_open); UsageError naming the flag otherwise.
double number_flag(const std::string& flag, const std::string& text, double lo, double hi, bool lo_open,
                   const std::string& unit);
/// 'hip,knee': two finite numbers each in its joint's [lo, hi].
std::array<double, 2> pair_flag(const std::string& flag, const std::string& text, std::array<double, 2> lo,
                                std::array<double, 2> hi, const std::string& unit);

/// --config, --sim-config and --seed, on every subcommand that simulates.
struct Common {
  std::string config, sim_config = SPRINGBOK_DEFAULT_SIM_CONFIG, seed;
};
void add_common(CLI::App* app, Common& c);

struct Loaded {
  model::LegConfig leg;
  sim::SimConfig sim;
};
/// Loads both configs (strict loaders) and applies --seed.
Loaded load(const Common& c);

/// `--landing optimized|baseline` (drop, cyclic, campaign): one help text and one check of
/// the value; each command states and enforces its own extra rules on top.
CLI::Option* add_landing_flag(CLI::App* app, std::string& landing);
/// The executive's landing mode for a --landing value add_landing_flag has checked.
fsm::LandingMode landing_mode(const std::string& landing);

/// The landing of `--landing optimized|baseline` at `impact_velocity_mps`: the compiled
/// landing table's entry (piecewise-linear between entries) or the fixed baseline.
/// `flag` is what the user gave for it (e.g. "--landing optimized"), named in errors.
trajectories::LandingGains landing_gains(const std::string& which, const model::LegConfig& leg,
                                         double impact_velocity_mps, const std::string& flag);

/// --executive-config and --table, on the subcommands that run the executive
/// (executive_common.cpp).
struct ExecutiveFlags {
  std::string config = SPRINGBOK_DEFAULT_EXECUTIVE_CONFIG, table;
};
void add_executive_flags(CLI::App* app, ExecutiveFlags& f);
/// The compiled thrust table --table names (the only one when not given), checked
/// against `leg`; UsageError naming --table and the tables there are otherwise.
const trajectories::ThrustTable& thrust_table_flag(const ExecutiveFlags& f, const model::LegConfig& leg);
/// The foot-placement pairing the executive would refuse at Start (optimised landing
/// only: the baseline claims no placement): a clear error naming both tables instead.
void require_stance_placement(const trajectories::ThrustTable& thrust, const model::LegConfig& leg);

}  // namespace springbok::sim_tool
