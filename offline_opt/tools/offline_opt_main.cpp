// offline_opt: Springbok's design-time tools (see README.md, "Tools").
#include "commands.hpp"
#include "springbok/cli/cli.hpp"

int main(int argc, char** argv) {
  using namespace springbok;
  CLI::App app{"Springbok offline design tools: optimisations and maps for the jumping leg", "offline_opt"};
  app.require_subcommand(1);
  const offline_opt_tool::Command commands[] = {
      offline_opt_tool::add_impact_map_command(app),
      offline_opt_tool::add_takeoff_command(app),
      offline_opt_tool::add_landing_command(app),
      offline_opt_tool::add_calibrate_friction_command(app),
  };
  return cli::run(app, argc, argv, [&]() -> int {
    for (const auto& run : commands)
      if (const int rc = run(); rc >= 0) return rc;
    return cli::kExitUsage;
  });
}
