#pragma once
// The offline_opt subcommands; each adds itself to the app and runs when parsed.
#include <functional>

#include <CLI/CLI.hpp>

namespace springbok::offline_opt_tool {

using Command = std::function<int()>;

Command add_impact_map_command(CLI::App& app);
Command add_takeoff_command(CLI::App& app);
Command add_landing_command(CLI::App& app);
Command add_calibrate_friction_command(CLI::App& app);

}  // namespace springbok::offline_opt_tool
