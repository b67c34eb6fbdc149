// Every test problem's derivatives against central finite differences.
// With step h the central difference has truncation error ~ h^2 |f'''| / 6 and rounding
// error ~ eps |f| / h; h = 1e-6 (scaled by 1 + |x_i|) gives ~1e-10 relative for the
// first derivatives of these smooth, O(1..1e3)-sized functions. The Hessian is compared
// with differences of the (exact) Lagrangian gradient, error ~ h^2 + eps/h ~ 1e-10 as well.
// Tolerances of 1e-6 relative leave margin for third derivatives up to ~1e4 and are
// still far below any real derivative error (which is O(1) relative).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "springbok/problem_suite/problem_suite.hpp"

namespace sqp = springbok::solver;
namespace suite = springbok::solver::suite;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

MatrixXd dense_jacobian(sqp::Nlp& nlp, const VectorXd& x) {
  std::vector<int> r, c;
  nlp.jacobian_structure(r, c);
  VectorXd v(r.size());
  EXPECT_TRUE(nlp.jacobian(x, v));
  MatrixXd J = MatrixXd::Zero(nlp.num_constraints(), nlp.num_variables());
  for (std::size_t k = 0; k < r.size(); ++k) J(r[k], c[k]) += v[static_cast<Eigen::Index>(k)];
  return J;
}

VectorXd lagrangian_gradient(sqp::Nlp& nlp, const VectorXd& x, double sigma, const VectorXd& lambda) {
  VectorXd g(nlp.num_variables());
  EXPECT_TRUE(nlp.gradient(x, g));
  return sigma * g + dense_jacobian(nlp, x).transpose() * lambda;
}

void check_derivatives(sqp::Nlp& nlp, const VectorXd& x) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double sigma = 0.7;
  const VectorXd lambda = VectorXd::NullaryExpr(m, [&] { return U(rng); });
  VectorXd grad(n), g0(m), gp(m), gm(m);
  ASSERT_TRUE(nlp.gradient(x, grad));
  const MatrixXd J = dense_jacobian(nlp, x);
  std::vector<int> hr, hc;
  nlp.hessian_structure(hr, hc);
  VectorXd hv(hr.size());
  ASSERT_TRUE(nlp.hessian(x, sigma, lambda, hv));
  MatrixXd H = MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < hr.size(); ++k) {
    H(hr[k], hc[k]) += hv[static_cast<Eigen::Index>(k)];
    if (hr[k] != hc[k]) H(hc[k], hr[k]) += hv[static_cast<Eigen::Index>(k)];
  }
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * (1.0 + std::abs(x[j]));
    VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    double fp = 0.0, fm = 0.0;
    ASSERT_TRUE(nlp.objective(xp, fp) && nlp.objective(xm, fm));
    const double dfdx = (fp - fm) / (2 * h);
    EXPECT_NEAR(grad[j], dfdx, 1e-6 * (1.0 + std::abs(dfdx))) << nlp.name() << " df/dx" << j;
    ASSERT_TRUE(nlp.constraints(xp, gp) && nlp.constraints(xm, gm));
    const VectorXd dgdx = (gp - gm) / (2 * h);
    for (int i = 0; i < m; ++i) EXPECT_NEAR(J(i, j), dgdx[i], 1e-6 * (1.0 + std::abs(dgdx[i]))) << nlp.name() << " dg" << i << "/dx" << j;
    const VectorXd dLdx = (lagrangian_gradient(nlp, xp, sigma, lambda) - lagrangian_gradient(nlp, xm, sigma, lambda)) / (2 * h);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(H(i, j), dLdx[i], 1e-6 * (1.0 + std::abs(dLdx[i]))) << nlp.name() << " H" << i << j;
  }
}

// At the standard start and at a perturbed point (the start is often special).
void check_at_start_and_nearby(sqp::Nlp& nlp) {
  VectorXd x(nlp.num_variables());
  nlp.initial_point(x);
  check_derivatives(nlp, x);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.1, 0.1);
  for (int i = 0; i < x.size(); ++i) x[i] += U(rng) * (1.0 + std::abs(x[i]));
  check_derivatives(nlp, x);
}

TEST(Derivatives, HockSchittkowskiProblems) {
  for (const auto& c : suite::hock_schittkowski()) {
    auto nlp = c.make();
    check_at_start_and_nearby(*nlp);
  }
}

TEST(Derivatives, OptimalControlProblems) {
  std::vector<std::unique_ptr<sqp::OcpProblem>> ocps;
  ocps.push_back(suite::make_double_integrator(8, 4.5));
  ocps.push_back(suite::make_pendulum_swing_up(8));
  ocps.push_back(suite::make_min_time_double_integrator(8, 0.8, 0.1));
  for (auto& ocp : ocps) {
    sqp::OcpAsNlp nlp(*ocp);
    check_at_start_and_nearby(nlp);
  }
}

}  // namespace
