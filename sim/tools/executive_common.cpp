// Flags shared by the subcommands that run the jump executive (cyclic, campaign).
#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/trajectories/stance_placement.hpp"

namespace springbok::sim_tool {

using springbok::cli::UsageError;

void add_executive_flags(CLI::App* app, ExecutiveFlags& f) {
  springbok::cli::input_file(app->add_option("--executive-config", f.config, "executive settings"))->capture_default_str();
  app->add_option("--table", f.table, "compiled thrust table by name (default: max_height, else the only one compiled in)");
}

const trajectories::ThrustTable& thrust_table_flag(const ExecutiveFlags& f, const model::LegConfig& leg) {
  const auto tables = trajectories::thrust_tables();
  std::string names;
  for (const trajectories::ThrustTable* t : tables) names += std::string(names.empty() ? "" : ", ") + t->name;
  if (names.empty()) names = "none";
  const trajectories::ThrustTable* t = nullptr;
  if (f.table.empty()) {
    // The cyclic test jumps the highest jump (the paper's Sec. IV-D); a build with one
    // other table plays that one.
    t = trajectories::find_thrust_table("max_height");
    if (!t && tables.size() == 1) t = tables[0];
    if (!t) throw UsageError("--table: give the thrust table by name (compiled in: " + names + ")");
  } else {
    t = trajectories::find_thrust_table(f.table);
    if (!t) throw UsageError("--table: no thrust table named '" + f.table + "' (compiled in: " + names + ")");
  }
  const std::string wrong = trajectories::check_table_leg(*t, model::leg_config_hash(leg));
  if (!wrong.empty()) throw UsageError("--table: " + wrong);
  return *t;
}

void require_stance_placement(const trajectories::ThrustTable& thrust, const model::LegConfig& leg) {
  const std::string why =
      trajectories::check_stance_placement(thrust, trajectories::landing_table(), model::Model::from_config(leg));
  if (!why.empty())
    throw UsageError("--table " + std::string(thrust.name) + " with the optimised landing table: " + why +
                     " (the executive refuses this pair at Start; --landing baseline runs it)");
}

}  // namespace springbok::sim_tool
