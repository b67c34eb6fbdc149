// leg_sim excite: the friction-calibration run (docs/friction.md). The base is held on
// the guide, the leg in the air; each joint tracks a smooth two-sine profile; the log
// is what the drives report at every tick, with the simulator's sensor model on.
//   leg_sim excite --config config/awesome_leg.yaml --out F.csv [--duration 30]
// Then: offline_opt calibrate-friction --config config/awesome_leg.yaml --log F.csv
#include <cstdio>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/sim/excite.hpp"

namespace springbok::sim_tool {
namespace {

struct ExciteOptions {
  Common common;
  std::string out, duration = "30";
};

int run_excite(const ExciteOptions& o) {
  springbok::cli::require_writable_output("--out", o.out);
  const Loaded l = load(o.common);
  sim::ExcitationSpec spec;
  spec.duration_s = number_flag("--duration", o.duration, 5.0, 600.0, false, "s");
  springbok::cli::OutputFile out("--out", o.out);
  sim::LegSimulator simulator(l.leg, l.sim);
  sim::ExcitationController controller(spec, simulator.model());
  const sim::RunResult r = sim::run_excitation(simulator, spec, controller);
  if (r.termination != sim::Termination::kDuration)
    throw std::runtime_error(std::string("excitation run ended early: ") + sim::to_string(r.termination) + " " +
                             r.message);
  // Only fresh replies are logged, as the leg computer would: a missed reply leaves a gap.
  auto& f = out.stream();
  f << "# leg_sim excite: base held at z_base = " << spec.hip_height_m << " m, leg in the air; drives' replies at "
    << l.sim.control_rate_hz << " Hz (measured q, filtered velocity, i_q)\n";
  f << "time_s,q_hip_rad,q_knee_rad,v_hip_rad_per_s,v_knee_rad_per_s,iq_hip_a,iq_knee_a\n";
  char line[256];
  std::size_t rows = 0;
  for (const sim::ExcitationSample& s : controller.samples()) {
    if (!s.fresh[0] || !s.fresh[1]) continue;
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", s.time_s, s.position_rad[0],
                  s.position_rad[1], s.velocity_rad_per_s[0], s.velocity_rad_per_s[1], s.current_a[0], s.current_a[1]);
    f << line;
    ++rows;
  }
  out.commit();
  std::printf("excite: %.1f s, %zu samples, peak |i_q| %.1f A, %d end-stop hits -> %s\n", r.end_time_s, rows,
              r.max_abs_iq_a, r.end_stop_hits, o.out.c_str());
  return 0;
}

}  // namespace

Command add_excite_command(CLI::App& app) {
  auto o = std::make_shared<ExciteOptions>();
  CLI::App* c = app.add_subcommand("excite", "friction-calibration run: base held, joints swept, drive replies logged");
  add_common(c, o->common);
  cli::output_file(c->add_option("--out", o->out, "excitation log CSV (for offline_opt calibrate-friction)"))->required();
  c->add_option("--duration", o->duration, "simulated time [s], in [5, 600]")->capture_default_str();
  return [o, c]() -> int { return c->parsed() ? run_excite(*o) : -1; };
}

}  // namespace springbok::sim_tool
