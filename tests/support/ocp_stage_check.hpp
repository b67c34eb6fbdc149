#pragma once
// Checks one stage of an OcpProblem at (x, u, p): the cost gradient, the dynamics and
// path Jacobians against central differences of evaluate(), and the Lagrangian Hessian
// (random multipliers) against central differences of the exact gradients.
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "springbok/solver/ocp.hpp"

namespace springbok::testing {

inline void expect_stage_derivatives_match_differences(solver::OcpProblem& ocp, int stage,
                                                       const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                                       const Eigen::VectorXd& p, std::mt19937_64& rng, double step,
                                                       double rel_tol) {
  const auto dim = ocp.dimensions(stage);
  const int nx = dim.states, nu = dim.controls, np = static_cast<int>(p.size()), ng = dim.path_constraints;
  const int nw = nx + nu + np;
  const int n_next = stage < ocp.num_stages() ? ocp.dimensions(stage + 1).states : 0;
  Eigen::VectorXd w(nw);
  w << x, u, p;
  struct Values {
    double cost = 0;
    Eigen::VectorXd next, path;
  };
  auto eval = [&](const Eigen::VectorXd& ww) {
    Values v{0.0, Eigen::VectorXd(n_next), Eigen::VectorXd(ng)};
    EXPECT_TRUE(ocp.evaluate(stage, ww.head(nx), ww.segment(nx, nu), ww.tail(np), v.cost, v.next, v.path));
    return v;
  };
  auto derivatives = [&](const Eigen::VectorXd& ww, Eigen::VectorXd& g, Eigen::MatrixXd& dj, Eigen::MatrixXd& pj) {
    g.resize(nw);
    dj.resize(n_next, nw);
    pj.resize(ng, nw);
    return ocp.evaluate_derivatives(stage, ww.head(nx), ww.segment(nx, nu), ww.tail(np), g, dj, pj);
  };
  Eigen::VectorXd grad;
  Eigen::MatrixXd dyn, path;
  ASSERT_TRUE(derivatives(w, grad, dyn, path));
  Eigen::VectorXd grad_fd(nw);
  Eigen::MatrixXd dyn_fd(n_next, nw), path_fd(ng, nw);
  for (int i = 0; i < nw; ++i) {
    Eigen::VectorXd wp = w, wm = w;
    wp[i] += step;
    wm[i] -= step;
    const Values a = eval(wp), b = eval(wm);
    grad_fd[i] = (a.cost - b.cost) / (2 * step);
    dyn_fd.col(i) = (a.next - b.next) / (2 * step);
    path_fd.col(i) = (a.path - b.path) / (2 * step);
  }
  auto check = [&](const Eigen::MatrixXd& exact, const Eigen::MatrixXd& fd, const char* what) {
    if (exact.size() == 0) return;
    EXPECT_LE((exact - fd).cwiseAbs().maxCoeff(), rel_tol * std::max(1.0, fd.cwiseAbs().maxCoeff()))
        << what << " at stage " << stage << "\nexact\n" << exact << "\nfd\n" << fd;
  };
  check(grad, grad_fd, "cost gradient");
  check(dyn, dyn_fd, "dynamics Jacobian");
  check(path, path_fd, "path Jacobian");

  std::uniform_real_distribution<double> mult(-1.0, 1.0);
  Eigen::VectorXd ld(n_next), lp(ng);
  for (int i = 0; i < n_next; ++i) ld[i] = mult(rng);
  for (int i = 0; i < ng; ++i) lp[i] = mult(rng);
  const double sigma = 0.7;
  Eigen::MatrixXd H(nw, nw);
  ASSERT_TRUE(ocp.evaluate_hessian(stage, x, u, p, sigma, ld, lp, H));
  auto lagrangian_gradient = [&](const Eigen::VectorXd& ww) {
    Eigen::VectorXd g;
    Eigen::MatrixXd dj, pj;
    derivatives(ww, g, dj, pj);
    Eigen::VectorXd out = sigma * g + pj.transpose() * lp;
    if (n_next > 0) out += dj.transpose() * ld;
    return out;
  };
  Eigen::MatrixXd H_fd(nw, nw);
  for (int i = 0; i < nw; ++i) {
    Eigen::VectorXd wp = w, wm = w;
    wp[i] += step;
    wm[i] -= step;
    H_fd.col(i) = (lagrangian_gradient(wp) - lagrangian_gradient(wm)) / (2 * step);
  }
  check(H, H_fd, "Lagrangian Hessian");
  EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, H.cwiseAbs().maxCoeff()));
}

}  // namespace springbok::testing
