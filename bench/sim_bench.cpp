// sim_bench: a 2 s drop-and-brake at 1 kHz control (the must-show drop: 0.5 m,
// q_landing [0.6, 0.6], kp 300, kd 10), timed in our event-exact CVODE simulator and
// in MuJoCo 2.2.2 stepping the same leg (tests/support/leg_mjcf.hpp, plus a floor and
// a point-like foot) at 0.1 ms (the paper's simulator step) and 0.01 ms. Prints each
// one's wall time, real-time factor and touchdown-time error against sqrt(2 h / g).
// One thread: the real-time factors are per core.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "leg_mjcf.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/sim/drop.hpp"

namespace {

using namespace springbok;
using Clock = std::chrono::steady_clock;

constexpr double kDuration = 2.0;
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
      const double q = d->qpos[1 + j], v = d->qvel[1 + j];
      const double tau = s.kp_nm_per_rad[j] * (s.q_landing_rad[j] - q) - s.kd_nm_s_per_rad[j] * v;
      const double iq = model::clamp_current(lm, j, model::current_for_torque(lm, j, tau, 0.0, 0.0));
      d->ctrl[j] = iq * c.actuators[j].kt_nm_per_a / c.actuators[j].eta();
      d->qfrc_applied[1 + j] = -model::friction_torque(c.actuators[j], v);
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

}  // namespace

int main(int argc, char** argv) {
  // Configs: argv[1] (a config directory), else the source tree's config/.
  std::string dir = argc > 1 ? argv[1] : std::string(__FILE__);
  if (argc <= 1) dir = dir.substr(0, dir.rfind('/')) + "/../config";
  const model::LegConfig leg = model::load_leg_config(dir + "/awesome_leg.yaml");
  const sim::SimConfig cfg = sim::load_sim_config(dir + "/sim.yaml");
  const double t_closed = std::sqrt(2 * spec().height_m / leg.gravity_mps2);

  std::printf("sim_bench: %.1f s drop-and-brake from %.2f m, q_landing [0.6, 0.6], kp 300, kd 10, 1 kHz control\n",
              kDuration, spec().height_m);
  std::printf("closed-form touchdown time sqrt(2h/g) = %.15f s\n\n", t_closed);
  std::printf("%-44s %10s %10s %14s %12s\n", "engine", "wall [ms]", "RTF", "touchdown err", "hip end [m]");

  sim::LegSimulator simulator(leg, cfg);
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
  std::printf("%-44s %10.3f %10.1f %14.3e %12.6f\n", "springbok CVODE Adams, rtol 1e-10, events", w * 1e3, kDuration / w,
              td ? td->time_s - t_closed : NAN, last.final_state.q[0]);
  std::printf("   (%ld steps, %ld rhs evals, %ld root evals, %ld restarts; median of 15 runs, log recorded)\n",
              last.stats.steps, last.stats.rhs_evals, last.stats.root_evals, last.stats.reinits);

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
  std::printf("\nRTF = simulated time / wall time on one core. Touchdown error: ours is the event located by\n"
              "CVODE's root finder; MuJoCo's is the first step with the tip at or below z = 0 (of the order of\n"
              "its step). MuJoCo's soft contact (default solref) lets the foot sink, so its final hip height differs.\n");
  return 0;
}
