// sim_bench: (1) a 2 s drop-and-brake at 1 kHz control (the must-show drop: 0.5 m,
// q_landing [0.6, 0.6], kp 300, kd 10), timed in our event-exact simulator and in
// MuJoCo 2.2.2 stepping the same leg (tests/support/leg_mjcf.hpp, plus a floor and a
// point-like foot) at 0.1 ms (the paper's simulator step) and 0.01 ms; (2) in the
// loop: the 15-jump cyclic run with the executive commanding every 1 ms, by ours (the
// reference CVODE and the configured in-loop scheme) and by MuJoCo, all driven by the
// same executive, sensor model and drive model (sim::drive_joint). Prints each one's
// time, real-time factor and touchdown-time error against sqrt(2 h / g).
//   sim_bench [CONFIG_DIR] [--json F]
// One thread. The real-time factors are simulated time over the thread's CPU time (one
// core; the machine's other load does not enter), wall-clock figures beside them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <ctime>
#include <fstream>

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include "leg_mjcf.hpp"
#include "springbok/fsm/executive_config.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/sim/cyclic.hpp"
#include "springbok/sim/drive_model.hpp"
#include "springbok/sim/drop.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace {

using namespace springbok;
using Clock = std::chrono::steady_clock;

constexpr double kDuration = 2.0;
constexpr int kInLoopJumps = 15;

/// CPU time of this thread [s].
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
constexpr double kFootRadius = 1e-3;

sim::DropSpec spec() {
  sim::DropSpec s;
  s.height_m = 0.5;
  s.q_landing_rad = {0.6, 0.6};
  s.kp_nm_per_rad = {300, 300};
  s.kd_nm_s_per_rad = {10, 10};
  s.duration_s = kDuration;
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void replace_once(std::string& s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  if (i == std::string::npos) throw std::runtime_error("MJCF patch: '" + from + "' not found");
  s.replace(i, from.size(), to);
}

/// The test-support MJCF with contacts on: a floor and a small foot sphere at the tip,
/// the floor lowered by the sphere's radius so that contact begins at tip z = 0.
mjModel* load_with_floor(const model::LegConfig& c, double dt) {
  std::string xml = testing::leg_mjcf(c, testing::MjcfOptions{.timestep_s = dt, .rotor_inertia_as_armature = true,
                                                             .integrator = "Euler"});
  replace_once(xml, "<flag contact=\"disable\" frictionloss=\"disable\"/>", "<flag frictionloss=\"disable\"/>");
  char floor[200];
  std::snprintf(floor, sizeof floor, "<worldbody>\n    <geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" pos=\"0 0 %.17g\"/>",
                -kFootRadius);
  replace_once(xml, "<worldbody>", floor);
  const std::string site = "<site name=\"tip\"";
  const auto i = xml.find(site);
  if (i == std::string::npos) throw std::runtime_error("MJCF patch: no tip site");
  const auto end = xml.find("/>", i) + 2;
  char foot[300];
  std::snprintf(foot, sizeof foot, "\n          <geom name=\"foot\" type=\"sphere\" size=\"%.17g\" pos=\"0 0 %.17g\" friction=\"%.17g 0.005 0.0001\"/>",
                kFootRadius, -c.shank_length_m, c.friction_coefficient);
  xml.insert(end, foot);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "leg_floor.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) throw std::runtime_error("mjVFS full");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
  char err[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("MuJoCo: ") + err);
  return m;
}

/// The simulator's drive (sim::drive_joint) on MuJoCo's joint j: the motor actuator
/// gets Kt i_q / eta, the friction goes in as a generalised force.
double apply_drive(const model::Model& lm, int j, const sim::DriveCommand& cmd, mjData* d) {
  const sim::DriveOutput o = sim::drive_joint(lm, j, cmd, d->qpos[1 + j], d->qvel[1 + j]);
  const model::ActuatorConfig& a = lm.config.actuators[j];
  d->ctrl[j] = o.iq_a * a.kt_nm_per_a / a.eta();
  d->qfrc_applied[1 + j] = -o.friction_nm;
  return o.iq_a;
}

struct MjResult {
  double wall_s = 0, touchdown_s = NAN, final_hip_m = 0;
};

/// The same drive as the simulator's: PD at the drive's rate (every step), i_q
/// clamped, Kt i_q / eta, the tanh friction applied as a generalised force.
MjResult run_mujoco(const model::LegConfig& c, double dt) {
  mjModel* m = load_with_floor(c, dt);
  mjData* d = mj_makeData(m);
  const model::Model lm = model::Model::from_config(c, {.rotor_inertia_in_mass_matrix = true});
  const sim::DropSpec s = spec();
  const sim::LegState s0 = sim::drop_initial_state(lm, s);
  for (int i = 0; i < 3; ++i) {
    d->qpos[i] = s0.q[i];
    d->qvel[i] = 0;
  }
  const int tip = mj_name2id(m, mjOBJ_SITE, "tip");
  mj_forward(m, d);
  const long steps = std::lround(kDuration / dt);
  MjResult r;
  const auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) {
    for (int j = 0; j < 2; ++j) {
      const sim::DriveCommand cmd{s.q_landing_rad[j], 0.0, s.kp_nm_per_rad[j], s.kd_nm_s_per_rad[j], 0.0};
      apply_drive(lm, j, cmd, d);
    }
    mj_step(m, d);
    // A fixed-step engine sees the touchdown at the first step whose state has the
    // tip at or below the ground.
    if (std::isnan(r.touchdown_s) && d->site_xpos[3 * tip + 2] <= 0.0) r.touchdown_s = d->time;
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.final_hip_m = d->qpos[0];
  mj_deleteData(d);
  mj_deleteModel(m);
  return r;
}


/// What the in-loop runs share: the leg, the executive and its tables.
struct InLoopSetup {
  model::LegConfig leg;
  fsm::ExecutiveConfig executive;
  const trajectories::ThrustTable* thrust = nullptr;
};

struct InLoopRun {
  double cpu_s = 0, wall_s = 0, simulated_s = 0;
  std::uint32_t jumps = 0;
  sim::IntegratorStats stats;
  double energy_closure_relative = NAN;  ///< ours: |mechanical loss - ledger| / |ledger terms|
};

/// The ledger's closure over a run: the mechanical energy lost against what the battery,
/// copper, friction, ground and the discrete maps account for.
double energy_closure(const sim::RunResult& r) {
  const sim::EnergyLedger& e = r.energy;
  const double lost = r.initial_mechanical_energy_j - r.final_mechanical_energy_j;
  const double accounted = e.battery_net_j + e.copper_j + e.friction_j - e.contact_work_j + e.impact_loss_j + e.projection_loss_j;
  const double scale = std::abs(e.battery_net_j) + e.copper_j + std::abs(e.friction_j) + std::abs(e.contact_work_j) +
                       e.impact_loss_j + e.projection_loss_j;
  return std::abs(lost - accounted) / scale;
}

/// Ours: leg_sim cyclic's run (sim::run_cyclic: simulator, sensors, executive, the scoring).
InLoopRun run_ours_in_loop(const InLoopSetup& in, const sim::SimConfig& cfg) {
  sim::CyclicSpec spec;
  spec.jumps = kInLoopJumps;
  const auto w0 = Clock::now();
  const double c0 = thread_cpu_s();
  const sim::CyclicResult r = sim::run_cyclic(in.leg, cfg, in.leg, in.executive, *in.thrust, trajectories::landing_table(), spec);
  InLoopRun o;
  o.cpu_s = thread_cpu_s() - c0;
  o.wall_s = std::chrono::duration<double>(Clock::now() - w0).count();
  o.simulated_s = r.simulated_s;
  o.jumps = r.jumps_completed;
  o.stats = r.run.stats;
  o.energy_closure_relative = energy_closure(r.run);
  return o;
}

/// MuJoCo with the same executive, sensor model and drive model, for `duration_s`
/// (or until the executive is done): the executive every 1 ms, the drive's impedance
/// at every MuJoCo step (the drive's own rate), standing at the table's start pose.
InLoopRun run_mujoco_in_loop(const InLoopSetup& in, const sim::SimConfig& cfg, double dt, double duration_s) {
  mjModel* m = load_with_floor(in.leg, dt);
  mjData* d = mj_makeData(m);
  const model::Model lm = model::Model::from_config(in.leg, {.rotor_inertia_in_mass_matrix = true});
  fsm::ExecutiveConfig ecfg = in.executive;
  ecfg.stance.mode = fsm::StanceMode::kCyclic;
  fsm::Executive executive(model::Model::from_config(in.leg), ecfg, *in.thrust, trajectories::landing_table(),
                           fsm::LandingMode::kOptimized);
  const double tick_s = 1.0 / cfg.control_rate_hz;
  const long n_ticks = std::lround(duration_s / tick_s);
  sim::ExecutiveController::Options copt;
  copt.jumps = kInLoopJumps;
  sim::ExecutiveController controller(executive, copt, static_cast<std::size_t>(n_ticks) + 8);
  const model::Vec3 q0(0.0, in.thrust->samples[0].q_rad[0], in.thrust->samples[0].q_rad[1]);
  model::Kinematics k;
  model::forward_kinematics<double>(lm, q0, model::Vec3::Zero(), k);
  d->qpos[0] = -k.tip.y();
  d->qpos[1] = q0[1];
  d->qpos[2] = q0[2];
  mj_forward(m, d);
  sim::SensorModel sensors(cfg.sensors, tick_s);
  sensors.reset({q0[1], q0[2]});
  const long steps_per_tick = std::lround(tick_s / dt);
  std::array<double, 2> iq{};
  InLoopRun o;
  const auto w0 = Clock::now();
  const double c0 = thread_cpu_s();
  for (long tick = 0; tick < n_ticks; ++tick) {
    double p_batt = 0;
    for (int j = 0; j < 2; ++j) p_batt += model::battery_power_w(lm.config.actuators[j], iq[j], 0.0, d->qvel[1 + j]);
    const double bus_v = model::bus_state(lm.config.battery, p_batt).voltage_v;
    const sim::JointCommands cmd =
        controller.step(sensors.read(static_cast<double>(tick) * tick_s, {d->qpos[1], d->qpos[2]}, iq, bus_v));
    if (controller.finished()) break;
    for (long i = 0; i < steps_per_tick; ++i) {
      for (int j = 0; j < 2; ++j) iq[j] = apply_drive(lm, j, cmd[j], d);
      mj_step(m, d);
    }
  }
  o.cpu_s = thread_cpu_s() - c0;
  o.wall_s = std::chrono::duration<double>(Clock::now() - w0).count();
  o.simulated_s = d->time;
  o.jumps = controller.ticks().empty() ? 0 : controller.ticks().back().jumps_completed;
  mj_deleteData(d);
  mj_deleteModel(m);
  return o;
}
}  // namespace

const char* scheme_name(const sim::SimConfig& c) {
  return c.integrator.method == sim::IntegratorMethod::kCvode ? "CVODE Adams" : c.integrator.erk_table.c_str();
}

int main(int argc, char** argv) {
  // Configs: a config directory (default: the source tree's config/); --json F.
  std::string dir = SPRINGBOK_CONFIG_DIR;
  std::string json_path;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--json" && a + 1 < argc) json_path = argv[++a];
    else if (arg.rfind("--", 0) == 0) {
      std::fprintf(stderr, "sim_bench: unknown option %s (usage: sim_bench [CONFIG_DIR] [--json F])\n", arg.c_str());
      return 2;
    } else dir = arg;
  }
  const model::LegConfig leg = model::load_leg_config(dir + "/awesome_leg.yaml");
  const sim::SimConfig cfg = sim::load_sim_config(dir + "/sim.yaml");
  sim::SimConfig reference_config = cfg;  // the multistep reference, whatever the config's choice
  reference_config.integrator.method = sim::IntegratorMethod::kCvode;
  const sim::SimConfig& reference = reference_config;
  const double t_closed = std::sqrt(2 * spec().height_m / leg.gravity_mps2);

  std::printf("sim_bench: %.1f s drop-and-brake from %.2f m, q_landing [0.6, 0.6], kp 300, kd 10, 1 kHz control\n",
              kDuration, spec().height_m);
  std::printf("closed-form touchdown time sqrt(2h/g) = %.15f s\n\n", t_closed);
  std::printf("%-44s %10s %10s %14s %12s\n", "engine", "wall [ms]", "RTF", "touchdown err", "hip end [m]");

  double drop_touchdown_error_s = NAN, drop_closure = NAN;
  for (const sim::SimConfig* c : {&cfg, &reference}) {
    if (c == &reference && cfg.integrator.method == sim::IntegratorMethod::kCvode) break;
    sim::LegSimulator simulator(leg, *c);
    const sim::RunOptions opts{.stop_when_settled = false, .record_log = true};
    std::vector<double> walls;
    sim::RunResult last;
    for (int rep = 0; rep < 15; ++rep) {
      const auto t0 = Clock::now();
      last = sim::run_drop(simulator, spec(), opts);
      walls.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    const double w = median(walls);
    const sim::Event* td = last.first(sim::EventKind::kTouchdown);
    char name[64];
    std::snprintf(name, sizeof name, "springbok %s, rtol %.0e, events", scheme_name(*c), c->integrator.relative_tolerance);
    std::printf("%-44s %10.3f %10.1f %14.3e %12.6f\n", name, w * 1e3, kDuration / w, td ? td->time_s - t_closed : NAN,
                last.final_state.q[0]);
    std::printf("   (%ld steps, %ld rhs evals, %ld root evals, %ld restarts; energy closure %.1e; median of 15 runs, "
                "log recorded)\n",
                last.stats.steps, last.stats.rhs_evals, last.stats.root_evals, last.stats.reinits, energy_closure(last));
    if (c == &cfg) {
      drop_touchdown_error_s = td ? td->time_s - t_closed : NAN;
      drop_closure = energy_closure(last);
    }
  }

  for (double dt : {1e-4, 1e-5}) {
    std::vector<double> mw;
    MjResult r;
    const int reps = dt > 5e-5 ? 7 : 3;
    for (int rep = 0; rep < reps; ++rep) {
      r = run_mujoco(leg, dt);
      mw.push_back(r.wall_s);
    }
    const double wm = median(mw);
    char name[64];
    std::snprintf(name, sizeof name, "MuJoCo 2.2.2 Euler, dt %.2f ms", dt * 1e3);
    std::printf("%-44s %10.3f %10.1f %14.3e %12.6f\n", name, wm * 1e3, kDuration / wm, r.touchdown_s - t_closed, r.final_hip_m);
  }
  std::printf("\nRTF = simulated time / wall time on one core. Touchdown error: ours is the event located by the\n"
              "integrator's root finder; MuJoCo's is the first step with the tip at or below z = 0 (of the order of\n"
              "its step). MuJoCo's soft contact (default solref) lets the foot sink, so its final hip height differs.\n");

  // In the loop: the executive commanding every 1 ms, as leg_sim cyclic runs it.
  InLoopSetup in;
  in.leg = leg;
  in.executive = fsm::load_executive_config(dir + "/executive.yaml");
  in.thrust = trajectories::find_thrust_table("max_height");
  if (!in.thrust) throw std::runtime_error("sim_bench: no compiled thrust table 'max_height'");
  std::printf("\nin the loop: %d cyclic jumps (table '%s'), executive every 1 ms, the same executive, sensor and drive "
              "models; RTF = simulated / thread CPU time\n",
              kInLoopJumps, in.thrust->name);
  std::printf("%-44s %10s %10s %10s %8s %12s %12s\n", "engine", "cpu [s]", "wall [s]", "RTF", "jumps", "steps/tick",
              "rhs/tick");
  auto row = [](const char* name, const InLoopRun& r) {
    const double ticks = r.simulated_s * 1e3;
    std::printf("%-44s %10.3f %10.3f %10.1f %8u %12.2f %12.2f\n", name, r.cpu_s, r.wall_s, r.simulated_s / r.cpu_s,
                r.jumps, static_cast<double>(r.stats.steps) / ticks, static_cast<double>(r.stats.rhs_evals) / ticks);
  };
  const InLoopRun ours = run_ours_in_loop(in, cfg);
  char name[64];
  std::snprintf(name, sizeof name, "springbok %s (configured)", scheme_name(cfg));
  row(name, ours);
  InLoopRun ref = ours;
  if (cfg.integrator.method != sim::IntegratorMethod::kCvode) {
    ref = run_ours_in_loop(in, reference);
    row("springbok CVODE Adams (reference)", ref);
  }
  const InLoopRun mj = run_mujoco_in_loop(in, cfg, 1e-4, ours.simulated_s);
  std::printf("%-44s %10.3f %10.3f %10.1f %8u\n", "MuJoCo 2.2.2 Euler, dt 0.10 ms", mj.cpu_s, mj.wall_s,
              mj.simulated_s / mj.cpu_s, mj.jumps);
  std::printf("(ours: energy closure over the run %.1e; MuJoCo at a step matching our %.0e s event accuracy would\n"
              "need ~1e-9 s steps, 1e5 times the 0.1 ms run's work: not run)\n",
              ours.energy_closure_relative, std::abs(drop_touchdown_error_s));

  if (!json_path.empty()) {
    nlohmann::ordered_json j;
    j["in_loop"] = {{"ours_rtf", ours.simulated_s / ours.cpu_s},
                    {"mujoco_rtf", mj.simulated_s / mj.cpu_s},
                    {"ours_touchdown_error_s", drop_touchdown_error_s},
                    {"ours_integrator", scheme_name(cfg)},
                    {"reference_cvode_rtf", ref.simulated_s / ref.cpu_s},
                    {"ours_wall_rtf", ours.simulated_s / ours.wall_s},
                    {"mujoco_wall_rtf", mj.simulated_s / mj.wall_s},
                    {"mujoco_dt_s", 1e-4},
                    {"simulated_s", ours.simulated_s},
                    {"ours_jumps_completed", ours.jumps},
                    {"mujoco_jumps_completed", mj.jumps},
                    {"ours_steps_per_tick", static_cast<double>(ours.stats.steps) / (ours.simulated_s * 1e3)},
                    {"ours_rhs_evals_per_tick", static_cast<double>(ours.stats.rhs_evals) / (ours.simulated_s * 1e3)},
                    {"ours_energy_closure_relative", ours.energy_closure_relative},
                    {"drop_energy_closure_relative", drop_closure}};
    std::ofstream f(json_path);
    f << j.dump(2) << "\n";
    if (!f) {
      std::fprintf(stderr, "sim_bench: --json %s: cannot write\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}
