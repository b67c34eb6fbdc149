// The interior point's main loop and its restoration phase (interior_point.cpp: the
// pieces of one iteration).
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "ip_sides.hpp"
#include "restoration_nlp.hpp"
#include "springbok/solver/interior_point.hpp"

namespace springbok::solver {

namespace {
constexpr double kRestorationReduction = 0.9;  // the violation the restoration phase must remove (Ipopt's 1 - kappa_resto)
constexpr double kMultiplierReset = 1e3;        // bound multipliers above this restart at 1 after a restoration
constexpr double kThetaMaxFactor = 1e4, kThetaMinFactor = 1e-4;  // the filter's theta_max, theta_min / max(1, theta_0)
constexpr double kDualTolerance = 1.0, kComplementarityTolerance = 1e-4;  // unscaled, as Ipopt's
}  // namespace

const IpResult& InteriorPointSolver::solve(const WarmStart& warm) {
  factorizations_ = 0;
  result_.second_order_corrections = result_.restorations = result_.regularised_iterations = 0;
  stopped_early_ = false;
  f_ = 0.0;
  delta_last_ = 0.0;
  if (!setup_error_.empty()) return finish(SqpStatus::invalid_problem, setup_error_.c_str(), 0);
  if ((warm.x && warm.x->size() != n_) || (warm.lambda && warm.lambda->size() != m_) || (warm.z && warm.z->size() != n_))
    return finish(SqpStatus::invalid_problem, "warm start vectors do not match the problem's dimensions", 0);
  initialise(warm);
  if (!model_.evaluate_values(x_, f_, g_) || !evaluate_derivatives())
    return finish(SqpStatus::numerical_failure, "functions or derivatives not finite at the starting point", 0);
  s_ = g_;
  ss_->push_inside(s_, warm.lambda && warm.z ? options_.warm_bound_push : ip::kColdBoundPush);
  if (warm.lambda && warm.z)
    for (int i : ss_->active) {
      if (ss_->has_lo[i]) ss_->zl[i] = std::max(-y_[i], mu_ / (s_[i] - ss_->lo[i]));
      if (ss_->has_hi[i]) ss_->zu[i] = std::max(y_[i], mu_ / (ss_->hi[i] - s_[i]));
    }
  else
    for (int i : ss_->active) {
      ss_->zl[i] = ss_->has_lo[i] ? 1.0 : 0.0;
      ss_->zu[i] = ss_->has_hi[i] ? 1.0 : 0.0;
    }
  filter_.reset();
  const double theta0 = violation(g_, s_);
  theta_max_ = kThetaMaxFactor * std::max(1.0, theta0);
  theta_min_ = kThetaMinFactor * std::max(1.0, theta0);
  int acceptable_count = 0;
  double alpha = 0.0;
  char kind = ' ';
  for (int iteration = 0;; ++iteration) {
    double error = 0.0, primal = 0.0, dual = 0.0, complementarity = 0.0;
    errors(0.0, error, primal, dual, complementarity);
    log_iteration(iteration, primal, dual, alpha, kind);
    if (!std::isfinite(error)) return finish(SqpStatus::numerical_failure, "the optimality error is not finite", iteration);
    const bool met = primal <= options_.constraint_violation_tolerance && dual <= kDualTolerance &&
                     complementarity <= kComplementarityTolerance;
    if (error <= options_.tolerance && met) return finish(SqpStatus::converged, "", iteration);
    acceptable_count = error <= options_.acceptable_tolerance && met ? acceptable_count + 1 : 0;
    if (acceptable_count >= options_.acceptable_iterations)
      return finish(SqpStatus::acceptable, "acceptable level met in consecutive iterations", iteration);
    if (stopped_early_) return finish(SqpStatus::converged, "stopped early", iteration);
    if (iteration >= options_.max_iterations) return finish(SqpStatus::iteration_limit, "iteration limit", iteration);

    // Barrier update: as long as the barrier problem is solved to kappa_epsilon mu.
    double error_mu = 0.0;
    errors(mu_, error_mu, primal, dual, complementarity);
    while (mu_ > options_.tolerance / 10.0 && options_.barrier.barrier_problem_solved(error_mu, mu_)) {
      mu_ = options_.barrier.next(mu_, options_.tolerance);
      filter_.reset();
      errors(mu_, error_mu, primal, dual, complementarity);
    }

    theta_ = violation(g_, s_);
    phi_ = barrier_merit(f_, x_, s_);
    bool found = factorise();
    if (regularised_) ++result_.regularised_iterations;
    bool f_type = false;
    if (found) {
      direction(false);
      // Slope of the barrier merit along the step.
      rx_ = grad_;
      xs_->add_barrier_gradient(x_, mu_, rx_);
      rs_.setZero();
      ss_->add_barrier_gradient(s_, mu_, rs_);
      slope_ = rx_.dot(dx_) + rs_.dot(ds_);
      found = dx_.allFinite() && ds_.allFinite() && dy_.allFinite() && line_search(alpha, f_type, kind);
    }
    if (!found) {
      SqpStatus status = SqpStatus::numerical_failure;
      const char* message = "";
      if (!restore(status, message)) return finish(status, message, iteration + 1);
      alpha = 0.0;
      kind = 'r';
    } else {
      const double tau = std::max(ip::kTauMin, 1.0 - mu_);
      const double alpha_z = multiplier_step(tau);
      if (!f_type) filter_.add(theta_, phi_);
      accept(alpha, alpha_z);
    }
    if (!evaluate_derivatives())
      return finish(SqpStatus::numerical_failure, "derivatives not finite at an accepted point", iteration + 1);
    if (stop_early && stop_early(x_)) stopped_early_ = true;
  }
}

// The l1 restoration phase: min sum(p + n) + zeta/2 |D (x - x_R)|^2 subject to
// g_lo <= g(x) - p + n <= g_hi, p, n >= 0, by the same interior point on the sparse
// backend, until the violation has dropped by a tenth and the point is acceptable to
// this problem's filter. Converging without that is a stationary point of the
// violation: locally infeasible.
bool InteriorPointSolver::restore(SqpStatus& status, const char*& message) {
  status = SqpStatus::numerical_failure;
  if (!options_.restoration) {
    message = "no acceptable step and restoration disabled";
    return false;
  }
  theta_ = violation(g_, s_);
  if (theta_ <= 0.0) {
    message = "line search failed at a feasible point";
    return false;
  }
  if (!restoration_solver_) {  // created once, on first need
    auto nlp = std::make_unique<RestorationNlp>(model_.as_nlp());
    restoration_model_ = std::make_unique<GeneralModel>(*nlp);
    restoration_nlp_ = std::move(nlp);
    IpOptions inner = options_;
    inner.restoration = false;
    inner.log = std::getenv("IP_RESTORATION_LOG") ? options_.log : nullptr;
    restoration_solver_ = std::make_unique<InteriorPointSolver>(*restoration_model_, inner);
    restoration_start_.setZero(n_ + 2 * m_);
    restoration_solver_->stop_early = [this](ConstVec xr) {
      x_trial_ = xr.head(n_);
      double f_trial = 0.0;
      if (!model_.evaluate_values(x_trial_, f_trial, g_trial_)) return false;
      s_trial_ = g_trial_;
      ss_->push_inside(s_trial_, ip::kBoundRelaxation);  // strictly inside: the barrier is finite
      const double theta_trial = violation(g_trial_, s_trial_);
      const double phi_trial = barrier_merit(f_trial, x_trial_, s_trial_);
      return theta_trial <= kRestorationReduction * restoration_theta_ && std::isfinite(phi_trial) &&
             filter_.acceptable(theta_trial, phi_trial);
    };
  }
  ++result_.restorations;
  filter_.add(theta_, barrier_merit(f_, x_, s_));
  restoration_theta_ = theta_;
  auto& restoration_nlp = static_cast<RestorationNlp&>(*restoration_nlp_);
  restoration_nlp.reset(x_, g_, g_lo_, g_hi_);
  restoration_start_ = restoration_nlp.start();
  IpOptions& inner = restoration_solver_->options();
  inner.mu_init = std::max(mu_, c_.lpNorm<Eigen::Infinity>());
  const IpResult& r = restoration_solver_->solve(WarmStart{&restoration_start_, nullptr, nullptr});
  factorizations_ += r.factorizations;
  if (!restoration_solver_->stopped_early_) {
    // The result is the restoration's point: a minimiser of the violation when it converged.
    x_ = r.x.head(n_);
    if (!model_.evaluate_values(x_, f_, g_)) {
      message = "restoration ended at a point where the functions are not finite";
      return false;
    }
    if (r.status == SqpStatus::converged || r.status == SqpStatus::acceptable) {
      status = SqpStatus::infeasible;
      message = "locally infeasible: the restoration phase converged to a stationary point of the constraint violation";
    } else {
      status = r.status == SqpStatus::iteration_limit ? SqpStatus::iteration_limit : SqpStatus::numerical_failure;
      message = "the restoration phase failed";
    }
    return false;
  }
  // The point the restoration phase stopped at (x_trial_, s_trial_ from stop_early).
  x_ = x_trial_;
  if (!model_.evaluate_values(x_, f_, g_)) {
    message = "restoration ended at a point where the functions are not finite";
    return false;
  }
  s_ = s_trial_;
  y_.setZero();
  zf_.setZero();
  for (ip::Sides* sides : {xs_.get(), ss_.get()})
    if (sides->zl.lpNorm<Eigen::Infinity>() > kMultiplierReset || sides->zu.lpNorm<Eigen::Infinity>() > kMultiplierReset)
      for (int i : sides->active) {
        sides->zl[i] = sides->has_lo[i] ? 1.0 : 0.0;
        sides->zu[i] = sides->has_hi[i] ? 1.0 : 0.0;
      }
  xs_->step_multipliers(x_, 0.0, mu_);
  ss_->step_multipliers(s_, 0.0, mu_);
  return true;
}

}  // namespace springbok::solver
