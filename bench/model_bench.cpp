// Speed of the closed-form leg model against MuJoCo 2.2.2 on the same leg, in one
// run: forward dynamics (with and without exact derivatives) vs mj_forward + mj_fullM.
// Prints each time and the ratios at the end.
#include <map>
#include <random>

#include <benchmark/benchmark.h>

#include "leg_mjcf.hpp"
#include "springbok/model/derivatives.hpp"

namespace {

using namespace springbok;

const model::LegConfig& config() {
  static const model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  return c;
}

struct States {
  std::vector<model::Vec3> q, v, tau;
  States() {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> ang(-2.3, 2.3), vel(-15, 15), trq(-100, 100);
    for (int i = 0; i < 256; ++i) {
      q.emplace_back(0.4, ang(rng), ang(rng));
      v.emplace_back(vel(rng) * 0.2, vel(rng), vel(rng));
      tau.emplace_back(0.0, trq(rng), trq(rng));
    }
  }
};
const States states;

template <void (*Dynamics)(const model::Model&, const model::Vec3&, const model::Vec3&, const model::Vec3&, model::Data&)>
void BM_Springbok(benchmark::State& st) {
  const model::Model m = model::Model::from_config(config(), {.rotor_inertia_in_mass_matrix = true});
  model::Data d;
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ & 255;
    Dynamics(m, states.q[k], states.v[k], states.tau[k], d);
    benchmark::DoNotOptimize(d.a);
  }
}
BENCHMARK(BM_Springbok<model::forward_dynamics_flight<double>>)->Name("BM_Springbok_ForwardDynamicsFlight");
BENCHMARK(BM_Springbok<model::forward_dynamics_stance<double>>)->Name("BM_Springbok_ForwardDynamicsStance");

void BM_Springbok_ForwardDynamicsWithDerivatives(benchmark::State& st) {
  const model::Model m = model::Model::from_config(config(), {.rotor_inertia_in_mass_matrix = true});
  model::ForwardDynamicsDerivatives der;
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ & 255;
    model::forward_dynamics_derivatives(m, model::ContactMode::kFlight, states.q[k], states.v[k], states.tau[k], der);
    benchmark::DoNotOptimize(der.da_dq);
  }
}
BENCHMARK(BM_Springbok_ForwardDynamicsWithDerivatives);

void BM_MuJoCo_ForwardAndFullM(benchmark::State& st) {
  springbok::testing::MujocoLeg mj(config(), {.rotor_inertia_as_armature = true});
  double M[9];
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ & 255;
    mj.forward(states.q[k].data(), states.v[k].data(), states.tau[k][1], states.tau[k][2]);
    mj.full_mass_matrix(M);
    benchmark::DoNotOptimize(mj.d()->qacc[0]);
  }
}
BENCHMARK(BM_MuJoCo_ForwardAndFullM);

// MuJoCo's own way to derivatives: centred finite differences of one step
// (mjd_transitionFD), the reference for our exact derivatives.
void BM_MuJoCo_TransitionDerivativesFD(benchmark::State& st) {
  springbok::testing::MujocoLeg mj(config(), {.rotor_inertia_as_armature = true});
  double A[36], B[12];
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ & 255;
    mj.forward(states.q[k].data(), states.v[k].data(), states.tau[k][1], states.tau[k][2]);
    mjd_transitionFD(mj.m(), mj.d(), 1e-6, 1, A, B, nullptr, nullptr);
    benchmark::DoNotOptimize(A[0]);
  }
}
BENCHMARK(BM_MuJoCo_TransitionDerivativesFD);

// Collects per-benchmark times so the ratios can be printed after the table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) ns[r.benchmark_name()] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double mj = reporter.ns["BM_MuJoCo_ForwardAndFullM"];
  std::printf("\nSpeed-up over MuJoCo mj_forward + mj_fullM on the same leg (same run):\n");
  for (const char* name : {"BM_Springbok_ForwardDynamicsFlight", "BM_Springbok_ForwardDynamicsStance",
                           "BM_Springbok_ForwardDynamicsWithDerivatives"}) {
    const double t = reporter.ns[name];
    if (t > 0 && mj > 0) std::printf("  %-46s %8.1f ns   %6.2fx\n", name, t, mj / t);
  }
  const double mj_fd = reporter.ns["BM_MuJoCo_TransitionDerivativesFD"];
  const double ours_d = reporter.ns["BM_Springbok_ForwardDynamicsWithDerivatives"];
  if (mj_fd > 0 && ours_d > 0)
    std::printf("  exact derivatives vs MuJoCo's centred-difference derivatives (mjd_transitionFD): %.2fx\n", mj_fd / ours_d);
  benchmark::Shutdown();
  return 0;
}
