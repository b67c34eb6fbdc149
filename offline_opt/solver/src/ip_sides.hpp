#pragma once
// The finite bound sides of one kind of primal (the variables x, or the slacks s of the
// inequality rows) in the interior point: relaxed bounds, bound multipliers, their steps
// and the barrier terms. Entries without a finite side carry zeros throughout.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "springbok/solver/nlp.hpp"

namespace springbok::solver::ip {

// Ipopt's bound_relax_factor: bounds are moved out by this much (relative), so that an
// iterate on a bound keeps a positive distance.
inline constexpr double kBoundRelaxation = 1e-8;
// The barrier's damping of one-sided bounds (Ipopt's kappa_d): keeps a variable with a
// bound on one side only from running off to infinity on the other.
inline constexpr double kDamping = 1e-5;
// Bound multipliers stay within [mu / (k s), k mu / s] of their primal-dual value.
inline constexpr double kMultiplierSafeguard = 1e10;
inline constexpr double kColdBoundPush = 1e-2;  // Ipopt's bound_push and bound_frac
inline constexpr double kTauMin = 0.99;         // fraction to the boundary: max(kTauMin, 1 - mu)

struct Sides {
  Eigen::VectorXd lo, hi, zl, zu, dzl, dzu, sigma;
  std::vector<char> has_lo, has_hi;
  std::vector<int> active;  ///< entries with a finite side

  void setup(ConstVec lower, ConstVec upper, const std::vector<char>& skip) {
    const auto n = lower.size();
    lo = lower;
    hi = upper;
    for (Eigen::VectorXd* v : {&zl, &zu, &dzl, &dzu, &sigma}) v->setZero(n);
    has_lo.assign(n, 0);
    has_hi.assign(n, 0);
    active.clear();
    for (Eigen::Index i = 0; i < n; ++i) {
      if (skip[i]) continue;
      has_lo[i] = is_finite_bound(lo[i]);
      has_hi[i] = is_finite_bound(hi[i]);
      if (has_lo[i]) lo[i] -= kBoundRelaxation * std::max(1.0, std::abs(lo[i]));
      if (has_hi[i]) hi[i] += kBoundRelaxation * std::max(1.0, std::abs(hi[i]));
      if (has_lo[i] || has_hi[i]) active.push_back(static_cast<int>(i));
    }
  }
  int count() const {
    int c = 0;
    for (int i : active) c += has_lo[i] + has_hi[i];
    return c;
  }
  /// Moves v inside its bounds by Ipopt's bound push (kappa_1 = kappa_2 = push).
  void push_inside(Vec v, double push) const {
    for (int i : active) {
      const double width = has_lo[i] && has_hi[i] ? hi[i] - lo[i] : kInfinity;
      if (has_lo[i]) v[i] = std::max(v[i], lo[i] + std::min(push * std::max(1.0, std::abs(lo[i])), 0.5 * width));
      if (has_hi[i]) v[i] = std::min(v[i], hi[i] - std::min(push * std::max(1.0, std::abs(hi[i])), 0.5 * width));
    }
  }
  /// Barrier terms Sigma = z / slack.
  void barrier_terms(ConstVec v) {
    for (int i : active)
      sigma[i] = (has_lo[i] ? zl[i] / (v[i] - lo[i]) : 0.0) + (has_hi[i] ? zu[i] / (hi[i] - v[i]) : 0.0);
  }
  /// Gradient of  -mu sum ln(slack) + damping  at v, added to out.
  void add_barrier_gradient(ConstVec v, double mu, Vec out) const {
    for (int i : active) {
      if (has_lo[i]) out[i] -= mu / (v[i] - lo[i]);
      if (has_hi[i]) out[i] += mu / (hi[i] - v[i]);
      if (has_lo[i] && !has_hi[i]) out[i] += kDamping * mu;
      if (has_hi[i] && !has_lo[i]) out[i] -= kDamping * mu;
    }
  }
  double barrier(ConstVec v, double mu) const {
    double b = 0.0;
    for (int i : active) {
      if (has_lo[i]) b -= mu * std::log(v[i] - lo[i]);
      if (has_hi[i]) b -= mu * std::log(hi[i] - v[i]);
      if (has_lo[i] && !has_hi[i]) b += kDamping * mu * (v[i] - lo[i]);
      if (has_hi[i] && !has_lo[i]) b += kDamping * mu * (hi[i] - v[i]);
    }
    return b;
  }
  /// z_U - z_L - the multiplier of the bound in the stationarity, added to out.
  void add_multipliers(Vec out) const {
    for (int i : active) out[i] += zu[i] - zl[i];
  }
  /// Multiplier steps of the primal-dual Newton step for the primal step dv.
  void multiplier_steps(ConstVec v, ConstVec dv, double mu) {
    for (int i : active) {
      if (has_lo[i]) {
        const double slack = v[i] - lo[i];
        dzl[i] = (mu - zl[i] * (slack + dv[i])) / slack;
      }
      if (has_hi[i]) {
        const double slack = hi[i] - v[i];
        dzu[i] = (mu - zu[i] * (slack - dv[i])) / slack;
      }
    }
  }
  /// The largest alpha <= alpha with v + alpha dv at least (1 - tau) of the way to a bound.
  double primal_step(ConstVec v, ConstVec dv, double tau, double alpha) const {
    for (int i : active) {
      if (has_lo[i] && dv[i] < 0.0) alpha = std::min(alpha, -tau * (v[i] - lo[i]) / dv[i]);
      if (has_hi[i] && dv[i] > 0.0) alpha = std::min(alpha, tau * (hi[i] - v[i]) / dv[i]);
    }
    return alpha;
  }
  double dual_step(double tau, double alpha) const {
    for (int i : active) {
      if (has_lo[i] && dzl[i] < 0.0) alpha = std::min(alpha, -tau * zl[i] / dzl[i]);
      if (has_hi[i] && dzu[i] < 0.0) alpha = std::min(alpha, -tau * zu[i] / dzu[i]);
    }
    return alpha;
  }
  /// z += alpha dz, then each z within kMultiplierSafeguard of mu / slack at v.
  void step_multipliers(ConstVec v, double alpha, double mu) {
    for (int i : active) {
      if (has_lo[i]) {
        const double slack = v[i] - lo[i], z = zl[i] + alpha * dzl[i];
        zl[i] = std::clamp(z, mu / (kMultiplierSafeguard * slack), kMultiplierSafeguard * mu / slack);
      }
      if (has_hi[i]) {
        const double slack = hi[i] - v[i], z = zu[i] + alpha * dzu[i];
        zu[i] = std::clamp(z, mu / (kMultiplierSafeguard * slack), kMultiplierSafeguard * mu / slack);
      }
    }
  }
  /// max |slack z - mu| over the sides, and sums for the scalings.
  double complementarity(ConstVec v, double mu) const {
    double worst = 0.0;
    for (int i : active) {
      if (has_lo[i]) worst = std::max(worst, std::abs((v[i] - lo[i]) * zl[i] - mu));
      if (has_hi[i]) worst = std::max(worst, std::abs((hi[i] - v[i]) * zu[i] - mu));
    }
    return worst;
  }
  double multiplier_sum() const { return zl.lpNorm<1>() + zu.lpNorm<1>(); }
};

}  // namespace springbok::solver::ip
