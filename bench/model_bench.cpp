// Speed of the closed-form leg model against MuJoCo 2.2.2 on the same leg, in one
// run: forward dynamics (with and without exact derivatives) vs mj_forward + mj_fullM.
// Prints each time and the ratios at the end.
#include <map>
#include <random>

#include <benchmark/benchmark.h>

#include "leg_mjcf.hpp"
#include "springbok/model/derivatives.hpp"
#include "springbok/model/fast_derivatives.hpp"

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

// The same derivatives in stance, both ways: the nested-dual reference (derivatives.hpp:
// first-order duals for the Jacobian, second-order ones for the Hessian of a weighted
// sum of the outputs) and the fast path (fast_derivatives.hpp: closed-form terms and the
// implicit-function rule), first derivatives alone and with the weighted Hessian.
void BM_Reference_StanceJacobian(benchmark::State& st) {
  const model::Model m = model::Model::from_config(config(), {.rotor_inertia_in_mass_matrix = true});
  model::ForwardDynamicsDerivatives der;
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ & 255;
    model::forward_dynamics_derivatives(m, model::ContactMode::kStance, states.q[k], states.v[k], states.tau[k], der);
    benchmark::DoNotOptimize(der.da_dq);
  }
}
BENCHMARK(BM_Reference_StanceJacobian);

void BM_Reference_StanceWeightedHessian(benchmark::State& st) {
  const model::Model m = model::Model::from_config(config(), {.rotor_inertia_in_mass_matrix = true});
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ & 255;
    const Eigen::Matrix<double, 9, 9> H = model::forward_dynamics_weighted_hessian(
        m, model::ContactMode::kStance, states.q[k], states.v[k], states.tau[k], model::Vec3(0.3, -0.2, 0.5),
        model::Vec2(0.1, 0.7));
    benchmark::DoNotOptimize(H(0, 0));
  }
}
BENCHMARK(BM_Reference_StanceWeightedHessian);

template <bool kWithHessian>
void BM_Fast_Stance(benchmark::State& st) {
  const model::Model m = model::Model::from_config(config(), {.rotor_inertia_in_mass_matrix = true});
  const model::LegTermsParameters p = model::leg_terms_parameters(m);
  model::ForwardDynamicsPoint point;
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ & 255;
    point.compute(m, p, model::ContactMode::kStance, states.q[k], states.v[k], states.tau[k], kWithHessian);
    benchmark::DoNotOptimize(point.jacobian(0, 0));
    if constexpr (kWithHessian) {
      const model::Mat9 H = point.weighted_hessian(model::Vec3(0.3, -0.2, 0.5), model::Vec2(0.1, 0.7));
      benchmark::DoNotOptimize(H(0, 0));
    }
  }
}
BENCHMARK(BM_Fast_Stance<false>)->Name("BM_Fast_StanceJacobian");
BENCHMARK(BM_Fast_Stance<true>)->Name("BM_Fast_StanceJacobianAndWeightedHessian");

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
  const double value = reporter.ns["BM_Springbok_ForwardDynamicsStance"];
  std::printf("\nStance forward dynamics, derivatives over [q, v, tau] (same run):\n");
  for (const char* name : {"BM_Fast_StanceJacobian", "BM_Fast_StanceJacobianAndWeightedHessian",
                           "BM_Reference_StanceJacobian", "BM_Reference_StanceWeightedHessian"}) {
    const double t = reporter.ns[name];
    if (t > 0 && value > 0) std::printf("  %-46s %8.1f ns   %6.2fx the value\n", name, t, t / value);
  }
  const double ref_j = reporter.ns["BM_Reference_StanceJacobian"], fast_j = reporter.ns["BM_Fast_StanceJacobian"];
  const double ref_h = reporter.ns["BM_Reference_StanceWeightedHessian"];
  const double fast_h = reporter.ns["BM_Fast_StanceJacobianAndWeightedHessian"];
  if (fast_j > 0 && fast_h > 0)
    std::printf("  fast over nested duals: first derivatives %.1fx, weighted Hessian (with the Jacobian) %.1fx\n",
                ref_j / fast_j, ref_h / fast_h);
  benchmark::Shutdown();
  return 0;
}
