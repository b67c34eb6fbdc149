// leg_sim: the event-exact simulator's command line (docs/sim.md). Each subcommand
// lives in its own *_command.cpp and registers itself here.
#include "commands.hpp"
#include "springbok/cli/cli.hpp"

int main(int argc, char** argv) {
  using namespace springbok;
  CLI::App app{"leg_sim: event-exact tests of the leg (SUNDIALS CVODE)", "leg_sim"};
  app.require_subcommand(1);
  const sim_tool::Command commands[] = {
      sim_tool::add_drop_command(app),
      sim_tool::add_drop_sweep_command(app),
      sim_tool::add_serve_command(app),
      sim_tool::add_replay_command(app),
      sim_tool::add_excite_command(app),
      sim_tool::add_cyclic_command(app),
      sim_tool::add_campaign_command(app),
      sim_tool::add_campaign_merge_command(app),
  };
  return cli::run(app, argc, argv, [&]() -> int {
    for (const auto& run : commands)
      if (const int rc = run(); rc >= 0) return rc;
    return cli::kExitUsage;
  });
}
