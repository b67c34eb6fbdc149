// The take-off problem's stage functions: exact derivatives against central finite
// differences, and the transcription's exact interval integration.
#include <random>

#include <gtest/gtest.h>

#include "test_leg.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt {
namespace {

TakeoffSettings settings() { return load_takeoff_settings(SPRINGBOK_CONFIG_DIR "/takeoff.yaml"); }

struct StageValues {
  double cost;
  Eigen::VectorXd next, path;
};

// Central differences with h = 1e-6 on variables of order one (the solver's scaled
// variables): truncation ~h^2 |f'''| and rounding ~1e-16 |f| / h leave ~1e-8 absolute
// on entries up to ~1e2; 1e-6 relative to the largest entry separates right from wrong.
constexpr double kStep = 1e-6;
constexpr double kRelTol = 1e-6;

TEST(TakeoffOcp, DerivativesMatchFiniteDifferencesOnEveryKindOfStage) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = settings();
  TakeoffOcp ocp(m, s, 6, 4);
  const sqp::OcpLayout layout(ocp);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int stage : {0, 3, 5, 6, 9, 10}) {  // first, stance, last stance, first flight, flight, apex
    const auto dim = ocp.dimensions(stage);
    const int nx = dim.states, nu = dim.controls, np = kTakeoffNp, nw = nx + nu + np;
    Eigen::VectorXd x(nx), u(nu), p(np), xl(nx), xh(nx), ul(nu), uh(nu), gl(dim.path_constraints), gh(dim.path_constraints);
    ocp.initial_guess(stage, x, u);
    ocp.initial_parameters(p);
    for (int i = 0; i < nx; ++i) x[i] += jitter(rng);
    for (int i = 0; i < nu; ++i) u[i] += jitter(rng);
    for (int i = 0; i < np; ++i) p[i] += 0.1 * jitter(rng);
    x[4] = 0.8, x[5] = -1.1;  // joint speeds 8 and -11 rad/s: friction's tanh off its plateau... and on it
    const int n_next = stage < ocp.num_stages() ? kTakeoffNx : 0;
    auto eval = [&](const Eigen::VectorXd& w) {
      StageValues v{0.0, Eigen::VectorXd(n_next), Eigen::VectorXd(dim.path_constraints)};
      EXPECT_TRUE(ocp.evaluate(stage, w.head(nx), w.segment(nx, nu), w.tail(np), v.cost, v.next, v.path));
      return v;
    };
    Eigen::VectorXd w(nw);
    w << x, u, p;
    Eigen::VectorXd grad(nw);
    Eigen::MatrixXd dyn(n_next, nw), path(dim.path_constraints, nw);
    ASSERT_TRUE(ocp.evaluate_derivatives(stage, x, u, p, grad, dyn, path));
    Eigen::VectorXd grad_fd(nw);
    Eigen::MatrixXd dyn_fd(n_next, nw), path_fd(dim.path_constraints, nw);
    for (int i = 0; i < nw; ++i) {
      Eigen::VectorXd wp = w, wm = w;
      wp[i] += kStep;
      wm[i] -= kStep;
      const StageValues a = eval(wp), b = eval(wm);
      grad_fd[i] = (a.cost - b.cost) / (2 * kStep);
      dyn_fd.col(i) = (a.next - b.next) / (2 * kStep);
      path_fd.col(i) = (a.path - b.path) / (2 * kStep);
    }
    auto check = [&](const Eigen::MatrixXd& exact, const Eigen::MatrixXd& fd, const char* what) {
      if (exact.size() == 0) return;
      EXPECT_LE((exact - fd).cwiseAbs().maxCoeff(), kRelTol * std::max(1.0, fd.cwiseAbs().maxCoeff()))
          << what << " at stage " << stage << "\nexact\n" << exact << "\nfd\n" << fd;
    };
    check(grad, grad_fd, "cost gradient");
    check(dyn, dyn_fd, "dynamics Jacobian");
    check(path, path_fd, "path Jacobian");

    // Hessian of the Lagrangian against differences of the exact gradient.
    std::uniform_real_distribution<double> mult(-1.0, 1.0);
    Eigen::VectorXd ld(n_next), lp(dim.path_constraints);
    for (int i = 0; i < n_next; ++i) ld[i] = mult(rng);
    for (int i = 0; i < dim.path_constraints; ++i) lp[i] = mult(rng);
    const double sigma = 0.7;
    Eigen::MatrixXd H(nw, nw);
    ASSERT_TRUE(ocp.evaluate_hessian(stage, x, u, p, sigma, ld, lp, H));
    auto lagrangian_gradient = [&](const Eigen::VectorXd& ww) {
      Eigen::VectorXd g(nw);
      Eigen::MatrixXd dj(n_next, nw), pj(dim.path_constraints, nw);
      ocp.evaluate_derivatives(stage, ww.head(nx), ww.segment(nx, nu), ww.tail(np), g, dj, pj);
      Eigen::VectorXd out = sigma * g + pj.transpose() * lp;
      if (n_next > 0) out += dj.transpose() * ld;
      return out;
    };
    Eigen::MatrixXd H_fd(nw, nw);
    for (int i = 0; i < nw; ++i) {
      Eigen::VectorXd wp = w, wm = w;
      wp[i] += kStep;
      wm[i] -= kStep;
      H_fd.col(i) = (lagrangian_gradient(wp) - lagrangian_gradient(wm)) / (2 * kStep);
    }
    check(H, H_fd, "Lagrangian Hessian");
    EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, H.cwiseAbs().maxCoeff()));
  }
}

// The transition integrates constant jerk exactly: two half steps equal one step.
TEST(TakeoffTranscription, IntervalIntegrationIsExactForConstantJerk) {
  Eigen::Matrix<double, kTakeoffNx, 1> x;
  x << 0.5, 0.3, -0.2, 1.0, -2.0, 3.0, 10.0, -20.0, 5.0, 15.0, 200.0;
  Eigen::Matrix<double, kTakeoffNu, 1> u;
  u << 1e3, -2e3, 5e2, 1e4, -3e4;
  const auto full = integrate_interval<double>(x, u, 0.008);
  const auto half = integrate_interval<double>(integrate_interval<double>(x, u, 0.004), u, 0.004);
  EXPECT_LE((full - half).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace springbok::offline_opt

namespace springbok::offline_opt {
namespace {

// The coarse problem (100 intervals, free phase durations) solved by Ipopt: the jump
// clears 0.40 m with the leg extended, the current limit is active at take-off as in
// the paper's Fig. 9, and nothing is violated at the nodes.
TEST(TakeoffCoarse, IpoptReachesTheHeightWithTheCurrentLimitActive) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = settings();
  TakeoffOcp ocp(m, s, s.stance_intervals, s.flight_intervals);
  const TakeoffSolveReport r = solve_takeoff_problem(ocp, SolverChoice::kIpopt, s, nullptr);
  ASSERT_TRUE(r.converged) << r.status;
  const TakeoffAnalysis a = analyse_takeoff(m, ocp, r);
  EXPECT_GE(a.apex_tip_height_m, 0.40);
  EXPECT_GE(a.apex_hip_to_tip_m, s.apex_min_extension * m.leg_length_m() - 1e-6);
  // Ipopt's tol 1e-6 on the scaled problem: the active current bound is met to that.
  EXPECT_GE(a.peak_iq_a, 49.95);
  EXPECT_LE(a.peak_iq_a, 50.0 + 1e-3);
  EXPECT_LE(a.max_limit_violation, 1e-6);
  // Equalities (the guide force in N among them) are met to Ipopt's tol 1e-6 on its
  // gradient-scaled problem; unscaled that is ~1e-5 for rows with gradients ~10.
  EXPECT_LE(a.max_constraint_violation, 1e-5);
  EXPECT_LE(a.peak_speed_radps, s.speed_limit_rad_per_s + 1e-6);
  // The trajectory starts at rest with the tip on the ground and ends at the apex.
  EXPECT_EQ(r.trajectory.x[0].segment<3>(3).norm(), 0.0);
  EXPECT_NEAR(node_quantities<double>(m, 0.6, r.trajectory.x[0])[kTipHeight], 0.0, 1e-6);
  EXPECT_NEAR(node_quantities<double>(m, 0.6, r.trajectory.x.back())[kComVelZ], 0.0, 1e-5);
}

}  // namespace
}  // namespace springbok::offline_opt
