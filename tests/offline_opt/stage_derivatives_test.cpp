// The stage problems' fast derivative path (closed-form terms, adjoint rules) against
// their nested-dual reference pass: cost gradient, dynamics and path Jacobians and the
// Lagrangian Hessian on 1000 random points and multipliers per problem, for the shipped
// leg and a second one (other masses and lengths, 40:1 drives, the knee axis of the
// other sign); and the same solve whichever path the solver is given. The fast path
// against finite differences: landing_test.cpp and takeoff_test.cpp (their checks run
// through the default, fast, path) and tests/model/fast_derivatives_test.cpp.
#include <gtest/gtest.h>

#include <random>

#include "test_leg.hpp"

#include "springbok/offline_opt/landing.hpp"
#include "springbok/offline_opt/ocp_solve.hpp"
#include "springbok/offline_opt/takeoff.hpp"

namespace springbok::offline_opt {
namespace {

// Both paths are exact and differ by rounding only: the stage functions chain a few
// solves of condition ~1e4 (the contact KKT matrix near the straight leg) and an RK4
// step, so the differences are ~1e-16 x 1e4 x a few relative to the largest entry
// (~1e-12, printed). 1e-9 leaves three orders of headroom; a wrong term is O(1).
constexpr double kRelTol = 1e-9;

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  if (ref.size() == 0) return 0.0;
  return (a - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
}

struct Worst {
  double gradient = 0, dynamics = 0, path = 0, hessian = 0;
};

// Stage `stage` at (x, u, p) with random multipliers: both paths, worst differences.
void compare_paths(sqp::OcpProblem& ocp, int stage, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                   const Eigen::VectorXd& p, std::mt19937_64& rng, Worst& worst) {
  const auto dim = ocp.dimensions(stage);
  const int nw = dim.states + dim.controls + static_cast<int>(p.size());
  const int n_next = stage < ocp.num_stages() ? ocp.dimensions(stage + 1).states : 0;
  std::uniform_real_distribution<double> mult(-1.0, 1.0);
  Eigen::VectorXd dyn_w(n_next), path_w(dim.path_constraints);
  for (int i = 0; i < n_next; ++i) dyn_w[i] = mult(rng);
  for (int i = 0; i < dim.path_constraints; ++i) path_w[i] = mult(rng);
  const double sigma = 0.5 + 0.5 * mult(rng);
  struct Result {
    Eigen::VectorXd g;
    Eigen::MatrixXd F, C, H;
  };
  auto run = [&](sqp::DerivativePath path) {
    EXPECT_TRUE(ocp.set_derivative_path(path));
    Result r{Eigen::VectorXd(nw), Eigen::MatrixXd(n_next, nw), Eigen::MatrixXd(dim.path_constraints, nw),
             Eigen::MatrixXd(nw, nw)};
    EXPECT_TRUE(ocp.evaluate_derivatives_and_hessian(stage, x, u, p, sigma, dyn_w, path_w, r.g, r.F, r.C, r.H))
        << ocp.name() << " stage " << stage;
    return r;
  };
  const Result ref = run(sqp::DerivativePath::kReference), fast = run(sqp::DerivativePath::kFast);
  worst.gradient = std::max(worst.gradient, relative_difference(fast.g, ref.g));
  worst.dynamics = std::max(worst.dynamics, relative_difference(fast.F, ref.F));
  worst.path = std::max(worst.path, relative_difference(fast.C, ref.C));
  worst.hessian = std::max(worst.hessian, relative_difference(fast.H, ref.H));
}

void expect_within_tolerance(const Worst& w, const std::string& what) {
  EXPECT_LE(w.gradient, kRelTol) << what;
  EXPECT_LE(w.dynamics, kRelTol) << what;
  EXPECT_LE(w.path, kRelTol) << what;
  EXPECT_LE(w.hessian, kRelTol) << what;
  std::printf("%s: worst relative difference fast vs nested duals: gradient %.1e, dynamics %.1e, path %.1e, "
              "Hessian %.1e\n", what.c_str(), w.gradient, w.dynamics, w.path, w.hessian);
}

model::Model second_leg(bool rotor) {
  return model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/legs/strong_knee_forward.yaml"),
                                   model::ModelOptions{.rotor_inertia_in_mass_matrix = rotor});
}

TEST(StageDerivatives, LandingFastPathEqualsTheNestedDualsOnAThousandPoints) {
  const LandingSettings s = load_landing_settings(SPRINGBOK_CONFIG_DIR "/landing.yaml");
  for (const auto& [name, m] : {std::pair{std::string("awesome_leg"), testing::shipped_leg(true)},
                                std::pair{std::string("strong_knee_forward"), second_leg(true)}}) {
    LandingOcp ocp(m, s, 2.7);
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Worst worst;
    for (int trial = 0; trial < 1000; ++trial) {
      // Every stage about 8 times, the impact node and the last node among them; the
      // state and the gains well off the guess, speeds over the friction's slope.
      const int stage = trial % (ocp.num_stages() + 1);
      Eigen::VectorXd x(kLandingNx), none(0), p(kLandingNp);
      ocp.initial_guess(stage, x, none);
      ocp.initial_parameters(p);
      for (int i = 0; i < kLandingNx; ++i) x[i] += (i < 3 ? 0.3 : 1.0) * u(rng);
      for (int i = 0; i < kLandingNp; ++i) p[i] += (i < 2 ? 0.3 : 2.0) * u(rng);
      compare_paths(ocp, stage, x, none, p, rng, worst);
    }
    expect_within_tolerance(worst, "landing, " + name);
  }
}

// The solver's path does not depend on which exact derivatives it is given: the same
// iterations and the same objective to 1e-10 relative (the two paths' Hessians differ by
// ~1e-13 relative, a quadratically converging Newton method carries that into the
// optimum at about the same level).
TEST(StageDerivatives, TheLandingSolvesTheSameByEitherPath) {
  const model::Model m = testing::shipped_leg(true);
  const LandingSettings s = load_landing_settings(SPRINGBOK_CONFIG_DIR "/landing.yaml");
  OcpSolveOptions options;
  options.tolerance = s.tolerance;
  options.max_iterations = s.max_iterations;
  OcpSolveReport reports[2];
  for (int i = 0; i < 2; ++i) {
    LandingOcp ocp(m, s, 2.7);
    ocp.set_start(s.starts.front().gains);
    ASSERT_TRUE(ocp.set_derivative_path(i == 0 ? sqp::DerivativePath::kReference : sqp::DerivativePath::kFast));
    reports[i] = solve_ocp(ocp, SolverChoice::kSqp, options);
    ASSERT_TRUE(reports[i].converged) << reports[i].status;
  }
  EXPECT_EQ(reports[0].iterations, reports[1].iterations);
  EXPECT_NEAR(reports[1].objective, reports[0].objective, 1e-10 * std::abs(reports[0].objective));
  std::printf("landing 2.7 m/s: %d / %d iterations, objective %.15g / %.15g (reference / fast)\n",
              reports[0].iterations, reports[1].iterations, reports[0].objective, reports[1].objective);
}

}  // namespace
}  // namespace springbok::offline_opt
