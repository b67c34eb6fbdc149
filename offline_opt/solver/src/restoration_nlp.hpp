#pragma once
// The feasibility restoration problem both solvers hand an infeasible iterate to: an
// elastic l1 NLP on the original's functions.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "springbok/solver/nlp.hpp"

namespace springbok::solver {

/// Feasibility restoration NLP (elastic l1):
///   min rho 1'(p + q) + zeta/2 |D (x - x_R)|^2 + eps/2 |(p, q)|^2
///   s.t. g_lo <= g(x) - p + q <= g_hi,  x_lo <= x <= x_hi,  p, q >= 0.
class RestorationNlp final : public Nlp {
 public:
  explicit RestorationNlp(Nlp& original) : nlp_(original), n_(original.num_variables()), m_(original.num_constraints()) {
    original.jacobian_structure(jac_rows_, jac_cols_);
    original.hessian_structure(hess_rows_, hess_cols_);
    x_ref_.setZero(n_);
    scale_.setOnes(n_);
    start_.setZero(n_ + 2 * m_);
  }
  void reset(ConstVec x_ref, ConstVec g, ConstVec g_lo, ConstVec g_hi) {
    x_ref_ = x_ref;
    for (int i = 0; i < n_; ++i) scale_[i] = std::min(1.0, 1.0 / std::max(1e-8, std::abs(x_ref[i])));
    start_.head(n_) = x_ref;
    for (int i = 0; i < m_; ++i) {
      start_[n_ + i] = is_finite_bound(g_hi[i]) ? std::max(0.0, g[i] - g_hi[i]) : 0.0;
      start_[n_ + m_ + i] = is_finite_bound(g_lo[i]) ? std::max(0.0, g_lo[i] - g[i]) : 0.0;
    }
  }
  const Eigen::VectorXd& start() const { return start_; }
  std::string name() const override { return nlp_.name() + " (restoration)"; }
  int num_variables() const override { return n_ + 2 * m_; }
  int num_constraints() const override { return m_; }
  void bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const override {
    nlp_.bounds(x_lo.head(n_), x_hi.head(n_), g_lo, g_hi);
    x_lo.tail(2 * m_).setZero();
    x_hi.tail(2 * m_).setConstant(kInfinity);
  }
  void initial_point(Vec x) const override { x = start_; }
  void jacobian_structure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows = jac_rows_;
    cols = jac_cols_;
    for (int i = 0; i < m_; ++i) rows.push_back(i), cols.push_back(n_ + i);
    for (int i = 0; i < m_; ++i) rows.push_back(i), cols.push_back(n_ + m_ + i);
  }
  void hessian_structure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows = hess_rows_;
    cols = hess_cols_;
    for (int i = 0; i < n_ + 2 * m_; ++i) rows.push_back(i), cols.push_back(i);
  }
  bool objective(ConstVec x, double& f) override {
    f = kRho * x.tail(2 * m_).sum() + 0.5 * kZeta * (scale_.cwiseProduct(x.head(n_) - x_ref_)).squaredNorm() +
        0.5 * kElasticCurvature * x.tail(2 * m_).squaredNorm();
    return std::isfinite(f);
  }
  bool gradient(ConstVec x, Vec grad) override {
    grad.head(n_) = kZeta * scale_.cwiseAbs2().cwiseProduct(x.head(n_) - x_ref_);
    grad.tail(2 * m_) = kElasticCurvature * x.tail(2 * m_);
    grad.tail(2 * m_).array() += kRho;
    return true;
  }
  bool constraints(ConstVec x, Vec g) override {
    if (!nlp_.constraints(x.head(n_), g)) return false;
    g += x.tail(m_) - x.segment(n_, m_);
    return true;
  }
  bool jacobian(ConstVec x, Vec values) override {
    const auto nj = static_cast<Eigen::Index>(jac_rows_.size());
    if (!nlp_.jacobian(x.head(n_), values.head(nj))) return false;
    values.segment(nj, m_).setConstant(-1.0);
    values.tail(m_).setConstant(1.0);
    return true;
  }
  bool hessian(ConstVec x, double objective_factor, ConstVec lambda, Vec values) override {
    const auto nh = static_cast<Eigen::Index>(hess_rows_.size());
    if (!nlp_.hessian(x.head(n_), 0.0, lambda, values.head(nh))) return false;
    values.segment(nh, n_) = objective_factor * kZeta * scale_.cwiseAbs2();
    values.tail(2 * m_).setConstant(objective_factor * kElasticCurvature);
    return true;
  }

 private:
  static constexpr double kRho = 1.0, kZeta = 1e-4, kElasticCurvature = 1e-8;
  Nlp& nlp_;
  int n_, m_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
  Eigen::VectorXd x_ref_, scale_, start_;
};

}  // namespace springbok::solver
