// offline_opt impact-map: the paper's Fig. 5, impact ratio over landing configurations.
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/impact.hpp"
#include "springbok/offline_opt/impact_map.hpp"

namespace springbok::offline_opt_tool {

namespace {

struct ImpactMapOptions {
  std::string config, out, plot;
  int resolution = 201;
};

int run_impact_map(const ImpactMapOptions& o) {
  cli::require_input_file("--config", o.config);
  cli::OutputFile csv("--out", o.out);
  std::unique_ptr<cli::OutputFile> png;
  if (!o.plot.empty()) png = std::make_unique<cli::OutputFile>("--plot", o.plot);

  // The paper's map: its model has no rotor inertia in B (Horizon/Pinocchio URDF).
  const model::Model m = model::Model::from_config(model::load_leg_config(o.config));
  const auto rows = offline_opt::compute_impact_map(m, o.resolution);
  auto& out = csv.stream();
  out << "q_hip,q_knee,impact_ratio,impact_ratio_sticking\n" << std::setprecision(12);
  for (const auto& r : rows) out << r.q_hip_rad << "," << r.q_knee_rad << "," << r.impact_ratio << "," << r.impact_ratio_sticking << "\n";
  csv.close();  // the plot reads it; renamed with the plot, all or nothing
  std::cout << "impact-map: " << rows.size() << " configurations (" << o.resolution << " x " << o.resolution
            << ") -> " << o.out << "\n";

  std::cout << "  config   q_hip  q_knee   rho (eq. 32)   rho (sticking)   [kg]\n";
  int worst = 0;
  double worst_abs = 0;
  std::string marks;
  for (std::size_t i = 0; i < offline_opt::kPaperLandingConfigurations.size(); ++i) {
    const auto [qh, qk] = offline_opt::kPaperLandingConfigurations[i];
    const double rho = model::impact_ratio_vertical_impulse(m, qh, qk);
    const double rho_s = model::impact_ratio_sticking(m, qh, qk);
    std::printf("  n.%zu    %6.2f  %6.2f   %12.4f   %14.4f\n", i, qh, qk, rho, rho_s);
    if (std::abs(rho) > worst_abs) {
      worst_abs = std::abs(rho);
      worst = static_cast<int>(i);
    }
    marks += (marks.empty() ? "" : ";") + std::to_string(qh) + "," + std::to_string(qk);
  }
  std::cout << "  worst impact of the six: n." << worst << " (|rho| = " << worst_abs << ")\n";

  if (png) cli::run_plot_script("plot_impact_map.py", {csv.temporary_path(), png->temporary_path(), marks}, "--plot " + o.plot);
  cli::commit_all({&csv, png.get()});
  if (png) std::cout << "impact-map: plot -> " << o.plot << "\n";
  return 0;
}

}  // namespace

Command add_impact_map_command(CLI::App& app) {
  auto o = std::make_shared<ImpactMapOptions>();
  CLI::App* map = app.add_subcommand("impact-map", "Impact ratio over landing configurations (paper Fig. 5)");
  cli::input_file(map->add_option("--config", o->config, "Leg config (YAML)"))->required();
  cli::output_file(map->add_option("--out", o->out, "Output CSV: q_hip,q_knee,impact_ratio,impact_ratio_sticking"))->required();
  map->add_option("--resolution", o->resolution, "Grid points per joint")->check(CLI::Range(2, 2001));
  cli::output_file(map->add_option("--plot", o->plot, "Also write a heat-map PNG"));
  return [o, map]() { return map->parsed() ? run_impact_map(*o) : -1; };
}

}  // namespace springbok::offline_opt_tool
