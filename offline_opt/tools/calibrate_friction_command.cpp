// offline_opt calibrate-friction: K_fs and K_fd per joint (paper eqs. 3-4) by least
// squares from a logged excitation run (`leg_sim excite` writes one; docs/friction.md).
//   offline_opt calibrate-friction --config config/awesome_leg.yaml --log F.csv [--json F]
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/offline_opt/friction_fit.hpp"

namespace springbok::offline_opt_tool {

namespace {

struct CalibrateOptions {
  std::string config, log, json;
};

int run_calibrate(const CalibrateOptions& o) {
  cli::require_input_file("--config", o.config);
  cli::require_input_file("--log", o.log);
  std::unique_ptr<cli::OutputFile> json_out;
  if (!o.json.empty()) json_out = std::make_unique<cli::OutputFile>("--json", o.json);
  const model::LegConfig leg = model::load_leg_config(o.config);
  const offline_opt::ExcitationLog log = offline_opt::read_excitation_csv(o.log);
  offline_opt::FrictionFit fit;
  try {
    fit = offline_opt::fit_friction(leg, log);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--log ") + o.log + ": " + e.what());
  }
  nlohmann::ordered_json j;
  j["config"] = o.config;
  j["log"] = o.log;
  j["samples_in_log"] = log.time_s.size();
  const char* names[2] = {"hip", "knee"};
  std::printf("calibrate-friction: %zu samples from %s\n", log.time_s.size(), o.log.c_str());
  std::printf("  joint  K_fs [Nm]   +-1 sigma   K_fd [Nm s/rad]  +-1 sigma   config K_fs  config K_fd   residual rms [Nm]\n");
  for (int k = 0; k < 2; ++k) {
    const offline_opt::JointFrictionFit& f = fit.joints[k];
    const model::ActuatorConfig& a = leg.actuators[k];
    std::printf("  %-5s  %9.4f  %9.4f   %14.4f  %9.4f   %11.4f  %11.4f   %.4f\n", names[k], f.static_friction_nm,
                f.static_std_error_nm, f.viscous_friction_nm_s_per_rad, f.viscous_std_error_nm_s_per_rad,
                a.static_friction_nm, a.viscous_friction_nm_s_per_rad, f.residual_rms_nm);
    j[names[k]] = {{"static_friction_nm", f.static_friction_nm},
                   {"viscous_friction_nm_s_per_rad", f.viscous_friction_nm_s_per_rad},
                   {"static_std_error_nm", f.static_std_error_nm},
                   {"viscous_std_error_nm_s_per_rad", f.viscous_std_error_nm_s_per_rad},
                   {"residual_rms_nm", f.residual_rms_nm},
                   {"samples", f.samples},
                   {"max_speed_rad_per_s", f.max_speed_rad_per_s},
                   // The config's values, for the comparison (the simulator's truth when
                   // the log came from `leg_sim excite` with this config).
                   {"config_static_friction_nm", a.static_friction_nm},
                   {"config_viscous_friction_nm_s_per_rad", a.viscous_friction_nm_s_per_rad},
                   {"static_relative_error", (f.static_friction_nm - a.static_friction_nm) / a.static_friction_nm},
                   {"viscous_relative_error",
                    (f.viscous_friction_nm_s_per_rad - a.viscous_friction_nm_s_per_rad) / a.viscous_friction_nm_s_per_rad}};
  }
  std::printf("  (config: %s; paste the fitted values into its actuators' static_friction_nm and "
              "viscous_friction_nm_s_per_rad)\n",
              o.config.c_str());
  if (json_out) {
    json_out->stream() << j.dump(2) << "\n";
    json_out->commit();
  }
  return 0;
}

}  // namespace

Command add_calibrate_friction_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* c = app.add_subcommand("calibrate-friction",
                                   "Fit K_fs, K_fd per joint (paper eqs. 3-4) from an excitation log (leg_sim excite)");
  cli::input_file(c->add_option("--config", o->config, "Leg config (YAML): geometry, masses, actuators"))->required();
  cli::input_file(c->add_option("--log", o->log, "Excitation log CSV: time_s,q_hip_rad,q_knee_rad,iq_hip_a,iq_knee_a (base held)"))
      ->required();
  cli::output_file(c->add_option("--json", o->json, "Also write the fit as JSON"));
  return [o, c]() { return c->parsed() ? run_calibrate(*o) : -1; };
}

}  // namespace springbok::offline_opt_tool
